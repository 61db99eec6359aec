# Collision-outcome map (docs/reproduction.md, "Collision-outcome map"): two small equilibrated van der
# Waals drops (16 x 16 lattice, 256 particles each, D = 14.13, rho_c = 1.834 at t = 150) collide with
# relative velocity U along x and impact parameter b = x D across it; `sphframe study` varies U (the Weber
# number We = rho U^2 D / sigma, sigma = 3.27 the model's slab value) and x, and the `collision` metric
# (sphframe.analysis.collision.classify_history) classifies the whole trajectory, sampled every 0.5:
# coalescence, reflexive, stretching or lateral separation (from the pinch-off), no merge, or undetermined
# while the outcome has not held for the settle time (collision.SETTLE_TIME); with the fragments' offsets along
# and across the axis.  With that metric every case runs until its outcome has settled (checked at every output
# time, every 5), so its end time follows from its trajectory; run.end_time (150) is the longest a case may run.
# The 42 cells of the map are one study dimension, scenarios/studies/collision_map_cells.yaml:
#   sphframe study scenarios/binary_collision_map.yaml --metric collision --workers 2 \
#       --vary @scenarios/studies/collision_map_cells.yaml -o map42_study.nc
# The centres and velocities below are those of one case (We = 2, x = 0.5: U = 0.5024, centres
# sqrt((D + 3)^2 - b^2) apart along x); the study overrides them.  First form the drop (writes drop16.nc):
#   sphframe run scenarios/drop_formation.yaml -o drop16.nc --set particles.0.initial_condition.n_per_side=16 \
#       --set particles.0.initial_condition.side=11.25 --set run.end_time=150 --set output.every=10
# The physics is that of binary_collision.yaml except the energy equation's pressure work (pressure_work: own,
# below); dp = 0.75 comes from drop16.nc (particle_spacing).
sphframe: 1
name: binary_collision_map
description: small-drop binary collision for the outcome map (We x impact parameter)
domain: {dim: 2, bounds: [[-120.0, 120.0], [-120.0, 120.0]]}
boundaries:
  - {name: free, axes: [x, y], leave: keep}
particles:
  - group: left
    initial_condition: {name: from_netcdf, path: drop16.nc, center: [-7.8026, 3.5325], velocity: [0.2512, 0.0]}
  - group: right
    initial_condition: {name: from_netcdf, path: drop16.nc, center: [7.8026, -3.5325], velocity: [-0.2512, 0.0]}
kernel: {name: wendland_c2, support: 3.0}  # the drop's kernel (drop_formation.yaml): support 3
equation_of_state: {name: van_der_waals, a: 2.0, b: 0.5, k_B: 1.0, cohesion: long_range}
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}  # support 6 = 2 x 3
  # pressure_work: own -- the pressure's work in each particle's own form (p_i/rho_i^2) sum_j m_j v_ij.grad W
  # instead of the seed's symmetrised form: with the symmetrised one a cold particle of the impact zone pays
  # half of its hot neighbours' expansion work and goes below T = 0 at We >= 40 head-on (measured:
  # docs/reproduction.md, "Collision-outcome map"); both forms conserve energy exactly
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1, pressure_work: own}
  - {name: heat_conduction, conductivity: 5.0}
  - {name: artificial_stress, epsilon: 0.3, exponent: 4, work: dissipative}
integrator: {name: leapfrog, dt: {cfl: 0.2, force: 0.14142}}
run: {end_time: 150.0}  # the study's bound: the collision metric stops a case once its outcome has settled
output: {path: binary_collision_map.nc, every: 5.0, fields: [rho, T, v]}
