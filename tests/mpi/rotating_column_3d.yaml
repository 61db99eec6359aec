# A 3D case for the MPI tests: a weakly compressible water column, free in x and y and periodic along z
# (the long axis, so the slabs are cut along the periodic axis), spinning about z with a jittered lattice.
sphframe: 1
name: rotating_column_3d
description: 3D rotating column, periodic along z, free in x and y (MPI trajectory test)
domain: {dim: 3, bounds: [[-1.0, 1.0], [-1.0, 1.0], [0.0, 3.0]]}
boundaries:
  - {name: periodic, axes: [z]}
  - {name: free, axes: [x, y]}
particles:
  - group: fluid
    initial_condition: {name: lattice, lower: [-0.75, -0.75, 0.0], upper: [0.75, 0.75, 3.0], spacing: 0.25,
                        density: 1.0, angular_velocity: 1.0, jitter: 0.1, seed: 3}
kernel: {name: quintic_spline, h: 0.25}
equation_of_state: {name: tait, rho0: 1.0, c0: 10.0, gamma: 7.0}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: morris_viscosity, nu: 0.01}
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 10.0}
output: {path: rotating_column_3d.nc, every: 1.0}
