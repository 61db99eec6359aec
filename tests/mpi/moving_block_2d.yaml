# A block of fluid carried along the periodic x axis at uniform speed: the particles pile into one
# rank's slab, so a 2-rank run must rebalance its slabs (MPI test of the load balance).
sphframe: 1
name: moving_block_2d
description: fluid block moving along a periodic axis (MPI rebalance test)
domain: {dim: 2, bounds: [[0.0, 2.0], [0.0, 1.0]]}
boundaries:
  - {name: periodic, axes: [x]}
  - {name: free, axes: [y]}
particles:
  - group: fluid
    initial_condition: {name: lattice, lower: [0.0, 0.0], upper: [1.0, 1.0], spacing: 0.05, density: 1.0,
                        velocity: [1.0, 0.0]}
kernel: {name: quintic_spline, h: 0.05}
equation_of_state: {name: tait, rho0: 1.0, c0: 10.0, gamma: 7.0}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: morris_viscosity, nu: 0.01}
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 1.0}
output: {path: moving_block_2d.nc, every: 0.1}
