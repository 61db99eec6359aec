"""The component contracts, checked over the registry itself.

The tests are parametrized over ``default_registry().components``, so every component a plugin
(sphframe's own built-ins included) registers is covered without editing this file.  A component
whose parameters have required fields must have example parameters in ``EXAMPLES`` below: a new
one without them fails ``test_example_params_exist`` with a message saying so.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from sphframe.registry import default_registry
from sphframe.testing import (check_declared_fields, check_eos, check_kernel, check_metadata,
                              check_pair_momentum, check_params_model, default_kernel, evaluate_op,
                              make_context)

REG = default_registry()
COMPONENTS = REG.components


def _all():
    """sphframe's own components always; another distribution's only when this file can build it
    (defaults or an example): a third-party plugin's contracts are its own tests' job."""
    out = []
    for kind in sorted(COMPONENTS):
        for name, cls in sorted(COMPONENTS[kind].items()):
            if cls.distribution == "sphframe" or name in EXAMPLES.get(kind, {}) or kind == "kernel" \
                    or _defaults_invalid(cls) is None:
                out.append((kind, name, cls))
    return out


def _ids(items):
    return [f"{kind}:{name}" for kind, name, _ in items]



#: Example parameters, by kind and name: a dict, a list of dicts (variants, all checked), or a
#: function of the dimension returning either (for parameters that depend on it).  Needed for every
#: component with required parameters; variants of optional ones exercise the other compiled paths.
EXAMPLES: dict[str, dict] = {
    "term": {
        "morris_viscosity": {"nu": 0.1},
        "body_force": lambda dim: {"acceleration": [1.0] + [0.0] * (dim - 1)},
        "pressure_gradient": [{}, {"work": True}],
        "monaghan_artificial_viscosity": [{}, {"heating": True}],
        "brookshaw_heat_conduction": {"conductivity": 5.0},
        "heat_conduction": {"conductivity": 5.0},
        "heat_flux": {"conductivity": 5.0},
        "navier_stokes_stress": [{"shear_viscosity": 1.0, "bulk_viscosity": 0.1},
                                 {"shear_viscosity": 1.0, "energy": False, "gradient": "m_over_rho_i"}],
        "stress_tensor": {"shear_viscosity": 1.0, "bulk_viscosity": 0.1},
        "stress_divergence": [{}, {"energy": False}],
        "velocity_gradient": [{}, {"form": "m_over_rho_i"}],
        "thermostat": {"temperature": 0.2},
        "vdw_cohesion": {"smoothing_length": 0.3},
        # dp inside the kernel support of every check (h = 0.05 .. 0.25)
        "artificial_stress_force": [{"dp": 0.05}, {"dp": 0.05, "work": False}],
        "artificial_stress": {"dp": 0.05},
        "particle_shifting": [{"dp": 0.05}, {"dp": 0.05, "correct": False}],
        "shifting_displacement": {"dp": 0.05},
        # plugins installed from plugins/ in this repository
        "delta_sph": {"c0": 10.0},
        "linear_drag": {"gamma": 0.5},  # plugins/template
    },
    "equation_of_state": {"tait": {"c0": 10.0}},
    "boundary": {"free": {"axes": [0]}, "periodic": {"axes": [0]}, "no_slip_wall": {"axes": [1]}},
    "initial_condition": {"from_netcdf": {"path": "state.nc"},
                          "lattice": {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "spacing": 0.1, "density": 1.0},
                          "hydrostatic_lattice": {"lower": [0.0, 0.0], "upper": [1.0, 1.0], "spacing": 0.1,
                                                  "density": 1.0, "gravity": 1.0},
                          # defaults fill the domain's box; the variant gives its own box, axis and modes
                          "sine_temperature": [{}, {"n_per_side": [8, 4], "lower": [0.0, 0.0], "upper": [2.0, 1.0],
                                                    "axis": 1, "modes": 2, "amplitude": -0.2}]},
}
#: equations of state whose ``sound_speed`` is a declared upper bound (a signal speed), not c_s
EOS_SPEED_IS_BOUND = {"van_der_waals"}


def _required(cls) -> list[str]:
    return [n for n, f in cls.Params.model_fields.items() if f.is_required()]


def _defaults_invalid(cls) -> str | None:
    """Why the parameters have no valid default (required fields, a model validator), or None."""
    if _required(cls):
        return f"has required parameters {_required(cls)}"
    try:
        cls.Params.model_validate({})
    except ValidationError as exc:
        return f"has no valid default parameters ({exc.errors()[0]['msg']})"
    return None


ALL = _all()
TERMS = [c for c in ALL if c[0] == "term"]
KERNELS = [c for c in ALL if c[0] == "kernel"]
EOS = [c for c in ALL if c[0] == "equation_of_state"]


def examples(kind, name, cls, dim=2) -> list[dict]:
    ex = EXAMPLES.get(kind, {}).get(name)
    if ex is None:
        if kind != "kernel" and (why := _defaults_invalid(cls)):
            pytest.fail(f"{kind} '{name}' ({cls.__module__}.{cls.__qualname__}) {why} but no example in "
                        f"tests/properties/test_contracts.py EXAMPLES; add one (EXAMPLES['{kind}']['{name}'] = "
                        "{...}) so that its contracts can be checked")
        return [{}]
    if callable(ex):
        ex = ex(dim)
    return list(ex) if isinstance(ex, list) else [ex]


# -- every component -------------------------------------------------------------------------------
@pytest.mark.parametrize("kind, name, cls", ALL, ids=_ids(ALL))
def test_metadata(kind, name, cls):
    check_metadata(cls)
    assert cls.name == name
    assert cls.kind == kind


@pytest.mark.parametrize("kind, name, cls", ALL, ids=_ids(ALL))
def test_docstring_formula_intact(kind, name, cls):
    """The formula in the docstring survived Python's string escapes: LaTeX such as ``\\rho``,
    ``\\tfrac`` or ``\\frac`` in a non-raw docstring turns into a carriage return, tab or form feed."""
    bad = sorted({repr(ch) for ch in cls.__doc__ or "" if ord(ch) < 32 and ch != "\n"})
    assert not bad, (f"{kind} '{name}' ({cls.__module__}): docstring contains control characters {bad}; "
                     "write LaTeX backslashes as \\\\ or make the docstring raw (r\"\"\"...\"\"\")")


@pytest.mark.parametrize("kind, name, cls", ALL, ids=_ids(ALL))
def test_example_params_exist(kind, name, cls):
    if kind == "kernel":  # kernels: exactly one of h / support, always given by the scenario
        return
    for ex in examples(kind, name, cls):
        cls.Params.model_validate(ex)


@pytest.mark.parametrize("kind, name, cls", ALL, ids=_ids(ALL))
def test_params_model(kind, name, cls):
    if kind == "kernel":  # exactly one of h / support is required
        check_params_model(cls, {"h": 0.1})
        return
    for ex in examples(kind, name, cls):
        check_params_model(cls, ex)


def test_registry_is_clean():
    assert not REG.problems, "plugin problems: " + "; ".join(str(p) for p in REG.problems)
    assert not any(REG.ambiguous.values())
    for kind in ("kernel", "equation_of_state", "term", "integrator"):
        assert COMPONENTS[kind], f"no {kind} registered"


# -- kernels -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind, name, cls", KERNELS, ids=_ids(KERNELS))
def test_kernel_contract(kind, name, cls):
    check_kernel(cls)


# -- equations of state --------------------------------------------------------------------------------
@pytest.mark.parametrize("kind, name, cls", EOS, ids=_ids(EOS))
def test_eos_contract(kind, name, cls):
    for ex in examples(kind, name, cls):
        check_eos(cls, ex, bound_ok=True if name in EOS_SPEED_IS_BOUND else None)


# -- terms ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("kind, name, cls", TERMS, ids=_ids(TERMS))
def test_term_pair_momentum(kind, name, cls, dim):
    for ex in examples(kind, name, cls, dim):
        check_pair_momentum(cls, ex, dims=(dim,))


@pytest.mark.parametrize("kind, name, cls", TERMS, ids=_ids(TERMS))
def test_term_declared_fields(kind, name, cls):
    for ex in examples(kind, name, cls, 2):
        check_declared_fields(cls, ex)


# -- properties on random clouds ---------------------------------------------------------------------
def _op(name, ctx, **params):
    T = REG.get("term", name)
    return T(T.Params.model_validate(params), ctx)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(8, 120), seed=st.integers(0, 2**32 - 1), dim=st.integers(1, 3),
       periodic_x=st.booleans(), h=st.floats(0.08, 0.2))
def test_momentum_conservation_and_positive_density(n, seed, dim, periodic_x, h):
    """pressure_gradient + morris_viscosity + monaghan_artificial_viscosity: sum_i m_i dv_i/dt = 0 to
    1e-10 of the sum of |m_i dv_i/dt|; summation density is positive."""
    rng = np.random.default_rng(seed)
    kernel = default_kernel(h=h)  # support 2h <= 0.4: a unit periodic box is >= 2 supports
    periodic = (periodic_x,) + (False,) * (dim - 1)
    ctx = make_context(kernel, dim, bounds=[(0.0, 1.0)] * dim, periodic=periodic, dp=0.1)
    f = {"x": rng.uniform(0.0, 1.0, (n, dim)), "m": rng.uniform(0.5, 1.5, n), "rho": np.full(n, np.nan),
         "p": rng.normal(0.0, 1.0, n), "c": rng.uniform(0.5, 1.5, n), "v": rng.normal(0.0, 1.0, (n, dim)),
         "dvdt": np.zeros((n, dim))}
    evaluate_op(_op("summation_density", ctx), f, ctx)
    assert np.all(np.isfinite(f["rho"])) and np.all(f["rho"] > 0)
    total = np.zeros(dim)
    scale = 0.0
    for name, params in [("pressure_gradient", {}), ("morris_viscosity", {"nu": 0.1}),
                         ("monaghan_artificial_viscosity", {})]:
        evaluate_op(_op(name, ctx, **params), f, ctx)
        ma = f["m"][:, None] * f["dvdt"]
        assert np.all(np.isfinite(ma))
        total += ma.sum(axis=0)
        scale += np.abs(ma).sum()
    assert np.all(np.abs(total) <= 1e-10 * scale + 1e-300), f"total momentum change {total}, scale {scale}"
