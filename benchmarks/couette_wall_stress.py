"""The viscous stress of the fluid on a fixed convex no-slip wall, against the exact circular Couette torque.

    python benchmarks/couette_wall_stress.py [--dx 0.067] [--r1 0.5] [--r2 1.0] [--layout rings] \
        [--shifting A] [--end 3] [--from 2] [--nu 0.1] [--omega 1] [--c0 10]

Fluid between a *fixed* inner cylinder (radius R1, ``solid_wall`` with ``layout`` as the Schäfer & Turek
cylinder's, ``rings`` by default) and an outer one (R2) turning at omega (a ``solid_wall`` with ``motion:
rotation``); Tait, continuity density, Morris viscosity, quintic spline h = dx, leapfrog CFL 0.25, as
``scenarios/cylinder_channel_2d.yaml`` (particle shifting with ``--shifting A``).  Exact steady flow (Landau &
Lifshitz, Fluid Mechanics, sec. 18): u_theta = A r + B / r with A = omega R2^2 / (R2^2 - R1^2),
B = -omega R1^2 R2^2 / (R2^2 - R1^2); the torque on the inner cylinder per unit length

.. math::  T = 4 \\pi \\mu \\omega R_1^2 R_2^2 / (R_2^2 - R_1^2).

The torque of the fluid on the inner wall's particles, sum_w (x_w - c) x F_w, from the pair sums by parts
(``cylinder_channel_2d_budget.body_parts``: the viscous part, Morris with the ghost velocity, and the pressure
part, zero in the continuum) every ``--every`` steps, and its window mean over [--from, --end] against T; also
the torque that the fluid's own velocity profile carries (A r + B / r fitted to the particles 2 dx and more from
both walls: -4 pi mu B) and u_theta's error in five radial bins.  (The turning outer wall's torque is not
reported: its particles' ghost velocities are reset before this hook sees them.)
The slowest transient decays as exp(-nu pi^2 t / (R2 - R1)^2) (3.9 per unit time for the defaults), so t = 2 leaves
4e-4 of it.
"""
from __future__ import annotations

import argparse
import importlib.util
import pathlib
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def scene(a) -> str:
    box = a.r2 + 4 * a.dx
    shift = f"\n  - {{name: particle_shifting, coefficient: {a.shifting}}}" if a.shifting > 0 else ""
    return f"""sphframe: 1
name: couette_wall_stress
domain: {{dim: 2, bounds: [[{-box}, {box}], [{-box}, {box}]]}}
boundaries:
  - name: solid_wall
    group: inner
    region: {{type: circle, center: [0.0, 0.0], radius: {a.r1}}}
    layout: {a.layout}
    velocity: {a.velocity}
  - name: solid_wall
    group: outer
    region: {{type: difference, of: [{{type: box, lower: [{-box}, {-box}], upper: [{box}, {box}]}},
                                     {{type: circle, center: [0.0, 0.0], radius: {a.r2}}}]}}
    motion: {{type: rotation, center: [0.0, 0.0], omega: {a.omega}}}
    velocity: {a.velocity}
particles:
  - group: fluid
    initial_condition:
      name: fill
      region: {{type: difference, of: [{{type: circle, center: [0.0, 0.0], radius: {a.r2}}},
                                      {{type: circle, center: [0.0, 0.0], radius: {a.r1}}}]}}
      spacing: {a.dx}
      density: 1.0
kernel: {{name: quintic_spline, h: {a.dx}}}
equation_of_state: {{name: tait, rho0: 1.0, c0: {a.c0}, gamma: 7.0, p_background: {a.p_background}}}
terms:
  - {{name: continuity_density}}
  - {{name: pressure_gradient}}
  - {{name: morris_viscosity, nu: {a.nu}}}{shift}
integrator: {{name: leapfrog, dt: {{cfl: 0.25}}}}
run: {{end_time: {a.end}}}
"""


def azimuthal_profile(sim, wall, a, nbins=5):
    """The fluid's mean u_theta less the exact one in ``nbins`` radial bins across the gap (in units of
    omega R2), and the torque its own profile carries (A r + B / r fitted to the particles 2 dx and more from both
    walls: -4 pi mu B on any circle); the fluid rows are ``wall``'s."""
    fl = wall._fluid_rows
    x, v = sim.fields["x"][fl], sim.fields["v"][fl]
    r = np.hypot(x[:, 0], x[:, 1])
    ut = (x[:, 0] * v[:, 1] - x[:, 1] * v[:, 0]) / r
    A, B = exact_profile(a)
    k = np.clip(((r - a.r1) / (a.r2 - a.r1) * nbins).astype(int), 0, nbins - 1)
    d = ut - (A * r + B / r)
    inner = (r > a.r1 + 2 * a.dx) & (r < a.r2 - 2 * a.dx)
    coef = np.linalg.lstsq(np.column_stack([r[inner], 1 / r[inner]]), ut[inner], rcond=None)[0]
    bins = np.array([d[k == b].mean() for b in range(nbins)]) / (a.omega * a.r2)
    return bins, -4 * np.pi * a.nu * coef[1], coef


def pair_torques(pairs, xw):
    """The torques about the origin of the fluid's pair forces on the wall (``wall_pairs`` of the budget
    script; ``xw`` the wall particles' positions): the pressure part with the wall particle as the lever, then
    the viscous part with three levers, the wall particle, the pair's midpoint and the fluid particle.  Morris
    et al.'s viscous pair force lies along v_w - v_f, not along x_w - x_f, so a pair's torque depends on the
    lever (the pair does not conserve angular momentum): the three differ by (x_f - x_w) x F / 2 per pair.  Last,
    the viscous force's azimuthal part, sum F . e_theta(x_w), which times R1 is the torque of that force acting on
    the wall's surface (a force's reading of the wall stress, with no lever to choose)."""
    out = np.zeros(5)
    for a, _, d, fp, fv, _, _ in pairs:
        for k, X in enumerate((xw[a][None, :], xw[a][None, :] - 0.5 * d, xw[a][None, :] - d)):
            out[1 + k] += np.sum(X[:, 0] * fv[:, 1] - X[:, 1] * fv[:, 0])
        out[0] += np.sum(xw[a][0] * fp[:, 1] - xw[a][1] * fp[:, 0])
        out[4] += (xw[a][0] * fv[:, 1].sum() - xw[a][1] * fv[:, 0].sum()) / np.hypot(*xw[a])
    return out


def exact_profile(a):
    """A, B of the exact u_theta = A r + B / r (Landau & Lifshitz sec. 18)."""
    return (a.omega * a.r2**2 / (a.r2**2 - a.r1**2), -a.omega * a.r1**2 * a.r2**2 / (a.r2**2 - a.r1**2))


def effective_radii(A, B, omega):
    """The radii where the profile A r + B / r meets the walls' velocities: u = 0 at R1 (R1^2 = -B / A) and
    u = omega R2 at R2 (R2^2 = B / (omega - A)); the exact profile gives the walls' own radii."""
    return float(np.sqrt(-B / A)), float(np.sqrt(B / (omega - A)))


def exact_torque(a) -> float:
    return -4 * np.pi * a.nu * exact_profile(a)[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dx", type=float, default=0.067)
    ap.add_argument("--r1", type=float, default=0.5)
    ap.add_argument("--r2", type=float, default=1.0)
    ap.add_argument("--layout", default="rings", choices=("rings", "lattice"))
    ap.add_argument("--velocity", default="shepard", choices=("shepard", "mirror"),
                    help="the walls' velocity extrapolation (solid_wall's 'velocity')")
    ap.add_argument("--shifting", type=float, default=0.0, help="particle shifting coefficient A (0: none)")
    ap.add_argument("--nu", type=float, default=0.1)
    ap.add_argument("--omega", type=float, default=1.0)
    ap.add_argument("--c0", type=float, default=10.0)
    ap.add_argument("--p-background", dest="p_background", type=float, default=1.0)
    ap.add_argument("--end", type=float, default=3.0)
    ap.add_argument("--from", dest="lo", type=float, default=2.0)
    ap.add_argument("--every", type=int, default=5)
    ap.add_argument("--exact-field", action="store_true",
                    help="also the inner wall's torque sum on the exact profile put on the run's particles")
    a = ap.parse_args(argv)
    spec = importlib.util.spec_from_file_location("budget", ROOT / "benchmarks" / "cylinder_channel_2d_budget.py")
    bud = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bud)
    from sphframe.analysis.forces import solid_walls
    from sphframe.scenario.build import build_from_file

    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "couette.yaml"
        path.write_text(scene(a))
        sim = build_from_file(str(path))
    wall = solid_walls(sim)["inner"]
    visc = next(t for t in sim.terms if t.name == "morris_viscosity")
    rec, series, prof = {}, [], []
    orig = wall.after_evaluate

    def torque(s, w):
        """pair_torques, its last entry (the azimuthal force) times R1: five torques."""
        t = pair_torques(bud.wall_pairs(s, w, a.nu, float(visc.params.eta)), s.fields["x"][w.offset:w.offset + w.count])
        t[4] *= a.r1
        return t

    exact_sum = []

    def on_exact_field(s):
        """The inner wall's torque sum with the fluid given the exact u_theta at its particles (the wall
        extrapolating from it as in the run); every velocity put back after."""
        f, fl, sl = s.fields, wall._fluid_rows, slice(wall.offset, wall.offset + wall.count)
        keep, vtrue = (f["v"][fl].copy(), f["v"][sl].copy()), wall._v_true
        x = f["x"][fl]
        r = np.hypot(x[:, 0], x[:, 1])
        A, B = exact_profile(a)
        ut = A * r + B / r
        f["v"][fl] = np.column_stack([-ut * x[:, 1] / r, ut * x[:, 0] / r])
        wall.prepare(s, ("v",))
        t = torque(s, wall)[1:]
        f["v"][fl], f["v"][sl] = keep
        wall._v_true = vtrue
        return t

    def hooked(s):
        if rec.get("want"):
            series.append((s.time, *torque(s, wall)))
            if s.time >= a.lo:
                prof.append(azimuthal_profile(s, wall, a))
                if a.exact_field:
                    exact_sum.append(on_exact_field(s))
            rec["want"] = False
        orig(s)

    wall.after_evaluate = hooked
    t0 = time.perf_counter()
    sim.initialise()
    while sim.time < a.end * (1 - 1e-12):
        if a.every > 1:
            sim.run(end_time=a.end, max_steps=a.every - 1)
        rec["want"] = True
        sim.run(end_time=a.end, max_steps=1)
    s = np.array(series)
    w = s[:, 0] >= a.lo
    tp, tv = s[w, 1].mean(), s[w, 2].mean()
    T = exact_torque(a)
    bins = np.mean([b for b, _, _ in prof], axis=0)
    Tf = float(np.mean([tf for _, tf, _ in prof]))
    Af, Bf = np.mean([c for _, _, c in prof], axis=0)
    r1e, r2e = effective_radii(Af, Bf, a.omega)
    print(f"the fluid's torque from its own profile A r + B / r, -4 pi mu B: {Tf:.6g} ({Tf / exact_torque(a) - 1:+.4%})")
    levers = s[w, 2:6].mean(0)
    on_exact = np.mean(exact_sum, axis=0) if exact_sum else None
    print("the wall's viscous torque sum with the lever at the wall particle / the pair's midpoint / the fluid "
          "particle, and R1 times its azimuthal force: " + " / ".join(f"{v:.6g} ({v / T - 1:+.4%})" for v in levers))
    if exact_sum:
        print(f"the same on the exact profile put on the run's particles ({len(exact_sum)} samples): "
              + " / ".join(f"{v:.6g} ({v / T - 1:+.4%})" for v in on_exact))
    print(f"the no-slip radii that profile sees: R1 {r1e:.6f} ({(r1e - a.r1) / a.dx:+.3f} dx), "
          f"R2 {r2e:.6f} ({(r2e - a.r2) / a.dx:+.3f} dx)")
    print("u_theta - exact by radial bin, in units of omega R2: " + " ".join(f"{b:+.4f}" for b in bins))
    print(f"dx {a.dx} (R1/dx {a.r1 / a.dx:.2f}, h/R1 {a.dx / a.r1:.3f}) layout {a.layout} shifting {a.shifting}: "
          f"particles {sim.n}, steps {sim.step}, wall {time.perf_counter() - t0:.0f} s; torque on the inner wall over "
          f"t in [{s[w, 0][0]:.2f}, {s[w, 0][-1]:.2f}]: viscous {tv:.6g} ({tv / T - 1:+.4%} of the exact {T:.6g}), "
          f"pressure {tp:.3g} ({tp / T:+.4%}), sum {tv + tp:.6g} ({(tv + tp) / T - 1:+.4%}); "
          f"viscous sd {s[w, 2].std() / T:.4%}", flush=True)
    return dict(viscous=tv, pressure=tp, exact=T, fluid=Tf, bins=bins, n=sim.n, steps=sim.step, radii=(r1e, r2e),
                levers=tuple(float(v) for v in levers),
                on_exact=float(on_exact[0]) if exact_sum else None,
                on_exact_levers=tuple(float(v) for v in on_exact) if exact_sum else None)


if __name__ == "__main__":
    main()
