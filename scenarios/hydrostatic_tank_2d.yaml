# Hydrostatic tank (Adami, Hu & Adams 2012, sec. 4.1): water at rest in a tank with walls on the bottom and
# both sides (the top wall of no_slip_wall is placed far above the surface and has no fluid neighbour),
# under gravity g along -y.  Exact state: v = 0, p = rho0 g (H - y).  Reduced units: H = 1, g = 1, rho0 = 1,
# c0 = 10 sqrt(g H).  The hydrostatic_lattice starts in that state (pressure and density from the depth,
# rho(p) the exact Tait inverse); replace it by `lattice` to see the pressure shock of a uniform start.
sphframe: 1
name: hydrostatic_tank_2d
description: Water at rest in a 2D tank under gravity (Adami, Hu & Adams 2012)
domain: {dim: 2, bounds: [[0.0, 1.0], [0.0, 2.0]]}
boundaries:
  - {name: no_slip_wall, axes: [x, y]}
particles:
  - group: fluid
    initial_condition: {name: hydrostatic_lattice, lower: [0.0, 0.0], upper: [1.0, 1.0], spacing: 0.05,
                        density: 1.0, gravity: 1.0}
kernel: {name: quintic_spline, h: 0.05}
equation_of_state: {name: tait, rho0: 1.0, c0: 10.0, gamma: 7.0}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: morris_viscosity, nu: 0.01}
  - {name: body_force, acceleration: [0.0, -1.0]}
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 3.0}
output: {path: hydrostatic_tank_2d.nc, every: 0.1}
