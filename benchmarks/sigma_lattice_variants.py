"""sigma of the slab's initial lattice (t = 0, no run: 32 x 48 particles, spacing 0.75, T = 0.2) from the
pair forces, for the seed's open choices of cohesion range H and kernel-support convention.

    python benchmarks/sigma_lattice_variants.py
"""
from sphframe.analysis import pressure_tensor as pt
from sphframe.scenario.build import build_from_file

VARIANTS = [
    ("h = 3 support, H = 6 (shipped)", []),
    ("h = 3 support, H = 4.5", ["terms.1.smoothing_length=4.5"]),
    ("h = 3 support, H = 3 (H = h)", ["terms.1.smoothing_length=3.0"]),
    ("h = 3 smoothing length: support 6, H support 12", ["kernel.h=6.0", "terms.1.smoothing_length=12.0"]),
]
for name, over in VARIANTS:
    sim = build_from_file("scenarios/slab_vdw_2d.yaml", over)
    r = pt.slab_surface_tension(pt.pair_forces(sim))
    parts = ", ".join(f"{k.split(':')[1]} {v:.3f}" for k, v in r["by_term"].items())
    print(f"{name:50s} sigma = {r['sigma']:.3f}  ({parts})", flush=True)
