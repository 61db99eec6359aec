"""The first line of ``sphframe run``, printed before anything heavy is imported.

A run's first seconds go to imports (numpy, numba, xarray, netCDF4) and, on a first run, minutes
to compiling; a user (or a batch job's log) should see at once that the run started and on what.
:func:`announce` is called by the ``sphframe`` entry point before the command line is parsed; it
uses only the standard library and PyYAML, reads the scene's name from the scenario file (following
``extends`` when the file has none) and writes one flushed line to stderr::

    sphframe run: drop_formation (scenarios/drop_formation.yaml): building the scene

It stays silent whenever the arguments are not a plain ``run`` of a file (``--help``, ``-q``, a
missing file, an option it does not know): the ``run`` command then prints the line itself
(:func:`line`), after parsing, and any mistake is reported by the ordinary code.
"""
from __future__ import annotations

import os
import sys

#: options of ``sphframe run`` that take a value (the first other argument is the scenario)
_VALUED = {"-o", "--output", "--set", "--max-steps", "--threads", "--restart"}
_MAX_BYTES = 4 * 1024 * 1024

#: whether the first line was written in this process
announced = False


def scenario_argument(argv) -> str | None:
    """The scenario path of ``sphframe run ...`` argv (argv[0] the program), or None when the command
    is not a run, asks for help or quiet, or has an argument this small parser does not know."""
    args = list(argv[1:])
    if not args or args[0] != "run":
        return None
    path = None
    k = 1
    while k < len(args):
        a = args[k]
        if a in ("-q", "--quiet", "--help", "-h") or a == "--":
            return None
        if a in _VALUED:
            k += 2
            continue
        if a.startswith("--") and "=" in a and a.split("=", 1)[0] in _VALUED:
            k += 1
            continue
        if a.startswith("-"):
            if a in ("--overwrite", "--allow-changes"):
                k += 1
                continue
            return None
        if path is not None:
            return None
        path = a
        k += 1
    return path


def scene_name(path: str) -> str:
    """The ``name`` of a scenario file (or of the first file it extends that has one); the file's
    stem when none can be read.  Never raises: the real loader reports a broken file."""
    seen = set()
    p = path
    try:
        import yaml

        for _ in range(16):
            if p in seen or not os.path.isfile(p) or os.path.getsize(p) > _MAX_BYTES:
                break
            seen.add(p)
            with open(p, encoding="utf-8") as fh:
                data = yaml.safe_load(fh)
            if not isinstance(data, dict):
                break
            if isinstance(data.get("name"), str) and data["name"]:
                return data["name"]
            ext = data.get("extends")
            if isinstance(ext, list):
                ext = ext[0] if ext else None
            if not isinstance(ext, str):
                break
            p = os.path.join(os.path.dirname(p), ext)
    except Exception:  # noqa: BLE001 - any problem: the loader says what it is
        pass
    return os.path.splitext(os.path.basename(path))[0]


def line(path: str) -> str:
    return f"sphframe run: {scene_name(path)} ({path}): building the scene"


def say(text: str, stream=None) -> None:
    """Write one line and flush it (a pipe or a file is block-buffered otherwise)."""
    stream = stream or sys.stderr
    try:
        stream.write(text + "\n")
        stream.flush()
    except (OSError, ValueError):
        pass


def _first_rank() -> bool:
    """False on every rank but the first of an MPI launch (``mpiexec -n N``: one line, not N)."""
    for var in ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMIX_RANK"):
        if os.environ.get(var, "0") not in ("", "0"):
            return False
    return True


def announce(argv=None) -> bool:
    """Write the first line of a ``sphframe run`` (see the module docstring); True if written."""
    global announced
    argv = sys.argv if argv is None else argv
    path = scenario_argument(argv)
    if path is None or not os.path.isfile(path) or not _first_rank():
        return False
    say(line(path))
    announced = True
    return True
