"""The scenario's probes in a run on 2 MPI ranks against the serial run: every kind of gauge (point
probes, water-height gauges, surge fronts, forces and moments on a wall's box and on a whole tank,
several blocks of wall particles), across the ranks' cut, with forced frames (the probe buffer fills
before the next frame), in a periodic scene (minimum image, the periodic force path), and a restart on
another rank count.  The ranks gather each gauge's candidates to rank 0, which runs the serial
measurement on them in global-id order (sphframe/parallel/probes.py): bit for bit the serial samples."""
import numpy as np
import pytest

pytest.importorskip("mpi4py", reason="the MPI tests need mpi4py and an MPI (pip install -e '.[test]' brings both)")

from mpitools import HERE, SCENARIOS, assert_bitwise_same_run, cli, frames, run, serial  # noqa: E402

TANK = HERE / "probes_tank_2d.yaml"
#: frames every 0.05 in time, samples every 2 steps with a buffer of 4: the buffer forces frames
TIMED = ["output.every=0.05", "output.every_steps=null"]

TG_PROBES = """
probes:
  every_steps: 5
  gauges:
    - {name: P_corner, kind: point, position: [0.01, 0.99]}
    - {name: H, kind: height, position: [0.02, 0.0], top: 1.0}
    - {name: F, kind: force, group: fluid, lower: [0.3, 0.0], upper: [0.45, 1.0], centre: [0.5, 0.5]}
    - {name: front, kind: front, group: fluid, axis: 1}
"""


@pytest.fixture(scope="module")
def serial_tank(tmp_path_factory):
    out = tmp_path_factory.mktemp("probes1") / "tank1.nc"
    serial(TANK, out, sets=TIMED)
    return out


def _probe_names(data):
    return sorted(k for k in data if k.startswith("probe_") and k not in ("probe_time", "probe_step"))


def test_every_probe_kind_on_two_ranks_is_the_serial_series(serial_tank, tmp_path):
    out = tmp_path / "tank2.nc"
    run(2, "run", TANK, "-o", out, *cli(sets=TIMED))
    assert_bitwise_same_run(serial_tank, out)  # the probe series and the trajectories, bit for bit
    d, attrs = frames(out)
    assert attrs["mpi_ranks"] == 2 and attrs["mpi_decomposition"] == "slabs along axis 1"
    steps = d["probe_step"][d["probe_step"] >= 0]
    assert np.array_equal(np.unique(steps), np.arange(0, 101, 2))  # every sample taken
    assert d["x"].shape[0] > 5  # frames forced by the full buffer (every 0.05 alone: 4 frames)
    names = _probe_names(d)
    assert len(names) == 16
    for k in names:  # every series sampled at every sample step
        v = d[k][d["probe_step"] >= 0]
        assert np.all(np.isfinite(v)), k
    tank = d["probe_tank_force"][d["probe_step"] >= 0]
    assert abs(tank[0, 1] + 2.0) < 0.05  # at rest: the water's weight on the tank (2 x 1 x rho g = 2 per depth)
    assert np.ptp(tank[:, 1]) > 0.1
    assert np.ptp(d["probe_P_cut_p"][d["probe_step"] >= 0]) > 0


def test_probes_in_a_periodic_scene_on_two_ranks(tg_file, tmp_path):
    scen = tmp_path / "tg_probes.yaml"
    scen.write_text(tg_file.read_text() + TG_PROBES)
    a, b = tmp_path / "p1.nc", tmp_path / "p2.nc"
    serial(scen, a)
    run(2, "run", scen, "-o", b, *cli())
    assert_bitwise_same_run(a, b)
    d, _ = frames(b)
    f = d["probe_F_force"][d["probe_step"] >= 0]
    assert np.all(np.isfinite(f)) and np.abs(f).max() > 1e-3
    assert np.all(np.isfinite(d["probe_P_corner_v"][d["probe_step"] >= 0]))


def test_probe_series_continues_on_another_rank_count(serial_tank, tmp_path):
    out = tmp_path / "tank.nc"
    serial(TANK, out, max_steps=50, sets=TIMED)
    run(2, "run", TANK, "--restart", out, *cli(50, sets=TIMED))
    a, b = _series(serial_tank), _series(out)  # (the records differ: the first segment's last frame)
    assert sorted(a.data_vars) == sorted(b.data_vars) and len(a.data_vars) == 17
    assert np.array_equal(a["probe_time"].values, b["probe_time"].values)
    for k in a.data_vars:
        assert np.array_equal(a[k].values, b[k].values), k
    assert np.array_equal(b["probe_step"].values, np.arange(0, 101, 2))


def _series(path):
    from sphframe.output.reader import open_run
    from sphframe.probes.recorder import probe_series

    with open_run(str(path)) as ds:
        return probe_series(ds).load()


#: the 3D case: scenarios/dam_break_3d.yaml's gauges (heights, a point probe) coarsened, sampled every 3
#: steps, with forces and 3D moments on the obstacle and on a box of the tank, and the surge front
DAM3D_GAUGES = """    - {name: F_obstacle, kind: force, group: obstacle, centre: [0.74, 0.5, 0.0]}
    - {name: F_back, kind: force, group: tank, lower: [3.2, -1.0, -1.0], upper: [5.0, 2.0, 2.0], viscous: false}
    - {name: front, kind: front, group: water, axis: 0}
"""


@pytest.mark.slow
def test_probes_3d_two_solid_walls_on_two_ranks(tmp_path):
    text = (SCENARIOS / "dam_break_3d.yaml").read_text()
    for a, b in (("spacing: 0.05", "spacing: 0.1"), ("h: 0.06}", "h: 0.12}"), ("  every: 0.005", "  every_steps: 3")):
        assert a in text
        text = text.replace(a, b)
    scen = tmp_path / "dam3d.yaml"
    scen.write_text(text.rstrip("\n") + "\n" + DAM3D_GAUGES)
    a, b = tmp_path / "d1.nc", tmp_path / "d2.nc"
    sets = ["output.every=null", "output.every_steps=20"]
    serial(scen, a, max_steps=40, sets=sets)
    run(2, "run", scen, "-o", b, *cli(40, sets))
    assert_bitwise_same_run(a, b)
    d, _ = frames(b)
    m = d["probe_F_back_moment"][d["probe_step"] >= 0]
    assert m.shape[-1] == 3 and np.all(np.isfinite(m)) and np.abs(m).max() > 1.0
