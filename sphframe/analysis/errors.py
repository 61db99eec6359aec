"""Error metrics of runs against the exact solutions in :mod:`sphframe.analysis.exact`.

Each metric takes either a built :class:`~sphframe.simulation.Simulation` (its current state) or
a run's dataset (``xarray.open_dataset(run.nc)``, a chosen frame, by default the last) and reads
the physical parameters (viscosity, conductivity, amplitude, ...) from the scenario the run was
built from, so that ``taylor_green_errors(sim)`` needs nothing else.

* :func:`taylor_green_errors` -- relative error of the max-|v| decay against
  :math:`e^{-8\\pi^2\\nu t/L^2}` and the L1 speed error normalised by the mean exact speed
  (PySPH's two Taylor-Green metrics), plus the L1 error of the velocity vector;
* :func:`heat_sine_errors` -- amplitude of the sinusoidal temperature mode (projection of T on
  :math:`\\sin kx`) against :math:`A e^{-\\alpha k^2 t}`;
* :func:`channel_flow_errors` -- start-up Poiseuille and/or Couette flow between no-slip walls
  against the series solutions (maximum and mean error over the fluid, as fractions of the peak
  velocity);
* :func:`heat_slabs_errors` -- two slabs brought into contact (periodic square wave);
* :func:`sod_errors` -- L1 errors of density, velocity and pressure of a shock tube against the
  exact Riemann solution;
* :func:`observed_order` -- least-squares convergence order from errors at several resolutions.
"""
from __future__ import annotations

import math

import numpy as np
import yaml

from . import exact

__all__ = ["scenario_of", "state_of", "taylor_green_errors", "heat_sine_errors", "sine_amplitude", "sod_errors",
           "channel_flow_errors", "heat_slabs_errors", "observed_order"]


# -- reading a run ------------------------------------------------------------------------------------
def _is_simulation(source) -> bool:
    return hasattr(source, "fields") and hasattr(source, "scenario")


def scenario_of(source) -> dict:
    """The resolved scenario mapping of a Simulation or of a run dataset (its ``scenario_yaml``)."""
    if _is_simulation(source):
        if source.resolved is not None:
            return source.resolved
        return source.scenario.model_dump(mode="json")
    text = source.attrs.get("scenario_yaml")
    if text is None:
        raise ValueError("the dataset has no 'scenario_yaml' attribute (not written by sphframe run)")
    return yaml.safe_load(text)


def state_of(source, frame: int = -1) -> dict:
    """``{"time": t, "x": ..., "v": ..., "T": ..., "group": ...}`` of a Simulation (now) or a dataset
    frame; ``group`` is each particle's group index (the scenario's particle groups first, then the
    groups of solid boundaries)."""
    if _is_simulation(source):
        out = {"time": float(source.time)}
        for f in ("x", "v", "T", "rho", "m"):
            if f in source.fields:
                out[f] = np.asarray(source.fields[f])
        groups = getattr(source, "groups", None)
        if groups:
            out["group"] = np.concatenate([np.full(m, k) for k, (_, _, m) in enumerate(groups)])
        return out
    ds = source
    fr = ds.isel(time=frame)
    out = {"time": float(fr["time"])}
    for f in ("x", "v", "T", "rho", "m"):
        if f in ds:
            out[f] = np.asarray(fr[f].values if "time" in ds[f].dims else ds[f].values, dtype=float)
    if "group" in ds:
        out["group"] = np.asarray(ds["group"].values)
    return out


def fluid_mask(source, sc=None, state=None):
    """True for the particles of the scenario's own groups, False for those of solid boundaries."""
    sc = scenario_of(source) if sc is None else sc
    st = state_of(source) if state is None else state
    n = len(st["x"])
    if "group" not in st:
        return np.ones(n, bool)
    return np.asarray(st["group"]) < len(sc.get("particles", []))




# -- the scenario's components, for their contracts (heat capacity, body acceleration, diffusivity) --------
def _registry(source):
    """The registry a Simulation was built with, else the installed components'."""
    from ..registry import default_registry

    reg = getattr(source, "registry", None) if _is_simulation(source) else None
    return reg if reg is not None else default_registry()


def _context(sc, reg, eos=None):
    """A bare build context of the scenario: dimension, bounds, the kernel (when installed), ``eos``."""
    from ..components.base import BuildContext

    dom = sc.get("domain") or {}
    kernel = None
    kspec = sc.get("kernel")
    if isinstance(kspec, dict):
        try:
            kcls = reg.get("kernel", kspec.get("name"))
            kernel = kcls(kcls.Params.model_validate({k: v for k, v in kspec.items() if k != "name"}))
        except Exception:  # noqa: BLE001 - a foreign kernel: the analyses that need it say so
            kernel = None
    return BuildContext(dim=int(dom.get("dim", 1)), bounds=dom.get("bounds"), eos=eos, kernel=kernel)


def _component(sc, kind, spec, reg, eos=None):
    """The component of the block ``spec`` (looked up in ``reg``), in a bare build context."""
    try:
        cls = reg.get(kind, spec.get("name"))
    except LookupError as exc:
        raise ValueError(f"the run's scenario uses a component that is not installed: {exc}") from None
    params = cls.Params.model_validate({k: v for k, v in spec.items() if k != "name"})
    return cls(params, _context(sc, reg, eos))


def _declaring(sc, kind, reg, method, base):
    """``(spec, instance)`` of the scenario's components of ``kind`` whose class overrides ``method``
    of the contract ``base`` (the components that declare that contract), in scenario order."""
    if kind == "initial_condition":
        specs = [(g or {}).get("initial_condition") or {} for g in sc.get("particles", []) or []]
    else:
        specs = sc.get({"term": "terms", "boundary": "boundaries"}[kind], []) or []
    out = []
    for spec in specs:
        cls = reg.components[kind].get(spec.get("name"))
        if cls is None or getattr(cls, method) is getattr(base, method):
            continue
        out.append((spec, _component(sc, kind, spec, reg)))
    return out


def _exact_solution(source, sc, metric):
    """The exact-solution parameters (:meth:`InitialCondition.exact_solution`) of the first initial
    condition that names ``metric`` (:attr:`InitialCondition.metric`)."""
    from ..components.initial_condition import InitialCondition

    reg = _registry(source)
    for _, ic in _declaring(sc, "initial_condition", reg, "exact_solution", InitialCondition):
        if getattr(ic, "metric", None) == metric:
            sol = ic.exact_solution()
            if sol is not None:
                return sol
    raise ValueError(f"no initial condition of the scenario declares the exact solution of '{metric}' "
                     f"(InitialCondition.metric = '{metric}' and exact_solution())")


def kinematic_viscosity(source, density, sc=None) -> float:
    """The sum of the kinematic viscosities the scenario's terms declare
    (:meth:`Term.kinematic_viscosity` at ``density``); ValueError if none does."""
    from ..components.term import Term

    sc = scenario_of(source) if sc is None else sc
    nus = [t.kinematic_viscosity(float(density)) for _, t in
           _declaring(sc, "term", _registry(source), "kinematic_viscosity", Term)]
    nus = [float(n) for n in nus if n is not None]
    if not nus:
        raise ValueError("no term of the scenario declares a kinematic viscosity (Term.kinematic_viscosity); give nu")
    return float(sum(nus))


def _eos(sc, reg):
    spec = sc.get("equation_of_state")
    return _component(sc, "equation_of_state", spec, reg) if spec else None


def _body_acceleration(sc, dim, reg):
    """Sum of the accelerations of the terms that declare one (:meth:`Term.body_acceleration`)."""
    from ..components.term import Term

    g = np.zeros(dim)
    for spec in sc.get("terms", []) or []:
        cls = reg.components["term"].get(spec.get("name"))
        if cls is None or cls.body_acceleration is Term.body_acceleration:
            continue
        acc = _component(sc, "term", spec, reg).body_acceleration()
        if acc is not None:
            g += np.asarray(acc, float)
    return g


def _thermal_diffusivity(sc, density, reg):
    """kappa/(rho c_v) of the first heat-conduction term (category ``conduction``) at ``density``,
    from its :meth:`max_diffusivity` (with the EOS's heat capacity); None without one."""
    eos = _eos(sc, reg)
    for spec in sc.get("terms", []) or []:
        cls = reg.components["term"].get(spec.get("name"))
        if cls is None or cls.category != "conduction":
            continue
        for part in _component(sc, "term", spec, reg, eos=eos).parts():
            d = part.max_diffusivity({"rho": np.array([float(density)])})
            if d is not None:
                return float(d)
    return None


# -- Taylor-Green -----------------------------------------------------------------------------------------
def taylor_green_errors(source, nu=None, U=None, L=None, frame: int = -1) -> dict:
    r"""Errors of a Taylor-Green vortex run at one time (default: now / the last frame).

    * ``decay_error`` :math:`= (\max_i|v_i| - U e^{bt})/(U e^{bt})`, :math:`b = -8\pi^2\nu/L^2`
      (signed; negative: decays too fast);
    * ``l1_error`` :math:`= \langle\,\big||v_i| - |v_e(x_i)|\big|\,\rangle / \langle|v_e(x_i)|\rangle`
      (the mean over particles; PySPH's ``l1``);
    * ``l1_vector_error`` :math:`= \langle|v_i - v_e(x_i)|\rangle / \langle|v_e(x_i)|\rangle`
      (sensitive to direction errors as well);
    * ``decay_error_sampled`` :math:`= \max_i|v_i| / \max_i|v_e(x_i)| - 1`: the same decay error
      against the exact field *at the particles*.  ``decay_error`` also contains the sampling bias
      of the particle positions, which miss the points of maximum speed: on the initial
      cell-centred lattice of n x n particles it is -2.4 % for n = 20 (the nearest points are
      half a spacing off in both coordinates: :math:`\sqrt{1 - \sin^2(2\pi/n)/2} - 1`) and
      -0.2 % for n = 50, second order in the spacing, present already at t = 0.

    ``nu`` defaults to the kinematic viscosity the scenario's terms declare
    (:meth:`~sphframe.components.term.Term.kinematic_viscosity` at the vortex's density), ``U`` and
    ``L`` to the exact solution of the initial condition that names the ``taylor_green`` metric
    (:meth:`~sphframe.components.initial_condition.InitialCondition.exact_solution`: ``U``,
    ``length``, ``density``).

    Reference: PySPH ``examples/taylor_green.py`` ``post_process`` (decay of max |v| and the L1
    error normalised by the mean exact speed); Ramachandran et al. (2021) ACM TOMS 47, 34.
    """
    sc = scenario_of(source)
    if U is None or L is None or nu is None:
        ic = _exact_solution(source, sc, "taylor_green")
        U = float(ic["U"]) if U is None else float(U)
        L = float(ic["length"]) if L is None else float(L)
        if nu is None:
            nu = kinematic_viscosity(source, float(ic.get("density", 1.0)), sc)
    st = state_of(source, frame)
    t, x, v = st["time"], st["x"], st["v"]
    ve, _ = exact.taylor_green(np.mod(x, L), t, nu, U=U, L=L)
    speed = np.sqrt(np.einsum("ij,ij->i", v, v))
    speed_e = np.sqrt(np.einsum("ij,ij->i", ve, ve))
    vmax_e = U * float(exact.taylor_green_decay(t, nu, L))
    mean_e = float(speed_e.mean())
    return {
        "time": t,
        "decay_error": float((speed.max() - vmax_e) / vmax_e),
        "l1_error": float(np.abs(speed - speed_e).mean() / mean_e),
        "l1_vector_error": float(np.sqrt(((v - ve) ** 2).sum(axis=1)).mean() / mean_e),
        "decay_error_sampled": float(speed.max() / speed_e.max() - 1.0),
        "max_speed": float(speed.max()),
        "exact_max_speed": vmax_e,
        "nu": float(nu),
    }


# -- heat conduction --------------------------------------------------------------------------------------
def sine_amplitude(x, T, k, phase_origin=0.0):
    r"""Amplitude of the :math:`\sin k(x - x_0)` mode of ``T`` sampled at ``x`` (1D positions):

    .. math:: A = \frac{\sum_i (T_i - \bar T)\sin k(x_i - x_0)}{\sum_i \sin^2 k(x_i - x_0)}

    (the least-squares projection; on a uniform lattice over whole wavelengths it is the Fourier
    coefficient :math:`\frac{2}{N}\sum_i T_i \sin kx_i`).

    Reference: discrete Fourier projection, e.g. Press et al. (2007) Numerical Recipes, sec. 12.1.
    """
    s = np.sin(k * (np.asarray(x, float) - phase_origin))
    T = np.asarray(T, float)
    return float(((T - T.mean()) * s).sum() / (s * s).sum())


def heat_sine_errors(source, alpha=None, frame: int = -1) -> dict:
    r"""Amplitude error of the sinusoidal temperature mode of a run from an initial condition that
    names the ``heat_sine`` metric (``sine_temperature``, or any condition declaring it), whose
    :meth:`~sphframe.components.initial_condition.InitialCondition.exact_solution` gives ``axis``,
    ``wavenumber`` k, ``amplitude`` A, ``origin`` and ``density``.

    ``amplitude`` is :func:`sine_amplitude` of T along that axis;
    ``exact_amplitude`` :math:`= A\,e^{-\alpha k^2 t}` (:func:`exact.heat_sine_decay`); ``amplitude_error`` is their relative difference (signed;
    negative: decays too fast) and ``decay_rate_error`` the relative error of the measured decay
    rate :math:`-\ln(A(t)/A)/t` against :math:`\alpha k^2`.

    ``alpha`` defaults to :math:`\kappa/(\rho_0 c_v)` at the initial condition's density: the
    thermal diffusivity of the scenario's first heat-conduction term (category ``conduction``, its
    ``max_diffusivity``), with the heat capacity its equation of state declares (``heat_capacity``).

    Reference: Carslaw & Jaeger (1959) Conduction of Heat in Solids, sec. 2.2; Cleary & Monaghan
    (1999) J. Comput. Phys. 148, 227 (SPH heat conduction tests).
    """
    sc = scenario_of(source)
    sol = _exact_solution(source, sc, "heat_sine")
    ax, k, A0 = int(sol["axis"]), float(sol["wavenumber"]), float(sol["amplitude"])
    if alpha is None:
        alpha = _thermal_diffusivity(sc, float(sol.get("density", 1.0)), _registry(source))
        if alpha is None:
            raise ValueError("no heat conduction term in the scenario; give alpha")
    st = state_of(source, frame)
    if "T" not in st:
        raise ValueError("the run has no temperature field T")
    t = st["time"]
    A = sine_amplitude(st["x"][:, ax], st["T"], k, phase_origin=float(sol["origin"]))
    Ae = A0 * float(exact.heat_sine_decay(t, alpha, k))
    rate_e = alpha * k * k
    rate = -math.log(A / A0) / t if t > 0 and A > 0 else float("nan")
    return {
        "time": t,
        "amplitude": A,
        "exact_amplitude": Ae,
        "amplitude_error": (A - Ae) / Ae,
        "decay_rate_error": (rate - rate_e) / rate_e if t > 0 else float("nan"),
        "alpha": float(alpha),
        "k": k,
    }


# -- channel flows ----------------------------------------------------------------------------------------
def _channel_walls(source, sc):
    """The no-slip plane walls (:meth:`Boundary.plane_walls`) of the first boundary that makes any."""
    from ..components.boundary import Boundary

    reg = _registry(source)
    ctx = _context(sc, reg)
    for _, b in _declaring(sc, "boundary", reg, "plane_walls", Boundary):
        walls = b.plane_walls(ctx)
        if walls:
            if any(w.get("condition", "no_slip") != "no_slip" for w in walls):
                raise ValueError("channel_flow_errors needs no-slip walls (the boundary's walls are "
                                 f"{sorted({w.get('condition') for w in walls})})")
            return walls
    raise ValueError("the scenario has no boundary with plane walls (Boundary.plane_walls), e.g. no_slip_wall")


def channel_flow_errors(source, nu=None, frame: int = -1) -> dict:
    r"""Errors of a start-up channel flow between two no-slip plane walls: those of the first
    boundary that declares its walls (:meth:`~sphframe.components.boundary.Boundary.plane_walls`,
    e.g. ``no_slip_wall``, or any boundary declaring them).

    The wall-normal axis is the walls' (single) axis, the channel :math:`lo \le y \le lo + L`
    between the two walls' positions.  The exact flow superposes (the problem is linear)

    * Poiseuille start-up driven by the scene's body force ``F`` along the flow axis (the sum of the
      terms' declared :meth:`~sphframe.components.term.Term.body_acceleration`)
      (:func:`exact.poiseuille_series`), and
    * Couette start-up of a wall moving at ``V`` in its plane (:func:`exact.couette_series`; the
      lower wall through :math:`y \to L - y`),

    fluid at rest at :math:`t = 0`.  Over the fluid particles (not the wall's):

    * ``max_error`` :math:`= \max_i |v_i - v_e(y_i, t)| / v_{ref}` (velocity component along the flow),
    * ``mean_error`` :math:`= \langle |v_i - v_e(y_i, t)| \rangle / v_{ref}`,
    * ``cross_flow`` :math:`= \max_i |v_{i,y}| / v_{ref}` (should stay 0),

    with :math:`v_{ref} = FL^2/(8\nu)` (the steady Poiseuille peak) when there is a body force, else
    the largest wall speed.  ``nu`` defaults to the kinematic viscosity the terms declare
    (:meth:`~sphframe.components.term.Term.kinematic_viscosity` at the median fluid density).

    Reference: Morris, Fox & Zhu (1997) J. Comput. Phys. 136, 214 (series solutions, sec. 4);
    jax-sph ``tests/test_pf2d.py`` (error as a fraction of the peak velocity).
    """
    sc = scenario_of(source)
    walls = _channel_walls(source, sc)
    axes = sorted({int(w["axis"]) for w in walls})
    if len(axes) != 1 or len(walls) != 2 or {w["side"] for w in walls} != {"-", "+"}:
        raise ValueError("channel_flow_errors needs two walls along exactly one axis")
    a = axes[0]
    dim = int(sc["domain"]["dim"])
    pos = {w["side"]: float(w["position"]) for w in walls}
    lo = pos["-"]
    L = float(pos["+"] - lo)
    g = _body_acceleration(sc, dim, _registry(source))
    if g[a] != 0.0:
        raise ValueError("the body force has a component normal to the walls; no channel-flow solution")
    vel = {w["side"]: np.asarray(w["velocity"], float) for w in walls if np.any(np.asarray(w["velocity"], float))}
    axes_driven = {int(k) for a in [g, *vel.values()] for k in np.flatnonzero(a)}
    if not axes_driven:
        raise ValueError("nothing drives the channel flow (no body force along the walls, no moving wall)")
    if len(axes_driven) > 1:
        raise ValueError(f"the body force and the wall velocities drive the flow along several axes "
                         f"{sorted(axes_driven)}; the series solutions are for one flow direction")
    flow = axes_driven.pop()
    st = state_of(source, frame)
    fluid = fluid_mask(source, sc, st)
    rho = float(np.median(st["rho"][fluid])) if "rho" in st else 1.0
    nu = kinematic_viscosity(source, rho, sc) if nu is None else float(nu)
    t = st["time"]
    y = st["x"][fluid, a] - lo
    ve = np.zeros_like(y)
    F = float(g[flow])
    if F:
        ve += exact.poiseuille_series(y, t, F, nu, L)
    if "+" in vel and vel["+"][flow]:
        ve += exact.couette_series(y, t, float(vel["+"][flow]), nu, L)
    if "-" in vel and vel["-"][flow]:
        ve += exact.couette_series(L - y, t, float(vel["-"][flow]), nu, L)
    vref = abs(F) * L * L / (8.0 * nu) if F else max(abs(float(v[flow])) for v in vel.values())
    v = st["v"][fluid]
    err = np.abs(v[:, flow] - ve)
    return {
        "time": t,
        "max_error": float(err.max() / vref),
        "mean_error": float(err.mean() / vref),
        "cross_flow": float(np.abs(v[:, a]).max() / vref),
        "reference_velocity": float(vref),
        "nu": nu,
    }


def heat_slabs_errors(source, alpha=None, axis=0, frame: int = -1) -> dict:
    r"""Errors of two slabs brought into contact in a periodic box (two particle groups, each with a
    uniform initial temperature its condition declares (:meth:`InitialCondition.uniform_state`, e.g.
    a ``lattice`` with ``temperature``), filling the two halves of the box along ``axis``).

    The exact solution is the diffusing periodic square wave (:func:`exact.heat_square_wave_periodic`,
    mean :math:`(T_L + T_R)/2`, amplitude :math:`(T_L - T_R)/2` on the first half); ``max_error`` and
    ``mean_error`` are :math:`\max_i` and mean of :math:`|T_i - T_e(x_i, t)|` over
    :math:`|T_R - T_L|`.  ``alpha`` defaults to :math:`\kappa/(\rho c_v)` as in :func:`heat_sine_errors`.

    Reference: Carslaw & Jaeger (1959) Conduction of Heat in Solids, secs. 2.4 and 3.3.
    """
    sc = scenario_of(source)
    reg = _registry(source)
    groups = sc.get("particles", [])
    states = [_component(sc, "initial_condition", (g or {}).get("initial_condition") or {}, reg).uniform_state()
              for g in groups]
    if len(states) != 2 or any(s.get("temperature") is None for s in states):
        raise ValueError("heat_slabs_errors needs two particle groups, each from an initial condition that declares "
                         "a uniform temperature (InitialCondition.uniform_state, e.g. lattice with 'temperature')")
    TL, TR = float(states[0]["temperature"]), float(states[1]["temperature"])
    lo, hi = sc["domain"]["bounds"][axis]
    L = float(hi - lo)
    if alpha is None:
        alpha = _thermal_diffusivity(sc, float(states[0].get("density", 1.0)), reg)
        if alpha is None:
            raise ValueError("no heat conduction term in the scenario; give alpha")
    st = state_of(source, frame)
    if "T" not in st:
        raise ValueError("the run has no temperature field T")
    x = st["x"][:, axis] - lo
    Te = exact.heat_square_wave_periodic(x, st["time"], alpha, L=L, T_mean=0.5 * (TL + TR), amplitude=0.5 * (TL - TR))
    err = np.abs(st["T"] - Te) / abs(TR - TL)
    return {"time": st["time"], "max_error": float(err.max()), "mean_error": float(err.mean()), "alpha": float(alpha)}


# -- shock tube -------------------------------------------------------------------------------------------
def sod_errors(source, left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=None, x0=0.5, window=(0.0, 1.0),
               frame: int = -1) -> dict:
    r"""L1 errors of a 1D shock-tube run against the exact Riemann solution (:func:`exact.sod_exact`).

    .. math:: L_1(q) = \frac{1}{b - a}\sum_{a \le x_i \le b} |q_i - q_e(x_i, t)|\,\frac{m_i}{\rho_i}

    for :math:`q = \rho, u, p` over the window :math:`[a, b]` (the particle volumes :math:`m_i/\rho_i`
    approximate :math:`\int |q - q_e|\,dx`).  ``gamma`` defaults to the scenario's ``ideal_gas``
    index (else 1.4).  Sod's data and :math:`x_0 = 0.5` are the defaults.

    Reference: Sod (1978) J. Comput. Phys. 27, 1; Toro (2009) Riemann Solvers and Numerical Methods
    for Fluid Dynamics, ch. 4 (exact solution); Monaghan (1997) J. Comput. Phys. 136, 298 (SPH tests).
    """
    sc = scenario_of(source)
    if gamma is None:
        gamma = float((sc.get("equation_of_state") or {}).get("gamma", 1.4))
    st = state_of(source, frame)
    if "rho" not in st or "v" not in st:
        raise ValueError("the run has no density or velocity")
    t = st["time"]
    x = st["x"][:, 0]
    rho, u, m = st["rho"], st["v"][:, 0], st["m"]
    p = None
    if _is_simulation(source):
        p = source.fields.get("p")
    elif "p" in source:
        p = np.asarray(source["p"].isel(time=frame).values, float)
    re, ue, pe = exact.sod_exact(x, t, left=left, right=right, gamma=gamma, x0=x0)
    a, b = window
    sel = (x >= a) & (x <= b)
    w = (m / rho)[sel] / (b - a)
    out = {"time": t, "l1_density": float(np.sum(np.abs(rho - re)[sel] * w)),
           "l1_velocity": float(np.sum(np.abs(u - ue)[sel] * w)), "gamma": gamma}
    out["l1_pressure"] = float(np.sum(np.abs(np.asarray(p) - pe)[sel] * w)) if p is not None else float("nan")
    return out


# -- convergence ------------------------------------------------------------------------------------------
def observed_order(resolution, error) -> float:
    r"""Observed order of convergence :math:`p` in :math:`|e| \propto N^{-p}`: minus the
    least-squares slope of :math:`\ln|e|` against :math:`\ln N` (``resolution`` N: particles per
    side, or 1/spacing).

    Reference: Roache (1998) Verification and Validation in Computational Science and
    Engineering, ch. 5 (observed order of accuracy).
    """
    n = np.log(np.asarray(resolution, float))
    e = np.log(np.abs(np.asarray(error, float)))
    if len(n) < 2:
        raise ValueError("the observed order needs at least two resolutions")
    slope = np.polyfit(n, e, 1)[0]
    return float(-slope)
