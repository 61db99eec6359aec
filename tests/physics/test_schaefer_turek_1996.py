"""Flow past a cylinder at Re = 20 in a channel: Schäfer & Turek (1996) benchmark 2D-1,
c_D = 5.5795, c_L = 0.0106 (scenarios/cylinder_channel_2d.yaml: periodic channel driven by a body force,
walls and cylinder as solid_wall geometry; the force from the pair forces on the cylinder's wall particles,
sphframe.analysis.forces).

At the resolution this machine runs (D/5, 2782 particles) the result is not a validation: the force is
dominated by acoustic noise (std about 2.5 times the mean over 0.5 s windows) and the mean speed still
drifts at t = 6 (docs/engineering.md has the numbers).  The slow test asserts what holds there: the mean
drag over the second half of the run, referenced to the measured mean speed, is within a factor 2 of
5.58.  The 3 % target needs D/10 or finer (the documented command), not run here."""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CYL = ROOT / "scenarios" / "cylinder_channel_2d.yaml"


@pytest.mark.slow
def test_schaefer_turek_1996_2d1_drag_order_of_magnitude():
    from sphframe.analysis.forces import cylinder_run

    r = cylinder_run(CYL, end_time=4.0,
                     average_from=0.5)
    late = r["time"] >= 2.0
    cd_own = np.mean(r["c_D"][late] * (0.2 / r["U_mean"][late]) ** 2)  # referenced to the measured mean speed
    assert 0.5 * 5.58 < cd_own < 2.0 * 5.58, cd_own
    assert 0.1 < r["U_mean_late"] < 0.25
