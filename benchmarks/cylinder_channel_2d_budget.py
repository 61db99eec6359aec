r"""Schäfer & Turek (1996) 2D-1: where the force on the cylinder comes from, and a control-volume check.

    python benchmarks/cylinder_channel_2d_budget.py [--set KEY=VALUE ...] [--end T] [--every 10] --log FILE

Runs the scene (``scenarios/cylinder_channel_2d.yaml`` by default) and, at the last evaluation of every
``--every`` steps, takes the state the pair loop saw (the wall particles' extrapolated p, rho and velocity,
before ``solid_wall`` resets them) and writes one row to ``FILE``:

* ``cD, cL``: the recorded wall force (``SolidWall.force``, what ``python -m sphframe.analysis.forces`` reports);
* ``cDp, cLp``: its pressure part, :math:`-\\sum_w\\sum_f m_w m_f (p_w/\\rho_w^2 + p_f/\\rho_f^2)\\nabla_w W_{wf}`;
* ``cDv, cLv``: its viscous part (Morris et al. 1997, with the ghost velocity 2 v_wall - <v_f>);
* ``Gx, Gy``: the force of a *uniform* unit pressure by the same sum,
  :math:`G = -\\sum_w\\sum_f m_w m_f (1/\\rho_w^2 + 1/\\rho_f^2)\\nabla_w W_{wf}` (as a coefficient per unit
  pressure: 2 G / (rho U^2 D)); zero for a closed body in the continuum, so ``p0 * G`` is what the discrete
  sum makes of the mean pressure ``p0`` around the body;
* ``pm``: the kernel-weighted mean pressure of the fluid around the cylinder;
* ``cDcv, cLcv``: the momentum balance over a rectangle around the cylinder, away from every wall
  (``--cv x0 x1 y0 y1``, default 0.08 0.34 0.06 0.34), from the fluid alone (independent of the wall model):
  :math:`F = -\\oint [\\rho u (u\\cdot n) + p n - \\mu(\\nabla u + \\nabla u^T) n]\\,dS`, with u, p, rho and
  grad u at points dx/2 apart on its edges by a first-order weighted least-squares fit to the fluid particles
  within the support (steady flow assumed: the window mean of d/dt of the momentum inside is dropped);
  ``cDcv_f, cDcv_p, cDcv_v``: its momentum-flux, pressure and viscous parts;
* ``U``: the mean inflow speed through x in [0, 0.1) (``sphframe.analysis.forces.inflow_mean_speed``);
* with ``--shift-momentum B``, two more, ``sD, sL``: the momentum that the particle shifting's Taylor correction
  (:math:`\mathbf{v}_i \mathrel{+}= (\nabla\mathbf{v})_i\,\delta\mathbf{r}_i`) gave the fluid particles within
  R + B h of the cylinder's centre since the last row, per unit time (:class:`ShiftMomentum`), as coefficients: a
  momentum source the wall must take up in a steady state, so a part of the wall's force the flow around the body
  does not make.

All coefficients with the nominal U = 0.2, D = 0.1, rho = 1.  The end state can be kept (``--save S.npz``).
With ``--profile P.npz`` the run also keeps, from ``--from`` on, the time means of each wall particle's pressure
and viscous force (the pair sums above, particle by particle) and of the fluid's p and u on the circles
R + (1, 2, 3) dx around the body (72 angles, the least-squares fit of ``--cv``), and the force by the momentum
balance on each of those circles (``circle_momentum``: as ``--cv``'s, on a circle); ``cylinder_channel_2d_profile.py``
compares them with the finite-element solution's (``cylinder_channel_2d_fem.py --profile``) by sector.
Statistics over a window (the mean of every column with the standard error of 0.25 s block means, and the
standard deviations of c_D and c_L):

    python benchmarks/cylinder_channel_2d_budget.py --summary FILE [--from 3] [--to 4]

The particles around the cylinder in a saved state, by 30-degree sectors (0 = downstream): the fluid particles
within 2 dx of the surface against an even filling (pi ((R + 2 dx)^2 - R^2) / 12 / dx^2), the nearest one's
distance from the surface (in dx), their mean rho and p; the wall rings' mean p in front and behind:

    python benchmarks/cylinder_channel_2d_budget.py --arrangement S.npz --dx 0.01
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
U0, D0, RHO0 = 0.2, 0.1, 1.0
COLS = ["t", "cD", "cL", "cDp", "cLp", "cDv", "cLv", "Gx", "Gy", "pm", "cDcv", "cLcv", "cDcv_f", "cDcv_p",
        "cDcv_v", "U", "wall"]


def _coef(F):
    return 2.0 * np.asarray(F) / (RHO0 * U0**2 * D0)


def wall_pairs(sim, wall, nu, eta=0.1):
    """Each of ``wall``'s particles with its fluid neighbours, as the pair loop saw them: yields the wall
    particle's index into the wall, the neighbours' rows, x_w - x_f, the pairs' pressure forces and viscous
    forces on the wall particle (rows of shape (n, 2)), the uniform-pressure pair sums and the kernel values."""
    from scipy.spatial import cKDTree

    f = sim.fields
    w0, w1 = wall.offset, wall.offset + wall.count
    fl = np.nonzero(~wall._solid)[0]
    k, h = sim.kernel, sim.kernel.h
    tree = cKDTree(f["x"][fl])
    xw = f["x"][w0:w1]
    for a, nb in enumerate(tree.query_ball_point(xw, float(k.support))):
        if not nb:
            continue
        j = fl[np.asarray(nb)]
        i = w0 + a
        dx = xw[a][None, :] - f["x"][j]
        r = np.linalg.norm(dx, axis=1)
        ok = r > 0
        j, dx, r = j[ok], dx[ok], r[ok]
        dwr = np.asarray(k.dwdr(r, sim.dim), float) / r
        mi, mj, ri, rj = f["m"][i], f["m"][j], f["rho"][i], f["rho"][j]
        P = f["p"][i] / ri**2 + f["p"][j] / rj**2
        fp = (-mi * mj * P * dwr)[:, None] * dx
        g = (-mi * mj * (1.0 / ri**2 + 1.0 / rj**2) * dwr)[:, None] * dx
        fv = mi * mj * nu * (ri + rj) / (ri * rj) * r * r * dwr / (r * r + (eta * h) ** 2)
        fv = fv[:, None] * (f["v"][i][None, :] - f["v"][j])
        yield a, j, dx, fp, fv, g, np.asarray(k.w(r, sim.dim), float)


def body_parts(sim, wall, nu, eta=0.1, per_particle=False):
    """Pressure part, viscous part and the uniform-pressure sum G of the force on ``wall``'s particles
    from the fluid, recomputed from the fields as the pair loop saw them (naive double sum, :func:`wall_pairs`);
    with ``per_particle`` also each wall particle's pressure and viscous force, shape (n_wall, 2, 2)."""
    p = sim.fields["p"]
    Fp, Fv, G, sw, swp = np.zeros(2), np.zeros(2), np.zeros(2), 0.0, 0.0
    each = np.zeros((wall.count, 2, 2)) if per_particle else None
    for a, j, _, fp, fv, g, W in wall_pairs(sim, wall, nu, eta):
        fp, fv = fp.sum(0), fv.sum(0)
        Fp += fp
        Fv += fv
        G += g.sum(0)
        if per_particle:
            each[a, 0], each[a, 1] = fp, fv
        sw += W.sum()
        swp += np.sum(W * p[j])
    if per_particle:
        return Fp, Fv, G, swp / max(sw, 1e-300), each
    return Fp, Fv, G, swp / max(sw, 1e-300)


def _fit(sim, pts, fl, tree):
    """First-order weighted least squares (weights V_j W) of u, p, rho at ``pts``: values and grad u."""
    f = sim.fields
    k, sup = sim.kernel, float(sim.kernel.support)
    u, p, rho, gu = np.zeros((len(pts), 2)), np.zeros(len(pts)), np.zeros(len(pts)), np.zeros((len(pts), 2, 2))
    for a, nb in enumerate(tree.query_ball_point(pts, sup)):
        j = fl[np.asarray(nb)]
        d = f["x"][j] - pts[a][None, :]
        r = np.linalg.norm(d, axis=1)
        wgt = np.asarray(k.w(r, sim.dim), float) * f["m"][j] / f["rho"][j]
        B = np.column_stack([np.ones(len(j)), d])
        A = B.T @ (wgt[:, None] * B)
        rhs = B.T @ (wgt[:, None] * np.column_stack([f["v"][j], f["p"][j], f["rho"][j]]))
        c = np.linalg.solve(A, rhs)
        u[a], p[a], rho[a] = c[0, :2], c[0, 2], c[0, 3]
        gu[a] = c[1:, :2].T  # gu[a][i, j] = d u_i / d x_j
    return u, p, rho, gu


def fluid_tree(sim, wall):
    """The fluid rows (every row no boundary owns: the solid wall's own ``_fluid_rows``) and a k-d tree of
    their positions, for the least-squares fits of one sample."""
    from scipy.spatial import cKDTree

    fl = wall._fluid_rows
    return fl, cKDTree(sim.fields["x"][fl])


def control_volume(sim, box, nu, ds, fl, tree):
    """Force on the body inside ``box`` = (x0, x1, y0, y1) from the momentum balance of the fluid in it
    (``fl``, ``tree``: :func:`fluid_tree`)."""
    x0, x1, y0, y1 = box
    parts = {"f": np.zeros(2), "p": np.zeros(2), "v": np.zeros(2)}
    for (a, b), n in ((((x0, y0), (x1, y0)), (0.0, -1.0)), (((x1, y0), (x1, y1)), (1.0, 0.0)),
                      (((x1, y1), (x0, y1)), (0.0, 1.0)), (((x0, y1), (x0, y0)), (-1.0, 0.0))):
        a, b, n = np.asarray(a), np.asarray(b), np.asarray(n)
        L = np.linalg.norm(b - a)
        m = max(2, int(round(L / ds)))
        s = (np.arange(m) + 0.5) / m  # midpoint rule
        pts = a[None, :] + s[:, None] * (b - a)[None, :]
        u, p, rho, gu = _fit(sim, pts, fl, tree)
        un = u @ n
        tau = rho[:, None, None] * nu * (gu + np.transpose(gu, (0, 2, 1)))
        dS = L / m
        parts["f"] += -np.sum(rho[:, None] * u * un[:, None], axis=0) * dS
        parts["p"] += -np.sum(p) * n * dS
        parts["v"] += np.sum(tau @ n, axis=0) * dS
    return parts


def summary(path, lo, hi, width=0.25):
    """Window means +- the standard error of ``width`` block means of every column of a log."""
    cols = open(path).readline().lstrip("# ").strip().split(",")
    d = np.loadtxt(path, delimiter=",", comments="#")
    t = d[:, 0]
    hi = t[-1] if hi is None else hi
    w = (t >= lo) & (t <= hi + 1e-12)
    edges = np.arange(lo, hi - 1e-9, width)
    out = []
    for k, name in enumerate(cols):
        if name in ("t", "wall"):
            continue
        c = d[:, k]
        m = [c[(t >= a) & (t < a + width)].mean() for a in edges if ((t >= a) & (t < a + width)).any()]
        se = np.std(m, ddof=1) / np.sqrt(len(m)) if len(m) > 1 else float("nan")
        out.append(f"{name} {c[w].mean():.4g} +- {se:.2g}")
    D = dict(zip(cols, d.T))
    out.append(f"sd(cD) {D['cD'][w].std():.3f}  sd(cL) {D['cL'][w].std():.3f}")
    print(f"{path}: t in [{t[w][0]:.2f}, {t[w][-1]:.2f}]: " + ", ".join(out))


def arrangement(path, dx, center=(0.2, 0.2), R=0.05):
    """The table of the fluid particles around the cylinder in a state saved by ``--save``."""
    z = np.load(path)
    x, rho, p, solid = z["x"], z["rho"], z["p"], z["solid"]
    w0, w1 = int(z["w0"]), int(z["w1"])
    d = x - np.asarray(center)
    r = np.hypot(d[:, 0], d[:, 1])
    th = np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    fl = ~solid
    ideal = np.pi * ((R + 2 * dx) ** 2 - R**2) / 12 / dx**2
    print(f"{path}: t = {float(z['t']):g}; sector [deg], fluid within 2 dx / even filling, nearest (r - R)/dx, "
          f"mean rho, mean p")
    for a in range(-180, 180, 30):
        s = fl & (th >= a) & (th < a + 30)
        ann = s & (r < R + 2 * dx)
        print(f"  {a:5d} .. {a + 30:4d}: {ann.sum() / ideal:6.3f} {(r[s] - R).min() / dx:7.3f} {rho[ann].mean():8.4f} "
              f"{p[ann].mean():8.4f}")
    wr = np.arange(w0, w1)
    for k in range(3):
        ring = wr[np.abs(r[wr] - (R - (k + 0.5) * dx)) < 0.1 * dx]
        if len(ring):
            print(f"  wall ring {k} ({len(ring)} particles): p in front (|angle| > 150) "
                  f"{p[ring][np.abs(th[ring]) > 150].mean():.4f}, behind (|angle| < 30) {p[ring][np.abs(th[ring]) < 30].mean():.4f}")


VOLUME_SLABS = ((-0.04, 0.0), (0.0, 0.1), (0.3, 0.5), (0.5, 0.8), (0.8, 1.0), (1.0, 1.5), (1.5, 2.0))


def volumes(x, m, rho, fluid, slabs=VOLUME_SLABS, height=0.41):
    """The fluid particles' volumes m / rho summed over each slab x in [a, b) of the channel's full height,
    less the slab's area, relative (0 when the density matches the particles' spacing; a slab that the
    particles do not reach to within 0.02 of its end is left out).  Returns {(a, b): value}."""
    out = {}
    for a, b in slabs:
        s = fluid & (x[:, 0] >= a) & (x[:, 0] < b)
        if s.sum() > 100 and x[s, 0].max() > b - 0.02:
            out[(a, b)] = float((m[s] / rho[s]).sum() / ((b - a) * height) - 1.0)
    return out


PROFILE_ANGLES = 72
PROFILE_OFFSETS = (1.0, 2.0, 3.0)


def _profile_fluid(sim, prof, fl, tree):
    """Add the fluid's p and u on the profile circles (first-order least squares) to the running sums."""
    u, p, rho, gu = _fit(sim, prof["pts"], fl, tree)
    prof["p_fluid"] += p
    prof["u_fluid"] += u
    prof["cv"] += circle_momentum(prof, u, p, rho, gu)
    prof["n"] += 1
    prof["t_to"] = sim.time


def circle_momentum(prof, u, p, rho, gu):
    """The force on everything inside each profile circle from the momentum balance of the fluid on it (steady
    flow: the window mean of d/dt of the momentum inside dropped), by parts: momentum flux
    -oint rho u (u.n) ds, pressure -oint p n ds, viscous oint rho nu (grad u + grad u^T) n ds; shape
    (circle, part, xy), the parts in the order flux, pressure, viscous."""
    nr, na = len(prof["radii"]), len(prof["theta"])
    n = np.stack([np.cos(prof["theta"]), np.sin(prof["theta"])], -1)          # outward, (na, 2)
    ds = (2 * np.pi / na) * np.asarray(prof["radii"])[:, None]                # (nr, 1)
    u, p, rho = u.reshape(nr, na, 2), p.reshape(nr, na), rho.reshape(nr, na)
    gu = gu.reshape(nr, na, 2, 2)
    un = np.einsum("kai,ai->ka", u, n)
    tau = prof["nu"] * rho[..., None, None] * (gu + np.swapaxes(gu, -1, -2))
    out = np.zeros((nr, 3, 2))
    out[:, 0] = -np.sum((rho * un)[..., None] * u * ds[..., None], axis=1)
    out[:, 1] = -np.sum(p[..., None] * n[None] * ds[..., None], axis=1)
    out[:, 2] = np.sum(np.einsum("kaij,aj->kai", tau, n) * ds[..., None], axis=1)
    return out


def _write_profile(path, prof):
    """The time means so far (sums over the n samples divided by n) with the geometry."""
    n = prof["n"]
    sums = ("F", "p_fluid", "u_fluid", "cv")
    keep = {k: v for k, v in prof.items() if k not in sums}
    np.savez(path, **{k: prof[k] / n for k in sums}, **keep)


class ShiftMomentum:
    r"""The momentum :math:`\sum_i m_i (\nabla\mathbf{v})_i\,\delta\mathbf{r}_i` that ``particle_shifting``'s
    correction gives the fluid rows within ``R + band h`` of ``center``, accumulated step by step (the host
    operation ``apply_shifting`` wrapped on this simulation only); :meth:`take` returns it per unit time since the
    last call.  The shift itself moves mass, not momentum; the correction re-samples v at the new position,
    which does not conserve a region's momentum (docs/engineering.md, "The flow around the body against the
    FEM, and the shifting's momentum near the wall")."""

    def __init__(self, sim, center, R, band):
        from sphframe.builtin.terms.particle_shifting import corrects_velocity, shifted_rows

        self.op = next((op for op in sim.host_ops if op.name == "apply_shifting"), None)
        if self.op is None:
            raise SystemExit("--shift-momentum: the scene has no particle_shifting term")
        self.c, self.reach, self.rows = np.asarray(center, float), R + band * float(sim.kernel.h), shifted_rows
        self.active = corrects_velocity(self.op.params.correct)
        self.acc, self.t_last = np.zeros(sim.dim), None
        inner = self.op.after_step

        def after_step(s):
            self.record(s)
            inner(s)

        self.op.after_step = after_step

    def record(self, sim):
        if not self.active:
            return
        f = sim.fields
        rows = self.rows(sim)
        rows = np.arange(sim.n) if rows is None else rows
        rows = rows[np.linalg.norm(f["x"][rows] - self.c, axis=1) < self.reach]
        dv = np.einsum("iab,ib->ia", f["shift_grad_v"][rows], f["shift"][rows])
        self.acc += (f["m"][rows, None] * dv).sum(axis=0)

    def take(self, t):
        """The accumulated momentum per unit time since the last call (zero at the first), and reset."""
        out = self.acc / (t - self.t_last) if self.t_last is not None and t > self.t_last else np.zeros_like(self.acc)
        self.acc[:] = 0.0
        self.t_last = t
        return out


def save_state(path, sim, wall):
    """The state's x, v, p, rho, m, the cylinder's rows (``solid``, ``w0``..``w1``) and t, to an .npz."""
    f = sim.fields
    np.savez(path, x=f["x"], v=f["v"], p=f["p"], rho=f["rho"], m=f["m"], solid=wall._solid,
             w0=wall.offset, w1=wall.offset + wall.count, t=sim.time)


def main():
    from sphframe.analysis.forces import inflow_mean_speed, open_boundary, solid_walls
    from sphframe.scenario.build import build_from_file

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "cylinder_channel_2d.yaml"))
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--end", type=float, default=4.0)
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--cv", type=float, nargs=4, default=[0.08, 0.34, 0.06, 0.34])
    ap.add_argument("--group", default="cylinder")
    ap.add_argument("--log")
    ap.add_argument("--summary", help="print the window statistics of this log and stop")
    ap.add_argument("--arrangement", help="print the particles around the cylinder in this saved state and stop")
    ap.add_argument("--dx", type=float, default=0.01, help="the spacing of that state (--arrangement)")
    ap.add_argument("--volumes", nargs="+", help="print, for these saved states (--save), the fluid particles' "
                    "volumes m / rho in slabs of the channel against the slabs' areas, and stop")
    ap.add_argument("--from", dest="lo", type=float, default=3.0)
    ap.add_argument("--to", dest="hi", type=float, default=None)
    ap.add_argument("--profile", default=None,
                    help="accumulate, from --from on, the time means of each wall particle's pressure and viscous "
                         "force, of the fluid's p and u on circles R + (1, 2, 3) dx around the body and of the "
                         "momentum balance on them; write them to this .npz (cylinder_channel_2d_profile.py reads it)")
    ap.add_argument("--functional", default=None,
                    help="from --from on, every --functional-period (0.05 s): the same force sums on the finite-element solution "
                         "(cylinder_channel_2d_fem.py, extra reference) put on this sample's particles near the "
                         "body, beside the run's own; one row per sample to this file "
                         "(cylinder_channel_2d_force_functional.py: what the force sum makes of the exact flow)")
    ap.add_argument("--functional-period", dest="functional_period", type=float, default=0.05,
                    help="simulated time between two --functional samples (at most one per --every steps)")
    ap.add_argument("--save", default=None, help="write the last state (x, v, p, rho, m, the cylinder's rows) to this .npz")
    ap.add_argument("--shift-momentum", dest="shift_band", type=float, default=None,
                    help="log sD, sL: the momentum the shifting's correction gives the fluid within R + B h of the "
                         "cylinder's centre, per unit time (ShiftMomentum)")
    ap.add_argument("--save-every", dest="save_every", type=float, default=None,
                    help="with --save S.npz: also write the state at every multiple of this simulated time, to "
                         "S_t<time>.npz (the flow's development, sample by sample)")
    a = ap.parse_args()
    if a.summary:
        return summary(a.summary, a.lo, a.hi)
    if a.arrangement:
        return arrangement(a.arrangement, a.dx)
    if a.volumes:
        for path in a.volumes:
            z = np.load(path)
            v = volumes(z["x"], z["m"], z["rho"], ~z["solid"])
            print(f"{path} (t = {float(z['t']):.2f}): sum m/rho over the slab's area - 1: "
                  + "  ".join(f"[{lo:g}, {hi:g}) {d:+.4f}" for (lo, hi), d in v.items()))
        return None
    if not a.log:
        ap.error("give --log FILE (or --summary FILE)")
    if a.save_every and not (a.save and a.save.endswith(".npz")):
        ap.error("--save-every needs --save S.npz (the states go to S_t<time>.npz)")
    sim = build_from_file(a.scenario, a.set)
    wall = solid_walls(sim)[a.group]
    visc = next(t for t in sim.terms if t.name == "morris_viscosity")
    nu, eta = float(visc.params.nu), float(visc.params.eta)
    dx = float(wall._dp)
    rec = {}
    orig = wall.after_evaluate

    prof = None
    if a.profile:
        x0 = sim.fields["x"][wall.offset:wall.offset + wall.count]
        c = x0.mean(axis=0)
        R = float(np.hypot(*(x0 - c).T).max() + dx / 2)
        th = (np.arange(PROFILE_ANGLES) + 0.5) * 2 * np.pi / PROFILE_ANGLES - np.pi
        rad = R + dx * np.asarray(PROFILE_OFFSETS)
        pts = c[None, None, :] + rad[:, None, None] * np.stack([np.cos(th), np.sin(th)], -1)[None, :, :]
        prof = dict(x_wall=x0, center=c, R=R, dx=dx, theta=th, radii=rad, pts=pts.reshape(-1, 2),
                    F=np.zeros((wall.count, 2, 2)),
                    p_fluid=np.zeros(pts.shape[0] * pts.shape[1]), u_fluid=np.zeros((pts.shape[0] * pts.shape[1], 2)),
                    cv=np.zeros((len(rad), 3, 2)), nu=nu, n=0, t_from=a.lo, t_to=a.lo)

    func = None
    if a.functional:
        import importlib.util
        spec = importlib.util.spec_from_file_location("ffunc", ROOT / "benchmarks" / "cylinder_channel_2d_force_functional.py")
        ffunc = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(ffunc)
        func = ffunc.Functional(sim, wall, nu, eta, a.functional, period=a.functional_period,
                                bud=sys.modules[__name__])

    def hooked(s):
        if rec.get("want"):
            on = prof is not None and s.time >= a.lo
            rec["parts"] = body_parts(s, wall, nu, eta, per_particle=on)
            if func is not None and s.time >= a.lo:
                func.sample(s, rec["parts"])
            if on:
                prof["F"] += rec["parts"][4]
            rec["want"] = False
        orig(s)

    wall.after_evaluate = hooked
    next_save = a.save_every or np.inf
    cols = list(COLS)
    shift = None
    if a.shift_band is not None:
        x0 = sim.fields["x"][wall.offset:wall.offset + wall.count]
        c = x0.mean(axis=0)
        shift = ShiftMomentum(sim, c, float(np.hypot(*(x0 - c).T).max() + dx / 2), a.shift_band)
        cols += ["sD", "sL"]
    t0 = time.perf_counter()
    sim.initialise()
    ob = open_boundary(sim)
    with open(a.log, "w") as fh:
        fh.write("# " + ",".join(cols) + "\n")
    while sim.time < a.end * (1 - 1e-12):
        if a.every > 1:
            sim.run(end_time=a.end, max_steps=a.every - 1)
        rec["want"] = True
        sim.run(end_time=a.end, max_steps=1)
        if "parts" not in rec:
            continue
        Fp, Fv, G, pm = rec.pop("parts")[:4]
        if a.save and a.save_every and sim.time >= next_save * (1 - 1e-9):
            save_state(a.save.replace(".npz", f"_t{next_save:g}.npz"), sim, wall)
            next_save += a.save_every
        fl, tree = fluid_tree(sim, wall)
        if prof is not None and sim.time >= a.lo:
            _profile_fluid(sim, prof, fl, tree)
            if prof["n"] % 100 == 0:
                _write_profile(a.profile, prof)
        cv = control_volume(sim, a.cv, nu, dx / 2, fl, tree)
        Fcv = cv["f"] + cv["p"] + cv["v"]
        row = [sim.time, *_coef(wall.force), *_coef(Fp), *_coef(Fv), *_coef(G), pm, *_coef(Fcv),
               _coef(cv["f"])[0], _coef(cv["p"])[0], _coef(cv["v"])[0], inflow_mean_speed(sim, ob),
               time.perf_counter() - t0]
        if shift is not None:
            row += list(_coef(shift.take(sim.time)))
        with open(a.log, "a") as fh:
            fh.write(",".join(f"{v:.6g}" for v in row) + "\n")
    if prof is not None and prof["n"]:
        _write_profile(a.profile, prof)
    if a.save:
        save_state(a.save, sim, wall)
    print(f"particles {sim.n}, steps {sim.step}, wall {time.perf_counter() - t0:.0f} s, pushes out of the cylinder "
          f"(penetration: push) {getattr(wall, 'pushed', 0)}")


if __name__ == "__main__":
    main()
