# Circular Couette flow: fluid between an inner cylinder (radius R1 = 0.5) turning at omega = 1 and a fixed
# outer one (R2 = 1), both solid_wall geometry (no slip; the inner wall with motion: rotation).  Exact steady
# state u_theta(r) = A r + B / r, A = -omega R1^2 / (R2^2 - R1^2) = -1/3, B = omega R1^2 R2^2 / (R2^2 - R1^2)
# = 1/3 (Landau & Lifshitz, Fluid Mechanics, sec. 18).  nu = 0.1: the viscous time (R2 - R1)^2 / nu = 2.5,
# the slowest mode decays as exp(-nu pi^2 t / (R2 - R1)^2) = exp(-3.9 t).  Spacing 0.05 (10 across the gap),
# Tait c0 = 10 omega R1.  tests/physics/test_moving_walls.py checks the profile at t = 1.5.
sphframe: 1
name: taylor_couette_2d
description: Circular Couette flow between a turning inner and a fixed outer cylinder (moving curved walls)
domain: {dim: 2, bounds: [[-1.5, 1.5], [-1.5, 1.5]]}
boundaries:
  - name: solid_wall
    group: rotor
    region: {type: circle, center: [0.0, 0.0], radius: 0.5}
    motion: {type: rotation, center: [0.0, 0.0], omega: 1.0}
  - name: solid_wall
    group: stator
    region: {type: difference, of: [{type: box, lower: [-1.5, -1.5], upper: [1.5, 1.5]},
                                     {type: circle, center: [0.0, 0.0], radius: 1.0}]}
particles:
  - group: fluid
    initial_condition:
      name: fill
      region: {type: difference, of: [{type: circle, center: [0.0, 0.0], radius: 1.0},
                                      {type: circle, center: [0.0, 0.0], radius: 0.5}]}
      spacing: 0.05
      density: 1.0
kernel: {name: quintic_spline, h: 0.05}
equation_of_state: {name: tait, rho0: 1.0, c0: 5.0, gamma: 7.0, p_background: 1.0}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: morris_viscosity, nu: 0.1}
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 1.5}
output: {path: taylor_couette_2d.nc, every: 0.25}
