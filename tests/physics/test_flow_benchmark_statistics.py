"""The window statistics of the flow benchmarks (benchmarks/cylinder_channel_2d_lift_error.py, the lift's error
bars; sphframe.analysis.spheric_test2's P1 running mean and block means, which benchmarks/dam_break_3d_gauges.py
uses) against naive references and a series of known
statistics.  No simulation: synthetic series only."""
from __future__ import annotations

import numpy as np


def test_running_mean_matches_a_naive_window_mean():
    from sphframe.analysis import spheric_test2 as g

    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 1.0, 200))
    y = rng.normal(size=200)
    got = g.running_mean(t, y, 0.05)
    ref = np.array([y[np.abs(t - ti) <= 0.025].mean() for ti in t])
    assert np.allclose(got, ref, rtol=0, atol=1e-12)


def test_lift_error_bars_of_white_and_correlated_noise(bench):
    le = bench("cylinder_channel_2d_lift_error")
    rng = np.random.default_rng(7)
    n, dt = 5000, 0.01
    t = np.arange(n) * dt
    white = rng.normal(size=n)
    se, tau = le.se_tau(t, white)
    assert abs(tau / dt - 1) < 0.3 and abs(se / (1 / np.sqrt(n)) - 1) < 0.2
    # AR(1) with coefficient phi: integrated autocorrelation time dt (1 + phi) / (1 - phi) = 9 dt for phi = 0.8
    phi, ar = 0.8, np.zeros(n)
    e = rng.normal(size=n)
    for k in range(1, n):
        ar[k] = phi * ar[k - 1] + e[k]
    se, tau = le.se_tau(t, ar)
    assert abs(tau / (9 * dt) - 1) < 0.3
    # block means of width 1 (100 samples, >> tau) estimate the same error
    assert abs(le.se_blocks(t, ar, 0.0, t[-1], 1.0) / se - 1) < 0.35
    # a constant series shifted by c: blocks all equal c
    assert np.allclose(le.blocks(t, np.full(n, 2.5), 0.0, 50.0, 10.0), 2.5)


def test_block_means_match_a_naive_binning():
    from sphframe.analysis import spheric_test2 as g

    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0.0, 0.1, 300))
    y = rng.normal(size=300)
    tb, yb = g.block_means(t, y, 0.005)
    ref = [(t[(t >= k * 0.005) & (t < (k + 1) * 0.005)].mean(), y[(t >= k * 0.005) & (t < (k + 1) * 0.005)].mean())
           for k in range(20) if ((t >= k * 0.005) & (t < (k + 1) * 0.005)).any()]
    assert np.allclose(np.stack([tb, yb], 1), np.array(ref), atol=1e-12)


def test_antithetic_pair_cancels_the_part_common_to_a_scene_and_its_mirror(bench):
    le = bench("cylinder_channel_2d_lift_error")
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 10.0, 0.005)
    tm = t + 0.0013  # the mirror run's samples fall elsewhere
    a = 0.0106 + 0.05 * np.sin(3 * t)  # the continuum lift, odd under the mirror
    bias = 0.004  # a part that does not flip sign with the geometry (e.g. a y-asymmetric discretisation)
    scene = {"t": t, "cL": a + bias, "cD": 5.58 + 0.01 * np.cos(t), "Gy": np.full_like(t, bias)}
    mirror = {"t": tm, "cL": -(0.0106 + 0.05 * np.sin(3 * tm)) + bias, "cD": 5.58 + 0.01 * np.cos(tm),
              "Gy": np.full_like(tm, bias)}
    anti = le.antithetic(scene, mirror)
    # the bias cancels; what is left is the lift, to the linear interpolation's error of the smooth parts
    assert np.allclose(anti["cL"][1:], a[1:], rtol=0, atol=1e-4)
    assert np.allclose(anti["cD"][1:], scene["cD"][1:], rtol=0, atol=1e-6)
    assert np.allclose(anti["Gy"], 0.0, atol=1e-15)
    # an exact mirror image (same times): the pair is the scene itself, bit for bit in the lift
    scene["sL"], scene["sD"] = 0.3 * a, np.full_like(t, -0.1)
    exact = {"t": t, "cL": -scene["cL"], "cD": scene["cD"].copy(), "Gy": -scene["Gy"], "sL": -scene["sL"],
             "sD": scene["sD"].copy()}
    got = le.antithetic(scene, exact)
    assert np.array_equal(got["cL"], scene["cL"]) and np.array_equal(got["cD"], scene["cD"])
    assert np.array_equal(got["sL"], scene["sL"]) and np.array_equal(got["sD"], scene["sD"])  # sL odd, sD even
    # independent noise in the two runs: the pair's mean error falls as from two runs (sd / sqrt 2)
    s = {"t": t, "cL": rng.normal(0.0, 1.0, t.size)}
    m = {"t": t, "cL": rng.normal(0.0, 1.0, t.size)}
    assert abs(np.std(le.antithetic(s, m)["cL"]) * np.sqrt(2) - 1) < 0.05


def test_pooled_pairs_against_a_naive_pooling(bench, tmp_path):
    """lift_error --pairs (``pool``): the 1 s antithetic block means of every pair over [lo, its end], their mean and
    standard error, the window-weighted mean of the pairs' means; a pair shorter than lo + 1 is left out."""
    le = bench("cylinder_channel_2d_lift_error")
    rng = np.random.default_rng(5)
    pairs, blocks, means, lengths = [], [], [], []
    for k, end in enumerate((9.0, 12.0, 6.5)):
        t = np.arange(0.0, end + 1e-9, 0.01)
        lift = 0.011 + 0.002 * k + 0.01 * rng.standard_normal(t.size)
        paths = []
        for name, sign in (("scene", 1.0), ("mirror", -1.0)):
            p = tmp_path / f"{name}{k}.log"
            np.savetxt(p, np.column_stack([t, sign * lift]), delimiter=",", header="t,cL", comments="# ")
            paths.append(str(p))
        pairs.append(tuple(paths))
        if end < 7.0:
            continue  # shorter than lo + 1 with lo = 6
        w = (t >= 6.0) & (t <= end)
        means.append(lift[w].mean())
        lengths.append(end - 6.0)
        blocks += [lift[(t >= a) & (t < a + 1)].mean() for a in np.arange(6.0, end - 1 + 1e-9, 1.0)]
    r = le.pool(pairs, 6.0, None)
    assert len(r["per"]) == 2 and r["n"] == len(blocks)
    assert abs(r["mean"] - np.mean(blocks)) < 1e-12
    assert abs(r["se"] - np.std(blocks, ddof=1) / np.sqrt(len(blocks))) < 1e-12
    assert abs(r["weighted"] - np.dot(lengths, means) / np.sum(lengths)) < 1e-12
    assert abs(r["pairs_mean"] - np.mean(means)) < 1e-12
    assert abs(r["pairs_se"] - np.std(means, ddof=1) / np.sqrt(2)) < 1e-12


def test_pooling_counts_the_last_block_of_a_log_that_stops_a_row_short(bench, tmp_path):
    """A run to t = 9 logs its last row at 8.995 (rows every 0.005 s): its block [8, 9) is whole and counts."""
    le = bench("cylinder_channel_2d_lift_error")
    t = np.arange(0.0, 8.996, 0.005)
    lift = np.where(t >= 8.0, 0.05, 0.01)
    paths = []
    for name, sign in (("scene", 1.0), ("mirror", -1.0)):
        paths.append(str(tmp_path / f"{name}.log"))
        np.savetxt(paths[-1], np.column_stack([t, sign * lift]), delimiter=",", header="t,cL", comments="# ")
    r = le.pool([tuple(paths)], 6.0, 9.0)
    assert r["n"] == 3
    assert abs(r["mean"] - (0.01 + 0.01 + 0.05) / 3) < 1e-12
    # three rows short (last row 8.985) the block is partial and is left out
    short = t <= 8.9851
    for path, sign in zip(paths, (1.0, -1.0)):
        np.savetxt(path, np.column_stack([t[short], sign * lift[short]]), delimiter=",", header="t,cL", comments="# ")
    r = le.pool([tuple(paths)], 6.0, 9.0)
    assert r["n"] == 2 and abs(r["mean"] - 0.01) < 1e-12


def test_between_within_pairs_against_a_naive_anova(bench):
    """The F ratio of the pairs' 1 s blocks: between-pair mean square over within-pair mean square; near 1 for
    pairs drawn alike, far above 1 when each pair has its own offset."""
    le = bench("cylinder_channel_2d_lift_error")
    rng = np.random.default_rng(11)
    groups = [rng.normal(0.011, 0.002, n) for n in (6, 6, 18, 3)]
    F, d1, d2 = le.between_within(groups)
    # the reference by another route: the between sum of squares as the total less the within, the within from
    # each group's variance
    allv = np.concatenate(groups)
    sst = ((allv - allv.mean()) ** 2).sum()
    ssw = sum((len(g) - 1) * np.var(g, ddof=1) for g in groups)
    assert (d1, d2) == (3, len(allv) - 4)
    assert abs(F - ((sst - ssw) / 3) / (ssw / d2)) < 1e-10 * F
    offset = [g + 0.004 * k for k, g in enumerate(groups)]
    assert le.between_within(offset)[0] > 10 * max(F, 1.0)