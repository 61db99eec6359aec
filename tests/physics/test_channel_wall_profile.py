"""The cylinder channel's approach flow without the cylinder (benchmarks/channel_profile_2d.py): the inlet
prescribes plane Poiseuille flow, the exact steady state of the whole channel, so the time-mean profile
downstream of the inlet must stay that parabola, with its no-slip planes on the walls.  Measured at H/41 (this
test, slow marker: ~2.5 min a run) and at H/61 (docs/engineering.md, "The approach flow", session 14): the
no-slip planes within 0.01 dx of the walls, the mean of the bins within 6 spacings of them within 0.7 % of the
parabola (each bin within 2.1 %),
with the walls' Shepard velocity (Adami et al. 2012) and with ``velocity: mirror`` alike.  The bins are compared
with the parabola at their particles' own mean height: near a wall the particles stand in layers 0.02-0.2 dx
nearer the wall than the bins' centres, which compared at the centres reads as a 5 % deficit that is not there.
"""
from __future__ import annotations

import pathlib

import numpy as np
import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]
SETS = ["domain.bounds=[[-0.07,0.6],[0.0,0.41]]", "particles.0.initial_condition.region.upper=[0.6,0.41]",
        "boundaries.0.outlet.position=0.45"]


@pytest.mark.slow
@pytest.mark.parametrize("velocity", ["shepard", "mirror"])
def test_the_channel_keeps_the_inlet_parabola_to_the_walls(bench, velocity):
    mod = bench("channel_profile_2d")
    doc = mod.without_body(yaml.safe_load((ROOT / "scenarios" / "cylinder_channel_2d.yaml").read_text()))
    prof, H, dx = mod.run_profile(doc, SETS + [f"boundaries.1.velocity={velocity}"], 12.0, 6.0, 20, [(0.1, 0.3)],
                                  log=lambda m: None)
    assert prof.samples > 300
    m = prof.means()[0]
    y, u = m[:, 3], m[:, 0]
    inner = (prof.n[0] > 0) & (y > 3 * dx) & (y < H - 3 * dx)
    y0, y1, yp, up = mod.fit_parabola(y[inner], u[inner])
    assert abs(y0) < 0.05 * dx and abs(y1 - H) < 0.05 * dx, (y0 / dx, (y1 - H) / dx)   # measured 0.001-0.004 dx
    assert abs(yp - H / 2) < 0.02 * dx, (yp - H / 2) / dx
    assert abs(up / 0.3 - 1) < 0.005, up                                               # measured 0.2993-0.2995
    near = mod.near_wall_error(prof, 0, dx)
    assert abs(near) < 0.01, near                                                      # measured +0.0018, +0.0005
    exact = prof.exact(0)
    assert np.abs(u[inner] / exact[inner] - 1).max() < 0.01
    near_bins = (prof.n[0] > 0) & ((y < 6 * dx) | (y > H - 6 * dx))
    assert np.abs(u[near_bins] / exact[near_bins] - 1).max() < 0.04   # measured: the first bins +2.0 % / +1.0 %
