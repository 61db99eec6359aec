"""Rotation of the seed's off-centre collision, measured three ways (sphframe.analysis.rotation), for
one or more runs of scenarios/binary_collision.yaml; writes the figure with one panel per run:

    python benchmarks/collision_rotation.py docs/figures/binary_collision_rotation.png \
        "U = 0.26 (seed)=coll_U026_bD.nc" "U = 1.04=coll_U104_bD.nc"

Prints, per run: the outcome from the whole trajectory (sphframe.analysis.collision.history_from_run on
every frame, classify_history with the map's settle time 60) and its events, the contact time (groups within the kernel support h = 3), the angles turned by
t = 230, in the 230 after contact and before contact, the outcome of the last frame, the rigid-rotation
periods 2 pi I / |L| of a merged disk (I = M R_m^2 / 2, R_m = sqrt(2) R) and of two touching disks
(I = 3 M R^2 / 2), the orbital share of the angular momentum and the principal axis minus the
material line over time.
"""
import math
import sys

import numpy as np
import xarray as xr

from sphframe.analysis import drops
from sphframe.analysis.collision import SETTLE_TIME, classify_collision, history_from_run
from sphframe.analysis.rotation import angle_between, group_masks, orbital_fraction, plot_rotation, rotation_series

panels = []
for arg in sys.argv[2:]:
    label, _, path = arg.rpartition("=")
    ds = xr.open_dataset(path)
    s = rotation_series(ds)
    t, tc = s["time"], s["contact_time"]
    a, b = group_masks(ds)
    m = ds["m"].values
    x0, v0 = ds["x"].values[0], ds["v"].values[0]
    L = drops.angular_momentum(x0, v0, m)
    R = drops.equivalent_radius(m[a], ds["rho"].values[0][a], 2)
    M = m.sum()
    disk = 2 * math.pi * (M * 2 * R * R / 2) / abs(L)                       # merged disk, radius sqrt(2) R
    pair = 2 * math.pi * (2 * (m[a].sum() * R * R / 2) + M * R * R) / abs(L)  # two touching disks
    u = (m[a, None] * v0[a]).sum(0) / m[a].sum() - (m[b, None] * v0[b]).sum(0) / m[b].sum()
    cls = classify_collision(ds["x"].values[-1], ds["v"].values[-1], m, a, u, link=2.5 * float(ds.attrs.get("particle_spacing", 0.75)))
    print(f"{label}: {path}, t = {t[0]:g}..{t[-1]:g}, L = {L:.5g}, |u_rel| = {np.linalg.norm(u):.3g}, R = {R:.4g}")
    print(f"  rigid-rotation period: merged disk {disk:.4g}, touching pair {pair:.4g}")
    h = history_from_run(ds).result(SETTLE_TIME)  # every frame, link 2.5 dp, settle time 60 (the map's rules)
    ev = ", ".join(f"{e['kind']} {e['t']:g}" for e in h["events"]) or "none"
    print(f"  trajectory (classify_history, frames every {float(t[1] - t[0]):g}, settle {SETTLE_TIME:g}): {h['outcome']}"
          f" (held {h['held']:.4g} from t = {h['held_since']:.4g}); events: {ev}; bodies in the last frame: {h['n_fragments']}")
    print(f"  contact (gap <= {s['contact_distance']:g}) at t = {tc:.4g}; last frame: {cls['outcome']} "
          f"({cls['n_fragments']} fragment(s))")
    for name, key in (("material line", "line_angle"), ("int L/I", "theta_omega"), ("principal axis", "axis_angle")):
        row = [f"{np.degrees(angle_between(t, s[key], t[0], te)):7.1f}" for te in (230.0, min(290.0, t[-1]))]
        if np.isfinite(tc) and tc + 230 <= t[-1]:
            row.append(f"{np.degrees(angle_between(t, s[key], tc, tc + 230.0)):7.1f}")
        else:
            row.append("    n/a")
        print(f"  {name:15s} by t = 230: {row[0]} deg; by t = {min(290.0, t[-1]):g}: {row[1]} deg; "
              f"contact .. contact + 230: {row[2]} deg")
    if np.isfinite(tc):
        print(f"  contact .. t = {t[-1]:g}: material line {np.degrees(angle_between(t, s['line_angle'], tc, t[-1])):.1f} deg, "
              f"int L/I {np.degrees(angle_between(t, s['theta_omega'], tc, t[-1])):.1f} deg, "
              f"principal axis {np.degrees(angle_between(t, s['axis_angle'], tc, t[-1])):.1f} deg")
        print(f"  before contact: material line {np.degrees(angle_between(t, s['line_angle'], t[0], tc)):.1f} deg, "
              f"int L/I {np.degrees(angle_between(t, s['theta_omega'], t[0], tc)):.1f} deg")
    ks = range(0, len(t), max(1, len(t) // 10))
    print("  orbital share of L (drop centres' orbit / total): " + " ".join(
        f"t={t[k]:g}: {orbital_fraction(ds['x'].values[k], ds['v'].values[k], m, a, b):.2f}" for k in ks))
    print("  principal axis minus material line: " + " ".join(
        f"t={t[k]:g}: {np.degrees(s['axis_angle'][k] - s['line_angle'][k]):.0f}" for k in ks))
    panels.append((f"{label} (contact t = {tc:.3g})", s))
print("wrote", plot_rotation(panels, sys.argv[1]))
