"""The reuse test of Verlet lists on relative displacements (sphframe.neighbours.validity).

Against a brute-force reference: whenever ``list_still_valid`` says a list built at ``x0`` may be reused
at ``x``, every pair closer than the cut-off at ``x`` must be in it; and on smooth motions it must say so
well beyond the classic rule (else the test would never be exercised).  A run that reuses lists this way
must give the same fields, bit for bit, as one with the classic rule only.
"""
from __future__ import annotations

import numpy as np
import pytest

from sphframe.neighbours.cell_list import build_neighbour_list
from sphframe.neighbours.validity import list_still_valid


def _min_image(d, box, per):
    return np.where(per, d - box * np.rint(d / box), d)


def _pairs_within(x, cut, box, per):
    d = _min_image(x[:, None, :] - x[None, :, :], box, per)
    r2 = (d * d).sum(-1)
    i, j = np.nonzero(r2 < cut * cut)
    keep = i != j
    return set(zip(i[keep].tolist(), j[keep].tolist()))


def _listed(start, idx):
    return {(i, int(j)) for i in range(len(start) - 1) for j in idx[start[i]:start[i + 1]]}


def _case(rng, dim, periodic):
    n = 400 if dim == 2 else 500
    lo, hi = np.zeros(dim), np.ones(dim)
    per = np.full(dim, periodic)
    box = np.where(per, hi - lo, 1.0)
    x0 = rng.random((n, dim))
    cut = 0.06 if dim == 2 else 0.1
    radius = cut * 1.15
    # a smooth motion (rotation-like shear plus a translation), some noise, particles wrapped
    amp = rng.uniform(0.0, 0.4) * (radius - cut)
    shift = rng.normal(size=dim) * rng.uniform(0, 4) * (radius - cut)
    phase = rng.random(dim) * 2 * np.pi
    disp = shift + amp * np.sin(2 * np.pi * x0[:, ::-1] + phase) + rng.normal(size=(n, dim)) * amp * 0.05
    if rng.random() < 0.2:  # now and then one particle jumps: the test must see it
        disp[rng.integers(n)] += rng.normal(size=dim) * 3 * (radius - cut)
    x = x0 + disp
    x = np.where(per, lo + np.mod(x - lo, hi - lo), x)
    return x0, x, cut, radius, lo, hi, per, box


@pytest.mark.parametrize("dim,periodic", [(2, True), (2, False), (3, True), (3, False)])
def test_a_reused_list_holds_every_pair_closer_than_the_cutoff(dim, periodic):
    rng = np.random.default_rng(11 + dim + 10 * periodic)
    beyond_classic = 0
    for _ in range(40):
        x0, x, cut, radius, lo, hi, per, box = _case(rng, dim, periodic)
        d = _min_image(x - x0, box, per)
        dmax = float(np.sqrt((d * d).sum(1)).max())
        ok = list_still_valid(x, x0, box, per, cut, radius, dmax)
        assert ok == list_still_valid(x, x0, box, per, cut, radius)  # dmax found by the test itself
        if not ok:
            continue
        start, idx = build_neighbour_list(x0, radius, lo, hi, per)
        missing = _pairs_within(x, cut, box, per) - _listed(start, idx)
        assert not missing, f"pairs closer than the cut-off missing from a list declared valid: {sorted(missing)[:5]}"
        beyond_classic += 2 * dmax >= radius - cut
    assert beyond_classic >= 3  # the cases the classic rule would have rebuilt


def test_two_particles_closing_in_are_seen():
    # two particles just outside the list radius move toward each other by more than the skin; the rest stand
    rng = np.random.default_rng(3)
    x0 = rng.random((300, 2)) * 0.3 + 0.6
    x0[0], x0[1] = (0.1, 0.1), (0.1 + 0.0925, 0.1)
    x = x0.copy()
    x[0, 0] += 0.007
    x[1, 0] -= 0.007
    box, per = np.ones(2), np.zeros(2, bool)
    cut, radius = 0.08, 0.092
    assert np.hypot(*(x[1] - x[0])) < cut  # now within the cut-off, not in the list built at x0
    assert not list_still_valid(x, x0, box, per, cut, radius, 0.007)
    assert list_still_valid(x0 + 0.004, x0, box, per, cut, radius, 0.004 * np.sqrt(2))  # a translation


def test_a_lone_particle_jumping_far_is_seen():
    # no neighbouring cell holds another particle, so only the rule on max |d| (a) can see it
    x0 = np.array([[0.1, 0.1], [0.5, 0.1], [0.9, 0.9]])
    x = x0.copy()
    x[0] = (0.45, 0.1)  # within the cut-off of particle 1 now
    box, per = np.ones(2), np.zeros(2, bool)
    assert not list_still_valid(x, x0, box, per, 0.08, 0.092, 0.35)


def test_far_apart_open_axis_gives_up():
    x0 = np.array([[0.0, 0.0], [1e9, 0.0]])
    assert not list_still_valid(x0 + 1e-3, x0, np.ones(2), np.zeros(2, bool), 0.1, 0.115, 1.5e-3)


def test_runs_reusing_lists_are_bit_identical(monkeypatch):
    from sphframe.scenario.build import build_from_file
    from sphframe.simulation import Simulation
    from pathlib import Path

    scen = Path(__file__).resolve().parents[2] / "scenarios" / "taylor_green_2d.yaml"
    # (at this resolution neighbours move together long after a particle has moved half the skin)
    sets = ["particles.0.initial_condition.n_per_side=80", "kernel.h=0.0125", "integrator.dt.fixed=0.000284",
            "run.threads=1"]
    out = {}
    for rel in (False, True):
        monkeypatch.setattr(Simulation, "RELATIVE_LIST_TEST", rel)
        sim = build_from_file(scen, sets)
        sim.run(max_steps=150)
        out[rel] = (sim.list_builds, {k: v.copy() for k, v in sim.fields.items()})
    assert out[True][0] < 0.7 * out[False][0]  # lists were reused beyond the classic rule
    for k, a in out[False][1].items():
        assert np.array_equal(a, out[True][1][k]), k


@pytest.mark.parametrize("dim,periodic", [(2, True), (3, False)])
def test_the_threaded_pass_gives_the_serial_ranges_and_answers(dim, periodic):
    # the reuse test's pass over the particles in chunks (validity._displacement_ranges_par, the
    # chunks' ranges merged per cell) against the serial pass: the same ranges and largest
    # displacement, and the same answer; 1, 2 and 5 chunks (a cell split between chunks), also on a
    # pool of one thread (the chunks then run one after the other: the merge is what is tested)
    from sphframe.neighbours import validity as V

    rng = np.random.default_rng(71 + dim)
    answers = set()
    for _ in range(12):
        x0, x, cut, radius, lo, hi, per, box = _case(rng, dim, periodic)
        nc, side, org, total = V._grid(x0, radius * V.SIDE_FACTOR, box, per)
        ref = V._displacement_ranges(x, x0, box, per, nc, side, org)
        want = V._still_valid(x, x0, box, per, cut, radius, -1.0)
        answers.add(bool(want))
        for nchunk in (1, 2, 5):
            got = V._displacement_ranges_par(x, x0, box, per, nc, side, org, nchunk)
            np.testing.assert_array_equal(got[0], ref[0])
            np.testing.assert_array_equal(got[1], ref[1])
            assert got[2] == ref[2]
            assert V._still_valid_threaded(x, x0, box, per, cut, radius, -1.0, nchunk) == want
    assert answers == {True, False}  # both answers were exercised
