# 3D dam break with an obstacle: SPHERIC validation test 2 (Kleefsman, Fekken, Veldman, Iwanowski & Buchner
# 2005, J. Comput. Phys. 206, 363), the MARIN experiment.  Tank 3.22 x 1 x 1 m (open top here), water column
# 1.228 m long (x from 1.992 to 3.22), 1 m wide, 0.55 m high at the far end, released at t = 0; a box
# obstacle 0.161 x 0.403 x 0.161 m on the floor at x = 0.6635-0.8245, y = 0.2985-0.7015.  These dimensions
# are as I recall them from the SPHERIC test-2 description, not checked against the paper here.
# SI units, g = 9.81, rho0 = 1000, Tait with c0 = 10 sqrt(g 0.55) = 23.2 m/s, hydrostatic start, free-slip
# walls (solid_wall geometry), Monaghan artificial viscosity alpha = 0.1, Wendland C2 with h = 1.2 dx.
# This file: dx = 0.1 m (the coarsest that keeps a particle across the obstacle; 3586 particles; the lattice
# holds 5 layers of water, 0.5 m, not 0.55: the hydrostatic surface is their top, dx/2 above the highest), run by
# tests/physics/test_dam_break_3d.py for a few hundred steps; a finer one is documented in docs/engineering.md:
#   sphframe run scenarios/dam_break_3d.yaml --set particles.0.initial_condition.spacing=0.05 --set kernel.h=0.06
sphframe: 1
name: dam_break_3d
description: SPHERIC test 2, 3D dam break with a box obstacle (Kleefsman et al. 2005)
domain: {dim: 3, bounds: [[0.0, 3.22], [0.0, 1.0], [0.0, 1.0]]}
boundaries:
  - name: solid_wall
    group: tank
    condition: free_slip
    region: {type: difference, of: [{type: box, lower: [-1.0, -1.0, -1.0], upper: [4.22, 2.0, 1.0]},
                                     {type: box, lower: [0.0, 0.0, 0.0], upper: [3.22, 1.0, 2.0]}]}
  - name: solid_wall
    group: obstacle
    condition: free_slip
    region: {type: box, lower: [0.6635, 0.2985, 0.0], upper: [0.8245, 0.7015, 0.161]}
particles:
  - group: water
    initial_condition:
      name: fill
      region: {type: box, lower: [1.992, 0.0, 0.0], upper: [3.22, 1.0, 0.55]}
      spacing: 0.1
      density: 1000.0
      gravity: 9.81
kernel: {name: wendland_c2, h: 0.12}
equation_of_state: {name: tait, rho0: 1000.0, c0: 23.2, gamma: 7.0}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: monaghan_artificial_viscosity, alpha: 0.1, beta: 0.0}
  - {name: body_force, acceleration: [0.0, 0.0, -9.81]}
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 6.0}
output: {path: dam_break_3d.nc, every: 0.05}
