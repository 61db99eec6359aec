"""The component contracts, checked over the registry itself.

The tests are parametrized over ``default_registry().components``, so every component a plugin
(sphframe's own built-ins included) registers is covered without editing this file.  A component
whose parameters have required fields needs example parameters: its class attribute
``example_params`` (what a plugin ships, see docs/plugins.md) or, for sphframe's own, an entry in
``EXAMPLES`` below.  One without either fails ``test_params_model`` (and every test that builds it)
with a message saying so; nothing is skipped.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from sphframe.registry import default_registry
from sphframe import Term
from sphframe.testing import (check_declared_fields, check_diagnostic, check_eos, check_integrator, check_kernel,
                              check_metadata, check_pair_momentum, check_params_model, default_kernel, evaluate_op,
                              example_params, make_context, pair_momentum_applies)

REG = default_registry()
COMPONENTS = REG.components


def _all():
    """Every registered component, of every distribution."""
    return [(kind, name, cls) for kind in sorted(COMPONENTS) for name, cls in sorted(COMPONENTS[kind].items())]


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
    },
    "equation_of_state": {"tait": {"c0": 10.0}},
    "integrator": {"runge_kutta": [{"method": m} for m in ("euler", "midpoint", "heun", "ssprk3", "rk4")]},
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
NOT_KERNELS = [c for c in ALL if c[0] != "kernel"]  # kernels: exactly one of h / support, given by the scenario
TERMS = [c for c in ALL if c[0] == "term"]
KERNELS = [c for c in ALL if c[0] == "kernel"]
EOS = [c for c in ALL if c[0] == "equation_of_state"]
INTEGRATORS = [c for c in ALL if c[0] == "integrator"]
DIAGNOSTICS = [c for c in ALL if c[0] == "diagnostic"]


def examples(kind, name, cls, dim=2) -> list[dict]:
    """The component's example parameters (its ``example_params``, else ``EXAMPLES``), else its
    defaults; a component with no valid defaults and no example fails the test that asks."""
    ex = example_params(cls, dim)
    if ex is not None:
        return ex
    ex = EXAMPLES.get(kind, {}).get(name)
    if ex is None:
        if why := _defaults_invalid(cls):
            pytest.fail(f"{kind} '{name}' ({cls.__module__}.{cls.__qualname__}, distribution '{cls.distribution}') "
                        f"{why} but ships no example: give the class `example_params = {{...}}` (or, for sphframe's "
                        f"own, add EXAMPLES['{kind}']['{name}'] in tests/properties/test_contracts.py) so that its "
                        f"contracts can be checked")
        return [{}]
    if callable(ex):
        ex = ex(dim)
    return list(ex) if isinstance(ex, list) else [ex]


def _pair_momentum_cases():
    """(kind, name, cls, dim, params) for every term example that writes dvdt through a pair part."""
    out = []
    for kind, name, cls in TERMS:
        for dim in (1, 2, 3):
            try:
                exs = examples(kind, name, cls, dim)
            except pytest.fail.Exception:
                exs = [None]  # reported by test_params_model; collected so that it fails here too
            for k, ex in enumerate(exs):
                if ex is None or pair_momentum_applies(cls, ex, dim):
                    out.append(pytest.param(kind, name, cls, dim, ex, id=f"{kind}:{name}-{dim}d-{k}"))
    return out


# -- every component -------------------------------------------------------------------------------
def test_check_metadata_refuses_what_the_registry_refuses():
    """The registry admits only classes that pass ``check_metadata`` (so running it on registered
    classes would prove nothing); here it must fail on a class missing each piece of metadata."""
    class NoDoc(Term):
        name = "no_doc"
        reference = "x"

    class NoReference(Term):
        """dv/dt += 0."""

        name = "no_reference"

    class BadName(Term):
        """dv/dt += 0."""

        name = "Bad-Name"
        reference = "x"

    for bad, why in ((NoDoc, "docstring"), (NoReference, "reference"), (BadName, "snake_case")):
        with pytest.raises(AssertionError, match=why):
            check_metadata(bad)


@pytest.mark.parametrize("kind, name, cls", ALL, ids=_ids(ALL))
def test_docstring_formula_intact(kind, name, cls):
    """The formula in the docstring survived Python's string escapes: LaTeX such as ``\\rho``,
    ``\\tfrac`` or ``\\frac`` in a non-raw docstring turns into a carriage return, tab or form feed."""
    bad = sorted({repr(ch) for ch in cls.__doc__ or "" if ord(ch) < 32 and ch != "\n"})
    assert not bad, (f"{kind} '{name}' ({cls.__module__}): docstring contains control characters {bad}; "
                     "write LaTeX backslashes as \\\\ or make the docstring raw (r\"\"\"...\"\"\")")


@pytest.mark.parametrize("kind, name, cls", NOT_KERNELS, ids=_ids(NOT_KERNELS))
def test_params_model(kind, name, cls):
    """The examples (or defaults) validate, unknown keys are refused, every field is described."""
    for ex in examples(kind, name, cls):
        check_params_model(cls, ex)


@pytest.mark.parametrize("kind, name, cls", KERNELS, ids=_ids(KERNELS))
def test_kernel_params_model(kind, name, cls):
    check_params_model(cls, {"h": 0.1})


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
@pytest.mark.parametrize("kind, name, cls, dim, params", _pair_momentum_cases())
def test_term_pair_momentum(kind, name, cls, dim, params):
    """Collected only for the examples that write dvdt through a pair part: each one is checked."""
    if params is None:
        examples(kind, name, cls, dim)  # fails, naming the missing example
    assert check_pair_momentum(cls, params, dims=(dim,)), f"{name}: the momentum check did not apply"


def test_pair_momentum_cases_cover_the_pair_forces():
    ids = {p.id.split("-")[0] for p in _pair_momentum_cases()}
    assert {"term:pressure_gradient", "term:morris_viscosity", "term:monaghan_artificial_viscosity"} <= ids
    assert "term:summation_density" not in ids and "term:continuity_density" not in ids


# -- integrators and diagnostics -----------------------------------------------------------------------
@pytest.mark.parametrize("kind, name, cls", INTEGRATORS, ids=_ids(INTEGRATORS))
def test_integrator_contract(kind, name, cls):
    for ex in examples(kind, name, cls):
        check_integrator(cls, ex)


@pytest.mark.parametrize("kind, name, cls", DIAGNOSTICS, ids=_ids(DIAGNOSTICS))
def test_diagnostic_contract(kind, name, cls):
    for ex in examples(kind, name, cls):
        check_diagnostic(cls, params=ex)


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


@pytest.mark.parametrize("name", ["Component", "Operation", "Compiled", "BuildContext", "Params", "Kernel",
                                  "EquationOfState", "Term", "Integrator", "Boundary", "InitialCondition",
                                  "Diagnostic", "FieldSpec"])
def test_every_base_class_has_a_docstring(name):
    import sphframe

    cls = getattr(sphframe, name)
    doc = cls.__dict__.get("__doc__") or ""  # its own, not a parent's
    assert not doc.startswith(f"{name}("), f"sphframe.{name} has only the signature dataclasses write"
    assert len(doc.split()) >= 8, f"sphframe.{name} has no docstring saying what its subclasses must give"
