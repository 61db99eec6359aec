"""Bounds on what sphframe reads and allocates, so that no input can hang it or exhaust memory.

Each bound is a module constant (environment variables override the particle cap for tests and
large machines) and a checking function that raises a one-paragraph :class:`ScenarioError`
(exit 2) naming the place, the number and the bound.

* Scenario files: regular files only (not a FIFO, a device or a directory), at most
  :data:`MAX_SCENARIO_BYTES`, read with that byte bound; an ``extends`` graph reads at most
  :data:`MAX_EXTENDS_FILES` distinct files, each once.
* Particles: at most :data:`MAX_PARTICLES` (``SPHFRAME_MAX_PARTICLES``), and an estimate of the memory
  the run needs must fit in the memory available (``MemAvailable`` and ``RLIMIT_AS``).
* ``study``: at most :data:`MAX_STUDY_CASES` cases unless ``--max-cases`` raises it, ``--repeat`` at most
  :data:`MAX_REPEAT`, ``--workers`` at most the number of cores, and a Dask scheduler must answer
  within :data:`DASK_HANDSHAKE_TIMEOUT` seconds.
* ``plot``: at most :data:`MAX_PANELS` panels.
* ``validate`` warns when a run would take more than :data:`WARN_STEPS` steps or write more than
  :data:`WARN_OUTPUT_BYTES` bytes.
"""
from __future__ import annotations

import math
import os
import resource
import stat

from .errors import ScenarioError

MAX_SCENARIO_BYTES = 4 * 1024 * 1024
MAX_EXTENDS_FILES = 256
MAX_PARTICLES = 100_000_000
MAX_STUDY_CASES = 10_000
MAX_REPEAT = 1_000
MAX_PANELS = 100
DASK_HANDSHAKE_TIMEOUT = 20.0
WARN_STEPS = 10**8
WARN_OUTPUT_BYTES = 50 * 1024**3


def read_bounded(path: str, limit: int = MAX_SCENARIO_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (never blocks on a FIFO, never reads a device)."""
    src = str(path)
    try:
        st = os.stat(src)
    except OSError as exc:
        raise ScenarioError(f"cannot read the scenario file ({exc.strerror or exc})", source=src) from None
    if stat.S_ISDIR(st.st_mode):
        raise ScenarioError("is a directory, not a scenario file", source=src)
    if not stat.S_ISREG(st.st_mode):
        kind = ("a named pipe (FIFO)" if stat.S_ISFIFO(st.st_mode) else "a device" if
                stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
                else "not a regular file")
        raise ScenarioError(f"is {kind}; a scenario must be a regular file", source=src)
    if st.st_size > limit:
        raise ScenarioError(f"the file is {st.st_size} bytes; scenario files are limited to {limit}", source=src)
    try:
        # O_NONBLOCK: should the file be swapped for a FIFO after the stat, open() does not wait for a writer
        fd = os.open(src, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ScenarioError(f"cannot read the scenario file ({exc.strerror or exc})", source=src) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ScenarioError("is not a regular file; a scenario must be a regular file", source=src)
        chunks, total = [], 0
        while True:
            b = os.read(fd, 65536)
            if not b:
                break
            total += len(b)
            if total > limit:
                raise ScenarioError(f"the file is more than {limit} bytes; scenario files are limited to {limit}",
                                    source=src)
            chunks.append(b)
        return b"".join(chunks)
    except OSError as exc:
        raise ScenarioError(f"cannot read the scenario file ({exc.strerror or exc})", source=src) from None
    finally:
        os.close(fd)


def available_memory() -> int | None:
    """Bytes this process may still allocate: MemAvailable, bounded by RLIMIT_AS (None if unknown)."""
    avail = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError):
        pass
    try:
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            avail = soft if avail is None else min(avail, soft)
    except (OSError, ValueError):
        pass
    return avail


def bytes_per_particle(dim: int) -> int:
    """A generous estimate of what one particle costs: ~16 scalar and 4 vector fields of float64, plus the
    neighbour list (about 60 neighbours in 2D, 300 in 3D, with the Verlet skin), plus temporaries."""
    neighbours = {1: 12, 2: 60, 3: 300}.get(int(dim), 300)
    return 8 * (16 + 4 * int(dim)) + 8 * neighbours + 64


def max_particles() -> int:
    try:
        return int(float(os.environ.get("SPHFRAME_MAX_PARTICLES", MAX_PARTICLES)))
    except ValueError:
        return MAX_PARTICLES


def check_particle_budget(n: int, dim: int, path: str = "particles", source: str | None = None) -> None:
    """Refuse ``n`` particles in ``dim`` dimensions above the cap or beyond the memory available."""
    cap = max_particles()
    if n > cap:
        raise ScenarioError(f"the scene has {n} particles (so far), more than the cap of {cap}; use a coarser "
                            f"spacing or fewer particles (SPHFRAME_MAX_PARTICLES raises the cap on a large "
                            f"machine)", path=path, source=source)
    need = n * bytes_per_particle(dim)
    avail = available_memory()
    if avail is not None and need > avail:
        raise ScenarioError(f"the scene has {n} particles (so far), which need about {need / 1e9:.3g} GB "
                            f"({bytes_per_particle(dim)} bytes each in {dim}D), more than the "
                            f"{avail / 1e9:.3g} GB of memory available; use a coarser spacing or fewer particles",
                            path=path, source=source)


def check_study(n_cases: int, repeat: int, workers: int | None, max_cases: int | None) -> None:
    if repeat < 1:
        raise ScenarioError(f"--repeat must be at least 1, got {repeat}", path="--repeat")
    if repeat > MAX_REPEAT:
        raise ScenarioError(f"--repeat must be at most {MAX_REPEAT}, got {repeat}", path="--repeat")
    cores = os.cpu_count() or 1
    if workers is not None and not 1 <= workers <= cores:
        raise ScenarioError(f"--workers must be between 1 and {cores} (the cores of this machine), got {workers}",
                            path="--workers")
    cap = MAX_STUDY_CASES if max_cases is None else max_cases
    if n_cases > cap:
        raise ScenarioError(f"the study has {n_cases:.6g} cases (the product of the --vary lengths times --repeat), "
                            f"more than the {cap} allowed; vary fewer values, or give --max-cases {n_cases} to run "
                            f"them all", path="--vary")


def count_cases(lengths, repeat: int) -> int:
    return int(math.prod(int(n) for n in lengths)) * int(repeat)


def check_panels(n: int) -> None:
    if not 1 <= n <= MAX_PANELS:
        raise ScenarioError(f"--sequence must be between 1 and {MAX_PANELS} panels, got {n}", path="--sequence")


def probe_dask_scheduler(address: str, timeout: float | None = None) -> None:
    """Connect to a Dask scheduler and wait for its answer to an 'identity' request, all within ``timeout``
    seconds (default :data:`DASK_HANDSHAKE_TIMEOUT`, or ``SPHFRAME_DASK_TIMEOUT``): a listener that accepts
    the connection but never speaks Dask is refused instead of hanging."""
    import asyncio

    if timeout is None:
        try:
            timeout = float(os.environ.get("SPHFRAME_DASK_TIMEOUT", DASK_HANDSHAKE_TIMEOUT))
        except ValueError:
            timeout = DASK_HANDSHAKE_TIMEOUT

    async def _probe():
        from distributed.comm import connect

        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            reply = await comm.read()
        finally:
            comm.abort()
        if not isinstance(reply, dict):
            raise OSError(f"unexpected reply {type(reply).__name__}")

    try:
        asyncio.run(asyncio.wait_for(_probe(), timeout))
    except (asyncio.TimeoutError, TimeoutError):
        raise ScenarioError(f"the Dask scheduler '{address}' did not answer within {timeout:g} s (connection and "
                            f"handshake); is it a Dask scheduler, and is it running?", path="--scheduler") from None
    except Exception as exc:  # noqa: BLE001 - any failure to talk to it is the same user-facing problem
        raise ScenarioError(f"cannot connect to the Dask scheduler '{address}' ({type(exc).__name__}: {exc})",
                            path="--scheduler") from None


def numeric_message(exc: BaseException) -> str:
    """A readable sentence for an arithmetic failure while building (not "(34, 'Numerical result out of range')")."""
    if isinstance(exc, OverflowError):
        return ("its parameters overflow floating point (a value beyond 1.8e308 arises, e.g. from a huge kernel.h or "
                "smoothing length, or a tiny spacing); check the magnitudes of the scene's lengths and parameters")
    if isinstance(exc, ZeroDivisionError):
        return "its parameters give a division by zero; check for a zero length, mass or coefficient"
    if isinstance(exc, MemoryError):
        return "its parameters need more memory than there is; check the sizes and spacings"
    return str(exc) or type(exc).__name__
