"""Time integrators on ODEs with known solutions, through a fake simulation object.

The integrators only use ``sim.fields``, ``sim.evolved`` (pairs (state, rate), positions ``x``
being advanced with ``v``), ``sim.evaluate()`` and ``sim.after_drift()``; the rates are expected to
be current (evaluated) when a step starts, as after a real simulation's initial evaluation.
"""
from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from sphframe.registry import default_registry

REG = default_registry()


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    """The array updates of the integrators are parallel numba loops; on these 3-particle problems a
    parallel launch is pure overhead, and on a busy machine (OpenMP threads waiting for cores) it
    grows to milliseconds per call.  One thread keeps this file fast; the code path is the same."""
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)
T_END = 1.0
STEPS = (10, 20, 40, 80, 160)  # dt = 1 / steps


def make(name, **params):
    cls = REG.get("integrator", name)
    return cls(cls.Params.model_validate(params))


#: (integrator name, params) for every scheme, and its id
SCHEMES = [("leapfrog", {}), ("predictor_corrector", {})] + [
    ("runge_kutta", {"method": m}) for m in ("euler", "midpoint", "heun", "ssprk3", "rk4")
]
schemes = pytest.mark.parametrize("name, params", SCHEMES,
                                  ids=[p.get("method", n) if p else n for n, p in SCHEMES])


class FakeSim:
    """x'' = -omega^2 x - gamma v for a few independent 2D particles, and optionally rho' = -k rho."""

    def __init__(self, x0, v0, omega=2.0, gamma=0.0, rho0=None, k=1.0):
        self.omega, self.gamma, self.k = omega, gamma, k
        n, dim = x0.shape
        self.fields = {"x": x0.astype(float).copy(), "v": v0.astype(float).copy(), "dvdt": np.zeros((n, dim))}
        self.evolved = [("v", "dvdt")]
        if rho0 is not None:
            self.fields["rho"] = np.asarray(rho0, float).copy()
            self.fields["drhodt"] = np.zeros(n)
            self.evolved.append(("rho", "drhodt"))
        self.n_evaluate = 0
        self.n_after_drift = 0
        self.evaluate()

    def evaluate(self):
        f = self.fields
        f["dvdt"][...] = -self.omega**2 * f["x"] - self.gamma * f["v"]
        if "rho" in f:
            f["drhodt"][...] = -self.k * f["rho"]
        self.n_evaluate += 1

    def after_drift(self):
        self.n_after_drift += 1

    def energy(self):
        f = self.fields
        return 0.5 * np.sum(f["v"] ** 2, axis=1) + 0.5 * self.omega**2 * np.sum(f["x"] ** 2, axis=1)


X0 = np.array([[1.0, 0.0], [0.3, -0.7], [-0.5, 0.2]])
V0 = np.array([[0.0, 1.0], [0.4, 0.1], [-0.2, 0.6]])
RHO0 = np.array([1.0, 2.0, 0.5])


def exact(t, omega, gamma, k=1.0):
    """Solution of x'' + gamma x' + omega^2 x = 0 (underdamped) from (X0, V0), and rho = rho0 exp(-k t)."""
    wd = math.sqrt(omega**2 - gamma**2 / 4)
    s = gamma / 2
    e = math.exp(-s * t)
    c, sn = math.cos(wd * t), math.sin(wd * t)
    # x = e (A cos + B sin), A = x0, B = (v0 + s x0) / wd
    A, Bc = X0, (V0 + s * X0) / wd
    x = e * (A * c + Bc * sn)
    v = e * (-s * (A * c + Bc * sn) + (-A * wd * sn + Bc * wd * c))
    return x, v, RHO0 * math.exp(-k * t)


def run(integ, sim, dt, n):
    integ.start(sim)
    for _ in range(n):
        integ.step(sim, dt)
    return sim


def error(sim, t, gamma, with_rho):
    x, v, rho = exact(t, sim.omega, gamma, sim.k)
    f = sim.fields
    e = max(np.max(np.abs(f["x"] - x)), np.max(np.abs(f["v"] - v)))
    if with_rho:
        e = max(e, np.max(np.abs(f["rho"] - rho)))
    return e


def observed_order(name, params, gamma=0.0, with_rho=False):
    dts, errs = [], []
    for n in STEPS:
        sim = FakeSim(X0, V0, omega=2.0, gamma=gamma, rho0=RHO0 if with_rho else None)
        run(make(name, **params), sim, T_END / n, n)
        dts.append(T_END / n)
        errs.append(error(sim, T_END, gamma, with_rho))
    slope = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    return slope, errs


@schemes
def test_order_harmonic_oscillator(name, params):
    integ = make(name, **params)
    slope, errs = observed_order(name, params)
    assert errs[-1] < errs[0]
    assert abs(slope - integ.order) <= 0.3, f"{name} {params}: observed order {slope:.2f}, declared {integ.order}"


#: A velocity-dependent force (damping, gamma = 0.5) and an extra evolved scalar rho' = -rho: rates
#: that depend on the evolved fields themselves, not on positions only.  Kick-drift-kick leapfrog
#: that evaluates those rates with the half-kicked state (v^{n+1/2}, rho^{n+1/2}) lags by dt/2, an
#: O(dt) error: an earlier version of sphframe's leapfrog did that and was observed here at order
#: 1.05 (damped) and 1.00 (damped + rho), i.e. first order.  The current leapfrog evaluates the rates
#: at the predicted values y^{n+1/2} + dt/2 f^n (its docstring) and is observed second order
#: (2.0), as declared; every scheme is therefore held to its declared order here too.


@schemes
@pytest.mark.parametrize("with_rho", [False, True], ids=["damped", "damped+rho"])
def test_order_damped_with_extra_field(name, params, with_rho):
    integ = make(name, **params)
    slope, errs = observed_order(name, params, gamma=0.5, with_rho=with_rho)
    assert abs(slope - integ.order) <= 0.3, f"{name} {params}: observed order {slope:.2f}, declared {integ.order}"


@schemes
def test_evaluations_per_step(name, params):
    integ = make(name, **params)
    sim = FakeSim(X0, V0)
    n0 = sim.n_evaluate
    run(integ, sim, 0.01, 7)
    assert sim.n_evaluate - n0 == 7 * integ.evaluations_per_step
    assert sim.n_after_drift == sim.n_evaluate - n0  # positions moved before every evaluation
    # rates are current at the end of a step (the next step relies on it)
    np.testing.assert_array_equal(sim.fields["dvdt"], -sim.omega**2 * sim.fields["x"])


def test_fixed_dt_param():
    cls = REG.get("integrator", "leapfrog")
    assert cls(cls.Params.model_validate({"dt": 0.01})).params.dt.fixed == 0.01


def test_leapfrog_energy_bounded_over_1000_periods():
    """Symplectic: the oscillator's energy error stays O(dt^2) and shows no secular drift."""
    omega = 1.0
    period = 2 * math.pi / omega
    x0 = np.array([[1.0]])
    v0 = np.array([[0.0]])
    results = {}
    for dt in (0.2, 0.1):
        sim = FakeSim(x0, v0, omega=omega)
        E0 = sim.energy()[0]
        integ = make("leapfrog")
        n = int(round(1000 * period / dt))
        per = int(round(period / dt))
        errs = np.empty(n)
        for k in range(n):
            integ.step(sim, dt)
            errs[k] = abs(sim.energy()[0] - E0) / E0
        first, last = errs[: 10 * per].max(), errs[-10 * per:].max()
        # the KDK shadow energy gives |dE|/E <= (omega dt)^2 / 4 (+ rounding)
        assert errs.max() <= 0.26 * (omega * dt) ** 2
        assert last <= 1.05 * first + 1e-12, f"energy error grows: {first:.3g} -> {last:.3g}"
        results[dt] = errs.max()
    assert results[0.2] / results[0.1] == pytest.approx(4.0, rel=0.1)  # O(dt^2)


def test_leapfrog_phase_error_second_order():
    """Leapfrog, position-only force: position after many periods has an O(dt^2) phase error."""
    errs = []
    for n in (50, 100, 200):
        sim = FakeSim(X0, V0, omega=2.0)
        run(make("leapfrog"), sim, 10.0 / n, n)
        errs.append(error(sim, 10.0, 0.0, False))
    assert errs[0] / errs[1] == pytest.approx(4.0, rel=0.15)
    assert errs[1] / errs[2] == pytest.approx(4.0, rel=0.15)


class Pendulum(FakeSim):
    """x'' = -sin(x), rho' = -|x|^2: nonlinear (there the 2-stage schemes differ from each other; on
    linear problems they coincide), every rate a function of the positions only."""

    def evaluate(self):
        f = self.fields
        f["dvdt"][...] = -np.sin(f["x"])
        if "rho" in f:
            f["drhodt"][...] = -np.sum(f["x"] ** 2, axis=1)
        self.n_evaluate += 1


@schemes
def test_order_nonlinear_self_convergence(name, params):
    """Observed order from successive differences |y(dt) - y(dt/2)| ~ dt^p (no exact solution needed).
    All rates depend on positions only, so leapfrog keeps its second order here (its update of rho
    is then the trapezoidal rule)."""
    integ = make(name, **params)
    sols = []
    for n in (10, 20, 40, 80, 160):
        sim = Pendulum(2 * X0, V0, rho0=RHO0)
        run(make(name, **params), sim, T_END / n, n)
        sols.append(np.concatenate([sim.fields["x"].ravel(), sim.fields["v"].ravel(), sim.fields["rho"]]))
    diffs = [np.max(np.abs(a - b)) for a, b in zip(sols[:-1], sols[1:])]
    slope = np.polyfit(np.log([T_END / n for n in (10, 20, 40, 80)]), np.log(diffs), 1)[0]
    assert abs(slope - integ.order) <= 0.3, f"{name} {params}: observed order {slope:.2f}, declared {integ.order}"
