"""The symmetric pair evaluation (each pair i < j once, contributions to both) against the gather form.

Every built-in term that provides ``Compiled.pair_symmetric`` is run on a random 2D particle cloud
(periodic in x, so that minimum images enter) through both compiled variants of the same generated
loop (:func:`sphframe.testing.evaluate_op` with ``form="gather"`` / ``"symmetric"``); the results
must agree to 1e-12 of each field's largest value: the two forms add the same pair contributions in
another order.  Also: a loop with one part that has no symmetric form stays in the gather form, and
the entry point runs a threaded symmetric form (tests/unit/test_threaded_symmetric.py) on more than
one thread.

In fact the two forms agree bit for bit (asserted too): each side of a pair gets the expression the
gather form computes for it (negations are exact in floating point), and the sum of every particle
takes its neighbours in ascending order in both forms (the rows of the lists are sorted; the symmetric
loop adds a particle's j < i when the outer loop reaches them, then the j > i of its own row).
"""
from __future__ import annotations

import numba
import numpy as np
import pytest

from sphframe.compile import codegen, runtime
from sphframe.components.base import Compiled, Params
from sphframe.components.term import Term
from sphframe.fields import CORE_FIELDS
from sphframe.registry import default_registry
from sphframe.testing import evaluate_op, make_context

REG = default_registry()
RTOL = 1e-12
N = 160

#: every built-in term (variant) with a symmetric pair form
VARIANTS = [
    ("summation_density", {}),
    ("continuity_density", {}),
    ("pressure_gradient", {}),
    ("pressure_gradient", {"work": True}),
    ("morris_viscosity", {"nu": 0.1}),
    ("monaghan_artificial_viscosity", {}),
    ("monaghan_artificial_viscosity", {"heating": True}),
    ("vdw_cohesion", {"smoothing_length": 0.12}),
    ("velocity_gradient", {}),
    ("velocity_gradient", {"form": "m_over_rho_i"}),
    ("stress_divergence", {}),
    ("stress_divergence", {"energy": False}),
    ("heat_flux", {"conductivity": 2.0}),
    ("heat_flux_divergence", {}),
    ("brookshaw_heat_conduction", {"conductivity": 2.0}),
    ("artificial_stress_force", {"dp": 0.05}),
    ("artificial_stress_force", {"dp": 0.05, "work": "dissipative"}),
    ("artificial_stress_force", {"dp": 0.05, "work": "none"}),
]


def _cloud(op, rng):
    dim = 2
    specs = dict(CORE_FIELDS)
    for fs in op.new_fields:
        specs[fs.name] = fs
    f = {"x": rng.uniform(0.0, 1.0, (N, dim))}
    for name in dict.fromkeys(op.arrays):
        shape = specs[name].array_shape(N, dim)
        if name in ("m", "rho", "c", "T", "U"):
            f[name] = rng.uniform(0.5, 1.5, shape)
        else:
            f[name] = rng.normal(0.0, 1.0, shape)
    return f


def _ctx():
    K = REG.get("kernel", "quintic_spline")
    kernel = K(K.Params(support=0.18))
    return make_context(kernel, 2, bounds=[(0.0, 1.0), (0.0, 1.0)], periodic=(True, False), dp=0.05)


@pytest.mark.parametrize("name,params", VARIANTS, ids=[f"{n}-{'-'.join(f'{k}={v}' for k, v in p.items())}"
                                                      for n, p in VARIANTS])
def test_symmetric_form_agrees_with_gather(name, params):
    ctx = _ctx()
    T = REG.get("term", name)
    op = T(T.Params.model_validate(params), ctx)
    assert op.compiled().pair_symmetric is not None
    fields = _cloud(op, np.random.default_rng(7))
    out = {}
    for form in ("gather", "symmetric"):
        f = {k: v.copy() for k, v in fields.items()}
        evaluate_op(op, f, ctx, form=form)
        out[form] = f
    checked = 0
    for w in op.writes:
        g, s = out["gather"][w], out["symmetric"][w]
        scale = np.max(np.abs(g))
        assert np.all(np.isfinite(g)) and scale > 0, w
        np.testing.assert_allclose(s, g, rtol=RTOL, atol=RTOL * scale, err_msg=f"{name} {params}: {w}")
        # and bit for bit: each side's expression is the gather form's (negations are exact) and
        # every particle's sum takes its neighbours in ascending order in both forms
        assert np.array_equal(s, g), f"{name} {params}: {w} differs by {np.max(np.abs(s - g))}"
        assert not np.array_equal(s, fields[w]), w  # the loop really wrote it
        checked += 1
    assert checked == len(op.writes)


# -- a part without a symmetric form keeps its loop in the gather form --------------------------------
@numba.njit(cache=True)
def _plain_pair(i, j, dx, r, w, dwr, m, drhodt, c):
    drhodt[i] += m[j] * w * (1.0 + dx[0])  # not antisymmetric: no symmetric form possible


class _PlainTerm(Term):
    """A third-party style term with only a gather-form pair part: drho_i/dt = sum_j m_j W_ij (1 + dx_0)."""

    name = "plain_test_term"
    category = "density"
    reference = "test"
    Params = Params
    reads = ("m",)
    writes = ("drhodt",)

    def compiled(self) -> Compiled:
        return Compiled(pair=_plain_pair, dx_tuple=True)


def _plan(*ops):
    items = [(f"o{k}", op.compiled(), op.arrays, 0) for k, op in enumerate(ops)]
    return codegen.LoopPlan(0, items, [], [("drhodt", "scalar")], [0])


def test_a_part_without_symmetric_form_keeps_the_gather_form():
    ctx = _ctx()
    plain = _PlainTerm(Params(), ctx)
    cont = REG.get("term", "continuity_density")(Params(), ctx)
    assert not codegen.symmetric_plan(_plan(plain, cont))
    assert codegen.symmetric_plan(_plan(cont))
    src, _, _ = codegen.generate(2, (True, False), type(ctx.kernel), [_plan(plain, cont)], ["x", "m", "v", "drhodt"])
    assert "_loop_0_sym" not in src and "_sym_on" not in src.split("def loop_0(")[1]
    src, _, _ = codegen.generate(2, (True, False), type(ctx.kernel), [_plan(cont)], ["x", "m", "v", "drhodt"])
    assert "def _loop_0_sym(" in src and "pair_symmetric" in src
    # and the plain term runs (gather form) through the same harness, against a direct sum
    f = _cloud(plain, np.random.default_rng(3))
    evaluate_op(plain, f, ctx)
    x, m = _cloud(plain, np.random.default_rng(3))["x"], f["m"]
    dx = x[:, None, :] - x[None, :, :]
    dx[:, :, 0] -= np.rint(dx[:, :, 0])
    r = np.linalg.norm(dx, axis=2)
    mask = (r < ctx.kernel.support) & ~np.eye(N, dtype=bool)
    W = np.where(mask, ctx.kernel.w(np.where(mask, r, 1.0), 2), 0.0)
    ref = (m[None, :] * W * (1.0 + dx[:, :, 0])).sum(axis=1)
    np.testing.assert_allclose(f["drhodt"], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_symmetric_form_serial_on_one_thread_coloured_on_threads(monkeypatch):
    """The entry point runs the serial symmetric form on one thread and a threaded one on several
    (runtime.serial); SPHFRAME_SYMMETRIC=0 (runtime.SYMMETRIC) turns both off, and
    SPHFRAME_SYMMETRIC_THREADS=0 the threaded one (the gather form on threads, on full lists)."""
    monkeypatch.setattr(runtime, "_pinned", None)
    monkeypatch.setattr(runtime, "_get_num_threads", lambda: 1)
    assert runtime.symmetric_enabled() and runtime.serial()
    monkeypatch.setattr(runtime, "_get_num_threads", lambda: 2)
    assert runtime.symmetric_enabled() and not runtime.serial()
    monkeypatch.setattr(runtime, "SYMMETRIC_THREADS", False)
    assert not runtime.symmetric_enabled()
    monkeypatch.setattr(runtime, "_get_num_threads", lambda: 1)
    assert runtime.symmetric_enabled()
    monkeypatch.setattr(runtime, "SYMMETRIC", False)
    assert not runtime.symmetric_enabled()


@pytest.mark.parametrize("dim,periodic", [(2, (True, False)), (3, (False, True, True))])
def test_half_list_is_the_upper_part_of_the_full_list(dim, periodic):
    """build_neighbour_list(half=True): row i holds exactly the j > i of the full list's row i, in order."""
    from sphframe.neighbours.cell_list import build_neighbour_list

    rng = np.random.default_rng(11 + dim)
    x = rng.uniform(0.0, 1.0, (700, dim))
    lo, hi, pm = np.zeros(dim), np.ones(dim), np.array(periodic)
    start, idx = build_neighbour_list(x, 0.13, lo, hi, pm)
    hs, hidx = build_neighbour_list(x, 0.13, lo, hi, pm, half=True)
    assert hs.shape == start.shape and 0 < hs[-1] and 2 * hs[-1] == start[-1]
    for i in range(len(x)):
        row = idx[start[i]:start[i + 1]]
        np.testing.assert_array_equal(hidx[hs[i]:hs[i + 1]], row[row > i])


_THREADS_PROBE = r"""
import json, sys
import numpy as np
from sphframe.scenario.build import build_from_file
path, sets, steps = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
out, used = {}, {}
for t, rep in ((1, 0), (2, 0), (2, 1)):
    sim = build_from_file(path, sets + [f"run.threads={t}"])
    sim.run(max_steps=steps)
    out[t, rep] = {k: a.copy() for k, a in sim.fields.items() if a.dtype.kind == "f"}
    mods = [sys.modules[lp.function.__module__] for lp in sim.loops if lp.is_pair]
    names = [lp.function.__name__ for lp in sim.loops if lp.is_pair]
    used[t] = [[len(getattr(m, "_" + n + v).signatures) > 0 for v in ("_sym", "_symb", "")]
               for m, n in zip(mods, names)]
rel, same = {}, {}
for k in out[1, 0]:
    a, b = out[1, 0][k], out[2, 0][k]
    scale = float(np.max(np.abs(a))) or 1.0
    rel[k] = float(np.max(np.abs(a - b))) / scale
    same[k] = bool(np.array_equal(b, out[2, 1][k]))
print(json.dumps({"rel": rel, "used": used, "same": same}))
"""


def _two_threads(path, sets, steps):
    import json
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    r = subprocess.run([sys.executable, "-c", _THREADS_PROBE, str(path), json.dumps(sets), str(steps)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def _check_threads(res, tol):
    # one thread: the serial symmetric variants ran; two threads: the ones with per-thread buffers, and
    # never the gather form (whose full lists the run did not build)
    assert all(sym for sym, _, _ in res["used"]["1"]), res["used"]
    assert all(symb and not gather for _, symb, gather in res["used"]["2"]), res["used"]
    bad = {k: v for k, v in res["rel"].items() if not v <= tol}
    assert not bad, bad
    # the threaded loop adds a particle's terms from the second thread's rows in a buffer, summed at the end
    # (not bit-identical to the serial loop), so the fields differ at round-off, and the dynamics spread it
    assert any(v > 0.0 for v in res["rel"].values()), res["rel"]
    # race-free: two runs on two threads give the same bits
    assert all(res["same"].values()), res["same"]


def test_two_threads_agree_with_one_thread_at_round_off(tg_small):
    """Taylor-Green, 30 steps: one thread (serial symmetric loops) against two threads (the symmetric
    loops with per-thread buffers): every field within 1e-11 of its largest value; two 2-thread runs
    bit-identical."""
    _check_threads(_two_threads(tg_small, [], 30), 1e-11)


@pytest.mark.slow
def test_two_threads_agree_with_one_thread_drop():
    """The drop formation in miniature (all of its symmetric terms, two cut-offs), 30 steps."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scenarios" / "drop_formation.yaml"
    sets = ["particles.0.initial_condition.n_per_side=16", "particles.0.initial_condition.side=11.25"]
    _check_threads(_two_threads(path, sets, 30), 1e-9)


def test_contract_check_of_the_symmetric_form():
    """sphframe.testing.check_symmetric_form (for plugin authors): applies to a term with a symmetric
    form (composite: navier_stokes_stress, in 2D and 3D) and passes; does not apply to one without."""
    from sphframe.testing import check_symmetric_form

    assert check_symmetric_form(REG.get("term", "navier_stokes_stress"), {"shear_viscosity": 1.0}, dims=(2, 3))
    assert not check_symmetric_form(_PlainTerm, {}, dims=(2,))


# -- the artificial-stress factor is skipped where R_i + R_j = 0: bit for bit the formula with pow ---------
@numba.njit(cache=True)
def _force_pow(i, j, dx, r, w, dwr, m, R, v, dvdt, dUdt, c):
    # artificial_stress_force's reversible pair part as written before the skip (pow for every pair)
    f = (w * c[0]) ** c[1]
    d = len(dx)
    work = 0.0
    for a in range(d):
        acc = 0.0
        va = v[i, a] - v[j, a]
        for b in range(d):
            B = (R[i, a, b] + R[j, a, b]) * f
            gb = dwr * dx[b]
            acc += B * gb
            work += B * va * gb
        dvdt[i, a] += m[j] * acc
    dUdt[i] -= 0.5 * m[j] * work


@numba.njit(cache=True)
def _force_dissipative_pow(i, j, dx, r, w, dwr, m, R, v, dvdt, dUdt, c):
    f = (w * c[0]) ** c[1]
    d = len(dx)
    work = 0.0
    for a in range(d):
        va = v[i, a] - v[j, a]
        for b in range(d):
            work += (R[i, a, b] + R[j, a, b]) * f * va * dwr * dx[b]
    if work > 0.0:
        return
    for a in range(d):
        acc = 0.0
        for b in range(d):
            acc += (R[i, a, b] + R[j, a, b]) * f * dwr * dx[b]
        dvdt[i, a] += m[j] * acc
    dUdt[i] -= 0.5 * m[j] * work


@pytest.mark.parametrize("work,ref", [("reversible", _force_pow), ("dissipative", _force_dissipative_pow)])
def test_artificial_stress_factor_skip_is_exact(work, ref):
    """Where R_i + R_j is zero in every entry the pair factor (W/W(dp))^n is not computed; with 70 %
    of the particles at R = 0 (signed zeros included) the results equal those of the formula with the
    pow for every pair, bit for bit, sign bits included."""
    from sphframe.builtin.terms.artificial_stress import ArtificialStressForce

    ctx = _ctx()
    op = ArtificialStressForce(ArtificialStressForce.Params(dp=0.05, work=work), ctx)
    rng = np.random.default_rng(5)
    f = _cloud(op, rng)
    zero = rng.uniform(size=N) < 0.7
    f["R"][zero] = 0.0
    f["R"][zero & (rng.uniform(size=N) < 0.5), 0, 1] = -0.0
    comp = op.compiled()
    plain = Compiled(pair=ref, constants=comp.constants, dx_tuple=True)

    class _Ref(ArtificialStressForce):
        def compiled(self):
            return plain

    out = {}
    for name, o, form in (("skip-gather", op, "gather"), ("skip-symmetric", op, "symmetric"),
                          ("pow", _Ref(op.params, ctx), None)):
        g = {k: v.copy() for k, v in f.items()}
        evaluate_op(o, g, ctx, form=form)
        out[name] = g
    for w in ("dvdt", "dUdt"):
        assert np.abs(out["pow"][w]).max() > 0
        for name in ("skip-gather", "skip-symmetric"):
            assert np.array_equal(out[name][w], out["pow"][w]), (name, w)
            assert np.array_equal(np.signbit(out[name][w]), np.signbit(out["pow"][w])), (name, w)
