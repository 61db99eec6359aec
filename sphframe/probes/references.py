"""Experimental data a probe series can be plotted against (``reference: {data: NAME, ...}``).

Each entry is dimensionless data with its scaling to the scene's units: ``to_scene(length,
gravity)`` returns ``(t, value)`` arrays.  Only published data are bundled, each with its source;
nothing is invented.  The two front sets are surge fronts of the collapse of a column of width L and
height 2L, Z = x/L against T = t sqrt(2g/L), so t = T / sqrt(2g/L) and x = Z L; the two height sets are the
same column's residual height at the back wall, eta = h/(2L) against tau = t sqrt(g/L).  The SPHERIC test-2
series (3D, Kleefsman et al. 2005) and Lobovsky et al.'s (2014) sensor-2 pressure (2D, H = 300 mm) are
measured series, bundled as CSV files in ``data/`` with their source in the header, and given here in SI
units (``scaling="si"``); Lobovsky et al.'s sensors 1, 3 and 4 are points digitised from the paper's
figures (by PySPH), also in ``data/`` with their source.
"""
from __future__ import annotations

import functools
import pathlib
from dataclasses import dataclass

import numpy as np

from ..analysis.dam_break import MARTIN_MOYCE_A225

#: Koshizuka & Oka (1996), Nucl. Sci. Eng. 123, 421, the experiment (H = 2L): (T, Z), as digitised
#: in PySPH (pypr/pysph, pysph/examples/db_exp_data.py, "ko_data")
KOSHIZUKA_OKA_1996 = np.array([[0.0, 1.000], [0.381, 1.111], [0.769, 1.252], [1.153, 1.505], [1.537, 1.892],
                               [1.935, 2.241], [2.323, 2.615], [2.719, 3.003], [3.096, 3.624]])


@functools.lru_cache(maxsize=None)
def _read_table(path: pathlib.Path) -> np.ndarray:
    """A bundled CSV table (``#`` comments), read once per process."""
    return np.loadtxt(path, delimiter=",", comments="#")


def _table(path: pathlib.Path) -> np.ndarray:
    """A fresh copy of a bundled table: the file is read once, and callers may change what they get."""
    return _read_table(path).copy()


@dataclass(frozen=True)
class ReferenceData:
    name: str
    citation: str
    #: the gauge kind the data describe
    kind: str
    #: (T, Z) rows, dimensionless (``scaling="front"``), or (t, value) rows in SI units (``scaling="si"``)
    data: np.ndarray
    #: "front": Martin & Moyce's front variables (T = t sqrt(2g/L), Z = x/L); "height": their residual-height
    #: variables for the n^2 = 2 column (tau = t sqrt(g/L), eta = h/(2L)); "si": seconds and metres or pascals,
    #: used as they are
    scaling: str = "front"

    def to_scene(self, length: float, gravity: float):
        """``(t, x)`` in the scene's units: t = T / sqrt(2 g / L), x = Z L (``front``); t = tau / sqrt(g / L),
        h = 2 L eta (``height``); SI data unchanged (the scene must then be in SI units; ``length`` and
        ``gravity`` are ignored)."""
        T, Z = self.data[:, 0], self.data[:, 1]
        if self.scaling == "si":
            return T.copy(), Z.copy()
        if self.scaling == "height":
            return T / np.sqrt(gravity / length), Z * 2.0 * length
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


#: Martin & Moyce (1952), n^2 = 2: the residual height at the back wall, (tau, eta) = (t sqrt(g/a), h/(2a)), measured,
#: via Ocellaris (Apache-2.0); and the same experiment as drawn by Koshizuka & Oka (1996), digitised by
#: SmoothedParticles.jl (MIT), whose time t sqrt(2g/a) is turned into tau here (divided by sqrt 2).  Sources and
#: licences in the files' headers.
MARTIN_MOYCE_HEIGHT_FILE = pathlib.Path(__file__).with_name("data") / "martin_moyce1952_height_n2_ocellaris.csv"
KOSHIZUKA_OKA_HEIGHT_FILE = pathlib.Path(__file__).with_name("data") / "koshizuka_oka1996_height_smoothedparticles.csv"


def residual_height(source: str = "martin_moyce_1952") -> np.ndarray:
    """The back wall's residual height of the n^2 = 2 column as ``(tau, eta)`` rows, tau = t sqrt(g/a),
    eta = h/(2a): ``"martin_moyce_1952"`` (17 measured points) or ``"koshizuka_oka_1996"`` (7 points digitised
    from the figure; its T = t sqrt(2g/a) divided by sqrt 2)."""
    if source == "martin_moyce_1952":
        return _table(MARTIN_MOYCE_HEIGHT_FILE)
    if source == "koshizuka_oka_1996":
        d = _table(KOSHIZUKA_OKA_HEIGHT_FILE)
        return np.column_stack([d[:, 0] / np.sqrt(2.0), d[:, 1]])
    raise ValueError(f"unknown residual-height source {source!r}: martin_moyce_1952 or koshizuka_oka_1996")


REFERENCES["martin_moyce_1952_height"] = ReferenceData(
    "martin_moyce_1952_height",
    "Martin & Moyce (1952) Phil. Trans. R. Soc. A 244, 312, tables 2 and 6 (n^2 = 2, a = 2.25 in): the residual "
    "height at the back wall, measured, as embedded in Ocellaris (scripts/plot_dam_break.py)", "height",
    residual_height("martin_moyce_1952"), "height")
REFERENCES["koshizuka_oka_1996_height"] = ReferenceData(
    "koshizuka_oka_1996_height",
    "Koshizuka & Oka (1996) Nucl. Sci. Eng. 123, 421, the experiment (Martin & Moyce's n^2 = 2) drawn in their "
    "figure: the height at the back wall, as digitised in SmoothedParticles.jl", "height",
    residual_height("koshizuka_oka_1996"), "height")


#: SPHERIC test 2 (Kleefsman et al. 2005), measured: t [s], H1-H4 [m], P1 [Pa]; the file's header gives
#: the source, the licence and the processing (benchmarks/dam_break_spheric_data.py)
SPHERIC_TEST2_FILE = pathlib.Path(__file__).with_name("data") / "spheric_test2_kleefsman2005.csv"
SPHERIC_TEST2_COLUMNS = ("t", "H1", "H2", "H3", "H4", "P1")


def spheric_test2() -> dict:
    """The bundled SPHERIC test-2 series as ``{column: array}`` (columns :data:`SPHERIC_TEST2_COLUMNS`)."""
    d = _table(SPHERIC_TEST2_FILE)
    return {c: d[:, i] for i, c in enumerate(SPHERIC_TEST2_COLUMNS)}


_T2 = spheric_test2()
_T2_CITATION = ("Kleefsman et al. (2005) J. Comput. Phys. 206, 363, SPHERIC test 2 (MARIN), measured {}; "
                "test_case_2_exp_data.xls via AQUAgpusph")
for _c, _kind in (("H1", "height"), ("H2", "height"), ("H3", "height"), ("H4", "height"), ("P1", "point")):
    REFERENCES[f"spheric_test2_{_c}"] = ReferenceData(
        f"spheric_test2_{_c}", _T2_CITATION.format(_c), _kind, np.column_stack([_T2["t"], _T2[_c]]), "si")


#: Lobovsky et al. (2014), H = 300 mm, sensor 2 (downstream wall, 15 mm up): measured percentiles over 100 runs,
#: dimensionless (t* = t sqrt(g/H), p* = p/(rho g H)); source, licence and processing in the file's header
#: (benchmarks/dam_break_2d_lobovsky_data.py)
LOBOVSKY2014_FILE = pathlib.Path(__file__).with_name("data") / "lobovsky2014_h300_sensor2.csv"
LOBOVSKY2014_COLUMNS = ("t_star", "p2_5", "median", "p97_5")
#: the experiment's scales for the SI references: the water height H [m], g [m/s^2] and the density rho [kg/m^3]
#: that AQUAgpusph's Lobovsky example uses (997; 1000 would change p by 0.3 %)
LOBOVSKY2014_H, LOBOVSKY2014_G, LOBOVSKY2014_RHO = 0.3, 9.81, 997.0


def lobovsky2014(si: bool = False) -> dict:
    """The bundled Lobovsky et al. (2014) sensor-2 series as ``{column: array}`` (columns
    :data:`LOBOVSKY2014_COLUMNS`), dimensionless, or with ``si=True`` as ``t`` [s] and the three pressure
    percentiles [Pa]: t = t* sqrt(H/g), p = p* rho g H with the experiment's H = 0.3 m, g = 9.81, rho = 997."""
    d = _table(LOBOVSKY2014_FILE)
    out = {c: d[:, i] for i, c in enumerate(LOBOVSKY2014_COLUMNS)}
    if si:
        H, g, rho = LOBOVSKY2014_H, LOBOVSKY2014_G, LOBOVSKY2014_RHO
        out = {"t": out["t_star"] * np.sqrt(H / g), **{c: out[c] * rho * g * H for c in LOBOVSKY2014_COLUMNS[1:]}}
    return out


_L14 = lobovsky2014(si=True)
_LABEL = {"p2_5": "2.5 %", "median": "median", "p97_5": "97.5 %"}
for _c in LOBOVSKY2014_COLUMNS[1:]:
    REFERENCES[f"lobovsky2014_P2_{_c}"] = ReferenceData(
        f"lobovsky2014_P2_{_c}", f"Lobovsky et al. (2014) sensor 2 {_LABEL[_c]}, "
        f"J. Fluids Struct. 48, 407, H = 300 mm, measured over 100 runs, via AQUAgpusph", "point",
        np.column_stack([_L14["t"], _L14[_c]]), "si")


#: Lobovsky et al. (2014), H = 300 mm, sensors 1, 3, 4 (downstream wall, 3, 30, 80 mm up): points DIGITISED from
#: the paper's figures by PySPH's authors (pypr/pysph, pysph/examples/db_exp_data.py, BSD-3), irregular in time,
#: dimensionless (t* = t sqrt(g/H), p* = p/(rho g H)); source, licence and processing in the file's header
#: (benchmarks/dam_break_2d_lobovsky_pysph_data.py).  Rows in the order along the curve (vertical segments share t*).
LOBOVSKY2014_DIGITISED_FILE = pathlib.Path(__file__).with_name("data") / "lobovsky2014_h300_sensors134_pysph.csv"
#: the sensors' centres above the floor [m], sensors 1-4 (on the downstream wall, x = 1.61 m)
LOBOVSKY2014_SENSOR_Y = {1: 0.003, 2: 0.015, 3: 0.030, 4: 0.080}


def lobovsky2014_digitised(si: bool = False) -> dict:
    """The digitised Lobovsky et al. (2014) sensors 1, 3, 4 as ``{sensor: (t_star, p_star)}`` arrays in the
    file's row order (the order along the figure's curve; several rows share a time in a vertical segment),
    or with ``si=True`` as ``(t [s], p [Pa])``: t = t* sqrt(H/g), p = p* rho g H (H = 0.3 m, g = 9.81,
    rho = 997, as :func:`lobovsky2014`)."""
    d = _table(LOBOVSKY2014_DIGITISED_FILE)
    out = {}
    for s in (1, 3, 4):
        w = d[:, 0] == s
        t, p = d[w, 1], d[w, 2]
        if si:
            t, p = t * np.sqrt(LOBOVSKY2014_H / LOBOVSKY2014_G), p * LOBOVSKY2014_RHO * LOBOVSKY2014_G * LOBOVSKY2014_H
        out[s] = (t, p)
    return out


for _s, (_t, _p) in lobovsky2014_digitised(si=True).items():
    REFERENCES[f"lobovsky2014_P{_s}"] = ReferenceData(
        f"lobovsky2014_P{_s}", f"Lobovsky et al. (2014) sensor {_s} (digitised from the paper's figure by PySPH), "
        f"J. Fluids Struct. 48, 407, H = 300 mm, y = {1000 * LOBOVSKY2014_SENSOR_Y[_s]:.0f} mm", "point",
        np.column_stack([_t, _p]), "si")
