"""run.reorder: cells -- the particles sorted by cell for locality, the permutation hidden.

A reordered run must give the run without reordering up to the round-off of summing the pair
contributions in another order; frames, the fields after a run and the particle a guard failure
names are in id order; a restart continues it exactly.  The permutations themselves are checked
as properties (a permutation, keys sorted, stable, inverse).
"""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings, strategies as st

from sphframe.errors import SimulationError
from sphframe.neighbours.order import cell_keys, cell_order, inverse_permutation, morton_keys, morton_order
from sphframe.scenario.build import build_from_file

TG = "scenarios/taylor_green_2d.yaml"
NX = 16


def _tg(reorder, extra=()):
    return build_from_file(TG, [f"particles.0.initial_condition.n_per_side={NX}", f"kernel.h={1.0 / NX!r}",
                                f"run.reorder={reorder}", "run.threads=1", *extra])


def _close(a, b):
    scale = max(float(np.max(np.abs(a))), 1e-300)
    return float(np.max(np.abs(a - b))) / scale


@pytest.fixture(scope="module")
def pair():
    """The same 60 steps without and with reordering; the reordered one counts its permutations."""
    plain = _tg("none")
    plain.run(max_steps=60)
    sim = _tg("cells")
    sim.REORDER_EVERY_BUILDS = 1  # reorder at every list build: the most permutations
    seen = []
    orig = sim._permute

    def spy(p):
        seen.append(p.copy())
        orig(p)

    sim._permute = spy
    sim.run(max_steps=60)
    return plain, sim, seen


def test_reordered_run_equals_plain_run_to_round_off(pair):
    plain, sim, seen = pair
    moved = [p for p in seen if not np.array_equal(p, np.arange(p.size))]
    assert len(moved) >= 2, "the run never reordered: the test would compare a run with itself"
    assert sim._ids is None  # back in id order after the run
    for name in ("x", "v", "rho", "p", "dvdt", "drhodt"):
        assert _close(plain.fields[name], sim.fields[name]) < 1e-11, name


def test_reordered_storage_is_cell_sorted_during_the_run():
    sim = _tg("cells")
    keys_sorted = []

    def after_step(s):
        if s._ids is not None:
            cut = min(lp.cutoff for lp in s.loops if lp.is_pair) / s.REORDER_CELLS_PER_CUTOFF
            k = cell_keys(s.fields["x"], cut)
            keys_sorted.append(bool(s.list_builds == s._order_builds + 1 and np.all(np.diff(k) >= 0)))
            assert sorted(s._ids.tolist()) == list(range(s.n))

    orig = sim._advance

    def advance(dt, t0):
        orig(dt, t0)
        after_step(sim)

    sim._advance = advance
    sim.run(max_steps=15)
    assert keys_sorted and keys_sorted[0]


def test_frames_are_written_in_id_order(tmp_path):
    from sphframe.runner import run_scenario

    sets = [f"particles.0.initial_condition.n_per_side={NX}", f"kernel.h={1.0 / NX!r}", "run.threads=1",
            "output.every_steps=10", "output.every=null"]
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    run_scenario(TG, output=str(a), overrides=sets + ["run.reorder=none"], max_steps=30)
    run_scenario(TG, output=str(b), overrides=sets + ["run.reorder=cells"], max_steps=30)
    with xr.open_dataset(a) as da, xr.open_dataset(b) as db:
        assert da.sizes["time"] == db.sizes["time"] >= 3
        for name in ("x", "v", "rho"):
            assert _close(da[name].values, db[name].values) < 1e-11, name


def test_restart_of_a_reordered_run_is_exact(tmp_path):
    from sphframe.runner import run_scenario

    sets = [f"particles.0.initial_condition.n_per_side={NX}", f"kernel.h={1.0 / NX!r}", "run.threads=1",
            "output.every_steps=20", "output.every=null", "run.reorder=cells"]
    full, part = tmp_path / "full.nc", tmp_path / "part.nc"
    run_scenario(TG, output=str(full), overrides=sets, max_steps=40)
    run_scenario(TG, output=str(part), overrides=sets, max_steps=20)
    run_scenario(TG, overrides=sets, max_steps=20, restart=str(part))
    with xr.open_dataset(full) as df, xr.open_dataset(part) as dp:
        assert int(dp["step"].values[-1]) == int(df["step"].values[-1]) == 40
        for name in ("x", "v", "rho"):
            np.testing.assert_array_equal(df[name].values[-1], dp[name].values[-1])


def test_guard_names_the_particle_id_while_reordered():
    sim = _tg("cells")
    target = 37
    orig = sim._advance

    def advance(dt, t0):
        orig(dt, t0)
        if sim.step == 12:
            assert sim._ids is not None and sim._ids[target] != target  # storage is permuted here
            slot = int(np.flatnonzero(sim._ids == target)[0])
            sim.fields["v"][slot, 1] = np.nan

    sim._advance = advance
    with pytest.raises(SimulationError) as e:
        sim.run(max_steps=20)
    assert e.value.particle == target and f"particle {target}" in str(e.value)
    assert sim._ids is None and np.isnan(sim.fields["v"][target, 1])  # back in id order


def test_not_reordered_where_state_lives_outside_the_fields():
    sim = build_from_file("scenarios/poiseuille_2d.yaml", ["run.reorder=cells", "run.threads=1"])
    assert not sim._reorder_allowed()  # solid walls hold their particles by position in the arrays


def test_reordering_is_a_contract_not_a_name():
    """Built-in components allow it by declaring so; a component that does not declare it (a
    third-party boundary or integrator, even one reusing a built-in's name) is never reordered."""
    from sphframe.components.boundary import Boundary
    from sphframe.components.integrator import Integrator

    sim = _tg("cells")
    assert sim._reorder_allowed()

    class ForeignBoundary(Boundary):  # a plugin's periodic-like boundary that keeps its own state
        name = "periodic"

    sim = _tg("cells")
    sim.boundaries = [ForeignBoundary.__new__(ForeignBoundary)] + list(sim.boundaries)
    assert not sim._reorder_allowed()

    class ForeignIntegrator(Integrator):
        name = "leapfrog"

    sim = _tg("cells")
    sim.integrator = ForeignIntegrator.__new__(ForeignIntegrator)
    assert not sim._reorder_allowed()


coords = st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=1, max_size=60)


@settings(max_examples=60, deadline=None)
@given(coords, st.floats(0.05, 3.0))
def test_orders_are_stable_sorting_permutations(pts, cell):
    x = np.array(pts, float)
    for order, keys in ((cell_order(x, cell), cell_keys(x, cell)),
                        (morton_order(x, np.full(2, -5.0), cell), morton_keys(x, np.full(2, -5.0), cell))):
        assert sorted(order.tolist()) == list(range(len(x)))  # a permutation
        k = keys[order]
        assert np.all(np.diff(k) >= 0)  # sorted by key
        same = np.flatnonzero(np.diff(k) == 0)
        assert np.all(order[same] < order[same + 1])  # stable: ties keep ascending index
        q = inverse_permutation(order)
        assert np.array_equal(q[order], np.arange(len(x))) and np.array_equal(order[q], np.arange(len(x)))


def test_cell_keys_follow_the_cells():
    x = np.array([[0.1, 0.1], [1.6, 0.2], [0.2, 1.2], [1.1, 1.9], [0.15, 0.05]])
    assert cell_order(x, 1.0).tolist() == [0, 4, 1, 2, 3]  # cells (0,0) (0,0) (1,0) (0,1) (1,1)
