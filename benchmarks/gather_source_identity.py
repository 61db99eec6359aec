"""Print the generated gather-form loops (``_loop_k``) of a few scenes, to compare two checkouts as text.

    PYTHONPATH=/work/main python benchmarks/gather_source_identity.py /work/main > old.txt   # old code
    python benchmarks/gather_source_identity.py . > new.txt                                   # this tree
    diff old.txt new.txt && echo identical

Plans each scene without compiling (``build_from_file(..., compile=False)``, then the code generator) and
prints every ``@numba.njit`` block that defines ``_loop_<k>``: the gather form that every run on several
threads used before the symmetric loops, and every run of a loop with a third-party term still uses.
"""
import os
import re
import sys

from sphframe.scenario import build as B
from sphframe.scenario.build import build_from_file

CASES = [("taylor_green_2d.yaml", ["particles.0.initial_condition.n_per_side=10", "kernel.h=0.1"]),
         ("drop_formation.yaml", ["particles.0.initial_condition.n_per_side=10",
                                  "particles.0.initial_condition.side=7.0"]),
         ("dam_break_2d.yaml", [])]


def main(root):
    for name, sets in CASES:
        plan = build_from_file(os.path.join(root, "scenarios", name), sets, compile=False)
        src, _ = B._compile_loops(plan)
        print(f"# {name}")
        for block in re.split(r"\n\n\n", src):
            if re.search(r"def _loop_\d+\(", block):
                print(block)
                print("=====")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
