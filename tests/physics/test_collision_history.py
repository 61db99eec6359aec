"""The collision classifier that reads the whole trajectory (sphframe.analysis.collision.classify_history,
CollisionTracker, the ``collision`` study metric): synthetic trajectories with known events, and one small
real collision."""
import math

import numpy as np
import pytest

from sphframe.analysis.collision import (OUTCOMES, CollisionTracker, classify_collision, classify_history,
                                         frame_bodies)

U = np.array([1.0, 0.0])  # A moves along +x towards B
LINK = 1.5


def _blob(c, radius=2.0, dx=0.75):
    g = np.arange(-radius, radius + 1e-9, dx)
    p = np.array([(a, b) for a in g for b in g if a * a + b * b <= radius * radius])
    return p + np.asarray(c, float)


NB = len(_blob((0, 0)))


def _frame(ca, cb, va=(0, 0), vb=(0, 0)):
    """Drop A's particles around ca, B's around cb (each its own blob; overlapping blobs touch: one body)."""
    x = np.vstack([_blob(ca), _blob(cb)])
    v = np.vstack([np.tile(va, (NB, 1)), np.tile(vb, (NB, 1))]).astype(float)
    in_a = np.arange(2 * NB) < NB
    return x, v, np.ones(2 * NB), in_a


def _merged(t):
    """One body: A and B side by side, touching."""
    return _frame((-1.5, 0), (1.5, 0))


def _history(path, times):
    """Bodies per time of a trajectory given as t -> (ca, cb, va, vb) or a frame."""
    frames = []
    for t in times:
        x, v, m, a = path(t)
        frames.append(frame_bodies(x, v, m, a, LINK))
    return frames


def _approach(t, t_meet):
    """Until t_meet: A at -(gap), B at +(gap), closing along x."""
    d = 3.0 + 2.0 * (t_meet - t)
    return _frame((-d, 0), (d, 0), (1, 0), (-1, 0))


def test_merge_then_split_back_along_the_axis_is_reflexive_and_settles_after_the_settle_time():
    # approach until t = 5, one body t = 5-20, then the fragments recede along the axis, A's back on A's side
    def path(t):
        if t < 5:
            return _approach(t, 5)
        if t < 20:
            return _merged(t)
        d = 3.0 + 1.0 * (t - 20)
        return _frame((-d, 0.2), (d, -0.2), (-1, 0), (1, 0))

    times = np.arange(0.0, 50.0 + 1e-9, 1.0)
    frames = _history(path, times)
    r = classify_history(times, frames, U, settle_time=20.0)
    assert r["outcome"] == "reflexive_separation" and r["code"] == OUTCOMES["reflexive_separation"] and r["settled"]
    kinds = [(e["kind"], e["t"]) for e in r["events"]]
    assert kinds == [("merge", 5.0), ("pinch_off", 20.0)]
    assert r["n_merges"] == 1 and r["n_pinch_offs"] == 1 and r["t_first_merge"] == 5.0
    assert r["pinch"]["t"] == 20.0 and r["pinch"]["separation"] < 0 and r["pinch"]["outcome"] == "reflexive_separation"
    assert r["held_since"] == 20.0 and r["t_settled"] == pytest.approx(40.0)
    # the same trajectory cut at t = 35 has not held 20 yet: undetermined, though it points to reflexive
    r2 = classify_history(times[:36], frames[:36], U, settle_time=20.0)
    assert r2["outcome"] == "undetermined" and r2["code"] == OUTCOMES["undetermined"] and not r2["settled"]
    assert r2["provisional"] == "reflexive_separation" and math.isnan(r2["t_settled"])
    # and cut while merged (t = 18) it is not a coalescence either: one body for 13 < 20
    r3 = classify_history(times[:19], frames[:19], U, settle_time=20.0)
    assert r3["outcome"] == "undetermined" and r3["provisional"] == "coalescence"


def test_merge_for_good_is_coalescence_once_it_has_held():
    def path(t):
        return _approach(t, 4) if t < 4 else _merged(t)

    times = np.arange(0.0, 40.0 + 1e-9, 0.5)
    frames = _history(path, times)
    r = classify_history(times, frames, U, settle_time=30.0)
    assert r["outcome"] == "coalescence" and r["settled"] and r["t_settled"] == pytest.approx(34.0)
    assert [e["kind"] for e in r["events"]] == ["merge"] and r["pinch"] is None and r["last"] is None
    assert classify_history(times, frames, U, settle_time=40.0)["outcome"] == "undetermined"


def test_drops_that_never_merge():
    # they close to a gap of 2 (> LINK) at t = 5 and move apart again (a bounce)
    def path(t):
        c = 3.0 + abs(t - 5.0)  # centres at -c, +c: a gap of 2c - 4 between the blobs (radius 2)
        s = 1.0 if t > 5.0 else -1.0
        return _frame((-c, 0), (c, 0), (-s, 0), (s, 0))

    times = np.arange(0.0, 30.0 + 1e-9, 0.5)
    frames = _history(path, times)
    assert all(len(f) == 2 for f in frames)
    r = classify_history(times, frames, U, settle_time=20.0)
    assert r["outcome"] == "no_merge" and r["code"] == OUTCOMES["no_merge"] and r["settled"]
    assert r["events"] == [] and math.isnan(r["t_first_merge"]) and r["held_since"] == 5.5
    # before the closest approach nothing is called: the drops are still approaching
    r2 = classify_history(times[:10], frames[:10], U, settle_time=1.0)
    assert r2["outcome"] == "undetermined" and r2["provisional"] == "approaching"


def test_a_pair_that_turns_after_its_pinch_off_keeps_the_class_of_the_pinch_off():
    # the merged body splits 70 degrees off the impact axis (lateral) and the pair then keeps rotating,
    # so that the last frame alone reads reflexive (the former classifier's end-time dependence)
    def path(t):
        if t < 3:
            return _approach(t, 3)
        if t < 10:
            return _merged(t)
        phi = math.radians(70.0 + 3.0 * (t - 10))  # A's fragment direction from B's, off +x
        d = 3.0 + 0.4 * (t - 10)  # centres 2d apart: a gap of at least 2d - 4 = 2
        ca = (d * math.cos(phi), d * math.sin(phi))
        return _frame(ca, (-ca[0], -ca[1]))

    times = np.arange(0.0, 40.0 + 1e-9, 1.0)
    frames = _history(path, times)
    r = classify_history(times, frames, U, settle_time=20.0)
    assert r["pinch"]["angle"] == pytest.approx(70.0, abs=4.0) and r["pinch"]["t"] == 10.0
    assert r["outcome"] == "lateral_separation" and r["settled"]
    x, v, m, a = path(40.0)
    assert classify_collision(x, v, m, a, U, link=LINK)["outcome"] == "reflexive_separation"  # 160 degrees by then
    assert r["last"]["outcome"] == "reflexive_separation"


def test_a_pinch_off_that_rejoins_is_coalescence_held_from_the_rejoin():
    def path(t):
        if t < 3:
            return _approach(t, 3)
        if 10 <= t < 12:  # a short split along the axis, then one body again
            return _frame((-4.0, 0), (4.0, 0))
        return _merged(t)

    times = np.arange(0.0, 45.0 + 1e-9, 1.0)
    frames = _history(path, times)
    r = classify_history(times, frames, U, settle_time=30.0)
    assert [e["kind"] for e in r["events"]] == ["merge", "pinch_off", "merge"]
    assert r["outcome"] == "coalescence" and r["held_since"] == 12.0 and r["n_merges"] == 2
    assert classify_history(times[:40], frames[:40], U, settle_time=30.0)["outcome"] == "undetermined"


SMALL_COLLISION = """\
sphframe: 1
name: small_slow_collision
domain: {dim: 2, bounds: [[-60.0, 60.0], [-60.0, 60.0]]}
boundaries:
  - {name: free, axes: [x, y], leave: keep}
particles:
  - group: left
    initial_condition: {name: lattice, center: [-4.5, 0.0], side: 5.25, n_per_side: 8, placement: nodes,
                        mass: 1.0, temperature: 0.3, velocity: [0.25, 0.0]}
  - group: right
    initial_condition: {name: lattice, center: [4.5, 0.0], side: 5.25, n_per_side: 8, placement: nodes,
                        mass: 1.0, temperature: 0.3, velocity: [-0.25, 0.0]}
kernel: {name: wendland_c2, support: 3.0}
equation_of_state: {name: van_der_waals, a: 2.0, b: 0.5, k_B: 1.0, cohesion: long_range}
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1, pressure_work: own}
  - {name: heat_conduction, conductivity: 5.0}
  - {name: artificial_stress, epsilon: 0.3, exponent: 4, work: dissipative}
integrator: {name: leapfrog, dt: {cfl: 0.2, force: 0.14142}}
run: {end_time: 16.0}
"""


def test_small_real_collision_merges_and_the_study_metric_reads_its_trajectory(tmp_path):
    """Two 8 x 8 van der Waals lattices (the map's physics) meet head-on at U = 0.5: the tracker sees two
    bodies, a merge, and one body after it; with a settle time of 8 the run to t = 16 is a coalescence;
    through the study (run_case, metric collision, settle time 60) the same run is undetermined."""
    from sphframe.scenario.build import build_from_file
    from sphframe.study import run_case
    from sphframe.scenario.load import resolve

    path = tmp_path / "small.yaml"
    path.write_text(SMALL_COLLISION)
    ov = []
    sim = build_from_file(path, ov)
    tr = CollisionTracker(sim, every=0.5)
    sim.run(progress=tr)
    tr.record_now(sim)
    assert sim.time == pytest.approx(16.0)
    assert len(tr.frames[0]) == 2 and len(tr.frames[-1]) == 1
    r = tr.result(settle_time=8.0)
    assert r["events"][0]["kind"] == "merge" and 0.0 < r["t_first_merge"] < 8.0
    assert r["outcome"] == "coalescence" and r["settled"] and r["t_settled"] <= 16.0
    # with the storage reordered during the run (run.reorder: cells) the tracker still knows whose particle is whose
    sim2 = build_from_file(path, ["run.reorder=cells", "run.end_time=1.5"])
    tr2 = CollisionTracker(sim2, every=0.5)
    sim2.run(progress=tr2)
    assert sim2.stats.steps > 3 and len(tr2.frames) >= 3
    assert all(sorted(b["n_a"] for b in fr) == [0, 64] for fr in tr2.frames)
    out = run_case({"data": resolve(path), "source": str(path), "overrides": ov, "metric": "collision"})
    assert out["error"] == ""
    assert out["outcome"] == OUTCOMES["undetermined"] and out["provisional"] == OUTCOMES["coalescence"]
    assert out["t_merge"] == pytest.approx(r["t_first_merge"]) and out["merges"] >= 1
    assert out["last_frame_outcome"] == OUTCOMES["coalescence"] and out["settled"] == 0.0
