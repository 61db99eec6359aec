r"""Pressure tensor of any scene, from the pair forces its compiled loops actually apply.

Every momentum term of an SPH scene is a sum over neighbour pairs,
:math:`m_i\,dv_i/dt = \sum_j F_{ij}` (pressure and repulsion, long-range cohesion, viscous stress,
artificial stress, ...).  :func:`pair_forces` does not re-derive those formulas: for each
operation of the built :class:`~sphframe.simulation.Simulation` that writes ``dvdt`` in a pair
loop, it generates (like :mod:`sphframe.compile.codegen`) a small cached numba module that calls
*the operation's own compiled pair function* once per neighbour pair, on scratch copies of every
array the operation writes, and records the increment of ``dvdt[i]``: the acceleration of i due
to j, :math:`a_{ij}`, so :math:`F_{ij} = m_i a_{ij}`.  The fields the pair functions read (ρ, p,
the stress S, the artificial stress R, ...) are those of a full evaluation of the scene at the
current state.  ``PairForces.residual`` is the sum check: :math:`\sum_j F_{ij} - m_i (dv/dt)_i`
over all pair terms, zero to round-off when the compiled loop's force is entirely pairwise (a body
force or a wall shows up there, by design).

From the pair forces, the Irving–Kirkwood pressure tensor (tension negative, the negative of the
stress :math:`T = -pI + \tau`):

* per particle (virial):
  :math:`P_i = \frac{\rho_i}{m_i}\Big(m_i v_i\otimes v_i + \tfrac12\sum_j r_{ij}\otimes F_{ij}\Big)`,
  :math:`r_{ij} = x_i - x_j` (minimum image); :math:`\sum_i (m_i/\rho_i) P_i` is the total virial;
* across planes (method of planes, Todd, Evans & Daivis 1995): the force that the particles on
  the lower side of a plane :math:`n\cdot x = s` exert on those on its upper side,
  :math:`\Phi(s) = \sum_{i:\,s_i > s}\ \sum_{j:\,s_j < s} F_{ij}`, so that
  :math:`P_{n\cdot}(s) = \Phi(s)/A`.  Since internal forces cancel, :math:`\Phi(s)` equals the
  total pair force on the particles above the plane, :math:`\sum_{i:\,s_i>s} m_i (dv/dt)_i`: the
  discrete statement of :math:`\nabla\cdot P = -\rho\,dv/dt`, checked in the tests;
* as a profile along a line (bins of width :math:`\Delta s` along n): each pair's
  :math:`r_{ij}\otimes F_{ij}` is shared among the bins its segment crosses in proportion to the
  length inside each (Irving & Kirkwood 1950, straight-line contour), plus the convective part
  :math:`m v\otimes v` of the particles in the bin, divided by the bin volume :math:`A\Delta s`.
  Its normal-normal component averaged over a bin equals the method-of-planes value averaged over
  the planes in that bin.

For a planar interface normal to n (a slab with two interfaces),
:math:`\sigma = \tfrac12\int (P_N - P_T)\,ds = \frac{1}{2A}\Big[\sum_{\{ij\}} (r_{ij,N}F_{ij,N} - r_{ij,T}F_{ij,T})
+ \sum_i m_i (v_{i,N}^2 - v_{i,T}^2)\Big]` (Kirkwood & Buff 1949), independent of any binning:
:func:`slab_surface_tension`.

References: Irving & Kirkwood (1950) J. Chem. Phys. 18, 817; Kirkwood & Buff (1949) J. Chem.
Phys. 17, 338; Todd, Evans & Daivis (1995) Phys. Rev. E 52, 1627 (method of planes);
Nugent & Posch (2000) Phys. Rev. E 62, 4968 (σ of the SPH van der Waals model from the slab).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..compile import codegen
from ..compile.flags import JIT


# --- per-pair forces from the compiled pair functions ------------------------------------------

def _force_module(sim, op, cmp):
    """Source, fingerprint and entry name of the module that records one operation's pair forces."""
    kernel_cls = type(sim.kernel)
    imports: dict = {}

    def alias(func, what):
        key = codegen._ref(func)
        if key not in imports:
            imports[key] = f"_{what}{len(imports)}"
        return imports[key]

    kf = alias(kernel_cls.shape, "kf")
    kdf = alias(kernel_cls.shape_derivative, "kdf")
    pf = alias(cmp.pair, "pair")
    ini = alias(cmp.init, "init") if cmp.init is not None else None
    arrays = list(op.arrays)
    dim = sim.dim
    args = ["x", "box", "nbr_start", "nbr_idx"] + [f"F_{f}" for f in arrays] + ["C", "K", "out"]
    arr = ", ".join(f"F_{f}" for f in arrays)
    tuple_dx = bool(getattr(cmp, "dx_tuple", False))
    body = ["n = x.shape[0]"]
    for d in range(dim):
        if sim.periodic[d]:
            body += [f"L{d} = box[{d}]", f"IL{d} = 1.0 / box[{d}]"]
    if not tuple_dx:
        body.append(f"dx = np.empty({dim})")
    body.append("for i in range(n):")
    loop = []
    if ini is not None:
        loop.append(f"{ini}(i, {arr}, C)")
    loop.append("for kk in range(nbr_start[i], nbr_start[i + 1]):")
    inner = ["j = nbr_idx[kk]"]
    for d in range(dim):
        inner.append(f"e{d} = x[i, {d}] - x[j, {d}]")
        if sim.periodic[d]:
            inner.append(f"e{d} -= L{d} * np.rint(e{d} * IL{d})")
        if not tuple_dx:
            inner.append(f"dx[{d}] = e{d}")
    inner.append("dxt = (" + ", ".join(f"e{d}" for d in range(dim)) + ",)")
    inner.append("r = np.sqrt(" + " + ".join(f"e{d} * e{d}" for d in range(dim)) + ")")
    inner.append("q = r * K[0]")
    inner.append(f"if q < {float(kernel_cls.q_max)!r}:")
    hit = ["w = K[1] * " + kf + "(q)", f"dwr = K[2] * {kdf}(q) / r if r > 0.0 else 0.0"]
    hit += [f"F_dvdt[i, {d}] = 0.0" for d in range(dim)]
    hit.append(f"{pf}(i, j, {'dxt' if tuple_dx else 'dx'}, r, w, dwr, {arr}, C)")
    hit += [f"out[kk, {d}] = F_dvdt[i, {d}]" for d in range(dim)]
    inner += ["    " + s for s in hit]
    loop += ["    " + s for s in inner]
    body += ["    " + s for s in loop]
    head = ["# generated by sphframe.analysis.pressure_tensor; do not edit", "import numpy as np", "import numba",
            "from sphframe.compile.flags import JIT as _FLAGS"]
    for (mod, qual), al in sorted(imports.items(), key=lambda kv: kv[1]):
        head.append(f"from {mod} import {qual} as {al}")
    src = "\n".join(head + ["", "", "@numba.njit(**_FLAGS)", f"def pair_force({', '.join(args)}):"]
                    + ["    " + s for s in body]) + "\n"
    modules = {m for m, _ in imports} | {"sphframe.compile.flags"}
    return src, codegen.fingerprint(src, modules)


@dataclass
class PairForces:
    """Forces of every neighbour pair (i, j), ordered (each unordered pair appears twice).

    ``dx``: x_i - x_j (minimum image), (P, d); ``force``: {operation label: F_ij (P, d)}, the force on
    i due to j of that operation; ``total``: their sum; ``compiled``: m_i (dv/dt)_i of the scene's own
    evaluation, (N, d); ``x``, ``v``, ``m``, ``rho``: the particles.
    """

    i: np.ndarray
    j: np.ndarray
    dx: np.ndarray
    force: dict
    x: np.ndarray
    v: np.ndarray
    m: np.ndarray
    rho: np.ndarray
    compiled: np.ndarray
    periodic: tuple = ()
    box: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lo: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def total(self) -> np.ndarray:
        return sum(self.force.values()) if self.force else np.zeros_like(self.dx)

    def on_particles(self, label=None) -> np.ndarray:
        """Sum_j F_ij per particle (N, d), of one operation or of all."""
        f = self.total if label is None else self.force[label]
        out = np.zeros((len(self.m), self.dx.shape[1]))
        np.add.at(out, self.i, f)
        return out

    @property
    def residual(self) -> np.ndarray:
        """Sum check, per particle: sum_j F_ij - m_i (dv/dt)_i (round-off if every force is pairwise)."""
        return self.on_particles() - self.compiled


def pair_forces(sim, evaluate: bool = True) -> PairForces:
    """Per-pair forces of every operation of ``sim`` that writes ``dvdt`` in a pair loop.

    With ``evaluate`` (default) the scene is first evaluated at its current state, so that every
    field the pair functions read is complete and current; the state itself is not changed (the
    rates and derived fields are, exactly as by one rate evaluation).
    """
    if evaluate:
        sim.evaluate()
    f = sim.fields
    ops = []
    for op in sim.ops:
        cmp = op.compiled()
        if cmp.pair is not None and "dvdt" in op.writes:
            # a ``post`` part that rescaled the accumulated force would break the pair decomposition;
            # PairForces.residual (the sum check) shows it
            ops.append((op, cmp))
    kernel = sim.kernel
    hs = [cmp.h if cmp.h is not None else kernel.h for _, cmp in ops]
    cutoff = kernel.q_max * max(hs) if hs else kernel.support
    start, idx = sim.neighbours(cutoff)
    start = np.asarray(start)
    idx = np.asarray(idx)
    n = sim.n
    ii = np.repeat(np.arange(n), np.diff(start)).astype(np.int64)
    jj = idx[: start[-1]].astype(np.int64)
    x = f["x"]
    dx = x[ii] - x[jj]
    for d in range(sim.dim):
        if sim.periodic[d]:
            L = sim._box[d]
            dx[:, d] -= L * np.rint(dx[:, d] * (1.0 / L))
    forces = {}
    for (op, cmp), h in zip(ops, hs):
        src, fp = _force_module(sim, op, cmp)
        mod = codegen.load(src, fp, prefix="sphframe_pairforce")
        arrays = []
        for name in op.arrays:
            a = f[name]
            arrays.append(a.copy() if name in op.writes else a)  # writes go to scratch copies
        consts = tuple(float(v) for v in cmp.constants) if cmp.constants else (0.0,)
        out = np.zeros((len(jj), sim.dim))
        mod.pair_force(x, sim._box, start, idx, *arrays, consts, kernel.constants(sim.dim, h), out)
        label = f"{op.kind}:{op.name}"
        forces[label] = forces.get(label, 0.0) + out[: len(jj)] * f["m"][ii, None]
    return PairForces(i=ii, j=jj, dx=dx, force=forces, x=x.copy(), v=f["v"].copy(), m=f["m"].copy(),
                      rho=f["rho"].copy() if "rho" in f else np.full(n, np.nan),
                      compiled=f["m"][:, None] * f["dvdt"], periodic=tuple(sim.periodic), box=sim._box.copy(),
                      lo=sim._lo.copy())


# --- building a scene at a stored frame ----------------------------------------------------------

def simulation_at(ds, frame: int = -1, scenario=None, overrides=()):
    """The scene of a run (``ds``: a dataset written by ``sphframe run``), in the state of one frame.

    Built from ``scenario`` (a YAML path) if given, else from the resolved scenario stored in the
    file (``scenario_yaml``).  The positions, velocities and every evolved field are set from the
    frame; the masses from the file.
    """
    from ..scenario.build import build_from_file, build_simulation
    from ..scenario.load import apply_override, parse_yaml, validate

    if scenario is not None:
        sim = build_from_file(scenario, overrides)
    else:
        data = parse_yaml(ds.attrs["scenario_yaml"], "scenario_yaml")
        for o in overrides:
            apply_override(data, o)
        sim = build_simulation(validate(data, "scenario_yaml"), data)
    names = ["x", "v", "m"] + [s for s, _ in sim.evolved]
    for name in dict.fromkeys(names):
        if name not in ds:
            raise ValueError(f"the run lacks the field '{name}', which the scene needs")
        var = ds[name]
        val = var.isel(time=frame).values if "time" in var.dims else var.values
        if val.shape != sim.fields[name].shape:
            raise ValueError(f"field '{name}' has shape {val.shape} in the run, {sim.fields[name].shape} in the scene")
        sim.fields[name][...] = val
    sim.time = float(ds["time"].values[frame]) if "time" in ds else 0.0
    return sim


# --- tensors ------------------------------------------------------------------------------------

def particle_virial(pf: PairForces, label=None, kinetic: bool = True) -> np.ndarray:
    r"""Per-particle virial :math:`m_i v_i\otimes v_i + \tfrac12\sum_j r_{ij}\otimes F_{ij}`, (N, d, d)
    (force times length; divide by the volume m/ρ for a pressure)."""
    f = pf.total if label is None else pf.force[label]
    d = pf.dx.shape[1]
    W = np.zeros((len(pf.m), d, d))
    np.add.at(W, pf.i, 0.5 * pf.dx[:, :, None] * f[:, None, :])
    if kinetic:
        W += pf.m[:, None, None] * pf.v[:, :, None] * pf.v[:, None, :]
    return W


def particle_pressure_tensor(pf: PairForces, label=None, kinetic: bool = True) -> np.ndarray:
    """Per-particle pressure tensor, the virial divided by the particle volume m_i/ρ_i, (N, d, d)."""
    return particle_virial(pf, label, kinetic) * (pf.rho / pf.m)[:, None, None]


def _unit(normal, dim):
    n = np.asarray(normal, float)
    if n.shape != (dim,) or not np.linalg.norm(n) > 0:
        raise ValueError(f"the normal needs {dim} components, not all zero")
    return n / np.linalg.norm(n)


def _periodic_normal(pf, n):
    """Box length along n if n is a periodic coordinate axis, else 0 (a tilted normal needs non-periodic axes)."""
    hits = [d for d in range(len(n)) if abs(n[d]) > 0]
    if any(pf.periodic[d] for d in hits):
        if len(hits) != 1:
            raise ValueError("a plane normal with a component along a periodic axis must be that coordinate axis")
        return float(pf.box[hits[0]]), float(pf.lo[hits[0]])
    return 0.0, 0.0


def plane_forces(pf: PairForces, normal, positions, label=None, window=None) -> np.ndarray:
    r"""Method of planes: the force :math:`\Phi(s)` across each plane :math:`n\cdot x = s`, (S, d).

    :math:`\Phi(s) = \sum_{i\ \mathrm{above},\ j\ \mathrm{below}} F_{ij}`: the force that the side
    below exerts on the side above; :math:`P_{n\cdot}(s) = \Phi(s)/A` with A the plane's area (length
    in 2D).  ``window`` = (t_min, t_max, tangent): count only the pairs whose segment crosses the
    plane at a tangential coordinate ``tangent . x`` in that range (a drop's interior, say).  On a
    periodic axis (n along it) a segment crossing a periodic image of the plane counts.
    """
    n = _unit(normal, pf.dx.shape[1])
    f = pf.total if label is None else pf.force[label]
    s_i = pf.x[pf.i] @ n
    s_j = s_i - pf.dx @ n                      # the partner's coordinate, unwrapped along the pair
    L, _ = _periodic_normal(pf, n)
    out = np.zeros((len(positions), f.shape[1]))
    for k, s in enumerate(np.asarray(positions, float)):
        if L > 0:
            cross = np.floor((s_i - s) / L) - np.floor((s_j - s) / L) > 0
        else:
            cross = (s_i > s) & (s_j <= s)
        if window is not None:
            tmin, tmax, tan = window
            tan = np.asarray(tan, float)
            above = s_i[cross] - s
            if L > 0:  # distance above the image of the plane that the segment crosses
                above = above - L * np.floor(above / L)
            frac = above / (pf.dx[cross] @ n)     # crossing pairs have s_i > s_j: no division by 0
            tc = (pf.x[pf.i][cross] - frac[:, None] * pf.dx[cross]) @ tan
            sel = (tc >= tmin) & (tc <= tmax)
            out[k] = f[cross][sel].sum(0)
        else:
            out[k] = f[cross].sum(0)
    return out


@njit(**JIT)
def _ik_bins(si, dsn, W, edges, period, lo, out):
    """Share each pair's W (P, d, d) among the bins its segment [si - dsn, si] crosses."""
    nb = len(edges) - 1
    width = edges[1] - edges[0]
    for p in range(len(si)):
        a = si[p] - dsn[p]
        b = si[p]
        if a > b:
            a, b = b, a
        length = b - a
        if period > 0:  # shift the segment so that it starts inside the box
            sh = period * math.floor((a - lo) / period)
            a -= sh
            b -= sh
        if length <= 0.0:
            k = int(math.floor((b - edges[0]) / width))
            if period > 0:
                k = k % nb
            if 0 <= k < nb:
                out[k] += W[p]
            continue
        k0 = int(math.floor((a - edges[0]) / width))
        k1 = int(math.floor((b - edges[0]) / width))
        for k in range(k0, k1 + 1):
            lo_k = edges[0] + k * width
            ov = min(b, lo_k + width) - max(a, lo_k)
            if ov <= 0.0:
                continue
            kk = k % nb if period > 0 else k
            if 0 <= kk < nb:
                out[kk] += W[p] * (ov / length)


def profile(pf: PairForces, normal, edges, area, label=None, kinetic: bool = True):
    r"""Irving–Kirkwood pressure-tensor profile along ``normal`` in bins ``edges`` (uniform), (B, d, d).

    Configurational part: :math:`\tfrac12 r_{ij}\otimes F_{ij}` of every ordered pair, shared among
    the bins along its segment by length; convective part: :math:`m v\otimes v` of the particles in
    each bin; both divided by the bin volume ``area`` × width.  Returns (bin centres, tensor).
    On a periodic normal axis the edges must tile the box.
    """
    edges = np.asarray(edges, float)
    if len(edges) < 2 or not np.allclose(np.diff(edges), edges[1] - edges[0]):
        raise ValueError("profile bins must be uniform, with at least two edges")
    n = _unit(normal, pf.dx.shape[1])
    d = pf.dx.shape[1]
    f = pf.total if label is None else pf.force[label]
    W = 0.5 * pf.dx[:, :, None] * f[:, None, :]
    L, lo = _periodic_normal(pf, n)
    if L > 0 and not (abs(edges[-1] - edges[0] - L) < 1e-9 * L):
        raise ValueError(f"on a periodic axis the profile bins must tile the box (length {L:g})")
    out = np.zeros((len(edges) - 1, d, d))
    s_i = pf.x[pf.i] @ n
    _ik_bins(s_i, pf.dx @ n, np.ascontiguousarray(W), edges, L, edges[0] if L > 0 else lo, out)
    if kinetic:
        s = pf.x @ n
        if L > 0:
            s = edges[0] + np.mod(s - edges[0], L)
        k = np.floor((s - edges[0]) / (edges[1] - edges[0])).astype(int)
        ok = (k >= 0) & (k < len(edges) - 1)
        np.add.at(out, k[ok], pf.m[ok, None, None] * pf.v[ok, :, None] * pf.v[ok, None, :])
    width = edges[1] - edges[0]
    return 0.5 * (edges[1:] + edges[:-1]), out / (area * width)


def slab_surface_tension(pf: PairForces, normal_axis: int = 1, area=None, interfaces: int = 2,
                         kinetic: bool = True) -> dict:
    r"""Surface tension of a planar slab from the anisotropy of the total virial (Kirkwood & Buff):

    .. math:: \sigma = \frac{1}{n_{if} A}\Big[\tfrac12\sum_{i \ne j}\big(r_{ij,N} F_{ij,N} - r_{ij,T} F_{ij,T}\big)
              + \sum_i m_i\big(v_{i,N}^2 - v_{i,T}^2\big)\Big] = \frac{1}{n_{if}}\int (P_N - P_T)\,ds

    (2D: T the other axis; 3D: the mean of the two tangential axes).  ``area``: the interface area
    (length in 2D), default the periodic box across the normal.  Returns ``{"sigma", "by_term":
    {label: sigma part}, "kinetic"}``.
    """
    d = pf.dx.shape[1]
    tang = [a for a in range(d) if a != normal_axis]
    if area is None:
        if not all(pf.periodic[a] for a in tang):
            raise ValueError("the slab needs periodic axes along the interface (or give its area)")
        area = float(np.prod([pf.box[a] for a in tang]))

    def aniso(f):
        vn = 0.5 * np.sum(pf.dx[:, normal_axis] * f[:, normal_axis])
        vt = np.mean([0.5 * np.sum(pf.dx[:, a] * f[:, a]) for a in tang])
        return vn - vt

    by = {k: aniso(f) / (interfaces * area) for k, f in pf.force.items()}
    kin = 0.0
    if kinetic:
        kin = (np.sum(pf.m * pf.v[:, normal_axis] ** 2)
               - np.mean([np.sum(pf.m * pf.v[:, a] ** 2) for a in tang])) / (interfaces * area)
    return {"sigma": float(sum(by.values()) + kin), "by_term": {k: float(v) for k, v in by.items()},
            "kinetic": float(kin), "area": area}


def central_mechanical_pressure(pf: PairForces, centre, half_width: float, planes: int = 21, label=None) -> dict:
    r"""Mechanical pressure in the central square (cube) of side 2 ``half_width`` of a drop, by the
    method of planes: for each axis a, the force across planes :math:`x_a = c_a + s`,
    :math:`|s| \le` ``half_width`` (``planes`` of them, evenly spaced), counted only where the pair's
    segment crosses within ``half_width`` of the centre along the other axes, divided by the area of
    that window: :math:`P_{aa}`, averaged over the planes (the Irving–Kirkwood volume average of the
    square).  A single plane through a lattice-like arrangement depends on where it cuts a cell;
    the average does not.  Returns ``{"p": mean of the P_aa, "P": [P_aa]}``.
    """
    d = pf.dx.shape[1]
    c = np.asarray(centre, float)
    f = pf.total if label is None else pf.force[label]
    offsets = np.linspace(-half_width, half_width, planes) if planes > 1 else np.zeros(1)
    Paa = []
    for a in range(d):
        s_i = pf.x[pf.i, a]
        s_j = s_i - pf.dx[:, a]
        acc = 0.0
        for off in offsets:
            s0 = c[a] + off
            cross = (s_i > s0) & (s_j <= s0)
            frac = (s_i[cross] - s0) / pf.dx[cross, a]
            xc = pf.x[pf.i][cross] - frac[:, None] * pf.dx[cross]
            inside = np.ones(int(cross.sum()), bool)
            for b in range(d):
                if b != a:
                    inside &= np.abs(xc[:, b] - c[b]) <= half_width
            acc += f[cross][inside, a].sum() / (2.0 * half_width) ** (d - 1)
        Paa.append(float(acc / len(offsets)))
    return {"p": float(np.mean(Paa)), "P": Paa}


def over_frames(ds, func, frames, scenario=None, overrides=()):
    """``func(pair_forces, k)`` for each frame index in ``frames`` of the run ``ds`` (one scene built
    once, its state set from each frame): the list of the results."""
    sim = None
    out = []
    for k in frames:
        if sim is None:
            sim = simulation_at(ds, int(k), scenario, overrides)
        else:
            for name in dict.fromkeys(["x", "v", "m"] + [s for s, _ in sim.evolved]):
                var = ds[name]
                sim.fields[name][...] = var.isel(time=int(k)).values if "time" in var.dims else var.values
            sim.time = float(ds["time"].values[int(k)])
        out.append(func(pair_forces(sim), int(k)))
    return out


def block_mean(values, blocks: int = 5) -> dict:
    """Mean of a correlated time series and its uncertainty from ``blocks`` consecutive block means
    (standard error of the block means; Flyvbjerg & Petersen 1989).  Also the plain std."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    nb = min(blocks, len(v))
    if nb < 2:
        return {"mean": float(v.mean()) if len(v) else float("nan"), "error": float("nan"), "std": float("nan"), "n": len(v)}
    bm = [b.mean() for b in np.array_split(v, nb)]
    return {"mean": float(v.mean()), "error": float(np.std(bm, ddof=1) / math.sqrt(nb)), "std": float(v.std()),
            "n": len(v)}
