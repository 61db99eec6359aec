"""List the functions of sphframe/ longer than a limit (default 80 lines, decorators and docstring included).

    python .ci/function_lengths.py [--limit 80] [PATH ...]

Exits 1 if a function in PATH (default: all of sphframe/) is longer than the limit.
"""
from __future__ import annotations

import argparse
import ast
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def long_functions(path: pathlib.Path, limit: int):
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            start = min([node.lineno] + [d.lineno for d in node.decorator_list])
            n = node.end_lineno - start + 1
            if n > limit:
                yield node.name, node.lineno, n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("paths", nargs="*", default=[str(ROOT / "sphframe")])
    ap.add_argument("--limit", type=int, default=80)
    a = ap.parse_args(argv)
    files = []
    for p in map(pathlib.Path, a.paths):
        files += sorted(p.rglob("*.py")) if p.is_dir() else [p]
    bad = 0
    for f in files:
        for name, line, n in long_functions(f, a.limit):
            bad += 1
            print(f"{f.relative_to(ROOT) if f.is_absolute() else f}:{line}: {name} is {n} lines")
    print(f"{bad} function(s) longer than {a.limit} lines")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
