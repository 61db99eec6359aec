"""sigma of the slab's initial lattice (t = 0, no run: 32 x 48 particles, spacing 0.75, T = 0.2) from the
pair forces, for the seed's open choices of cohesion range H and kernel-support convention.

    python benchmarks/sigma_lattice_variants.py             # the former Lucy set-up (overrides of the slab scenario)
    python benchmarks/sigma_lattice_variants.py wendland    # the seed set-up: Wendland C2 (scenarios/slab_vdw_2d.yaml)
    python benchmarks/sigma_lattice_variants.py temperature # the seed set-up at lattice temperatures 0.2-0.4
"""
import sys

from sphframe.analysis import pressure_tensor as pt
from sphframe.scenario.build import build_from_file

# Lucy: h is the support radius, and so is the cohesion term's smoothing_length
L0 = ["kernel={name: lucy, h: 3.0}", "terms.4.work=reversible", "integrator.dt={cfl: 0.1, force: 0.1}"]
LUCY = [
    ("h = 3 support, H = 6 (the former seed)", L0 + ["terms.1.smoothing_length=6.0"]),
    ("h = 3 support, H = 4.5", L0 + ["terms.1.smoothing_length=4.5"]),
    ("h = 3 support, H = 3 (H = h)", L0 + ["terms.1.smoothing_length=3.0"]),
    ("h = 3 smoothing length: support 6, H support 12", L0 + ["kernel={name: lucy, h: 6.0}",
                                                               "terms.1.smoothing_length=12.0"]),
]
# Wendland C2: `support` is the support radius, the cohesion term's smoothing_length is half its support
WC2 = ["kernel={name: wendland_c2, support: 3.0}", "terms.4.work=dissipative"]
WENDLAND = [
    ("h = 3 support, H = 6 support (seed)", WC2 + ["terms.1.smoothing_length=3.0"]),
    ("h = 3 support, H = 4.5 support", WC2 + ["terms.1.smoothing_length=2.25"]),
    ("h = 3 support, H = 3 support (H = h)", WC2 + ["terms.1.smoothing_length=1.5"]),
    ("h = 3 smoothing length: support 6, H support 12",
     ["kernel={name: wendland_c2, support: 6.0}", "terms.4.work=dissipative", "terms.1.smoothing_length=6.0"]),
]
SEED = WC2 + ["terms.1.smoothing_length=3.0"]
TEMPERATURE = [(f"seed set-up, lattice at T = {T}", SEED + [f"particles.0.initial_condition.temperature={T}"])
               for T in (0.2, 0.25, 0.3, 0.35, 0.4)]
CHOICE = {"wendland": WENDLAND, "temperature": TEMPERATURE}
for name, over in CHOICE.get(sys.argv[1] if sys.argv[1:] else "", LUCY):
    sim = build_from_file("scenarios/slab_vdw_2d.yaml", over)
    r = pt.slab_surface_tension(pt.pair_forces(sim))
    parts = ", ".join(f"{k.split(':')[1]} {v:.3f}" for k, v in r["by_term"].items())
    print(f"{name:50s} sigma = {r['sigma']:.3f}  ({parts})", flush=True)
