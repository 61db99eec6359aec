"""``sphframe`` commands: run, validate, plugins, components, schema, analyze, plot, study, ...

A user's mistake (a bad scenario, a missing file, an unknown name) prints one paragraph and exits
with code 2, never a traceback.  A run that becomes unstable exits with code 3 after writing the
last good frame.
"""
from __future__ import annotations

import json
import os
import sys
import time
from typing import List, Optional

import numpy as np
import typer

from ..errors import ScenarioError, SimulationError, SphframeError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="sphframe: plugin-composed SPH. Scenarios in YAML, results in netCDF.")


def _version_callback(value: bool):
    if value:
        from .. import __version__

        typer.echo(f"sphframe {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                       help="print the version and exit")):
    """sphframe: plugin-composed SPH. Scenarios in YAML, results in netCDF."""


def _fail(exc: BaseException, code: int = 2):
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code)


@app.command()
def run(
    scenario: str = typer.Argument(..., help="scenario YAML file"),
    output: Optional[str] = typer.Option(None, "-o", "--output", help="netCDF file to write (default: output.path)"),
    set_: List[str] = typer.Option([], "--set", help="override a scenario value: KEY=VALUE with a dotted KEY"),
    max_steps: Optional[int] = typer.Option(None, "--max-steps", min=0, help="stop after this many steps"),
    threads: Optional[int] = typer.Option(None, "--threads", help="numba threads (default: run.threads or all cores)"),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="no progress bar"),
    restart: Optional[str] = typer.Option(None, "--restart", help="continue from the last complete frame of this "
                                          "run file (appends to it unless -o names another file)"),
    overwrite: bool = typer.Option(False, "--overwrite", help="replace an existing output file (never an input)"),
    allow_changes: bool = typer.Option(False, "--allow-changes", help="with --restart: continue even though the "
                                       "scenario's physics differs from the file's (recorded in its history)"),
):
    """Run a scenario and write its frames to a netCDF file."""
    from . import early

    if not quiet and not early.announced:  # the entry point did not write the first line
        early.say(early.line(scenario))
    early.announced = False
    from ..output.writer import OutputError
    from ..runner import run_scenario
    from .progress import RunReporter

    progress = None
    try:
        progress = None if quiet else RunReporter()
        res = run_scenario(scenario, output=output, overrides=set_, max_steps=max_steps, threads=threads,
                           progress=progress, restart=restart, overwrite=overwrite, allow_changes=allow_changes)
        if progress:
            progress.done()
    except SimulationError as exc:
        if progress:
            progress.done()
        typer.echo(f"\nerror: the run failed at {exc}\nThe last good frame was written; the file stays valid.", err=True)
        raise typer.Exit(3)
    except OutputError as exc:
        if progress:
            progress.done()
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(3)
    except SphframeError as exc:
        if progress:
            progress.done()
        _fail(exc, getattr(exc, "exit_code", 2))
    except BaseException:
        if progress:
            progress.done()
        raise
    typer.echo(res.summary())


@app.command()
def validate(
    scenario: str = typer.Argument(..., help="scenario YAML file"),
    set_: List[str] = typer.Option([], "--set", help="override a scenario value: KEY=VALUE"),
    compile_: bool = typer.Option(False, "--compile", help="also build the simulation and compile its fused loops "
                                  "(catches a plugin's compiled functions that do not compile)"),
):
    """Check a scenario (schema, component names and parameters, fields) without running it."""
    from ..scenario.validate import check_scenario

    try:
        report = check_scenario(scenario, set_)
        if compile_:
            from ..scenario.build import build_from_file

            t0 = time.perf_counter()
            sim = build_from_file(scenario, set_)
            if sim.scenario.probes is not None:  # the probes against the built scene (groups, coordinates)
                from ..probes.recorder import ProbeRecorder

                ProbeRecorder(sim)
            report += (f"\ncompiled {len(sim.loops)} fused loop(s) ({', '.join(sim.compiled_terms)}) in "
                       f"{time.perf_counter() - t0:.1f} s")
            dt0 = _initial_step(sim)
    except SphframeError as exc:
        _fail(exc)
    typer.echo(report)
    for w in _absurd_run_warnings(scenario, set_, dt0 if compile_ else None):
        typer.echo(f"warning: {w}", err=True)


def _initial_step(sim):
    """The first time step of a built simulation (its rates evaluated once), or None if it has none."""
    try:
        sim.initialise()
        dt = float(sim.time_step())
    except Exception:  # noqa: BLE001 - a scene that cannot take a first step is the run's to report
        return None
    return dt if dt > 0 and np.isfinite(dt) else None


def _absurd_run_warnings(scenario, sets, dt0=None) -> list:
    """Warnings for a run that would take an absurd number of steps or write an absurd amount of data.

    The step count is ``run.end_time`` over the fixed step, or (``validate --compile``, which builds the
    scene) over the adaptive step at the start, ``dt0``; plain ``validate`` cannot estimate an adaptive one."""
    from .. import limits
    from ..scenario.load import load_scenario

    try:
        sc, data = load_scenario(scenario, sets)
    except Exception:  # noqa: BLE001 - validate has already reported what it found
        return []
    n = None
    try:
        from ..scenario.build import build_from_file

        n = getattr(build_from_file(scenario, sets, compile=False), "n_particles", None)
    except Exception:  # noqa: BLE001
        n = None
    out = []
    run, o = sc.run, sc.output
    integ = data.get("integrator") if isinstance(data, dict) else None
    ts = integ.get("dt") if isinstance(integ, dict) else None
    fixed = ts.get("fixed") if isinstance(ts, dict) else None
    steps = None
    try:
        fixed = float(fixed) if fixed is not None else None  # YAML reads 1e-16 (no dot) as a string
    except (TypeError, ValueError):
        fixed = None
    how = "run.end_time / integrator.dt.fixed"
    if fixed is not None and fixed > 0:
        steps = run.end_time / fixed
    elif dt0:
        steps, how = run.end_time / dt0, "run.end_time / the adaptive step at the start"
    if run.max_steps is not None:
        steps = min(steps, run.max_steps) if steps is not None else run.max_steps
    if steps is not None and steps > limits.WARN_STEPS:
        out.append(f"the run would take about {steps:.3g} steps ({how}), more than "
                   f"{limits.WARN_STEPS:.0e}; check run.end_time and the time step")
    frames = None
    if o.every is not None:
        frames = run.end_time / o.every
    elif o.every_steps is not None and steps is not None:
        frames = steps / o.every_steps
    if frames is not None and n:
        nbytes = frames * n * 8 * 4 * max(1, sc.domain.dim)
        if nbytes > limits.WARN_OUTPUT_BYTES:
            out.append(f"the output would hold about {frames:.3g} frames of {n} particles, roughly {nbytes / 1e9:.3g} "
                       f"GB; check output.every / output.every_steps")
    return out


cache_app = typer.Typer(no_args_is_help=True, help="The cache of generated and compiled loops.")
app.add_typer(cache_app, name="cache")


@cache_app.command("info")
def cache_info():
    """Where the cache is, how many generated modules and compiled files it holds, and their size."""
    from ..compile import cache

    typer.echo(cache.info())


@cache_app.command("clear")
def cache_clear():
    """Remove the generated modules and numba's compiled files of them (they are made again on use)."""
    from ..compile import cache

    typer.echo(cache.clear())


@app.command()
def plugins():
    """List the plugin distributions, their versions and the components they provide."""
    from ..registry import default_registry

    reg = default_registry()
    pm = reg.plugin_manager
    by_dist: dict = {}
    for kind, name, cls in reg.all():
        by_dist.setdefault(cls.distribution, []).append(f"{kind}:{name}")
    infos = {}
    for info in pm.sphframe_state.plugins.values():
        infos.setdefault(info.distribution, info.version)
    for dist in sorted(set(by_dist) | set(infos)):
        typer.echo(f"{dist} {infos.get(dist, '?')}")
        for c in by_dist.get(dist, []):
            typer.echo(f"    {c}")
    for p in reg.problems:
        typer.echo(f"problem: {p}")


@app.command()
def components(kind: Optional[str] = typer.Argument(None, help="kernel, equation_of_state, term, integrator, "
                                                                   "boundary, initial_condition, diagnostic")):
    """List the installed components with their parameters, defaults, units and references."""
    from ..registry import KINDS, default_registry

    reg = default_registry()
    if kind is not None and kind not in KINDS:
        _fail(ScenarioError(f"unknown component kind '{kind}'; kinds: {', '.join(KINDS)}"))
    for k in KINDS if kind is None else (kind,):
        typer.echo(f"== {k} ==")
        rows = list((n, c) for kk, n, c in reg.all() if kk == k)
        if k == "term":
            rows.sort(key=lambda nc: (nc[1].category, nc[0]))
        last_cat = None
        for name, cls in rows:
            if k == "term" and cls.category != last_cat:
                last_cat = cls.category
                typer.echo(f"  [{last_cat}]")
            typer.echo(f"  {name}  ({cls.distribution})  {cls.summary()}")
            typer.echo(f"      reference: {cls.reference}")
            for pname, finfo in cls.Params.model_fields.items():
                default = "required" if finfo.is_required() else f"default {finfo.get_default(call_default_factory=True)!r}"
                units = (finfo.json_schema_extra or {}).get("units", "") if isinstance(finfo.json_schema_extra, dict) else ""
                typer.echo(f"      {pname}: {default}{' [' + units + ']' if units else ''} - {finfo.description or ''}")


@app.command()
def schema():
    """Print the JSON Schema of scenario files for the installed components."""
    from ..scenario.jsonschema import scenario_json_schema

    typer.echo(json.dumps(scenario_json_schema(), indent=2))


@app.command()
def analyze(
    run_file: str = typer.Argument(..., help="netCDF file written by sphframe run"),
    output: Optional[str] = typer.Option(None, "-o", "--output", help="also write the time series to this netCDF file"),
    every: int = typer.Option(1, "--every", min=1, help="analyse every n-th frame"),
):
    """Diagnostics of a run: energies (potential energy where a term declares a body acceleration),
    momenta, temperature, the probe and gauge series, and for a drop (a free body of fluid) its
    radius, central density and clustering."""
    ds = _open_run(run_file)
    from ..registry import default_registry

    sub = ds.isel(time=slice(None, None, every))
    try:
        ts = sub.sph.time_series()  # the registered diagnostics (built-in and plugins') and the drop geometry
    except (ZeroDivisionError, ValueError, FloatingPointError, IndexError) as exc:
        _fail(ScenarioError(f"cannot analyse '{run_file}' ({type(exc).__name__}: {exc}); is it a complete run?"))
    drop = ["angular_momentum", "radius_equivalent", "radius_profile", "central_density", "central_pressure",
            "clustering_index", "n_clusters"]
    cols = ["kinetic_energy", "total_energy", "potential_energy", "mechanical_energy", *drop, "mean_temperature"]
    if not ds.sph.is_drop():  # drop metrics only for drops
        cols = [c for c in cols if c not in drop]
    short = {"kinetic_energy": "E_kin", "total_energy": "E_tot", "angular_momentum": "L", "radius_equivalent": "R_eq",
             "radius_profile": "R_prof", "central_density": "rho_c", "central_pressure": "p_c",
             "mean_temperature": "T_mean", "clustering_index": "cluster", "n_clusters": "n_clust",
             "potential_energy": "E_pot", "mechanical_energy": "E_mech"}
    for name, cls in sorted(default_registry().components["diagnostic"].items()):
        if cls.distribution != "sphframe" and name in ts and ts[name].dims == ("time",) and name not in cols:
            cols.append(name)  # a plugin's time-series diagnostic gets a column
            short[name] = name[:11]
    cols = [c for c in cols if c in ts and np.isfinite(ts[c].values).any()]
    from ..analysis.rotation import analyze_columns  # two-group runs: rotation measured as rotation

    rot_cols, rot_note = analyze_columns(sub, ds) if ds.sph.is_drop() else ({}, None)
    for name, (label, values) in rot_cols.items():
        ts[name] = ("time", values)
        cols.append(name)
        short[name] = label
    typer.echo(f"{'time':>10} " + " ".join(f"{short[c]:>11}" for c in cols))
    for k in range(ts.sizes["time"]):
        typer.echo(f"{float(ts['time'][k]):10.4g} " + " ".join(f"{float(ts[c][k]):11.5g}" for c in cols))
    if "total_energy" in cols:
        e = ts["total_energy"].values
        if e.size and e[0] != 0:
            typer.echo(f"relative total-energy drift: {(e[-1] - e[0]) / abs(e[0]):.3e}")
    if rot_note:
        typer.echo(rot_note)
    probes = _echo_probe_series(ds)
    if output:
        if probes.data_vars:
            ts = ts.merge(probes)
        ts.to_netcdf(output)
        typer.echo(f"time series written to {output}")


def _echo_probe_series(ds, rows: int = 20):
    """Print the run's probe and gauge series (at most ``rows`` samples, evenly spread); return them."""
    probes = ds.sph.probes()
    if not probes.data_vars or probes.sizes.get("probe_time", 0) == 0:
        return probes
    t = probes["probe_time"].values
    names = [n for n in probes.data_vars if n != "probe_step"]
    cols, heads = [], []
    for n in names:
        da = probes[n]
        if da.ndim == 1:
            cols.append(da.values)
            heads.append(n)
        else:
            for a in range(da.shape[1]):
                cols.append(da.values[:, a])
                heads.append(f"{n}[{'xyz'[a]}]")
    typer.echo(f"probe series: {len(t)} samples, t = {t[0]:.4g} .. {t[-1]:.4g}")
    wide = [max(11, len(h)) for h in heads]
    typer.echo(f"{'time':>10} " + " ".join(f"{h:>{w}}" for h, w in zip(heads, wide)))
    for k in np.unique(np.linspace(0, len(t) - 1, min(rows, len(t))).round().astype(int)):
        typer.echo(f"{t[k]:10.4g} " + " ".join(f"{c[k]:{w}.5g}" for c, w in zip(cols, wide)))
    return probes


@app.command()
def plot(
    run_file: str = typer.Argument(..., help="netCDF file written by sphframe run"),
    times: Optional[str] = typer.Option(None, "--times", help="comma-separated times (nearest frames); default: last"),
    sequence: Optional[int] = typer.Option(None, "--sequence", help="N panels evenly spaced in time (like the seed's Fig. 2)"),
    field: str = typer.Option("rho", "--color", help="field that colours the particles"),
    output: str = typer.Option("particles.png", "-o", "--output", help="PNG file"),
    rotation: bool = typer.Option(False, "--rotation", help="instead: angle turned against time (principal axis, "
                                  "material line between the first two groups, integral of L/I)"),
    view: Optional[str] = typer.Option(None, "--view", help="plane to draw, e.g. xz (default: xy; in 3D a side view "
                                       "against gravity when the scene has one)"),
    depth: Optional[str] = typer.Option(None, "--depth", help="3D: keep LO:HI along the third axis, or 'all' to "
                                        "project everything (default: a slice 3 spacings thick through the middle)"),
    probes: bool = typer.Option(False, "--probes", help="instead: the probe and gauge series against time, with "
                                "the experimental reference the scenario names"),
):
    """Particle positions at chosen times, coloured by a field (PNG); or the probe series (--probes)."""
    ds = _open_run(run_file)
    if probes:
        from ..analysis.plot import probe_figure

        try:
            typer.echo(f"wrote {probe_figure(ds, output, title=ds.attrs.get('title'))}")
        except ValueError as exc:
            _fail(ScenarioError(f"--probes: {exc}", path="--probes"))
        return
    from ..analysis.plot import depth_range, parse_view

    for opt, check in (("--view", lambda: view is None or parse_view(view, int(ds.sizes["spatial"]))),
                       ("--depth", lambda: depth in (None, "all") or depth_range(ds, 0, depth))):
        try:
            check()
        except ValueError as exc:
            _fail(ScenarioError(str(exc), path=opt))
    if rotation:
        from ..analysis.rotation import plot_rotation, rotation_series

        try:
            series = rotation_series(ds)
        except ValueError as exc:
            _fail(ScenarioError(f"--rotation: {exc}", path="--rotation"))
        typer.echo(f"wrote {plot_rotation(series, output, title=ds.attrs.get('title'))}")
        return
    from ..analysis.plot import particles

    t = ds["time"].values
    if sequence is not None:
        from ..limits import check_panels

        try:
            check_panels(sequence)
        except ScenarioError as exc:
            _fail(exc)
        sel = list(np.linspace(t[0], t[-1], sequence))
    elif times:
        try:
            sel = [float(s) for s in times.split(",")]
        except ValueError:
            _fail(ScenarioError(f"--times must be comma-separated numbers, got '{times}'"))
        from ..limits import MAX_PANELS

        if len(sel) > MAX_PANELS:
            _fail(ScenarioError(f"--times gives {len(sel)} panels; at most {MAX_PANELS} are allowed", path="--times"))
    else:
        sel = [t[-1]]
    from ..analysis.plot import color_fields

    if field not in color_fields(ds):
        _fail(ScenarioError(f"cannot colour the particles of {run_file} by '{field}'"
                            f"{' (no value per particle)' if field in ds else ' (not in the file)'}; fields: "
                            f"{', '.join(color_fields(ds))} (vectors by magnitude, tensors by Frobenius norm)",
                            path="--color"))
    try:
        path = particles(ds, sel, field=field, path=output, title=ds.attrs.get("title"), view=view, depth=depth)
    except SphframeError as exc:
        _fail(exc)
    typer.echo(f"wrote {path}")


@app.command()
def export(
    run_file: str = typer.Argument(..., help="netCDF file written by sphframe run"),
    fmt: str = typer.Option("vtu", "--format", help="vtu (a .pvd collection of .vtu frames) or xdmf (.xdmf + .h5)"),
    out_dir: Optional[str] = typer.Option(None, "-o", "--output", help="folder to write into (default: <run>_vtk "
                                          "beside the run file)"),
    every: int = typer.Option(1, "--every", min=1, help="export every n-th frame"),
):
    """Export a run for ParaView: every per-particle field by name, the group as an integer field."""
    from ..output.vtk import export as export_run

    ds = _open_run(run_file)
    stem = os.path.splitext(os.path.basename(run_file))[0]
    out_dir = out_dir or os.path.join(os.path.dirname(os.path.abspath(run_file)), f"{stem}_vtk")
    try:
        paths = export_run(ds, out_dir, fmt=fmt, stem=stem, every=every)
    except SphframeError as exc:
        _fail(exc)
    typer.echo(f"wrote {paths[0]} ({len(paths) - 1} data file{'s' if len(paths) != 2 else ''})")


_SIGMA_METHODS = ("laplace", "slab", "oscillation")


@app.command("surface-tension")
def surface_tension(
    runs: List[str] = typer.Argument(..., help="runs: three or more drops of different sizes (laplace), slab runs "
                                     "(slab), or oscillating drops (oscillation)"),
    since: float = typer.Option(None, "--since", help="average (or fit) frames from this time on (default: the second "
                                "half; oscillation: all)"),
    until: float = typer.Option(None, "--until", help="slab: use frames up to this time (default: the last)"),
    method: str = typer.Option("laplace", "--method", help="laplace: slope of the pressure jump against 1/R over "
                               "drops; slab: (1/2) int (p_N - p_T) dy from the pair forces; oscillation: the n = 2 "
                               "period of each drop (and omega^2 against R)"),
    pressure: str = typer.Option("eos", "--pressure", help="laplace: the drop's interior pressure from the equation "
                                 "of state ('eos', mean p + p_coh deeper than 2H) or from the pair forces across the "
                                 "central planes ('mechanical')"),
    every: int = typer.Option(1, "--every", min=1, help="slab, mechanical pressure: use every n-th frame"),
    scenario: Optional[str] = typer.Option(None, "--scenario", help="slab, mechanical pressure: rebuild the scene from "
                                           "this YAML (default: the scenario stored in each run)"),
):
    """Surface tension: Laplace law over drops, pressure-tensor anisotropy of a slab, or a drop's n = 2 period."""
    import sphframe.analysis.accessor  # noqa: F401
    from ..analysis.drops import laplace_surface_tension

    if method not in _SIGMA_METHODS:
        _fail(ScenarioError(f"'{method}' is not a surface-tension method; choose one of "
                            f"{', '.join(_SIGMA_METHODS)} (laplace: drops of several sizes; slab: a planar slab's "
                            f"pressure tensor; oscillation: a drop's n = 2 period)", path="--method"))
    if pressure not in ("eos", "mechanical"):
        _fail(ScenarioError(f"'{pressure}' is not a pressure for the Laplace law; choose 'eos' or 'mechanical'", path="--pressure"))
    if method == "slab":
        return _sigma_slab(runs, since, until, every, scenario)
    if method == "oscillation":
        return _sigma_oscillation(runs, since)
    if len(runs) < 3:
        _fail(ScenarioError(f"the Laplace-law fit needs at least three drop runs, got {len(runs)}"))
    R, dp, T = [], [], []
    mech = pressure == "mechanical"
    typer.echo(f"{'run':>30} {'R_eq':>8} {'p_c':>9} {'rho_c':>8} {'T':>7}" + (f" {'p_mech':>9} {'+-':>7}" if mech else ""))
    for path in runs:
        ds = _open_run(path)
        t = ds["time"].values
        t0 = since if since is not None else 0.5 * t[-1]
        sel = np.flatnonzero(t >= t0)
        ts = ds.isel(time=sel).sph.time_series()
        r, p = float(ts["radius_equivalent"].mean()), float(ts["central_pressure"].mean())
        line = (f"{os.path.basename(path):>30} {r:8.3f} {p:9.4f} {float(ts['central_density'].mean()):8.4f} "
                f"{float(ts['mean_temperature'].mean()):7.4f}")
        if mech:
            pm = _drop_mechanical_pressure(ds, sel[::every], ts, scenario)
            line += f" {pm['mean']:9.4f} {pm['error']:7.4f}"
            p = pm["mean"]
        R.append(r)
        dp.append(p)  # vacuum outside: the jump is the central pressure
        T.append(float(ts["mean_temperature"].mean()))
        typer.echo(line)
    sigma, c0, rms = laplace_surface_tension(R, dp)
    typer.echo(f"sigma = {sigma:.4g} (intercept {c0:.3g}, rms residual {rms:.2g}; mean T = {np.mean(T):.3f}; "
               f"{'mechanical' if mech else 'equation-of-state'} pressure)")
    typer.echo("p R per drop (sigma if the intercept were 0): " + ", ".join(f"{a * b:.3g}" for a, b in zip(R, dp)))


def _rebuild_failed(path, exc):
    _fail(ScenarioError(f"cannot rebuild the scene of '{path}' to evaluate its pair forces ({exc}); give the "
                        f"scenario with --scenario", path="--scenario"))


def _drop_mechanical_pressure(ds, frames, ts, scenario):
    from ..analysis import pressure_tensor as pt
    from ..analysis.accessor import _cohesion_length
    from ..analysis.drops import centre_of_mass

    H = _cohesion_length(ds, float(ds.attrs.get("smoothing_length", np.nan)))
    R = float(ts["radius_equivalent"].mean())
    half = max(R - 2.0 * H, 0.3 * R)

    def one(pf, k):
        return pt.central_mechanical_pressure(pf, centre_of_mass(pf.x, pf.m), half)["p"]

    try:
        vals = pt.over_frames(ds, one, frames, scenario)
    except (SphframeError, ValueError, KeyError, OSError) as exc:
        _rebuild_failed(ds.encoding.get("source", "run"), exc)
    return pt.block_mean(vals)


def _sigma_slab(runs, since, until, every, scenario):
    from ..analysis import pressure_tensor as pt

    for path in runs:
        ds = _open_run(path)
        if ds.sizes.get("spatial", 0) < 2:
            _fail(ScenarioError(f"'{path}' is a 1D run; a slab needs an interface (2D or 3D)"))
        t = ds["time"].values
        t0 = since if since is not None else 0.5 * t[-1]
        frames = np.flatnonzero((t >= t0) & (t <= (until if until is not None else np.inf)))[::every]
        if len(frames) == 0:
            _fail(ScenarioError(f"'{path}' has no frame from t = {t0:g}" + (f" to {until:g}" if until is not None else "")
                                + f" (its frames: t = {t[0]:g} to {t[-1]:g})", path="--since"))
        axis = ds.sizes["spatial"] - 1  # interfaces normal to the last axis (y in 2D, z in 3D)

        def one(pf, k):
            r = pt.slab_surface_tension(pf, normal_axis=axis)
            y = pf.x[:, axis]
            ymid = np.median(y)
            c, P = pt.profile(pf, np.eye(ds.sizes["spatial"])[axis], np.linspace(ymid - 3.0, ymid + 3.0, 3), r["area"])
            r["P_N"], r["P_T"] = float(P[:, axis, axis].mean()), float(P[:, 0, 0].mean())
            r["rho"] = float(np.median(pf.rho[np.abs(y - ymid) < 3.0]))
            return r

        try:
            res = pt.over_frames(ds, one, frames, scenario)
        except (SphframeError, ValueError, KeyError, OSError) as exc:
            _rebuild_failed(path, exc)
        s = pt.block_mean([r["sigma"] for r in res])
        typer.echo(f"{os.path.basename(path)}: {len(frames)} frames, t = {t[frames[0]]:g} to {t[frames[-1]]:g}")
        typer.echo(f"  sigma = (1/2) int (p_N - p_T) dy = {s['mean']:.4g} +- {s['error']:.2g} (block standard error; "
                   f"frame std {s['std']:.2g})")
        for lab in res[0]["by_term"]:
            typer.echo(f"    {lab:>36}: {np.mean([r['by_term'][lab] for r in res]):9.4g}")
        typer.echo(f"    {'convective (m v v)':>36}: {np.mean([r['kinetic'] for r in res]):9.4g}")
        typer.echo(f"  mid-slab (|y - median| < 3): p_N = {np.mean([r['P_N'] for r in res]):.4g}, "
                   f"p_T = {np.mean([r['P_T'] for r in res]):.4g}, rho = {np.mean([r['rho'] for r in res]):.4g}"
                   + (f", T = {float(ds['T'].isel(time=frames).mean()):.4g}" if "T" in ds else ""))


def _sigma_oscillation(runs, since):
    R, w2 = [], []
    for path in runs:
        ds = _open_run(path)
        t = ds["time"].values
        n = int(np.sum(t >= since)) if since is not None else len(t)
        if n < 6 or ds.sizes.get("spatial", 0) != 2:
            _fail(ScenarioError(f"'{path}' needs at least 6 frames{' from --since on' if since is not None else ''} "
                                f"of a 2D drop to fit an n = 2 oscillation (it has {n})",
                                path="--since" if since is not None else None))
        try:
            r = ds.sph.capillary(since=since)
        except ValueError as exc:
            _fail(ScenarioError(f"cannot fit an oscillation to '{path}': {exc}"))
        R.append(r["R"])
        w2.append(r["omega0"] ** 2)
        typer.echo(f"{os.path.basename(path):>30} R = {r['R']:.4g} rho = {r['rho']:.4g} T = {r['mean_temperature']:.4g} "
                   f"undamped period {r['period0']:.4g}  sigma = omega0^2 rho R^3 / 6 = {r['sigma']:.4g}")
    if len(R) >= 2:
        from ..analysis.drops import frequency_power_law

        fit = frequency_power_law(R, w2)
        typer.echo(f"omega0^2 ~ R^{fit['exponent']:.3g} (capillary: -3, elastic: -2); "
                   f"omega0^2 = A/R^3 + B/R^2: A = {fit['A']:.4g}, B = {fit['B']:.4g}")


@app.command()
def capillary(
    run_file: str = typer.Argument(..., help="netCDF file of a drop oscillating in its n = 2 mode"),
    since: float = typer.Option(None, "--since", help="fit the frames from this time on (default: all)"),
    plot_file: Optional[str] = typer.Option(None, "--plot", help="PNG: the deformation and the fitted oscillation"),
):
    """Period and damping of a drop's n = 2 shape oscillation, and the surface tension they imply."""
    import sphframe.analysis.accessor  # noqa: F401
    from ..analysis.exact import capillary_period

    ds = _open_run(run_file)
    t = ds["time"].values if "time" in ds else np.zeros(0)
    n = int(np.sum(t >= since)) if since is not None else len(t)
    if n < 6:
        _fail(ScenarioError(f"'{run_file}' has {n} frames{' from --since on' if since is not None else ''}; fitting "
                            f"an oscillation needs at least 6", path="--since" if since is not None else None))
    if ds.sizes.get("spatial", 0) != 2:
        _fail(ScenarioError(f"'{run_file}' is not a 2D run; the n = 2 capillary analysis is for 2D drops"))
    try:
        r = ds.sph.capillary(since=since)
    except ValueError as exc:
        _fail(ScenarioError(f"cannot fit an oscillation to '{run_file}': {exc}"))
    typer.echo(f"R = {r['R']:.4g}, rho = {r['rho']:.4g}, T = {r['mean_temperature']:.4g}")
    typer.echo(f"fit D(t) = C + A exp(-gamma t) cos(omega t + phi): A = {r['amplitude']:.4g}, "
               f"period {r['period']:.4g}, gamma = {r['gamma']:.4g} (rms residual {r['rms']:.2g})")
    typer.echo(f"undamped period 2 pi / sqrt(omega^2 + gamma^2) = {r['period0']:.4g}; the surface tension it "
               f"implies, omega0^2 rho R^3 / 6: sigma = {r['sigma']:.4g}")
    typer.echo(f"(for comparison: sigma = 7.1, the seed's value, gives a period of "
               f"{float(capillary_period(2, 7.1, r['rho'], r['R'])):.4g})")
    if plot_file:
        from ..analysis.plot import plot_capillary

        typer.echo(f"wrote {plot_file}" if plot_capillary(r, plot_file) else "")


@app.command()
def study(
    scenario: str = typer.Argument(..., help="scenario YAML file"),
    vary: List[str] = typer.Option([], "--vary", help="KEY=V1,V2,... (values as YAML); keys that change together: "
                                   "'K1,K2=[V1,W1],[V2,W2]'; @FILE: one dimension from a YAML file with 'keys' and 'values'. "
                                   "Repeat for more dimensions (cartesian product)"),
    set_: List[str] = typer.Option([], "--set", help="fixed override for every case: KEY=VALUE"),
    repeat: int = typer.Option(1, "--repeat", help="run each combination this many times (timing spread)"),
    output: Optional[str] = typer.Option(None, "-o", "--output", help="netCDF file for the study dataset "
                                         "(default: <scenario name>_study.nc)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="address of a running Dask scheduler "
                                            "(default: start a local cluster)"),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="worker processes of the local cluster "
                                          "(default: min(cases, cores))"),
    no_dask: bool = typer.Option(False, "--no-dask", help="run the cases one after another in this process"),
    metric: Optional[str] = typer.Option(None, "--metric", help="error metric: taylor_green, heat_sine, heat_slabs, channel_flow, sod, collision, dam_break_front, "
                                         "dam_break_pressure, spheric_test2, none "
                                         "(default: from the scenario's initial condition)"),
    plot_file: Optional[str] = typer.Option(None, "--plot", help="PNG: error against wall time, Pareto front marked"),
    max_steps: Optional[int] = typer.Option(None, "--max-steps", min=0, help="stop every case after this many steps"),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="no line per finished case"),
    max_cases: Optional[int] = typer.Option(None, "--max-cases", min=1, help="allow more cases than the default "
                                            "cap (10000)"),
    ranks: int = typer.Option(1, "--ranks", min=1, help="run every case as an MPI job of this many ranks "
                              "(mpiexec -n RANKS sphframe run ...; a local cluster gets cores // RANKS workers)"),
):
    """Run every combination of the varied values; record error, wall time and throughput (netCDF, table, plot)."""
    from .. import limits
    from .. import study as st

    if no_dask and scheduler:
        _fail(ScenarioError("--no-dask and --scheduler contradict each other; give one", path="--scheduler"))
    done = [0]

    def progress(k, spec, res):
        done[0] += 1
        if quiet:
            return
        status = f"ok ({res.get('wall_time', float('nan')):.3g} s)" if not res.get("error") else \
            f"FAILED ({res['error'][:120]})"
        typer.echo(f"[{done[0]}] {spec['label']}: {status}", err=True)

    try:
        varies = [st.parse_vary(v) for v in vary]
        limits.check_study(limits.count_cases([len(v.values) for v in varies], repeat), repeat, workers, max_cases)
        if scheduler:
            limits.probe_dask_scheduler(scheduler)
        if metric is not None:
            st.metric_for({}, metric)
        if output is None:
            from ..scenario.load import resolve

            output = f"{resolve(scenario).get('name', 'study')}_study.nc"
        if os.path.exists(output) and os.path.exists(scenario) and os.path.samefile(output, scenario):
            raise ScenarioError(f"the output file '{output}' is the scenario file itself", path="--output")
        ds = st.run_study(scenario, varies, repeat=repeat, sets=set_, metric=metric, max_steps=max_steps,
                          use_dask=not no_dask, scheduler=scheduler, n_workers=workers, progress=progress,
                          ranks=ranks)
        st.write_study(ds, output)
        typer.echo(st.table(ds))
        typer.echo(f"{ds.attrs['cases']} cases ({ds.attrs['failed_cases']} failed) in {ds.attrs['study_wall_time_s']:.1f} s "
                   f"on {ds.attrs['executor']}; metric {ds.attrs['metric']} -> {output}")
        if plot_file:
            if ds.attrs["failed_cases"] == ds.attrs["cases"]:
                typer.echo("no plot: every case failed", err=True)
            else:
                typer.echo(f"wrote {st.plot_pareto(ds, plot_file)}")
    except SphframeError as exc:
        _fail(exc)
    if ds.attrs["cases"] and ds.attrs["failed_cases"] == ds.attrs["cases"]:
        typer.echo("error: every case failed (see the status column)", err=True)
        raise typer.Exit(3)


def _open_run(path):
    """The run's complete frames (a record cut by a kill or still being written is left out)."""
    from ..output.reader import open_run

    from ..analysis import accessor  # noqa: F401  (registers ds.sph)

    try:
        return open_run(path)
    except ScenarioError as exc:
        _fail(exc)


def _builtin_command_names() -> set[str]:
    names = {c.name or c.callback.__name__.replace("_", "-") for c in app.registered_commands}
    return names | {g.name for g in app.registered_groups if g.name}


def _register_plugin_commands():
    """Each plugin's ``sphframe_register_commands`` in turn (from the plugin manager: the registry
    is not built, so ``sphframe --help`` stays fast).  A command whose name is a built-in one is
    refused with a warning naming the plugin; a plugin that raises is named and skipped."""
    try:
        from ..plugins import plugin_label
        from ..registry import default_plugin_manager

        pm = default_plugin_manager()
        impls = list(reversed(pm.hook.sphframe_register_commands.get_hookimpls()))
    except Exception as exc:  # noqa: BLE001 - a broken plugin set must not break the CLI
        typer.echo(f"warning: a plugin failed to add its commands: {exc}", err=True)
        return
    builtin = _builtin_command_names()
    for impl in impls:
        n_cmd, n_grp = len(app.registered_commands), len(app.registered_groups)
        try:
            impl.function(app=app)
        except (Exception, SystemExit) as exc:  # noqa: BLE001
            del app.registered_commands[n_cmd:], app.registered_groups[n_grp:]
            typer.echo(f"warning: a plugin failed to add its commands: {exc} ({plugin_label(pm, impl.plugin)})",
                       err=True)
            continue
        for seq in (app.registered_commands, app.registered_groups):
            start = n_cmd if seq is app.registered_commands else n_grp
            for info in list(seq[start:]):
                cb = getattr(info, "callback", None)
                name = info.name or (cb.__name__.replace("_", "-") if cb is not None else None)
                if name in builtin:
                    seq.remove(info)
                    typer.echo(f"warning: {plugin_label(pm, impl.plugin)} adds a command '{name}', the name of a "
                               f"built-in sphframe command; refused (rename it)", err=True)
                else:
                    builtin.add(name)


def _plugin_warnings_as_lines():
    """Show a broken plugin as one 'warning: ...' line rather than Python's warning format."""
    import warnings

    from ..plugins import PluginWarning

    original = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        from ..compile.flags import CacheWarning
        from ..errors import ScenarioWarning

        if isinstance(category, type) and issubclass(category, (PluginWarning, CacheWarning, ScenarioWarning)):
            print(f"warning: {message}", file=file or sys.stderr)
        else:
            original(message, category, filename, lineno, file, line)

    warnings.showwarning = show


def main():
    from ..interrupt import MESSAGE, Interrupted, interrupted_cause, pending, protect

    try:
        protect()  # SIGINT / SIGTERM from here on: a clean stop, one line, exit 130 / 143
        _plugin_warnings_as_lines()
        if sys.argv[1:] == ["--version"]:  # before loading any plugin
            from .. import __version__

            typer.echo(f"sphframe {__version__}")
            sys.exit(0)
        _register_plugin_commands()
        app(prog_name="sphframe")
    except Interrupted as exc:
        typer.echo(MESSAGE, err=True)
        sys.exit(exc.exit_code)
    except KeyboardInterrupt:
        typer.echo(MESSAGE, err=True)
        sys.exit(130)
    except Exception as exc:  # an interruption inside compiled code arrives wrapped (SystemError), or breaks
        intr = interrupted_cause(exc) or pending()  # numba's half-done compile ("no compiled object yet")
        if intr is None:
            raise
        typer.echo(MESSAGE, err=True)
        sys.exit(intr.exit_code)
