"""``solid_wall``'s ``velocity: mirror``: the fluid velocity that the no-slip (or free-slip) condition reflects is
the fluid's velocity at each wall particle's mirror image across the surface, from a linear least-squares
fit to its fluid neighbours, so a linear velocity field is continued into the wall exactly, whatever the
particles' arrangement; the Shepard mean of Adami et al. (2012) (the default) is exact only where the
fluid's neighbours sit symmetrically about the mirror point.

In the flows measured so far (the cylinder channel's approach flow, circular Couette) the two give the same
result (docs/engineering.md, "The approach flow", session 14); these tests check the fit itself and its refusal
on MPI ranks.
"""
from __future__ import annotations

import numpy as np
import pytest

SCENE = """
sphframe: 1
name: mirror_wall
description: disordered fluid over a floor and around a disc
domain: {{dim: 2, bounds: [[0.0, 1.0], [0.0, 0.6]]}}
boundaries:
  - name: solid_wall
    group: floor
    condition: {condition}
    velocity: {velocity}
    region: {{type: half_space, point: [0.0, 0.0], normal: [0.0, 1.0]}}
  - name: solid_wall
    group: disc
    condition: {condition}
    velocity: {velocity}
    layout: rings
    region: {{type: circle, center: [0.5, 0.35], radius: 0.12}}
particles:
  - group: fluid
    initial_condition:
      name: fill
      region: {{type: difference, of: [{{type: box, lower: [0.0, 0.0], upper: [1.0, 0.6]}},
                                      {{type: circle, center: [0.5, 0.35], radius: 0.12}}]}}
      spacing: 0.02
      density: 1.0
kernel: {{name: quintic_spline, h: 0.02}}
equation_of_state: {{name: tait, rho0: 1.0, c0: 10.0, gamma: 7.0}}
terms:
  - {{name: continuity_density}}
  - {{name: pressure_gradient}}
  - {{name: morris_viscosity, nu: 0.01}}
integrator: {{name: leapfrog, dt: {{cfl: 0.25}}}}
run: {{end_time: 0.01}}
"""

G = np.array([[0.3, 1.7], [-0.4, 0.2]])     # v = v0 + G (x - x0): a general linear field
V0, X0 = np.array([0.05, -0.02]), np.array([0.5, 0.3])


def _linear(x):
    return V0[None, :] + (x - X0[None, :]) @ G.T


def _scene(tmp_path, velocity, condition="no_slip", jitter=0.3, seed=1):
    from sphframe.scenario.build import build_from_file

    p = tmp_path / f"{velocity}_{condition}.yaml"
    p.write_text(SCENE.format(velocity=velocity, condition=condition))
    sim = build_from_file(str(p))
    sim.initialise()
    walls = [b for b in sim.boundaries if b.name == "solid_wall"]
    fl = walls[0]._fluid_rows
    f = sim.fields
    rng = np.random.default_rng(seed)
    f["x"][fl] += rng.uniform(-jitter, jitter, (len(fl), 2)) * 0.02     # a disordered fluid
    f["v"][fl] = _linear(f["x"][fl])
    sim.neighbours_within(sim.kernel.support)  # the neighbour list of the moved particles
    return sim, walls


def _interior(sim, w):
    """Wall particles away from the fluid box's ends and less than 2 spacings deep (the deeper ones may have no
    fluid neighbour within the support once the fluid is jittered, and keep the wall's own velocity)."""
    x = sim.fields["x"][w.offset:w.offset + w.count]
    return (x[:, 0] > 0.15) & (x[:, 0] < 0.85) & (w._depth < 2.0 * 0.02)


def _mirror_points(sim, w):
    x = sim.fields["x"][w.offset:w.offset + w.count]
    return x + 2.0 * w._depth[:, None] * w.normals(x)


@pytest.mark.parametrize("velocity", ["mirror", "shepard"])
def test_no_slip_continues_a_linear_field_exactly_only_with_mirror(tmp_path, velocity):
    """No slip, a fixed wall: the wall particle's velocity is 2 * 0 - v(x_m) with v the fluid's linear field
    at the mirror point x_m = x_w + 2 d n; 'mirror' gives it to round-off on a disordered fluid (the floor
    and the rings of a disc), 'shepard' misses it by a few per cent of the field's variation."""
    sim, walls = _scene(tmp_path, velocity)
    for w in walls:
        w.prepare(sim, ("v",))
        got = sim.fields["v"][w.offset:w.offset + w.count]
        want = -_linear(_mirror_points(sim, w))
        sel = _interior(sim, w)
        assert sel.sum() > 50
        err = np.abs(got[sel] - want[sel]).max() / np.abs(G).max() / 0.02   # in units of |G| dx
        if velocity == "mirror":
            assert err < 1e-8, (w.params.group, err)
        else:
            assert err > 0.05, (w.params.group, err)


def test_free_slip_mirror_reflects_the_normal_part_keeps_the_tangential(tmp_path):
    """Free slip with 'mirror': v_w = v_m + 2 [(0 - v_m) . n] n, v_m the fit at the mirror point."""
    sim, walls = _scene(tmp_path, "mirror", condition="free_slip")
    for w in walls:
        w.prepare(sim, ("v",))
        x = sim.fields["x"][w.offset:w.offset + w.count]
        n = w.normals(x)
        vm = _linear(_mirror_points(sim, w))
        want = vm - 2.0 * np.sum(vm * n, axis=1)[:, None] * n
        got = sim.fields["v"][w.offset:w.offset + w.count]
        sel = _interior(sim, w)
        assert np.abs(got[sel] - want[sel]).max() < 1e-8 * np.abs(G).max() * 0.02


def test_mirror_fit_matches_a_naive_least_squares_fit(tmp_path):
    """The generated fit against numpy's lstsq over every fluid particle within the support of the mirror point
    (the fit takes its host's neighbour list, which can miss a particle at the support's edge, of weight
    < 1e-4 of the centre's), on a non-linear field, so that the fit is a real fit."""
    from sphframe.builtin.boundaries.solid_wall import MIRROR_TOL, _solid_module_for

    sim, walls = _scene(tmp_path, "mirror")
    f = sim.fields
    fl = walls[0]._fluid_rows
    f["v"][fl] = np.column_stack([np.sin(7 * f["x"][fl, 0]) * f["x"][fl, 1] ** 2, np.cos(5 * f["x"][fl, 1])])
    k = sim.kernel
    start, idx = sim.neighbours_within(k.support)
    inv_h, cw, _ = k.constants(sim.dim)
    checked = 0
    for w in walls:
        w0, w1 = w.offset, w.offset + w.count
        xm = _mirror_points(sim, w)
        got, ok = _solid_module_for(type(k)).solid_mirror(
            f["x"], sim.box, sim.periodic_mask, start, idx, w0, w1, w._solid, f["v"], xm, inv_h, cw,
            float(k.q_max), MIRROR_TOL)
        sel = _interior(sim, w)
        assert ok[sel].all()
        for a in np.nonzero(sel)[0][::5]:
            e = f["x"][fl] - xm[a]
            r = np.linalg.norm(e, axis=1)
            near = r < float(k.support)
            W = np.asarray(k.w(r[near], 2), float)
            B = np.column_stack([np.ones(near.sum()), e[near]]) * np.sqrt(W)[:, None]
            c = np.linalg.lstsq(B, f["v"][fl][near] * np.sqrt(W)[:, None], rcond=None)[0]
            assert np.allclose(got[a], c[0], rtol=0, atol=1e-4), (w.params.group, a, got[a], c[0])
            checked += 1
    assert checked > 20


def test_mirror_on_mpi_ranks_is_refused_naming_the_yaml_path(tmp_path):
    """The fit takes a fluid particle's neighbour list, which a ghost row lacks on an MPI rank: ``sphframe run`` on
    several ranks refuses it before the first step (exit 2), naming the wall's YAML path and the valid choice."""
    from sphframe.errors import ScenarioError
    from sphframe.parallel.run import _refuse_unsupported
    from sphframe.scenario.build import build_from_file

    p = tmp_path / "m.yaml"
    p.write_text(SCENE.format(velocity="mirror", condition="no_slip"))
    with pytest.raises(ScenarioError) as e:
        _refuse_unsupported(build_from_file(str(p)))
    assert e.value.exit_code == 2 and e.value.path == "boundaries[0].velocity" and "'shepard'" in str(e.value)
    p.write_text(SCENE.format(velocity="shepard", condition="no_slip"))
    _refuse_unsupported(build_from_file(str(p)))   # the default runs on ranks


def test_mirror_fit_does_not_depend_on_the_neighbour_lists_skin(tmp_path):
    """Lists built 1.0, 1.15 and 1.3 times the support give the same fit to the last bit: entries beyond the
    support (the Verlet skin's) are skipped, as in the Shepard sums (bitwise restarts rely on it)."""
    from sphframe.builtin.boundaries.solid_wall import MIRROR_TOL, _solid_module_for
    from sphframe.neighbours.cell_list import build_neighbour_list

    sim, walls = _scene(tmp_path, "mirror")
    f, k = sim.fields, sim.kernel
    inv_h, cw, _ = k.constants(sim.dim)
    for w in walls:
        xm = _mirror_points(sim, w)
        outs = []
        for grow in (1.0, 1.15, 1.3):
            start, idx = build_neighbour_list(f["x"], float(k.support) * grow, sim._lo, sim._hi, sim.periodic_mask)
            outs.append(_solid_module_for(type(k)).solid_mirror(
                f["x"], sim.box, sim.periodic_mask, start, idx, w.offset, w.offset + w.count, w._solid, f["v"], xm,
                inv_h, cw, float(k.q_max), MIRROR_TOL))
        for out, ok in outs[1:]:
            assert np.array_equal(ok, outs[0][1]) and np.array_equal(out, outs[0][0]), w.params.group
