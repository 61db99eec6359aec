"""Dam-break metrics: the surge front against Martin & Moyce (1952)."""
from __future__ import annotations

import numpy as np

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
    the data points within the simulated range."""
    data = np.asarray(data)
    inside = data[:, 0] <= T.max()
    return data[inside, 0], np.interp(data[inside, 0], T, Z) - data[inside, 1]
