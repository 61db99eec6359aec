"""Experimental data a probe series can be plotted against (``reference: {data: NAME, ...}``).

Each entry is dimensionless data with its scaling to the scene's units: ``to_scene(length,
gravity)`` returns ``(t, value)`` arrays.  Only published data are bundled, each with its source;
nothing is invented.  Both sets are surge fronts of the collapse of a column of width L and height
2L, Z = x/L against T = t sqrt(2g/L), so t = T / sqrt(2g/L) and x = Z L.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.dam_break import MARTIN_MOYCE_A225

#: Koshizuka & Oka (1996), Nucl. Sci. Eng. 123, 421, the experiment (H = 2L): (T, Z), as digitised
#: in PySPH (pypr/pysph, pysph/examples/db_exp_data.py, "ko_data")
KOSHIZUKA_OKA_1996 = np.array([[0.0, 1.000], [0.381, 1.111], [0.769, 1.252], [1.153, 1.505], [1.537, 1.892],
                               [1.935, 2.241], [2.323, 2.615], [2.719, 3.003], [3.096, 3.624]])


@dataclass(frozen=True)
class ReferenceData:
    name: str
    citation: str
    #: the gauge kind the data describe
    kind: str
    #: (T, Z) rows, dimensionless
    data: np.ndarray

    def to_scene(self, length: float, gravity: float):
        """``(t, x)`` in the scene's units: t = T / sqrt(2 g / L), x = Z L."""
        T, Z = self.data[:, 0], self.data[:, 1]
        return T / np.sqrt(2.0 * gravity / length), Z * length


REFERENCES = {
    "martin_moyce_1952": ReferenceData(
        "martin_moyce_1952",
        "Martin & Moyce (1952) Phil. Trans. R. Soc. A 244, 312, Fig. 3 (n^2 = 2, a = 2.25 in), as digitised in PySPH "
        "(pysph/examples/db_exp_data.py, mm_data_2)", "front", MARTIN_MOYCE_A225),
    "koshizuka_oka_1996": ReferenceData(
        "koshizuka_oka_1996",
        "Koshizuka & Oka (1996) Nucl. Sci. Eng. 123, 421, experiment, as digitised in PySPH "
        "(pysph/examples/db_exp_data.py, ko_data)", "front", KOSHIZUKA_OKA_1996),
}
