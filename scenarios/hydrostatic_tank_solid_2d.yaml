# Hydrostatic tank with walls of any shape (Adami, Hu & Adams 2012, sec. 4.1): water at rest under gravity
# in a container given as geometry: the walls are a solid_wall whose region is a big box less the tank's
# inside (the wall particles fill it one neighbour cut-off deep), the water a `fill` of the tank's lower
# half, started hydrostatically.  Exact state: v = 0, p = rho0 g (H - y).  Reduced units: H = 1, g = 1,
# rho0 = 1, c0 = 10 sqrt(g H).  tests/physics/test_solid_wall.py runs it at H/10 and checks p within 1 %.
sphframe: 1
name: hydrostatic_tank_solid_2d
description: Water at rest in a 2D tank whose walls are geometry (solid_wall)
domain: {dim: 2, bounds: [[0.0, 1.0], [0.0, 2.0]]}
boundaries:
  - name: solid_wall
    region: {type: difference, of: [{type: box, lower: [-1.0, -1.0], upper: [2.0, 3.0]},
                                     {type: box, lower: [0.0, 0.0], upper: [1.0, 4.0]}]}
particles:
  - group: water
    initial_condition: {name: fill, region: {type: box, lower: [0.0, 0.0], upper: [1.0, 1.0]}, spacing: 0.05,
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
output: {path: hydrostatic_tank_solid_2d.nc, every: 0.1}
