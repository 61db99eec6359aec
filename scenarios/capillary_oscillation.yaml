# The n = 2 shape oscillation of the equilibrated van der Waals drop of drop_formation.yaml, set
# going by the straining flow s (x, -y) of that mode (s = 0.002: about 10 % deformation).  Inviscid
# 2D theory: omega^2 = n (n^2 - 1) sigma / (rho R^3) = 6 sigma / (rho R^3); viscosity damps the mode
# (and lowers its frequency to sqrt(omega^2 - gamma^2)).  sphframe analyze capillary (or
# sphframe.analysis.drops.capillary_oscillation) fits D(t) = (Ixx - Iyy)/(Ixx + Iyy) and returns
# the period, damping rate and the surface tension the period implies, to compare with the Laplace-law
# sigma (docs/accuracy.md).  Run scenarios/drop_formation.yaml first: it writes drop_formation.nc.
# dp = 0.75 of the artificial stress comes from drop_formation.nc's particle_spacing attribute (see
# binary_collision.yaml).
sphframe: 1
name: capillary_oscillation
description: n = 2 capillary oscillation of an equilibrated 2D van der Waals drop
domain: {dim: 2, bounds: [[-40.0, 40.0], [-40.0, 40.0]]}
boundaries:
  - {name: free, axes: [x, y]}
particles:
  - group: liquid
    initial_condition: {name: from_netcdf, path: drop_formation.nc, center: [0.0, 0.0], strain_rate: 0.002}
kernel: {name: wendland_c2, support: 3.0}  # the drop's kernel (drop_formation.yaml): support 3
equation_of_state: {name: van_der_waals, a: 2.0, b: 0.5, k_B: 1.0, cohesion: long_range}
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}  # support 6 = 2 x 3
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1}
  - {name: heat_conduction, conductivity: 5.0}
  - {name: artificial_stress, epsilon: 0.3, exponent: 4, work: dissipative}
integrator: {name: leapfrog, dt: {cfl: 0.2, force: 0.14142}}
run: {end_time: 400.0}
output: {path: capillary_oscillation.nc, every: 2.0, fields: [rho, p, T, v]}
