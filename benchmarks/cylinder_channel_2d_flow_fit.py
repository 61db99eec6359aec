"""Which steady flow does an SPH state of the cylinder benchmark look like?  Its velocities against the finite-element
solutions, particle by particle.

    python benchmarks/cylinder_channel_2d_flow_fit.py STATE.npz [STATE.npz ...] [--dx DX] [--slip-dx 0.085] [--h 0.0025]

STATE: a state saved by ``cylinder_channel_2d_budget.py --save`` (or ``--save-every``); the mirror scene (the
cylinder at y = 0.21) is recognised from the cylinder's rows.  The FEM (``cylinder_channel_2d_fem.py``, extra
``reference``; element size ``--h``) is solved for the scene's nominal parameters (u0) and for four changed ones,
and the SPH velocities v of the fluid particles are fitted, by least squares over a region, as

    v - u0 = a u0 + s (u_nu - u0) + q (u_slip - u0) + k (u_off - u0)

u_nu: nu + 5 %; u_slip: a Navier slip length ``--slip-dx`` spacings on the cylinder; u_off: the cylinder 0.001
nearer the channel's middle (the FEM's c_L -20 %).  So a is a change of the overall speed, s DNU the relative
change of an effective viscosity (5 % x s), q the share of that slip, k the share of that asymmetry change (the
lift's factor about 1 - 0.2 k, by the FEM's response).  Printed for each region with the standard errors of the
fit (the residual's scatter; one snapshot, so not the sample-to-sample scatter), and the first layers' tangential
speed against the FEM's on the cylinder's front shoulders (30-90 degrees from the front stagnation point), layer
by layer.  docs/engineering.md, "The flow around the body against the FEM, and the shifting's momentum near the
wall" (session 16).
"""
from __future__ import annotations

import argparse
import importlib.util
import pathlib
import types

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
R, CX, H = 0.05, 0.2, 0.41
DNU, OFFSET = 0.05, 0.001
MODES = ("a", "s", "q", "k")


def _fem():
    spec = importlib.util.spec_from_file_location("cylinder_channel_2d_fem", ROOT / "benchmarks" / "cylinder_channel_2d_fem.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class Solutions:
    """The FEM velocity fields by (y_c, nu, slip), each solved once."""

    def __init__(self, h=0.0025, hfar=0.025, nu=1e-3, um=0.3):
        self.fem, self.h, self.hfar, self.nu, self.um, self.cache, self.forces = _fem(), h, hfar, nu, um, {}, {}

    def key(self, yc, nu=None, slip=0.0):
        return (round(yc, 6), nu or self.nu, slip)

    def u(self, pts, yc, nu=None, slip=0.0):
        key = self.key(yc, nu, slip)
        if key not in self.cache:
            args = types.SimpleNamespace(h=self.h, hfar=self.hfar, order=2, radius=R, cx=CX, yc=yc, height=H,
                                         nu=key[1], um=self.um, profile=None, dx=0.0067, keep=True, slip=slip)
            res = self.fem.solve(args)
            self.cache[key] = res.pop("evaluator")
            self.forces[key] = np.array([res["cD"], res["cL"]])
            print(f"  FEM y_c {yc:g} nu {key[1]:g} slip {slip:g}: c_D {res['cD']:.5f} c_L {res['cL']:.6f}", flush=True)
        return self.cache[key](pts)[0]


def fit(y, modes):
    """Least squares y = M c with the columns ``modes``; returns c, their standard errors and the residual's rms."""
    M = np.stack([m.ravel() for m in modes], 1)
    c, *_ = np.linalg.lstsq(M, y.ravel(), rcond=None)
    r = y.ravel() - M @ c
    cov = np.linalg.inv(M.T @ M) * (r @ r) / max(r.size - M.shape[1], 1)
    return c, np.sqrt(np.diag(cov)), float(np.sqrt(np.mean(r**2)))


def regions(x, fluid, c, dx):
    rr = np.linalg.norm(x - c, axis=1)
    away = fluid & (rr > R + 2 * dx)
    return {
        "x in [0.05, 0.6], r > R + 2dx": away & (x[:, 0] > 0.05) & (x[:, 0] < 0.6),
        "ring R + 2dx .. R + 12dx": away & (rr < R + 12 * dx),
        "wake x in [0.25, 0.6]": away & (x[:, 0] > 0.25) & (x[:, 0] < 0.6),
        "gaps x in [0.15, 0.25]": away & (x[:, 0] > 0.15) & (x[:, 0] < 0.25),
    }


def implied_forces(sol, yc, cf, slip, toward):
    """The FEM's (c_D, c_L) moved by the fitted modes, linearly: c0 + s dc_nu + q dc_slip + k dc_off (the
    flow the velocities look like, its force; the overall speed change a is left out, |a| <~ 0.005 here),
    with the lift in the scene's sign (the mirror's flipped)."""
    f0 = sol.forces[sol.key(yc)]
    d = [sol.forces[sol.key(yc, nu=sol.nu * (1 + DNU))] - f0, sol.forces[sol.key(yc, slip=slip)] - f0,
         sol.forces[sol.key(yc + toward)] - f0]
    c = f0 + cf[1] * d[0] + cf[2] * d[1] + cf[3] * d[2]
    return np.array([c[0], c[1] if toward > 0 else -c[1]])


def load_state(path, dx=None):
    z = np.load(path)
    x, v = z["x"], z["v"]
    w0, w1 = int(z["w0"]), int(z["w1"])
    c = x[w0:w1].mean(axis=0)
    if dx is None:
        dx = float(np.sqrt(np.median(z["m"][:w0])))  # rho0 = 1: the fluid's m is dx^2
    ids = np.arange(len(x))
    fluid = ((x[:, 0] > 0) & (x[:, 0] < 2.2) & (x[:, 1] > 0.5 * dx) & (x[:, 1] < H - 0.5 * dx)
             & ((ids < w0) | (ids >= w1)))
    return dict(x=x, v=v, c=c, dx=dx, fluid=fluid, t=float(z["t"]))


def layers(st, sol, yc, n=6):
    """The mean tangential speed of the fluid particles 30-90 degrees from the front stagnation point, by layer
    (r - R) / dx in [j, j + 1): SPH, FEM at the particles, their ratio."""
    x, v, c, dx = st["x"], st["v"], st["c"], st["dx"]
    rel = x - c
    rr = np.linalg.norm(rel, axis=1)
    th = np.degrees(np.arctan2(rel[:, 1], rel[:, 0]))
    sel = st["fluid"] & (rr > R) & (rr < R + n * dx) & (np.abs(th) > 90) & (np.abs(th) < 150)
    t = np.stack([-rel[sel, 1], rel[sel, 0]], 1) / rr[sel, None]
    us = np.abs(np.einsum("ij,ij->i", v[sel], t))
    uf = np.abs(np.einsum("ji,ij->i", sol.u(x[sel].T.copy(), yc), t))
    k = ((rr[sel] - R) / dx).astype(int)
    return [(j, int((k == j).sum()), us[k == j].mean(), uf[k == j].mean()) for j in range(n) if (k == j).any()]


def analyse(path, sol, dx=None, slip_dx=0.085):
    st = load_state(path, dx)
    x, v, c, dx = st["x"], st["v"], st["c"], st["dx"]
    yc = round(float(c[1]), 4)
    toward = OFFSET if yc < 0.5 * H else -OFFSET
    print(f"{path}: t = {st['t']:.2f}, dx = {dx:.6g} (D/{2 * R / dx:.1f}), cylinder at y = {yc:g}", flush=True)
    out = {}
    for name, sel in regions(x, st["fluid"], c, dx).items():
        pts = x[sel].T.copy()
        u0 = sol.u(pts, yc)
        modes = [u0, sol.u(pts, yc, nu=sol.nu * (1 + DNU)) - u0, sol.u(pts, yc, slip=slip_dx * dx) - u0,
                 sol.u(pts, yc + toward) - u0]
        cf, se, rms = fit(v[sel].T - u0, modes)
        implied = implied_forces(sol, yc, cf, slip_dx * dx, toward)
        out[name] = dict(zip(MODES, cf), **{f"se_{m}": e for m, e in zip(MODES, se)}, rms=rms, n=int(sel.sum()),
                         cD=implied[0], cL=implied[1])
        print(f"  {name:32s} n {sel.sum():5d}: " + "  ".join(f"{m} {a:+.4f} +- {e:.4f}" for m, a, e in zip(MODES, cf, se))
              + f"   (nu_eff/nu - 1 {DNU * cf[1]:+.4f}, c_L factor {1 - 0.2 * cf[3]:.3f}; rms {rms:.4f}); "
              f"implied c_D {implied[0]:.4f}, c_L {implied[1]:.5f}", flush=True)
    lay = layers(st, sol, yc)
    print("  front shoulders, |u_t| by layer (r - R)/dx: " + "  ".join(f"[{j},{j + 1}) {a / b:.3f}" for j, _, a, b in lay))
    out["layers"] = lay
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("states", nargs="+")
    ap.add_argument("--dx", type=float, default=None, help="the SPH spacing (default: from the fluid's mass)")
    ap.add_argument("--slip-dx", dest="slip_dx", type=float, default=0.085, help="the slip mode's length in spacings")
    ap.add_argument("--h", type=float, default=0.0025, help="FEM element size on the cylinder")
    ap.add_argument("--hfar", type=float, default=0.025)
    a = ap.parse_args(argv)
    sol = Solutions(a.h, a.hfar)
    return {p: analyse(p, sol, a.dx, a.slip_dx) for p in a.states}


if __name__ == "__main__":
    main()
