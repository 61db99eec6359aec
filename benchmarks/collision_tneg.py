"""Why the impact zone of a violent collision reaches T < 0: the split of the coldest particle's energy rate
into its terms, step by step (docs/reproduction.md, "Collision-outcome map", "Why T went negative").

    cd /work/runs/seed-map      # the folder of drop16.nc
    python benchmarks/collision_tneg.py scenarios/binary_collision_map.yaml --U 2.2466 --x 0 --steps 400 \
        [--set KEY=VALUE ...] [--table tneg.tsv]

Each step the state is evaluated afresh (every field is saved before and put back after, so the run itself
is bit-identical to one without the diagnostic) and, with the thermal energy u = c_v T = U + a rho_H (the
seed's caloric relation, ``van_der_waals`` with ``cohesion: long_range``), the rate of the coldest particle
i is rebuilt term by term in NumPy from the fields:

* ``p_own``  = 1/2 (p_i/rho_i^2) sum_j m_j v_ij . grad_i W_ij   (its own pressure work, -1/2 (p/rho) div v;
  without the 1/2 with ``pressure_work: own``)
* ``p_nbr``  = 1/2 sum_j m_j (p_j/rho_j^2) v_ij . grad_i W_ij   (the neighbours' half of the symmetrised work;
  0 with ``pressure_work: own``)
* ``visc``   = -1/2 sum_j m_j (tau_i/rho_i^2 + tau_j/rho_j^2) : v_ij (x) grad_i W_ij   (viscous heating)
* ``cond``   = -sum_j m_j (Q_i/rho_i^2 + Q_j/rho_j^2) . grad_i W_ij                    (heat conduction)
* ``astress``= the artificial stress's energy term (reversible or dissipative, as the scenario says)
* ``coh``    = -a sum_j m_j v_ij . grad_i W_H,ij   and  ``a_drhoH`` = +a d(rho_H)/dt (they cancel in u)

and their sum is checked against the code's dU/dt_i (``sumchk``: relative difference).  ``dt`` is the
step taken, ``tau_u`` = u_i/|du_i/dt| of that particle and ``tau_min`` the smallest u/|du/dt| over all
cooling particles; ``du_step`` the change of u_i over the step against ``du_pred`` = dt du_i/dt at its
start (an overshoot shows as du_step far beyond u_i, or du_step and du_pred of different size).
``r_i`` is that particle's distance from the centre of mass of all particles, ``rho_i`` and ``p_i`` its
density and pressure, ``p_nbr_mean`` the mean pressure of its neighbours (within the kernel's support).

``--drop`` leaves the scenario's particles as they are (no velocities, no centres: e.g. the drop that forms
from a lattice, docs/reproduction.md "Without the artificial stress"), and ``--from-time T`` first runs the
scenario to T without the diagnostic (T on the scenario's output times, where its steps land anyway, keeps
the step sequence of a run that writes frames):

    python benchmarks/collision_tneg.py scenarios/drop_formation_uncorrected.yaml --drop --from-time 50 \
        --set 'kernel={name: lucy, h: 3.0}' --set terms.1.smoothing_length=6.0 \
        --set 'integrator.dt={cfl: 0.1, force: 0.1}' --set output.every=1.0 --steps 600 --every 20 --table t.tsv
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import sphframe
from sphframe.simulation import SimulationError

ap = argparse.ArgumentParser()
ap.add_argument("scenario")
ap.add_argument("--U", type=float, default=0.0, help="relative velocity (half per drop, along x); not with --drop")
ap.add_argument("--x", type=float, default=0.0, help="impact parameter b/D")
ap.add_argument("--D", type=float, default=14.13)
ap.add_argument("--steps", type=int, default=400)
ap.add_argument("--every", type=int, default=1, help="print every this many steps (and always the last ones)")
ap.add_argument("--set", action="append", default=[])
ap.add_argument("--table", default=None, help="write every step's row to this TSV file")
ap.add_argument("--drop", action="store_true", help="no collision set-up: the scenario's particles as they are")
ap.add_argument("--from-time", type=float, default=None, help="run to this time first, without the diagnostic")
a = ap.parse_args()

b = a.x * a.D
dist = math.sqrt((a.D + 3.0) ** 2 - b * b)
ov = [f"particles.0.initial_condition.velocity=[{a.U / 2},0.0]",
      f"particles.1.initial_condition.velocity=[{-a.U / 2},0.0]",
      f"particles.0.initial_condition.center=[{-dist / 2},{b / 2}]",
      f"particles.1.initial_condition.center=[{dist / 2},{-b / 2}]", *a.set]
if a.drop:
    ov = list(a.set)
sim = sphframe.load(a.scenario, ov)
f = sim.fields
kern = sim.kernel
dim = sim.dim
sc = sim.scenario
tblock = {t["name"]: t for t in sc.terms}
eos = sc.equation_of_state
eos = eos if isinstance(eos, dict) else eos.model_dump()
A = float(eos.get("a", 2.0))
kB = float(eos.get("k_B", 1.0))
cv = float(eos.get("c_v") or kB)
H = float(tblock["vdw_cohesion"]["smoothing_length"])
kappa = float(tblock["heat_conduction"]["conductivity"]) if "heat_conduction" in tblock else 0.0
ast = tblock.get("artificial_stress")
if ast is not None:
    ast = argparse.Namespace(work=ast.get("work", "reversible"), dp=ast.get("dp"), exponent=ast.get("exponent", 4.0))
mon = tblock.get("monaghan_artificial_viscosity")
OWN = tblock["navier_stokes_stress"].get("pressure_work", "symmetric") == "own"
h = kern.h
supp = kern.support
suppH = supp / h * H


def pairs_of(i, x, cut):
    d = x[i] - x
    r = np.sqrt((d * d).sum(1))
    sel = (r < cut) & (r > 0)
    return np.nonzero(sel)[0], d[sel], r[sel]


def split(i):
    """The terms of du_i/dt from the freshly evaluated fields (see the module docstring)."""
    x, v, m, rho, p = f["x"], f["v"], f["m"], f["rho"], f["p"]
    j, dx, r = pairs_of(i, x, supp)
    gW = (kern.dwdr(r, dim) / r)[:, None] * dx  # grad_i W_ij
    vij = v[i] - v[j]
    vg = (vij * gW).sum(1)
    if OWN:  # pressure_work: own
        out = {"p_own": p[i] / rho[i] ** 2 * (m[j] * vg).sum(), "p_nbr": 0.0}
    else:
        out = {"p_own": 0.5 * p[i] / rho[i] ** 2 * (m[j] * vg).sum(),
               "p_nbr": 0.5 * (m[j] * p[j] / rho[j] ** 2 * vg).sum()}
    S = f["S"]
    tau = S.copy()
    for k in range(dim):
        tau[:, k, k] += p
    B = tau[i][None] / rho[i] ** 2 + tau[j] / (rho[j] ** 2)[:, None, None]
    out["visc"] = -0.5 * (m[j] * np.einsum("kab,ka,kb->k", B, vij, gW)).sum()
    if kappa:
        Q = f["Q"]
        out["cond"] = -(m[j] * ((Q[i][None] / rho[i] ** 2 + Q[j] / (rho[j] ** 2)[:, None]) * gW).sum(1)).sum()
    else:
        out["cond"] = 0.0
    if ast is not None and ast.work != "none":
        R = f["R"]
        dp = float(ast.dp) if ast.dp is not None else float(sim.context.dp if hasattr(sim, "context") else 0.75)
        wdp = float(kern.w([dp], dim)[0])
        fn = (kern.w(r, dim) / wdp) ** float(ast.exponent)
        Bij = (R[i][None] + R[j]) * fn[:, None, None]
        w = np.einsum("kab,ka,kb->k", Bij, vij, gW)
        if ast.work == "dissipative":
            w = np.where(w > 0, 0.0, w)
        out["astress"] = -0.5 * (m[j] * w).sum()
    else:
        out["astress"] = 0.0
    jH, dxH, rH = pairs_of(i, x, suppH)
    gWH = (kern.dwdr(rH, dim, H) / rH)[:, None] * dxH
    drhoH = (m[jH] * ((v[i] - v[jH]) * gWH).sum(1)).sum()
    out["coh"] = -A * drhoH
    out["a_drhoH"] = A * drhoH
    if mon is not None:
        out["art_visc"] = float("nan")  # in the sum check's residual
    return out


def rates_fresh():
    """Evaluate at the current state; return the fields' copies needed; restore every field."""
    saved = {k: np.array(val, copy=True) for k, val in f.items()}
    sim.evaluate()
    snap = {k: np.array(f[k], copy=True) for k in ("dUdt", "T", "U", "rho_lr")}
    return saved, snap


rows = []
header = ("step", "t", "dt", "i", "T_i", "u_i", "du_dt", "p_own", "p_nbr", "visc", "cond", "astress", "coh",
          "a_drhoH", "sumchk", "tau_u", "tau_min", "du_step", "du_pred", "Tmin_all", "r_i", "rho_i", "p_i", "p_nbr_mean")
print(" ".join(f"{hh:>9s}" for hh in header))
sim.initialise() if sim.step == 0 and sim.stats.evaluations == 0 else None
if a.from_time is not None:
    sim.run(end_time=a.from_time)
    print(f"ran to t = {sim.time:g} (step {sim.step}) without the diagnostic; T_min = {float(f['T'].min()):.4g}", flush=True)
prev = None
status = "ok"
for n in range(a.steps):
    saved, snap = rates_fresh()
    # the split on the fresh evaluation (fields hold it until restored)
    u = cv * snap["T"]
    dUdt = snap["dUdt"]
    x, v, m = f["x"], f["v"], f["m"]
    # d(rho_H)/dt for every particle (for du/dt = dU/dt + a d rho_H/dt)
    i = int(np.argmin(snap["T"]))
    parts = split(i)
    xc = (m[:, None] * x).sum(0) / m.sum()
    r_i = float(np.linalg.norm(x[i] - xc))
    jn = pairs_of(i, x, supp)[0]
    where = (r_i, float(f["rho"][i]), float(f["p"][i]), float(f["p"][jn].mean()) if len(jn) else float("nan"))
    dudt_i = dUdt[i] + parts["a_drhoH"]
    tot = sum(val for k, val in parts.items() if k not in ("a_drhoH",) and np.isfinite(val))
    sumchk = (tot - dUdt[i]) / max(abs(dUdt[i]), 1e-300)
    # all particles' u/|du/dt| (cooling only), d rho_H/dt from the code's own work: cohesion's -a drhoH
    drhoH_all = np.zeros(sim.n)
    for k in range(sim.n):
        jH, dxH, rH = pairs_of(k, x, suppH)
        gWH = (kern.dwdr(rH, dim, H) / rH)[:, None] * dxH
        drhoH_all[k] = (m[jH] * ((v[k] - v[jH]) * gWH).sum(1)).sum()
    dudt = dUdt + A * drhoH_all
    cool = dudt < 0
    tau_min = float(np.min(u[cool] / -dudt[cool])) if cool.any() else math.inf
    for k, val in saved.items():
        np.copyto(f[k], val)
    t0 = sim.time
    u_before = u[i]
    try:
        sim.run(max_steps=1)
    except SimulationError as exc:
        status = f"guard: {exc}"
    # u_i after the step (fresh evaluation of T)
    saved2, snap2 = rates_fresh()
    for k, val in saved2.items():
        np.copyto(f[k], val)
    dt = sim.time - t0 if status == "ok" else float(sim.dt or float("nan"))
    du_step = cv * snap2["T"][i] - u_before
    row = (sim.step, sim.time, dt, i, snap["T"][i], u[i], dudt_i, parts["p_own"], parts["p_nbr"], parts["visc"],
           parts["cond"], parts["astress"], parts["coh"], parts["a_drhoH"], sumchk,
           u[i] / abs(dudt_i) if dudt_i else math.inf, tau_min, du_step, dt * dudt_i, float(snap2["T"].min()), *where)
    rows.append(row)
    if n % a.every == 0 or status != "ok" or snap2["T"].min() < 0.02:
        print(" ".join(f"{val:9d}" if isinstance(val, (int, np.integer)) else f"{val:9.3g}" for val in row), flush=True)
    if status != "ok":
        print(status)
        break
if a.table:
    with open(a.table, "w") as fh:
        fh.write("\t".join(header) + "\n")
        for row in rows:
            fh.write("\t".join(str(val) for val in row) + "\n")
