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
* the pressure force on the circle R + k dx, -oint p n ds from the fluid's p there (the pressure part of the
  force on the body if the body reached out to that circle): whether the SPH pressure field itself, not only its
  sum on the wall particles, carries the FEM's lift;
* where the budget kept it, the force from the momentum balance on each circle (flux, pressure and viscous parts;
  in steady flow the force on the body), against the FEM's force on the body;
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
    cv = None
    if "cv" in z:  # the momentum balance on the circles (circle, part, xy); absent from files written before it
        cv = _coef(z["cv"]).copy()
        if mirror:
            cv[..., 1] *= -1
    return dict(th=th, F=F, ang=ang, p=p, u=u, n=int(z["n"]), t=(float(z["t_from"]), float(z["t_to"])), cv=cv)


def circle_force(ang, p, r):
    """-(2 / (rho U^2 D)) oint p n ds on the circle of radius r, p at the evenly spaced angles ``ang``."""
    dth = 2 * np.pi / len(ang)
    return -_coef(np.array([np.sum(p * np.cos(ang)), np.sum(p * np.sin(ang))]) * r * dth)


def sector_normal(edges, R):
    """oint n ds over each sector of the circle of radius R, n into the body (the fluid's outward normal)."""
    a, b = edges[:-1], edges[1:]
    return np.stack([-R * (np.sin(b) - np.sin(a)), R * (np.cos(b) - np.cos(a))], axis=1)


def sectors(width):
    """The sector edges, -180 to 180 degrees in steps of ``width``, in radians."""
    return np.radians(np.arange(-180.0, 180.0 + 1e-9, width))


def _bin(theta, values, edges):
    """Sum ``values`` by the sector of ``theta``; a value on an edge (to 1e-9 of the sector width) counts half
    to each side, so that a particle at -90 degrees and its mirror image at +90 fall into mirror sectors."""
    n = len(edges) - 1
    w = edges[1] - edges[0]
    f = (np.asarray(theta) - edges[0]) / w
    near = np.abs(f - np.round(f)) < 1e-9
    lo = np.where(near, np.round(f) - 1, np.floor(f)).astype(int) % n
    hi = np.where(near, np.round(f), np.floor(f)).astype(int) % n
    out = np.zeros((n,) + values.shape[1:])
    np.add.at(out, lo, 0.5 * values)
    np.add.at(out, hi, 0.5 * values)
    return out


def report(scene, fem, width, mirror=None):
    edges = sectors(width)
    runs = [scene] + ([mirror] if mirror else [])
    sph = np.mean([_bin(r["th"], r["F"], edges) for r in runs], axis=0)        # (sector, part, xy)
    fe = np.stack([_bin(fem["theta"], fem["Fp"].T, edges), _bin(fem["theta"], fem["Fv"].T, edges)], axis=1)
    # the two pressures differ by a constant (SPH's background pressure and compressed fluid, FEM's outlet gauge):
    # the FEM's sector forces with its p raised by that constant (on the circles R + k dx), which moves each
    # sector's pressure force by dp oint_sector n ds and leaves the total unchanged
    dp = float(np.mean([np.mean(r["p"]) for r in runs]) - np.mean(fem["p_circ"]))
    fe[:, 0, :] += _coef(dp * sector_normal(edges, float(fem["R"])))
    lab = "the pair" if mirror else "the scene"
    spans = ", ".join("[%.2f, %.2f]" % r["t"] for r in runs)
    print(f"FEM's pressure raised by {dp:.5f}, the difference of the two mean pressures on the circles R + k dx")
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
    print("the pressure force on the circle R + k dx, -(2 / (rho U^2 D)) oint p n ds (the fluid's p there; on the "
          "body it would be the pressure part): c_D,p and c_L,p, SPH against FEM")
    for k in range(scene["p"].shape[0]):
        r_k = float(fem["radii"][k])
        cs = np.mean([circle_force(r["ang"], r["p"][k], r_k) for r in runs], axis=0)
        cf = circle_force(fem["ang"], fem["p_circ"][k], r_k)
        print(f"  R + {k + 1} dx (r = {r_k:.4f}): c_D,p {cs[0]:.4f} / {cf[0]:.4f}   c_L,p {cs[1]:+.5f} / {cf[1]:+.5f}")
    if all(r["cv"] is not None for r in runs):
        cv = np.mean([r["cv"] for r in runs], axis=0)
        body = fe.sum(axis=(0, 1))
        print("the force from the momentum balance on the circle R + k dx (steady flow), by parts flux / pressure / "
              "viscous, against the FEM's force on the body by its surface integrals "
              f"(c_D {body[0]:.4f}, c_L {body[1]:+.5f})")
        for k in range(cv.shape[0]):
            t = cv[k].sum(0)
            print(f"  R + {k + 1} dx: c_D {t[0]:.4f} ({cv[k, 0, 0]:.4f} / {cv[k, 1, 0]:.4f} / {cv[k, 2, 0]:.4f})   "
                  f"c_L {t[1]:+.5f} ({cv[k, 0, 1]:+.5f} / {cv[k, 1, 1]:+.5f} / {cv[k, 2, 1]:+.5f})")
    print("pressure on the circles R + k dx less its mean round the circle (SPH, FEM) and the speed |u| (SPH, FEM), "
          "by sector")
    for k in range(scene["p"].shape[0]):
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
