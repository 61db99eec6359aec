"""Schäfer & Turek (1996) 2D-1: where on the cylinder the SPH force differs from the finite-element one.

    python benchmarks/cylinder_channel_2d_profile.py SCENE.npz [--mirror MIRROR.npz] --fem FEM.npz [--sector 30]

``SCENE.npz`` (and its mirror image's) from ``cylinder_channel_2d_budget.py --profile``: the time means of each
wall particle's pressure and viscous force and of the fluid's p and u on the circles R + (1, 2, 3) dx;
``FEM.npz`` from ``cylinder_channel_2d_fem.py --profile`` (the same dx).  The mirror's data are reflected into
the scene's frame (angle -> -angle, y components -> -y) and averaged with the scene's, as the antithetic pair
of ``cylinder_channel_2d_lift_error.py``.  Printed, by sectors of ``--sector`` degrees (0 = downstream, angles
counter-clockwise, so -90 is the cylinder's bottom, the side of the narrower gap):

* the pressure and viscous force coefficients on the sector, 2 F / (rho U^2 D) (U = 0.2, D = 0.1), SPH (by the
  angle of the wall particle that takes the pair force) against FEM (by the angle of the surface point), and
  their sums over the whole cylinder;
* the pressure on the circle R + k dx, less its mean around that circle, SPH (first-order least squares from
  the fluid) against FEM, and the speed |u| there.

The SPH sector sums smear the force over the kernel's support (about 3 h / R radians); the totals do not.
"""
from __future__ import annotations

import argparse

import numpy as np

U0, D0 = 0.2, 0.1


def _coef(F):
    return 2.0 * np.asarray(F) / (U0**2 * D0)


def load_sph(path, mirror=False):
    """Wall-particle angles, their (pressure, viscous) force coefficients (n, 2, 2), circle angles and the
    fluid's p (3, n) and u (3, n, 2); a mirror run reflected into the scene's frame."""
    z = np.load(path)
    d = z["x_wall"] - z["center"][None, :]
    th = np.arctan2(d[:, 1], d[:, 0])
    F = _coef(z["F"]).copy()
    nr = len(z["radii"])
    ang = z["theta"]
    p = z["p_fluid"].reshape(nr, -1)
    u = z["u_fluid"].reshape(nr, -1, 2).copy()
    if mirror:
        th, ang = -th, -ang
        F[:, :, 1] *= -1
        u[:, :, 1] *= -1
        order = np.argsort(ang)
        ang, p, u = ang[order], p[:, order], u[:, order]
    return dict(th=th, F=F, ang=ang, p=p, u=u, n=int(z["n"]), t=(float(z["t_from"]), float(z["t_to"])),
                dx=float(z["dx"]))


def sectors(width):
    edges = np.radians(np.arange(-180.0, 180.0 + 1e-9, width))
    return edges


def _bin(theta, values, edges):
    k = np.clip(np.digitize(theta, edges) - 1, 0, len(edges) - 2)
    out = np.zeros((len(edges) - 1,) + values.shape[1:])
    np.add.at(out, k, values)
    return out


def report(scene, fem, width, mirror=None):
    edges = sectors(width)
    runs = [scene] + ([mirror] if mirror else [])
    sph = np.mean([_bin(r["th"], r["F"], edges) for r in runs], axis=0)        # (sector, part, xy)
    fe = np.stack([_bin(fem["theta"], fem["Fp"].T, edges), _bin(fem["theta"], fem["Fv"].T, edges)], axis=1)
    lab = "the pair" if mirror else "the scene"
    spans = ", ".join("[%.2f, %.2f]" % r["t"] for r in runs)
    print(f"SPH ({lab}; samples {', '.join(str(r['n']) for r in runs)}, t in {spans}) against FEM; "
          "force coefficients by sector")
    print(f"{'sector':>12} | {'cDp SPH':>9} {'FEM':>9} | {'cDv SPH':>9} {'FEM':>9} | {'cLp SPH':>9} {'FEM':>9} | "
          f"{'cLv SPH':>9} {'FEM':>9}")
    for s in range(len(edges) - 1):
        a, b = np.degrees(edges[s]), np.degrees(edges[s + 1])
        print(f"{a:5.0f}..{b:4.0f} | {sph[s, 0, 0]:9.4f} {fe[s, 0, 0]:9.4f} | {sph[s, 1, 0]:9.4f} {fe[s, 1, 0]:9.4f} | "
              f"{sph[s, 0, 1]:9.5f} {fe[s, 0, 1]:9.5f} | {sph[s, 1, 1]:9.5f} {fe[s, 1, 1]:9.5f}")
    tot, ftot = sph.sum(0), fe.sum(0)
    print(f"{'total':>12} | {tot[0, 0]:9.4f} {ftot[0, 0]:9.4f} | {tot[1, 0]:9.4f} {ftot[1, 0]:9.4f} | "
          f"{tot[0, 1]:9.5f} {ftot[0, 1]:9.5f} | {tot[1, 1]:9.5f} {ftot[1, 1]:9.5f}")
    ns = len(edges) - 1
    print("the lift by mirror-image pairs of sectors (the sector below the axis and its image above; the lift of a "
          "symmetric flow cancels in each pair)")
    for s in range(ns // 2):
        m = ns - 1 - s
        a, b = np.degrees(edges[s]), np.degrees(edges[s + 1])
        print(f"  {a:5.0f}..{b:4.0f} with {-b:4.0f}..{-a:4.0f}: cLp SPH {sph[s, 0, 1] + sph[m, 0, 1]:+.5f} FEM "
              f"{fe[s, 0, 1] + fe[m, 0, 1]:+.5f}   cLv SPH {sph[s, 1, 1] + sph[m, 1, 1]:+.5f} FEM "
              f"{fe[s, 1, 1] + fe[m, 1, 1]:+.5f}")
    print("pressure on the circles R + k dx less its mean round the circle (SPH, FEM) and the speed |u| (SPH, FEM), "
          "by sector")
    nr = scene["p"].shape[0]
    for k in range(nr):
        ps = np.mean([r["p"][k] - r["p"][k].mean() for r in runs], axis=0)
        us = np.mean([np.hypot(*r["u"][k].T) for r in runs], axis=0)
        pf = fem["p_circ"][k] - fem["p_circ"][k].mean()
        uf = np.hypot(fem["u_circ"][0, k], fem["u_circ"][1, k])
        cnt_s = np.maximum(_bin(scene["ang"], np.ones_like(ps), edges), 1)
        cnt_f = np.maximum(_bin(fem["ang"], np.ones_like(pf), edges), 1)
        bs, bf = _bin(scene["ang"], ps, edges) / cnt_s, _bin(fem["ang"], pf, edges) / cnt_f
        vs, vf = _bin(scene["ang"], us, edges) / cnt_s, _bin(fem["ang"], uf, edges) / cnt_f
        print(f"  R + {k + 1} dx:  " + "  ".join(f"{np.degrees(edges[s]):4.0f}: {bs[s]:+.4f}/{bf[s]:+.4f} "
                                                f"{vs[s]:.3f}/{vf[s]:.3f}" for s in range(len(edges) - 1)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--mirror")
    ap.add_argument("--fem", required=True)
    ap.add_argument("--sector", type=float, default=30.0)
    a = ap.parse_args(argv)
    fem = dict(np.load(a.fem))
    report(load_sph(a.scene), fem, a.sector, load_sph(a.mirror, mirror=True) if a.mirror else None)


if __name__ == "__main__":
    main()
