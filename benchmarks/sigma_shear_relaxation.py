"""Does the seed model's bulk liquid hold a static shear stress?  (docs/reproduction.md, "Surface tension":
the factor ~2 between the n = 2 oscillation's sigma and the Laplace / slab sigma.)

A periodic box of the bulk liquid with the seed's physics (scenarios/drop_formation.yaml: Wendland C2 support 3,
cohesion support 6, eta = 1, zeta = 0.1, kappa = 5, artificial stress eps = 0.3 dissipative, dp = 0.75), at the
drop interior's state (lattice spacing 0.7372, rho = 1.84, T = 0.31, p > 0), is started

  * once from a square lattice (control), and
  * once from the same lattice given an area-preserving pure shear: spacing s (1 + e) along x, s / (1 + e) along y
    (the box likewise),

both with the same small random jitter (5 % of the spacing) so that the particles can rearrange.  The mean
pressure tensor of the box, P = sum_i [m v v + 1/2 sum_j r_ij F_ij] / area, is rebuilt from the scheme's own
pair forces (sphframe.analysis.pressure_tensor.pair_forces) every `every` time units.  A solid keeps the
anisotropy P_xx - P_yy = -4 G e of its shear modulus G; a liquid relaxes it to 0 in a Maxwell time.  So

    G(t) = -(P_xx - P_yy)(t) / (4 e)      (minus the control's, which should be ~0)

is printed against t: G(0) is the affine (Born) modulus, G(t -> late) the relaxed, static one.  Compare the
relaxation time with the n = 2 period (60-110 for R = 12-19).

    python benchmarks/sigma_shear_relaxation.py [--strain 0.05] [--end 60] [--every 2] [--n 24] [--out table.md]
"""
from __future__ import annotations

import argparse
import pathlib

import numpy as np

from sphframe.analysis import pressure_tensor as pt
from sphframe.scenario.build import build_from_file

ROOT = pathlib.Path(__file__).resolve().parents[1]
DROP = ROOT / "scenarios" / "drop_formation.yaml"


def box(n, s, e, T, jitter, seed=1):
    sx, sy = s * (1 + e), s / (1 + e)
    Lx, Ly = n * sx, n * sy
    over = [f"domain.bounds=[[0.0, {Lx!r}], [0.0, {Ly!r}]]",
            "boundaries=[{name: periodic, axes: [x, y]}]",
            f"particles.0.initial_condition.lower=[0.0, 0.0]",
            f"particles.0.initial_condition.upper=[{Lx!r}, {Ly!r}]",
            "particles.0.initial_condition.center=null", "particles.0.initial_condition.side=null",
            f"particles.0.initial_condition.n_per_side=[{n}, {n}]",
            "particles.0.initial_condition.placement=cell_centred",
            f"particles.0.initial_condition.temperature={T}",
            f"particles.0.initial_condition.jitter={jitter}", f"particles.0.initial_condition.seed={seed}",
            "terms.4.dp=0.75"]
    return build_from_file(DROP, over), Lx * Ly


def tensor(sim, area):
    pf = pt.pair_forces(sim)
    P = pt.particle_virial(pf).sum(0) / area
    return P


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--strain", type=float, default=0.05)
    ap.add_argument("--end", type=float, default=60.0)
    ap.add_argument("--every", type=float, default=2.0)
    ap.add_argument("--n", type=int, default=24)
    ap.add_argument("--spacing", type=float, default=0.7372)
    ap.add_argument("--temperature", type=float, default=0.31)
    ap.add_argument("--jitter", type=float, default=0.05)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    e = a.strain
    runs = {"control": box(a.n, a.spacing, 0.0, a.temperature, a.jitter),
            "sheared": box(a.n, a.spacing, e, a.temperature, a.jitter)}
    rows = []
    t = 0.0
    while True:
        row = [t]
        for name, (sim, area) in runs.items():
            P = tensor(sim, area)
            row += [0.5 * np.trace(P), P[0, 0] - P[1, 1], P[0, 1], float(sim.fields["T"].mean())]
        rows.append(row)
        gc, gs = -row[2] / (4 * e), -row[6] / (4 * e)
        print(f"t = {t:6.1f}: p = {row[1]:.4f} / {row[5]:.4f}, Pxx - Pyy = {row[2]:+.5f} (control) {row[6]:+.5f} (sheared), "
              f"G = {gs - gc:+.4f}, T = {row[4]:.3f} / {row[8]:.3f}", flush=True)
        if t >= a.end - 1e-9:
            break
        t = min(a.end, t + a.every)
        for sim, _ in runs.values():
            sim.run(end_time=t)
    lines = [f"Periodic bulk box, {a.n} x {a.n} particles, spacing {a.spacing} (pure shear e = {e}), T0 = {a.temperature}, "
             f"jitter {a.jitter}; G = -[(Pxx - Pyy)_sheared - (Pxx - Pyy)_control] / (4 e)", "",
             "| t | p (control) | p (sheared) | Pxx - Pyy (control) | Pxx - Pyy (sheared) | G(t) | T (sheared) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r[0]:g} | {r[1]:.4f} | {r[5]:.4f} | {r[2]:+.5f} | {r[6]:+.5f} | {-(r[6] - r[2]) / (4 * e):+.4f} | {r[8]:.3f} |")
    text = "\n".join(lines)
    print(text)
    if a.out:
        pathlib.Path(a.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
