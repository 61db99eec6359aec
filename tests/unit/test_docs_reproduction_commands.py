"""Every command that docs/reproduction.md gives can be run as written (without running it).

The commands are the doc's fenced ``bash`` blocks and its inline code spans that start with a command
(``sphframe``, ``python``, ``python3``, ``bash``, ``pytest``, or ``VAR=value`` before one).  They are expanded
by bash itself (quotes, ``$VAR``, ``"${LUCY[@]}"``, brace expansion), in an empty directory with ``PATH``
pointing nowhere and the commands replaced by shell functions that only record their arguments, so
nothing is run.  Each recorded command is then checked:

- ``sphframe SUB ...``: SUB exists and click parses the arguments (every option exists, every value has
  its type); for ``run``, ``validate`` and ``study``, the scenario file exists and every ``--set`` (and the
  first value of every ``--vary``) resolves in it through sphframe's own loading and component validation
  (``load_scenario`` + ``validate_components``: an unknown key, an index past the list or a wrong type
  fails) -- no particles are made, no file the scenario reads is needed;
- ``python benchmarks/X.py ...`` and ``bash benchmarks/X.sh``: the script exists and each ``--option`` given
  appears in it; ``python -c`` code that imports a benchmarks module calls only functions it defines;
- ``pytest FILE -k NAME``: the file exists and names NAME.

Spans that are placeholders (``...``, ``RUN.nc``, ``CHANGE``) are left out; a bare mention such as
``sphframe analyze`` is not a command.  A few seconds.
"""
from __future__ import annotations

import json
import pathlib
import re
import shlex
import shutil
import subprocess

import pytest
import typer

from sphframe.cli.app import app
from sphframe.errors import SphframeError
from sphframe.registry import default_registry
from sphframe.scenario.load import load_scenario, validate_components
from sphframe.study import parse_vary

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "reproduction.md"
COMMANDS = ("sphframe", "python", "python3", "bash", "pytest")
RS, US = "\x1e", "\x1f"  # record and unit separators of the recorded calls
PLACEHOLDER = re.compile(r"\.\.\.|…|\b(RUN|VARIANT|CHANGE|KEY|VALUE)\b|\s(T|K)\b")

BASH = shutil.which("bash")
pytestmark = pytest.mark.skipif(BASH is None, reason="needs bash to expand the commands")


def fenced_blocks(text: str) -> list[str]:
    return re.findall(r"^```(?:bash|sh)\n(.*?)^```", text, re.S | re.M)


def inline_commands(text: str) -> list[str]:
    """The inline code spans (outside fenced blocks) that are commands, joined onto one line."""
    rest = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    out = []
    for span in re.findall(r"`([^`]+)`", rest):
        s = " ".join(span.split())
        try:
            words = shlex.split(s)
        except ValueError:  # unbalanced quotes: not a command
            continue
        while words and re.match(r"^[A-Z_]+=", words[0]):
            words = words[1:]
        if not words or words[0] not in COMMANDS or PLACEHOLDER.search(s):
            continue
        if words[0] == "sphframe" and not any(w.endswith((".nc", ".yaml")) for w in words):
            continue  # a mention of the subcommand ("sphframe surface-tension --method oscillation"), not a command
        out.append(re.sub(r"\[(--[^\]]*)\]", r"\1", s))  # "[--since 20]": an optional part, shown
    return out


def record(script: str, tmp: pathlib.Path) -> list[list[str]]:
    """Run ``script`` in bash with the commands replaced by recorders; the calls, each as [cmd, args...]."""
    rec = tmp / "calls"
    prelude = "".join(f'{c}() {{ printf "{RS}%s" {c}; printf "{US}%s" "$@"; }} >> "$REC"\n' for c in COMMANDS)
    env = {"PATH": str(tmp / "nothing"), "REC": str(rec), "HOME": str(tmp)}
    res = subprocess.run([BASH, "--norc", "--noprofile", "-c", prelude + script], cwd=tmp, env=env,
                         capture_output=True, text=True, timeout=60)
    assert "command not found" not in res.stderr, f"a doc command is not one of {COMMANDS}:\n{res.stderr}"
    calls = rec.read_text().split(RS)[1:] if rec.exists() else []
    return [c.split(US) for c in calls]


def _cli():
    return typer.main.get_command(app)


def check_sphframe(args: list[str]) -> str | None:
    group = _cli()
    if not args or args[0] not in group.commands:
        return f"no such subcommand: sphframe {' '.join(args[:1])}"
    sub = group.commands[args[0]]
    try:
        ctx = sub.make_context(args[0], list(args[1:]), resilient_parsing=False)
    except Exception as exc:  # click's usage errors (typer may carry its own copy of click)
        if not hasattr(exc, "format_message"):
            raise
        return f"sphframe {args[0]}: {exc.format_message()}"
    params = ctx.params
    if args[0] not in ("run", "validate", "study"):
        return None
    scenario = ROOT / params["scenario"]
    if not scenario.exists():
        return f"scenario {params['scenario']} does not exist"
    sets = list(params.get("set_") or [])
    for v in params.get("vary") or []:
        if v.startswith("@"):  # a dimension read from a file: checkable only where the repository ships it
            if not (ROOT / v[1:]).exists():
                continue
            v = "@" + str(ROOT / v[1:])
        try:
            vary = parse_vary(v)
        except SphframeError as exc:
            return f"--vary {v!r}: {exc}"
        sets += [f"{k}={json.dumps(val)}" for k, val in zip(vary.keys, vary.values[0])]
    try:
        sc, _ = load_scenario(str(scenario), sets)
        validate_components(sc, default_registry(), str(scenario))
    except SphframeError as exc:
        return f"{params['scenario']} with {sets}: {exc}"
    return None


def check_script(args: list[str]) -> str | None:
    if args[:1] == ["-c"]:
        code = args[1]
        for mod, alias in re.findall(r"import (\w+) as (\w+)", code):
            path = ROOT / "benchmarks" / f"{mod}.py"
            if not path.exists():
                return f"python -c imports benchmarks/{mod}.py, which does not exist"
            for fn in re.findall(rf"\b{alias}\.(\w+)\(", code):
                if not re.search(rf"^def {fn}\(", path.read_text(), re.M):
                    return f"python -c calls {mod}.{fn}, which benchmarks/{mod}.py does not define"
        return None
    if not args:
        return "no script"
    path = ROOT / args[0]
    if not path.exists():
        return f"{args[0]} does not exist"
    src = path.read_text()
    for a in args[1:]:
        opt = a.split("=", 1)[0]
        if re.match(r"^--[a-z]", opt) and opt not in src:
            return f"{args[0]} has no option {opt}"
    return None


def check_pytest(args: list[str]) -> str | None:
    files = [a for a in args if a.endswith(".py") or "::" in a]
    for f in files:
        if not (ROOT / f.split("::")[0]).exists():
            return f"pytest: {f} does not exist"
    if "-k" in args and files:
        name = args[args.index("-k") + 1]
        if name not in (ROOT / files[0].split("::")[0]).read_text():
            return f"pytest: {files[0]} names no test {name}"
    return None


def check(call: list[str]) -> str | None:
    cmd, args = call[0], call[1:]
    if cmd == "sphframe":
        return check_sphframe(args)
    if cmd in ("python", "python3", "bash"):
        return check_script(args)
    return check_pytest(args)


@pytest.fixture(scope="module")
def calls(tmp_path_factory) -> list[list[str]]:
    text = DOC.read_text()
    tmp = tmp_path_factory.mktemp("doc_commands")
    # the blocks first (they define LUCY and the study's variables), then the inline commands
    return record("\n".join(fenced_blocks(text)) + "\n" + "\n".join(inline_commands(text)), tmp)


def test_the_doc_has_its_commands(calls):
    """The parser finds the doc's commands (a broken parser would check nothing)."""
    names = [c[0] for c in calls]
    assert names.count("sphframe") >= 40 and names.count("python") >= 15, names
    subs = {c[1] for c in calls if c[0] == "sphframe" and len(c) > 1}
    assert {"run", "study", "analyze", "plot", "surface-tension"} <= subs, subs


def test_every_command_of_the_doc_parses_and_resolves(calls):
    problems = [f"{' '.join(c)[:160]}\n    -> {p}" for c in calls if (p := check(c))]
    assert not problems, "docs/reproduction.md has commands that cannot run as written:\n" + "\n".join(problems)


@pytest.mark.parametrize("call, expected", [
    (["sphframe", "run", "scenarios/drop_formation.yaml", "--set", "terms.4.wrok=reversible"], "unknown key 'wrok'"),
    (["sphframe", "run", "scenarios/drop_formation.yaml", "--set", "terms.9.work=reversible"], "not a valid index"),
    (["sphframe", "run", "scenarios/no_such.yaml"], "does not exist"),
    (["sphframe", "surface-tension", "--methd", "slab", "a.nc"], "No such option"),
    (["sphframe", "study", "scenarios/binary_collision_map.yaml", "--vary", "terms.2.shear_viscosty=0.3,0.1"],
     "shear_viscosty"),
    (["python", "benchmarks/no_such.py"], "does not exist"),
    (["python", "benchmarks/collision_rotation.py", "--no-such-option"], "no option --no-such-option"),
    (["python", "-c", "import sys; sys.path.insert(0, 'benchmarks'); import sigma_analysis as s; s.nothing(1)"],
     "does not define"),
    (["pytest", "tests/stability/test_catalogue.py", "-k", "no_such_test_name"], "names no test"),
])
def test_the_checks_catch_a_broken_command(call, expected):
    """Each check fails on the mistake it is for (so the test above can fail)."""
    problem = check(call)
    assert problem is not None and expected in problem, problem


def test_bash_expands_the_doc_syntax(tmp_path):
    """Quotes, arrays, variables and braces reach the recorder as bash gives them to the program."""
    script = ("A=(--set 'kernel={name: lucy, h: 3.0}' --set x.y=1)\nX='a,b=[[1,2]]'\n"
              "sphframe run s.yaml \"${A[@]}\" --vary \"$X\"',[[3,4]]' \\\n  f_{1,2}.nc  # a comment\n")
    assert record(script, tmp_path) == [["sphframe", "run", "s.yaml", "--set", "kernel={name: lucy, h: 3.0}",
                                         "--set", "x.y=1", "--vary", "a,b=[[1,2]],[[3,4]]", "f_1.nc", "f_2.nc"]]
