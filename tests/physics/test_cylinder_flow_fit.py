"""benchmarks/cylinder_channel_2d_flow_fit.py: the modal least-squares fit recovers the coefficients a state was
made with, and the layer table reads the tangential speed's ratio, on analytic stand-ins for the FEM fields (the
FEM itself needs the ``reference`` extra; its own tests are in test_cylinder_fem_reference.py)."""
import numpy as np


class FakeSolutions:
    """Smooth fields of (x, y) standing in for the FEM's u0 and its four changed flows, with made-up forces."""

    nu = 1e-3

    def __init__(self):
        self.forces = {self.key(0.2): np.array([5.5, 0.01]), self.key(0.2, nu=1e-3 * (1 + 0.05)): np.array([5.6, 0.012]),
                       self.key(0.2, slip=0.01 * 0.085): np.array([5.4, 0.009]), self.key(0.201): np.array([5.5, 0.008])}
        # the mirror scene (the cylinder at 0.41 - y_c): the same drags, the lifts reversed
        self.forces.update({(round(0.41 - k[0], 6), *k[1:]): f * [1, -1] for k, f in list(self.forces.items())})

    def key(self, yc, nu=None, slip=0.0):
        return (round(yc, 6), nu or self.nu, slip)

    def u(self, pts, yc, nu=None, slip=0.0):
        if yc > 0.205:  # the mirror image of the scene's field
            f = self.u(np.stack([pts[0], 0.41 - pts[1]]), round(0.41 - yc, 6), nu, slip)
            return np.stack([f[0], -f[1]])
        x, y = pts
        base = np.stack([0.3 + 0.1 * np.sin(7 * y) * np.cos(3 * x), 0.05 * np.cos(5 * x + y)])
        if nu is not None and nu != self.nu:
            base = base + np.stack([0.01 * np.cos(11 * x) * y, 0.004 * x * y])
        if slip:
            base = base + np.stack([0.006 * np.exp(-40 * ((x - 0.2) ** 2 + (y - 0.2) ** 2)), 0.002 * np.sin(9 * y)])
        if abs(yc - 0.2) > 1e-9 and abs(yc - 0.21) > 1e-9:
            base = base + np.stack([0.003 * (y - 0.2) * np.sin(13 * x), 0.005 * np.cos(17 * y) * x])
        return base


def _state(tmp_path, coef, noise=0.0, mirror=False):
    rng = np.random.default_rng(3)
    dx = 0.01
    g = np.mgrid[0.005:0.7:dx, 0.005:0.41:dx].reshape(2, -1).T
    r = np.linalg.norm(g - 0.2, axis=1)
    fluid = g[r > 0.05]
    th = np.linspace(0, 2 * np.pi, 31, endpoint=False)
    wall = 0.2 + 0.045 * np.stack([np.cos(th), np.sin(th)], 1)
    x = np.concatenate([fluid, wall])
    s = FakeSolutions()
    u0 = s.u(x.T, 0.2)
    v = u0 * (1 + coef["a"]) + coef["s"] * (s.u(x.T, 0.2, nu=1.05e-3) - u0) + coef["q"] * (s.u(x.T, 0.2, slip=1.0) - u0) \
        + coef["k"] * (s.u(x.T, 0.201) - u0)
    v = v.T + noise * rng.standard_normal(x.shape)
    if mirror:
        x, v = x * [1, -1] + [0, 0.41], v * [1, -1]
    p = tmp_path / ("mirror.npz" if mirror else "state.npz")
    np.savez(p, x=x, v=v, p=np.zeros(len(x)), rho=np.ones(len(x)), m=np.full(len(x), dx * dx),
             solid=np.r_[np.zeros(len(fluid), bool), np.ones(len(wall), bool)], w0=len(fluid), w1=len(x), t=5.0)
    return p


def test_the_fit_recovers_the_modes_a_state_was_made_of(tmp_path, bench):
    ff = bench("cylinder_channel_2d_flow_fit")
    coef = dict(a=0.004, s=0.3, q=0.6, k=-0.5)
    out = ff.analyse(str(_state(tmp_path, coef)), FakeSolutions(), dx=0.01)
    for name, res in ((n, r) for n, r in out.items() if n != "layers"):
        for m, want in coef.items():
            assert abs(res[m] - want) < 1e-8, (name, m, res[m])
        assert res["rms"] < 1e-10
        # the force of the flow the fit reads: c0 + s dc_nu + q dc_slip + k dc_off
        assert abs(res["cD"] - (5.5 + 0.3 * 0.1 - 0.6 * 0.1)) < 1e-9
        assert abs(res["cL"] - (0.01 + 0.3 * 0.002 - 0.6 * 0.001 + 0.5 * 0.002)) < 1e-9


def test_noise_shows_in_the_standard_errors_not_as_a_bias(tmp_path, bench):
    ff = bench("cylinder_channel_2d_flow_fit")
    coef = dict(a=0.0, s=0.2, q=0.0, k=0.0)
    res = ff.analyse(str(_state(tmp_path, coef, noise=1e-3)), FakeSolutions(), dx=0.01)["x in [0.05, 0.6], r > R + 2dx"]
    assert 5e-4 < res["rms"] < 2e-3
    for m, want in coef.items():
        assert abs(res[m] - want) < 4 * res[f"se_{m}"] + 1e-9


def test_layers_read_the_ratio_of_the_tangential_speeds(tmp_path, bench):
    ff = bench("cylinder_channel_2d_flow_fit")
    out = ff.analyse(str(_state(tmp_path, dict(a=0.02, s=0.0, q=0.0, k=0.0))), FakeSolutions(), dx=0.01)
    assert out["layers"]
    for _, n, sph, fem in out["layers"]:
        assert n > 0 and abs(sph / fem - 1.02) < 1e-9


def test_shift_momentum_is_the_momentum_the_shift_correction_adds(bench):
    """cylinder_channel_2d_budget.ShiftMomentum (--shift-momentum): on a sheared, disordered Taylor-Green
    lattice with particle shifting, what it records over one application of the shift is the change of
    sum m v that the application makes (over every row: a periodic box), and zero for a band that holds no
    particle; per unit time by take()."""
    from sphframe.scenario.build import build_from_file

    bud = bench("cylinder_channel_2d_budget")
    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    sim = build_from_file(str(root / "scenarios" / "taylor_green_2d_shifting.yaml"),
                          ["particles.0.initial_condition.n_per_side=16", "kernel.h=0.0625",
                           "particles.0.initial_condition.perturbation=0.2"])
    sim.initialise()
    everywhere = bud.ShiftMomentum(sim, (0.5, 0.5), 0.0, band=100.0)
    sim.run(max_steps=3)
    everywhere.take(sim.time)
    nowhere = bud.ShiftMomentum(sim, (0.5, 0.5), 0.0, band=0.0)  # wraps the wrapped operation
    f = sim.fields
    before = (f["m"][:, None] * f["v"]).sum(axis=0)
    everywhere.op.after_step(sim)
    added = (f["m"][:, None] * f["v"]).sum(axis=0) - before
    assert np.linalg.norm(added) > 0
    np.testing.assert_allclose(everywhere.take(sim.time + 0.5), added / 0.5, rtol=1e-12, atol=1e-15)
    assert np.all(nowhere.acc == 0.0)


def test_the_mirror_scene_reads_as_the_scene(tmp_path, bench):
    """The mirror state (the cylinder at y = 0.21, every position and v_y reflected) against the mirror's FEM
    fields: the same coefficients, and the force of the fitted flow with the lift in the scene's sign."""
    ff = bench("cylinder_channel_2d_flow_fit")
    coef = dict(a=0.004, s=0.3, q=0.6, k=-0.5)
    scene = ff.analyse(str(_state(tmp_path, coef)), FakeSolutions(), dx=0.01)
    mirror = ff.analyse(str(_state(tmp_path, coef, mirror=True)), FakeSolutions(), dx=0.01)
    for name in (n for n in scene if n != "layers"):
        for key in ("a", "s", "q", "k", "cD", "cL"):
            assert abs(mirror[name][key] - scene[name][key]) < 1e-8, (name, key)
        assert scene[name]["cL"] > 0
