"""Child process: the warm CPU cost of a scenario's steps.

    python benchmarks/_warm_step_cost.py SCENARIO STEPS

Builds the scenario (its loops from the cache), runs 5 steps, then prints one JSON object with the
CPU (process_time) and wall milliseconds per step over the next STEPS steps.  Run it alternately
for two checkouts (PYTHONPATH=OTHER for the other) with NUMBA_NUM_THREADS=1.
"""
import json
import sys
import time

from sphframe.scenario.build import build_from_file

sim = build_from_file(sys.argv[1])
sim.run(max_steps=5)
steps = int(sys.argv[2])
c0, t0 = time.process_time(), time.perf_counter()
sim.run(max_steps=steps)
print(json.dumps({"cpu_ms_per_step": (time.process_time() - c0) / steps * 1e3,
                  "wall_ms_per_step": (time.perf_counter() - t0) / steps * 1e3}))
