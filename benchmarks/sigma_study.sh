#!/usr/bin/env bash
# The former Lucy surface-tension study of docs/reproduction.md ("The former Lucy set-up"):
# a planar slab, drops of several sizes (Laplace law), and the n = 2 oscillation of two drop sizes.
# Two lanes run side by side (one numba thread each); outputs go to $RUNS (default ./runs).
#   RUNS=/some/dir bash benchmarks/sigma_study.sh       # everything (about 1.5 h on a loaded 2-core machine)
# (the n = 56 drop, R = 4H, runs only to t = 150 and its oscillation is not run: the time of the session)
#   LANES="A" bash benchmarks/sigma_study.sh            # one lane
# A file already in $RUNS is not run again.  Then:
#   sphframe surface-tension --method slab $RUNS/slab.nc $RUNS/slab_wide.nc --since 40
#   sphframe surface-tension --method laplace $RUNS/n30.nc $RUNS/n36.nc $RUNS/n44.nc $RUNS/n56.nc --since 100 [--pressure mechanical]
#   sphframe surface-tension --method oscillation $RUNS/cap_n30.nc $RUNS/cap_n36.nc $RUNS/cap_n44.nc
set -u
RUNS=${RUNS:-runs}
mkdir -p "$RUNS"
export NUMBA_NUM_THREADS=1
SPH=${SPH:-sphframe}
# the former Lucy set-up (the scenarios now ship Wendland C2 and the dissipative artificial-stress work):
# Lucy h = 3 (its support radius), cohesion support H = 6, reversible work, the time-step limits of then
LUCY=(--set 'kernel={name: lucy, h: 3.0}' --set terms.1.smoothing_length=6.0 --set terms.4.work=reversible
      --set 'integrator.dt={cfl: 0.1, force: 0.1}')

drop() {  # n end_time: drop_formation.yaml on an n x n lattice of spacing 0.75
  local n=$1 end=$2
  [ -f "$RUNS/n$n.nc" ] && return
  $SPH run scenarios/drop_formation.yaml -o "$RUNS/n$n.nc" -q "${LUCY[@]}" \
    --set particles.0.initial_condition.n_per_side=$n \
    --set particles.0.initial_condition.side=$(python3 -c "print(0.75*($n-1))") \
    --set run.end_time=$end --set output.every=5 > "$RUNS/n$n.log" 2>&1
}
cap() {  # n end_time: the n = 2 oscillation of the last frame of drop n (capillary_oscillation.yaml, strain rate 0.002)
  local n=$1 end=$2
  [ -f "$RUNS/cap_n$n.nc" ] && return
  $SPH run scenarios/capillary_oscillation.yaml -o "$RUNS/cap_n$n.nc" -q "${LUCY[@]}" \
    --set particles.0.initial_condition.path="$RUNS/n$n.nc" --set run.end_time=$end > "$RUNS/cap_n$n.log" 2>&1
}
slab() {  # the Lucy slab to t = 85 (the T > 0 check now stops it at t = 77.62), and with the artificial-stress
  # work off (it failed at t = 45.3 before that check)
  [ -f "$RUNS/slab.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab.nc" -q "${LUCY[@]}" \
    --set run.end_time=85 > "$RUNS/slab.log" 2>&1
  [ -f "$RUNS/slab_nowork.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab_nowork.nc" -q "${LUCY[@]}" \
    --set terms.4.work=none --set run.end_time=250 > "$RUNS/slab_nowork.log" 2>&1
}
slabwide() {  # a second slab: 1.5 times wider (Lx = 36), started near the liquid state (49 x 46 particles at
  # spacing 36/49 = 0.735, lattice density 1.85, T = 0.3) to excite less breathing; artificial stress dp pinned at 0.75
  [ -f "$RUNS/slab_wide.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab_wide.nc" -q "${LUCY[@]}" \
    --set "domain.bounds=[[-18.0,18.0],[-60.0,60.0]]" --set "particles.0.initial_condition.lower=[-18.0,-16.9]" \
    --set "particles.0.initial_condition.upper=[18.0,16.9]" --set particles.0.initial_condition.spacing=0.7346938775510204 \
    --set particles.0.initial_condition.temperature=0.3 --set terms.4.dp=0.75 --set run.end_time=85 > "$RUNS/slab_wide.log" 2>&1
}
slabh6() {  # the other reading of "h = 3": a smoothing length with support 2h = 6 (and H = 6 -> support 12), to t = 30
  [ -f "$RUNS/slab_h6.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab_h6.nc" -q "${LUCY[@]}" --set 'kernel={name: lucy, h: 6.0}' \
    --set terms.1.smoothing_length=12.0 --set "particles.0.initial_condition.lower=[-12.0,-16.9]" \
    --set "particles.0.initial_condition.upper=[12.0,16.9]" --set particles.0.initial_condition.spacing=0.7272727272727273 \
    --set particles.0.initial_condition.temperature=0.3 --set terms.4.dp=0.75 --set run.end_time=30 \
    --set output.every=2.5 > "$RUNS/slab_h6.log" 2>&1
}
laneA() { drop 30 200; slab; cap 30 200; slabwide; drop 36 200; cap 36 150; slabh6; }
laneB() { drop 44 300; cap 44 250; drop 56 150; }
for l in ${LANES:-A B}; do lane$l & done
wait
