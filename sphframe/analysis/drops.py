"""Diagnostics of drops: size, density, temperature, clustering, collisions, conserved quantities.

Functions take NumPy arrays of one frame (positions ``x`` (N, d), masses ``m``, ...) so they can be
used on any data; :mod:`sphframe.analysis.accessor` maps them over the frames of a dataset.
"""
from __future__ import annotations

import math

import numpy as np

from ..neighbours.cell_list import build_neighbour_list


def centre_of_mass(x, m):
    return (m[:, None] * x).sum(0) / m.sum()


def equivalent_radius(m, rho, dim):
    """Radius of the disk/ball with the particles' volume sum(m/rho)."""
    vol = float(np.sum(m / rho))
    if dim == 1:
        return vol / 2
    if dim == 2:
        return math.sqrt(vol / math.pi)
    return (3 * vol / (4 * math.pi)) ** (1 / 3)


def radial_profile(x, values, centre, bins):
    """Mean of ``values`` in radial shells ``bins`` around ``centre``: (centres of bins, means)."""
    r = np.linalg.norm(x - centre, axis=1)
    idx = np.digitize(r, bins) - 1
    out = np.full(len(bins) - 1, np.nan)
    for k in range(len(bins) - 1):
        sel = idx == k
        if sel.any():
            out[k] = values[sel].mean()
    return 0.5 * (bins[1:] + bins[:-1]), out


def profile_radius(x, rho, centre, width):
    """Radius where the radial density profile falls to half its central value (linear interpolation)."""
    r = np.linalg.norm(x - centre, axis=1)
    rmax = float(r.max()) + 2 * width
    bins = np.arange(0.0, rmax + width, width)
    rc, prof = radial_profile(x, rho, centre, bins)
    ok = np.isfinite(prof)
    rc, prof = rc[ok], prof[ok]
    if len(prof) < 2:
        return float("nan")
    half = 0.5 * prof[: max(1, len(prof) // 3)].mean()
    below = np.flatnonzero(prof < half)
    if not len(below):
        return float(r.max())
    k = below[0]
    if k == 0:
        return float(rc[0])
    r0, r1, p0, p1 = rc[k - 1], rc[k], prof[k - 1], prof[k]
    return float(r0 + (half - p0) * (r1 - r0) / (p1 - p0))


def central_mask(x, centre, radius, exclude):
    """Particles deeper than ``exclude`` below the surface (at least the inner 30 % of the radius)."""
    r = np.linalg.norm(x - centre, axis=1)
    inner = max(radius - exclude, 0.3 * radius)
    return r <= inner


def nearest_neighbour_distances(x, cutoff):
    n = len(x)
    lo, hi = x.min(0), x.max(0) + 1.0
    start, idx = build_neighbour_list(np.ascontiguousarray(x, float), float(cutoff), lo, hi,
                                      np.zeros(x.shape[1], np.bool_))
    d = np.full(n, np.inf)
    for i in range(n):
        js = idx[start[i]:start[i + 1]]
        if len(js):
            d[i] = np.min(np.linalg.norm(x[js] - x[i], axis=1))
    return d


def clustering_index(x, spacing, interior=None):
    """Spread of nearest-neighbour distances, std/mean (0 for a perfect lattice).

    Particles that clump into rings or clusters have some very short and some long nearest
    neighbour distances, so the coefficient of variation rises; a homogeneous liquid stays low
    (about 0.1-0.2 for a disordered but uniform liquid).
    """
    d = nearest_neighbour_distances(x, 3.0 * spacing)
    if interior is not None:
        d = d[interior]
    d = d[np.isfinite(d)]
    if len(d) < 2:
        return float("nan")
    return float(d.std() / d.mean())


def pair_distance_fraction(x, spacing, fraction=0.5):
    """Fraction of particles whose nearest neighbour is closer than ``fraction`` * spacing (pairing)."""
    d = nearest_neighbour_distances(x, 3.0 * spacing)
    return float(np.mean(d < fraction * spacing))


def bulk_homogeneity(x, m, rho, spacing, exclude, fraction=0.5):
    """Pairing diagnostics of a drop's bulk, for one frame.

    ``index_interior``: :func:`clustering_index` (std/mean of nearest-neighbour distances) of the
    particles deeper than ``exclude`` below the surface of the equivalent disk/ball
    (:func:`central_mask` about the centre of mass, radius :func:`equivalent_radius`);
    ``index``: the same over all particles; ``min_pair``: the smallest nearest-neighbour distance over
    all particles, in units of ``spacing``; ``paired``: the fraction of particles whose nearest
    neighbour is closer than ``fraction * spacing``.
    """
    d = nearest_neighbour_distances(x, 3.0 * spacing)
    ok = np.isfinite(d)
    inner = central_mask(x, centre_of_mass(x, m), equivalent_radius(m, rho, x.shape[1]), exclude) & ok
    di = d[inner]
    return {"index_interior": float(di.std() / di.mean()) if len(di) > 1 else float("nan"),
            "index": float(d[ok].std() / d[ok].mean()) if ok.sum() > 1 else float("nan"),
            "min_pair": float(d[ok].min() / spacing) if ok.any() else float("nan"),
            "paired": float(np.mean(d < fraction * spacing))}


def clusters(x, link):
    """Connected components of the graph linking particles closer than ``link``: labels (N,)."""
    n = len(x)
    lo, hi = x.min(0), x.max(0) + 1.0
    start, idx = build_neighbour_list(np.ascontiguousarray(x, float), float(link), lo, hi,
                                      np.zeros(x.shape[1], np.bool_))
    parent = np.arange(n)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for i in range(n):
        for j in idx[start[i]:start[i + 1]]:
            ri, rj = find(i), find(j)
            if ri != rj:
                parent[max(ri, rj)] = min(ri, rj)
    labels = np.array([find(i) for i in range(n)])
    _, labels = np.unique(labels, return_inverse=True)
    return labels


def angular_momentum(x, v, m, about=None):
    """Total angular momentum about ``about`` (default: the centre of mass): scalar in 2D, vector in 3D."""
    c = centre_of_mass(x, m) if about is None else np.asarray(about)
    r = x - c
    if x.shape[1] == 2:
        return float(np.sum(m * (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0])))
    if x.shape[1] == 3:
        return (m[:, None] * np.cross(r, v)).sum(0)
    return 0.0


def collision_numbers(rho, U_rel, D, eta, sigma):
    """Reynolds, Weber and Ohnesorge numbers of a binary collision (Ashgriz & Poo 1990 definitions)."""
    Re = rho * U_rel * D / eta
    We = rho * U_rel**2 * D / sigma
    Oh = eta / math.sqrt(rho * sigma * D)
    return {"Re": Re, "We": We, "Oh": Oh}


def impact_parameter(c1, v1, c2, v2):
    """Distance b between the two centres' straight trajectories (perpendicular to the relative velocity)."""
    dc = np.asarray(c2, float) - np.asarray(c1, float)
    dv = np.asarray(v2, float) - np.asarray(v1, float)
    u = dv / (np.linalg.norm(dv) + 1e-300)
    perp = dc - np.dot(dc, u) * u
    return float(np.linalg.norm(perp))


def laplace_surface_tension(radii, pressure_jumps):
    """Surface tension from the 2D Laplace law dp = sigma / R: least-squares slope of dp against 1/R.

    Returns (sigma, intercept, residual rms).  Needs at least three drops.
    """
    R = np.asarray(radii, float)
    dp = np.asarray(pressure_jumps, float)
    if len(R) < 3:
        raise ValueError("the Laplace-law fit needs at least three drop sizes")
    A = np.stack([1.0 / R, np.ones_like(R)], axis=1)
    (sigma, c0), res, *_ = np.linalg.lstsq(A, dp, rcond=None)
    rms = float(np.sqrt(np.mean((A @ [sigma, c0] - dp) ** 2)))
    return float(sigma), float(c0), rms


def tolman_fit(radii, pressure_jumps):
    r"""Laplace law with a Tolman-like curvature correction, 2D:
    :math:`\Delta p = \sigma(R)/R,\ \sigma(R) = \sigma_\infty(1 - 2\delta/R)`, i.e.
    :math:`\Delta p = \sigma_\infty/R - 2\delta\sigma_\infty/R^2` (least squares in 1/R and 1/R^2).

    Returns (sigma_inf, delta, residual rms).  Needs at least three drops.
    Reference: Tolman (1949) J. Chem. Phys. 17, 333.
    """
    R = np.asarray(radii, float)
    dp = np.asarray(pressure_jumps, float)
    if len(R) < 3:
        raise ValueError("the Tolman fit needs at least three drop sizes")
    A = np.stack([1.0 / R, 1.0 / R**2], axis=1)
    (s_inf, b), *_ = np.linalg.lstsq(A, dp, rcond=None)
    rms = float(np.sqrt(np.mean((A @ [s_inf, b] - dp) ** 2)))
    return float(s_inf), float(-b / (2 * s_inf)), rms


def frequency_power_law(radii, omega2):
    r"""Restoring force of a drop's n = 2 mode against its size: the exponent :math:`\alpha` of
    :math:`\omega_0^2 \propto R^\alpha` (least-squares slope in log-log; capillary: -3, an elastic,
    shear-modulus restoring force: -2), and the split :math:`\omega_0^2 = A/R^3 + B/R^2`
    (least squares; A = 6 sigma / rho for a 2D capillary mode, B = an elastic part).

    Reference: Lamb (1932) Hydrodynamics, sec. 275 (capillary); Landau & Lifshitz, Theory of
    Elasticity, sec. 22-24 (elastic modes of a disk scale as (c_t / R)^2).
    """
    R = np.asarray(radii, float)
    w2 = np.asarray(omega2, float)
    if len(R) < 2:
        raise ValueError("the power law needs at least two drop sizes")
    alpha = float(np.polyfit(np.log(R), np.log(w2), 1)[0])
    A = np.stack([R**-3.0, R**-2.0], axis=1)
    (a, b), *_ = np.linalg.lstsq(A, w2, rcond=None)
    return {"exponent": alpha, "A": float(a), "B": float(b)}


def principal_axis(x, m):
    """2D: angle of the long principal axis of the mass distribution and the ratio of the principal
    second moments (1 for a disk, > 1 for an elongated, e.g. dumbbell-shaped, body)."""
    r = x - centre_of_mass(x, m)
    ixx, iyy, ixy = np.sum(m * r[:, 0] ** 2), np.sum(m * r[:, 1] ** 2), np.sum(m * r[:, 0] * r[:, 1])
    theta = 0.5 * math.atan2(2 * ixy, ixx - iyy)
    tr, det = ixx + iyy, ixx * iyy - ixy * ixy
    disc = math.sqrt(max(tr * tr / 4 - det, 0.0))
    lo = tr / 2 - disc
    return theta, (tr / 2 + disc) / lo if lo > 0 else float("inf")


def deformation(x, m, axes=(0, 1)):
    r"""Signed n = 2 deformation of a drop about its centre of mass, along fixed axes:

    .. math:: D = \frac{I_{xx} - I_{yy}}{I_{xx} + I_{yy}},\qquad I_{aa} = \sum_i m_i (x_{i,a} - x_{cm,a})^2

    (0 for a disk; for an ellipse of semi-axes a along x and b along y,
    :math:`(a^2 - b^2)/(a^2 + b^2)`).  It changes sign as an n = 2 oscillation passes through the
    circle, unlike the elongation (ratio of principal axes).
    Reference: second moments of the mass distribution, e.g. Landau & Lifshitz, Mechanics, sec. 32.
    """
    c = centre_of_mass(x, m)
    d = x - c
    a, b = axes
    Ixx = float(np.sum(m * d[:, a] ** 2))
    Iyy = float(np.sum(m * d[:, b] ** 2))
    return (Ixx - Iyy) / (Ixx + Iyy)


def fit_damped_oscillation(t, y, omega_range=None, n_grid=400):
    r"""Fit :math:`y(t) = C + e^{-\gamma t}(a\cos\omega t + b\sin\omega t)` by least squares.

    For each :math:`(\omega, \gamma)` on a grid the model is linear in :math:`(C, a, b)`, solved
    exactly; the grid minimum is then refined by two rounds of finer grids around it (the damping
    range is widened if the best value sits on its edge).  Returns
    ``{"omega", "gamma", "period", "amplitude", "offset", "cos", "sin", "t0", "rms"}`` (the model is
    ``offset + exp(-gamma (t - t0)) (cos cos(omega (t - t0)) + sin sin(omega (t - t0)))``).  ``omega_range`` defaults to
    ``(pi / span, 20 pi / span)`` (half a period to ten periods in the record), capped at the
    sampling's Nyquist frequency ``pi / median(dt)``.
    Reference: variable projection for separable least squares, Golub & Pereyra (1973) SIAM J.
    Numer. Anal. 10, 413.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    if len(t) < 6:
        raise ValueError("fitting an oscillation needs at least 6 samples")
    span = float(t[-1] - t[0])
    if not span > 0 or not np.all(np.isfinite(y)):
        raise ValueError("fitting an oscillation needs finite samples at increasing times")
    t0 = t - t[0]
    nyquist = math.pi / float(np.median(np.diff(t)))
    lo, hi = omega_range if omega_range is not None else (math.pi / span, min(20 * math.pi / span, nyquist))
    glo, ghi = 0.0, 10.0 / span

    def solve(w, g):
        e = np.exp(-g * t0)
        A = np.stack([np.ones_like(t0), e * np.cos(w * t0), e * np.sin(w * t0)], axis=1)
        coef, *_ = np.linalg.lstsq(A, y, rcond=None)
        r = y - A @ coef
        return float(r @ r), coef

    best = None
    wl, wh, gl, gh = lo, hi, glo, ghi
    for rnd in range(3):
        ws = np.linspace(wl, wh, n_grid if rnd == 0 else 60)
        gs = np.linspace(gl, gh, 40)
        for w in ws:
            for g in gs:
                r, coef = solve(w, g)
                if best is None or r < best[0]:
                    best = (r, w, g, coef)
        dw, dg = (ws[1] - ws[0]) * 2, (gs[1] - gs[0]) * 2
        wl, wh = max(lo, best[1] - dw), best[1] + dw
        if rnd == 0 and best[2] >= gs[-1]:  # heavily damped: the best gamma is at the edge, look further
            gl, gh = best[2], 10.0 * best[2]
        else:
            gl, gh = max(0.0, best[2] - dg), best[2] + dg
    r, w, g, coef = best
    return {"omega": float(w), "gamma": float(g), "period": float(2 * math.pi / w),
            "amplitude": float(math.hypot(coef[1], coef[2])), "offset": float(coef[0]),
            "cos": float(coef[1]), "sin": float(coef[2]), "t0": float(t[0]), "rms": float(math.sqrt(r / len(t)))}


def capillary_oscillation(t, D, R, rho, n=2, since=None):
    r"""Period and damping of an n = 2 shape oscillation, and the surface tension they imply.

    Fits :func:`fit_damped_oscillation` to the deformation ``D(t)`` (from ``since`` on), then the
    inviscid frequency :math:`\omega_0 = \sqrt{\omega^2 + \gamma^2}` (a damped oscillator's
    frequency :math:`\omega = \sqrt{\omega_0^2 - \gamma^2}`) and, from
    :math:`\omega_0^2 = n(n^2 - 1)\sigma/(\rho R^3)` (2D drop), :math:`\sigma = \omega_0^2 \rho R^3 / (n(n^2 - 1))`.
    Reference: Lamb (1932) Hydrodynamics, secs. 275 and 355 (viscous damping of capillary modes).
    """
    t = np.asarray(t, float)
    D = np.asarray(D, float)
    if since is not None:
        sel = t >= since
        t, D = t[sel], D[sel]
    fit = fit_damped_oscillation(t, D)
    w0 = math.sqrt(fit["omega"] ** 2 + fit["gamma"] ** 2)
    fit.update({"omega0": w0, "period0": 2 * math.pi / w0,
                "sigma": w0 * w0 * rho * R**3 / (n * (n * n - 1)), "R": float(R), "rho": float(rho), "n": n,
                "since": since})
    return fit
