"""Surface tension of a small planar slab of the seed's vdW liquid, and the ``surface-tension`` CLI.

Scene: scenarios/slab_vdw_2d.yaml cut to 16 x 24 particles (384; periodic width 12 = twice the
cohesion support), run 60 steps (t ~ 1.6, a few seconds).  The bound on sigma: it must be positive
(a flat interface of a condensed liquid is under tension) and of the order of the continuum
mean-field values of physics.md sec. 2.2 for this fluid, 2.9 (H = h) to 8.2 (H = 2h, T = 0.2, the
largest: sigma falls with T and the slab starts at T = 0.2); we require 1 < sigma < 8.2.  The full
slab (1536 particles, t = 40-120) gives 3.27 (docs/reproduction.md); this short one gives about 3-4.
"""
from __future__ import annotations

import pathlib
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from sphframe.analysis import pressure_tensor as pt
from sphframe.cli.app import app
from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
SLAB = ROOT / "scenarios" / "slab_vdw_2d.yaml"
SMALL = ["particles.0.initial_condition.lower=[-6.0,-9.0]", "particles.0.initial_condition.upper=[6.0,9.0]",
         "domain.bounds=[[-6.0,6.0],[-30.0,30.0]]"]
runner = CliRunner()


def test_small_slab_sigma_is_positive_and_of_the_mean_field_order():
    sim = build_from_file(SLAB, SMALL)
    vals, coh, rep = [], [], []
    for _ in range(3):
        r = pt.slab_surface_tension(pt.pair_forces(sim))
        vals.append(r["sigma"])
        coh.append(r["by_term"]["term:vdw_cohesion"])
        rep.append(r["by_term"]["term:stress_divergence"])
        sim.run(max_steps=30)
    sigma = float(np.mean(vals))
    assert 1.0 < sigma < 8.2, vals
    # the tension comes from the cohesion; the short-range repulsion (and viscous stress) lowers it
    assert min(coh) > 0 and max(rep) < 0, (coh, rep)


def test_slab_sigma_grows_with_the_cohesion_range():
    """On the initial lattice (no run): sigma(H = 3) < sigma(4.5) < sigma(6), as the mean field's
    2.9 < 5.6 < 8.2 (T = 0.2).  H is the cohesion kernel's support: smoothing_length H/2 in the
    scenario's Wendland C2 (docs/reproduction.md measures 1.43, 2.38, 3.37 on the full lattice)."""
    s = []
    for H in (1.5, 2.25, 3.0):
        sim = build_from_file(SLAB, SMALL + [f"terms.1.smoothing_length={H}"])
        s.append(pt.slab_surface_tension(pt.pair_forces(sim))["sigma"])
    assert 0 < s[0] < s[1] < s[2], s


@pytest.fixture(scope="module")
def slab_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("slab") / "slab.nc"
    args = ["run", str(SLAB), "-o", str(out), "--max-steps", "20", "-q", "--set", "output={every_steps: 10}"]
    for s in SMALL:
        args += ["--set", s]
    res = runner.invoke(app, args, catch_exceptions=False)
    assert res.exit_code == 0, res.output
    return out


def test_cli_slab_method_prints_sigma_and_its_parts(slab_run):
    res = runner.invoke(app, ["surface-tension", "--method", "slab", str(slab_run), "--since", "0"],
                        catch_exceptions=False)
    assert res.exit_code == 0, res.output
    m = re.search(r"sigma = \(1/2\) int \(p_N - p_T\) dy = ([-0-9.e+]+)", res.output)
    assert m, res.output
    assert 1.0 < float(m.group(1)) < 8.2
    assert "term:vdw_cohesion" in res.output and "convective" in res.output


@pytest.mark.parametrize("args, words", [
    (["--method", "young"], ["--method", "'young'", "laplace", "slab", "oscillation"]),
    (["--method", "laplace", "--pressure", "virial"], ["--pressure", "'virial'", "eos", "mechanical"]),
])
def test_cli_rejects_an_unknown_choice(slab_run, args, words):
    res = runner.invoke(app, ["surface-tension", *args, str(slab_run)], catch_exceptions=False)
    assert res.exit_code == 2
    assert "Traceback" not in res.output
    assert len([ln for ln in res.output.splitlines() if ln.strip()]) == 1, res.output
    for w in words:
        assert w in res.output, (w, res.output)


def test_cli_laplace_still_needs_three_drops(slab_run):
    res = runner.invoke(app, ["surface-tension", str(slab_run), str(slab_run)], catch_exceptions=False)
    assert res.exit_code == 2 and "at least three" in res.output


def test_cli_slab_window_without_frames_is_a_user_error(slab_run):
    res = runner.invoke(app, ["surface-tension", "--method", "slab", str(slab_run), "--since", "1000"],
                        catch_exceptions=False)
    assert res.exit_code == 2 and "no frame" in res.output and "Traceback" not in res.output
