"""The analysis metrics bind to contracts, not to component names (issue 11, deliverable 3).

Third-party-style components are defined here under names and parameter names the analysis never
looks for, and registered through a plugin object.  Each declares one contract:

* ``tp_viscosity`` (parameter ``kin_nu``): :meth:`Term.kinematic_viscosity`;
* ``tp_cohesion``: :meth:`Term.interaction_range`;
* ``tp_vortex`` / ``tp_sine``: :attr:`InitialCondition.metric` and :meth:`InitialCondition.exact_solution`;
* ``tp_slab``: :meth:`InitialCondition.uniform_state`;
* ``tp_walls``: :meth:`Boundary.plane_walls` (built on the shipped wall, under another name).

The states are set to the exact solutions at t > 0 (no simulation runs), so a metric reading the
right parameters gives zero error to rounding, and one reading wrong parameters does not.
"""
from __future__ import annotations

import math
from types import SimpleNamespace
from typing import ClassVar

import numpy as np
import pytest
from pydantic import Field

from sphframe import Compiled, Params, Term, hookimpl
from sphframe.analysis import accessor, errors, exact
from sphframe.builtin.boundaries.no_slip_wall import NoSlipWall
from sphframe.builtin.terms import morris_viscosity
from sphframe.components.initial_condition import InitialCondition
from sphframe.plugins import get_plugin_manager
from sphframe.registry import build_registry
from sphframe.study import metric_for


class TPViscosityParams(Params):
    kin_nu: float = Field(gt=0, description="kinematic viscosity", json_schema_extra={"units": "length2 time-1"})


class TPViscosity(Term):
    """Morris-form laminar viscosity under a foreign name.

    .. math:: \\frac{dv_i}{dt} \\mathrel{+}= \\sum_j \\frac{m_j 2\\nu}{\\rho_i\\rho_j}\\cdots

    Reference: Morris, Fox & Zhu (1997) JCP 136, 214.
    """

    name: ClassVar[str] = "tp_viscosity"
    category: ClassVar[str] = "other"
    reference: ClassVar[str] = "Morris, Fox & Zhu (1997) JCP 136, 214"
    Params = TPViscosityParams
    reads: ClassVar[tuple] = ("m", "rho", "v")
    writes: ClassVar[tuple] = ("dvdt",)

    def compiled(self):
        return Compiled(pair=morris_viscosity._pair, constants=(float(self.params.kin_nu), 1e-6), dx_tuple=True)

    def kinematic_viscosity(self, density):
        return float(self.params.kin_nu)


class TPCohesionParams(Params):
    reach: float = Field(gt=0, description="range of the attraction", json_schema_extra={"units": "length"})


class TPCohesion(Term):
    """A long-range attraction declared only through its range. Reference: none (a test stand-in)."""

    name: ClassVar[str] = "tp_cohesion"
    reference: ClassVar[str] = "test stand-in"
    Params = TPCohesionParams
    writes: ClassVar[tuple] = ("dvdt",)

    def compiled(self):
        return Compiled()

    def interaction_range(self):
        return float(self.params.reach)


class TPVortexParams(Params):
    speed: float = Field(description="amplitude")
    side: float = Field(description="box side")
    rho0: float = Field(description="density")


class TPVortex(InitialCondition):
    """A Taylor-Green vortex under foreign names. Reference: Taylor & Green (1937) Proc. R. Soc. A 158, 499."""

    name: ClassVar[str] = "tp_vortex"
    metric: ClassVar[str | None] = "taylor_green"
    reference: ClassVar[str] = "Taylor & Green (1937)"
    Params = TPVortexParams

    def exact_solution(self):
        return {"U": self.params.speed, "length": self.params.side, "density": self.params.rho0}


class TPSineParams(Params):
    waves: int = Field(description="wavelengths across the box")
    amp: float = Field(description="amplitude")


class TPSine(InitialCondition):
    """A temperature mode along y under foreign names. Reference: Carslaw & Jaeger (1959) sec. 2.2."""

    name: ClassVar[str] = "tp_sine"
    metric: ClassVar[str | None] = "heat_sine"
    reference: ClassVar[str] = "Carslaw & Jaeger (1959)"
    Params = TPSineParams

    def exact_solution(self):
        lo, hi = self.context.bounds[1]
        return {"axis": 1, "wavenumber": 2 * math.pi * self.params.waves / (hi - lo), "amplitude": self.params.amp,
                "origin": lo, "density": 2.0}


class TPSlabParams(Params):
    temp: float = Field(description="temperature")


class TPSlab(InitialCondition):
    """A slab at a uniform temperature. Reference: Carslaw & Jaeger (1959) sec. 2.4."""

    name: ClassVar[str] = "tp_slab"
    reference: ClassVar[str] = "Carslaw & Jaeger (1959)"
    Params = TPSlabParams

    def uniform_state(self):
        return {"temperature": self.params.temp, "density": 2.0}


class TPWalls(NoSlipWall):
    """The shipped no-slip wall under a foreign name (its plane walls are its contract)."""

    name: ClassVar[str] = "tp_walls"
    metric: ClassVar[str | None] = None


class ThirdParty:
    @hookimpl
    def sphframe_register_terms(self):
        return [TPViscosity, TPCohesion]

    @hookimpl
    def sphframe_register_initial_conditions(self):
        return [TPVortex, TPSine, TPSlab]

    @hookimpl
    def sphframe_register_boundaries(self):
        return [TPWalls]


@pytest.fixture(scope="module")
def reg():
    return build_registry(get_plugin_manager(autoload=False, extra_plugins=[("analysis-dist", ThirdParty())]))


def _run(sc, reg, t, **fields):
    """A finished run as the metrics see it (no simulation: the state is given)."""
    n = len(fields["x"])
    return SimpleNamespace(fields=fields, scenario=None, resolved=sc, registry=reg, time=t,
                           groups=[("fluid", 0, n)])


def _lattice(n, lo, hi):
    ax = [lo[d] + (np.arange(n[d]) + 0.5) * (hi[d] - lo[d]) / n[d] for d in range(2)]
    g = np.meshgrid(*ax, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


BASE = {"sphframe": 1, "name": "tp", "kernel": {"name": "quintic_spline", "h": 0.1},
        "integrator": {"name": "leapfrog"}, "run": {"end_time": 1.0}}


def test_taylor_green_takes_the_declared_solution_and_viscosity(reg):
    U, L, nu, t = 0.7, 2.0, 0.05, 0.3
    sc = {**BASE, "domain": {"dim": 2, "bounds": [[0, L], [0, L]]},
          "particles": [{"group": "fluid", "initial_condition": {"name": "tp_vortex", "speed": U, "side": L, "rho0": 3.0}}],
          "terms": [{"name": "tp_viscosity", "kin_nu": nu}]}
    x = _lattice((16, 16), (0, 0), (L, L))
    v, _ = exact.taylor_green(x, t, nu, U=U, L=L)
    e = errors.taylor_green_errors(_run(sc, reg, t, x=x, v=v, m=np.ones(len(x))))
    assert e["nu"] == nu
    assert e["l1_vector_error"] < 1e-14 and e["l1_error"] < 1e-14
    # a wrong viscosity is seen: the same state measured with 2 nu is off
    assert errors.taylor_green_errors(_run(sc, reg, t, x=x, v=v, m=np.ones(len(x))), nu=2 * nu)["l1_error"] > 1e-3
    assert metric_for(sc, None, registry=reg).name == "taylor_green"


def test_heat_sine_takes_the_declared_mode(reg):
    kappa, cv, t = 0.01, 1.5, 0.4
    sc = {**BASE, "domain": {"dim": 2, "bounds": [[0, 1], [0, 2]]},
          "particles": [{"group": "fluid", "initial_condition": {"name": "tp_sine", "waves": 2, "amp": 0.2}}],
          "equation_of_state": {"name": "ideal_gas", "gamma": 1.4, "c_v": cv},
          "terms": [{"name": "brookshaw_heat_conduction", "conductivity": kappa}]}
    x = _lattice((8, 40), (0, 0), (1, 2))
    k, alpha = 2 * math.pi * 2 / 2.0, kappa / (2.0 * cv)
    T = 1.0 + 0.2 * math.exp(-alpha * k * k * t) * np.sin(k * x[:, 1])
    e = errors.heat_sine_errors(_run(sc, reg, t, x=x, v=0 * x, T=T, m=np.ones(len(x))))
    assert e["alpha"] == pytest.approx(alpha, rel=1e-14) and e["k"] == pytest.approx(k, rel=1e-14)
    assert abs(e["amplitude_error"]) < 1e-12 and abs(e["decay_rate_error"]) < 1e-10
    assert metric_for(sc, None, registry=reg).name == "heat_sine"


def test_channel_flow_takes_the_declared_walls_and_viscosity(reg):
    F, nu, L, t = 2.0e-4, 1.0e-6, 1.0e-3, 0.5
    sc = {**BASE, "domain": {"dim": 2, "bounds": [[0, 6e-4], [0, L]]},
          "particles": [{"group": "fluid", "initial_condition": {"name": "tp_slab", "temp": 1.0}}],
          "boundaries": [{"name": "periodic", "axes": ["x"]}, {"name": "tp_walls", "axes": ["y"]}],
          "terms": [{"name": "tp_viscosity", "kin_nu": nu}, {"name": "body_force", "acceleration": [F, 0.0]}]}
    x = _lattice((6, 30), (0, 0), (6e-4, L))
    v = np.zeros_like(x)
    v[:, 0] = exact.poiseuille_series(x[:, 1], t, F, nu, L)
    e = errors.channel_flow_errors(_run(sc, reg, t, x=x, v=v, rho=np.full(len(x), 1000.0), m=np.ones(len(x))))
    assert e["nu"] == nu and e["reference_velocity"] == pytest.approx(F * L * L / (8 * nu), rel=1e-14)
    assert e["max_error"] < 1e-12
    v[:, 0] *= 1.01  # a 1 % wrong profile is measured as such
    e = errors.channel_flow_errors(_run(sc, reg, t, x=x, v=v, rho=np.full(len(x), 1000.0), m=np.ones(len(x))))
    assert 1e-3 < e["max_error"] < 1e-2


def test_heat_slabs_take_the_declared_uniform_temperatures(reg):
    kappa, cv, t = 0.01, 1.0, 0.2
    sc = {**BASE, "domain": {"dim": 2, "bounds": [[0, 1], [0, 0.2]]},
          "particles": [{"group": "a", "initial_condition": {"name": "tp_slab", "temp": 1.0}},
                        {"group": "b", "initial_condition": {"name": "tp_slab", "temp": 2.0}}],
          "equation_of_state": {"name": "ideal_gas", "gamma": 1.4, "c_v": cv},
          "terms": [{"name": "brookshaw_heat_conduction", "conductivity": kappa}]}
    x = _lattice((40, 8), (0, 0), (1, 0.2))
    alpha = kappa / (2.0 * cv)
    T = exact.heat_square_wave_periodic(x[:, 0], t, alpha, L=1.0, T_mean=1.5, amplitude=-0.5)
    e = errors.heat_slabs_errors(_run(sc, reg, t, x=x, v=0 * x, T=T, m=np.ones(len(x))))
    assert e["alpha"] == pytest.approx(alpha, rel=1e-14) and e["max_error"] < 1e-12
    sc["particles"][1]["initial_condition"]["temp"] = 2.5  # the declared temperatures are what is compared
    assert errors.heat_slabs_errors(_run(sc, reg, t, x=x, v=0 * x, T=T, m=np.ones(len(x))))["max_error"] > 0.1


def test_cohesion_length_is_the_declared_interaction_range(reg):
    sc = {**BASE, "domain": {"dim": 2, "bounds": [[0, 1], [0, 1]]},
          "particles": [{"group": "fluid", "initial_condition": {"name": "tp_slab", "temp": 1.0}}],
          "terms": [{"name": "tp_cohesion", "reach": 0.37}]}
    run = _run(sc, reg, 0.0, x=np.zeros((1, 2)))
    assert accessor._cohesion_length(run, 0.1) == 0.37
    sc["terms"] = []
    assert accessor._cohesion_length(run, 0.1) == 0.1


def test_long_range_cohesion_takes_any_eos_that_declares_it():
    """``vdw_cohesion`` asks the EOS for its long-range cohesive coefficient
    (:meth:`EquationOfState.long_range_cohesion`), not for the name 'van_der_waals'."""
    from sphframe.builtin.eos.van_der_waals import VanDerWaals
    from sphframe.builtin.terms.vdw_cohesion import VdWCohesion
    from sphframe.components.eos import EquationOfState

    vdw = VanDerWaals(VanDerWaals.Params(cohesion="long_range", a=2.5))

    class ForeignCohesive(EquationOfState):  # a plugin's EOS under another name, same cohesive part
        name: ClassVar[str] = "tp_cohesive"

        def long_range_cohesion(self):
            return 1.75

    class ForeignPlain(EquationOfState):  # ... and one that declares no cohesive part, named like vdW
        name: ClassVar[str] = "van_der_waals"

    def ctx(eos):
        return SimpleNamespace(eos=eos, kernel=None, dim=2)

    assert VdWCohesion(VdWCohesion.Params(smoothing_length=3.0), ctx(vdw))._a == 2.5
    assert VdWCohesion(VdWCohesion.Params(smoothing_length=3.0), ctx(ForeignCohesive.__new__(ForeignCohesive)))._a == 1.75
    with pytest.raises(ValueError, match="long-range cohesive part"):
        VdWCohesion(VdWCohesion.Params(smoothing_length=3.0), ctx(ForeignPlain.__new__(ForeignPlain)))
    with pytest.raises(ValueError, match="long-range cohesive part"):
        VdWCohesion(VdWCohesion.Params(smoothing_length=3.0), ctx(VanDerWaals(VanDerWaals.Params(cohesion="local"))))


def test_gravity_check_takes_any_initial_condition_that_assumes_gravity():
    """The hydrostatic-start check asks each initial condition for the gravity its state assumes
    (:meth:`InitialCondition.assumed_gravity`), not for the names hydrostatic_lattice / fill."""
    from sphframe.builtin.initial_conditions.hydrostatic import check_gravity
    from sphframe.errors import ScenarioError

    class ForeignColumn(InitialCondition):  # a plugin's hydrostatic start under another name
        name: ClassVar[str] = "tp_column"

        def assumed_gravity(self):
            return 2.0

    class Gravity:
        def body_acceleration(self):
            return np.array([0.0, -2.0])

    ic = ForeignColumn.__new__(ForeignColumn)
    check_gravity(SimpleNamespace(dim=2, terms=[Gravity()], initial_conditions=[ic]))  # consistent: passes
    with pytest.raises(ScenarioError, match="tp_column has gravity 2") as e:
        check_gravity(SimpleNamespace(dim=2, terms=[], initial_conditions=[ic]))
    assert e.value.path == "particles[0].initial_condition.gravity"
