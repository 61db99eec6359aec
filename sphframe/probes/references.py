"""Experimental data a probe series can be plotted against (``reference: {data: NAME, ...}``).

Each entry is dimensionless data with the scaling to the scene's units: ``to_scene(length, gravity)``
returns ``(t, value)`` arrays.  Only published, citable data are bundled; nothing is invented.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..analysis.dam_break import MARTIN_MOYCE_A225


@dataclass(frozen=True)
class ReferenceData:
    name: str
    citation: str
    #: the gauge kind the data describe
    kind: str
    #: (length L, gravity g) -> (t, value) in the scene's units
    to_scene: Callable


REFERENCES = {
    "martin_moyce_1952": ReferenceData(
        "martin_moyce_1952",
        "Martin & Moyce (1952) Phil. Trans. R. Soc. A 244, 312, Fig. 3 (n^2 = 2, a = 2.25 in), surge front "
        "Z = x/a against T = t sqrt(2g/a), as digitised in PySPH (pysph/examples/db_exp_data.py)",
        "front",
        lambda L, g: (MARTIN_MOYCE_A225[:, 0] / np.sqrt(2.0 * g / L), MARTIN_MOYCE_A225[:, 1] * L),
    ),
}
