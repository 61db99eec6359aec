"""Hostile input: mutated scenarios never produce a traceback, a hang, or a partial output.

Every case must end, within seconds, either valid (exit 0) or with one clear message and exit 2.
The number of cases tried is printed (run with -s to see it).
"""
import copy
import math
import os
import pathlib

import numpy as np
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from sphframe.cli.app import app

ROOT = pathlib.Path(__file__).resolve().parents[2]
BASE = yaml.safe_load((ROOT / "scenarios" / "taylor_green_2d.yaml").read_text())
BASE["particles"][0]["initial_condition"]["n_per_side"] = 10
BASE["kernel"]["h"] = 0.1

HOSTILE = [None, "", "junk", -1, 0, -0.0, 1, 1e308, -1e308, math.nan, math.inf, -math.inf, [], {}, [1, 2, 3],
           True, False, "../../../etc/passwd", "x" * 5000, {"name": "nope"}, [[0, 1]], 2**63, -(2**63), 1e-300,
           "1e3", {"name": None}, [None]]

runner = CliRunner()


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


ALL_PATHS = [p for p in _paths(BASE) if p]


def _set(d, path, value):
    node = d
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _delete(d, path):
    node = d
    for p in path[:-1]:
        node = node[p]
    del node[path[-1]]


def _check(path) -> bool:
    """Validate the file: a clean refusal (exit 2, one ``error:`` line) or a clean acceptance; returns whether it
    was accepted."""
    res = runner.invoke(app, ["validate", str(path)])
    out = res.output
    assert res.exit_code in (0, 2), f"exit {res.exit_code}: {out[-2000:]} {res.exception!r}"
    assert "Traceback" not in out
    if res.exit_code == 2:
        assert out.startswith("error:"), out
        assert len(out.strip().splitlines()) == 1, out
        return False
    assert res.exception is None or isinstance(res.exception, SystemExit)
    return True


mutation = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(ALL_PATHS), st.sampled_from(HOSTILE)),
    st.tuples(st.just("delete"), st.sampled_from(ALL_PATHS), st.none()),
    st.tuples(st.just("extra"), st.sampled_from([p for p in ALL_PATHS] + [()]), st.text(min_size=1, max_size=8)),
)


@settings(max_examples=250, deadline=10000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutations=st.lists(mutation, min_size=1, max_size=3))
def test_mutated_scenarios_fail_cleanly(tmp_path_factory, mutations):
    d = copy.deepcopy(BASE)
    for kind, path, value in mutations:
        try:
            if kind == "set":
                _set(d, path, value)
            elif kind == "delete":
                _delete(d, path)
            else:
                node = d
                for p in path:
                    node = node[p]
                if isinstance(node, dict):
                    node["zz_" + value] = 1
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed that place
    p = tmp_path_factory.mktemp("h") / "s.yaml"
    p.write_text(yaml.safe_dump(d, allow_unicode=True))
    _check(p)


@settings(max_examples=100, deadline=10000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400))
def test_binary_junk_fails_cleanly(tmp_path_factory, data):
    p = tmp_path_factory.mktemp("b") / "s.yaml"
    p.write_bytes(data)
    _check(p)


@settings(max_examples=100, deadline=10000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(min_value=0, max_value=len(yaml.safe_dump(BASE))))
def test_truncated_files_fail_cleanly(tmp_path_factory, cut):
    p = tmp_path_factory.mktemp("t") / "s.yaml"
    p.write_text(yaml.safe_dump(BASE)[:cut])
    _check(p)


def test_fixed_hostile_files(tmp_path):
    cases = {
        "empty.yaml": "",
        "bomb.yaml": "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
            f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
            for p, c in zip("abcdefgh", "bcdefghi")),
        "python.yaml": "!!python/object/apply:os.system ['echo hacked']\n",
        "list.yaml": "- 1\n- 2\n",
        "huge_n.yaml": yaml.safe_dump({**BASE, "particles": [{"group": "f", "initial_condition": {
            "name": "taylor_green_vortex", "n_per_side": 10**9}}]}),
        "tiny_spacing.yaml": yaml.safe_dump({**BASE, "particles": [{"group": "f", "initial_condition": {
            "name": "lattice", "lower": [0, 0], "upper": [1, 1], "spacing": 1e-9, "density": 1}}]}),
    }
    (tmp_path / "a.yaml").write_text("extends: b.yaml\nname: a\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\nname: b\n")
    for name, text in cases.items():
        p = tmp_path / name
        p.write_text(text)
        _check(p)
    _check(tmp_path / "a.yaml")
    _check(tmp_path / "does_not_exist.yaml")
    _check(tmp_path)  # a directory


def test_unwritable_output_is_refused_before_anything_runs(tmp_path, tg_small):
    for bad in ("/proc/no/such/dir/out.nc", str(tmp_path / "missing" / "out.nc")):
        res = runner.invoke(app, ["run", str(tg_small), "-o", bad, "-q"])
        assert res.exit_code == 2, res.output
        assert "Traceback" not in res.output and res.output.startswith("error:")
        assert not os.path.exists(bad)


def test_truncations_at_a_stride_fail_cleanly_and_both_outcomes_occur(tmp_path):
    """The file cut at more than 100 evenly spaced places, in this test alone (a counter summed over the other
    tests of this module read 0 when pytest-xdist ran them in another worker): every cut is refused cleanly or
    accepted, and both happen (the whole file is valid, the empty one not)."""
    text = yaml.safe_dump(BASE)
    accepted = []
    for k, cut in enumerate(sorted(set(np.linspace(0, len(text), 121).astype(int)))):
        p = tmp_path / f"s{k}.yaml"
        p.write_text(text[:cut])
        accepted.append(_check(p))
    print(f"\ntruncations tried: {len(accepted)} ({sum(accepted)} valid, {len(accepted) - sum(accepted)} refused)")
    assert len(accepted) > 100 and any(accepted) and not all(accepted)
