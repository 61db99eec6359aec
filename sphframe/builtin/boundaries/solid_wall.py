"""Solid walls of any shape: dummy particles with normals (Adami, Hu & Adams 2012), fixed or moving."""
from __future__ import annotations

import math
from typing import Annotated, ClassVar, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ...components.boundary import Axis, Boundary, BoundaryParams
from ...geometry import lattice as _lat
from ...geometry.shapes import Shape

# Shepard sums over each wall particle's fluid neighbours (one pass over its rows of the neighbour
# list), generated per kernel through sphframe.compile.codegen.generated like no_slip_wall's.
_SUMS_BODY = """@numba.njit(**_JIT)
def solid_sums(x, box, pmask, start, idx, w0, w1, solid, v, p, rho, c, inv_h, cw, q_max):
    n = w1 - w0
    dim = x.shape[1]
    S = np.zeros(n)
    sv = np.zeros((n, dim))
    sr = np.zeros((n, dim))
    sp = np.zeros(n)
    srho = np.zeros(n)
    sc = np.zeros(n)
    dx = np.empty(dim)
    for a in range(n):
        w = w0 + a
        for k in range(start[w], start[w + 1]):
            j = idx[k]
            if solid[j]:
                continue
            r2 = 0.0
            for d in range(dim):
                e = x[w, d] - x[j, d]
                if pmask[d]:
                    e -= box[d] * np.rint(e / box[d])
                dx[d] = e
                r2 += e * e
            q = math.sqrt(r2) * inv_h
            if q >= q_max:
                continue
            W = cw * _kf(q)
            S[a] += W
            for d in range(dim):
                sv[a, d] += W * v[j, d]
                sr[a, d] += W * rho[j] * dx[d]
            sp[a] += W * p[j]
            srho[a] += W * rho[j]
            sc[a] += W * c[j]
    return S, sv, sr, sp, srho, sc


@numba.njit(**_JIT)
def _sep(x, j, p, box, pmask, e):
    # e = x[j] - p (the nearest periodic image along the periodic axes); returns |e|^2
    r2 = 0.0
    for d in range(x.shape[1]):
        t = x[j, d] - p[d]
        if pmask[d]:
            t -= box[d] * np.rint(t / box[d])
        e[d] = t
        r2 += t * t
    return r2


@numba.njit(**_JIT)
def solid_mirror(x, box, pmask, start, idx, w0, w1, solid, v, xm, inv_h, cw, q_max, tol):
    # the fluid's velocity at the mirror points xm[a] of the wall particles w0 + a: a first-order weighted
    # least-squares fit v(y) = c0 + (y - xm) . C around xm, over the neighbour list of the fluid particle
    # nearest to xm among the wall particle's own neighbours (its host); ok[a] = False where there is no host
    # within the support or the fit is singular
    n = w1 - w0
    dim = x.shape[1]
    out = np.zeros((n, dim))
    ok = np.zeros(n, np.bool_)
    e = np.empty(dim)
    M = np.empty((dim + 1, dim + 1))
    R = np.empty((dim + 1, dim))
    C = np.empty((dim, dim))
    sup2 = (q_max / inv_h) ** 2
    for a in range(n):
        w = w0 + a
        host = -1
        best = sup2
        for k in range(start[w], start[w + 1]):
            j = idx[k]
            if solid[j]:
                continue
            if _sep(x, j, x[w], box, pmask, e) >= sup2:
                continue  # beyond the support (a list entry of the skin): the host must not depend on the skin
            r2 = _sep(x, j, xm[a], box, pmask, e)
            if r2 < best:
                best = r2
                host = j
        if host < 0:
            continue
        M[:, :] = 0.0
        R[:, :] = 0.0
        for kk in range(start[host], start[host + 1] + 1):
            j = host if kk == start[host + 1] else idx[kk]
            if solid[j] or (j != host and _sep(x, j, x[host], box, pmask, e) >= sup2):
                continue  # a wall particle, or a skin entry of the host's list
            q = math.sqrt(_sep(x, j, xm[a], box, pmask, e)) * inv_h
            if q >= q_max:
                continue
            W = cw * _kf(q)
            M[0, 0] += W
            for d in range(dim):
                M[0, d + 1] += W * e[d]
                M[d + 1, 0] += W * e[d]
                R[0, d] += W * v[j, d]
                for b in range(dim):
                    M[d + 1, b + 1] += W * e[d] * e[b]
                    R[d + 1, b] += W * e[d] * v[j, b]
        S = M[0, 0]
        if S <= 0.0:
            continue
        # singular (or nearly): the smallest eigenvalue of the centred second moments against tol h^2 (a
        # stencil whose spread across some direction is under sqrt(tol) h: a thin film, a nearly collinear set)
        for d in range(dim):
            for b in range(dim):
                C[d, b] = M[d + 1, b + 1] / S - M[0, d + 1] * M[0, b + 1] / S ** 2
        if np.linalg.eigvalsh(C)[0] <= tol / (inv_h * inv_h):
            continue
        c = np.linalg.solve(M, R)
        for d in range(dim):
            out[a, d] = c[0, d]
        ok[a] = True
    return out, ok
"""
_sums_cache: dict = {}
#: ``velocity: mirror`` falls back to the Shepard mean where the fit's centred second moments have an
#: eigenvalue below MIRROR_TOL h^2 (the stencil spreads less than 0.22 h across some direction)
MIRROR_TOL = 0.05


def _solid_module_for(kernel_cls):
    """The generated module of the wall sums for this kernel: ``solid_sums`` (Shepard) and ``solid_mirror``
    (the linear fit at the mirror points of ``velocity: mirror``)."""
    mod = _sums_cache.get(kernel_cls)
    if mod is None:
        from ...compile import codegen

        ref = codegen.import_ref(kernel_cls.shape)
        mod = codegen.generated("sphframe.builtin.boundaries.solid_wall", {ref: "_kf"}, _SUMS_BODY.splitlines(),
                                "sphframe_solid")
        _sums_cache[kernel_cls] = mod
    return mod


def _solid_sums_for(kernel_cls):
    return _solid_module_for(kernel_cls).solid_sums


class _Motion(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Translation(_Motion):
    """Uniform translation: :math:`v = V`, :math:`a = 0`."""

    type: Literal["translation"]
    velocity: list[float] = Field(description="the wall's velocity V", json_schema_extra={"units": "length time-1"})

    def start(self, x0, dim):
        return np.tile(np.asarray(self.velocity, float), (len(x0), 1))

    def acceleration(self, x, x0):
        return np.zeros_like(x)


class Oscillation(_Motion):
    """Harmonic oscillation about the initial position (a piston or a wavemaker paddle):
    :math:`x = x_0 + A \\sin(\\omega t)`, so :math:`v(0) = A\\omega` and :math:`a = -\\omega^2 (x - x_0)`."""

    type: Literal["oscillation"]
    amplitude: list[float] = Field(description="the displacement amplitude A (a vector)", json_schema_extra={"units": "length"})
    omega: float = Field(gt=0, description="angular frequency omega", json_schema_extra={"units": "time-1"})

    def start(self, x0, dim):
        return np.tile(np.asarray(self.amplitude, float) * self.omega, (len(x0), 1))

    def acceleration(self, x, x0):
        return -self.omega**2 * (x - x0)


class Rotation(_Motion):
    """Rigid rotation about ``center`` at angular velocity :math:`\\omega` (about z in 2D, the vector
    ``axis`` in 3D): :math:`v = \\omega \\times (x - c)`, :math:`a = \\omega \\times (\\omega \\times (x - c))`."""

    type: Literal["rotation"]
    center: list[float] = Field(description="the centre of rotation", json_schema_extra={"units": "length"})
    omega: float = Field(description="angular velocity (counter-clockwise positive)", json_schema_extra={"units": "time-1"})
    axis: list[float] = Field([0.0, 0.0, 1.0], min_length=3, max_length=3, description="rotation axis (3D)")

    def _w(self, dim):
        if dim == 2:
            return np.array([0.0, 0.0, self.omega])
        a = np.asarray(self.axis, float)
        return self.omega * a / np.linalg.norm(a)

    def _cross(self, x, dim):
        r = x - np.asarray(self.center, float)
        r3 = np.zeros((len(x), 3))
        r3[:, :dim] = r
        return np.cross(self._w(dim), r3)[:, :dim]

    def start(self, x0, dim):
        return self._cross(x0, dim)

    def acceleration(self, x, x0):
        dim = x.shape[1]
        v = self._cross(x, dim)
        v3 = np.zeros((len(x), 3))
        v3[:, :dim] = v
        return np.cross(self._w(dim), v3)[:, :dim]


Motion = Annotated[Union[Translation, Oscillation, Rotation], Field(discriminator="type")]


class SolidWallParams(BoundaryParams):
    axes: list[Axis] = Field(default_factory=list, description="not used: a solid wall acts where its region is")
    region: Shape = Field(description="the solid (a shape: box, sphere/circle, cylinder, polygon, half_space, mesh, "
                          "union, intersection, difference); its particles fill it to 'thickness' below its surface")
    condition: Literal["no_slip", "free_slip"] = Field(
        "no_slip", description="'no_slip': wall velocity 2 v_wall - <v_f>; 'free_slip': only the normal component "
        "is mirrored, the tangential one is the fluid's <v_f> (no shear)")
    velocity: Literal["shepard", "mirror"] = Field(
        "shepard", description="the fluid velocity <v_f> that the condition reflects: 'shepard': the kernel-weighted "
        "mean of the fluid neighbours (Adami et al. 2012); 'mirror': the fluid's velocity at the wall particle's "
        "mirror image across the surface, x_w + 2 d n_w, from a linear least-squares fit to the same neighbours "
        "(exact for a linear velocity field whatever the particles' arrangement; one process only)")
    thickness: float | None = Field(
        None, gt=0, description="depth of the wall layer (default: the largest neighbour cut-off of the scene's "
        "terms and equation of state, long-range cohesion included)", json_schema_extra={"units": "length"})
    layout: Literal["lattice", "rings"] = Field(
        "lattice", description="where the wall particles stand: 'lattice': the fluid's lattice points inside the "
        "solid (the default); 'rings': a circle (2D) only, concentric rings at depths (k + 1/2) spacing below its "
        "surface, every particle at the same depth (sphframe.geometry.lattice.rings)")
    spacing: float | None = Field(None, gt=0, description="wall lattice spacing (default: the fluid's)",
                                  json_schema_extra={"units": "length"})
    origin: list[float] | None = Field(None, description="lattice origin (default: the domain's lower corner, as "
                                       "the fluid's 'fill')", json_schema_extra={"units": "length"})
    group: str = Field("solid", description="name of the wall's particle group (one per solid_wall)")
    motion: Motion | None = Field(None, description="prescribed motion: {type: translation, velocity}, "
                                  "{type: oscillation, amplitude, omega} or {type: rotation, center, omega}")
    min_pressure: float | None = Field(
        None, description="lower bound of the extrapolated wall pressure (0: no suction by the wall, for "
        "free-surface flows; default: none)", json_schema_extra={"units": "mass length-1 time-2"})
    penetration: Literal["push", "error", "allow"] = Field(
        "push", description="what happens to a fluid particle that the drift puts inside the (fixed) solid: "
        "'push': moved back onto the surface (no penetration); 'error': the run stops, naming the particle and "
        "this solid (deeper than half a spacing); 'allow': nothing (sphframe < issue 12)")
    acceleration: list[float] | None = Field(
        None, description="body acceleration g in the wall-pressure extrapolation (default: the sum of the scene's "
        "body-force terms' Term.body_acceleration)", json_schema_extra={"units": "length time-2"})


class SolidWall(Boundary):
    """A solid wall of any shape made of dummy particles with normals: the generalised wall boundary
    condition of Adami, Hu & Adams (2012), for a shape of the scene's geometry, fixed or moving with
    a prescribed motion.

    The wall particles are the fluid's lattice points inside the solid within ``thickness`` of its
    surface (:func:`sphframe.geometry.shell`; for a circle in 2D with ``layout: rings``, concentric rings
    at depths :math:`(k + 1/2)\\Delta`, :func:`sphframe.geometry.lattice.rings`), each with the outward unit normal
    :math:`n_w = \\nabla\\phi/|\\nabla\\phi|` of the solid's signed distance.  Before every pair loop that
    reads them, each wall particle takes from its fluid neighbours :math:`f` (Shepard sums, Adami et
    al. 2012 eqs. 22-28):

    .. math::

        \\bar v_w = \\frac{\\sum_f v_f W_{wf}}{\\sum_f W_{wf}}, \\qquad
        p_w = \\frac{\\sum_f p_f W_{wf} + (g - a_w)\\cdot\\sum_f \\rho_f (x_w - x_f) W_{wf}}{\\sum_f W_{wf}},
        \\qquad \\rho_w = \\rho(p_w),

    and the velocity the terms see, :math:`\\tilde v_w = 2 v_w - \\bar v_w` (no slip) or
    :math:`\\tilde v_w = \\bar v_w + 2[(v_w - \\bar v_w)\\cdot n_w]\\, n_w` (free slip: only the normal
    component is mirrored, the tangential one is the fluid's, so no shear), with :math:`v_w, a_w` the
    wall's own velocity and acceleration.  :math:`\\rho(p)` is the EOS inverse where it has one, else
    the Shepard density; the sound speed follows from it.  Wall particles without fluid neighbours keep
    :math:`v_w` and their last pressure.

    With ``velocity: mirror`` the :math:`\\bar v_w` that the condition reflects is instead the fluid's velocity
    at the wall particle's mirror image across the surface, :math:`x_m = x_w + 2 d_w n_w` (:math:`d_w` its
    depth), from a first-order weighted least-squares fit around :math:`x_m`,

    .. math::

        \\min_{c_0, C} \\sum_f W(|x_f - x_m|)\\,\\big|v_f - c_0 - C\\,(x_f - x_m)\\big|^2,
        \\qquad \\bar v_w = c_0,

    over the neighbour list of the fluid particle nearest to :math:`x_m` (the fit of the ghost nodes of
    Marrone et al. 2011 and of mDBC, English et al. 2022, for the velocity).  It continues a linear velocity
    field into the wall exactly, whatever the particles' arrangement; the Shepard mean is exact only where
    the fluid sits symmetrically about the mirror point (a lattice: on a jittered one it misses by several
    per cent of the field's change over a spacing, ``tests/physics/test_solid_wall_mirror.py``).  In the
    flows measured so far the two give the same result: the cylinder channel's approach flow keeps its
    no-slip planes within 0.01 spacings of the walls with either, circular Couette's torque moves by
    0.2 % (docs/engineering.md, "The approach flow", session 14) and the Schäfer & Turek cylinder's c_D by
    0.15 % (session 15).  Where it differs is in the wall's force sum on a given field: on circular Couette's
    exact profile the mirror fit reads the wall stress -4.5, -1.1, -0.7 % low at R1/dx = 5, 10, 20, the
    Shepard mean -11.1, -6.3, -3.1 % (``benchmarks/couette_wall_stress.py --exact-field``).  Where no fluid particle lies within the
    support of :math:`x_w`, the fit's stencil spreads less than :math:`0.22 h` across some direction
    (``MIRROR_TOL``: a thin film) or the particle's normal is that of a buried face, the Shepard mean is used.
    One process only (refused on MPI ranks, exit 2).

    Motion (``motion``): the wall's particles are advanced by the scene's integrator like fluid
    particles, with the exact rigid-body acceleration of the prescribed motion in place of the pair
    forces: translation (:math:`a = 0`), oscillation (:math:`a = -\\omega^2 (x - x_0)`, so
    :math:`x = x_0 + A\\sin\\omega t`) or rotation (:math:`a = \\omega\\times(\\omega\\times(x-c))`); the
    normals turn with the body (the best-fit rotation of its particles, Kabsch 1976).  Without a motion
    the particles are reset to their place after every drift.

    Leaks (issue 12, docs/engineering.md "Leaks through solid_wall"): three additions keep water out
    of thin and touching solids.  (1) Normals of *buried* faces: where a particle's nearest face lies
    on another solid or the domain's end (a box standing on a floor), its normal is replaced by the
    kernel-weighted direction to the fluid-accessible lattice points within the support
    (:meth:`_exposed_normals`); all other normals are the geometric ones.  (2) ``min_pressure``:
    :math:`p_w \\leftarrow \\max(p_w, p_{\\min})` after the extrapolation (0 for free-surface flows: a wall
    never sucks water in; the clamp of PySPH's ``ClampWallPressure``).  (3) ``penetration``: a fluid
    particle the drift has put inside a fixed solid (:math:`\\phi < 0`) is moved back onto its surface,
    :math:`x \\leftarrow x - \\phi\\, \\nabla\\phi/|\\nabla\\phi|` (``push``, the default), or stops the run with
    its id and the solid's YAML path (``error``, deeper than half a spacing), or is left (``allow``).

    The force of the fluid on the wall is :math:`F = \\sum_w m_w (\\dot v_w - g)` over the wall's
    particles of the last evaluation (``force``; the pair forces between wall particles of one body
    cancel), recorded before the rates are zeroed; see :mod:`sphframe.analysis.forces`.

    Reference: S. Adami, X. Y. Hu, N. A. Adams, J. Comput. Phys. 231, 7057-7075 (2012);
    S. Marrone et al., Comput. Methods Appl. Mech. Engrg. 200, 1526-1542 (2011) and A. English et al.,
    Comp. Part. Mech. 9, 1-15 (2022) (the mirror-point fit);
    W. Kabsch, Acta Cryst. A 32, 922 (1976) (best-fit rotation).
    """

    name: ClassVar[str] = "solid_wall"
    reference: ClassVar[str] = "Adami, Hu & Adams (2012) JCP 231, 7057"
    Params = SolidWallParams
    group: ClassVar[str] = "solid"
    prepares: ClassVar[tuple[str, ...]] = ("v", "p", "rho", "c")

    @staticmethod
    def example_params(dim):
        """A floor (the half-space below z = 0), fixed; and a turning disc or ball, free slip."""
        normal = [0.0] * (dim - 1) + [1.0]
        return [{"region": {"type": "half_space", "point": [0.0] * dim, "normal": normal}},
                {"region": {"type": "sphere", "center": [0.5] * dim, "radius": 0.2}, "condition": "free_slip",
                 "motion": {"type": "rotation", "center": [0.5] * dim, "omega": 1.0}}]

    def __init__(self, params=None, context=None):
        super().__init__(params, context)
        self.group = self.params.group  # one group per solid wall, named in the scenario
        self.force = None

    # -- particles ---------------------------------------------------------------------------------
    def thickness(self, context, dp) -> float:
        if self.params.thickness is not None:
            return float(self.params.thickness)
        cut = getattr(context, "cutoff", None)
        if not cut:
            cut = context.kernel.support if context.kernel is not None else 3.0 * dp
        return float(cut)

    def origin(self, context) -> np.ndarray:
        if self.params.origin is not None:
            if len(self.params.origin) != context.dim:
                raise ValueError(f"origin needs {context.dim} coordinates")
            return np.asarray(self.params.origin, float)
        if context.bounds is not None:
            return np.asarray([b[0] for b in context.bounds], float)
        return np.zeros(context.dim)

    def generate(self, context, groups):
        p, dim = self.params, context.dim
        p.region.check(dim, "region")
        dp = p.spacing or context.dp
        self._dp = dp
        if not dp:
            raise ValueError("give the wall 'spacing': the initial conditions define no particle spacing")
        if p.layout == "rings":
            if dim != 2 or getattr(p.region, "type", None) not in ("circle", "sphere"):
                raise ValueError("layout: rings needs a circle in 2D as the region ({type: circle, center, radius}); "
                                 "for other solids use layout: lattice")
            x, depth, nrm = _lat.rings(p.region.center, p.region.radius, dp, self.thickness(context, dp))
        else:
            x, depth, nrm = _lat.shell(p.region, dim, dp, self.thickness(context, dp), self.origin(context),
                                       clip=context.bounds, periodic=context.periodic)
        if len(x) == 0:
            raise ValueError(f"the region holds no lattice point at spacing {dp:g} within the wall thickness")
        for name, vec in (("acceleration", p.acceleration),):
            if vec is not None and len(vec) != dim:
                raise ValueError(f"{name} needs {dim} components")
        if p.motion is not None:
            for name in ("velocity", "amplitude", "center"):
                vec = getattr(p.motion, name, None)
                if vec is not None and len(vec) != dim:
                    raise ValueError(f"motion.{name} needs {dim} components")
        self._x0, self._n0, self._depth = x.copy(), nrm, depth
        self._n_geo = nrm  # the geometric normals (self._n0: with the buried ones replaced, at the setup)
        v = np.zeros_like(x) if p.motion is None else p.motion.start(x, dim)
        rhos = [g["rho"] for g in groups if "rho" in g]
        masses = np.concatenate([g["m"] for g in groups]) if groups else np.array([])
        if masses.size == 0:
            raise ValueError("a solid wall takes the fluid's density, but there are no fluid particles")
        rho = float(np.median(np.concatenate(rhos))) if rhos else float(np.median(masses)) / dp**dim
        self._rho0 = rho
        out = {"x": x, "v": v, "m": np.full(len(x), rho * dp**dim), "rho": np.full(len(x), rho)}
        for name in sorted(set().union(*(g.keys() for g in groups)) - {"x", "v", "m", "rho"}):
            vals = [np.asarray(g[name], float) for g in groups if name in g]
            if vals and all(a.ndim == 1 for a in vals):  # e.g. an isothermal wall at the fluid's median T
                out[name] = np.full(len(x), float(np.median(np.concatenate(vals))))
        return out

    def sdf(self, x) -> np.ndarray:
        """Signed distance of points to the wall's solid at its initial place (negative inside)."""
        return self.params.region.sdf(np.asarray(x, float))

    # -- the time loop -----------------------------------------------------------------------------
    def apply(self, sim) -> None:
        if self.params.motion is not None:
            return  # moved by the integrator, with the prescribed acceleration
        sl = slice(self.offset, self.offset + self.count)
        sim.fields["x"][sl] = self._x0
        sim.fields["v"][sl] = 0.0
        if self.params.penetration != "allow" and hasattr(self, "_solid"):
            self._penetration(sim)

    def _penetration(self, sim) -> None:
        """No penetration (issue 12).  ``push``: a fluid particle that the drift has put inside the solid
        (:math:`\\phi(x_i) < 0`) is moved back onto its surface along the outward normal,
        :math:`x_i \\leftarrow x_i - \\phi(x_i)\\, n(x_i)`, :math:`n = \\nabla\\phi/|\\nabla\\phi|`; its
        velocity is left to the pair forces (the continuity equation then compresses it against the
        wall).  Counted in ``pushed``.  ``error``: a fluid particle deeper than half a wall spacing inside
        (:math:`\\phi < -\\Delta/2`) stops the run with its global id and this solid's YAML path."""
        x = sim.fields["x"]
        fl = self._fluid_rows
        phi = self.params.region.sdf(x[fl])
        if self.params.penetration == "error":
            if sim.exchange is not None:  # MPI ranks: the deepest over every rank's owned rows (collective)
                hit = sim.exchange.deepest_inside(phi, fl, -0.5 * self._dp, x)
            else:
                hit = None
                bad = phi < -0.5 * self._dp
                if bad.any():
                    k = int(np.argmin(phi))
                    row = int(fl[k])
                    hit = (int(sim.particle_ids[row]), float(phi[k]), int(bad.sum()), x[row], "")
            if hit is not None:
                from ...errors import SimulationError

                gid, depth, count, xi, note = hit
                raise SimulationError(
                    f"fluid particle {gid} is inside the solid {self._where} by {-depth:.3g} (more than "
                    f"half the wall spacing {self._dp:g}; {count} fluid particle(s) in all) at "
                    f"x = {np.array2string(xi, precision=4)}: it went through the wall. Try a smaller time "
                    f"step, min_pressure: 0 on the wall (free-surface flows), or penetration: push{note}",
                    step=sim.step, time=sim.time, particle=gid, quantity="x")
            return
        bad = phi < 0.0
        if not bad.any():
            return
        rows = fl[bad]
        n = _lat.normals(self.params.region, x[rows], self._dp)
        x[rows] -= phi[bad][:, None] * n
        self.pushed += int(bad.sum())

    def _setup(self, sim):
        if self.params.acceleration is not None:
            g = np.asarray(self.params.acceleration, float)
        else:  # the terms' Term.body_acceleration, summed
            g = sim.body_acceleration()
            g = np.zeros(sim.dim) if g is None else g
        self._g = g
        solid = np.zeros(sim.n, bool)
        for b in sim.boundaries:
            if b.count:
                solid[b.offset:b.offset + b.count] = True
        self._solid = solid
        self._fluid_rows = np.nonzero(~solid)[0]
        self.pushed = 0
        k = next((k for k, b in enumerate(sim.boundaries) if b is self), None)
        self._where = (f"boundaries[{k}].region" if k is not None else "region") + \
            f" ('{self.name}', group '{self.params.group}')"
        evolved = {name for name, _ in sim.evolved}
        self._state0 = {k: sim.fields[k][self.offset:self.offset + self.count].copy()
                        for k in ("rho",) if k in evolved}
        self._zero = np.zeros(sim.n)
        self._rho_uniform = np.full(sim.n, self._rho0)
        self._v_true = None
        self._n0 = self._exposed_normals(sim)

    def _fluid_space(self, sim, pts) -> np.ndarray:
        """Whether points lie where fluid can be: inside the domain's bounds (on its non-periodic axes)
        and outside every solid wall of the scene."""
        ok = np.ones(len(pts), bool)
        if sim.bounds is not None:
            for d, (lo, hi) in enumerate(sim.bounds):
                if not (d < len(sim.periodic) and sim.periodic[d]):
                    ok &= (pts[:, d] > lo) & (pts[:, d] < hi)
        for b in sim.boundaries:
            if b.count and hasattr(b, "sdf") and hasattr(b, "_x0"):
                ok[ok] &= b.sdf(pts[ok]) > 0.0
        return ok

    def _exposed_normals(self, sim) -> np.ndarray:
        """The wall normals, with those of *buried* faces replaced (issue 12).

        A wall particle's geometric normal :math:`n_w = \\nabla\\phi/|\\nabla\\phi|` points to its solid's
        nearest face.  Where that face touches another solid or the domain's end (a box standing on a
        floor: the bottom row's nearest face is the one on the floor), the point
        :math:`x_w + (d_w + \\Delta/2)\\, n_w` beyond it (depth :math:`d_w`, spacing :math:`\\Delta`) is no place
        for fluid, and the normal points away from the fluid that actually reaches the particle.  For
        those particles only, :math:`n_w` becomes the kernel-weighted direction to the fluid-accessible
        lattice points within the support,
        :math:`n_w \\propto \\sum_e (x_e - x_w)\\, W(|x_e - x_w|)` over the points :math:`x_e = x_w + k\\Delta`
        outside every solid and inside the domain.  Every other normal is kept bit for bit."""
        n0 = self._n_geo
        self._buried = np.zeros(len(n0), bool)
        if self.params.motion is not None or len(n0) == 0:
            return n0
        dim, dp = sim.dim, self._dp
        probe = self._x0 + (self._depth + 0.5 * dp)[:, None] * n0
        buried = ~self._fluid_space(sim, probe)
        self._buried = buried
        if not buried.any():
            return n0
        support = float(sim.kernel.support)
        k = int(math.ceil(support / dp))
        ax = np.arange(-k, k + 1) * dp
        off = np.stack([g.ravel() for g in np.meshgrid(*([ax] * dim), indexing="ij")], axis=1)
        r = np.linalg.norm(off, axis=1)
        keep = (r > 0) & (r < support)
        off, r = off[keep], r[keep]
        wgt = np.asarray(sim.kernel.w(r, dim), float)
        n = n0.copy()
        rows = np.nonzero(buried)[0]
        chunk = max(1, 200_000 // len(off))
        for c in range(0, len(rows), chunk):
            rc = rows[c:c + chunk]
            pts = (self._x0[rc][:, None, :] + off[None, :, :]).reshape(-1, dim)
            ok = self._fluid_space(sim, pts).reshape(len(rc), len(off))
            s = np.einsum("ij,jd->id", ok * wgt[None, :], off)
            ns = np.linalg.norm(s, axis=1)
            good = ns > 0
            n[rc[good]] = s[good] / ns[good, None]
        return n

    def normals(self, x) -> np.ndarray:
        """The current outward normals: the initial ones, turned with the body (Kabsch fit) if it rotates."""
        m = self.params.motion
        if m is None or m.type != "rotation":
            return self._n0
        c = np.asarray(m.center, float)
        H = (self._x0 - c).T @ (x - c)
        U, _, Vt = np.linalg.svd(H)
        d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
        D = np.eye(len(c))
        D[-1, -1] = d
        R = Vt.T @ D @ U.T
        return self._n0 @ R.T

    def prepare(self, sim, ready) -> None:
        if not hasattr(self, "_solid"):
            self._setup(sim)
        f = sim.fields
        w0, w1 = self.offset, self.offset + self.count
        if self._v_true is None:  # the wall's own velocity, before this evaluation overwrites it
            self._v_true = f["v"][w0:w1].copy()
        vw = self._v_true
        start, idx = sim.neighbours_within(sim.kernel.support)
        inv_h, cw, _ = sim.kernel.constants(sim.dim)
        zero = self._zero
        have_p = "p" in ready and "p" in f
        S, sv, sr, sp, srho, sc = _solid_sums_for(type(sim.kernel))(
            f["x"], sim.box, sim.periodic_mask, start, idx, w0, w1, self._solid, f["v"],
            f["p"] if have_p else zero, f["rho"] if "rho" in f else self._rho_uniform,
            f["c"] if ("c" in f and "c" in ready) else zero, inv_h, cw, float(sim.kernel.q_max))
        has = S > 0
        Sd = np.where(has, S, 1.0)
        vf = sv / Sd[:, None]
        if self.params.velocity == "mirror":
            x = f["x"][w0:w1]
            xm = x + 2.0 * self._depth[:, None] * self.normals(x)
            vm, ok = _solid_module_for(type(sim.kernel)).solid_mirror(
                f["x"], sim.box, sim.periodic_mask, start, idx, w0, w1, self._solid, f["v"], xm, inv_h, cw,
                float(sim.kernel.q_max), MIRROR_TOL)
            ok &= ~self._buried  # a buried face's depth is not the distance along its exposed normal
            vf = np.where(ok[:, None], vm, vf)   # no host, a singular fit or a buried face: the Shepard mean
        if self.params.condition == "no_slip":
            vt = 2.0 * vw - vf
        else:
            n = self.normals(f["x"][w0:w1])
            vt = vf + 2.0 * np.sum((vw - vf) * n, axis=1)[:, None] * n
        f["v"][w0:w1] = np.where(has[:, None], vt, vw)
        if not have_p:
            return
        x = f["x"][w0:w1]
        a = self._g[None, :] - (0.0 if self.params.motion is None else self.params.motion.acceleration(x, self._x0))
        pw = f["p"][w0:w1]
        pw[:] = np.where(has, (sp + np.sum(a * sr, axis=1)) / Sd, pw)
        if self.params.min_pressure is not None:
            np.maximum(pw, self.params.min_pressure, out=pw)
        if "rho" in f:
            rho = sim.eos.rho_of(pw) if sim.eos is not None else None
            if rho is None:
                rho = srho / Sd
            f["rho"][w0:w1] = np.where(has, rho, f["rho"][w0:w1])
        if "c" in f and "c" in ready:
            if sim.eos is not None and type(sim.eos).density is not None:
                c = sim.eos.c_of(f["rho"][w0:w1])
            else:
                c = sc / Sd
            f["c"][w0:w1] = np.where(has, c, f["c"][w0:w1])

    def after_evaluate(self, sim) -> None:
        if not hasattr(self, "_solid"):
            self._setup(sim)
        sl = slice(self.offset, self.offset + self.count)
        f = sim.fields
        m = f["m"][sl]
        if sim.exchange is None:
            self.force = np.sum(m[:, None] * (f["dvdt"][sl] - self._g[None, :]), axis=0)
        else:  # on MPI ranks: the owned rows' sum over all ranks (the slice also holds ghosts)
            self.force = sim.exchange.wall_force(self, m[:, None] * (f["dvdt"][sl] - self._g[None, :]))
        for name, rate in sim.evolved:
            f[rate][sl] = 0.0
            if name in self._state0:
                f[name][sl] = self._state0[name]
        if self._v_true is not None:
            f["v"][sl] = self._v_true
        elif self.params.motion is None:
            f["v"][sl] = 0.0
        self._v_true = None
        if self.params.motion is not None:
            f["dvdt"][sl] = self.params.motion.acceleration(f["x"][sl], self._x0)
