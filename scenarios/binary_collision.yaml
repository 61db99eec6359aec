# Meleán, Sigalotti & Hasmy (2006) sec. 3.2: two equilibrated drops from a drop-formation run
# collide off centre (impact parameter X = D, i.e. x = 1) with relative velocity 0.26, in a box
# twice as wide, and are followed to t = 290.  Centres 30 apart along the motion and D = 36 across it:
# their surfaces start just beyond the cohesion range H = 6 and meet after t ~ 30.
# Run scenarios/drop_formation.yaml first: it writes drop_formation.nc in the working directory.
# The artificial stress uses the formation run's spacing dp = 0.75, carried in drop_formation.nc's
# particle_spacing attribute (a file without it gives median (m/rho)^(1/2) = 0.739 of the compressed
# drop: pin it then with `spacing: 0.75` in each initial_condition).
sphframe: 1
name: binary_collision
description: off-centre low-energy collision of two vdW drops (We ~ 0.6, Re ~ 17)
domain: {dim: 2, bounds: [[-80.0, 80.0], [-40.0, 40.0]]}
boundaries:
  - {name: free, axes: [x, y]}
particles:
  - group: left
    initial_condition: {name: from_netcdf, path: drop_formation.nc, center: [-15.0, 18.0], velocity: [0.13, 0.0]}
  - group: right
    initial_condition: {name: from_netcdf, path: drop_formation.nc, center: [15.0, -18.0], velocity: [-0.13, 0.0]}
kernel: {name: wendland_c2, support: 3.0}  # the drop's kernel (drop_formation.yaml): support 3
equation_of_state: {name: van_der_waals, a: 2.0, b: 0.5, k_B: 1.0, cohesion: long_range}
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}  # support 6 = 2 x 3
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1}
  - {name: heat_conduction, conductivity: 5.0}
  - {name: artificial_stress, epsilon: 0.3, exponent: 4, work: dissipative}
integrator: {name: leapfrog, dt: {cfl: 0.2, force: 0.14142}}
run: {end_time: 290.0}
output: {path: binary_collision.nc, every: 5.0, fields: [rho, p, p_coh, T, U, v]}
