"""Fuse the selected operations into numba loops, through generated modules cached on disk.

Numba cannot cache a closure that captures other compiled functions across processes (numba issue
#6264), so composing closures would recompile every run.  Instead, for each composition we write a
small Python module into the cache folder.  It imports each operation's module-level njit
functions by name and defines one ``@njit(parallel=True, cache=True)`` function per loop.  The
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
"""
from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import threading

import numba

from .. import __version__
from .flags import PARALLEL, cache_dir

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


def generate(dim: int, periodic: tuple, kernel_cls, plans: list[LoopPlan], field_order: list[str]):
    """Return (source, module fingerprint, imports) of the module for these loops."""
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
    for plan in plans:
        fields_used: list[str] = []
        for items in (plan.pair_ops, plan.particle_ops):
            for item in items:
                for f in item[2]:
                    if f not in fields_used:
                        fields_used.append(f)
        for f, _ in plan.zero_rates:
            if f not in fields_used:
                fields_used.append(f)
        fields_used.sort(key=field_order.index)
        args = ["x", "box", "nbr_start", "nbr_idx"] + [f"F_{f}" for f in fields_used]
        args += [f"C_{item[0]}" for item in plan.pair_ops + plan.particle_ops]
        args += [f"K{k}" for k in plan.hs]
        name = f"loop_{plan.index}"
        entry_points.append((name, fields_used, [item[0] for item in plan.pair_ops + plan.particle_ops], list(plan.hs)))
        lines.append(f"@numba.njit(**_FLAGS)")
        lines.append(f"def {name}({', '.join(args)}):")
        lines.append("    n = x.shape[0]")
        if plan.pair_ops:
            # minimum image by a multiplication with 1/L: rint(dx * (1/L)) can differ from
            # rint(dx / L) only where dx / L is within an ulp of a half-integer, i.e. for pairs
            # half a box apart (wrapped positions), which lie beyond any cut-off (L >= 2 cut-off)
            for d in range(dim):
                if periodic[d]:
                    lines.append(f"    L{d} = box[{d}]")
                    lines.append(f"    IL{d} = 1.0 / box[{d}]")
        lines.append("    for i in numba.prange(n):")
        body = []
        for f, shape in plan.zero_rates:
            if shape == "scalar":
                body.append(f"F_{f}[i] = 0.0")
            elif shape == "vector":
                body += [f"F_{f}[i, {d}] = 0.0" for d in range(dim)]
            else:
                body += [f"F_{f}[i, {a}, {b}] = 0.0" for a in range(dim) for b in range(dim)]

        def call(item, part, extra=""):
            tag, comp, arrays = item[0], item[1], item[2]
            fn = alias(getattr(comp, part), f"{tag}_{part}")
            arr = ", ".join(f"F_{f}" for f in arrays)
            parts = [p for p in (extra, arr, f"C_{tag}") if p]
            return f"{fn}({', '.join(parts)})"

        if plan.pair_ops:
            for item in plan.pair_ops:
                if item[1].init is not None:
                    body.append(call(item, "init", "i"))
            # dx as an array only for parts that did not opt in to the tuple (the array, passed to
            # a compiled call, costs a reference-counted object per call; see Compiled.dx_tuple)
            dx_array = any(not getattr(item[1], "dx_tuple", False) for item in plan.pair_ops)
            if dx_array:
                body.append(f"dx = np.empty({dim})")
            body.append("for kk in range(nbr_start[i], nbr_start[i + 1]):")
            inner = ["j = nbr_idx[kk]"]
            for d in range(dim):
                inner.append(f"e{d} = x[i, {d}] - x[j, {d}]")
                if periodic[d]:
                    inner.append(f"e{d} -= L{d} * np.rint(e{d} * IL{d})")
                if dx_array:
                    inner.append(f"dx[{d}] = e{d}")
            inner.append("dxt = (" + ", ".join(f"e{d}" for d in range(dim)) + ",)")
            inner.append("r = np.sqrt(" + " + ".join(f"e{d} * e{d}" for d in range(dim)) + ")")
            for k in plan.hs:
                inner.append(f"q{k} = r * K{k}[0]")
                inner.append(f"if q{k} < {float(kernel_cls.q_max)!r}:")
                inner.append(f"    w{k} = K{k}[1] * {kf}(q{k})")
                inner.append(f"    dwr{k} = K{k}[2] * {kdf}(q{k}) / r if r > 0.0 else 0.0")
                for item in plan.pair_ops:
                    if item[3] == k:
                        dxn = "dxt" if getattr(item[1], "dx_tuple", False) else "dx"
                        inner.append("    " + call(item, "pair", f"i, j, {dxn}, r, w{k}, dwr{k}"))
            body += inner[:0]
            body += ["    " + s for s in inner]
            for item in plan.pair_ops:
                if item[1].post is not None:
                    body.append(call(item, "post", "i"))
        for item in plan.particle_ops:
            comp = item[1]
            if comp.particle is not None:
                body.append(call(item, "particle", "i"))
            else:  # a particle-only op given as init/post parts
                for part in ("init", "post"):
                    if getattr(comp, part) is not None:
                        body.append(call(item, part, "i"))
        if not body:
            body = ["pass"]
        lines += ["        " + s for s in body]
        lines.append("")
    head = [
        "# generated by sphframe.compile.codegen; do not edit",
        "import numpy as np",
        "import numba",
        "from sphframe.compile.flags import PARALLEL as _FLAGS",
    ]
    for (mod, qual), al in sorted(imports.items(), key=lambda kv: kv[1]):
        head.append(f"from {mod} import {qual} as {al}")
    src = "\n".join(head + [""] + lines) + "\n"
    modules = {mod for mod, _ in imports} | {__name__.rsplit(".", 1)[0] + ".flags"}
    return src, fingerprint(src, modules), entry_points


def fingerprint(src: str, modules) -> str:
    """Name of the generated module of ``src`` calling into ``modules``: it changes with the source,
    with the source of any of those modules, and with the numba and sphframe versions."""
    return hashlib.sha256((src + _source_fingerprint(modules) + numba.__version__ + __version__).encode()
                          ).hexdigest()[:20]


def load(src: str, fp: str, prefix: str = "sphframe_loops"):
    """Write (once) and import the generated module ``<prefix>_<fp>``."""
    modname = f"{prefix}_{fp}"
    if modname in sys.modules:
        return sys.modules[modname]
    d = os.path.join(cache_dir(), "loops")
    path = os.path.join(d, modname + ".py")
    with _lock:
        os.makedirs(d, exist_ok=True)
        if not os.path.exists(path):
            tmp = f"{path}.{os.getpid()}.tmp"
            with open(tmp, "w") as fh:
                fh.write(src)
            os.replace(tmp, path)  # atomic: concurrent builders never see half a file
        spec = importlib.util.spec_from_file_location(modname, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[modname] = mod
        spec.loader.exec_module(mod)
    return mod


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
    src = "\n".join([
        "# generated by sphframe.compile.codegen.elementwise; do not edit",
        "import numpy as np",
        "from numba import njit",
        f"from {mod} import {qual} as _f",
        "",
        "",
        "@njit(cache=True)",
        f"def apply({args}):",
        "    out = np.empty(a0.shape[0])",
        "    for k in range(a0.shape[0]):",
        f"        out[k] = _f({call})",
        "    return out",
        "",
    ])
    fn = load(src, fingerprint(src, {mod}), prefix="sphframe_elem").apply
    _elementwise[key] = fn
    return fn
