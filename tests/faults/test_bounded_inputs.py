"""No input can hang sphframe or exhaust its memory (issue 15, item 7), and the smaller messages of
item 9.  Every case ends within its subprocess timeout with exit 2 and one 'error:' line (or a
warning, for validate), never a traceback."""
import os
import socket
import threading

import pytest

from faultkit import assert_clean, cli, sph, tiny_text


def test_a_fifo_is_refused_as_a_scenario_and_as_an_extends_base(tmp_path):
    fifo = tmp_path / "base.fifo"
    os.mkfifo(fifo)
    r = sph("validate", fifo, timeout=60)
    assert_clean(r, 2)
    assert "named pipe" in r.stderr
    child = tmp_path / "child.yaml"
    child.write_text("extends: base.fifo\nname: child\n")
    r = sph("validate", child, timeout=60)
    assert_clean(r, 2)
    assert "named pipe" in r.stderr


def test_dev_zero_and_a_huge_file_are_refused(tmp_path):
    r = cli("validate", "/dev/zero", timeout=60)
    assert_clean(r, 2)
    assert "device" in r.stderr
    child = tmp_path / "child.yaml"
    child.write_text("extends: /dev/zero\nname: child\n")
    r = cli("validate", child, timeout=60)
    assert_clean(r, 2)
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * (5 * 1024 * 1024) + "\n")
    r = cli("validate", big, timeout=60)
    assert_clean(r, 2)
    assert "limited to" in r.stderr


def test_a_diamond_of_extends_reads_each_file_once(tmp_path):
    (tmp_path / "l30.yaml").write_text(tiny_text())
    for i in range(29, -1, -1):  # 30 files, each extending 4 copies of the next: 4^30 paths
        (tmp_path / f"l{i}.yaml").write_text(f"extends: [l{i + 1}.yaml, l{i + 1}.yaml, l{i + 1}.yaml, l{i + 1}.yaml]\n")
    r = cli("validate", tmp_path / "l0.yaml", timeout=120)
    assert_clean(r, 0)
    assert "is valid" in r.stdout


def test_too_many_extends_are_refused(tmp_path):
    (tmp_path / "base.yaml").write_text(tiny_text())
    (tmp_path / "wide.yaml").write_text("extends: [" + ", ".join(["base.yaml"] * 2000) + "]\n")
    r = cli("validate", tmp_path / "wide.yaml", timeout=60)
    assert_clean(r, 2)
    assert "at most" in r.stderr
    for i in range(300):  # a chain of 300 distinct files
        (tmp_path / f"c{i}.yaml").write_text(f"extends: c{i + 1}.yaml\n" if i < 299 else tiny_text())
    r = cli("validate", tmp_path / "c0.yaml", timeout=60)
    assert_clean(r, 2)
    assert "more than" in r.stderr and "files" in r.stderr


def _three_groups(n_per_side):
    text = tiny_text()
    g = "  - group: fluid\n    initial_condition: {name: taylor_green_vortex, n_per_side: 12, U: 1.0, density: 1.0}\n"
    assert g in text
    groups = "".join(g.replace("fluid", f"g{k}").replace("n_per_side: 12", f"n_per_side: {n_per_side}")
                     for k in range(3))
    return text.replace(g, groups)


def test_the_particle_cap_is_checked_before_allocation(tmp_path):
    p = tmp_path / "three.yaml"
    p.write_text(_three_groups(12))
    r = cli("validate", p, env={"SPHFRAME_MAX_PARTICLES": "300"}, timeout=60)
    assert_clean(r, 2)
    assert "particles[2]" in r.stderr and "432" in r.stderr and "cap of 300" in r.stderr


@pytest.mark.slow
def test_three_groups_of_15_million_particles_are_refused(tmp_path):
    p = tmp_path / "three.yaml"
    p.write_text(_three_groups(3873))  # 3 x 1.5e7
    r = cli("validate", p, timeout=600)
    assert_clean(r, 2)
    assert "particles[" in r.stderr and ("GB" in r.stderr or "cap" in r.stderr)


def test_study_caps(scene):
    vary = []
    for key in ("run.end_time", "terms.2.nu", "kernel.h", "equation_of_state.c0", "equation_of_state.gamma"):
        vary += ["--vary", f"{key}=" + ",".join(str(1 + k) for k in range(100))]
    r = cli("study", scene, *vary, "--no-dask", timeout=60)  # 1e10 cases
    assert_clean(r, 2)
    assert "1e+10 cases" in r.stderr and "--max-cases" in r.stderr
    r = cli("study", scene, "--vary", "run.end_time=0.01,0.02", "--repeat", "1000000000", "--no-dask", timeout=60)
    assert_clean(r, 2)
    assert "--repeat" in r.stderr
    r = cli("study", scene, "--vary", "run.end_time=0.01,0.02", "--workers", "100000", timeout=60)
    assert_clean(r, 2)
    assert "--workers" in r.stderr


def test_a_silent_listener_as_dask_scheduler_times_out(scene):
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    held = []

    def accept():
        try:
            while True:
                held.append(srv.accept()[0])  # accept, and never say anything
        except OSError:
            pass

    threading.Thread(target=accept, daemon=True).start()
    try:
        port = srv.getsockname()[1]
        r = sph("study", scene, "--vary", "run.end_time=0.01,0.02", "--scheduler", f"tcp://127.0.0.1:{port}",
                env={"SPHFRAME_DASK_TIMEOUT": "3"}, timeout=120)
    finally:
        srv.close()
        for c in held:
            c.close()
    assert_clean(r, 2)
    assert "did not answer within 3 s" in r.stderr


def test_plot_panel_cap(run_copy, tmp_path):
    r = cli("plot", run_copy, "--sequence", "100000", "-o", tmp_path / "p.png", timeout=60)
    assert_clean(r, 2)
    assert "--sequence" in r.stderr
    assert not (tmp_path / "p.png").exists()


def test_smaller_messages(scene):
    r = cli("validate", scene, "--set", "kernel.h=1e308", timeout=60)
    assert_clean(r, 2)
    assert "Numerical result out of range" not in r.stderr and "overflow" in r.stderr
    r = cli("validate", scene, "--set", "extends=other.yaml", timeout=60)
    assert_clean(r, 2)
    assert "did you mean" not in r.stderr and "cannot be set with --set" in r.stderr
    r = cli("validate", scene, "--set", "integrator.dt={fixed: 1.0e-16}", "--set", "run.end_time=1.0", timeout=60)
    assert_clean(r, 0)
    assert "warning: the run would take about 1e+16 steps" in r.stderr


def test_validate_compile_estimates_an_adaptive_step(scene):
    """An adaptive step cannot be estimated without building the scene: ``validate --compile`` does,
    and warns on an absurd step count from the first step; the same scene with a short end does not."""
    r = cli("validate", scene, "--compile", "--set", "run.end_time=1.0e14", timeout=120)
    assert_clean(r, 0)
    assert "warning: the run would take about" in r.stderr and "adaptive step at the start" in r.stderr
    r = cli("validate", scene, "--compile", "--set", "run.end_time=0.03", timeout=120)
    assert_clean(r, 0)
    assert "would take about" not in r.stderr
