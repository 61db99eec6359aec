#!/usr/bin/env bash
# The planar slab with the seed set-up (Wendland C2 support 3, cohesion support 6, work: dissipative; the overrides
# below are scenarios/slab_vdw_2d.yaml's own values, kept so that the script says what it runs): its breathing (thickness) mode, and
# whether a start at the liquid's density removes it (docs/reproduction.md, "EOS against mechanical pressure, and the slab's breathing").
#   RUNS=runs bash benchmarks/sigma_slab_breathing.sh
#   python benchmarks/sigma_slab_breathing.py RUNS/slab_wc2.nc RUNS/slab_wc2_liquid.nc     # p_mid(t), its period
#   python benchmarks/sigma_pressure_offset.py RUNS/slab_wc2.nc --since 40 --slab          # EOS against mechanical
set -u
RUNS=${RUNS:-runs}
mkdir -p "$RUNS"
export NUMBA_NUM_THREADS=1
SPH=${SPH:-sphframe}
WC2=(--set 'kernel={name: wendland_c2, support: 3.0}' --set terms.1.smoothing_length=3.0 --set terms.4.work=dissipative
     --set 'integrator.dt={cfl: 0.2, force: 0.14142}')
# the lead's merge-check slab (lattice spacing 0.75: rho = 1.78, T = 0.2, far from the liquid state), frames every 5
[ -f "$RUNS/slab_wc2.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab_wc2.nc" -q "${WC2[@]}" \
  --set run.end_time=120 > "$RUNS/slab_wc2.log" 2>&1
# started at the liquid's density and temperature: 32 x 49 particles, spacing 0.75 x 0.7286 (1 / (0.75 * 0.7286)
# = 1.83), T = 0.3, the artificial stress's dp pinned at 0.75; frames every 0.5 to resolve the breathing
[ -f "$RUNS/slab_wc2_liquid.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab_wc2_liquid.nc" -q "${WC2[@]}" \
  --set 'particles.0.initial_condition.lower=[-12.0,-17.85]' --set 'particles.0.initial_condition.upper=[12.0,17.85]' \
  --set particles.0.initial_condition.spacing=null --set 'particles.0.initial_condition.n_per_side=[32,49]' \
  --set particles.0.initial_condition.temperature=0.3 --set terms.4.dp=0.75 \
  --set run.end_time=40 --set output.every=0.5 > "$RUNS/slab_wc2_liquid.log" 2>&1
