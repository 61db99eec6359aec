"""Numbers of the surface-tension study (docs/reproduction.md, "Surface tension"): run after
benchmarks/sigma_study.sh.  Each part prints one table; all use sphframe.analysis.pressure_tensor.

    python benchmarks/sigma_analysis.py slab RUNS/slab.nc 40 85        # sigma(t) of a slab, by term
    python benchmarks/sigma_analysis.py drop RUNS/n44.nc 100           # p_in (EOS and mechanical), p R
    python benchmarks/sigma_analysis.py shear RUNS/n44.nc              # affine moduli of a drop's interior
"""
from __future__ import annotations

import sys

import numpy as np
import xarray as xr

from sphframe.analysis import pressure_tensor as pt
from sphframe.analysis.drops import centre_of_mass, equivalent_radius


def slab(path, t0, t1):
    ds = xr.open_dataset(path)
    t = ds.time.values
    frames = [k for k in range(len(t)) if t0 <= t[k] <= t1]

    def one(pf, k):
        r = pt.slab_surface_tension(pf)
        T = ds["T"].isel(time=k).values
        return t[k], r, float(T.min()), float(np.median(T))

    rows = pt.over_frames(ds, one, frames)
    labels = list(rows[0][1]["by_term"])
    print(f"{'t':>6} {'sigma':>7} " + " ".join(f"{lab.split(':')[1][:14]:>14}" for lab in labels) + f" {'m v v':>7} {'T_min':>6} {'T_med':>6}")
    for tk, r, tmin, tmed in rows:
        print(f"{tk:6.1f} {r['sigma']:7.3f} " + " ".join(f"{r['by_term'][lab]:14.3f}" for lab in labels)
              + f" {r['kinetic']:7.3f} {tmin:6.3f} {tmed:6.3f}")
    b = pt.block_mean([r["sigma"] for _, r, _, _ in rows])
    print(f"sigma = {b['mean']:.3f} +- {b['error']:.3f} (block s.e., {b['n']} frames; std {b['std']:.3f})")


def shear(path, frame=-1, delta=2e-3):
    """Affine (Born) moduli of the drop's interior from the pair forces: shear x += g (y - y_c) and
    dilation x -> (1 + e) x, each by +-delta about the stored frame, velocities set to zero.
    G = -d<P_xy>/dg, K = -d<p>/d(ln V) with <.> the virial pressure of the particles deeper than H
    (an upper bound on the relaxed, static moduli: the particles are not let relax)."""
    ds = xr.open_dataset(path)
    sim = pt.simulation_at(ds, frame)
    x0 = sim.fields["x"].copy()
    sim.fields["v"][:] = 0.0
    m = sim.fields["m"]
    c = centre_of_mass(x0, m)
    pf0 = pt.pair_forces(sim)
    R = equivalent_radius(m, pf0.rho, 2)
    inner = np.linalg.norm(x0 - c, axis=1) < R - 6.0   # deeper than H

    def mean_P(x):
        sim.fields["x"][...] = x
        pf = pt.pair_forces(sim)
        W = pt.particle_virial(pf, kinetic=False)[inner].sum(0)
        vol = np.sum(m[inner] / pf.rho[inner])
        return W / vol

    d = x0 - c
    Pp = mean_P(x0 + delta * np.stack([d[:, 1], 0 * d[:, 1]], 1))
    Pm = mean_P(x0 - delta * np.stack([d[:, 1], 0 * d[:, 1]], 1))
    G = -(0.5 * (Pp[0, 1] + Pp[1, 0]) - 0.5 * (Pm[0, 1] + Pm[1, 0])) / (2 * delta)
    Pe = mean_P(c + (1 + delta) * d)
    Pc = mean_P(c + (1 - delta) * d)
    K = -(np.trace(Pe) / 2 - np.trace(Pc) / 2) / (2 * 2 * delta)   # ln V changes by 2 ln(1 + e) in 2D
    P0 = mean_P(x0)
    rho = float(np.median(pf0.rho[inner]))
    print(f"{path}: t = {float(ds.time.values[frame]):g}, R = {R:.3f}, {int(inner.sum())} interior particles, rho = {rho:.4f}")
    print(f"  interior virial pressure p = {np.trace(P0) / 2:.4f}, P_xy = {P0[0, 1]:.2e}")
    print(f"  affine shear modulus G = {G:.4g}  (shear wave c_t = sqrt(G/rho) = {np.sqrt(max(G, 0) / rho):.4g})")
    print(f"  affine bulk modulus  K = {K:.4g}  (c = sqrt(K/rho) = {np.sqrt(max(K, 0) / rho):.4g})")


def drop(path, t0, every=2):
    """Interior pressure of a drop, t >= t0: equation of state (mean p + p_coh deeper than 2H, as
    ``sphframe surface-tension``) and mechanical (method of planes through the centre, chord
    |t| < R - 2H), and p R."""
    import sphframe.analysis.accessor  # noqa: F401

    ds = xr.open_dataset(path)
    t = ds.time.values
    sel = np.flatnonzero(t >= t0)
    ts = ds.isel(time=sel).sph.time_series()
    R = float(ts["radius_equivalent"].mean())
    half = max(R - 12.0, 0.3 * R)
    mech = pt.over_frames(ds, lambda pf, k: pt.central_mechanical_pressure(pf, centre_of_mass(pf.x, pf.m), half)["p"],
                          sel[::every])
    pe = pt.block_mean(ts["central_pressure"].values)
    pm = pt.block_mean(mech)
    print(f"{path}: t >= {t0:g}: R_eq = {R:.3f}, T = {float(ts['mean_temperature'].mean()):.4f}, "
          f"rho_c = {float(ts['central_density'].mean()):.4f}")
    print(f"  p_in (EOS)        = {pe['mean']:.4f} +- {pe['error']:.4f}   p R = {pe['mean'] * R:.3f} +- {pe['error'] * R:.3f}")
    print(f"  p_in (mechanical) = {pm['mean']:.4f} +- {pm['error']:.4f}   p R = {pm['mean'] * R:.3f} +- {pm['error'] * R:.3f}")


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "slab":
        slab(sys.argv[2], float(sys.argv[3]), float(sys.argv[4]))
    elif what == "drop":
        drop(sys.argv[2], float(sys.argv[3]))
    elif what == "shear":
        shear(sys.argv[2])
