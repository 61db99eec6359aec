"""Figure docs/figures/collision_map.png: the collision-outcome map of a `sphframe study --metric collision`
of scenarios/binary_collision_map.yaml, with the Ashgriz & Poo (1990) boundaries and the seed's case.

    python benchmarks/collision_map.py docs/figures/collision_map.png map_study.nc [more studies ...] \
        --D 14.22 --sigma 7.1 --rho 1.836

(D = 2 R_eq and the central density of the 16 x 16 drop, drop16.nc at t = 150; sigma: the seed's 7.1.)
The seed's case is drawn at We = rho U^2 D / sigma with its own drop (rho 1.831, D 37.6, U 0.26,
x = 36/37.6), and, for comparison, with U = 0.52 and 1.04 (seed resolution, all coalesce).
"""
import argparse

import xarray as xr

from sphframe.analysis.collision import plot_outcome_map, study_points

ap = argparse.ArgumentParser()
ap.add_argument("png")
ap.add_argument("studies", nargs="+")
ap.add_argument("--D", type=float, required=True)
ap.add_argument("--sigma", type=float, default=7.1)
ap.add_argument("--rho", type=float, required=True)
a = ap.parse_args()
pts = []
for path in a.studies:
    ds = xr.open_dataset(path)
    pts += study_points(ds, a.D, a.sigma, a.rho)
for We, x, code, lab in pts:
    print(f"We = {We:7.3f}  x = {x:4.2f}  {lab:10s}  outcome {code}")
seed = lambda U: 1.831 * U * U * 37.6 / 7.1  # noqa: E731
marks = [(seed(0.26), 36 / 37.6, "seed (U = 0.26)"), (seed(0.52), 36 / 37.6, "U = 0.52"),
         (seed(1.04), 36 / 37.6, "U = 1.04")]
print("wrote", plot_outcome_map(pts, a.png, marks=marks,
                                title=f"16x16 drops (D = {a.D:g}), sigma = {a.sigma:g}; {ds.attrs.get('machine', '')[:40]}"))
