"""The collision-outcome map's study path (docs/reproduction.md, "Collision-outcome map"): ``sphframe study
--metric collision`` runs each case until its outcome has settled (``run_until_settled``), so the label of
the study is the final one, the same as that of the whole trajectory classified afterwards.  A low-resolution
version of the map: two 8 x 8 van der Waals lattices (the map's physics) head-on, two cells read from a
``--vary @FILE`` file, the settle time made short (4) so that they settle within a few seconds."""
from __future__ import annotations

import math
import sys
import pathlib

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from test_collision_history import SMALL_COLLISION  # noqa: E402

from sphframe.analysis import collision  # noqa: E402
from sphframe.analysis.collision import OUTCOMES, CollisionTracker, classify_history, study_points  # noqa: E402

SCENE = SMALL_COLLISION.replace("run: {end_time: 16.0}", "run: {end_time: 40.0}\noutput: {every: 2.5, path: o.nc}")
CELLS = """keys: [particles.0.initial_condition.velocity, particles.1.initial_condition.velocity,
       particles.0.initial_condition.center, particles.1.initial_condition.center, terms.2.shear_viscosity]
values:
  - [[0.25, 0.0], [-0.25, 0.0], [-4.5, 0.0], [4.5, 0.0], 1.0]
  - [[0.3, 0.0], [-0.3, 0.0], [-4.5, 0.0], [4.5, 0.0], 1.0]
"""


def test_the_study_runs_each_collision_until_its_outcome_has_settled(tmp_path, monkeypatch):
    from sphframe import study as st
    from sphframe.scenario.build import build_from_file

    monkeypatch.setattr(collision, "SETTLE_TIME", 4.0)
    scen, cells = tmp_path / "small.yaml", tmp_path / "cells.yaml"
    scen.write_text(SCENE)
    cells.write_text(CELLS)
    ds = st.run_study(str(scen), [f"@{cells}"], metric="collision", use_dask=False)
    assert ds.attrs["failed_cases"] == 0 and dict(ds.sizes) == {"velocity": 2, "repeat": 1}
    assert ds["shear_viscosity"].dims == ("velocity",)
    for k in range(2):
        c = ds.isel(velocity=k, repeat=0)
        assert float(c["outcome"]) == OUTCOMES["coalescence"] and float(c["settled"]) == 1.0
        # the case stopped at the first output time (every 2.5) at which it had settled, long before 40
        t_end = float(c["sim_time"])
        assert t_end == pytest.approx(2.5 * math.ceil(float(c["t_settled"]) / 2.5 - 1e-9)) and t_end < 40.0
    # the first cell's run, continuous to the study's end time, classified afterwards from its whole trajectory:
    # the same steps (the chunks end on output times, where the steps land anyway) and the same label, which had
    # not settled one output time earlier
    c = ds.isel(velocity=0, repeat=0)
    t_end = float(c["sim_time"])
    sim = build_from_file(scen, ["terms.2.shear_viscosity=1.0"])
    tr = CollisionTracker(sim, every=0.5)
    sim.run(end_time=t_end, progress=tr)
    tr.record_now(sim)
    assert sim.step == int(c["steps"])
    r = tr.result(settle_time=4.0)
    assert r["settled"] and r["outcome"] == "coalescence"
    assert float(c["t_merge"]) == pytest.approx(r["t_first_merge"], abs=1e-12)
    assert float(c["t_settled"]) == pytest.approx(r["t_settled"], abs=1e-9)
    keep = [j for j, t in enumerate(tr.times) if t <= t_end - 2.5 + 1e-9]
    assert not classify_history([tr.times[j] for j in keep], [tr.frames[j] for j in keep], tr.u_rel, 4.0)["settled"]
    assert float(c["ekin_impact"]) > float(c["ekin_start"]) > 0  # the cohesion speeds the drops up
    # one map point per cell, We from the velocities, the panel from the viscosity
    pts = study_points(ds, 5.25, 3.27, 1.0)
    assert [p[4] for p in pts] == ["shear_viscosity=1.0", "shear_viscosity=1.0"]
    assert pts[0][0] == pytest.approx(1.0 * 0.5**2 * 5.25 / 3.27) and pts[1][0] == pytest.approx(0.6**2 * 5.25 / 3.27)
    assert pts[0][1] == 0.0


def test_without_settling_a_case_runs_to_its_end_time_and_is_undetermined(tmp_path):
    """With the study's settle time (SETTLE_TIME, 60) the same small case cannot settle by t = 16: it runs
    to run.end_time, and the label is undetermined (the runner's bound)."""
    from sphframe import study as st

    scen, cells = tmp_path / "small.yaml", tmp_path / "cells.yaml"
    scen.write_text(SCENE.replace("end_time: 40.0", "end_time: 12.0"))
    cells.write_text(CELLS.split("  - ")[0] + "  - " + CELLS.split("  - ")[1])
    ds = st.run_study(str(scen), [f"@{cells}"], metric="collision", use_dask=False)
    c = ds.isel(velocity=0, repeat=0)
    assert float(c["sim_time"]) == pytest.approx(12.0)
    assert float(c["outcome"]) == OUTCOMES["undetermined"] and float(c["provisional"]) == OUTCOMES["coalescence"]


def test_impact_energies_find_the_compression_and_the_rebound_and_ignore_small_wiggles():
    """A synthetic E_k(t): the approach's peak 10 at the merge (t = 2), a dip to 1 at t = 12 with a small
    wiggle on the way down, a rebound to 4 at t = 22; the first extremum within 2.5 on either side is taken."""
    from sphframe.analysis.collision import impact_energies

    t = np.arange(0.0, 60.0, 0.5)
    e = np.interp(t, [0.0, 2.0, 12.0, 22.0, 40.0, 60.0], [5.0, 10.0, 1.0, 4.0, 0.5, 0.5])
    e[np.searchsorted(t, 6.0)] += 0.3  # a wiggle: a local maximum and minimum that are not the extremes nearby
    r = impact_energies(t, e, t_merge=2.0)
    assert r["ekin_start"] == 5.0 and r["ekin_impact"] == 10.0
    assert r["t_compressed"] == 12.0 and r["ekin_compressed"] == pytest.approx(1.0)
    assert r["t_rebound"] == 22.0 and r["ekin_rebound"] == pytest.approx(4.0)
    none = impact_energies(t, e, t_merge=float("nan"))
    assert math.isnan(none["ekin_compressed"]) and math.isnan(none["ekin_rebound"])
