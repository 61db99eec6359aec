# Flow past a cylinder at Re = 20 in a channel: Schäfer & Turek (1996), benchmark 2D-1 (steady).
# Channel height H = 0.41, cylinder D = 0.1 centred at (0.2, 0.2) (0.005 below the channel's middle, which
# gives the small lift), nu = 1e-3, mean speed U = 2/3 u_max = 0.2, so Re = U D / nu = 20; reference
# c_D = 5.57953, c_L = 0.010618 (bounds 5.57-5.59, 0.0104-0.0110), c = 2 F / (rho U^2 D).
# SPH form used here (hypothesis: close to the benchmark's inflow/outflow problem, tested only through c_D):
# the channel is periodic along x (length 2.2, the benchmark's), driven by a body force g_x in place of the
# parabolic inflow, started from the laminar profile (fill channel_flow) with u_max = 0.3; the walls are
# solid_wall half-spaces (y < 0, y > 0.41) and the cylinder a solid_wall circle, no slip.  g_x is set so that
# the mean speed is about U (g_x = 0.03: measured 0.193 falling to 0.170 by t = 6 at D/5, not yet steady;
# sphframe.analysis.forces.cylinder_run reports the measured U and Re).  Tait with
# c0 = 10 u_max and a background pressure against tensile voids behind the cylinder.
# Spacing 0.41/20 (about D/5) here, channel length 2.1935 (a whole number of spacings; D/10: 0.01 and 2.2); docs/engineering.md has the command for finer ones and the measured c_D, c_L.
sphframe: 1
name: cylinder_channel_2d
description: Schäfer & Turek (1996) 2D-1, flow past a cylinder at Re = 20 (periodic channel, body force)
domain: {dim: 2, bounds: [[0.0, 2.1935], [0.0, 0.41]]}   # x: 107 spacings of 0.0205 (D/10: 2.2, 220 x 0.01)
boundaries:
  - {name: periodic, axes: [x]}
  - name: solid_wall
    group: channel_walls
    region: {type: union, of: [{type: half_space, point: [0.0, 0.0], normal: [0.0, 1.0]},
                               {type: half_space, point: [0.0, 0.41], normal: [0.0, -1.0]}]}
  - name: solid_wall
    group: cylinder
    region: {type: circle, center: [0.2, 0.2], radius: 0.05}
particles:
  - group: fluid
    initial_condition:
      name: fill
      region: {type: difference, of: [{type: box, lower: [0.0, 0.0], upper: [2.1935, 0.41]},
                                      {type: circle, center: [0.2, 0.2], radius: 0.05}]}
      spacing: 0.0205                 # 0.41 / 20, about D/5
      density: 1.0
      channel_flow: [0.3, 0.0, 0.41]
kernel: {name: quintic_spline, h: 0.0205}
equation_of_state: {name: tait, rho0: 1.0, c0: 3.0, gamma: 7.0, p_background: 0.1}
terms:
  - {name: continuity_density}
  - {name: pressure_gradient}
  - {name: morris_viscosity, nu: 0.001}
  - {name: body_force, acceleration: [0.03, 0.0]}
integrator: {name: leapfrog, dt: {cfl: 0.25}}
run: {end_time: 4.0, speed_limit: 3.0}   # the start from the laminar profile sends sound waves (c0 = 3) past the cylinder
output: {path: cylinder_channel_2d.nc, every: 0.5}
