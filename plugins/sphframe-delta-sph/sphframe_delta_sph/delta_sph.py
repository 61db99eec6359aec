"""delta-SPH density diffusion (Molteni & Colagrossi 2009; with Antuono et al. 2010's correction)."""
from __future__ import annotations

from typing import ClassVar, Literal

from numba import njit
from pydantic import Field

from sphframe import Compiled, FieldSpec, Params, Term
from sphframe.compile.flags import JIT

GRAD_RHO_L = FieldSpec("delta_grad_rho", "vector", (-4, 1, 0, 0),
                       "renormalised density gradient L_i sum_j (rho_j - rho_i) grad_i W_ij m_j / rho_j (delta-SPH)")
RENORM = FieldSpec("delta_renorm", "tensor", (0, 0, 0, 0),
                   "sum_j grad_i W_ij (x) (x_j - x_i) m_j / rho_j, whose inverse renormalises the gradient")
#: below this |det B| / (trace B / dim)^dim the renormalisation matrix counts as singular (a particle with too
#: few or one-sided neighbours) and the plain gradient is used
SINGULAR = 1e-3


@njit(**JIT)
def _pair(i, j, dx, r, w, dwr, m, rho, drhodt, c):
    # c = (2 delta h c0, (0.1 h)^2).  dx = x_i - x_j, grad_i W_ij = dwr * dx, so
    # r_ji . grad_i W_ij = (x_j - x_i) . dx * dwr = -r^2 dwr  (>= 0: dwr <= 0 inside the support).
    drhodt[i] += c[0] * (rho[j] - rho[i]) * (-r * r * dwr) / (r * r + c[1]) * (m[j] / rho[j])


@njit(**JIT)
def _grad_init(i, m, rho, g, B, c):
    for a in range(g.shape[1]):
        g[i, a] = 0.0
        for b in range(g.shape[1]):
            B[i, a, b] = 0.0


@njit(**JIT)
def _grad_pair(i, j, dx, r, w, dwr, m, rho, g, B, c):
    # grad_i W_ij = dwr * dx (dx = x_i - x_j);  x_j - x_i = -dx
    vj = m[j] / rho[j]
    d = len(dx)
    for a in range(d):
        ga = vj * dwr * dx[a]
        g[i, a] += (rho[j] - rho[i]) * ga
        for b in range(d):
            B[i, a, b] -= ga * dx[b]


@njit(**JIT)
def _grad_post(i, m, rho, g, B, c):
    # solve B s = g (B s = g is exact for a linear rho: then s = grad rho); a singular B keeps g
    d = g.shape[1]
    if d == 1:
        if abs(B[i, 0, 0]) > SINGULAR:  # B is dimensionless, 1 for a full support
            g[i, 0] /= B[i, 0, 0]
        return
    if d == 2:
        det = B[i, 0, 0] * B[i, 1, 1] - B[i, 0, 1] * B[i, 1, 0]
        tr = 0.5 * (B[i, 0, 0] + B[i, 1, 1])
        if not abs(det) > SINGULAR * tr * tr:
            return
        g0 = (B[i, 1, 1] * g[i, 0] - B[i, 0, 1] * g[i, 1]) / det
        g1 = (B[i, 0, 0] * g[i, 1] - B[i, 1, 0] * g[i, 0]) / det
        g[i, 0], g[i, 1] = g0, g1
        return
    c00 = B[i, 1, 1] * B[i, 2, 2] - B[i, 1, 2] * B[i, 2, 1]
    c01 = B[i, 1, 2] * B[i, 2, 0] - B[i, 1, 0] * B[i, 2, 2]
    c02 = B[i, 1, 0] * B[i, 2, 1] - B[i, 1, 1] * B[i, 2, 0]
    det = B[i, 0, 0] * c00 + B[i, 0, 1] * c01 + B[i, 0, 2] * c02
    tr = (B[i, 0, 0] + B[i, 1, 1] + B[i, 2, 2]) / 3.0
    if not abs(det) > SINGULAR * tr * tr * tr:
        return
    # the inverse is the adjugate over det: its first column is (c00, c01, c02), the rest below
    a01 = B[i, 0, 2] * B[i, 2, 1] - B[i, 0, 1] * B[i, 2, 2]
    a02 = B[i, 0, 1] * B[i, 1, 2] - B[i, 0, 2] * B[i, 1, 1]
    a11 = B[i, 0, 0] * B[i, 2, 2] - B[i, 0, 2] * B[i, 2, 0]
    a12 = B[i, 0, 2] * B[i, 1, 0] - B[i, 0, 0] * B[i, 1, 2]
    a21 = B[i, 0, 1] * B[i, 2, 0] - B[i, 0, 0] * B[i, 2, 1]
    a22 = B[i, 0, 0] * B[i, 1, 1] - B[i, 0, 1] * B[i, 1, 0]
    s0 = (c00 * g[i, 0] + a01 * g[i, 1] + a02 * g[i, 2]) / det
    s1 = (c01 * g[i, 0] + a11 * g[i, 1] + a12 * g[i, 2]) / det
    s2 = (c02 * g[i, 0] + a21 * g[i, 1] + a22 * g[i, 2]) / det
    g[i, 0], g[i, 1], g[i, 2] = s0, s1, s2


@njit(**JIT)
def _pair_corrected(i, j, dx, r, w, dwr, m, rho, g, drhodt, c):
    # psi_ij / 2 = (rho_j - rho_i) - (g_i + g_j) . (x_j - x_i) / 2,  x_j - x_i = -dx
    s = 0.0
    for a in range(len(dx)):
        s += (g[i, a] + g[j, a]) * dx[a]
    drhodt[i] += c[0] * (rho[j] - rho[i] + 0.5 * s) * (-r * r * dwr) / (r * r + c[1]) * (m[j] / rho[j])


class DeltaSPHParams(Params):
    delta: float = Field(0.1, gt=0, description="dimensionless diffusion coefficient delta (0.1 is the usual value)")
    c0: float = Field(gt=0, description="reference sound speed c0 (that of the equation of state)",
                      json_schema_extra={"units": "length time-1"})
    correction: Literal["none", "antuono"] = Field(
        "none", description="'none': Molteni & Colagrossi's form, a diffusion delta h c0 laplacian(rho) of the "
        "density field itself; 'antuono': Antuono et al. (2010)'s, which subtracts the renormalised density "
        "gradients from the pair difference, so that the term vanishes to second order for a smooth density "
        "and acts on the noise only (one more neighbour loop)")


class DeltaSPH(Term):
    """delta-SPH density diffusion in the form of Molteni & Colagrossi (2009).

    .. math::
        \\frac{d\\rho_i}{dt} \\mathrel{+}= \\delta\\, h\\, c_0 \\sum_j
        2 (\\rho_j - \\rho_i) \\frac{\\mathbf{r}_{ji} \\cdot \\nabla_i W_{ij}}{r_{ij}^2 + 0.01 h^2}
        \\frac{m_j}{\\rho_j}

    with ``r_ji = x_j - x_i``.  Since ``grad_i W_ij = W'(r_ij) (x_i - x_j)/r_ij`` and ``W' <= 0``,
    ``r_ji . grad_i W_ij = -r_ij W'(r_ij) >= 0``: particle i gains density from denser neighbours
    and loses it to lighter ones.  The sum is Brookshaw's SPH Laplacian, so the term approximates
    ``delta h c0 laplacian(rho)``: a diffusion with diffusivity ``delta h c0`` that smooths the
    spurious high-frequency density oscillations of weakly compressible SPH.

    Conservation: the pair factor is symmetric in i and j and ``rho_j - rho_i`` antisymmetric, so
    ``sum_i (m_i/rho_i) drho_i/dt = 0`` exactly (the volume-weighted density, not the plain sum
    of ``drho_i/dt``, is conserved).  The particle masses are never changed.

    With ``correction: antuono`` (Antuono, Colagrossi, Marrone & Molteni 2010, eq. 5) the pair
    difference is

    .. math::
        \\psi_{ij} = 2 (\\rho_j - \\rho_i) - (\\langle\\nabla\\rho\\rangle^L_i + \\langle\\nabla\\rho\\rangle^L_j)
            \\cdot \\mathbf{r}_{ji}, \\qquad
        \\langle\\nabla\\rho\\rangle^L_i = \\mathbb{L}_i \\sum_j (\\rho_j - \\rho_i) \\nabla_i W_{ij} V_j,\\quad
        \\mathbb{L}_i = \\Big[\\sum_j \\nabla_i W_{ij} \\otimes \\mathbf{r}_{ji} V_j\\Big]^{-1}

    (``delta_grad_rho``, computed in a loop of its own; a particle whose matrix is singular keeps
    the plain gradient).  The renormalised gradient is exact for a linear density, so psi_ij
    vanishes for one (tested on a jittered lattice, where Molteni & Colagrossi's form does not), and for a
    smooth density the term is of higher order in h; Molteni & Colagrossi's form diffuses the smooth
    field too, ``delta h c0 laplacian(rho)``, wherever the density is curved.  psi_ij is antisymmetric, so
    the conservation above holds for both forms.

    Parameters: ``delta`` (default 0.1), the reference sound speed ``c0`` (required; normally
    the equation of state's) and ``correction`` (``none``, the default, or ``antuono``).  ``h`` is the
    scenario kernel's smoothing length.

    Reference: D. Molteni and A. Colagrossi, "A simple procedure to improve the pressure evaluation
    in hydrodynamic context using the SPH", Comput. Phys. Commun. 180, 861-872 (2009); M. Antuono,
    A. Colagrossi, S. Marrone, D. Molteni, "Free-surface flows solved by means of SPH schemes with
    numerical diffusive terms", Comput. Phys. Commun. 181, 532-549 (2010).
    """

    name: ClassVar[str] = "delta_sph"
    category: ClassVar[str] = "density"
    reference: ClassVar[str] = (
        "D. Molteni and A. Colagrossi, A simple procedure to improve the pressure evaluation in hydrodynamic "
        "context using the SPH, Comput. Phys. Commun. 180, 861-872 (2009); M. Antuono, A. Colagrossi, S. Marrone, "
        "D. Molteni, Comput. Phys. Commun. 181, 532-549 (2010) (correction: antuono)"
    )
    Params = DeltaSPHParams
    #: parameters sphframe's contract suite builds it with (c0 is required)
    example_params: ClassVar[dict] = {"c0": 10.0}
    reads: ClassVar[tuple] = ("m", "rho")
    writes: ClassVar[tuple] = ("drhodt",)

    def parts(self):
        if self.params.correction == "antuono":
            return [DeltaSPHGradient(self.params, self.context), _CorrectedDiffusion(self.params, self.context)]
        return [self]

    def compiled(self) -> Compiled:
        return Compiled(pair=_pair, constants=_constants(self))

    def max_diffusivity(self, fields) -> float:
        return float(self.params.delta * self.context.h * self.params.c0)


def _constants(term):
    return (2.0 * term.params.delta * term.context.h * term.params.c0, (0.1 * term.context.h) ** 2)


class DeltaSPHGradient(Term):
    """The renormalised density gradient of Antuono et al. (2010)'s delta-SPH,
    :math:`\\langle\\nabla\\rho\\rangle^L_i = \\mathbb{L}_i \\sum_j (\\rho_j - \\rho_i) \\nabla_i W_{ij} V_j` with
    :math:`\\mathbb{L}_i = [\\sum_j \\nabla_i W_{ij} \\otimes \\mathbf{r}_{ji} V_j]^{-1}` (exact for a linear density;
    a singular matrix keeps the plain gradient).  A part of ``delta_sph`` with ``correction: antuono``.
    Reference: Antuono, Colagrossi, Marrone & Molteni (2010) CPC 181, 532, eq. (5); Randles & Libersky (1996)."""

    name: ClassVar[str] = "delta_sph_gradient"
    category: ClassVar[str] = "density"
    reference: ClassVar[str] = "M. Antuono, A. Colagrossi, S. Marrone, D. Molteni, Comput. Phys. Commun. 181, 532 (2010)"
    Params = DeltaSPHParams
    example_params: ClassVar[dict] = {"c0": 10.0, "correction": "antuono"}
    reads: ClassVar[tuple] = ("m", "rho")
    writes: ClassVar[tuple] = ("delta_grad_rho", "delta_renorm")
    new_fields: ClassVar[tuple] = (GRAD_RHO_L, RENORM)

    def compiled(self) -> Compiled:
        return Compiled(init=_grad_init, pair=_grad_pair, post=_grad_post)


class _CorrectedDiffusion(Term):
    """The diffusion of ``delta_sph`` with ``correction: antuono`` (see :class:`DeltaSPH`)."""

    name: ClassVar[str] = "delta_sph_corrected"
    category: ClassVar[str] = "density"
    reference: ClassVar[str] = DeltaSPH.reference
    Params = DeltaSPHParams
    example_params: ClassVar[dict] = {"c0": 10.0, "correction": "antuono"}
    reads: ClassVar[tuple] = ("m", "rho", "delta_grad_rho")
    writes: ClassVar[tuple] = ("drhodt",)
    new_fields: ClassVar[tuple] = (GRAD_RHO_L,)

    def compiled(self) -> Compiled:
        return Compiled(pair=_pair_corrected, constants=_constants(self))

    max_diffusivity = DeltaSPH.max_diffusivity
