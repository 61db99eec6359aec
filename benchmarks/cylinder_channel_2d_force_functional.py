"""The SPH force sum applied to the exact flow: how much of the SPH c_D and c_L the force *measurement* makes.

    python benchmarks/cylinder_channel_2d_force_functional.py [--set KEY=VALUE ...] [--state S.npz] [--h 0.0025] [--p0 0.1]
    python benchmarks/cylinder_channel_2d_force_functional.py --summary scene.flog [--mirror mirror.flog] [--from 3]

The second form reads the logs of ``cylinder_channel_2d_budget.py --functional`` (the same sums on the FEM field at
every 0.05 s of a run, beside the run's own): the force sum's error on the exact flow, averaged over the run's
arrangements, and the run's lift less that, sample by sample.

Builds the cylinder scene (``scenarios/cylinder_channel_2d.yaml`` with the overrides; its initial particles,
the fill's lattice around the rings wall, or with ``--state S.npz`` the positions of a run's saved state), solves the steady Schäfer & Turek 2D-1 flow by finite elements
(``cylinder_channel_2d_fem.py``, extra ``reference``), gives every fluid particle within R + 4 dx of the
cylinder's centre the FEM's u and p there (p + ``--p0``, the SPH run's pressure level; rho by the EOS's
inverse), lets the cylinder's ``solid_wall`` extrapolate its particles' p, rho and velocity from them as in a
run (``prepare``), and sums the pair forces on the wall's particles as the SPH run does
(``cylinder_channel_2d_budget.body_parts``: pressure part, viscous part, uniform-pressure sum G).  The
difference between these coefficients and the FEM's own surface integrals is the error of the force sum on
an exact flow field, at this spacing and arrangement; what the SPH run adds to it is the error of its flow.
docs/engineering.md, "The force sum on the exact flow" (session 14).
"""
from __future__ import annotations

import argparse
import importlib.util
import pathlib
import types

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _block_mean(t, y, block=1.0):
    """Mean of y and its standard error from the means of ``block``-long blocks of t."""
    k = np.floor((t - t[0]) / block).astype(int)
    means = np.array([y[k == b].mean() for b in np.unique(k)])
    return float(y.mean()), float(means.std(ddof=1) / np.sqrt(len(means))) if len(means) > 1 else float("nan")


def summary(path, mirror=None, lo=3.0, hi=None):
    """The window means of a ``--functional`` log (and of its mirror run's, sign of the lift flipped, as an
    antithetic pair): the force sums on the FEM field, the run's own, and the run's less the FEM field's sample
    by sample, with 1 s block standard errors.  Returns the table as a dict."""
    def load(pth, sign):
        d = np.loadtxt(pth, delimiter=",", comments="#")
        d = d[(d[:, 0] >= lo) & (d[:, 0] <= (hi if hi is not None else np.inf))]
        t = d[:, 0]
        col = {name: d[:, i] for i, name in enumerate(Functional.COLS[:d.shape[1]])}
        out = {"cD_f": col["cDp_f"] + col["cDv_f"], "cL_f": sign * (col["cLp_f"] + col["cLv_f"]),
               "cD": col["cDp"] + col["cDv"], "cL": sign * (col["cLp"] + col["cLv"]),
               "cLp_f": sign * col["cLp_f"], "cLp": sign * col["cLp"], "cLv_f": sign * col["cLv_f"],
               "cLv": sign * col["cLv"], "cDv_f": col["cDv_f"], "cDv": col["cDv"], "cDp_f": col["cDp_f"],
               "cDp": col["cDp"], "Gy_f": sign * col["Gy_f"]}
        out["dL"] = out["cL"] - out["cL_f"]
        out["dD"] = out["cD"] - out["cD_f"]
        if "pm_f" in col:  # the sum on the FEM field less its response to the pressure level around the body
            out["cDp_fg"] = col["cDp_f"] - col["pm_f"] * col["Gx_f"]
            out["cLp_fg"] = sign * (col["cLp_f"] - col["pm_f"] * col["Gy_f"])
            out["cL_fg"] = out["cLp_fg"] + out["cLv_f"]
            out["cD_fg"] = out["cDp_fg"] + out["cDv_f"]
            out["dL_g"] = out["cL"] - out["cL_fg"]
            out["dD_g"] = out["cD"] - out["cD_fg"]
        return t, out
    runs = [load(path, 1.0)] + ([load(mirror, -1.0)] if mirror else [])
    table = {}
    for key in [k for k in runs[0][1] if all(k in o for _, o in runs)]:  # an old log has no gauged keys
        vals = [_block_mean(t, o[key]) for t, o in runs]
        m = float(np.mean([v[0] for v in vals]))
        se = float(np.sqrt(np.sum([v[1] ** 2 for v in vals])) / len(vals))
        table[key] = (m, se)
    head = open(path).readline()
    print(f"{path}{' + mirror ' + mirror if mirror else ''}: t in [{lo}, {hi}], {len(runs[0][0])} samples; {head[head.find('(FEM'):].strip()}")
    for key, (m, se) in table.items():
        print(f"  {key:6s} {m:+.6f} +- {se:.6f}")
    return table


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--h", type=float, default=0.0025, help="FEM element size on the cylinder")
    ap.add_argument("--hfar", type=float, default=0.025)
    ap.add_argument("--p0", type=float, default=0.1, help="pressure added to the FEM's (outflow p = 0)")
    ap.add_argument("--group", default="cylinder")
    ap.add_argument("--summary", help="print the window means of this --functional log (budget --functional) and stop")
    ap.add_argument("--mirror", help="with --summary: the mirror run's log, for the antithetic pair")
    ap.add_argument("--from", dest="lo", type=float, default=3.0)
    ap.add_argument("--to", dest="hi", type=float, default=None)
    ap.add_argument("--slip", type=float, default=0.0, help="the FEM flow with this Navier slip length on the "
                    "cylinder (cylinder_channel_2d_fem.py --slip) instead of no slip")
    ap.add_argument("--state", help="take the particles' positions from this state (budget --save) instead of the "
                    "initial lattice: the arrangement of a running flow")
    a = ap.parse_args(argv)
    if a.summary:
        return summary(a.summary, a.mirror, a.lo, a.hi)
    from sphframe.analysis.forces import solid_walls
    from sphframe.scenario.build import build_from_file

    bud = _load("cylinder_channel_2d_budget")
    sim = build_from_file(str(ROOT / "scenarios" / "cylinder_channel_2d.yaml"), a.set)
    sim.initialise()
    if a.state:
        st = np.load(a.state)
        if st["x"].shape != sim.fields["x"].shape:
            raise SystemExit(f"{a.state}: {st['x'].shape[0]} particles, the scene {sim.n}: build it as the state's run")
        sim.fields["x"][:] = st["x"]
    wall = solid_walls(sim)[a.group]
    nu = next(t for t in sim.terms if t.name == "morris_viscosity")
    func = Functional(sim, wall, float(nu.params.nu), float(nu.params.eta), None, p0=a.p0, h=a.h, hfar=a.hfar, bud=bud,
                      slip=a.slip)
    Fp, Fv, G, pm, nrows = func.on_fem(sim)
    res, R, dx = func.res, func.R, float(sim.kernel.h)
    cp, cv, cg = bud._coef(Fp), bud._coef(Fv), bud._coef(G)
    print(f"spacing {dx:.6g} (D/{2 * R / dx:.1f}), {nrows} fluid particles given the FEM field, "
          f"{wall.count} wall particles; FEM h {a.h} ({res['n_u']} u dofs)")
    print(f"FEM surface integrals: cDp {res['cDp']:.5f} cDv {res['cDv']:.5f} cLp {res['cLp']:.6f} "
          f"cLv {res['cLv']:.6f} (residual cD {res['cD']:.5f} cL {res['cL']:.6f})")
    print(f"SPH force sum on it:   cDp {cp[0]:.5f} cDv {cv[0]:.5f} cLp {cp[1]:.6f} cLv {cv[1]:.6f}; "
          f"uniform-pressure sum G ({cg[0]:+.4f}, {cg[1]:+.4f}) per unit p, mean p around the body {pm:.4f}")
    print(f"gauge (p - pm G): cDp {cp[0] - pm * cg[0]:.5f} cLp {cp[1] - pm * cg[1]:.6f}; "
          f"cD {cp[0] + cv[0]:.5f} ({(cp[0] + cv[0]) / res['cD'] - 1:+.3%}), "
          f"cL {cp[1] + cv[1]:.6f} ({(cp[1] + cv[1]) / res['cL'] - 1:+.2%}), "
          f"gauge cL {cp[1] - pm * cg[1] + cv[1]:.6f} ({(cp[1] - pm * cg[1] + cv[1]) / res['cL'] - 1:+.2%})")
    return dict(fem=res, cp=cp, cv=cv, G=cg)


class Functional:
    """The force sums on the FEM solution, sample by sample inside a run (``cylinder_channel_2d_budget.py
    --functional LOG``): every ``period`` of simulated time the fluid rows within R + 4 dx of the body take the
    FEM's u, p (+ ``p0``) and rho(p), the wall extrapolates from them, the sums are taken, and every field is put
    back as it was; each row of ``LOG``: t, then the FEM-field cDp cLp cDv cLv Gx Gy, then the run's own."""

    COLS = ("t", "cDp_f", "cLp_f", "cDv_f", "cLv_f", "Gx_f", "Gy_f", "cDp", "cLp", "cDv", "cLv", "Gx", "Gy", "pm_f", "pm")

    def __init__(self, sim, wall, nu, eta, log, period=0.05, p0=0.1, h=0.0025, hfar=0.025, evaluate=None, bud=None,
                 slip=0.0):
        reg = wall.params.region
        self.c, self.R = np.asarray(reg.center, float), float(reg.radius)
        if evaluate is None:  # the FEM solution (``evaluate``: any u, p of points (2, n), for the tests)
            args = types.SimpleNamespace(h=h, hfar=hfar, order=2, radius=self.R, cx=float(self.c[0]),
                                         yc=float(self.c[1]), height=0.41, nu=nu, um=0.3, profile=None,
                                         dx=float(sim.kernel.h), keep=True, slip=slip)
            self.res = _load("cylinder_channel_2d_fem").solve(args)
            evaluate = self.res.pop("evaluator")
        else:
            self.res = dict.fromkeys(("cDp", "cLp", "cDv", "cLv"), float("nan"))
        self.eval = evaluate
        self.bud = bud if bud is not None else _load("cylinder_channel_2d_budget")  # body_parts, _coef
        self.wall, self.nu, self.eta, self.log, self.period, self.p0 = wall, nu, eta, log, period, p0
        self.last = -np.inf
        if log is not None:
            with open(log, "w") as fh:
                fh.write("# " + ",".join(self.COLS) + f"  (FEM: cDp {self.res['cDp']:.6f} cLp {self.res['cLp']:.6f} "
                         f"cDv {self.res['cDv']:.6f} cLv {self.res['cLv']:.6f})\n")

    def on_fem(self, sim):
        """The wall's force sums with the FEM field on the fluid rows within R + 4 dx of the body (the wall
        extrapolating from it); every field put back after.  Returns Fp, Fv, G, the mean p around the body and
        the number of rows given the field."""
        f, w = sim.fields, self.wall
        fl = w._fluid_rows
        rows = fl[np.linalg.norm(f["x"][fl] - self.c[None, :], axis=1) < self.R + 4 * float(sim.kernel.h)]
        sl = slice(w.offset, w.offset + w.count)
        keep = {k: (f[k][rows].copy(), f[k][sl].copy()) for k in ("v", "p", "rho", "c") if k in f}
        vtrue = w._v_true
        u, p = self.eval(f["x"][rows].T.copy())
        f["v"][rows], f["p"][rows] = u.T, p + self.p0
        f["rho"][rows] = sim.eos.rho_of(f["p"][rows])
        w.prepare(sim, ("v", "p", "rho", "c"))
        Fp, Fv, G, pm = self.bud.body_parts(sim, w, self.nu, self.eta)
        for k, (a, b) in keep.items():
            f[k][rows], f[k][sl] = a, b
        w._v_true = vtrue
        return Fp, Fv, G, pm, len(rows)

    def sample(self, sim, parts):
        """One row (every ``period``): the sums on the FEM field beside the run's own ``parts`` (Fp, Fv, G)."""
        if sim.time < self.last + self.period * (1 - 1e-9):
            return
        self.last = sim.time
        Fp, Fv, G, pm, _ = self.on_fem(sim)
        c = self.bud._coef
        row = [sim.time, *c(Fp), *c(Fv), *c(G), *c(parts[0]), *c(parts[1]), *c(parts[2]), pm, parts[3]]
        with open(self.log, "a") as fh:
            fh.write(",".join(f"{v:.6g}" for v in row) + "\n")
        return row


if __name__ == "__main__":
    main()
