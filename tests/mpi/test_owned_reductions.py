"""The per-step owned-row reductions of a rank against numpy on the gathered rows: the displacement /
speed kernel (minimum image on periodic axes) and the buffered OwnedView."""
import numpy as np

from sphframe.parallel.exchange import OwnedView
from sphframe.parallel.kernels import owned_step_top


def test_step_top_displacements_and_speed_match_numpy_on_the_owned_rows():
    rng = np.random.default_rng(3)
    n, box = 500, np.array([1.0, 2.0, 3.0])
    pm = np.array([True, False, True])
    x = rng.random((n, 3)) * box
    own = np.sort(rng.choice(n, 300, replace=False))
    x0 = x[own] + rng.normal(scale=0.3, size=(300, 3))  # some displacements cross the periodic faces
    v = rng.normal(size=(n, 3))
    v[np.setdiff1d(np.arange(n), own)[0]] = 1e6  # a fast ghost row: not owned, not counted
    xl = x + rng.normal(scale=0.4, size=(n, 3))  # a list's reference positions (full local rows)
    d, s, dl = owned_step_top(x, x0, xl, v, own, box, pm)
    e = x[own] - x0
    e = np.where(pm, e - box * np.rint(e / box), e)
    assert d == np.sqrt((e * e).sum(axis=1).max())
    assert s == np.sqrt((v[own] ** 2).sum(axis=1).max()) and s < 1e3
    e = x[own] - xl[own]
    e = np.where(pm, e - box * np.rint(e / box), e)
    assert dl == np.sqrt((e * e).sum(axis=1).max())
    assert owned_step_top(x, x0[:0], xl, v, own[:0], box, pm) == (0.0, 0.0, 0.0)


def test_buffered_owned_view_is_the_owned_rows():
    rng = np.random.default_rng(4)
    n = 40
    own = np.array([1, 2, 5, 9, 30])
    f = {"x": rng.random((n, 2)), "rho": rng.random(n), "m": rng.random(n), "g": np.array([0.0, -9.8])}
    bufs = {}
    view = OwnedView(f, own, n, bufs)
    for k in ("x", "rho"):
        np.testing.assert_array_equal(view[k], f[k][own])
    assert view["g"] is f["g"]  # not per particle: as it is
    f["rho"][own] += 1.0
    again = OwnedView(f, own, n, bufs)["rho"]
    np.testing.assert_array_equal(again, f["rho"][own])  # a new view sees the new values ...
    assert again is bufs["rho"]  # ... in the same buffer


def _owned_case(seed=5, n=200, dim=2):
    rng = np.random.default_rng(seed)
    own = np.sort(rng.choice(n, n // 2, replace=False))
    return rng, own


def test_owned_maxima_match_numpy_on_the_owned_rows():
    from sphframe.parallel.kernels import owned_max, owned_max_norm, owned_max_norm2, owned_min_max
    from sphframe.simulation import _max_norm_ser

    rng, own = _owned_case()
    ghost = np.setdiff1d(np.arange(200), own)
    a = rng.normal(size=200)
    v = rng.normal(size=(200, 2))
    a[ghost[0]], v[ghost[1]] = 1e9, 1e9  # ghost rows: not counted
    assert owned_max(a, own) == a[own].max()
    assert owned_min_max(a, own) == (a[own].min(), a[own].max())
    assert owned_max_norm(v, own) == _max_norm_ser(np.ascontiguousarray(v[own]))
    assert owned_max_norm2(v, own) == (v[own] ** 2).sum(axis=1).max()
    a[own[3]] = np.nan
    assert np.isnan(owned_max(a, own)) and np.isnan(owned_min_max(a, own)[0])  # numpy's max: NaN wins
    v[own[4]] = np.nan
    assert owned_max_norm(v, own) == _max_norm_ser(np.ascontiguousarray(v[own]))  # NaN rows passed over
    assert owned_max(a, own[:0]) == -np.inf and owned_max_norm(v, own[:0]) == 0.0


def test_owned_list_displacement_is_the_minimum_image_over_owned_rows():
    from sphframe.parallel.kernels import owned_list_displacement

    rng, own = _owned_case(6)
    box, pm = np.array([1.0, 2.0]), np.array([True, False])
    x0 = rng.random((200, 2)) * box
    x = x0 + rng.normal(scale=0.05, size=(200, 2))
    x[:, 0] %= 1.0  # some owned particles crossed the periodic face: their displacement stays small
    x[np.setdiff1d(np.arange(200), own)[0]] += 0.7  # a ghost row: not counted
    e = x[own] - x0[own]
    e = np.where(pm, e - box * np.rint(e / box), e)
    assert owned_list_displacement(x, x0, own, box, pm) == np.sqrt((e * e).sum(axis=1).max())


def test_owned_all_finite_sees_every_owned_entry_only():
    from sphframe.parallel.kernels import owned_all_finite

    rng, own = _owned_case(7)
    a = rng.normal(size=(200, 3))
    assert owned_all_finite(a, own)
    a[np.setdiff1d(np.arange(200), own)[0], 2] = np.inf  # a ghost row
    assert owned_all_finite(a, own)
    a[own[-1], 2] = np.nan
    assert not owned_all_finite(a, own)


def test_owned_rows_list_empties_the_ghost_rows_and_keeps_the_owned_ones():
    from sphframe.neighbours.cell_list import build_neighbour_list
    from sphframe.parallel.kernels import owned_rows_list

    rng = np.random.default_rng(8)
    x = rng.random((300, 2))
    lo, hi, pm = np.zeros(2), np.ones(2), np.array([True, True])
    start, idx = build_neighbour_list(x, 0.1, lo, hi, pm)
    ref_start, ref_idx = start.copy(), idx.copy()
    owned = rng.random(300) < 0.6
    s, i = owned_rows_list(start, idx, owned)
    assert s[-1] == len(i) == sum(ref_start[k + 1] - ref_start[k] for k in range(300) if owned[k])
    for k in range(300):
        got = i[s[k]:s[k + 1]]
        want = ref_idx[ref_start[k]:ref_start[k + 1]] if owned[k] else ref_idx[:0]
        np.testing.assert_array_equal(got, want)


def test_owned_half_list_keeps_every_pair_with_an_owned_side_and_counts_the_serial_pairs():
    """A half list (j > i, the symmetric loops) on a rank: a pair (ghost k, owned i) sits in the ghost's
    row and must stay (emptying ghost rows would lose it); pairs of two ghosts go.  The ordered pairs with
    an owned first side (kept + both owned) summed over a partition give the serial count 2 x pairs."""
    from sphframe.neighbours.cell_list import build_neighbour_list
    from sphframe.parallel.kernels import owned_half_list

    rng = np.random.default_rng(9)
    x = rng.random((300, 2))
    lo, hi, pm = np.zeros(2), np.ones(2), np.array([True, True])
    start, idx = build_neighbour_list(x, 0.1, lo, hi, pm, half=True)
    ref_start, ref_idx = start.copy(), idx.copy()
    owned = rng.random(300) < 0.6
    s, i, both = owned_half_list(start, idx, owned)
    n_both = 0
    for k in range(300):
        row = ref_idx[ref_start[k]:ref_start[k + 1]]
        np.testing.assert_array_equal(i[s[k]:s[k + 1]], row[owned[k] | owned[row]])
        n_both += int(np.count_nonzero(owned[k] & owned[row]))
    assert both == n_both and s[-1] == len(i)
    accounted = [len(i) + both]
    start, idx = ref_start.copy(), ref_idx.copy()
    s2, i2, both2 = owned_half_list(start, idx, ~owned)  # the other rank owns the rest
    accounted.append(len(i2) + both2)
    assert sum(accounted) == 2 * len(ref_idx)


def _tg_sim(n=12):
    from sphframe.scenario.build import build_simulation
    from sphframe.scenario.load import load_scenario
    from mpitools import SCENARIOS

    sc, res = load_scenario(str(SCENARIOS / "taylor_green_2d.yaml"),
                            [f"particles.0.initial_condition.n_per_side={n}", f"kernel.h={1.0 / n!r}",
                             "run.speed_limit=5.0"])
    sim = build_simulation(sc, res, source="test")
    sim.initialise()
    return sim


def test_guard_fast_path_agrees_with_the_checks_on_the_owned_rows():
    """Exchange._guard_passes (kernels through the index) is True exactly when Simulation._check_state on
    the owned rows raises nothing, for each kind of failure, in an owned row and in a ghost row."""
    from sphframe.errors import SimulationError
    from sphframe.parallel.exchange import Exchange, _Proxy
    from sphframe.simulation import Simulation

    sim = _tg_sim()
    ex = Exchange.__new__(Exchange)
    rng = np.random.default_rng(9)
    ex.own = np.sort(rng.choice(sim.n, sim.n // 2, replace=False))
    ghost = int(np.setdiff1d(np.arange(sim.n), ex.own)[0])
    mine = int(ex.own[len(ex.own) // 2])

    def slow_passes():
        view = _Proxy(sim, OwnedView(sim.fields, ex.own, sim.n), len(ex.own), exchange=None)
        try:
            Simulation._check_state(view)
        except SimulationError:
            return False
        return True

    faults = [("x", lambda f, i: f["x"].__setitem__((i, 0), np.nan)),
              ("v", lambda f, i: f["v"].__setitem__((i, 1), np.inf)),
              ("rho", lambda f, i: f["rho"].__setitem__(i, np.nan)),
              ("drhodt", lambda f, i: f["drhodt"].__setitem__(i, np.inf)),
              ("rho <= 0", lambda f, i: f["rho"].__setitem__(i, -1.0)),
              ("speed", lambda f, i: f["v"].__setitem__(i, [4.0, 3.5]))]
    assert ex._guard_passes(sim) and slow_passes()
    for what, fault in faults:
        for row, owned in ((mine, True), (ghost, False)):
            saved = {k: a.copy() for k, a in sim.fields.items() if isinstance(a, np.ndarray)}
            fault(sim.fields, row)
            fast, slow = ex._guard_passes(sim), slow_passes()
            assert fast == slow == (not owned), (what, row, fast, slow)
            for k, a in saved.items():
                sim.fields[k][...] = a


def test_merge_rows_is_the_concatenation_in_order():
    from sphframe.parallel.kernels import merge_rows

    rng = np.random.default_rng(10)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(7, 3))
    keep = np.sort(rng.choice(50, 30, replace=False))
    order = rng.permutation(37)
    out = np.empty((37, 3))
    merge_rows(out, a, keep, b, order, 30)
    np.testing.assert_array_equal(out, np.concatenate([a[keep], b])[order])
    merge_rows(out[:30], a, keep, b[:0], order[order < 30], 30)  # nothing received
    np.testing.assert_array_equal(out[:30], a[keep][order[order < 30]])


def test_scatter_rows_is_numpy_fancy_assignment():
    from sphframe.parallel.kernels import scatter_rows

    rng = np.random.default_rng(11)
    ids = rng.permutation(40)
    for a in (rng.normal(size=(40, 3)), rng.integers(0, 9, size=(40, 1)).astype(np.int32)):
        out, ref = np.full_like(a, -1), np.full_like(a, -1)
        ref[ids] = a
        scatter_rows(out, a, ids)
        np.testing.assert_array_equal(out, ref)
