"""A third-party body force and a third-party equation of state work with the built-ins through
their contracts, not their names.

Both are defined here and registered through a plugin object (``get_plugin_manager(extra_plugins=...)``,
as in tests/plugins/test_hooks.py), under names and parameter names the built-ins never look for:

* ``probe_gravity`` (parameter ``g``) declares :meth:`Term.body_acceleration`; no-slip walls take it
  into their pressure extrapolation and the time-step criteria take :math:`0.25\\sqrt{h/|g|}` from it;
* ``probe_gas`` (an ideal gas whose heat capacity is the parameter ``cap``) declares
  :meth:`EquationOfState.heat_capacity`, which heat conduction uses for its diffusivity
  :math:`\\kappa/(\\rho c_v)`, and derives ``U = cap T`` from the initial temperature through the
  default :meth:`EquationOfState.initial_state`.

One small scene (an 8 x 6 lattice between two walls) is built once for the module.
"""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
import pytest
import yaml
from pydantic import Field

from sphframe import Compiled, Params, Term, hookimpl
from sphframe.analysis import errors
from sphframe.builtin.eos import ideal_gas
from sphframe.builtin.terms import body_force
from sphframe.components.eos import EquationOfState
from sphframe.plugins import get_plugin_manager
from sphframe.registry import build_registry
from sphframe.scenario.build import build_from_file

G = (0.0, -40.0)
CAP = 2.5
KAPPA = 1e-6
T0 = 3.0


class ProbeGravityParams(Params):
    g: list[float] = Field(description="acceleration vector", json_schema_extra={"units": "length time-2"})


class ProbeGravity(Term):
    """Uniform gravity dv_i/dt += g (a third-party body force).

    Reference: Newton (1687), Principia, book III.
    """

    name: ClassVar[str] = "probe_gravity"
    category: ClassVar[str] = "other"  # not 'body_force': nothing may key on the category either
    reference: ClassVar[str] = "Newton (1687) Principia, book III"
    Params = ProbeGravityParams
    writes: ClassVar[tuple] = ("dvdt",)

    def compiled(self):
        return Compiled(particle=body_force._particle, constants=tuple(float(a) for a in self.params.g))

    def body_acceleration(self):
        return tuple(float(a) for a in self.params.g)


class ProbeGasParams(Params):
    gamma: float = Field(1.4, gt=1, description="adiabatic index")
    cap: float = Field(gt=0, description="heat capacity per unit mass",
                       json_schema_extra={"units": "length2 time-2 temperature-1"})


class ProbeGas(EquationOfState):
    """Ideal gas p = (gamma - 1) rho U, T = U / cap (a third-party EOS).

    Reference: Landau & Lifshitz, Fluid Mechanics (1987) sec. 80.
    """

    name: ClassVar[str] = "probe_gas"
    reference: ClassVar[str] = "Landau & Lifshitz, Fluid Mechanics (1987) sec. 80"
    caloric: ClassVar[bool] = True
    Params = ProbeGasParams
    reads: ClassVar[tuple] = ("rho", "U")
    writes: ClassVar[tuple] = ("p", "c", "T")
    pressure = staticmethod(ideal_gas.pressure)
    sound_speed = staticmethod(ideal_gas.sound_speed)
    temperature = staticmethod(ideal_gas.temperature)
    energy = staticmethod(ideal_gas.energy)

    def constants(self):
        return (float(self.params.gamma), float(self.params.cap))

    def compiled(self):
        return Compiled(particle=ideal_gas._particle, constants=self.constants())

    def heat_capacity(self):
        return float(self.params.cap)


class ThirdParty:
    @hookimpl
    def sphframe_register_terms(self):
        return [ProbeGravity]

    @hookimpl
    def sphframe_register_equations_of_state(self):
        return [ProbeGas]


SCENE = {
    "sphframe": 1, "name": "third_party",
    "domain": {"dim": 2, "bounds": [[0.0, 0.8], [0.0, 0.6]]},
    "boundaries": [{"name": "periodic", "axes": ["x"]}, {"name": "no_slip_wall", "axes": ["y"]}],
    "particles": [{"group": "fluid", "initial_condition": {
        "name": "lattice", "lower": [0.0, 0.0], "upper": [0.8, 0.6], "spacing": 0.1, "density": 1.0,
        "temperature": T0}}],
    "kernel": {"name": "quintic_spline", "h": 0.1},
    "equation_of_state": {"name": "probe_gas", "gamma": 1.0001, "cap": CAP},
    "terms": [{"name": "summation_density"}, {"name": "probe_gravity", "g": list(G)},
              {"name": "brookshaw_heat_conduction", "conductivity": KAPPA}],
    # force and cfl at their largest so that the body-force criterion is the binding one
    "integrator": {"name": "leapfrog", "dt": {"cfl": 2.0, "force": 2.0}},
    "run": {"end_time": 1.0},
    "output": {"fields": ["rho", "T", "U", "tag"]},
}


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    reg = build_registry(get_plugin_manager(autoload=False, extra_plugins=[("contracts-dist", ThirdParty())]))
    path = tmp_path_factory.mktemp("third_party") / "s.yaml"
    path.write_text(yaml.safe_dump(SCENE, sort_keys=False))
    s = build_from_file(str(path), registry=reg)
    s.initialise()
    return s


def _fluid(sim):
    name, off, n = sim.groups[0]
    assert name == "fluid"
    return slice(off, off + n)


def _wall(sim):
    return next(b for b in sim.boundaries if b.name == "no_slip_wall")


def test_third_party_eos_sets_the_initial_energy_from_temperature(sim):
    U = sim.fields["U"][_fluid(sim)]
    assert len(U) == 48
    np.testing.assert_allclose(U, CAP * T0, rtol=1e-15)
    np.testing.assert_allclose(sim.fields["T"][_fluid(sim)], T0, rtol=1e-12)  # T = U / cap back again


def test_heat_conduction_takes_the_declared_heat_capacity(sim):
    term = next(op for op in sim.ops if op.name == "brookshaw_heat_conduction")
    rho_min = float(sim.fields["rho"].min())
    assert term.max_diffusivity(sim.fields) == pytest.approx(KAPPA / (rho_min * CAP), rel=1e-14)


def test_walls_balance_the_third_party_body_force(sim):
    wall = _wall(sim)
    np.testing.assert_array_equal(wall._acceleration(sim), np.asarray(G))
    # and through the wall pressure: the extrapolation adds g . sum_f rho_f r_wf W_wf, so the
    # bottom wall's pressure is above the top wall's (g points down)
    p = sim.fields["p"][wall.offset:wall.offset + wall.count]
    y = sim.fields["x"][wall.offset:wall.offset + wall.count, 1]
    assert p[y < 0].mean() > p[y > 0.6].mean() * (1 + 1e-6)


def test_time_step_takes_the_third_party_body_force(sim):
    h = sim.kernel.h
    expected = 0.25 * math.sqrt(h / math.hypot(*G))
    assert sim.time_step() == pytest.approx(expected, rel=1e-14)
    # the limit comes from the contract: without the declaration it is gone
    term = next(t for t in sim.terms if t.name == "probe_gravity")
    assert term.max_time_step(sim.fields, sim.context) == pytest.approx(expected, rel=1e-14)
    assert Term.max_time_step(next(t for t in sim.terms if t.name == "summation_density"),
                              sim.fields, sim.context) is None


def test_analysis_takes_the_contracts(sim):
    sc = errors.scenario_of(sim)
    # the thermal diffusivity of the heat-conduction term, with the third-party EOS's heat capacity
    assert errors._thermal_diffusivity(sc, 2.0, sim.registry) == pytest.approx(KAPPA / (2.0 * CAP), rel=1e-14)
    # the channel-flow metric finds the third-party body force (here normal to the walls: no solution)
    with pytest.raises(ValueError, match="normal to the walls"):
        errors.channel_flow_errors(sim)


def test_geometry_api(sim):
    np.testing.assert_array_equal(sim.periodic_mask, [True, False])
    np.testing.assert_array_equal(sim.box, [0.8, 1.0])
    got = sim.minimum_image([[0.7, 0.5], [-0.5, -0.9], [0.3, 0.0]])
    np.testing.assert_allclose(got, [[0.7 - 0.8, 0.5], [-0.5 + 0.8, -0.9], [0.3, 0.0]], rtol=0, atol=1e-15)


def test_the_builder_gives_each_particle_its_group_index(sim):
    (fluid, f0, nf), (wall, w0, nw) = sim.groups
    assert (fluid, wall) == ("fluid", "wall") and nw > 0
    tag = sim.fields["tag"]
    assert tag.dtype == "int32"
    np.testing.assert_array_equal(tag, [0] * nf + [1] * nw)
