"""A catalogue of hard cases.  Each asserts what must hold: every field finite, total energy drift
within a stated bound, no two particles closer than a stated fraction of the initial spacing, and
the density within a stated range.  Measured values: docs/stability.md."""
import pathlib

import numpy as np
import pytest
import yaml

from sphframe.analysis import drops
from sphframe.errors import SimulationError
from sphframe.output.writer import FrameWriter
from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[2]
DROP = ROOT / "scenarios" / "drop_formation.yaml"
DP = 0.75


def small(n):
    return [f"particles.0.initial_condition.n_per_side={n}", f"particles.0.initial_condition.side={DP * (n - 1)}"]


def energy(sim):
    f = sim.fields
    return float(np.sum(0.5 * f["m"] * np.sum(f["v"] ** 2, axis=1)) + np.sum(f["m"] * f["U"]))


def min_pair_distance(x):
    d = drops.nearest_neighbour_distances(x, 3 * DP)
    return float(d[np.isfinite(d)].min())


WENDLAND = "kernel={name: wendland_c2, support: 3.0}"
KERNELS = pytest.mark.parametrize("kernel", ["lucy", "wendland_c2"])


LUCY = ["kernel={name: lucy, h: 3.0}", "terms.1.smoothing_length=6.0", "integrator.dt={cfl: 0.1, force: 0.1}",
        "terms.4.work=reversible"]   # the seed's former set-up (the scenario now uses Wendland C2)


def kernel_override(kernel):
    return LUCY if kernel == "lucy" else [WENDLAND]


def check_pairing(worst, kernel, min_dist=0.2):
    """The seed's Lucy kernel (support = 4 dp) puts nearest neighbours where W'' < 0, so particles
    pair under compression (physics.md sec. 1.3); Wendland C2 does not (Dehnen & Aly 2012).  The
    pairing must be *detected*; with Wendland C2 it must not happen."""
    if kernel == "lucy":
        assert worst["min_dist"] < min_dist, f"no pairing detected with the Lucy kernel: {worst}; update docs/stability.md"
    else:
        assert worst["min_dist"] > min_dist, worst


def run_checked(sim, steps=None, end_time=None, drift=1e-4, min_dist=None, rho_range=(0.3, 2.0)):
    """Run and check the stability assertions after every chunk; returns the measurements.
    ``min_dist=None``: the pair distance is measured and returned, not asserted.

    The catalogue measures; it runs without the guard's temperature check (``run.min_temperature:
    null``), which the Lucy-kernel cases would trip (a few particles cool just below T = 0 through the
    reversible artificial-stress heating, issue 10; docs/stability.md). ``test_guard_physics.py``
    tests that check."""
    sim.scenario.run.min_temperature = None
    sim.initialise()
    e0 = energy(sim)
    worst = {"drift": 0.0, "min_dist": np.inf, "rho_min": np.inf, "rho_max": -np.inf}
    chunks = 10
    for k in range(chunks):
        if steps is not None:
            sim.run(max_steps=steps // chunks, end_time=1e12)
        else:
            sim.run(end_time=end_time * (k + 1) / chunks)
        f = sim.fields
        for name, a in f.items():
            assert np.isfinite(a).all(), f"{name} is not finite at step {sim.step}"
        worst["drift"] = max(worst["drift"], abs(energy(sim) - e0) / abs(e0))
        worst["min_dist"] = min(worst["min_dist"], min_pair_distance(f["x"]) / DP)
        worst["rho_min"] = min(worst["rho_min"], float(f["rho"].min()))
        worst["rho_max"] = max(worst["rho_max"], float(f["rho"].max()))
    print(f"\n{sim.scenario.name}: steps {sim.step}, t = {sim.time:.4g}, max |dE/E| {worst['drift']:.2e}, "
          f"min pair distance {worst['min_dist']:.3f} dp, rho in [{worst['rho_min']:.4f}, {worst['rho_max']:.4f}]")
    assert worst["drift"] < drift, worst
    if min_dist is not None:
        assert worst["min_dist"] > min_dist, worst
    assert rho_range[0] < worst["rho_min"] and worst["rho_max"] < rho_range[1], worst
    return worst


@KERNELS
def test_strongly_disordered_lattice(kernel):
    """Random displacements of 0.2 dp in every coordinate."""
    sim = build_from_file(DROP, small(16) + kernel_override(kernel) + ["particles.0.initial_condition.jitter=0.2",
                                                                       "particles.0.initial_condition.seed=7"])
    check_pairing(run_checked(sim, steps=600, drift=2e-4), kernel)


@KERNELS
def test_drop_near_the_critical_temperature(kernel):
    """T0 = 1.1 (T_c = 1.185): weak cohesion, a diffuse surface; it must not blow up."""
    sim = build_from_file(DROP, small(16) + kernel_override(kernel) + ["particles.0.initial_condition.temperature=1.1"])
    check_pairing(run_checked(sim, steps=600, drift=2e-4, rho_range=(0.05, 2.0)), kernel)


def _collision(tmp_path, monkeypatch, we, x_impact, kernel):
    monkeypatch.chdir(tmp_path)
    sim = build_from_file(DROP, small(16) + kernel_override(kernel))
    sim.run(end_time=30.0, writer=FrameWriter("drop_formation.nc", sim))
    D = 2 * drops.equivalent_radius(sim.fields["m"], sim.fields["rho"], 2)
    sigma, rho = 3.5, 1.83  # sphframe's measured surface tension (docs/reproduction.md)
    U = float(np.sqrt(we * sigma / (rho * D)))
    b = x_impact * D
    ov = [f"particles.0.initial_condition.center=[{-D / 2 - 3}, {b / 2}]",
          f"particles.1.initial_condition.center=[{D / 2 + 3}, {-b / 2}]",
          f"particles.0.initial_condition.velocity=[{U / 2}, 0.0]",
          f"particles.1.initial_condition.velocity=[{-U / 2}, 0.0]"] + kernel_override(kernel)
    coll = build_from_file(ROOT / "scenarios" / "binary_collision.yaml", ov)
    return coll, D, U


@pytest.mark.parametrize("kernel", ["lucy", pytest.param("wendland_c2", marks=pytest.mark.slow)])
@pytest.mark.parametrize("we, x_impact", [(10.0, 0.0), (10.0, 0.5)], ids=["head_on_We10", "x0.5_We10"])
def test_high_weber_collisions(tmp_path, monkeypatch, we, x_impact, kernel):
    """At We = 10 particles pair in the impact zone with either kernel (measured: 0.004-0.08 dp, see
    docs/stability.md); what must hold is that none collapse onto another (> 0.002 dp), the energy
    drift stays bounded and the density stays physical (below 1/b = 2)."""
    coll, D, U = _collision(tmp_path, monkeypatch, we, x_impact, kernel)
    t_contact = 6.0 / U
    run_checked(coll, end_time=t_contact + 3 * D / U, drift=5e-4, min_dist=0.002, rho_range=(0.2, 2.0))


def test_hot_spot_with_heat_conduction(tmp_path):
    """A slab ten times hotter than its surroundings: T stays within its initial bounds (maximum
    principle), energy is conserved exactly, nothing moves."""
    groups = []
    for name, lo, hi, T in (("cold_l", 0.0, 0.4, 0.1), ("hot", 0.4, 0.6, 1.0), ("cold_r", 0.6, 1.0, 0.1)):
        groups.append({"group": name, "initial_condition": {"name": "lattice", "lower": [lo, 0.0], "upper": [hi, 0.2],
                                                            "spacing": 0.02, "density": 1.0, "temperature": T}})
    sc = {"sphframe": 1, "name": "hot_spot", "domain": {"dim": 2, "bounds": [[0.0, 1.0], [0.0, 0.2]]},
          "boundaries": [{"name": "periodic", "axes": [0, 1]}], "particles": groups,
          "kernel": {"name": "quintic_spline", "h": 0.024},
          "equation_of_state": {"name": "ideal_gas", "gamma": 1.4, "c_v": 1.0},
          "terms": [{"name": "summation_density"}, {"name": "brookshaw_heat_conduction", "conductivity": 0.05}],
          "integrator": {"name": "leapfrog", "dt": {"cfl": 0.25, "max": 0.002}}, "run": {"end_time": 0.5}}
    p = tmp_path / "hot.yaml"
    p.write_text(yaml.safe_dump(sc))
    sim = build_from_file(p)
    sim.initialise()
    E0 = float(np.sum(sim.fields["m"] * sim.fields["U"]))
    sim.run()
    T = sim.eos.T_of(sim.fields["rho"], sim.fields["U"])
    assert np.isfinite(T).all()
    assert abs(float(np.sum(sim.fields["m"] * sim.fields["U"])) - E0) < 1e-12 * E0
    assert T.min() >= 0.1 - 1e-9 and T.max() <= 1.0 + 1e-9
    assert T.max() < 0.9  # it did diffuse


def test_long_run_of_ten_thousand_steps():
    """10^4 steps of a small drop: the energy drift is reported and bounded."""
    # the energy-exact artificial-stress work; the seed's 'dissipative' switch drifts 8.1e-3 here (docs/reproduction.md)
    sim = build_from_file(DROP, small(10) + ["terms.4.work=reversible"])
    w = run_checked(sim, steps=10000, drift=1e-4, min_dist=0.2)
    assert sim.step >= 10000
    assert w["drift"] < 1e-4


def test_particles_leaving_a_free_domain_keep_going(tmp_path):
    """'free' with leave: keep (the default): a drop launched out of the box flies on, intact."""
    sim = build_from_file(DROP, small(10) + ["particles.0.initial_condition.velocity=[2.0, 0.0]",
                                             "domain.bounds=[[-10, 10], [-10, 10]]"])
    sim.run(end_time=20.0)
    x = sim.fields["x"]
    assert np.isfinite(x).all() and x[:, 0].min() > 10.0  # all of it left the box
    assert drops.clusters(x, 2 * DP).max() == 0


def test_particles_leaving_a_free_domain_can_be_an_error():
    sim = build_from_file(DROP, small(10) + ["particles.0.initial_condition.velocity=[2.0, 0.0]",
                                             "domain.bounds=[[-10, 10], [-10, 10]]",
                                             "boundaries=[{name: free, axes: [x, y], leave: error}]"])
    with pytest.raises(SimulationError) as e:
        sim.run(end_time=20.0)
    assert e.value.particle is not None and e.value.quantity == "x"
    assert "left the domain" in str(e.value)


@KERNELS
@pytest.mark.parametrize("dim", [2, 3])
def test_same_drop_in_2d_and_3d(dim, kernel):
    """The seed's physics in 2D and in 3D (kernels normalised per dimension)."""
    if dim == 2:
        sim = build_from_file(DROP, small(10) + kernel_override(kernel))
    else:
        # the same spacing and liquid density: m = 1.78 dp^3 (the 2D m = 1 would put rho above 1/b)
        sim = build_from_file(DROP, ["domain={dim: 3}", "boundaries=[{name: free, axes: [x, y, z]}]",
                                     "particles.0.initial_condition.center=[0, 0, 0]",
                                     "particles.0.initial_condition.n_per_side=7",
                                     "particles.0.initial_condition.side=4.5",
                                     "particles.0.initial_condition.mass=0.75"] + kernel_override(kernel))
    assert sim.dim == dim
    w = run_checked(sim, steps=300, drift=2e-4, rho_range=(0.1, 2.0))
    if dim == 3 or kernel != "lucy":
        check_pairing(w, kernel)
    else:  # the small 2D drop does not pair within 300 steps
        assert w["min_dist"] > 0.2, w


# -- the viscous time step and the kernel -----------------------------------------------------------------------
POIS = ROOT / "scenarios" / "poiseuille_2d.yaml"
WC4_POIS = ["kernel={name: wendland_c4, support: 1.0e-4}", "output.every=null", "run.end_time=0.25"]


def _checkerboard_margin(kernel_name, h_over_dx, factor=0.125):
    """dt * nu * lambda for the 2-spacing (checkerboard) mode of Morris' viscous operator on a square
    lattice, with dt = factor * h^2 / nu (the eigenvalue of that mode, computed pair by pair)."""
    from sphframe.registry import default_registry

    K = default_registry().get("kernel", kernel_name)
    k = K(K.Params(h=h_over_dx))
    g = np.arange(-10, 11)
    X, Y = (a.ravel().astype(float) for a in np.meshgrid(g, g))
    r = np.hypot(X, Y)
    m = r > 0
    s = (-1.0) ** (X[m] + Y[m])
    lam = 2.0 * np.sum((1.0 - s) * np.abs(k.dwdr(r[m], 2)) / r[m])
    return factor * h_over_dx**2 * lam


def test_viscous_step_margin_depends_on_the_kernel():
    """The criterion dt <= 0.125 h^2/nu is written in h, and h is a different width for each kernel: the
    margin of the shortest mode, dt nu lambda, is 0.48 for the quintic spline at h = dx, 0.71 for the
    cubic and 0.82 for Wendland C2 at h = 1.5 dx, and 1.07 for Wendland C4 at h = 1.5 dx, the one case
    that goes unstable with the leapfrog (next tests)."""
    margins = {k: _checkerboard_margin(k, hdx) for k, hdx in
               [("quintic_spline", 1.0), ("cubic_spline", 1.5), ("wendland_c2", 1.5), ("wendland_c4", 1.5)]}
    assert margins["quintic_spline"] == pytest.approx(0.48, abs=0.01)
    assert margins["wendland_c4"] > 1.0 > margins["wendland_c2"] > margins["cubic_spline"] > margins["quintic_spline"]


def test_poiseuille_wendland_c4_leapfrog_is_stable_with_a_smaller_viscous_step():
    """With integrator.dt.viscous = 0.08 (margin 0.69) the channel flow stays a channel flow to
    t = 0.25: measured max error 9.6e-3 of the peak velocity."""
    from sphframe.analysis.errors import channel_flow_errors

    sim = build_from_file(POIS, WC4_POIS + ["integrator.dt.viscous=0.08"])
    sim.run()
    e = channel_flow_errors(sim)
    assert e["max_error"] < 0.02 and e["cross_flow"] < 1e-4, e


@pytest.mark.xfail(strict=True, reason="the default viscous step (margin 1.07 for Wendland C4 at h = 1.5 dx) is "
                   "unstable with the leapfrog: the error grows exponentially from t = 0.12 (docs/stability.md)")
def test_poiseuille_wendland_c4_leapfrog_default_viscous_step():
    from sphframe.analysis.errors import channel_flow_errors

    sim = build_from_file(POIS, WC4_POIS)
    sim.run()
    assert channel_flow_errors(sim)["max_error"] < 0.02
