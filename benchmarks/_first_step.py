"""Child process: import sphframe, build a scenario, run one step; print wall-clock stamps (JSON).

    python benchmarks/_first_step.py SCENARIO [--set k=v ...]

The parent records time.time() just before it starts this process, so that
(first_step_done - launch) is the time from process start to the first finished step.
"""
import time

T0 = time.time()
import json  # noqa: E402
import sys  # noqa: E402


def main():
    args = sys.argv[1:]
    path, sets = args[0], [a for k, a in enumerate(args[1:]) if k % 2 == 1]
    from sphframe.scenario.build import build_from_file

    t_import = time.time()
    sim = build_from_file(path, sets)
    t_build = time.time()
    sim.run(max_steps=1)
    t_first = time.time()
    print(json.dumps({"interpreter_start": T0, "imported": t_import, "built": t_build, "first_step_done": t_first,
                      "first_step_wall": sim.stats.first_step_wall, "build_time": sim.stats.build_time,
                      # numba's compile time inside the step loop (None for code before RunStats had it)
                      "compile_time_in_loop": getattr(sim.stats, "compile_time", None),
                      "n": int(sim.n)}))


if __name__ == "__main__":
    main()
