"""Fickian particle shifting (Lind et al. 2012; the anti-clumping term of Sun et al. 2017)."""
from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from numba import njit
from pydantic import Field

from ...compile.flags import JIT
from ...components.base import Compiled, Params
from ...components.term import Term
from ..fields import SHIFT, SHIFT_GRAD_RHO, SHIFT_GRAD_V


@njit(**JIT)
def _init(i, m, rho, v, dr, gv, grho, c):
    for a in range(dr.shape[1]):
        dr[i, a] = 0.0
        grho[i, a] = 0.0
        for b in range(dr.shape[1]):
            gv[i, a, b] = 0.0


@njit(**JIT)
def _pair(i, j, dx, r, w, dwr, m, rho, v, dr, gv, grho, c):
    # c = (A h^2, R, n, W(dp), max_shift * h);  grad_i W_ij = dwr * dx
    vj = m[j] / rho[j]
    q = w / c[3]
    f = vj * (1.0 + c[1] * q ** c[2]) * dwr
    g = vj * dwr
    d = len(dx)
    for b in range(d):
        dr[i, b] += f * dx[b]
        grho[i, b] += g * (rho[j] - rho[i]) * dx[b]
        for a in range(d):
            gv[i, a, b] += g * (v[j, a] - v[i, a]) * dx[b]


@njit(**JIT)
def _post(i, m, rho, v, dr, gv, grho, c):
    s = 0.0
    for a in range(dr.shape[1]):
        dr[i, a] *= -c[0]
        s += dr[i, a] * dr[i, a]
    s = np.sqrt(s)
    if s > c[4]:
        for a in range(dr.shape[1]):
            dr[i, a] *= c[4] / s


class ParticleShiftingParams(Params):
    coefficient: float = Field(0.4, gt=0, description="A in the shift -A h^2 grad C applied after every step "
                               "(Sun et al. 2017's CFL Ma (2h)^2: A = 4 CFL Ma)")
    R: float = Field(0.2, ge=0, description="anti-clumping weight R of the term R (W_ij / W(dp))^n")
    n: float = Field(4.0, gt=0, description="anti-clumping exponent n")
    dp: float | None = Field(None, gt=0, description="particle spacing for W(dp) (default: that of the initial "
                             "conditions)", json_schema_extra={"units": "length"})
    max_shift: float = Field(0.1, gt=0, description="cap on the length of one shift, in units of h (a safeguard)")
    correct: bool | Literal["density"] = Field(
        True, description="carry the state to the shifted position by a first-order Taylor expansion (Lind et al. "
        "2012): true corrects v and rho, 'density' only rho (momentum is then conserved exactly), false neither")


def _constants(params, context):
    h = context.h
    dp = params.dp if params.dp is not None else context.dp
    if dp is None:
        raise ValueError("needs the particle spacing 'dp' (no initial condition gives one)")
    w_dp = float(context.kernel.w(np.array([float(dp)]), context.dim)[0])
    if not w_dp > 0:
        raise ValueError(f"dp = {dp:g} lies outside the kernel support {context.kernel.support:g}")
    return (float(params.coefficient * h * h), float(params.R), float(params.n), w_dp, float(params.max_shift * h))


class _Shifting:
    """The metadata the term and its loop part share."""

    category: ClassVar[str] = "other"
    reference: ClassVar[str] = ("Lind, Xu, Stansby & Rogers (2012) JCP 231, 1499; "
                                "Sun, Colagrossi, Marrone & Zhang (2017) CMAME 315, 25")
    Params = ParticleShiftingParams
    reads: ClassVar[tuple] = ("m", "rho", "v")
    writes: ClassVar[tuple] = ("shift", "shift_grad_v", "shift_grad_rho")
    new_fields: ClassVar[tuple] = (SHIFT, SHIFT_GRAD_V, SHIFT_GRAD_RHO)


class ShiftingDisplacement(_Shifting, Term):
    """The particle-shifting displacement and the gradients that correct the state after it.

    .. math::
        \\delta \\mathbf{r}_i = -A h^2 \\sum_j \\frac{m_j}{\\rho_j}
            \\left[1 + R \\left(\\frac{W_{ij}}{W(\\Delta p)}\\right)^n\\right] \\nabla_i W_{ij},
        \\qquad |\\delta \\mathbf{r}_i| \\le s_{\\max} h

    (``shift``; the sum is the gradient of the particle concentration C, plus the anti-clumping
    term of Lind et al.), and the difference-form gradients used to carry the state along,

    .. math::
        (\\nabla \\mathbf{v})_i^{ab} = \\sum_j \\frac{m_j}{\\rho_j} (v_j^a - v_i^a) \\partial_b W_{ij},\\qquad
        (\\nabla\\rho)_i = \\sum_j \\frac{m_j}{\\rho_j} (\\rho_j - \\rho_i) \\nabla_i W_{ij}

    (``shift_grad_v``, ``shift_grad_rho``).  It only computes; :class:`ParticleShifting` applies.
    Reference: Lind, Xu, Stansby & Rogers (2012) JCP 231, 1499, eqs. (11)-(15); Sun, Colagrossi,
    Marrone & Zhang (2017) CMAME 315, 25 (delta+-SPH), eq. (10).
    """

    name: ClassVar[str] = "shifting_displacement"

    def __init__(self, params=None, context=None):
        super().__init__(params, context)
        self._c = _constants(self.params, context)

    def compiled(self) -> Compiled:
        return Compiled(init=_init, pair=_pair, post=_post, constants=self._c, dx_tuple=True)


class _ApplyShift(Term):
    """Host-side part of :class:`ParticleShifting`: after each step
    :math:`\\mathbf{x}_i \\mathrel{+}= \\delta\\mathbf{r}_i`, and with ``correct``
    :math:`\\mathbf{v}_i \\mathrel{+}= (\\nabla\\mathbf{v})_i\\,\\delta\\mathbf{r}_i` (not with
    ``correct: density``), :math:`\\rho_i \\mathrel{+}= (\\nabla\\rho)_i\\cdot\\delta\\mathbf{r}_i`.
    Reference: Lind, Xu, Stansby & Rogers (2012) JCP 231, 1499, eq. (16)."""

    name: ClassVar[str] = "apply_shifting"
    reference: ClassVar[str] = "Lind, Xu, Stansby & Rogers (2012) JCP 231, 1499"
    Params = ParticleShiftingParams
    reads: ClassVar[tuple] = ("shift", "shift_grad_v", "shift_grad_rho")
    writes: ClassVar[tuple] = ("x", "v", "rho")
    new_fields: ClassVar[tuple] = (SHIFT, SHIFT_GRAD_V, SHIFT_GRAD_RHO)

    def compiled(self) -> Compiled:
        return Compiled()  # host-side: runs in after_step

    def after_step(self, sim) -> None:
        apply_shift(sim.fields, self.params.correct, shifted_rows(sim))
        sim.after_drift()  # wrap into the periodic box (and any other boundary's position rule)


def shifted_rows(sim):
    """The rows the shift moves: every particle but the boundaries' own (wall particles, which their
    boundary places and whose state it sets) and, with an open boundary, only its fluid domain (not the
    inlet/outlet buffers, which it moves itself); None (all rows) where the scene has neither.  Shifting a
    wall particle that no fluid reaches accumulated the density correction until it went negative
    (the cylinder channel, issue 12)."""
    mask = None
    for b in sim.boundaries:
        if b.count:
            mask = np.ones(sim.n, bool) if mask is None else mask
            mask[b.offset:b.offset + b.count] = False
    for b in sim.boundaries:
        fm = getattr(b, "fluid_mask", None)
        if fm is not None:
            mask = fm(sim) if mask is None else mask & fm(sim)
    return None if mask is None else np.nonzero(mask)[0]


def corrects_velocity(correct) -> bool:
    """Whether the shift's ``correct`` setting carries v along (true; not 'density' or false)."""
    return bool(correct) and not isinstance(correct, str)


def apply_shift(f: dict, correct, rows=None) -> None:
    """Move the particles by ``shift`` and carry the state along to first order: with ``correct`` true v and
    rho, with 'density' rho only, with false neither; ``rows``: only those (default: all)."""
    r = slice(None) if rows is None else rows
    dr = f["shift"][r]
    if corrects_velocity(correct):
        f["v"][r] += np.einsum("iab,ib->ia", f["shift_grad_v"][r], dr)
    if correct:
        f["rho"][r] += np.einsum("ia,ia->i", f["shift_grad_rho"][r], dr)
    f["x"][r] += dr


class ParticleShifting(_Shifting, Term):
    """Particle shifting: after every step each particle moves down the gradient of the particle
    concentration, which keeps the arrangement near-uniform (against the clumping and voids that
    the strain of the flow and the tensile instability make in weakly compressible SPH).

    .. math::
        \\delta \\mathbf{r}_i = -A h^2 \\sum_j \\frac{m_j}{\\rho_j}
            \\left[1 + R \\left(\\frac{W_{ij}}{W(\\Delta p)}\\right)^n\\right] \\nabla_i W_{ij},
        \\qquad |\\delta \\mathbf{r}_i| \\le s_{\\max} h,

    .. math::
        \\mathbf{x}_i \\leftarrow \\mathbf{x}_i + \\delta\\mathbf{r}_i,\\quad
        \\mathbf{v}_i \\leftarrow \\mathbf{v}_i + (\\nabla\\mathbf{v})_i\\,\\delta\\mathbf{r}_i,\\quad
        \\rho_i \\leftarrow \\rho_i + (\\nabla\\rho)_i\\cdot\\delta\\mathbf{r}_i

    with the difference-form SPH gradients of v and rho (the correction, on by default, is the
    first-order Taylor expansion of Lind et al.; ``correct: density`` carries rho only, ``correct: false``
    only moves the particles).
    The correction re-samples v at the new position and does not conserve momentum locally (measured:
    it moves x-momentum from the fluid farther out into the fluid within 3 h of the cylinder benchmark's
    body, 1.8 % of its drag at D/14.9, 3.6 % at D/10, while over every row it changes little;
    docs/engineering.md, "The flow around the body against the FEM"); ``correct: density`` and
    ``correct: false`` conserve momentum exactly (each particle keeps its m and v).
    The displacement is computed in the last evaluation of the step (at the new positions) and
    applied after the step; the rates of that evaluation (at the unshifted positions) are reused at
    the start of the next step, an error of the order of the shift.  Defaults: ``R = 0.2``, ``n = 4``
    (Lind et al.), ``A = 0.4`` (Sun et al.'s ``CFL Ma (2h)^2`` is ``A = 4 CFL Ma``: 0.4 for CFL 1, Ma 0.1; on the
    Taylor-Green vortex at h = dx, A = 0.05 is too weak to stop the break-up and 0.1 only just), cap
    ``s_max = 0.1``.  No free-surface treatment: for fully periodic or confined flows only.  Only the
    fluid moves (:func:`shifted_rows`): never a boundary's own particles (walls), and with an open
    boundary only its fluid domain, not the inlet and outlet buffers; the concentration gradient still
    counts every neighbour, walls and buffers included.
    Reference: Lind, Xu, Stansby & Rogers (2012) JCP 231, 1499; Sun, Colagrossi, Marrone & Zhang
    (2017) CMAME 315, 25 (delta+-SPH, eq. 10).
    """

    name: ClassVar[str] = "particle_shifting"

    def __init__(self, params=None, context=None):
        super().__init__(params, context)
        _constants(self.params, context)  # fail at build time on a missing / useless dp

    def parts(self):
        return [ShiftingDisplacement(self.params, self.context), _ApplyShift(self.params, self.context)]

    def compiled(self) -> Compiled:
        return Compiled()
