# Meleán, Sigalotti & Hasmy (2006), Rev. Mex. Fis. 52(3) 38: a 2D van der Waals liquid drop
# condensing from a 44 x 44 square lattice (side 32.25, spacing 0.75), with the artificial stress
# that removes the tensile instability.  Formulation choices for the seed's open questions are
# documented in docs/reproduction.md.
sphframe: 1
name: drop_formation
description: vdW drop condensing from a square lattice, viscous and heat conducting, artificial stress on
domain: {dim: 2, bounds: [[-40.0, 40.0], [-40.0, 40.0]]}
boundaries:
  - {name: free, axes: [x, y]}
particles:
  - group: liquid
    initial_condition:
      name: lattice
      center: [0.0, 0.0]
      side: 32.25
      n_per_side: 44
      placement: nodes        # 44 points span the side: spacing 32.25/43 = 0.75
      mass: 1.0
      temperature: 0.2
# The seed's h = 3 is the support radius.  Wendland C2 (support 2h: h = 1.5) instead of Lucy's kernel:
# with Lucy the compressed bulk pairs up (docs/reproduction.md, "Bulk pairing"); Wendland kernels do
# not (Dehnen & Aly 2012).
kernel: {name: wendland_c2, support: 3.0}
equation_of_state: {name: van_der_waals, a: 2.0, b: 0.5, k_B: 1.0, cohesion: long_range}
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}          # H = 2h, in the kernel's h: support 6 (Nugent & Posch)
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1}
  - {name: heat_conduction, conductivity: 5.0}
  # work: dissipative -- the seed's "artificial viscous force and artificial viscous heating": heats, never cools
  - {name: artificial_stress, epsilon: 0.3, exponent: 4, work: dissipative}
# the time-step limits of cfl 0.1, force 0.1 in units of the support radius 3 (cfl h = 0.3, force sqrt(h) = 0.1 sqrt(3))
integrator: {name: leapfrog, dt: {cfl: 0.2, force: 0.14142}}
run: {end_time: 300.0}
output: {path: drop_formation.nc, every: 5.0}
