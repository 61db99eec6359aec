"""The approach flow of the cylinder channel: the time-mean velocity profile across the channel, without
the cylinder, against the plane Poiseuille profile that the inlet prescribes.

    NUMBA_NUM_THREADS=2 python benchmarks/channel_profile_2d.py [--set KEY=VALUE ...] [--end 4] [--from 2] \
        [--slab 0.1 0.3] [--keep-body]

Builds ``scenarios/cylinder_channel_2d.yaml`` (``--scenario``) with the body taken out (the ``solid_wall``
whose region is a circle, and the circle cut from the fluid's fill; ``--keep-body`` keeps it), runs it and,
every ``--every`` steps from ``--from`` on, bins the fluid particles in each slab ``x0 <= x < x1`` by y (bins
one spacing wide, centred on the lattice rows' heights) and accumulates the mean of u_x, v_y and rho in each
bin.  At the end it prints, for each slab, the bins against the exact
:math:`u(y) = 4 U_m y (H - y) / H^2` with the mean speed the slab carries, and a least-squares parabola
:math:`u = c (y - y_0)(y_1 - y)` fitted to the bins at least ``--skip`` spacings from both walls: its roots
y_0 and y_1 are the no-slip planes the interior flow sees (0 and H for an exact wall), its peak height
(y_0 + y_1) / 2 the centre line (H / 2).  The profile's own symmetry is the quantity this measures; see
docs/engineering.md ("The approach flow", session 14).
"""
from __future__ import annotations

import argparse
import copy
import pathlib
import tempfile
import time

import numpy as np
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]


def without_body(doc: dict) -> dict:
    """The scenario ``doc`` with its circular body removed: the ``solid_wall`` boundary on a circle goes, and
    a fill region ``difference(box, circle)`` becomes the box."""
    doc = copy.deepcopy(doc)
    doc["boundaries"] = [b for b in doc["boundaries"]
                         if not (b.get("name") == "solid_wall" and b.get("region", {}).get("type") == "circle")]
    for p in doc["particles"]:
        reg = p["initial_condition"].get("region", {})
        if reg.get("type") == "difference":
            p["initial_condition"]["region"] = reg["of"][0]
    return doc


def fit_parabola(y, u, w=None):
    """Least squares u = a + b y + c y^2; returns (y0, y1, peak height, peak speed) of the parabola."""
    w = np.ones_like(y) if w is None else w
    A = np.column_stack([np.ones_like(y), y, y * y]) * np.sqrt(w)[:, None]
    a, b, c = np.linalg.lstsq(A, u * np.sqrt(w), rcond=None)[0]
    disc = np.sqrt(b * b - 4 * a * c)
    r = np.sort([(-b - disc) / (2 * c), (-b + disc) / (2 * c)])
    yp = -b / (2 * c)
    return r[0], r[1], yp, a + b * yp + c * yp * yp


class Profile:
    """Running sums by (slab, y bin) of the particle count, u_x, u_y, rho, y and y (H - y) (so that each bin is
    compared with the exact profile at its particles' own heights, not at its centre: near a wall the
    particles stand in layers that need not sit at the bins' centres), and each slab's volume flux."""

    def __init__(self, slabs, y0, y1, dy):
        self.slabs = slabs
        self.H = y1 - y0
        self.edges = np.arange(y0, y1 + 0.5 * dy, dy)
        nb = len(self.edges) - 1
        self.n = np.zeros((len(slabs), nb))
        self.s = np.zeros((len(slabs), nb, 5))
        self.flux = np.zeros(len(slabs))
        self.samples = 0

    def add(self, x, v, rho, m):
        for k, (a, b) in enumerate(self.slabs):
            sel = (x[:, 0] >= a) & (x[:, 0] < b)
            y = x[sel, 1]
            idx = np.digitize(y, self.edges) - 1
            ok = (idx >= 0) & (idx < self.n.shape[1])
            np.add.at(self.n[k], idx[ok], 1.0)
            cols = np.column_stack([v[sel, 0], v[sel, 1], rho[sel], y, y * (self.H - y)])
            np.add.at(self.s[k], idx[ok], cols[ok])
            self.flux[k] += np.sum(m[sel] / rho[sel] * v[sel, 0]) / ((b - a) * self.H)
        self.samples += 1

    def means(self):
        """Per (slab, bin): mean u_x, u_y, rho, y, y (H - y)."""
        return self.s / np.maximum(self.n, 1)[..., None]

    def mean_speed(self, k):
        """Slab k's mean speed: its volume flux sum (m / rho) u_x / (length H), averaged over the samples."""
        return self.flux[k] / max(self.samples, 1)

    def exact(self, k):
        """The parabola of slab k's own mean speed at each bin's particles: 6 U <y (H - y)> / H^2."""
        return 6.0 * self.mean_speed(k) * self.means()[k, :, 4] / self.H**2


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "cylinder_channel_2d.yaml"))
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--end", type=float, default=4.0)
    ap.add_argument("--from", dest="lo", type=float, default=2.0)
    ap.add_argument("--every", type=int, default=20)
    ap.add_argument("--slab", nargs=2, type=float, action="append", default=None)
    ap.add_argument("--skip", type=float, default=3.0, help="fit the bins at least this many spacings from the walls")
    ap.add_argument("--keep-body", action="store_true")
    ap.add_argument("--um", type=float, default=0.3, help="the inlet's peak speed U_m")
    a = ap.parse_args(argv)
    doc = yaml.safe_load(pathlib.Path(a.scenario).read_text())
    if not a.keep_body:
        doc = without_body(doc)
    prof, H, dx = run_profile(doc, a.set, a.end, a.lo, a.every, a.slab or [(0.0, 0.1), (0.1, 0.3), (0.3, 0.6)])
    report(prof, H, dx, a.um, a.skip)


def run_profile(doc, sets, end, lo, every, slabs, log=None):
    """Build the scenario ``doc`` (a dict) with the overrides ``sets``, run it to ``end`` and accumulate, every
    ``every`` steps from ``lo`` on, the fluid domain's profile in ``slabs``; returns (profile, H, dx)."""
    from sphframe.analysis.forces import open_boundary, solid_walls
    from sphframe.scenario.build import build_from_file

    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "scene.yaml"
        path.write_text(yaml.safe_dump(doc))
        sim = build_from_file(str(path), list(sets))
    ob = open_boundary(sim)
    H = sim.bounds[1][1] - sim.bounds[1][0]
    dx = float(next(iter(solid_walls(sim).values()))._dp)  # the walls' (the fill's) spacing
    prof = Profile(slabs, 0.0, H, dx)
    log = log or (lambda msg: print(msg, flush=True))
    sim.initialise()
    t0, last = time.time(), 0
    while sim.time < end - 1e-9:
        sim.run(end_time=end, max_steps=every)
        if sim.time >= lo:
            fm = ob.fluid_mask(sim)
            f = sim.fields
            prof.add(f["x"][fm], f["v"][fm], f["rho"][fm], f["m"][fm])
        if sim.step - last >= 50 * every:
            last = sim.step
            log(f"t={sim.time:.3f} step={sim.step} samples={prof.samples} wall={time.time() - t0:.0f}s")
    return prof, H, dx


def near_wall_error(prof, k, dx, within=6.0):
    """The mean of u / exact - 1 over the bins within ``within`` spacings of either wall, in slab ``k``
    (:meth:`Profile.exact`)."""
    m = prof.means()[k]
    ok = prof.n[k] > 0
    y, u, exact = m[:, 3], m[:, 0], prof.exact(k)
    near = ok & ((y < within * dx) | (y > prof.H - within * dx))
    return float(np.mean(u[near] / exact[near] - 1))


def report(prof, H, dx, um, skip):
    m = prof.means()
    for k, (a, b) in enumerate(prof.slabs):
        ok = prof.n[k] > 0
        u, v, rho, y = m[k, :, 0], m[k, :, 1], m[k, :, 2], m[k, :, 3]
        Ubar, exact = prof.mean_speed(k), prof.exact(k)
        inner = ok & (y > skip * dx) & (y < H - skip * dx)
        y0, y1, yp, up = fit_parabola(y[inner], u[inner])
        print(f"\nslab x in [{a}, {b}): samples {prof.samples}, mean speed {Ubar:.5f} (inlet {2 * um / 3:.5f}), "
              f"rho {np.mean(rho[ok]):.5f}, mean v_y {np.mean(v[ok]):+.2e}")
        print(f"  fit on y in [{skip:g} dx, H - {skip:g} dx]: no-slip planes y0 = {y0:+.6f} ({y0 / dx:+.3f} dx), "
              f"y1 - H = {y1 - H:+.6f} ({(y1 - H) / dx:+.3f} dx); peak at y = {yp:.6f} (H/2 {H / 2:.6f}, "
              f"{(yp - H / 2) / dx:+.4f} dx), peak speed {up:.5f} (1.5 U {1.5 * Ubar:.5f})")
        print(f"  u / exact - 1 within 6 dx of the walls, mean: {near_wall_error(prof, k, dx):+.5f}")
        print("  bin/dx  <y>/dx      n       u_x    exact(U)   u/exact-1    v_y       rho")
        for i in np.nonzero(ok)[0]:
            print(f"  {i + 0.5:6.1f} {y[i] / dx:7.3f} {prof.n[k, i]:7.0f} {u[i]:.6f} {exact[i]:.6f} "
                  f"{u[i] / exact[i] - 1:+.5f} {v[i]:+.2e} {rho[i]:.5f}")


if __name__ == "__main__":
    main()
