# A water column collapsing in a narrow tank (taller than wide, so 2 ranks cut it with a horizontal slab
# boundary), with every kind of probe: point probes and water-height gauges across the cut, the surge
# front, the force of the water on the left wall (a box of the wall group) and on the whole tank
# (several blocks of wall particles).  MPI test of the probes (tests/mpi/test_probes_mpi.py).
sphframe: 1
name: probes_tank_2d
description: column collapse in a narrow tank with probes (MPI probe test)
domain: {dim: 2, bounds: [[0.0, 1.5], [0.0, 3.0]]}
boundaries:
  - {name: no_slip_wall, axes: [x, y], condition: free_slip}
particles:
  - group: water
    initial_condition: {name: hydrostatic_lattice, lower: [0.0, 0.0], upper: [1.0, 2.0], spacing: 0.1,
                        density: 1.0, gravity: 1.0}
kernel: {name: quintic_spline, h: 0.1}
equation_of_state: {name: tait, rho0: 1.0, c0: 14.142135623730951, gamma: 7.0}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: monaghan_artificial_viscosity, alpha: 0.1, beta: 0.0}
  - {name: body_force, acceleration: [0.0, -1.0]}
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 1.0}
output: {path: probes_tank_2d.nc, every: 0.05}
probes:
  every_steps: 2
  buffer: 4
  gauges:
    - {name: front, kind: front, group: water, axis: 0}
    - {name: top, kind: front, group: water, axis: 1, half_spacing: false}
    - {name: H_column, kind: height, position: [0.5, 0.0]}
    - {name: H_edge, kind: height, position: [1.05, 0.0]}
    - {name: P_low, kind: point, position: [0.5, 0.45]}
    - {name: P_cut, kind: point, position: [0.35, 1.2], fields: [p, v]}
    - {name: P_raw, kind: point, position: [0.7, 1.5], shepard: false}
    - {name: left_wall, kind: force, group: wall, lower: [-1.0, -1.0], upper: [0.0, 4.0], centre: [0.0, 0.0]}
    - {name: tank, kind: force, group: wall, viscous: false}
