"""Build-time checks of the compiled parts: a plugin's mistake is named before the first step.

:func:`compile_loops` (called when a simulation is built, and by ``sphframe validate --compile``)

1. checks every compiled function of every operation (:func:`check_parts`): a numba dispatcher,
   taking the number of arguments the fused loop passes -- before numba sees it;
2. compiles each fused loop for the argument types of the built simulation (read-only arrays for
   the fields a loop only reads, see :func:`sphframe.compile.codegen.generate`);
3. when a loop fails to compile, compiles each part it calls on its own with the types the loop
   gives it, and raises one :class:`~sphframe.errors.ScenarioError` naming the component, its
   distribution, ``module:function``, the expected signature and numba's first message.
"""
from __future__ import annotations

import importlib
import inspect
import sys
import time
import warnings

import numba
import numpy as np

from ..errors import ScenarioError
from ..neighbours.cell_list import INDEX_DTYPE
from . import codegen
from . import progress
from . import runtime

#: the arguments the fused loop passes to each part (then the operation's arrays, then ``c``)
LEADING = {"pair": ("i", "j", "dx", "r", "w", "dwr"), "init": ("i",), "post": ("i",), "particle": ("i",),
           "pair_symmetric": ("i", "j", "dx", "r", "w", "dwr")}


def expected_signature(part: str, arrays) -> str:
    """``pair(i, j, dx, r, w, dwr, rho, p, dvdt, c)``: how the fused loop calls a part."""
    return f"{part}({', '.join(LEADING[part] + tuple(arrays) + ('c',))})"


def _path(sim, op) -> str | None:
    """The YAML path of the component ``op`` belongs to."""
    if op is sim.eos or (sim.eos is not None and type(op) in {type(p) for p in sim.eos.parts()}):
        return "equation_of_state"
    for k, t in enumerate(sim.terms):
        if t is op or type(op) in {type(p) for p in t.parts()}:
            return f"terms[{k}]"
    return None


def _fail(sim, op, part, func, message, source=None):
    ref = _name(func)
    raise ScenarioError(f"{codegen.label(op)}: its {part} function {ref} {message}; the fused loop calls it as "
                        f"{expected_signature(part, op.arrays)} (arrays: the declared reads, then the writes)",
                        path=_path(sim, op), source=source)


def _name(func) -> str:
    py = getattr(func, "py_func", func)
    return f"{getattr(py, '__module__', '?')}:{getattr(py, '__qualname__', repr(py))}"


def check_parts(sim, source: str | None = None) -> None:
    """Every compiled function of every operation is a numba dispatcher with the right arity."""
    nojit = bool(numba.config.DISABLE_JIT)  # NUMBA_DISABLE_JIT=1: njit returns the Python function
    for op in sim.ops:
        for part, func in op.compiled().functions().items():
            py = getattr(func, "py_func", func if nojit else None)
            if py is None or not (nojit or hasattr(func, "compile")):
                _fail(sim, op, part, func, "is not a numba.njit function (decorate it with "
                      "@numba.njit(**sphframe.compile.flags.JIT) at the top level of its module)", source)
            want = len(LEADING[part]) + len(op.arrays) + 1
            try:
                params = list(inspect.signature(py).parameters.values())
            except (TypeError, ValueError):
                continue
            if any(p.kind in (p.VAR_POSITIONAL,) for p in params):
                continue
            positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
            required = [p for p in positional if p.default is p.empty]
            if not (len(required) <= want <= len(positional)):
                got = ", ".join(p.name for p in positional)
                _fail(sim, op, part, func, f"takes {len(positional)} arguments ({got}) but is called with {want}",
                      source)


def _variant(sim, module, name: str) -> str:
    """The compiled variant of loop ``name`` the run will call, where the loop has symmetric variants
    (each pair once; :func:`sphframe.compile.runtime.symmetric_enabled`): ``name_sym`` on one thread,
    ``name_symb`` (per-thread buffers) or ``name_symp`` (coloured blocks) on several; else ``name`` (the
    gather form); only that one is compiled at build time."""
    threads = sim.threads() if callable(getattr(sim, "threads", None)) else numba.get_num_threads()
    if runtime.SYMMETRIC and hasattr(module, f"_{name}_sym"):
        if threads == 1:
            return name + "_sym"
        if runtime.SYMMETRIC_THREADS:
            return name + ("_symp" if runtime.coloured() else "_symb")
    return name


def _loop_args(sim, lp):
    f = sim.fields
    start, idx = np.zeros(sim.n + 1, np.int64), np.zeros(0, INDEX_DTYPE)  # the dtypes of the run's lists
    return (f["x"], sim._box, start, idx, *[f[k] for k in lp.field_names], *lp.const_args)


def _first_line(exc) -> str:
    text = str(exc).strip()
    lines = [s.strip() for s in text.splitlines() if s.strip()]
    keep = [s for s in lines if not s.startswith(("Failed in", "During:", "File ", "^", "- Resolution failure"))]
    msg = " ".join((keep or lines or [type(exc).__name__])[:3])
    return msg[:600]


def _part_types(meta, types, dim):
    dx = numba.types.UniTuple(numba.float64, dim) if meta["dx"] == "tuple" else numba.float64[::1]
    pair = (numba.int64, numba.int64, dx, numba.float64, numba.float64, numba.float64)
    lead = {"pair": pair, "pair_symmetric": pair}.get(meta["part"], (numba.int64,))
    return lead + tuple(types[a] for a in meta["arrays"]) + (types[f"C_{meta['tag']}"],)


def _op_of(sim, ref):
    for op in sim.ops:
        for part, func in op.compiled().functions().items():
            if _name(func) == ref:
                return op
    return None


def _attribute(sim, module, name, args, exc, source=None):
    """Find the part that makes loop ``name`` fail to compile; raise a ScenarioError naming it."""
    jit = getattr(module, "_" + name)
    types = dict(zip(inspect.signature(jit.py_func).parameters, (numba.typeof(a) for a in args)))
    for meta in module.PARTS[name]:
        mod, qual = meta["function"].split(":")
        func = getattr(importlib.import_module(mod), qual)
        try:
            func.compile(_part_types(meta, types, sim.dim))
        except Exception as part_exc:  # noqa: BLE001 - any failure of a plugin's code is reported
            op = _op_of(sim, meta["function"])
            msg = _first_line(part_exc)
            hint = ""
            if "readonly" in msg:
                hint = (" -- it writes a field it declares only as a read; declare the field in 'writes' (or stop "
                        "writing it)")
            if op is None:
                raise ScenarioError(f"{meta['label']}: {meta['function']} does not compile: {msg}{hint}",
                                    source=source) from None
            _fail(sim, op, meta["part"], func, f"does not compile{hint}: {msg}", source)
    raise ScenarioError(f"the fused loop {name} does not compile (its parts compile on their own): "
                        f"{_first_line(exc)}; the generated source is sim.loop_source",
                        source=source) from None


def compile_loops(sim, source: str | None = None) -> None:
    """Check the parts, then compile every fused loop of ``sim`` for its argument types; a failure is
    a ScenarioError (``source``: the scenario file, named in it).  The installed progress reporter
    (:func:`sphframe.compile.progress.reporting`) is told how many loops must really be compiled
    (those numba's cache does not hold) before, and the time it took after."""
    check_parts(sim, source)
    progress.clock()  # from here on the run statistics can leave compile time out
    if numba.config.DISABLE_JIT:  # debugging in Python: nothing to compile
        return
    jobs = []
    for lp in sim.loops:
        fn = lp.function
        module = sys.modules.get(getattr(fn, "__module__", ""))
        if module is None or not hasattr(module, fn.__name__ + "_args"):
            continue  # not a generated entry point (a test's stand-in)
        name = _variant(sim, module, fn.__name__)
        jobs.append((lp, module, fn, getattr(module, "_" + name), name))
    rep = progress.reporter()
    n_pending = progress.pending([j[3] for j in jobs]) if rep is not None else 0
    if rep is not None:
        rep.loops(sim, n_pending, len(jobs))
    t0 = time.perf_counter()
    for lp, module, fn, jit, name in jobs:
        args = getattr(module, name + "_args", getattr(module, fn.__name__ + "_args"))(*_loop_args(sim, lp))
        sig = tuple(numba.typeof(a) for a in args)
        try:
            jit.compile(sig)
        except numba.core.errors.NumbaError as exc:
            _attribute(sim, module, name, args, exc, source)
        except Exception as exc:  # noqa: BLE001 - e.g. numba's cache files could not be saved: drop them, again
            removed = codegen.purge_numba_cache(module.__name__)
            warnings.warn(f"sphframe: compiling {module.__name__} failed ({type(exc).__name__}: "
                          f"{str(exc)[:200]}); removed its numba cache ({removed} files) and compiled it again",
                          codegen.CacheWarning, stacklevel=2)
            try:
                jit.compile(sig)
            except numba.core.errors.NumbaError as exc2:
                _attribute(sim, module, name, args, exc2, source)
    if rep is not None:
        rep.loops_done(sim, n_pending, time.perf_counter() - t0)
