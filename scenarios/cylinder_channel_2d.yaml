# Flow past a cylinder at Re = 20 in a channel: Schäfer & Turek (1996), benchmark 2D-1 (steady).
# Channel 2.2 x 0.41, cylinder D = 0.1 centred at (0.2, 0.2) (0.005 below the channel's middle, which gives the
# small lift), nu = 1e-3; inflow u(y) = 4 U_m y (H - y) / H^2 with U_m = 0.3 at x = 0, so the mean speed is
# U = 2/3 U_m = 0.2 and Re = U D / nu = 20; outflow at x = 2.2; no slip on the walls and the cylinder.
# Reference c_D = 5.57953, c_L = 0.010618 (bounds 5.57-5.59, 0.0104-0.0110), c = 2 F / (rho U^2 D).
# SPH form: open_boundary (velocity inlet buffer before x = 0, zero-gradient outlet buffer after x = 2.2, the
# particles leaving re-enter in the inlet buffer), the inflow ramped as sin^2(pi t / 3) over the first 1.5 s
# from a fluid at rest; walls and cylinder are solid_wall geometry (Adami et al. 2012), the cylinder's wall
# particles on concentric rings half a spacing and more below its surface (layout: rings); Tait with
# c0 = 10 U_m, delta-SPH density diffusion (plugin sphframe-delta-sph) against the acoustic noise, and
# particle shifting (Lind et al. 2012): without it the particles thin out before the cylinder and crowd behind
# it, and c_D follows the background pressure (-6 % to +5 % for p_background 0.05 to 0.2 at D/10) and does
# not converge in dx (docs/engineering.md, "Flow past a cylinder": the cause).
# Spacing 0.01 = D/10 (h = dx, quintic spline, cut-off 0.03; inlet buffer 0.07 wide, outlet buffer 0.2: its part beyond the cut-off is the reserve of particles that the compressed fluid holds more, taken before the outflow starts); the force on the cylinder is
# the sum of the pair forces on its wall particles (sphframe.analysis.forces, python -m sphframe.analysis.forces).
# docs/engineering.md has the measured c_D, c_L at each resolution, the commands and the wall times.
sphframe: 1
name: cylinder_channel_2d
description: Schäfer & Turek (1996) 2D-1, flow past a cylinder at Re = 20 (open inlet and outlet)
domain: {dim: 2, bounds: [[-0.07, 2.4], [0.0, 0.41]]}   # inlet buffer 0.07, outlet buffer 0.2 (a reserve of particles beyond the cut-off)
boundaries:
  - name: open_boundary
    axes: [x]
    inlet: {position: 0.0, profile: parabolic, velocity: 0.3, ramp_time: 1.5}
    outlet: {position: 2.2}
  - name: solid_wall
    group: channel_walls
    region: {type: union, of: [{type: half_space, point: [0.0, 0.0], normal: [0.0, 1.0]},
                               {type: half_space, point: [0.0, 0.41], normal: [0.0, -1.0]}]}
  - name: solid_wall
    group: cylinder
    region: {type: circle, center: [0.2, 0.2], radius: 0.05}
    layout: rings                     # wall particles on rings at depths (k + 1/2) dx, not the lattice's staircase (c_D -6 %)
particles:
  - group: fluid
    initial_condition:
      name: fill
      region: {type: difference, of: [{type: box, lower: [-0.07, 0.0], upper: [2.4, 0.41]},
                                      {type: circle, center: [0.2, 0.2], radius: 0.05}]}
      spacing: 0.01                   # D/10 (0.41 / 41)
      density: 1.0
kernel: {name: quintic_spline, h: 0.01}
equation_of_state: {name: tait, rho0: 1.0, c0: 3.0, gamma: 7.0, p_background: 0.1}
terms:
  - {name: continuity_density}
  - {name: delta_sph, delta: 0.1, c0: 3.0}
  - {name: pressure_gradient}
  - {name: morris_viscosity, nu: 0.001}
  - {name: particle_shifting, coefficient: 0.4}   # the fluid domain only; c_D -0.8 % at 0.2, -12 % at 0.8 (D/10)
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 6.0, speed_limit: 3.0}
output: {path: cylinder_channel_2d.nc, every: 0.5}
