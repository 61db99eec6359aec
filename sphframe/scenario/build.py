"""Validated scenario -> built :class:`~sphframe.simulation.Simulation`.

1. resolve every component by name (an unknown name lists the installed ones);
2. validate each component's parameters against its own model (errors carry the YAML path);
3. take the union of the fields the selected components read and write, plus the output fields;
4. check that every field read has a producer, else name the reader, the field and the installed
   components that could write it;
5. allocate exactly those fields;
6. order the operations into loops and generate/compile one fused loop per stage;
7. set each loop's neighbour cut-off from the largest support its operations need.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from ..components.base import BuildContext
from ..compile import codegen
from ..compile.schedule import ScheduleError, schedule
from ..limits import check_particle_budget, numeric_message
from ..errors import ScenarioError, format_path
from ..fields import ALWAYS, CORE_FIELDS
from ..registry import default_registry
from ..simulation import CompiledLoop, Simulation
from .load import describe_validation_error, load_scenario


#: errors that unusable numbers (huge, tiny, contradictory) raise in a component's own code
_NUMERIC = (ValueError, TypeError, OverflowError, ZeroDivisionError, FloatingPointError, MemoryError)

#: no scene may ask for more particles than this (a typo in a spacing must not exhaust the memory)
MAX_PARTICLES = 100_000_000


def _make(registry, kind, spec, path, context, source):
    params = {k: v for k, v in spec.items() if k != "name"}
    try:
        cls = registry.get(kind, spec["name"])
    except LookupError as exc:
        raise ScenarioError(str(exc), path=f"{path}.name", source=source) from None
    try:
        p = cls.Params.model_validate(params)
    except ValidationError as exc:
        loc = exc.errors()[0]["loc"]
        raise ScenarioError(f"{kind.replace('_', ' ')} '{cls.name}': "
                            + describe_validation_error(exc, (path,), model=cls.Params),
                            path=format_path((path,) + tuple(loc)), source=source) from None
    try:
        return cls(p, context)
    except _NUMERIC as exc:
        raise ScenarioError(f"{kind.replace('_', ' ')} '{cls.name}': {numeric_message(exc)}", path=path,
                            source=source) from None


def build_from_file(path, overrides=(), registry=None, compile=True):
    scenario, resolved = load_scenario(path, overrides)
    return build_simulation(scenario, resolved, registry=registry, source=str(path), compile=compile)


def build_simulation(scenario, resolved=None, registry=None, source=None, compile=True):
    """Build the simulation; with ``compile=False`` stop after planning and return a :class:`Plan`."""
    t_build = _time.perf_counter()
    reg = registry or default_registry()
    dim = scenario.domain.dim
    bounds = scenario.domain.bounds
    ctx = BuildContext(dim=dim, units=scenario.units.model_dump(), bounds=bounds)

    kernel = _make(reg, "kernel", scenario.kernel, "kernel", ctx, source)
    ctx.kernel = kernel

    # boundaries -> periodic axes
    boundaries = [_make(reg, "boundary", b, f"boundaries[{k}]", ctx, source) for k, b in enumerate(scenario.boundaries)]
    periodic = [False] * dim
    owner = {}
    for k, b in enumerate(boundaries):
        for a in b.axes:
            if a >= dim:
                raise ScenarioError(f"axis {a} does not exist in a {dim}D domain", path=f"boundaries[{k}].axes",
                                    source=source)
            if a in owner:
                raise ScenarioError(f"axis {a} already has boundary '{owner[a]}'", path=f"boundaries[{k}].axes",
                                    source=source)
            owner[a] = b.name
            periodic[a] = periodic[a] or b.periodic
    if any(periodic) and bounds is None:
        raise ScenarioError("periodic boundaries need the domain bounds ([[lo, hi], ...] per axis)",
                            path="domain.bounds", source=source)
    ctx.periodic = tuple(periodic)

    # initial conditions
    ics = [_make(reg, "initial_condition", g.initial_condition, f"particles[{k}].initial_condition", ctx, source)
           for k, g in enumerate(scenario.particles)]
    parts = []
    for k, ic in enumerate(ics):
        try:
            parts.append(ic.generate(ctx))
        except (OSError, KeyError) + _NUMERIC as exc:
            msg = str(exc) or type(exc).__name__
            raise ScenarioError(f"initial condition '{ic.name}': {msg}", path=f"particles[{k}].initial_condition",
                                source=source) from None
        if len(parts[-1]["x"]) == 0:
            raise ScenarioError(f"initial condition '{ic.name}' made no particles",
                                path=f"particles[{k}].initial_condition", source=source)
        check_particle_budget(sum(len(q["x"]) for q in parts), dim, path=f"particles[{k}]", source=source)
    spacings = [s for s in (ic.spacing() for ic in ics) if s]
    ctx.dp = float(min(spacings)) if spacings else None
    group_names = [g.group for g in scenario.particles]

    # boundaries made of particles (solid walls) add their own group after the initial conditions'
    solid = []
    n_ic = len(parts)
    for k, b in enumerate(boundaries):
        try:
            own = b.generate(ctx, parts[:n_ic])
        except (OSError, KeyError) + _NUMERIC as exc:
            raise ScenarioError(f"boundary '{b.name}': {exc}", path=f"boundaries[{k}]", source=source) from None
        if own is not None and len(own["x"]):
            if b.group in group_names:
                raise ScenarioError(
                    f"boundary '{b.name}' would add a second particle group named '{b.group}'; give all the walls "
                    f"to one boundary (e.g. axes: [x, y], which also fills the corners)", path=f"boundaries[{k}]",
                    source=source)
            parts.append(own)
            group_names.append(b.group)
            solid.append(b)

    eos = None
    if scenario.equation_of_state is not None:
        eos = _make(reg, "equation_of_state", scenario.equation_of_state, "equation_of_state", ctx, source)
    terms = [_make(reg, "term", t, f"terms[{k}]", ctx, source) for k, t in enumerate(scenario.terms)]
    integrator = _make(reg, "integrator", scenario.integrator, "integrator", ctx, source)

    ctx.eos = eos
    paths = {}
    ops = []
    seen_parts = {}
    for comp, path in ([(eos, "equation_of_state")] if eos is not None else []) + \
            [(t, f"terms[{k}]") for k, t in enumerate(terms)]:
        for part in comp.parts():
            key = (type(part), part.params.model_dump_json())
            if part is not comp and key in seen_parts:
                continue
            seen_parts[key] = part
            ops.append(part)
            paths[id(part)] = path
    for op in ops:  # constants derived from the parameters (kernel values, spacings) must be usable numbers
        try:
            c = op.compiled()
            if not all(isinstance(v, (int, float)) and np.isfinite(v) for v in c.constants):
                raise ValueError(f"its parameters give unusable constants {c.constants}")
        except _NUMERIC as exc:
            raise ScenarioError(f"{op.kind.replace('_', ' ')} '{op.name}': {numeric_message(exc)}", path=paths[id(op)],
                                source=source) from None
    host_ops = [op for op in ops if not op.compiled().functions()]

    # --- fields ---------------------------------------------------------------------------
    specs = dict(CORE_FIELDS)
    for op in ops:
        for fs in op.new_fields:
            if fs.name in specs and specs[fs.name] != fs:
                raise ScenarioError(f"introduces field '{fs.name}', which is already defined differently",
                                    path=paths[id(op)], source=source)
            specs[fs.name] = fs
    for op in ops:
        for f in set(op.reads) | set(op.writes):
            if f not in specs:
                raise ScenarioError(f"{op.kind} '{op.name}' uses field '{f}' that no component defines",
                                    path=paths[id(op)], source=source)

    used = set(ALWAYS)
    for op in ops:
        used |= set(op.reads) | set(op.writes)
    rates_present = {f for f in used if specs[f].role == "rate"}
    evolved = [("v", "dvdt")] + [(specs[r].rate_of, r) for r in sorted(rates_present) if r != "dvdt"]
    evolved_states = {s for s, _ in evolved}
    used |= evolved_states

    ic_fields = set().union(*(p.keys() for p in parts))
    writers: dict[str, list] = {}
    for op in ops:
        if op in host_ops:
            continue
        for f in op.writes:
            writers.setdefault(f, []).append(op)
    for f, ws in writers.items():
        if specs[f].role != "rate" and len(ws) > 1:
            names = " and ".join(f"{w.kind.replace('_', ' ')} '{w.name}'" for w in ws)
            raise ScenarioError(f"field '{f}' would be written by both {names}; keep one",
                                path=paths[id(ws[1])], source=source)
        if f in evolved_states and specs[f].role != "rate":
            rate = next(r for s_, r in evolved if s_ == f)
            by = " and ".join(f"{w.kind.replace('_', ' ')} '{w.name}'" for w in writers.get(rate, []))
            raise ScenarioError(
                f"{ws[0].kind.replace('_', ' ')} '{ws[0].name}' writes '{f}', which {by or 'a rate term'} also evolves "
                f"in time (through {rate}); keep one of them", path=paths[id(ws[0])], source=source)

    # output fields
    out_fields = scenario.output.fields
    if out_fields is None:
        out_fields = sorted(f for f in used if specs[f].role != "rate")
    else:
        for k, f in enumerate(out_fields):
            if f not in specs:
                raise ScenarioError(f"unknown field '{f}'; known fields: {', '.join(sorted(specs))}",
                                    path=f"output.fields[{k}]", source=source)
        used |= set(out_fields)
    # each frame also holds the integrator state: the evolved fields, their rates as last evaluated, and
    # what the time-step criteria read (so that a restart continues exactly)
    restart_state = {"x", "v", "m"} | evolved_states | {r for _, r in evolved} | ({"c", "rho"} & used)
    out_fields = sorted(set(out_fields) | restart_state)

    # producers
    state_from_ic = {f for f in used if specs[f].role == "state"} | (evolved_states & ic_fields)
    needs_energy = "U" in used and "U" not in ic_fields
    for f in sorted(used):
        if f in writers or specs[f].role == "rate":
            continue
        if f in ("x", "v", "m"):
            continue
        if f in evolved_states or specs[f].role == "state":
            if f in ic_fields or (f == "U" and "T" in ic_fields and eos is not None and type(eos).energy is not None):
                continue
            if f == "tag":
                continue
            what = "the initial conditions must give it" + (" (or a temperature, for an equation of state with U(rho, T))"
                                                            if f == "U" else "")
            reader = next((op for op in ops if f in op.reads), None)
            raise ScenarioError(f"'{f}' ({specs[f].description}) is evolved in time, so {what}",
                                path=paths.get(id(reader), "particles"), source=source)
        readers = [op for op in ops if f in op.reads]
        cands = [f"{k.replace('_', ' ')} '{n}'" for k, n, c in reg.all()
                 if k in ("term", "equation_of_state") and f in getattr(c, "writes", ())]
        who = readers[0] if readers else None
        head = (f"{who.kind.replace('_', ' ')} '{who.name}' reads '{f}'" if who else f"output asks for '{f}'")
        raise ScenarioError(f"{head} but nothing writes it; components that write '{f}': "
                            f"{', '.join(cands) or 'none installed'}",
                            path=paths.get(id(who), "output.fields"), source=source)

    # --- allocate -----------------------------------------------------------------------------
    n = sum(len(p["x"]) for p in parts)
    fields = {}
    for f in sorted(used):
        fields[f] = np.zeros(specs[f].array_shape(n, dim), dtype=specs[f].dtype)
    off = 0
    groups = []
    for k, p in enumerate(parts):
        m = len(p["x"])
        for f, a in p.items():
            if f in fields:
                fields[f][off:off + m] = a
        if "tag" in fields:
            fields["tag"][off:off + m] = k
        groups.append((group_names[k], off, m))
        if k >= n_ic:
            solid[k - n_ic].offset, solid[k - n_ic].count = off, m
        off += m
    if np.any(fields["m"] <= 0):
        raise ScenarioError("every particle needs a positive mass", path="particles", source=source)

    # --- schedule and compile ---------------------------------------------------------------------
    available = {f for f in used if specs[f].role == "state"} | evolved_states
    try:
        loops_plan = schedule([op for op in ops if op not in host_ops], available, rates_present)
    except ScheduleError as exc:
        raise ScenarioError(str(exc), path="terms", source=source) from None

    for a in range(dim):
        if periodic[a]:
            L = bounds[a][1] - bounds[a][0]
            for loop in loops_plan:
                for op in loop.pair_ops:
                    c = op.compiled()
                    cut = kernel.q_max * (c.h if c.h is not None else kernel.h)
                    if L < 2 * cut:
                        raise ScenarioError(
                            f"periodic axis {a} has length {L:g}, less than twice the neighbour cut-off {cut:g} of "
                            f"{op.kind.replace('_', ' ')} '{op.name}'; enlarge the domain or reduce the kernel support",
                            path="domain.bounds", source=source)
    if not compile:
        return Plan(scenario=scenario, n_particles=n, fields=sorted(fields),
                    loops=[[f"{op.kind}:{op.name}" for op in lp.ops] for lp in loops_plan],
                    evolved=evolved, output_fields=out_fields)
    field_order = sorted(fields)
    hs = []
    tags = {}
    for k, op in enumerate(ops):
        tags[id(op)] = f"o{k}"
    plans = []
    meta = []
    zero = [(f, specs[f].shape) for f in sorted(rates_present)]
    for li, loop in enumerate(loops_plan):
        pair_items, part_items, loop_hs = [], [], []
        consts, cut = [], 0.0
        for op in loop.pair_ops:
            c = op.compiled()
            h = c.h if c.h is not None else kernel.h
            if h not in hs:
                hs.append(h)
            hk = hs.index(h)
            if hk not in loop_hs:
                loop_hs.append(hk)
            pair_items.append((tags[id(op)], c, op.arrays, hk))
            cut = max(cut, kernel.q_max * h)
        for op in loop.particle_ops:
            part_items.append((tags[id(op)], op.compiled(), op.arrays))
        plans.append(codegen.LoopPlan(li, pair_items, part_items, zero if li == 0 else [], loop_hs))
        meta.append((loop, cut))
    try:
        src, fp, entries = codegen.generate(dim, tuple(periodic), type(kernel), plans, field_order)
    except TypeError as exc:
        raise ScenarioError(str(exc), path="terms", source=source) from None
    module = codegen.load(src, fp)
    consts_of = {tags[id(op)]: op.compiled().constants for op in ops}
    ops = [op for op in ops if op not in host_ops]
    compiled_loops = []
    ready = set(available)
    for (name, fnames, optags, lhs), (loop, cut) in zip(entries, meta):
        cargs = [tuple(float(v) for v in consts_of[t]) if consts_of[t] else (0.0,) for t in optags]
        cargs += [kernel.constants(dim, hs[k]) for k in lhs]
        # solid boundaries set their particles' values of what this loop reads at neighbours
        reads = set().union(*(op.reads for op in loop.pair_ops)) if loop.is_pair else set()
        before = [(b, frozenset(ready)) for b in solid if reads & set(b.prepares)]
        compiled_loops.append(CompiledLoop(getattr(module, name), loop.is_pair, cut, fnames, cargs,
                                           [op.name for op in loop.ops], before))
        for op in loop.ops:
            ready |= set(op.writes)

    sim = Simulation(scenario=scenario, resolved=resolved, dim=dim, kernel=kernel, eos=eos, terms=terms,
                     integrator=integrator, boundaries=boundaries, fields=fields, specs=specs, ops=ops,
                     loops=compiled_loops, evolved=evolved, bounds=bounds, periodic=tuple(periodic),
                     output_fields=out_fields, context=ctx, registry=reg, loop_source=src, groups=groups,
                     host_ops=host_ops)
    sim.after_drift()  # wrap initial positions into periodic boxes
    if needs_energy:
        _initial_energy(sim, source)
    pm = reg.plugin_manager
    if pm is not None:
        try:
            pm.hook.sphframe_validate_simulation(simulation=sim)
        except ScenarioError:
            raise
    sim.stats.build_time = _time.perf_counter() - t_build
    return sim


@dataclass
class Plan:
    """What a build would allocate and compile (``build_simulation(..., compile=False)``)."""

    scenario: object
    n_particles: int
    fields: list
    loops: list
    evolved: list
    output_fields: list

    def report(self) -> str:
        lines = [f"scenario '{self.scenario.name}' is valid: {self.n_particles} particles, {self.scenario.domain.dim}D",
                 f"fields allocated: {', '.join(self.fields)}",
                 f"evolved: {', '.join(f'{s} (by {r})' for s, r in self.evolved)}"]
        for k, lp in enumerate(self.loops):
            lines.append(f"loop {k}: {', '.join(lp)}")
        lines.append(f"output fields: {', '.join(self.output_fields)}")
        return "\n".join(lines)


def _initial_energy(sim, source):
    """U from the initial temperature through the EOS caloric relation, at the initial density."""
    f = sim.fields
    T0 = None
    # the temperature given by the initial conditions was copied into f["T"] (when allocated)
    if "T" in f:
        T0 = f["T"].copy()
    if T0 is None:
        raise ScenarioError("the initial conditions give no temperature or internal energy", path="particles",
                            source=source)
    sim.evaluate()  # computes rho (U is still 0; the density does not depend on it)
    if "rho_lr" in f:
        f["U"][:] = sim.eos.initial_energy(f["rho"], T0, rho_lr=f["rho_lr"])
    else:
        f["U"][:] = sim.eos.initial_energy(f["rho"], T0)
    sim.stats.evaluations = 0
