"""Where on the cylinder the force comes from (benchmarks/cylinder_channel_2d_budget.py --profile and
benchmarks/cylinder_channel_2d_profile.py): each wall particle's part of the force sums to the whole, the
sectors conserve it, and a mirror run reflected into the scene's frame is the scene again."""
from __future__ import annotations

import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]




def _fake_profile(path, rng, mirror_of=None):
    """A profile .npz as the budget writes it; ``mirror_of``: the exact mirror image (about y = 0) of that one."""
    n_w, nr, na = 40, 3, 72
    th_w = np.sort(rng.uniform(-np.pi, np.pi, n_w))
    theta = (np.arange(na) + 0.5) * 2 * np.pi / na - np.pi
    if mirror_of is None:
        F = rng.normal(size=(n_w, 2, 2))
        p, u = rng.normal(size=nr * na), rng.normal(size=(nr * na, 2))
        xw = 0.04 * np.stack([np.cos(th_w), np.sin(th_w)], -1)
    else:
        src = dict(np.load(mirror_of))
        xw = src["x_wall"] * [1.0, -1.0]
        F = src["F"] * [1.0, -1.0]
        # the circle points of the mirror run sit at the same angles; its values are the scene's at -angle
        flip = np.arange(na)[::-1]
        p = src["p_fluid"].reshape(nr, na)[:, flip].ravel()
        u = (src["u_fluid"].reshape(nr, na, 2)[:, flip] * [1.0, -1.0]).reshape(-1, 2)
    np.savez(path, x_wall=xw, center=np.zeros(2), R=0.05, dx=0.01, theta=theta, radii=0.05 + 0.01 * np.arange(1, 4),
             F=F, p_fluid=p, u_fluid=u, n=10, t_from=3.0, t_to=4.0)


def test_the_mirror_run_reflected_is_the_scene(bench, tmp_path):
    pr = bench("cylinder_channel_2d_profile")
    rng = np.random.default_rng(11)
    _fake_profile(tmp_path / "s.npz", rng)
    _fake_profile(tmp_path / "m.npz", rng, mirror_of=tmp_path / "s.npz")
    s, m = pr.load_sph(tmp_path / "s.npz"), pr.load_sph(tmp_path / "m.npz", mirror=True)
    edges = pr.sectors(30.0)
    # the wall particles' forces by sector: identical (the mirror's angles and y components are flipped back)
    assert np.allclose(pr._bin(s["th"], s["F"], edges), pr._bin(m["th"], m["F"], edges), atol=1e-12)
    assert np.allclose(s["ang"], m["ang"]) and np.allclose(s["p"], m["p"]) and np.allclose(s["u"], m["u"])
    # a mirror that is not reflected back gives the opposite lift
    raw = pr.load_sph(tmp_path / "m.npz")
    assert np.isclose(raw["F"][:, :, 1].sum(), -s["F"][:, :, 1].sum())


def test_sectors_conserve_the_force(bench):
    pr = bench("cylinder_channel_2d_profile")
    rng = np.random.default_rng(2)
    th = rng.uniform(-np.pi, np.pi, 500)
    th[:3] = [-np.pi, np.pi, 0.0]  # the ends of the range and a sector edge
    v = rng.normal(size=(500, 2, 2))
    for width in (15.0, 30.0, 90.0):
        b = pr._bin(th, v, pr.sectors(width))
        assert b.shape == (int(round(360 / width)), 2, 2)
        assert np.allclose(b.sum(0), v.sum(0), atol=1e-12)
    # a value on an edge counts half to each side, so a particle at -90 degrees and its image at +90 fall into
    # mirror-image sectors (the sector [a, b) and [-b, -a)); -180 and +180 are the same point
    edges = pr.sectors(30.0)
    n = len(edges) - 1
    for deg in (-90.0, -60.0, -30.0, 0.0, 180.0):
        lo = pr._bin(np.radians([deg]), np.ones(1), edges)
        hi = pr._bin(np.radians([-deg]), np.ones(1), edges)
        assert np.isclose(lo.sum(), 1.0) and lo.max() == 0.5
        assert np.allclose(lo, hi[::-1])
    inside = pr._bin(np.radians([-100.0]), np.ones(1), edges)
    assert inside[int((np.radians(-100.0) - edges[0]) // np.radians(30.0))] == 1.0 and inside.sum() == 1.0
    assert n == 12


def test_each_wall_particles_force_sums_to_the_body_force(bench):
    """body_parts(per_particle=True) on a coarse cylinder scene after some steps: the per-particle pressure and
    viscous forces add up to the totals, and the totals match the wall's own recorded force."""
    bud = bench("cylinder_channel_2d_budget")
    from sphframe.analysis.forces import solid_walls
    from sphframe.scenario.build import build_from_file

    sim = build_from_file(str(ROOT / "scenarios" / "cylinder_channel_2d.yaml"),
                          ["particles.0.initial_condition.spacing=0.0205", "kernel.h=0.0205",
                           "domain.bounds=[[-0.07,0.8],[0.0,0.41]]",
                           "particles.0.initial_condition.region.of.0.upper=[0.8,0.41]",
                           "boundaries.0.outlet.position=0.6"])
    wall = solid_walls(sim)["cylinder"]
    visc = next(t for t in sim.terms if t.name == "morris_viscosity")
    got = {}
    orig = wall.after_evaluate

    def hooked(s):
        if got.get("want"):
            got["parts"] = bud.body_parts(s, wall, float(visc.params.nu), float(visc.params.eta), per_particle=True)
            got["want"] = False
        orig(s)

    wall.after_evaluate = hooked
    sim.initialise()
    sim.run(end_time=1.0, max_steps=60)
    got["want"] = True
    sim.run(end_time=1.0, max_steps=1)
    Fp, Fv, G, pm, each = got["parts"]
    assert each.shape == (wall.count, 2, 2)
    assert np.abs(each).sum() > 0
    assert np.allclose(each[:, 0].sum(0), Fp, rtol=1e-12, atol=1e-15)
    assert np.allclose(each[:, 1].sum(0), Fv, rtol=1e-12, atol=1e-15)
    # the recorded wall force (from the pair loop's accelerations) is the same pressure + viscous sum
    assert np.allclose(Fp + Fv, wall.force, rtol=1e-6, atol=1e-9 * np.abs(wall.force).max())


def test_circle_momentum_balance_of_known_fields(bench):
    """circle_momentum on fields with closed-form circle integrals (72 points a circle, exact for these
    trigonometric polynomials): p = a y gives -oint p n ds = (0, -a pi r^2); u = (c y, d) with rho = 1 gives the
    flux -oint rho u (u.n) ds = (-pi c d r^2, 0); a constant velocity gradient has no net viscous force."""
    bud = bench("cylinder_channel_2d_budget")
    na, radii = 72, np.array([0.06, 0.07])
    theta = (np.arange(na) + 0.5) * 2 * np.pi / na - np.pi
    pts = np.stack([np.cos(theta), np.sin(theta)], -1)[None] * radii[:, None, None]     # centred at 0
    x, y = pts[..., 0].ravel(), pts[..., 1].ravel()
    a, c, d, nu = 0.7, 1.3, -0.4, 0.01
    prof = dict(radii=radii, theta=theta, nu=nu)
    u = np.stack([c * y, np.full_like(y, d)], -1)
    gu = np.zeros((len(x), 2, 2))
    gu[:, 0, 1] = c
    out = bud.circle_momentum(prof, u, a * y, np.ones_like(x), gu)
    for k, r in enumerate(radii):
        assert np.allclose(out[k, 0], [-np.pi * c * d * r**2, 0.0], atol=1e-13)
        assert np.allclose(out[k, 1], [0.0, -a * np.pi * r**2], atol=1e-13)
        assert np.allclose(out[k, 2], 0.0, atol=1e-13)


def test_force_functional_puts_every_field_back_and_reads_a_uniform_pressure_as_G(tmp_path, bench):
    """cylinder_channel_2d_force_functional.Functional (budget --functional): on fluid at rest with a uniform
    pressure P (u = 0, p = P - p0), the force sums on the wall are P G (G the uniform-pressure sum) and no viscous
    force, the logged mean pressure around the body is P (so the gauged sum reads zero); and every field the sample touched is back, bit for bit, after it."""
    from sphframe.analysis.forces import solid_walls
    from sphframe.scenario.build import build_from_file

    ff, bud = bench("cylinder_channel_2d_force_functional"), bench("cylinder_channel_2d_budget")
    sim = build_from_file(str(ROOT / "scenarios" / "cylinder_channel_2d.yaml"),
                          ["domain.bounds=[[-0.07,0.6],[0.0,0.41]]", "particles.0.initial_condition.region.of.0.upper=[0.6,0.41]",
                           "boundaries.0.outlet.position=0.45"])
    sim.initialise()
    sim.run(max_steps=3)
    wall = solid_walls(sim)["cylinder"]
    P, p0 = 0.37, 0.1
    func = ff.Functional(sim, wall, 1e-3, 0.1, str(tmp_path / "f.log"), p0=p0,
                         evaluate=lambda pts: (np.zeros_like(pts), np.full(pts.shape[1], P - p0)))
    wall.prepare(sim, ("v", "p", "rho", "c"))
    parts = bud.body_parts(sim, wall, 1e-3, 0.1)
    before = {k: sim.fields[k].copy() for k in sim.fields}
    row = func.sample(sim, parts)
    for k, v in before.items():
        assert np.array_equal(sim.fields[k], v), k
    G = np.array(row[5:7])
    assert np.allclose(row[1:3], P * G, rtol=1e-9, atol=1e-12), (row[1:3], P * G)
    assert np.allclose(row[3:5], 0.0, atol=1e-14)
    assert np.allclose(row[7:13], [*bud._coef(parts[0]), *bud._coef(parts[1]), *bud._coef(parts[2])])
    assert row[14] == parts[3]
    # the mean pressure around the body is P, so the gauged sum (p less that mean) reads no force
    assert abs(row[13] - P) < 1e-12
    assert np.allclose(np.array(row[1:3]) - row[13] * G, 0.0, atol=1e-12)
    assert len(open(tmp_path / "f.log").read().splitlines()) == 2


def test_volumes_of_a_full_lattice_match_the_slabs_and_follow_the_density(bench):
    """budget.volumes: a lattice of spacing 0.01 filling the channel's height, m = rho0 dx^2: the slabs' volume
    sums equal their areas when rho = rho0 and are 2 % above them when rho = rho0 / 1.02; walls do not count."""
    bud = bench("cylinder_channel_2d_budget")
    dx = 0.01
    gx, gy = np.arange(-0.04, 2.0, dx) + dx / 2, np.arange(0.0, 0.41, dx) + dx / 2
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    x = np.column_stack([X.ravel(), Y.ravel()])
    wall = np.column_stack([gx, np.full(len(gx), -dx / 2)])
    x = np.vstack([x, wall])
    fluid = np.arange(len(x)) < X.size
    m = np.full(len(x), dx * dx)
    for scale, expect in ((1.0, 0.0), (1.02, 0.02)):
        rho = np.where(fluid, 1.0 / scale, 1.0)
        v = bud.volumes(x, m, rho, fluid)
        assert set(v) == set(bud.VOLUME_SLABS)
        assert np.allclose(list(v.values()), expect, atol=1e-9), v
