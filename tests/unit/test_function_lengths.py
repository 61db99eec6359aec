"""No function in sphframe/ is longer than 80 lines (issue 11), by the AST check of .ci/function_lengths.py.

A function's length counts from its first decorator to its last line, docstring included.  An
exception needs a reason here; a function that grows past 80 lines fails until it is split or added.
"""
from __future__ import annotations

import importlib.util
import pathlib
import textwrap

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LIMIT = 80

#: (file relative to the repository root, function name) -> (allowed length, reason)
EXCEPTIONS: dict = {}  # (cell_list._visit, 85 lines, was one until it was brought to 80)


def _checker():
    spec = importlib.util.spec_from_file_location("function_lengths", ROOT / ".ci" / "function_lengths.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _too_long(paths, limit=LIMIT):
    check = _checker()
    found = {}
    for f in paths:
        for name, line, n in check.long_functions(f, limit):
            found[(f.relative_to(ROOT).as_posix(), name)] = (line, n)
    return found


def test_no_function_of_sphframe_is_longer_than_80_lines():
    found = _too_long(sorted((ROOT / "sphframe").rglob("*.py")))
    bad = [f"{f}:{line}: {name} is {n} lines" for (f, name), (line, n) in sorted(found.items())
           if (f, name) not in EXCEPTIONS or n > EXCEPTIONS[(f, name)][0]]
    assert not bad, "functions longer than 80 lines (split them, or add a justified exception):\n" + "\n".join(bad)


def test_every_exception_is_still_needed():
    found = _too_long([ROOT / f for f, _ in EXCEPTIONS])
    stale = [key for key in EXCEPTIONS if key not in found]
    assert not stale, f"these exceptions are no longer over {LIMIT} lines, remove them: {stale}"


@pytest.mark.parametrize("body_lines, expected", [(LIMIT - 2, False), (LIMIT - 1, True)])
def test_the_check_counts_decorator_def_and_body(tmp_path, body_lines, expected):
    # decorator + def + body_lines: LIMIT lines pass, LIMIT + 1 fail
    src = "@staticmethod\ndef f():\n" + textwrap.indent("x = 1\n" * body_lines, "    ")
    p = tmp_path / "m.py"
    p.write_text(src)
    got = [(name, n) for name, _, n in _checker().long_functions(p, LIMIT)]
    assert got == ([("f", LIMIT + 1)] if expected else [])
