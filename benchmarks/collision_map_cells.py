"""The 42 cells of the collision-outcome map as one study dimension (docs/reproduction.md, "Collision-outcome
map"): writes scenarios/studies/collision_map_cells.yaml, which ``sphframe study ... --vary @FILE`` reads.

    python benchmarks/collision_map_cells.py scenarios/studies/collision_map_cells.yaml [--D 14.13 --sigma 3.27 --rho 1.834]

The map is not a cartesian product (eta = 1 at We = 0.5, 2, 8, 20, 40, 60; eta = 0.3 and 0.1 at We = 8, 20,
40; all three x in {0, 0.5, 1}; head-on x = 0 at We = 100 and 150 for every eta), so its cells are one
dimension whose five keys change together: both drops' velocities, both centres and the shear viscosity.
Per cell: U = sqrt(We sigma / (rho D)) the relative velocity, half per drop, rounded to 4 decimals per drop;
b = x D; the centres sqrt((D + 3)^2 - b^2) apart along the motion, b across it, rounded to 4 decimals (the
rounding of benchmarks/collision_reclassify.py, so the runs are the same).  D = 14.13 and rho = 1.834 are the
16 x 16 drop's (drop16.nc at t = 150, `sphframe analyze drop16.nc`), sigma = 3.27 the model's slab value.
"""
import argparse
import math

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--D", type=float, default=14.13)
ap.add_argument("--sigma", type=float, default=3.27)
ap.add_argument("--rho", type=float, default=1.834)
a = ap.parse_args()

XS = (0.0, 0.5, 1.0)
cells = [(1.0, We, x) for x in XS for We in (0.5, 2, 8, 20, 40, 60)]
cells += [(eta, We, x) for eta in (0.3, 0.1) for x in XS for We in (8, 20, 40)]
cells += [(eta, We, 0.0) for eta in (1.0, 0.3, 0.1) for We in (100, 150)]
lines = [
    "# The 42 cells of the collision-outcome map (docs/reproduction.md, \"Collision-outcome map\"), one study",
    f"# dimension; written by `python benchmarks/collision_map_cells.py {a.out}` (D = {a.D:g}, sigma = {a.sigma:g},",
    f"# rho = {a.rho:g}); read by `sphframe study scenarios/binary_collision_map.yaml --vary @{a.out} ...`.",
    "# Per cell: both velocities (half of U each), both centres (b = x D across the motion), the shear viscosity.",
    "keys: [particles.0.initial_condition.velocity, particles.1.initial_condition.velocity,",
    "       particles.0.initial_condition.center, particles.1.initial_condition.center, terms.2.shear_viscosity]",
    "values:",
]
for eta, We, x in cells:
    half = round(0.5 * math.sqrt(We * a.sigma / (a.rho * a.D)), 4)
    b = x * a.D
    dist = math.sqrt((a.D + 3.0) ** 2 - b * b)
    c0, c1 = f"[{-dist / 2:.4f}, {b / 2:.4f}]", f"[{dist / 2:.4f}, {-b / 2:.4f}]"
    lines.append(f"  - [[{half}, 0.0], [{-half}, 0.0], {c0}, {c1}, {eta}]   # eta = {eta:g}, We = {We:g}, x = {x:g}, "
                 f"U = {2 * half:.4f}")
with open(a.out, "w") as fh:
    fh.write("\n".join(lines) + "\n")
print(f"wrote {a.out}: {len(cells)} cells")
