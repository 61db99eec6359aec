"""Fuse the selected operations into numba loops, through generated modules cached on disk.

Numba cannot cache a closure that captures other compiled functions across processes (numba issue
#6264), so composing closures would recompile every run.  Instead, for each composition we write a
small Python module into the cache folder.  It imports each operation's module-level njit
functions by name and defines one compiled function per loop, on the shared flags of
:mod:`sphframe.compile.flags` (``PARALLEL``), and a plain entry point that passes the fields the
loop only reads as read-only arrays.  :func:`module_source` assembles every generated module
(the fused loops, :func:`elementwise`, the solid-wall sums) and :func:`load` writes and imports it,
verifying the file on disk against the source.  The
module's name is a hash of its source, of the source files of every part it calls, and of the
numba and sphframe versions, so numba's own on-disk cache is valid for it, and any change to a part
gives a new module.  Parameters are passed as run-time tuples, not literals: a parameter sweep
reuses one compiled loop.

Inside a pair loop, for each particle i (parallel over i, gather form: no write races):

1. rate fields are zeroed (first loop only) and the ``init`` parts run;
2. for each neighbour j: ``dx = x_i - x_j`` (minimum image ``dx -= L rint(dx / L)`` on periodic
   axes, unrolled, with the division done as a multiplication by 1/L; a tuple of
   scalars for the parts with ``Compiled.dx_tuple``, an array for the others), ``r``; for
   each distinct smoothing length among the loop's operations, ``W`` and ``W'/r`` are evaluated
   once; every pair part whose support contains ``r`` is called;
3. the ``post`` parts and the per-particle operations scheduled after this loop run.

A loop whose pair parts all provide ``Compiled.pair_symmetric`` also gets three **symmetric**
variants: every pair i < j once, on the half neighbour list, its contributions added to both
particles (the distance, ``W`` and ``W'/r`` and the shared factors computed once per pair).  The
entry point ``loop_k`` runs the serial ``_loop_k_sym`` on one thread (bit-identical to the gather
form; :func:`_symmetric_loop_lines`) and on several threads ``_loop_k_symb``, one chunk of rows per
thread, each adding into its own copy of the written fields, summed at the end
(:func:`_buffered_loop_lines`), or with ``SPHFRAME_SYMMETRIC_THREADS=colour`` ``_loop_k_symp``, blocks
of rows coloured so that the blocks of one colour write disjoint particles, colour after colour
(:mod:`sphframe.compile.colouring`).  Both threaded ones are race-free and agree with the serial form
to round-off (another order of the same terms); docs/performance.md, "Threaded symmetric pair loops".
``SPHFRAME_SYMMETRIC=0`` / ``SPHFRAME_SYMMETRIC_THREADS=0`` switch them off
(:func:`sphframe.compile.runtime.symmetric_enabled`).  The gather form and the symmetric ones share the
statements of a neighbour (:func:`_neighbour_lines`).  A loop with any part lacking
``pair_symmetric`` (a third-party term) has the gather form only.
"""
from __future__ import annotations

import functools
import glob
import hashlib
import importlib.util
import inspect
import keyword
import os
import pickle
import re
import sys
import tempfile
import threading
import warnings

import numba

from .. import __version__
from . import colouring as _colouring  # noqa: F401  (its source is in every fingerprint)
from . import rowwise as _rowwise  # noqa: F401  (the same)
from . import runtime as _runtime  # noqa: F401  (its source is in every fingerprint)
from .flags import CacheWarning, cache_dir

_lock = threading.Lock()


def _ref(func) -> tuple[str, str]:
    """(module, name) of a module-level njit function; raises if it is not importable by name."""
    py = getattr(func, "py_func", func)
    mod, qual = py.__module__, py.__qualname__
    m = sys.modules.get(mod)
    if m is None or "<locals>" in qual or "." in qual or getattr(m, qual, None) is not func:
        raise TypeError(
            f"compiled function {mod}.{qual} must be a module-level numba.njit function that can be "
            f"imported by name (so that the fused loop can be cached); define it at the top level of its module"
        )
    return mod, qual


#: public name of :func:`_ref`, for code outside compile/ that generates an import of a function
import_ref = _ref


def _source_fingerprint(modules) -> str:
    h = hashlib.sha256()
    for mod in sorted(modules):
        m = sys.modules[mod]
        try:
            h.update(inspect.getsource(m).encode())
        except (OSError, TypeError):
            h.update(mod.encode())
    return h.hexdigest()


class LoopPlan:
    """What codegen needs to know about one loop (built by the simulation builder)."""

    def __init__(self, index, pair_ops, particle_ops, zero_rates, hs):
        self.index = index
        self.pair_ops = pair_ops          # list of (tag, Compiled, array names, h_index)
        self.particle_ops = particle_ops  # list of (tag, Compiled, array names)
        self.zero_rates = zero_rates      # list of (field name, shape kind)
        self.hs = hs                      # distinct smoothing lengths of this loop (list of h_index)


def _identifier(name: str, what: str) -> str:
    """``name`` if it can appear in generated code (a Python identifier, not a keyword), else TypeError."""
    if not (isinstance(name, str) and name.isidentifier() and not keyword.iskeyword(name)):
        raise TypeError(f"{what} {name!r} is not a valid identifier (letters, digits and underscores, not starting "
                        f"with a digit, not a Python keyword); generated code names it, so rename it, e.g. "
                        f"{re.sub(r'[^0-9a-zA-Z_]', '_', str(name))!r}")
    return name


def label(op) -> str:
    """``term 'name' (distribution 'dist')``: how generated code and build errors name an operation."""
    return f"{op.kind.replace('_', ' ')} '{op.name}' (distribution '{getattr(op, 'distribution', '?')}')"


def generate(dim: int, periodic: tuple, kernel_cls, plans: list[LoopPlan], field_order: list[str], ops=None):
    """Return (source, module fingerprint, entry points) of the module for these loops.

    ``ops`` maps each plan item's tag to its operation (optional).  With it, every generated call
    carries a comment naming its component and distribution, and the arrays an operation only
    declares as reads are passed to it as read-only arrays: writing one fails compilation.  Each
    loop ``loop_k`` is a plain Python function that makes those read-only views and calls the
    compiled ``_loop_k``; ``PARTS['loop_k']`` lists what ``_loop_k`` calls (for build-time checks).
    """
    ops = ops or {}
    imports: dict[tuple[str, str], str] = {}

    def alias(func, what):
        key = _ref(func)
        if key not in imports:
            imports[key] = f"_{what}{len(imports)}"
        return imports[key]

    kf = alias(kernel_cls.shape, "kf")
    kdf = alias(kernel_cls.shape_derivative, "kdf")
    lines = []
    entry_points = []
    parts_meta: dict[str, list] = {}
    for plan in plans:
        name = f"loop_{plan.index}"
        meta = parts_meta[name] = []
        call = functools.partial(_call, alias, ops, meta)
        call_sym = None
        if symmetric_plan(plan):
            call_sym = tuple(functools.partial(_call, alias, ops, parts_meta.setdefault(name + v, []))
                             for v in ("_sym", "_symp", "_symb"))
        loop_lines, entry = _loop_lines(plan, dim, periodic, kernel_cls, field_order, ops, call, kf, kdf, call_sym)
        entry_points.append(entry)
        lines += loop_lines
    lines.append(f"PARTS = {parts_meta!r}")
    extra = ["from sphframe.compile.runtime import readonly as _ro, symmetric_enabled as _sym_on"]
    if any(symmetric_plan(plan) for plan in plans):
        extra += ["from sphframe.compile.runtime import serial as _serial, coloured as _coloured, threads as _threads",
                  "from sphframe.compile.colouring import colour_blocks as _colour, empty_schedule as _sched0, "
                  "row_chunks as _chunks, empty_chunks as _chunks0",
                  "from sphframe.compile.rowwise import chunk_buffers as _bufs, add_chunk_buffers as _addbufs"]
    src = module_source("sphframe.compile.codegen.generate", imports, lines, extra_imports=extra)
    modules = {mod for mod, _ in imports} | _GENERATOR_MODULES
    return src, fingerprint(src, modules), entry_points


def _loop_fields(plan: LoopPlan, field_order: list[str], ops: dict):
    """The fields a loop uses (in ``field_order``), those it writes and those it only reads."""
    fields_used: list[str] = []
    for items in (plan.pair_ops, plan.particle_ops):
        for item in items:
            for f in item[2]:
                if f not in fields_used:
                    fields_used.append(_identifier(f, "field name"))
    for f, _ in plan.zero_rates:
        if f not in fields_used:
            fields_used.append(_identifier(f, "field name"))
    fields_used.sort(key=field_order.index)
    written = {f for f, _ in plan.zero_rates}
    readonly: set[str] = set()
    for item in plan.pair_ops + plan.particle_ops:
        op = ops.get(item[0])
        writes = set(op.writes) if op is not None else set(item[2])
        written |= writes & set(item[2])
        readonly |= set(item[2]) - writes
    w_fields = [f for f in fields_used if f in written]
    r_fields = [f for f in fields_used if f in readonly]
    return fields_used, w_fields, r_fields


def _call(alias, ops: dict, meta: list, item, part, extra="", dx=None, written="F_") -> list[str]:
    """The comment and the call of one part of a plan item; records it in ``meta`` (``PARTS``).
    ``written``: the prefix of the names of the arrays it writes in the call."""
    tag, comp, arrays = item[0], item[1], item[2]
    func = getattr(comp, part)
    fn = alias(func, f"{tag}_{part}")
    op = ops.get(tag)
    writes = set(op.writes) if op is not None else set(arrays)
    names = [f"F_{f}" if f in writes else f"R_{f}" for f in arrays]
    args = [p for p in (extra, ", ".join(written + n[2:] if n.startswith("F_") else n for n in names), f"C_{tag}")
            if p]
    mod, qual = _ref(func)
    who = label(op) if op is not None else f"operation {tag}"
    meta.append({"tag": tag, "part": part, "function": f"{mod}:{qual}", "label": who, "dx": dx,
                 "arrays": names})
    return [f"# {who}: {part} {mod}:{qual}", f"{fn}({', '.join(args)})"]


def symmetric_plan(plan: LoopPlan) -> bool:
    """Whether a loop has a symmetric variant: it has pair parts, and every one provides
    ``Compiled.pair_symmetric`` (a part without it keeps the whole loop in the gather form)."""
    return bool(plan.pair_ops) and all(getattr(item[1], "pair_symmetric", None) is not None
                                       for item in plan.pair_ops)


def _loop_lines(plan: LoopPlan, dim, periodic, kernel_cls, field_order, ops, call, kf, kdf, call_sym=None):
    """The source lines of one fused loop and its entry point ``(name, fields, operation tags,
    smoothing-length indices)``.

    The compiled loop ``_loop_k`` (``PARALLEL``, a ``prange`` over the particles) converts its
    particle index to ``int64`` before the body: a ``prange`` index is unsigned in numba's parallel
    lowering, and numba would otherwise compile every part twice (once for the ``int64`` of the
    loop's first typing, once for ``uint64``).  (A serial variant for one-thread runs, which would
    skip the parallel lowering at compile time, was measured and left out: see docs/performance.md,
    "Cold start and start-up messages".)
    The entry ``loop_k`` (plain Python) makes read-only views of the fields the loop only reads and
    calls ``_loop_k``; ``loop_k_args`` returns its arguments."""
    fields_used, w_fields, r_fields = _loop_fields(plan, field_order, ops)
    optags = [item[0] for item in plan.pair_ops + plan.particle_ops]
    consts = [f"C_{t}" for t in optags] + [f"K{k}" for k in plan.hs]
    outer = ["x", "box", "nbr_start", "nbr_idx"] + [f"F_{f}" for f in fields_used] + consts
    inner = ["x", "box", "nbr_start", "nbr_idx"] + [f"F_{f}" for f in w_fields] + [f"R_{f}" for f in r_fields]
    inner += consts
    name = f"loop_{plan.index}"
    # minimum image by a multiplication with 1/L: rint(dx * (1/L)) can differ from
    # rint(dx / L) only where dx / L is within an ulp of a half-integer, i.e. for pairs
    # half a box apart (wrapped positions), which lie beyond any cut-off (L >= 2 cut-off)
    per = [d for d in range(dim) if periodic[d]] if plan.pair_ops else []
    pre = []
    for d in per:
        pre.append(f"    L{d} = box[{d}]")
        pre.append(f"    IL{d} = 1.0 / box[{d}]")
    body = _zero_rates_body(plan, dim)
    if plan.pair_ops:
        body += _pair_body(plan, dim, periodic, kernel_cls, call, kf, kdf)
    body += _particle_body(plan, call)
    if not body:
        body = ["pass"]
    # the prange index is unsigned in numba's parallel lowering; converting it to int64 first makes
    # the parts compiled for the signature the first typing gave them (else each part twice)
    lines = ["@numba.njit(**_PARALLEL)", f"def _{name}({', '.join(inner)}):"]
    lines += pre
    lines += ["    for ii in numba.prange(x.shape[0]):", "        i = np.int64(ii)"]
    lines += ["        " + s for s in body]
    lines += ["", ""]
    if call_sym is not None:
        for call_v, parallel in zip(call_sym[:2], (False, True)):
            lines += _symmetric_loop_lines(plan, dim, periodic, kernel_cls, call_v, kf, kdf, name, inner, pre,
                                           parallel)
        lines += _buffered_loop_lines(plan, dim, periodic, kernel_cls, call_sym[2], kf, kdf, name, inner, pre, ops)
    lines += _entry_lines(name, outer, w_fields, r_fields, consts, call_sym is not None,
                          _pair_written(plan, ops) if call_sym is not None else ())
    return lines, (name, fields_used, optags, list(plan.hs))


def _entry_lines(name, outer, w_fields, r_fields, consts, symmetric: bool, pair_written=()) -> list[str]:
    """The entry point ``loop_k`` (read-only views of the fields the loop only reads, then the compiled
    variant) and ``loop_k_args`` (its arguments); for a loop with symmetric variants also
    ``loop_k_symb_args`` and ``loop_k_symp_args`` (those of the compiled threaded variants, with a stand-in
    schedule and, for ``_loop_k_symb``, stand-in buffers of the ``pair_written`` fields: for compiling them)."""
    call_args = ["_ro(x)", "box", "nbr_start", "nbr_idx"] + [f"F_{f}" for f in w_fields]
    call_args += [f"_ro(F_{f})" for f in r_fields] + consts
    args = ", ".join(call_args)
    lines = [f"def {name}({', '.join(outer)}):"]
    if symmetric:  # each pair once: serial on one thread; on several per-thread buffers or coloured blocks
        lines += ["    if _sym_on():",
                  "        if _serial():",
                  f"            return _{name}_sym({args})",
                  "        if _coloured():",
                  f"            return _{name}_symp({args}, *_colour(nbr_start, nbr_idx))",
                  f"        return _{name}_symb_run({args}, _chunks(nbr_start, _threads()))"]
    lines += [f"    return _{name}({args})", "", ""]
    lines += [f"def {name}_args({', '.join(outer)}):", f"    return ({args},)", "", ""]
    if symmetric:
        stand = "".join(f", _bufs(F_{f}, 2)" for f in pair_written)
        lines += [f"def {name}_symb_args({', '.join(outer)}):", f"    return ({args}, _chunks0(){stand})", "", ""]
        lines += [f"def {name}_symp_args({', '.join(outer)}):", f"    return ({args}, *_sched0())", "", ""]
    return lines


def _zero_rates_body(plan: LoopPlan, dim: int) -> list[str]:
    """The statements that zero the rates a loop accumulates into, for particle ``i``."""
    body = []
    for f, shape in plan.zero_rates:
        if shape == "scalar":
            body.append(f"F_{f}[i] = 0.0")
        elif shape == "vector":
            body += [f"F_{f}[i, {d}] = 0.0" for d in range(dim)]
        else:
            body += [f"F_{f}[i, {a}, {b}] = 0.0" for a in range(dim) for b in range(dim)]
    return body


def _pair_body(plan: LoopPlan, dim, periodic, kernel_cls, call, kf, kdf) -> list[str]:
    """The pair operations' statements for particle ``i``: init parts, the neighbour loop, post parts."""
    body = []
    for item in plan.pair_ops:
        if item[1].init is not None:
            body += call(item, "init", "i")
    # dx as an array only for parts that did not opt in to the tuple (the array, passed to
    # a compiled call, costs a reference-counted object per call; see Compiled.dx_tuple)
    dx_array = any(not getattr(item[1], "dx_tuple", False) for item in plan.pair_ops)
    if dx_array:
        body.append(f"dx = np.empty({dim})")
    body.append("for kk in range(nbr_start[i], nbr_start[i + 1]):")
    inner_b = _neighbour_lines(plan, dim, periodic, kernel_cls, call, kf, kdf, False, dx_array)
    body += ["    " + s for s in inner_b]
    for item in plan.pair_ops:
        if item[1].post is not None:
            body += call(item, "post", "i")
    return body


def _neighbour_lines(plan: LoopPlan, dim, periodic, kernel_cls, call, kf, kdf, symmetric: bool,
                     dx_array: bool = False) -> list[str]:
    """The statements for one neighbour ``j = nbr_idx[kk]`` of ``i``, shared by the gather and the
    symmetric loops: ``dx = x_i - x_j`` (minimum image on periodic axes), ``r``, and per smoothing
    length ``W`` and ``W'/r`` and the calls of the pair parts whose support contains ``r``.

    Gather form (``symmetric`` false): ``x_i`` read as ``x[i, d]``, ``dx`` also written into the array
    ``dx`` where some part takes an array (``dx_array``), the ``pair`` parts called.  Symmetric form:
    ``j`` converted to ``int64``, ``x_i`` from the ``xi{d}`` the row loop loaded, ``dx`` a tuple, the
    ``pair_symmetric`` parts called."""
    b = ["j = np.int64(nbr_idx[kk])" if symmetric else "j = nbr_idx[kk]"]
    for d in range(dim):
        b.append(f"e{d} = xi{d} - x[j, {d}]" if symmetric else f"e{d} = x[i, {d}] - x[j, {d}]")
        if periodic[d]:
            b.append(f"e{d} -= L{d} * np.rint(e{d} * IL{d})")
        if dx_array and not symmetric:
            b.append(f"dx[{d}] = e{d}")
    b.append("dxt = (" + ", ".join(f"e{d}" for d in range(dim)) + ",)")
    b.append("r = np.sqrt(" + " + ".join(f"e{d} * e{d}" for d in range(dim)) + ")")
    for k in plan.hs:
        b.append(f"q{k} = r * K{k}[0]")
        b.append(f"if q{k} < {float(kernel_cls.q_max)!r}:")
        b.append(f"    w{k} = K{k}[1] * {kf}(q{k})")
        b.append(f"    dwr{k} = K{k}[2] * {kdf}(q{k}) / r if r > 0.0 else 0.0")
        for item in plan.pair_ops:
            if item[3] == k:
                tup = symmetric or getattr(item[1], "dx_tuple", False)
                part = "pair_symmetric" if symmetric else "pair"
                b += ["    " + s for s in call(item, part, f"i, j, {'dxt' if tup else 'dx'}, r, w{k}, dwr{k}",
                                             dx="tuple" if tup else "array")]
    return b


def _symmetric_loop_lines(plan: LoopPlan, dim, periodic, kernel_cls, call, kf, kdf, name, inner, pre,
                          parallel: bool = False) -> list[str]:
    """A symmetric variant of a loop whose pair parts all have ``pair_symmetric``: three passes over
    the particles,

    1. the rates zeroed and the ``init`` parts, for every particle;
    2. every unordered pair once: for each i, the neighbours j > i of its row of the **half** list
       (``build_neighbour_list(half=True)``, MPI: ``owned_half_list``; only j > i, so the loop does not
       test it); ``dx``, ``r``, ``W`` and ``W'/r`` are computed once per pair and each part adds the
       pair's contribution to i and to j;
    3. the ``post`` parts and the particle operations scheduled after the loop, for every particle.

    ``parallel`` false: the serial ``_loop_k_sym`` (``_JIT``), which the entry point runs on one thread.
    Each pair's contributions are bit for bit those of the gather form (the parts write each side's
    expression as the gather form computes it; negations are exact), and every particle's sum takes
    them in the gather form's order, ascending j: the j < i are added as the outer loop reaches them,
    then the j > i of i's row (rows are sorted).  So the serial form is **bit-identical** to the gather
    form (tests/unit/test_symmetric_pairs.py).

    ``parallel`` true: ``_loop_k_symp`` (``_PARALLEL``), for several threads: passes 1 and 3 in a
    ``prange`` over the particles (they write entry i only); pass 2 over the coloured blocks of rows of
    :func:`sphframe.compile.colouring.colour_blocks` (arguments ``blocks, order, colours``): colour after
    colour, the blocks of one colour in a ``prange``, which write disjoint sets of particles, so no two
    threads write one particle.  Its sums take the same terms in another order than the serial form
    (where a block's predecessor runs after it), so it agrees with it to round-off, and gives the same
    bits on any number of threads (the schedule depends on the list only).

    On MPI ranks a ghost receives contributions too; like a ghost's own gather-form sum they are
    incomplete and overwritten by the next halo exchange; an owned particle's sum has the serial terms
    (in the serial order, for the serial variant)."""
    suffix, flags = ("_symp", "_PARALLEL") if parallel else ("_sym", "_JIT")
    args = inner + (["blocks", "order", "colours"] if parallel else [])
    lines = [f"@numba.njit(**{flags})", f"def _{name}{suffix}({', '.join(args)}):"]
    lines += pre
    lines.append("    n = x.shape[0]")
    first = _zero_rates_body(plan, dim)
    for item in plan.pair_ops:
        if item[1].init is not None:
            first += call(item, "init", "i")
    last = []
    for item in plan.pair_ops:
        if item[1].post is not None:
            last += call(item, "post", "i")
    last += _particle_body(plan, call)
    each = ["    for ii in numba.prange(n):", "        i = np.int64(ii)"] if parallel else ["    for i in range(n):"]
    if first:
        lines += each + ["        " + s for s in first]
    rows = []
    for d in range(dim):
        rows.append(f"xi{d} = x[i, {d}]")
    rows.append("for kk in range(nbr_start[i], nbr_start[i + 1]):")
    rows += ["    " + s for s in _neighbour_lines(plan, dim, periodic, kernel_cls, call, kf, kdf, True)]
    if parallel:
        lines += ["    for c in range(colours.shape[0] - 1):",
                  "        for qq in numba.prange(colours[c], colours[c + 1]):",
                  "            bk = order[qq]",
                  "            for i in range(blocks[bk], blocks[bk + 1]):"]
        lines += ["                " + s for s in rows]
    else:
        lines.append("    for i in range(n):")
        lines += ["        " + s for s in rows]
    if last:
        lines += each + ["        " + s for s in last]
    lines += ["", ""]
    return lines


def _pair_written(plan, ops) -> list[str]:
    """The fields a loop's pair parts write (in the order they appear): those the buffered variant keeps a
    per-chunk copy of."""
    wp = []
    for item in plan.pair_ops:
        op = ops.get(item[0])
        writes = set(op.writes) if op is not None else set(item[2])
        wp += [f for f in item[2] if f in writes and f not in wp]
    return wp


def _buffered_loop_lines(plan, dim, periodic, kernel_cls, call, kf, kdf, name, inner, pre, ops) -> list[str]:
    """``_loop_k_symb`` (``_PARALLEL``), the symmetric variant for several threads with **per-thread
    accumulation buffers** (argument ``chunks``: the row bounds of one chunk per thread, with equal
    numbers of pairs, :func:`sphframe.compile.colouring.row_chunks`; then ``B_f``, one buffer array per
    field ``f`` the pair parts write, ``(max(nt - 1, 1),) + f.shape``, uninitialised), and
    ``_loop_k_symb_run`` (plain Python), which allocates the buffers, calls it, and adds them up:

    1. the rates zeroed and the ``init`` parts, in a ``prange`` over the particles;
    2. a ``prange`` over the chunks: chunk 0 adds its pairs' contributions (to i and to j, wherever j
       is) into the fields themselves, chunk t > 0 into ``B_f[t - 1]``, which chunk t zeroes first
       (``np.zeros`` would be a parallel region of its own per field); no two chunks write one array, so
       no two threads write one entry;
    3. ``f[i] += B_f[0][i] + ...`` (in chunk order), then the ``post`` parts and the particle operations
       (the sums of i are complete): where the loop has ``post`` parts or particle operations, a third
       ``prange`` over the particles in ``_loop_k_symb``; where it has none (most pair loops), the sums
       alone, by :func:`sphframe.compile.rowwise.add_chunk_buffers` from ``_loop_k_symb_run``: one
       function compiled once for every loop (and cached), not a ``prange`` compiled into each loop, whose
       cold compile cost about 1.4 s of CPU per loop (docs/performance.md, "Two threads at 40 000,
       session 9").  The same additions in the same order either way.

    Race-free and deterministic for a given number of chunks (the chunk bounds depend on the list and
    the thread count only), whatever the particle order.  Not bit-identical to the serial form: a
    particle's terms from the other chunks are summed in their buffer and added at the end, not in
    ascending j.  Costs one copy per extra thread of the fields the pair parts write."""
    wp = _pair_written(plan, ops)
    bufs = [f"B_{f}" for f in wp]
    lines = ["@numba.njit(**_PARALLEL)", f"def _{name}_symb({', '.join(inner + ['chunks'] + bufs)}):"]
    lines += pre
    lines += ["    n = x.shape[0]", "    nt = chunks.shape[0] - 1"]
    each = ["    for ii in numba.prange(n):", "        i = np.int64(ii)"]
    first = _zero_rates_body(plan, dim)
    for item in plan.pair_ops:
        if item[1].init is not None:
            first += call(item, "init", "i")
    if first:
        lines += each + ["        " + s for s in first]
    lines.append("    for t in numba.prange(nt):")
    lines += [f"        G_{f} = F_{f} if t == 0 else B_{f}[t - 1]" for f in wp]
    if wp:
        lines.append("        if t > 0:")
        for f in wp:
            lines += [f"            Z_{f} = G_{f}.reshape(-1)", f"            for e in range(Z_{f}.shape[0]):",
                      f"                Z_{f}[e] = 0.0"]
    lines.append("        for i in range(chunks[t], chunks[t + 1]):")
    lines += [f"            xi{d} = x[i, {d}]" for d in range(dim)]
    lines.append("            for kk in range(nbr_start[i], nbr_start[i + 1]):")
    gcall = functools.partial(call, written="G_")
    lines += ["                " + s for s in _neighbour_lines(plan, dim, periodic, kernel_cls, gcall, kf, kdf, True)]
    last = []
    for item in plan.pair_ops:
        if item[1].post is not None:
            last += call(item, "post", "i")
    last += _particle_body(plan, call)
    inside = bool(last)  # the sums in a third prange here, before the post parts; else in the runner
    if inside:
        # rows of each field and buffer as flat vectors (any per-particle shape), for the sums
        lines += [f"    V_{f} = F_{f}.reshape(n, F_{f}.size // max(n, 1))" for f in wp]
        lines += [f"    W_{f} = B_{f}.reshape(B_{f}.shape[0], n, F_{f}.size // max(n, 1))" for f in wp]
        sums = []
        for f in wp:
            sums += ["for t in range(nt - 1):", f"    for e in range(V_{f}.shape[1]):",
                     f"        V_{f}[i, e] += W_{f}[t, i, e]"]
        lines += each + ["        " + s for s in sums + last]
    lines += ["", ""]
    lines += [f"def _{name}_symb_run({', '.join(inner + ['chunks'])}):",
              "    nt = chunks.shape[0] - 1"]
    lines += [f"    B_{f} = _bufs(F_{f}, nt)" for f in wp]
    lines.append(f"    _{name}_symb({', '.join(inner + ['chunks'] + bufs)})")
    if wp and not inside:
        lines.append(f"    _addbufs(({''.join(f'F_{f}, ' for f in wp)}), ({''.join(b + ', ' for b in bufs)}), nt - 1)")
    lines += ["", ""]
    return lines


def _particle_body(plan: LoopPlan, call) -> list[str]:
    """The particle operations' statements for particle ``i`` (a particle part, or init/post parts)."""
    body = []
    for item in plan.particle_ops:
        comp = item[1]
        if comp.particle is not None:
            body += call(item, "particle", "i")
        else:  # a particle-only op given as init/post parts
            for part in ("init", "post"):
                if getattr(comp, part) is not None:
                    body += call(item, part, "i")
    return body


#: modules every generated module depends on (their source is part of its fingerprint)
_GENERATOR_MODULES = {"sphframe.compile.flags", "sphframe.compile.runtime", "sphframe.compile.colouring",
                      "sphframe.compile.rowwise"}


def module_source(generator: str, imports: dict, body: list[str], extra_imports=()) -> str:
    """The one place generated modules are assembled: a header, the shared JIT flags
    (:mod:`sphframe.compile.flags`, as ``_JIT`` and ``_PARALLEL``), each ``(module, name) -> alias``
    of ``imports`` imported by name, and ``body`` (lines).  Every compiled function in ``body``
    must be decorated ``@numba.njit(**_JIT)`` or ``@numba.njit(**_PARALLEL)``."""
    head = [
        f"# generated by {generator}; do not edit (sphframe cache clear removes it)",
        "import math",
        "import numpy as np",
        "import numba",
        "from sphframe.compile.flags import JIT as _JIT, PARALLEL as _PARALLEL",
        *extra_imports,
    ]
    for (mod, qual), al in sorted(imports.items(), key=lambda kv: kv[1]):
        head.append(f"from {mod} import {qual} as {al}")
    for line in body:
        if line.lstrip().startswith("@") and "njit" in line and "**_JIT" not in line and "**_PARALLEL" not in line:
            raise ValueError(f"{generator}: generated functions must use the shared JIT flags, got {line.strip()!r}")
    return "\n".join(head + ["", ""] + list(body)) + "\n"


def fingerprint(src: str, modules) -> str:
    """Name of the generated module of ``src`` calling into ``modules``: it changes with the source,
    with the source of any of those modules, and with the numba and sphframe versions."""
    return hashlib.sha256((src + _source_fingerprint(modules) + numba.__version__ + __version__).encode()
                          ).hexdigest()[:20]


_root: str | None = None


def _warn(msg: str) -> None:
    warnings.warn(msg, CacheWarning, stacklevel=3)


def loops_dir() -> str:
    """The folder of generated modules: ``<cache_dir()>/loops``, or a temporary folder (with a
    warning) when that cannot be created or written."""
    global _root
    if _root is None:
        d = os.path.join(cache_dir(), "loops")
        try:
            os.makedirs(d, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=d, prefix=".probe"):
                pass
            _root = d
        except OSError as exc:
            _fallback(f"cannot write the cache folder {d} ({exc.strerror or exc})")
    return _root


def _fallback(reason: str) -> str:
    global _root
    _root = tempfile.mkdtemp(prefix="sphframe-cache-")
    _warn(f"sphframe: {reason}; using the temporary cache {_root} for this process "
          f"(set SPHFRAME_CACHE_DIR to a writable folder to keep compiled loops between runs)")
    return _root


def purge_numba_cache(modname: str, d: str | None = None) -> int:
    """Remove numba's cache files (index and data) of the generated module ``modname``."""
    d = d or loops_dir()
    n = 0
    for f in glob.glob(os.path.join(d, "__pycache__", glob.escape(modname) + ".*")):
        try:
            os.remove(f)
            n += 1
        except OSError:
            pass
    return n


def _index_ok(path: str) -> bool:
    """Whether numba's cache index ``path`` unpickles (numba reads it as two pickles)."""
    try:
        with open(path, "rb") as fh:
            pickle.load(fh)
            pickle.loads(fh.read())
        return True
    except Exception:
        return False


def _write(modname: str, src: str) -> str:
    """Path of ``modname``'s file holding exactly ``src``: written once, rewritten (with a warning)
    when the file on disk differs from the source it should hold."""
    d = loops_dir()
    path = os.path.join(d, modname + ".py")
    try:
        with open(path, encoding="utf-8") as fh:
            old = fh.read()
    except FileNotFoundError:
        old = None
    except (OSError, UnicodeDecodeError):
        old = ""
    if old == src:
        bad = [f for f in glob.glob(os.path.join(d, "__pycache__", glob.escape(modname) + ".*.nbi"))
               if not _index_ok(f)]
        if bad:
            purge_numba_cache(modname, d)
            _warn(f"sphframe: numba's cache of {modname} was unreadable; removed it (it is compiled again)")
        return path
    if old is not None:
        _warn(f"sphframe: the cached {path} did not match its source (corrupted or foreign); regenerated it")
        purge_numba_cache(modname, d)
    tmp = f"{path}.{os.getpid()}.tmp"
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(src)
        os.replace(tmp, path)  # atomic: concurrent builders never see half a file
    except OSError as exc:
        d = _fallback(f"cannot write {path} ({exc.strerror or exc})")
        path = os.path.join(d, modname + ".py")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(src)
    return path


def load(src: str, fp: str, prefix: str = "sphframe_loops"):
    """Import the generated module ``<prefix>_<fp>`` holding ``src`` (written to the cache once;
    verified against ``src`` on every load and regenerated when it differs)."""
    modname = f"{prefix}_{fp}"
    if modname in sys.modules:
        return sys.modules[modname]
    with _lock:
        path = _write(modname, src)
        spec = importlib.util.spec_from_file_location(modname, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[modname] = mod
        try:
            spec.loader.exec_module(mod)
        except BaseException:
            del sys.modules[modname]
            raise
        for obj in list(vars(mod).values()):
            _guard_numba_cache(obj, modname)
    return mod


def _guard_numba_cache(dispatcher, modname: str) -> None:
    """Make an unreadable numba cache entry of a generated function a cache miss (with a warning
    and the module's numba files removed) instead of an exception at its first call."""
    cache = getattr(dispatcher, "_cache", None)
    original = getattr(cache, "load_overload", None)
    if original is None or getattr(original, "_sphframe_guard", False):
        return

    def load_overload(*args, **kw):
        try:
            return original(*args, **kw)
        except Exception as exc:  # noqa: BLE001 - a corrupt file (UnpicklingError, EOFError, ...)
            purge_numba_cache(modname)
            _warn(f"sphframe: numba's cache of {modname} was unreadable ({type(exc).__name__}); removed it "
                  f"(it is compiled again)")
            return None

    load_overload._sphframe_guard = True
    cache.load_overload = load_overload


_elementwise: dict = {}


def elementwise(func, n_arrays: int, constants: bool):
    """A cached njit function ``apply(a0, ..., c)`` that maps a module-level njit scalar function
    ``func(a0[k], ..., [c])`` over 1-D float arrays and returns the results as a new array.

    Passing ``func`` as an argument to one generic njit function would compile it anew in every
    process (a dispatcher's numba type is process-specific, so its on-disk cache never hits); a small
    generated module that imports ``func`` by name is cached like the fused loops.  Used for
    the NumPy conveniences of kernels and equations of state (``Kernel.w``, ``EquationOfState.p_of``,
    ...), which solid walls call every step.  Raises ``TypeError`` if ``func`` is not importable by name.
    """
    key = (func, n_arrays, constants)
    fn = _elementwise.get(key)
    if fn is not None:
        return fn
    mod, qual = _ref(func)
    names = [f"a{k}" for k in range(n_arrays)]
    args = ", ".join(names + (["c"] if constants else []))
    call = ", ".join([f"{a}[k]" for a in names] + (["c"] if constants else []))
    body = [
        "@numba.njit(**_JIT)",
        f"def apply({args}):",
        "    out = np.empty(a0.shape[0])",
        "    for k in range(a0.shape[0]):",
        f"        out[k] = _f({call})",
        "    return out",
    ]
    fn = generated("sphframe.compile.codegen.elementwise", {(mod, qual): "_f"}, body, "sphframe_elem").apply
    _elementwise[key] = fn
    return fn


def generated(generator: str, imports: dict, body: list[str], prefix: str):
    """Assemble (:func:`module_source`), write and import a generated module: the one entry point
    for code generated outside the fused loops (elementwise maps, wall sums).  ``imports`` maps
    ``(module, name)`` to the alias ``body`` uses."""
    src = module_source(generator, imports, body)
    return load(src, fingerprint(src, {m for m, _ in imports} | _GENERATOR_MODULES), prefix=prefix)
