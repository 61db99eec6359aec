# The same drop without the artificial-stress correction: the tensile instability clusters it
# into concentric rings (seed paper Fig. 1a).
sphframe: 1
extends: drop_formation.yaml
name: drop_formation_uncorrected
description: vdW drop condensing from a square lattice, no tensile-instability correction
terms:
  - {name: summation_density}
  - {name: vdw_cohesion, smoothing_length: 3.0}
  - {name: navier_stokes_stress, shear_viscosity: 1.0, bulk_viscosity: 0.1}
  - {name: heat_conduction, conductivity: 5.0}
output: {path: drop_formation_uncorrected.nc}
