"""What a probe measures, on plain arrays (reusable outside the recorder, e.g. for a drag force).

Every function takes the particle arrays of one state and a kernel
(:class:`~sphframe.components.kernel.Kernel`: ``w(r, dim)``, ``dwdr(r, dim)``, ``support``), and an
optional ``min_image(dx)`` (a periodic scene's minimum-image convention, e.g.
``Simulation.minimum_image``).
"""
from __future__ import annotations

import math

import numpy as np

#: the body particles :func:`pair_force` takes at a time (its fluid candidates are those in each block's box)
PAIR_FORCE_BLOCK = 128


def _diff(a, b, min_image):
    d = np.asarray(a, float) - np.asarray(b, float)
    return min_image(d) if min_image is not None else d


def interpolate(points, x, m, rho, values, kernel, shepard=True, min_image=None):
    r"""Kernel interpolation of particle values at ``points`` (shape ``(P, dim)``):

    .. math::
        q(\mathbf r) = \frac{\sum_j q_j V_j W(\mathbf r - \mathbf r_j, h)}{\sum_j V_j W(\mathbf r - \mathbf r_j, h)},
        \qquad V_j = m_j/\rho_j

    with the Shepard denominator (``shepard=True``: exact for constant and, on a symmetric
    neighbourhood, linear fields; the only meaningful form near a free surface, where the sum
    :math:`\sum_j V_j W` falls below 1), else without it (the denominator taken as 1).  ``values``
    is ``(N,)`` or ``(N, k)``; the result ``(P,)`` or ``(P, k)``, NaN at a point with no particle in
    its kernel support.

    Reference: Monaghan (2005) Rep. Prog. Phys. 68, 1703, sec. 2 (kernel interpolation); Shepard
    (1968) Proc. ACM National Conference, 517 (normalisation); Crespo et al. (2015) Comput. Phys.
    Commun. 187, 204 (DualSPHysics MeasureTool).
    """
    points = np.atleast_2d(np.asarray(points, float))
    x = np.asarray(x, float)
    vol = np.asarray(m, float) / np.asarray(rho, float)
    values = np.asarray(values, float)
    dim = x.shape[1]
    out = np.full((len(points),) + values.shape[1:], np.nan)
    for k, pt in enumerate(points):
        d = _diff(pt, x, min_image)
        r = np.sqrt(np.einsum("ij,ij->i", d, d))
        near = r < kernel.support
        if not near.any():
            continue
        w = vol[near] * kernel.w(r[near], dim)
        s = w.sum()
        if s <= 0:
            continue
        num = np.tensordot(w, values[near], axes=(0, 0))
        out[k] = num / s if shepard else num
    return out


#: the relative tolerance of the sample schedule: a time within this fraction of the interval below a multiple is on it
SCHEDULE_TOL = 1e-9


def next_sample_time(t, every):
    """The first multiple of ``every`` after ``t`` (a ``t`` within 1e-9 of ``every`` below a multiple counts as
    on it): the next sample time of a schedule that samples the first step at or after each multiple of
    ``every`` (the probes' ``every``, the study observers' height series)."""
    return (math.floor(t / every + SCHEDULE_TOL) + 1) * every


def sample_due(t, next_t, every):
    """Whether a sample is due at time ``t`` on that schedule: ``t`` at or after ``next_t`` less the tolerance that
    :func:`next_sample_time` gives a multiple (1e-9 of ``every``), so that a due sample's next time always lies
    beyond ``next_t`` (one sample per multiple, never two)."""
    return t >= next_t - SCHEDULE_TOL * every


class SampleSchedule:
    """The schedule that samples the first step at or after each multiple of ``every``: :meth:`due` says whether
    a sample is due at a step's time and, when it is, moves on to the next multiple (:func:`sample_due`,
    :func:`next_sample_time`).  ``first``: the first time due (default 0, the start; the probe recorder's is the
    multiple after the current state, :meth:`after`)."""

    def __init__(self, every: float, first: float = 0.0):
        self.every, self.next_t = float(every), float(first)

    @classmethod
    def after(cls, t: float, every: float) -> "SampleSchedule":
        """The schedule whose first sample is the first multiple of ``every`` after ``t``."""
        return cls(every, next_sample_time(t, every))

    def due(self, t: float) -> bool:
        if not sample_due(t, self.next_t, self.every):
            return False
        self.next_t = next_sample_time(t, self.every)
        return True


def kernel_sum(points, x, m, rho, kernel, min_image=None, block=256):
    r""":math:`c(\mathbf r) = \sum_j V_j W(\mathbf r - \mathbf r_j, h)`, the fluid's volume fraction seen by
    the kernel (1 inside the fluid, 1/2 on a plane free surface of a continuum, 0 outside); the
    points are taken ``block`` at a time against every particle."""
    points = np.atleast_2d(np.asarray(points, float))
    x = np.asarray(x, float)
    vol = np.asarray(m, float) / np.asarray(rho, float)
    dim = x.shape[1]
    out = np.zeros(len(points))
    for b in range(0, len(points), block):
        d = _diff(points[b:b + block, None, :], x[None, :, :], min_image)
        r = np.sqrt(np.einsum("pjd,pjd->pj", d, d))
        w = np.where(r < kernel.support, kernel.w(np.minimum(r, kernel.support), dim), 0.0)
        out[b:b + block] = w @ vol
    return out


def surface_height(base, top, axis, x, m, rho, kernel, threshold=0.5, resolution=None, min_image=None,
                   surface="highest"):
    r"""The free-surface height along the vertical line from ``base`` up to the coordinate ``top``
    along ``axis``: the highest point where the kernel volume sum :math:`c` (:func:`kernel_sum`)
    crosses ``threshold`` from above,

    .. math:: z_s = \max\{z : c(z) \ge c^*\},\qquad c^* = \tfrac12

    refined by linear interpolation between the two line points around the crossing
    (``resolution`` apart, default h/4).  For a continuum filling :math:`z < H` the kernel sum is
    exactly 1/2 at :math:`z = H` (W is even), so :math:`z_s = H`.  Returns the coordinate (not the
    depth); ``base[axis]`` when no point of the line is wet.

    ``surface="column"`` gives instead the top of the continuous column standing on ``base``: the
    first crossing from below above the first wet point :math:`z_w`,

    .. math:: z_c = \min\{z > z_w : c(z) < c^*\},\qquad z_w = \min\{z : c(z) \ge c^*\} \le z_0 + r_s

    (interpolated the same way; ``base[axis]`` when no point within the kernel's support
    :math:`r_s` of the foot is wet).  The foot of a line on a floor sees the water on one side only
    (:math:`c \approx 1/2` there), so the column may start up to :math:`r_s` above it.  The two agree
    for a single layer of water; where water thrown over the gauge (a jet, spray, a plunging
    breaker) is separated from the layer below by a dry gap, ``"highest"`` reports the airborne
    water and ``"column"`` the layer.

    Reference: Crespo et al. (2015) Comput. Phys. Commun. 187, 204 (DualSPHysics MeasureTool: the
    surface along a line where the kernel-interpolated mass falls below half its bulk value).
    """
    base = np.asarray(base, float)
    dz = resolution or kernel.h / 4.0
    n = max(2, int(np.ceil((top - base[axis]) / dz)) + 1)
    z = base[axis] + np.arange(n) * dz
    pts = np.repeat(base[None, :], n, axis=0)
    pts[:, axis] = z
    x = np.asarray(x, float)
    # only the particles within the support of the line
    d = _diff(base, x, min_image)
    d[:, axis] = 0.0
    near = np.sqrt(np.einsum("ij,ij->i", d, d)) < kernel.support
    c = kernel_sum(pts, x[near], np.asarray(m)[near], np.asarray(rho)[near], kernel, min_image)
    if surface == "column":
        wet = np.flatnonzero(c >= threshold)
        if not len(wet) or z[wet[0]] - base[axis] > kernel.support:
            return float(base[axis])
        dry = np.flatnonzero(c[wet[0]:] < threshold)
        if not len(dry):
            return float(z[-1])
        k = wet[0] + dry[0] - 1
    elif surface == "highest":
        wet = np.flatnonzero(c >= threshold)
        if not len(wet):
            return float(base[axis])
        k = wet[-1]
        if k == n - 1:
            return float(z[k])
    else:
        raise ValueError(f"surface must be 'highest' or 'column', not {surface!r}")
    c0, c1 = c[k], c[k + 1]
    return float(z[k] + (c0 - threshold) / (c0 - c1) * dz)


def pair_force(x, v, m, rho, p, body, fluid, kernel, nu=None, eta=0.1, centre=None, min_image=None,
               block=PAIR_FORCE_BLOCK):
    r"""Force and moment of the fluid on a body (a wall or obstacle made of particles): minus the
    sum of the body particles' pair forces on the fluid particles,

    .. math::
        \mathbf F = -\sum_{i\in\mathrm{fluid}}\sum_{j\in\mathrm{body}} \mathbf f_{ij},\qquad
        \mathbf f_{ij} = -m_i m_j\Big(\frac{p_i}{\rho_i^2} + \frac{p_j}{\rho_j^2}\Big)\nabla_i W_{ij}
        + m_i m_j\frac{(\mu_i + \mu_j)\,\mathbf r_{ij}\cdot\nabla_i W_{ij}}{\rho_i\rho_j(r_{ij}^2 + \eta^2h^2)}\,\mathbf v_{ij}

    (the symmetric pressure gradient, and with ``nu`` the Morris, Fox & Zhu viscous force,
    :math:`\mu = \rho\nu`), and the moment :math:`\mathbf M = \sum_j (\mathbf r_j - \mathbf c)\times\mathbf F_j`
    about ``centre`` (a scalar in 2D), :math:`\mathbf F_j` the force on body particle j.  Each pair
    force is antisymmetric, so :math:`\mathbf F` is also the rate of momentum the body's particles
    take from the fluid (Newton's third law): the momentum balance.  Terms other than these two
    (artificial viscosity, surface tension) are not included.

    ``body`` and ``fluid`` are boolean masks or index arrays; the body's particles are taken
    ``block`` at a time.  Returns ``(F, M)``.

    Reference: Monaghan (2005) Rep. Prog. Phys. 68, 1703, eq. 3.6 (pressure force); Morris, Fox &
    Zhu (1997) J. Comput. Phys. 136, 214, eq. 8 (viscous force); Adami, Hu & Adams (2012) J.
    Comput. Phys. 231, 7057 (wall particles' pressure).
    """
    x = np.asarray(x, float)
    v, m, rho = np.asarray(v, float), np.asarray(m, float), np.asarray(rho, float)
    dim = x.shape[1]
    bi = np.flatnonzero(body) if np.asarray(body).dtype == bool else np.asarray(body, int)
    fi = np.flatnonzero(fluid) if np.asarray(fluid).dtype == bool else np.asarray(fluid, int)
    Fj = np.zeros((len(bi), dim))
    sup = kernel.support
    h2 = (eta * kernel.h) ** 2
    pr = np.asarray(p, float) / rho ** 2
    for b in range(0, len(bi), block):  # body particles a block at a time, against the fluid near the block
        j = bi[b:b + block]
        i = fi
        if min_image is None and len(i):
            lo, hi = x[j].min(axis=0) - sup, x[j].max(axis=0) + sup
            i = i[np.all((x[i] >= lo) & (x[i] <= hi), axis=1)]
        if not len(i):
            continue
        d = _diff(x[None, i, :], x[j, None, :], min_image)  # r_ij = x_i - x_j, shape (body, fluid, dim)
        r = np.sqrt(np.einsum("jid,jid->ji", d, d))
        near = (r < sup) & (r > 0)
        rs = np.where(near, r, 1.0)
        dw = np.where(near, kernel.dwdr(np.minimum(rs, sup), dim) / rs, 0.0)
        gradW = dw[:, :, None] * d  # grad_i W_ij
        mm = m[j][:, None] * m[i][None, :]
        f = -(mm * (pr[j][:, None] + pr[i][None, :]))[:, :, None] * gradW
        if nu:
            rj, ri = rho[j][:, None], rho[i][None, :]
            coef = mm * nu * (ri + rj) / (ri * rj) * np.einsum("jid,jid->ji", d, gradW) / (rs * rs + h2)
            f = f + coef[:, :, None] * (v[None, i, :] - v[j, None, :])
        Fj[b:b + block] = -f.sum(axis=1)
    F = Fj.sum(axis=0)
    c = np.zeros(dim) if centre is None else np.asarray(centre, float)
    arm = x[bi] - c if len(bi) else np.zeros((0, dim))
    if dim == 2:
        M = np.array([float(np.sum(arm[:, 0] * Fj[:, 1] - arm[:, 1] * Fj[:, 0]))])
    elif dim == 3:
        M = np.cross(arm, Fj).sum(axis=0)
    else:
        M = np.zeros(1)
    return F, M


def front(x, axis, half_spacing=0.0):
    r"""The surge front :math:`x_f = \max_i x_{i,a} + \Delta/2` (the farthest particle of a group along
    axis a, plus half the spacing so that a column of width L starting at 0 has its front at L).

    Reference: Martin & Moyce (1952) Phil. Trans. R. Soc. A 244, 312 (the surge front of a dam break)."""
    x = np.asarray(x, float)
    return float(x[:, axis].max() + half_spacing) if len(x) else float("nan")
