# Two blocks of water thrown at a floor (no pair forces), with penetration: error: the right block starts
# lower and goes through the floor at the first step, on the rank that owns the right half (slabs along x)
# only; the floor tilts slightly (normal (-0.01, 1)), so the deepest particle is the block's bottom-right
# one, a single particle (MPI test of a failure raised on one rank: tests/mpi/test_penetration_mpi.py).
sphframe: 1
name: throw_two_blocks
description: two blocks of water thrown at a floor, the right one lower (no pair forces)
domain: {dim: 2, bounds: [[0.0, 3.0], [0.0, 1.0]]}
boundaries:
  - name: solid_wall
    group: floor
    penetration: error
    region: {type: half_space, point: [0.0, 0.0], normal: [-0.01, 1.0]}
particles:
  - group: high
    initial_condition: {name: fill, region: {type: box, lower: [0.3, 0.5], upper: [1.3, 0.7]}, spacing: 0.05,
                        density: 1.0, velocity: [0.0, -20.0]}
  - group: low
    initial_condition: {name: fill, region: {type: box, lower: [1.9, 0.1], upper: [2.7, 0.3]}, spacing: 0.05,
                        density: 1.0, velocity: [0.0, -20.0]}
kernel: {name: wendland_c2, h: 0.06}
terms:
  - {name: body_force, acceleration: [0.0, -1.0]}
integrator: {name: leapfrog, dt: {fixed: 0.004}}
run: {end_time: 0.04}
output: {path: throw.nc, every: 0.004}
