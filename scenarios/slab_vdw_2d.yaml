# A planar liquid slab of the seed's van der Waals fluid (Meleán, Sigalotti & Hasmy 2006) between
# vapour (here: vacuum), periodic along the interface (x), free across it (y), with the physics of the
# seed scenario drop_formation.yaml: a = 2, b = 0.5, k_B = 1, Wendland C2 with support 3 (the seed's
# h = 3 read as the support radius), cohesion support 6 (H = 2h), eta = 1, zeta = 0.1, kappa = 5,
# artificial stress eps = 0.3, n = 4, dp = the lattice spacing 0.75, work: dissipative.
# The slab condenses from a 32 x 48 square lattice (spacing 0.75, T = 0.2) into a liquid layer with two
# flat interfaces.  sphframe surface-tension --method slab RUN.nc --since 40 rebuilds the pressure tensor
# from the scheme's own pair forces (sphframe.analysis.pressure_tensor) and gives
# sigma = (1/2) int (p_N - p_T) dy  (two interfaces).
# Measured (docs/reproduction.md, "Surface tension"): sigma = 3.267 +- 0.044 over t = 40-120 (4091 steps,
# 46 s on one thread of the 2-vCPU VM).
# The former Lucy set-up of this slab (sigma = 3.42 +- 0.17 over t = 40-77.6: a particle below its surface
# cools through T = 0 and the guard stops the run at t = 77.62) is these overrides:
#   --set 'kernel={name: lucy, h: 3.0}' --set terms.1.smoothing_length=6.0 --set terms.4.work=reversible
#   --set 'integrator.dt={cfl: 0.1, force: 0.1}' --set run.end_time=85
sphframe: 1
name: slab_vdw_2d
description: planar vdW liquid slab between vacuum, periodic along the interface, for the pressure-tensor surface tension
domain: {dim: 2, bounds: [[-12.0, 12.0], [-60.0, 60.0]]}
boundaries:
  - {name: periodic, axes: [x]}
  - {name: free, axes: [y]}
particles:
  - group: liquid
    initial_condition:
      name: lattice
      lower: [-12.0, -18.0]
      upper: [12.0, 18.0]
      spacing: 0.75            # 32 x 48 = 1536 particles; cell-centred points tile the periodic x axis
      placement: cell_centred
      mass: 1.0
      temperature: 0.2
kernel: {name: wendland_c2, support: 3.0}               # as drop_formation.yaml (h = 1.5)
equation_of_state: {name: van_der_waals, a: 2.0, b: 0.5, k_B: 1.0, cohesion: long_range}
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}          # H = 2h, in the kernel's h: support 6 (Nugent & Posch)
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1}
  - {name: heat_conduction, conductivity: 5.0}
  - {name: artificial_stress, epsilon: 0.3, exponent: 4, work: dissipative}
integrator: {name: leapfrog, dt: {cfl: 0.2, force: 0.14142}}
run: {end_time: 120.0}
output: {path: slab_vdw_2d.nc, every: 5.0}
