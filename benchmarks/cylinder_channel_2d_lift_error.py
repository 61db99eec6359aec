"""Schäfer & Turek (1996) 2D-1: how well a run's lift coefficient is known, from the logs of
``benchmarks/cylinder_channel_2d_budget.py``.

    python benchmarks/cylinder_channel_2d_lift_error.py LOG [LOG ...] [--from 3] [--to 6] [--col cL]
    python benchmarks/cylinder_channel_2d_lift_error.py LOG --mirror MIRROR_LOG [--from 3] [--to 12]
    python benchmarks/cylinder_channel_2d_lift_error.py --pairs SCENE MIRROR [SCENE MIRROR ...] [--from 6]

The lift is 0.2 % of the drag (reference c_L = 0.010618 against c_D = 5.57953) and the SPH force carries an
acoustic noise of several times c_L (sd 0.07 at D/10), so the window mean of c_L needs an honest error bar.
For each log and window this prints, for the column (default ``cL``):

* the mean and the standard error three ways: from 0.25 s and 1 s block means (``se_0.25``, ``se_1``), and from
  the integrated autocorrelation time (``tau``, summed to the first zero crossing: ``se_tau``);
* the means of the window's consecutive 1 s blocks (a drift shows here) and the least-squares slope with its
  standard error (from the 1 s block means);
* the mean of the column minus ``--p0`` times ``Gy`` (``--p0``, default the background pressure 0.1): the lift the
  same pair sum gives with the gauge pressure p - p0 instead of p (the uniform-pressure sum ``Gy`` is zero for a
  closed body in the continuum);
* the parts ``cLp`` (pressure) and ``cLv`` (viscous) of the wall sum and the control-volume lift ``cLcv``.

With ``--mirror MIRROR_LOG`` (the run of the scene's mirror image about the channel's middle, whose exact lift is
minus the scene's) it reports, after each log on its own, the *antithetic* pair series (``antithetic``): the lift
(c_L(t) - c_L,mirror(t)) / 2 and the other columns as (a + b) / 2 (c_L-like columns antisymmetric, the rest
symmetric), the mirror's samples interpolated linearly onto the scene's times, with the same statistics.  A part
of the error that is odd in y (the same in both runs but of opposite sign in the lift) cancels in it; the runs'
own noise, independent once they part (after t ~ 1), averages down as from two runs.

With ``--pairs`` it pools several such pairs (each over [--from, min(--to, its end)]): the mean and standard
error of all their 1 s antithetic block means, the pairs' means weighted by their windows' lengths, the pairs'
means equally weighted with the error from their spread (the pairs as independent realisations: the estimator of
docs/engineering.md, "The lift from independent pairs over [6, 12]"), and the between/within-pairs F ratio.

Reference values: c_L = 0.010618 (bounds 0.0104-0.0110), c_D = 5.57953.
"""
from __future__ import annotations

import argparse

import numpy as np

CL_REF, CD_REF = 0.010618, 5.57953


def load(path):
    cols = open(path).readline().lstrip("# ").strip().split(",")
    d = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
    return dict(zip(cols, d.T))


def blocks(t, y, lo, hi, width):
    edges = np.arange(lo, hi - 1e-9, width)
    return np.array([y[(t >= a) & (t < a + width)].mean() for a in edges if ((t >= a) & (t < a + width)).any()])


def se_blocks(t, y, lo, hi, width):
    m = blocks(t, y, lo, hi, width)
    return float(np.std(m, ddof=1) / np.sqrt(len(m))) if len(m) > 1 else float("nan")


def se_tau(t, y):
    """Standard error of the mean of a correlated series from its integrated autocorrelation time."""
    y0 = y - y.mean()
    n = len(y0)
    dt = float(np.median(np.diff(t)))
    ac = np.array([np.mean(y0[: n - k] * y0[k:]) for k in range(n // 3)]) / np.var(y0)
    kz = int(np.argmax(ac < 0)) if (ac < 0).any() else len(ac)
    tau = dt * (1 + 2 * ac[1:kz].sum())
    return float(np.std(y0) * np.sqrt(tau / (t[-1] - t[0]))), float(tau)


def antithetic(scene: dict, mirror: dict) -> dict:
    """The antithetic pair of a scene's log and its mirror image's, on the scene's times: ``cL``-like columns
    (name starting ``cL``, ``Gy`` and the shift correction's ``sL``: odd under y -> -y) as (a - b) / 2, every other
    column as (a + b) / 2; the
    mirror's samples interpolated linearly onto the scene's times (they differ where the runs' steps differ)."""
    t = scene["t"]
    out = {"t": t}
    for c, a in scene.items():
        if c == "t" or c not in mirror:
            continue
        b = np.interp(t, mirror["t"], mirror[c])
        out[c] = 0.5 * (a - b) if (c.startswith("cL") or c in ("Gy", "sL")) else 0.5 * (a + b)
    return out


def report(path, lo, hi, col, p0, D=None):
    D = load(path) if D is None else D
    t = D["t"]
    hi = float(t[-1]) if hi is None else hi
    w = (t >= lo) & (t <= hi + 1e-12)
    tt, y = t[w], D[col][w]
    se1 = se_blocks(tt, y, lo, hi, 1.0)
    st, tau = se_tau(tt, y)
    b1 = blocks(tt, y, lo, hi, 1.0)
    mid = lo + 0.5 + np.arange(len(b1))
    if len(b1) > 2:
        (slope, icpt), cov = np.polyfit(mid, b1, 1, cov=True)
        sl = f"slope {slope:+.4f} +- {np.sqrt(cov[0, 0]):.4f} per s"
    else:
        sl = "slope: fewer than 3 blocks"
    ref = CL_REF if col.startswith("cL") else CD_REF
    print(f"{path}: {col} over t in [{tt[0]:.2f}, {tt[-1]:.2f}] ({w.sum()} samples): mean {y.mean():+.5f} "
          f"({y.mean() / ref:.2f} x the reference), se_0.25 {se_blocks(tt, y, lo, hi, 0.25):.4f}, se_1 {se1:.4f}, "
          f"se_tau {st:.4f} (tau {tau:.3f} s), sd {y.std():.4f}")
    print("   1 s blocks: " + " ".join(f"{v:+.4f}" for v in b1) + f"; {sl}")
    if col == "cL":
        parts = ", ".join(f"{c} {D[c][w].mean():+.4f}" for c in ("cLp", "cLv", "cLcv", "Gy") if c in D)
        g = D["cL"][w] - p0 * D["Gy"][w]
        print(f"   {parts}; cL - {p0:g} Gy {g.mean():+.4f} (se_1 {se_blocks(tt, g, lo, hi, 1.0):.4f}); "
              f"c_D {D['cD'][w].mean():.4f} ({(D['cD'][w].mean() / CD_REF - 1) * 100:+.2f} %)")


def pool(pairs, lo, hi, col="cL"):
    """Several antithetic pairs pooled: every pair's whole 1 s block means of ``col`` over [lo, min(hi, its end)]
    (see :func:`antithetic`; a block that the log misses by at most two rows at its end, as a run to t = 9 ending
    at 8.997, counts), their mean and standard error; the pairs' window means weighted by the windows' lengths;
    and, the pairs taken as independent realisations, their window means equally weighted with the error from
    their spread (``pairs_mean``, ``pairs_se``); also returned per pair (path, window end, mean)."""
    per, allb = [], []
    for scene, mirror in pairs:
        M = load(mirror)
        A = antithetic(load(scene), M)
        t = A["t"]
        top = min(float(t[-1]), float(M["t"][-1]), np.inf if hi is None else hi)
        if top < lo + 1:
            continue
        w = (t >= lo) & (t <= top)
        slack = 2.0 * float(np.median(np.diff(t)))  # a run ends a row or two short of its end time
        allb.append(blocks(t[w], A[col][w], lo, lo + np.floor(top - lo + slack), 1.0))  # whole 1 s blocks only
        per.append((scene, top, float(A[col][w].mean())))
    f_ratio = between_within(allb)
    b = np.concatenate(allb)
    lengths = np.array([top - lo for _, top, _ in per])
    means = np.array([m for *_, m in per])
    weighted = float(np.sum(lengths * means) / lengths.sum())
    spread = float(means.std(ddof=1) / np.sqrt(len(means))) if len(means) > 1 else float("nan")
    return dict(mean=float(b.mean()), se=float(b.std(ddof=1) / np.sqrt(len(b))), n=len(b), weighted=weighted, per=per,
                pairs_mean=float(means.mean()), pairs_se=spread, f_ratio=f_ratio)


def between_within(groups):
    """One-way analysis of variance of the pairs' 1 s blocks: (F, dof between, dof within), F the spread of the
    pairs' block means about their common mean over what the blocks' scatter within the pairs predicts
    (F near 1: the pairs differ as their blocks say; F well above 1: each realisation has a lift of its own that
    outlasts its window).  Pairs with one block count in the mean only."""
    k, n = len(groups), np.array([len(g) for g in groups])
    if k < 2 or (n - 1).sum() < 1:
        return (float("nan"), k - 1, int((n - 1).sum()))
    grand = np.concatenate(groups).mean()
    between = sum(len(g) * (g.mean() - grand) ** 2 for g in groups) / (k - 1)
    within = sum(((g - g.mean()) ** 2).sum() for g in groups) / (n - 1).sum()
    return (float(between / within), k - 1, int((n - 1).sum()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("logs", nargs="*")
    ap.add_argument("--pairs", nargs="+", help="SCENE MIRROR [SCENE MIRROR ...]: pool these antithetic pairs")
    ap.add_argument("--from", dest="lo", type=float, default=3.0)
    ap.add_argument("--to", dest="hi", type=float, default=None)
    ap.add_argument("--col", default="cL")
    ap.add_argument("--p0", type=float, default=0.1, help="the pressure taken off in 'cL - p0 Gy'")
    ap.add_argument("--mirror", default=None, help="the log of the mirror-image run: also report the antithetic pair")
    a = ap.parse_args()
    if a.pairs:
        if len(a.pairs) % 2:
            ap.error("--pairs takes SCENE MIRROR pairs")
        r = pool(list(zip(a.pairs[::2], a.pairs[1::2])), a.lo, a.hi, a.col)
        for scene, top, m in r["per"]:
            short = " (ends before --to)" if a.hi is not None and top < a.hi - 0.05 else ""
            print(f"{scene}: [{a.lo:g}, {top:.1f}] {a.col} {m:+.5f}{short}")
        print(f"{len(r['per'])} pairs: 1 s pair blocks n {r['n']}, mean {r['mean']:.5f} +- {r['se']:.5f}; "
              f"window-weighted mean {r['weighted']:.5f}; the pairs' means, equally weighted, {r['pairs_mean']:.5f} "
              f"+- {r['pairs_se']:.5f} (from their spread); between/within pairs F = {r['f_ratio'][0]:.2f} "
              f"(dof {r['f_ratio'][1]}, {r['f_ratio'][2]})")
        return
    if not a.logs:
        ap.error("give LOG [LOG ...] or --pairs")
    for p in a.logs:
        report(p, a.lo, a.hi, a.col, a.p0)
    if a.mirror:
        report(a.mirror, a.lo, a.hi, a.col, a.p0)
        for p in a.logs:
            report(f"antithetic({p}, {a.mirror})", a.lo, a.hi, a.col, a.p0, D=antithetic(load(p), load(a.mirror)))


if __name__ == "__main__":
    main()
