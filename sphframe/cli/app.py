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


def _fail(exc: BaseException, code: int = 2):
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code)


class _Progress:
    def __init__(self, stream=sys.stderr, every=0.5):
        self.stream, self.every = stream, every
        self.last = 0.0
        self.t0 = time.perf_counter()
        self.tty = stream.isatty()
        self.marks = 0

    def __call__(self, sim, end_time, max_steps, steps_here):
        now = time.perf_counter()
        frac = sim.time / end_time if end_time else 0.0
        if max_steps:
            frac = max(frac, steps_here / max_steps)
        if self.tty:
            if now - self.last < self.every:
                return
        else:  # a log: one line per 10 %
            if int(frac * 10) <= self.marks:
                return
            self.marks = int(frac * 10)
        self.last = now
        el = now - self.t0
        eta = el * (1 - frac) / frac if frac > 0 else float("nan")
        msg = (f"t = {sim.time:.5g}/{end_time:g}  step {sim.step}  dt = {sim.dt:.3g}  "
               f"{100 * frac:5.1f}%  elapsed {el:.1f} s  ETA {eta:.1f} s")
        if self.tty:
            self.stream.write("\r" + msg.ljust(100))
        else:
            self.stream.write(msg + "\n")
        self.stream.flush()

    def done(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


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
):
    """Run a scenario and write its frames to a netCDF file."""
    from ..runner import run_scenario

    try:
        progress = None if quiet else _Progress()
        res = run_scenario(scenario, output=output, overrides=set_, max_steps=max_steps, threads=threads,
                           progress=progress, restart=restart)
        if progress:
            progress.done()
    except SimulationError as exc:
        typer.echo(f"\nerror: the run failed at {exc}\nThe last good frame was written; the file stays valid.", err=True)
        raise typer.Exit(3)
    except SphframeError as exc:
        _fail(exc, getattr(exc, "exit_code", 2))
    typer.echo(res.summary())


@app.command()
def validate(
    scenario: str = typer.Argument(..., help="scenario YAML file"),
    set_: List[str] = typer.Option([], "--set", help="override a scenario value: KEY=VALUE"),
):
    """Check a scenario (schema, component names and parameters, fields) without running it."""
    from ..scenario.validate import check_scenario

    try:
        report = check_scenario(scenario, set_)
    except SphframeError as exc:
        _fail(exc)
    typer.echo(report)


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
    """Diagnostics of a run: energies, momenta, drop radius, central density, temperature, clustering."""
    ds = _open_run(run_file)
    import sphframe.analysis.accessor  # noqa: F401  (registers ds.sph)

    sub = ds.isel(time=slice(None, None, every))
    ts = sub.sph.time_series()
    cols = ["kinetic_energy", "total_energy", "angular_momentum", "radius_equivalent", "radius_profile",
            "central_density", "central_pressure", "mean_temperature", "clustering_index", "n_clusters"]
    cols = [c for c in cols if np.isfinite(ts[c].values).any()]
    short = {"kinetic_energy": "E_kin", "total_energy": "E_tot", "angular_momentum": "L", "radius_equivalent": "R_eq",
             "radius_profile": "R_prof", "central_density": "rho_c", "central_pressure": "p_c",
             "mean_temperature": "T_mean", "clustering_index": "cluster", "n_clusters": "n_clust"}
    # diagnostics registered by plugins (sphframe_register_diagnostics) that give a time series
    from ..registry import default_registry

    for name, cls in sorted(default_registry().components["diagnostic"].items()):
        if cls.distribution == "sphframe" or name in ts:
            continue
        try:
            d = cls()
            if d.available(sub):
                da = d.compute(sub)
                if da.dims == ("time",):
                    ts[name] = da
                    cols.append(name)
                    short[name] = name[:11]
        except Exception as exc:  # a broken plugin diagnostic must not break the table
            typer.echo(f"warning: diagnostic '{name}' ({cls.distribution}) failed: {exc}", err=True)
    typer.echo(f"{'time':>10} " + " ".join(f"{short[c]:>11}" for c in cols))
    for k in range(ts.sizes["time"]):
        typer.echo(f"{float(ts['time'][k]):10.4g} " + " ".join(f"{float(ts[c][k]):11.5g}" for c in cols))
    if "total_energy" in cols:
        e = ts["total_energy"].values
        typer.echo(f"relative total-energy drift: {(e[-1] - e[0]) / abs(e[0]):.3e}")
    if output:
        ts.to_netcdf(output)
        typer.echo(f"time series written to {output}")


@app.command()
def plot(
    run_file: str = typer.Argument(..., help="netCDF file written by sphframe run"),
    times: Optional[str] = typer.Option(None, "--times", help="comma-separated times (nearest frames); default: last"),
    sequence: Optional[int] = typer.Option(None, "--sequence", help="N panels evenly spaced in time (like the seed's Fig. 2)"),
    field: str = typer.Option("rho", "--color", help="field that colours the particles"),
    output: str = typer.Option("particles.png", "-o", "--output", help="PNG file"),
):
    """Particle positions at chosen times, coloured by a field (PNG)."""
    ds = _open_run(run_file)
    from ..analysis.plot import particles

    t = ds["time"].values
    if sequence:
        sel = list(np.linspace(t[0], t[-1], sequence))
    elif times:
        try:
            sel = [float(s) for s in times.split(",")]
        except ValueError:
            _fail(ScenarioError(f"--times must be comma-separated numbers, got '{times}'"))
    else:
        sel = [t[-1]]
    from ..analysis.plot import color_fields

    if field not in color_fields(ds):
        _fail(ScenarioError(f"cannot colour the particles of {run_file} by '{field}'"
                            f"{' (no value per particle)' if field in ds else ' (not in the file)'}; fields: "
                            f"{', '.join(color_fields(ds))} (vectors by magnitude, tensors by Frobenius norm)",
                            path="--color"))
    try:
        path = particles(ds, sel, field=field, path=output, title=ds.attrs.get("title"))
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


@app.command("surface-tension")
def surface_tension(
    runs: List[str] = typer.Argument(..., help="three or more drop runs of different sizes"),
    since: float = typer.Option(None, "--since", help="average frames from this time on (default: the second half)"),
):
    """Surface tension from the 2D Laplace law: slope of the pressure jump against 1/R over several drops."""
    import sphframe.analysis.accessor  # noqa: F401
    from ..analysis.drops import laplace_surface_tension

    if len(runs) < 3:
        _fail(ScenarioError(f"the Laplace-law fit needs at least three drop runs, got {len(runs)}"))
    R, dp, T = [], [], []
    typer.echo(f"{'run':>30} {'R_eq':>8} {'p_c':>9} {'rho_c':>8} {'T':>7}")
    for path in runs:
        ds = _open_run(path)
        t = ds["time"].values
        t0 = since if since is not None else 0.5 * t[-1]
        ts = ds.isel(time=np.flatnonzero(t >= t0)).sph.time_series()
        r, p = float(ts["radius_equivalent"].mean()), float(ts["central_pressure"].mean())
        R.append(r)
        dp.append(p)  # vacuum outside: the jump is the central pressure
        T.append(float(ts["mean_temperature"].mean()))
        typer.echo(f"{os.path.basename(path):>30} {r:8.3f} {p:9.4f} {float(ts['central_density'].mean()):8.4f} "
                   f"{T[-1]:7.4f}")
    sigma, c0, rms = laplace_surface_tension(R, dp)
    typer.echo(f"sigma = {sigma:.4g} (intercept {c0:.3g}, rms residual {rms:.2g}; mean T = {np.mean(T):.3f})")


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
                                   "'K1,K2=[V1,W1],[V2,W2]'. Repeat for more dimensions (cartesian product)"),
    set_: List[str] = typer.Option([], "--set", help="fixed override for every case: KEY=VALUE"),
    repeat: int = typer.Option(1, "--repeat", help="run each combination this many times (timing spread)"),
    output: Optional[str] = typer.Option(None, "-o", "--output", help="netCDF file for the study dataset "
                                         "(default: <scenario name>_study.nc)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="address of a running Dask scheduler "
                                            "(default: start a local cluster)"),
    workers: Optional[int] = typer.Option(None, "--workers", min=1, help="worker processes of the local cluster "
                                          "(default: min(cases, cores))"),
    no_dask: bool = typer.Option(False, "--no-dask", help="run the cases one after another in this process"),
    metric: Optional[str] = typer.Option(None, "--metric", help="error metric: taylor_green, heat_sine, heat_slabs, channel_flow, sod, none "
                                         "(default: from the scenario's initial condition)"),
    plot_file: Optional[str] = typer.Option(None, "--plot", help="PNG: error against wall time, Pareto front marked"),
    max_steps: Optional[int] = typer.Option(None, "--max-steps", min=0, help="stop every case after this many steps"),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="no line per finished case"),
):
    """Run every combination of the varied values; record error, wall time and throughput (netCDF, table, plot)."""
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
        if metric is not None:
            st.metric_for({}, metric)
        if output is None:
            from ..scenario.load import resolve

            output = f"{resolve(scenario).get('name', 'study')}_study.nc"
        if os.path.exists(output) and os.path.exists(scenario) and os.path.samefile(output, scenario):
            raise ScenarioError(f"the output file '{output}' is the scenario file itself", path="--output")
        ds = st.run_study(scenario, varies, repeat=repeat, sets=set_, metric=metric, max_steps=max_steps,
                          use_dask=not no_dask, scheduler=scheduler, n_workers=workers, progress=progress)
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
    import xarray as xr

    if not os.path.exists(path):
        _fail(ScenarioError(f"the file '{path}' does not exist"))
    try:
        ds = xr.open_dataset(path)
    except Exception as exc:
        _fail(ScenarioError(f"cannot read '{path}' as a netCDF file ({type(exc).__name__}: {exc})"))
    if "x" not in ds or "particle" not in ds.dims:
        _fail(ScenarioError(f"'{path}' is not a sphframe run (no particle positions)"))
    return ds


def _register_plugin_commands():
    try:
        from ..registry import default_registry

        pm = default_registry().plugin_manager
        pm.hook.sphframe_register_commands(app=app)
    except Exception as exc:  # a broken plugin command must not break the CLI
        typer.echo(f"warning: a plugin failed to add its commands: {exc}", err=True)


def _plugin_warnings_as_lines():
    """Show a broken plugin as one 'warning: ...' line rather than Python's warning format."""
    import warnings

    from ..plugins import PluginWarning

    original = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if isinstance(category, type) and issubclass(category, PluginWarning):
            print(f"warning: {message}", file=file or sys.stderr)
        else:
            original(message, category, filename, lineno, file, line)

    warnings.showwarning = show


def main():
    _plugin_warnings_as_lines()
    _register_plugin_commands()
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted; every finished frame is in the output file", err=True)
        sys.exit(130)
