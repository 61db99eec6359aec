"""Dam-break metrics: the surge front and the residual height at the back wall against Martin & Moyce (1952)."""
from __future__ import annotations

import numpy as np

from ..probes.sampling import SampleSchedule, surface_height

#: Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, 312, Fig. 3, n^2 = 2, a = 2.25 in: (T, Z) with
#: T = t sqrt(2 g / a), Z = x_front / a, as digitised in PySPH (pypr/pysph, pysph/examples/db_exp_data.py,
#: "mm_data_2"); the first points of that series only (the tests and docs use T <= 3.5).
MARTIN_MOYCE_A225 = np.array([[0.832, 1.217], [1.219, 1.474], [1.997, 2.292], [2.547, 2.995], [3.345, 4.134]])


def surge_front(ds, L: float, g: float, group: int = 0, axis: int = 0, dx: float | None = None):
    """The surge front of a dam break: ``(T, Z)`` per frame with :math:`T = t\\sqrt{2g/L}` and
    :math:`Z = x_{\\rm front}/L`, :math:`x_{\\rm front} = \\max_i x_i + \\Delta/2` over the particles of
    ``group`` (the leading particle's centre plus half the spacing ``dx``, so that Z = 1 at T = 0 for a
    column of width L starting at x = 0)."""
    t = ds["time"].values
    sel = ds["group"].values == group
    xf = ds["x"].values[:, sel, axis].max(axis=1) + (0.5 * dx if dx else 0.0)
    return t * np.sqrt(2 * g / L), xf / L


def front_error(T, Z, data=MARTIN_MOYCE_A225):
    """Z_sim - Z_exp at the experiment's times (the simulated front interpolated linearly in T), for
    the data points within the simulated range (any series against its data: :func:`height_error`)."""
    data = np.asarray(data)
    inside = data[:, 0] <= T.max()
    return data[inside, 0], np.interp(data[inside, 0], T, Z) - data[inside, 1]


#: the kernel-sum threshold of the back wall's height gauge: the fluid fills only the quarter-plane x > 0, z < h
#: around the wall's top corner of the water, where the sum is 1/4 (W even), and 1/2 below it on the wall
WALL_THRESHOLD = 0.25
#: the column's aspect H/L that Martin & Moyce's residual heights were measured for (n^2 = 2), and the tolerance
#: within which a scene's column counts as that one (else the height errors are NaN)
HEIGHT_ASPECT, HEIGHT_ASPECT_TOL = 2.0, 0.05
#: the rise of the back wall's height above its lowest value so far (in 2L) that marks the return of the wave
#: reflected from the far wall: the measured residual height only falls, and the comparison ends there
HEIGHT_RETURN = 0.05
#: the interval of the back wall's height samples, in tau = t sqrt(g/L) (the first step at or after each multiple;
#: Martin & Moyce's points are 0.15-2 apart): a kernel sum along a line costs ~4 ms at 3200 particles
HEIGHT_EVERY = 0.005


def before_return(tau, eta, rise=HEIGHT_RETURN):
    """``(tau, eta)`` up to the first sample where eta exceeds its lowest value so far by more than ``rise``
    (the reflected wave's return to the back wall; Martin & Moyce's channel was long enough that theirs never
    came back within their data); all of it when that never happens."""
    tau, eta = np.asarray(tau, float), np.asarray(eta, float)
    back = np.flatnonzero(eta - np.minimum.accumulate(eta) > rise)
    n = back[0] if len(back) else len(eta)
    return tau[:n], eta[:n]


def height_error(tau, eta, data=None):
    """eta_sim - eta_exp at the experiment's times (the simulated residual height eta = h/(2L) interpolated
    linearly in tau = t sqrt(g/L)), for the data points within the simulated range; ``data`` default:
    Martin & Moyce's (1952) n^2 = 2 points (:func:`sphframe.probes.references.residual_height`)."""
    if data is None:
        from ..probes.references import residual_height

        data = residual_height("martin_moyce_1952")
    return front_error(np.asarray(tau, float), eta, data)


def _fluid_rows(sim) -> np.ndarray:
    """Mask of the fluid rows (the scenario's own particle groups) in the current storage order."""
    orig = np.zeros(sim.n, bool)
    for _, off, m in sim.groups[:len(sim.scenario.particles)]:
        orig[off:off + m] = True
    ids = getattr(sim, "_ids", None)
    return orig if ids is None else orig[ids]


class FrontTracker:
    """Records the surge front :math:`x_f = \\max_i x_i + \\Delta/2` over the fluid after every step
    (a ``progress`` callback of :meth:`Simulation.run`), with the column's width
    :math:`L = \\max x - \\min x + \\Delta`, height :math:`H` (the same along the last axis) and back face
    from the state it first sees, and the gravity :math:`g = |\\mathbf a|` of the body-force terms; and the
    residual height :math:`h` at the back wall every :data:`HEIGHT_EVERY` in tau (for an H = 2L column under
    gravity only):
    :func:`sphframe.probes.sampling.surface_height`
    along the vertical line on the back face, with the threshold :data:`WALL_THRESHOLD` (the fluid fills only
    one side of that line); for the ``dam_break_front`` study metric."""

    def __init__(self, sim=None, axis: int = 0):
        self.axis = axis
        self.t, self.xf = [], []
        self.t_h, self.h = [], []
        self._line = None
        if sim is not None:
            self._start(sim)

    def _start(self, sim) -> None:
        """The column's width and back face, the spacing and gravity from ``sim``'s current state."""
        dp = getattr(sim.context, "dp", None)
        self.dx = float(dp) if dp else 0.0
        g = sim.body_acceleration()  # the terms' Term.body_acceleration, summed
        self.g = 0.0 if g is None else float(np.linalg.norm(g))
        xs = sim.fields["x"][_fluid_rows(sim)]
        z = xs[:, -1]
        self.x0 = float(xs[:, self.axis].min()) - 0.5 * self.dx
        self.L = float(xs[:, self.axis].max() - xs[:, self.axis].min()) + self.dx
        self.z0 = float(z.min()) - 0.5 * self.dx
        self.H = float(z.max() - z.min()) + self.dx
        kernel = getattr(sim, "kernel", None)
        if kernel is not None and xs.shape[1] >= 2 and self.g > 0 and self._aspect_matches():
            base = np.median(xs, axis=0)  # the line's other coordinates (3D: the tank's middle)
            base[self.axis], base[-1] = self.x0, self.z0
            self._line = (base, self.z0 + 1.25 * self.H, kernel, SampleSchedule(HEIGHT_EVERY / np.sqrt(self.g / self.L)))
        self._record(sim)

    def _aspect_matches(self) -> bool:
        """Whether the column is Martin & Moyce's n^2 = 2 one (H/L = 2 within :data:`HEIGHT_ASPECT_TOL`)."""
        return self.L > 0 and abs(self.H / self.L - HEIGHT_ASPECT) <= HEIGHT_ASPECT_TOL * HEIGHT_ASPECT

    def _record(self, sim) -> None:
        fl = _fluid_rows(sim)
        f = sim.fields
        x = f["x"][fl]
        self.t.append(float(sim.time))
        self.xf.append(float(x[:, self.axis].max()) + 0.5 * self.dx)
        t = self.t[-1]
        if self._line is None:
            return
        base, top, kernel, schedule = self._line
        if schedule.due(t):
            self.t_h.append(t)
            self.h.append(surface_height(base, top, x.shape[1] - 1, x, f["m"][fl], f["rho"][fl], kernel,
                                         WALL_THRESHOLD))

    def __call__(self, sim, *args) -> None:
        """Record the front now (made without a Simulation, the first call takes the column from
        the state after the first step instead of the initial one)."""
        if self.t:
            self._record(sim)
        else:
            self._start(sim)

    def TZ(self):
        """``(T, Z)``: :math:`T = t\\sqrt{2g/L}`, :math:`Z = (x_f - x_0)/L`."""
        t, xf = np.asarray(self.t), np.asarray(self.xf)
        return t * np.sqrt(2.0 * self.g / self.L), (xf - self.x0) / self.L

    def tau_eta(self):
        """``(tau, eta)`` at the height's samples (every :data:`HEIGHT_EVERY` in tau): :math:`\\tau = t\\sqrt{g/L}`,
        :math:`\\eta = (h - z_0)/(2L)` (Martin & Moyce's residual height of the n^2 = 2 column); empty when no
        height was recorded (a column of another aspect, no gravity, or a simulation without a kernel)."""
        if not self.h:
            return np.zeros(0), np.zeros(0)
        return np.asarray(self.t_h) * np.sqrt(self.g / self.L), (np.asarray(self.h) - self.z0) / (2.0 * self.L)


def front_tracker(sim) -> FrontTracker:
    return FrontTracker(sim)


def martin_moyce_front_metric(sim, tracker: FrontTracker) -> dict:
    """The ``dam_break_front`` study metric: Z_sim - Z_exp (:func:`front_error`) at Martin & Moyce's
    (1952) times within the run, from the front recorded after every step: the largest
    (``front_error_max``, signed: the one of largest size), the RMS (``front_error_rms``) and the mean
    (``front_error_mean``), with the number of points (``front_points``); and the same of the residual height
    at the back wall, eta_sim - eta_exp (:func:`height_error`; ``height_error_max`` ... ``height_points``),
    for a column of aspect H/L = 2 within 5 % (Martin & Moyce's n^2 = 2; else NaN), at their points before the
    reflected wave returns to the back wall (:func:`before_return`).  NaN with no point in range."""
    T, Z = tracker.TZ()
    _, err = front_error(T, Z, MARTIN_MOYCE_A225)
    out = _error_stats("front", err)
    tau, eta = tracker.tau_eta()
    herr = np.zeros(0)
    if len(tau) and tracker._aspect_matches():
        _, herr = height_error(*before_return(tau, eta))
    out.update(_error_stats("height", herr))
    return out


def _error_stats(name: str, err) -> dict:
    """``{name}_error_max`` (signed: the one of largest size), ``_rms``, ``_mean`` and ``{name}_points``; NaN and
    0 points for no error."""
    if len(err) == 0:
        return {f"{name}_error_max": np.nan, f"{name}_error_rms": np.nan, f"{name}_error_mean": np.nan,
                f"{name}_points": 0}
    return {f"{name}_error_max": float(err[np.argmax(np.abs(err))]), f"{name}_error_rms": float(np.sqrt(np.mean(err**2))),
            f"{name}_error_mean": float(np.mean(err)), f"{name}_points": int(len(err))}
