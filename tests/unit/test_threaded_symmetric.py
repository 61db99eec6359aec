"""The threaded symmetric pair loops (per-thread buffers ``_loop_k_symb``, the default; coloured blocks of rows
``_loop_k_symp``, sphframe.compile.colouring) and the half lists.

* the schedule of :func:`colour_blocks` is race-free: no particle is written by two blocks of one colour
  (checked particle by particle, against the half list itself), for a lattice numbered row by row with
  periodic wraps, the same lattice shuffled (a poor order), and a cell-sorted 3D cloud; on the lattice it
  has few colours and many blocks per colour (the parallelism it is for);
* the half lists hold only j > i (``build_neighbour_list(half=True)``, MPI's ``owned_half_list``): the
  symmetric loops rely on it and do not test it;
* both threaded variants agree with the serial symmetric one to round-off (they add the same terms in
  another order) for terms with init parts, non-rate outputs and tensor outputs, and give the same bits
  when repeated; on two real threads see tests/unit/test_symmetric_pairs.py
  (``test_two_threads_agree_with_one_thread_at_round_off``: repeated 2-thread runs bit-identical);
* the thread count is pinned for a run and capped at numba's pool.
"""
from __future__ import annotations

import numpy as np
import pytest

from sphframe.compile import runtime
from sphframe.compile.colouring import colour_blocks
from sphframe.fields import CORE_FIELDS
from sphframe.neighbours.cell_list import build_neighbour_list
from sphframe.neighbours.order import cell_order
from sphframe.registry import default_registry
from sphframe.testing import evaluate_op, make_context

REG = default_registry()


def _lattice(nx, dim=2):
    g = (np.arange(nx) + 0.5) / nx
    mesh = np.meshgrid(*([g] * dim), indexing="xy")
    return np.ascontiguousarray(np.stack([m.ravel() for m in mesh], axis=1))


def _half(x, radius, periodic):
    dim = x.shape[1]
    return build_neighbour_list(x, radius, np.zeros(dim), np.ones(dim), np.array(periodic), half=True)


def _assert_race_free(start, idx):
    n = start.shape[0] - 1
    blocks, order, colours = colour_blocks(start, idx)
    assert blocks[0] == 0 and blocks[-1] == n and np.all(np.diff(blocks) > 0)  # a partition of the rows
    assert np.array_equal(np.sort(order), np.arange(len(blocks) - 1))  # every block in one colour
    for c in range(len(colours) - 1):
        written = []
        for b in order[colours[c]:colours[c + 1]]:
            rows = np.arange(blocks[b], blocks[b + 1])
            js = idx[start[blocks[b]]:start[blocks[b + 1]]]
            written.append(np.unique(np.concatenate([rows, js])))
        w = np.concatenate(written)
        assert len(np.unique(w)) == len(w), f"colour {c}: a particle written by two of its blocks"
    return blocks, order, colours


def test_lattice_schedule_is_race_free_with_few_colours():
    x = _lattice(60)  # Taylor-Green's lattice, periodic both ways: rows near y = 0 reach the last rows
    start, idx = _half(x, 3.45 / 60, (True, True))
    blocks, order, colours = _assert_race_free(start, idx)
    sizes = np.diff(colours)
    assert 2 <= len(sizes) <= 3, sizes
    assert len(blocks) - 1 >= 10 and sizes[0] >= 4 and sizes[1] >= 4, (blocks, sizes)


@pytest.mark.parametrize("case", ["shuffled", "cloud3d"])
def test_schedule_is_race_free_in_any_order(case):
    rng = np.random.default_rng(5)
    if case == "shuffled":  # no locality: few blocks can run together, but none may race
        x = _lattice(40)[rng.permutation(1600)]
        start, idx = _half(x, 3.45 / 40, (True, True))
    else:
        x = rng.uniform(0.0, 1.0, (3000, 3))
        x = x[cell_order(x, 0.05)]
        start, idx = _half(x, 0.12, (False, True, False))
    _assert_race_free(start, idx)


def test_half_lists_hold_only_j_greater_than_i():
    from sphframe.parallel.kernels import owned_half_list

    rng = np.random.default_rng(2)
    for dim, periodic in ((2, (True, False)), (3, (True, True, True))):
        x = rng.uniform(0.0, 1.0, (900, dim))
        start, idx = _half(x, 0.16, periodic)
        rows = np.repeat(np.arange(len(x)), np.diff(start))
        assert start[-1] > 0 and np.all(idx > rows)
        owned = rng.uniform(size=len(x)) < 0.5
        s2, i2, _ = owned_half_list(start.copy(), idx.copy(), owned)
        rows2 = np.repeat(np.arange(len(x)), np.diff(s2))
        assert 0 < s2[-1] < start[-1] and np.all(i2 > rows2)


#: terms with an init part and a non-rate output (rho); with a tensor output and an init part
THREADED = [("summation_density", {}), ("velocity_gradient", {})]


@pytest.mark.parametrize("name,params", THREADED, ids=[n for n, _ in THREADED])
def test_threaded_forms_agree_with_the_serial_form(name, params):
    K = REG.get("kernel", "quintic_spline")
    ctx = make_context(K(K.Params(support=0.06)), 2, bounds=[(0.0, 1.0), (0.0, 1.0)], periodic=(True, False),
                       dp=0.02)
    T = REG.get("term", name)
    op = T(T.Params.model_validate(params), ctx)
    rng = np.random.default_rng(9)
    x = rng.uniform(0.0, 1.0, (2500, 2))
    x = x[cell_order(x, 0.02)]  # a local order, as run.reorder: cells keeps it
    start, idx = _half(x, 0.06, (True, False))
    _, _, colours = _assert_race_free(start, idx)
    assert len(colours) - 1 >= 2 and colours[1] >= 4  # the coloured schedule, not one serial block
    specs = dict(CORE_FIELDS)
    for fs in op.new_fields:
        specs[fs.name] = fs
    fields = {"x": x}
    for f in dict.fromkeys(op.arrays):
        fields[f] = rng.uniform(0.5, 1.5, specs[f].array_shape(len(x), 2))
    out = {}
    for form in ("symmetric", "coloured", "coloured", "buffered", "buffered"):
        f = {k: v.copy() for k, v in fields.items()}
        evaluate_op(op, f, ctx, form=form)
        out.setdefault(form, []).append(f)
    for w in dict.fromkeys(op.writes):
        s = out["symmetric"][0][w]
        scale = np.max(np.abs(s))
        assert scale > 0 and not np.array_equal(s, fields[w]), w
        for form in ("coloured", "buffered"):
            t = out[form][0][w]
            np.testing.assert_allclose(t, s, rtol=1e-12, atol=1e-12 * scale, err_msg=f"{form}: {w}")
            assert np.array_equal(t, out[form][1][w]), f"{form}: {w}"  # deterministic


def test_buffered_form_with_a_post_part_agrees_with_the_serial_form():
    """A loop with a ``post`` part keeps the buffers' sums in its third ``prange`` (the others sum them with
    ``rowwise.add_chunk_buffers`` after the loop): velocity_gradient's m_over_rho_i form, buffered on 3 chunks
    against the serial symmetric form, to round-off, and deterministic."""
    K = REG.get("kernel", "quintic_spline")
    ctx = make_context(K(K.Params(support=0.06)), 2, bounds=[(0.0, 1.0), (0.0, 1.0)], periodic=(True, False),
                       dp=0.02)
    T = REG.get("term", "velocity_gradient")
    op = T(T.Params.model_validate({"form": "m_over_rho_i"}), ctx)
    assert op.compiled().post is not None and op.compiled().pair_symmetric is not None
    rng = np.random.default_rng(4)
    x = rng.uniform(0.0, 1.0, (1200, 2))
    fields = {"x": x}
    for f in dict.fromkeys(op.arrays):
        fields[f] = rng.uniform(0.5, 1.5, CORE_FIELDS[f].array_shape(len(x), 2)) if f in CORE_FIELDS else None
    fields = {k: v for k, v in fields.items() if v is not None}
    for fs in op.new_fields:
        fields.setdefault(fs.name, rng.uniform(0.5, 1.5, fs.array_shape(len(x), 2)))
    out = {}
    for form in ("symmetric", "buffered", "buffered"):
        f = {k: v.copy() for k, v in fields.items()}
        evaluate_op(op, f, ctx, form=form)
        out.setdefault(form, []).append(f)
    for w in dict.fromkeys(op.writes):
        s = out["symmetric"][0][w]
        scale = np.max(np.abs(s))
        assert scale > 0 and not np.array_equal(s, fields[w]), w
        np.testing.assert_allclose(out["buffered"][0][w], s, rtol=1e-12, atol=1e-12 * scale, err_msg=w)
        assert np.array_equal(out["buffered"][0][w], out["buffered"][1][w]), w


def test_thread_count_pinned_and_capped(monkeypatch):
    import numba
    from numba.np.ufunc import parallel

    with runtime.pinned(2):
        assert runtime.threads() == 2 and not runtime.serial()
        with runtime.pinned(1):
            assert runtime.serial()
        assert runtime.threads() == 2
    assert runtime.threads() == numba.get_num_threads()
    # numba's config says 2, but its pool module was imported (and its pool launched) with 1 thread
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 2)
    monkeypatch.setattr(parallel, "NUM_THREADS", 1)
    assert runtime.available_threads() == 1
    monkeypatch.setattr(parallel, "NUM_THREADS", 2)
    assert runtime.available_threads() == 2


def test_symmetric_switches(monkeypatch):
    """SPHFRAME_SYMMETRIC=0: gather everywhere; SPHFRAME_SYMMETRIC_THREADS=0: gather on threads only, =colour:
    the coloured variant on threads (default: the buffered one)."""
    for value, form in ((None, "buffers"), ("colour", "colour"), (" 0", "0"), ("buffers", "buffers")):
        assert runtime.threaded_form(value) == form
    monkeypatch.setattr(runtime, "THREADED_FORM", "colour")
    assert runtime.coloured()
    monkeypatch.setattr(runtime, "THREADED_FORM", "buffers")
    assert not runtime.coloured()
    with runtime.pinned(2):
        assert runtime.symmetric_enabled() == runtime.SYMMETRIC
        monkeypatch.setattr(runtime, "SYMMETRIC_THREADS", False)
        assert not runtime.symmetric_enabled()
        with runtime.pinned(1):
            assert runtime.symmetric_enabled() == runtime.SYMMETRIC


_POOL_PROBE = r"""
import os, sys
import numba
from numba.np.ufunc import parallel
# numba imported with NUMBA_NUM_THREADS=1 (its pool is of 1 thread); then the environment says 2 and numba
# re-reads its config (as at every compilation): config 2, pool 1 -- set_num_threads(2) would raise
os.environ["NUMBA_NUM_THREADS"] = "2"
numba.config.reload_config()
assert numba.config.NUMBA_NUM_THREADS == 2 and parallel.NUM_THREADS == 1
from sphframe.scenario.build import build_from_file
sim = build_from_file(sys.argv[1], ["particles.0.initial_condition.n_per_side=64", "kernel.h=0.015625"])
assert sim.n >= sim.SERIAL_BELOW and sim.threads() == 1, sim.threads()
sim.initialise()
sim.run(max_steps=1)
print("ok", sim.threads())
"""


def test_threads_capped_at_a_pool_launched_smaller(tmp_path):
    import os
    import subprocess
    import sys
    from pathlib import Path

    scene = Path(__file__).resolve().parents[2] / "scenarios" / "taylor_green_2d.yaml"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    r = subprocess.run([sys.executable, "-c", _POOL_PROBE, str(scene)], capture_output=True, text=True, env=env)
    assert r.returncode == 0 and "ok 1" in r.stdout, r.stderr[-3000:]


def test_row_chunks_balance_the_pairs():
    """The buffered variant's chunks: contiguous, covering every row, each within one row's pairs of an
    equal share (the lattice's rows near y = 0 are longer: periodic wraps)."""
    from sphframe.compile.colouring import row_chunks

    start, idx = _half(_lattice(50), 3.45 / 50, (True, True))
    longest = int(np.diff(start).max())
    for t in (1, 2, 3, 7):
        b = row_chunks(start, t)
        assert b[0] == 0 and b[-1] == len(start) - 1 and np.all(np.diff(b) >= 0) and len(b) == t + 1
        pairs = np.diff(start[b])
        assert pairs.sum() == start[-1] and np.all(np.abs(pairs - start[-1] / t) <= longest), (t, pairs)
