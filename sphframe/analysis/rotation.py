r"""Rotation of a body of particles, measured as rotation (not as the turning of a shape).

Three angles, each a function of time, for a body such as two drops that collide off centre:

* the **rigid-rotation angle** :math:`\theta_\Omega(t) = \int_{t_0}^{t} \Omega\,dt'`, with
  :math:`\Omega = L/I` the angular velocity of the rigid rotation that best fits the velocities
  (:func:`rigid_angular_velocity`);
* the **material-line angle** :math:`\varphi(t)`: the direction of the line joining the centres of
  mass of two particle sets that are fixed once for all (e.g. the particles of each drop)
  (:func:`material_line_angle`);
* the **principal-axis angle** :math:`\psi(t)` of the long axis of the mass distribution
  (:func:`principal_axis_angle`), which turns by 90 degrees whenever an n = 2 shape oscillation
  switches the elongation from one axis to the other, without any rotation of the material.

Functions take NumPy arrays (positions ``x`` (N, d), velocities ``v`` (N, d), masses ``m`` (N,)
of one frame, or (T, N, d) stacks of frames) so they can be used on any data;
:func:`rotation_series` applies them to the frames of a sphframe run (an :class:`xarray.Dataset`).
"""
from __future__ import annotations

import math

import numpy as np

from .drops import centre_of_mass


def rigid_angular_velocity(x, v, m):
    r"""Angular velocity of the best rigid rotation about the centre of mass.

    With :math:`\mathbf r_i = \mathbf x_i - \mathbf x_{cm}` and :math:`\mathbf u_i = \mathbf v_i - \mathbf v_{cm}`,
    the rigid field :math:`\mathbf u = \boldsymbol\Omega \times \mathbf r` that minimises
    :math:`\sum_i m_i |\mathbf u_i - \boldsymbol\Omega\times\mathbf r_i|^2` solves
    :math:`\mathsf I\,\boldsymbol\Omega = \mathbf L`, with the angular momentum
    :math:`\mathbf L = \sum_i m_i\,\mathbf r_i\times\mathbf u_i` and the inertia tensor
    :math:`\mathsf I = \sum_i m_i (|\mathbf r_i|^2 \mathbb 1 - \mathbf r_i \mathbf r_i^T)`.
    In 2D this is :math:`\Omega = L_z / I`, :math:`I = \sum_i m_i |\mathbf r_i|^2` (a scalar, positive
    counter-clockwise); in 3D a vector.  For a rigidly rotating body it is the exact angular velocity.
    Reference: Landau & Lifshitz, Mechanics, secs. 32-33 (inertia tensor, L = I Omega).
    """
    x, v, m = np.asarray(x, float), np.asarray(v, float), np.asarray(m, float)
    M = m.sum()
    r = x - (m[:, None] * x).sum(0) / M
    u = v - (m[:, None] * v).sum(0) / M
    d = x.shape[1]
    if d == 2:
        L = float(np.sum(m * (r[:, 0] * u[:, 1] - r[:, 1] * u[:, 0])))
        inertia = float(np.sum(m * (r * r).sum(1)))
        return L / inertia if inertia > 0 else float("nan")
    if d == 3:
        L = (m[:, None] * np.cross(r, u)).sum(0)
        r2 = (r * r).sum(1)
        inertia = np.eye(3) * np.sum(m * r2) - np.einsum("i,ij,ik->jk", m, r, r)
        return np.linalg.solve(inertia, L)
    raise ValueError("a rotation needs two or three dimensions")


def integrated_rotation(t, omega):
    r"""Cumulative angle :math:`\theta(t_k) = \int_{t_0}^{t_k} \Omega\,dt` by the trapezoidal rule
    (exact for an angular velocity linear in time between frames; radians, 0 at the first frame).
    Reference: trapezoidal rule, e.g. Press et al., Numerical Recipes, sec. 4.1."""
    t, w = np.asarray(t, float), np.asarray(omega, float)
    out = np.zeros_like(w)
    if len(w) > 1:
        out[1:] = np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))
    return out


def _unwrap_from_first(angle, period=2 * math.pi):
    a = np.unwrap(np.asarray(angle, float), period=period)
    return a - a[0]


def material_line_angle(xs, m, a, b):
    r"""Angle turned by the material line from the centre of mass of the particle set ``a`` to that of
    ``b`` (boolean masks or index arrays, fixed over time), for 2D frames ``xs`` (T, N, 2):

    .. math:: \varphi(t) = \operatorname{atan2}(\Delta y, \Delta x) - \varphi(t_0),\qquad
              \Delta\mathbf x = \mathbf x_{cm}^{(b)}(t) - \mathbf x_{cm}^{(a)}(t)

    unwrapped so that it grows continuously past :math:`\pm\pi` (radians, counter-clockwise positive).
    Because the sets move with the material, it measures how far the material has turned, whatever the
    shape does.  Reference: material lines in kinematics, e.g. Batchelor (1967), An Introduction to
    Fluid Dynamics, sec. 2.1.
    """
    xs = np.asarray(xs, float)
    if xs.ndim != 3 or xs.shape[2] != 2:
        raise ValueError("the material-line angle needs 2D frames (T, N, 2)")
    m = np.asarray(m, float)
    ia, ib = np.asarray(a), np.asarray(b)
    ma, mb = m[ia], m[ib]
    ca = np.einsum("p,tpd->td", ma, xs[:, ia]) / ma.sum()
    cb = np.einsum("p,tpd->td", mb, xs[:, ib]) / mb.sum()
    d = cb - ca
    return _unwrap_from_first(np.arctan2(d[:, 1], d[:, 0]))


def principal_axis_angle(xs, m):
    r"""Angle turned by the long principal axis of the mass distribution of 2D frames ``xs`` (T, N, 2):
    :math:`\psi = \tfrac12 \operatorname{atan2}(2 I_{xy}, I_{xx} - I_{yy})`, unwrapped with period
    :math:`\pi` (an axis has no direction), relative to the first frame (radians).  It turns by
    90 degrees in an instant when the two principal moments cross, e.g. as an n = 2 oscillation
    switches the elongation, so it is a measure of the shape, not of the material's rotation.
    Reference: Landau & Lifshitz, Mechanics, sec. 32 (principal axes)."""
    xs = np.asarray(xs, float)
    m = np.asarray(m, float)
    c = np.einsum("p,tpd->td", m, xs) / m.sum()
    r = xs - c[:, None, :]
    ixx = np.einsum("p,tp->t", m, r[..., 0] ** 2)
    iyy = np.einsum("p,tp->t", m, r[..., 1] ** 2)
    ixy = np.einsum("p,tp->t", m, r[..., 0] * r[..., 1])
    return _unwrap_from_first(0.5 * np.arctan2(2 * ixy, ixx - iyy), period=math.pi)


def orbital_fraction(x, v, m, a, b):
    r"""Share of the angular momentum (2D, about the centre of mass) carried by the orbital motion of
    the centres of mass of the particle sets ``a`` and ``b``:

    .. math:: \frac{\sum_{g\in\{a,b\}} M_g (\mathbf x_g - \mathbf x_{cm}) \times \mathbf v_g}
                    {\sum_i m_i (\mathbf x_i - \mathbf x_{cm}) \times \mathbf v_i}

    1 while two drops move as points (before contact), 0 when all the angular momentum is in motion
    about their own centres (spin, internal circulation), when the material line stops turning.
    Reference: Koenig's decomposition of angular momentum, e.g. Goldstein, Classical Mechanics, sec. 1.2."""
    x, v, m = np.asarray(x, float), np.asarray(v, float), np.asarray(m, float)
    c = centre_of_mass(x, m)
    r = x - c
    total = float(np.sum(m * (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0])))
    orb = 0.0
    for g in (np.asarray(a), np.asarray(b)):
        mg = m[g].sum()
        rg = (m[g, None] * x[g]).sum(0) / mg - c
        vg = (m[g, None] * v[g]).sum(0) / mg
        orb += mg * (rg[0] * vg[1] - rg[1] * vg[0])
    return orb / total


def min_distance(xa, xb):
    """Smallest distance between a particle of set ``xa`` (Na, d) and one of ``xb`` (Nb, d)
    (exact; blocks of ``xa`` against all of ``xb``)."""
    xa, xb = np.asarray(xa, float), np.asarray(xb, float)
    best = np.inf
    for s in range(0, len(xa), 256):
        d2 = ((xa[s:s + 256, None, :] - xb[None, :, :]) ** 2).sum(-1)
        best = min(best, float(d2.min()))
    return math.sqrt(best)


def contact_time(t, xs, a, b, distance):
    """First time at which a particle of set ``a`` comes within ``distance`` of one of set ``b``
    (linear interpolation of the gap between the two frames that bracket it); NaN if never."""
    t = np.asarray(t, float)
    gaps = np.array([min_distance(x[a], x[b]) for x in np.asarray(xs, float)])
    k = np.flatnonzero(gaps <= distance)
    if not len(k):
        return float("nan"), gaps
    k = int(k[0])
    if k == 0:
        return float(t[0]), gaps
    g0, g1 = gaps[k - 1], gaps[k]
    return float(t[k - 1] + (g0 - distance) / (g0 - g1) * (t[k] - t[k - 1])), gaps


def angle_between(t, angle, t_start, t_end):
    """Angle turned between ``t_start`` and ``t_end`` (linear interpolation of a series sampled at ``t``)."""
    t, angle = np.asarray(t, float), np.asarray(angle, float)
    return float(np.interp(t_end, t, angle) - np.interp(t_start, t, angle))


def group_masks(ds, groups=None):
    """Boolean masks of two particle groups of a sphframe run (by name; default: its first two)."""
    if "group" not in ds:
        raise ValueError("the run has no particle groups")
    names = str(ds["group"].attrs.get("group_names", "")).split(",")
    gid = np.asarray(ds["group"].values)
    if groups is None:
        if len(names) < 2:
            raise ValueError(f"the run has one particle group ({names[0]}); a material line needs two")
        groups = names[:2]
    out = []
    for g in groups:
        if g not in names:
            raise ValueError(f"group '{g}' is not in the run; groups: {', '.join(names)}")
        out.append(gid == names.index(g))
    return out


def rotation_series(ds, groups=None, contact_distance=None):
    r"""The rotation diagnostics of a 2D run with (at least) two particle groups, frame by frame:

    ``time``, ``omega`` (:math:`\Omega = L/I`), ``theta_omega`` (:math:`\int \Omega\,dt`, radians),
    ``line_angle`` (material line between the groups' centres of mass), ``axis_angle`` (principal axis),
    ``gap`` (smallest distance between the groups), and ``contact_time`` (first time the gap is at most
    ``contact_distance``; default: the kernel support, the ``kernel_support`` attribute (files written
    before it existed: ``smoothing_length``, which was the support of the seed's Lucy kernel), else 3).
    """
    if ds.sizes.get("spatial", 0) != 2:
        raise ValueError("the rotation diagnostics are for 2D runs")
    a, b = group_masks(ds, groups)
    t = np.asarray(ds["time"].values, float)
    xs = np.asarray(ds["x"].values, float)
    vs = np.asarray(ds["v"].values, float)
    m = np.asarray(ds["m"].values, float)
    if m.ndim == 2:
        m = m[0]
    sel = a | b
    omega = np.array([rigid_angular_velocity(x[sel], v[sel], m[sel]) for x, v in zip(xs, vs)])
    dist = contact_distance if contact_distance is not None else float(ds.attrs.get("kernel_support", ds.attrs.get("smoothing_length", 3.0)))
    tc, gaps = contact_time(t, xs, a, b, dist)
    return {"time": t, "omega": omega, "theta_omega": integrated_rotation(t, omega),
            "line_angle": material_line_angle(xs, m, a, b), "axis_angle": principal_axis_angle(xs[:, sel], m[sel]),
            "gap": gaps, "contact_time": tc, "contact_distance": dist}


def plot_rotation(series, path, title=None, marks=(230.0,)):
    """Angle against time for the principal axis, the material line and the integral of L/I (degrees),
    with the contact time and the times ``marks`` (default t = 230) drawn (PNG).  ``series``: one
    :func:`rotation_series` result, or a list of ``(panel title, result)`` for panels side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = series if isinstance(series, list) else [(title, series)]
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.5), squeeze=False)
    for ax, (ptitle, s) in zip(axes[0], panels):
        t = s["time"]
        for key, lab, st in (("axis_angle", "principal axis (shape)", "C0-"),
                             ("line_angle", "material line (drop centres)", "C1-"),
                             ("theta_omega", r"$\int L/I\,dt$ (rigid rotation)", "C2-")):
            ax.plot(t, np.degrees(s[key]), st, label=lab)
        sign = -1.0 if s["theta_omega"][-1] < 0 else 1.0
        for y in (180, 360):
            ax.axhline(sign * y, color="0.6", lw=0.7, ls=":")
        tc = s.get("contact_time")
        if tc is not None and np.isfinite(tc):
            ax.axvline(tc, color="k", lw=0.8, ls="--", label=f"contact t = {tc:.3g}")
        for tm in marks:
            if tm > t[-1]:
                continue
            ax.axvline(tm, color="0.4", lw=0.8, ls="-.")
            for key, col in (("axis_angle", "C0"), ("line_angle", "C1"), ("theta_omega", "C2")):
                val = np.degrees(np.interp(tm, t, s[key]))
                ax.annotate(f"{val:.0f}°", (tm, val), color=col, fontsize=8, xytext=(4, 2), textcoords="offset points")
        ax.set_xlabel("t")
        ax.set_ylabel("angle turned since t = 0 [degrees]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
        if ptitle:
            ax.set_title(ptitle, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def analyze_columns(ds, every_frame=None):
    """For ``sphframe analyze``: the rotation columns of a 2D run with two or more groups, as
    ``({name: (short label, values per frame)}, summary line)``; ``({}, None)`` for other runs.
    Angles in degrees.  ``every_frame``: the whole run where ``ds`` is a thinned selection of its
    frames (``analyze --every K``).  The series are then computed from every frame and sampled at the
    selected ones: the contact time is not interpolated between the selected frames (with K = 4 that
    read t = 177 for a contact at t = 50), the integral of L/I is not a trapezoid over K-frame steps,
    and the angles are unwrapped frame by frame (with K = 46 the seed collision's angles since contact
    came out -45.8 and -72.9 degrees from the thinned frames against +58.2 and +78.7 from every frame)."""
    full = every_frame is not None and every_frame.sizes.get("time", 0) > ds.sizes.get("time", 0)
    try:
        s = rotation_series(every_frame if full else ds)
    except (ValueError, KeyError):
        return {}, None
    # the selected frames' rows of the whole run's series (the summary below reads the whole series)
    rows = np.searchsorted(s["time"], np.asarray(ds["time"].values, float)) if full else slice(None)
    cols = {"rigid_angular_velocity": ("L/I", s["omega"][rows]),
            "rigid_rotation_angle": ("intLI_deg", np.degrees(s["theta_omega"][rows])),
            "material_line_angle": ("line_deg", np.degrees(s["line_angle"][rows])),
            "principal_axis_angle": ("axis_deg", np.degrees(s["axis_angle"][rows]))}
    t = s["time"]
    tc = s["contact_time"]
    note = (f"rotation (groups' first two; degrees since t = {t[0]:.4g}): contact (gap <= {s['contact_distance']:g}) "
            f"at t = {tc:.4g}" if np.isfinite(tc) else "rotation: the groups never came within "
            f"{s['contact_distance']:g} of each other")
    if np.isfinite(tc) and t[-1] > tc:
        note += (f"; since contact, by the last frame: material line {np.degrees(angle_between(t, s['line_angle'], tc, t[-1])):.1f}, "
                 f"int L/I {np.degrees(angle_between(t, s['theta_omega'], tc, t[-1])):.1f}, principal axis "
                 f"{np.degrees(angle_between(t, s['axis_angle'], tc, t[-1])):.1f}")
    return cols, note
