#!/usr/bin/env bash
# The surface-tension study of docs/reproduction.md ("Surface tension: what the model gives and why"):
# a planar slab, drops of several sizes (Laplace law), and the n = 2 oscillation of two drop sizes.
# Two lanes run side by side (one numba thread each); outputs go to $RUNS (default ./runs).
#   RUNS=/some/dir bash benchmarks/sigma_study.sh       # everything (about 1.5 h on a loaded 2-core machine)
#   LANES="A" bash benchmarks/sigma_study.sh            # one lane
# A file already in $RUNS is not run again.  Then:
#   sphframe surface-tension --method slab $RUNS/slab.nc --since 100
#   sphframe surface-tension --method slab $RUNS/slab_work.nc --since 40      # with the artificial-stress work (stops at t = 93)
#   sphframe surface-tension --method laplace $RUNS/n30.nc $RUNS/n36.nc $RUNS/n44.nc --since 100 [--pressure mechanical]
#   sphframe surface-tension --method oscillation $RUNS/cap_n30.nc $RUNS/cap_n44.nc
set -u
RUNS=${RUNS:-runs}
mkdir -p "$RUNS"
export NUMBA_NUM_THREADS=1
SPH=${SPH:-sphframe}

drop() {  # n end_time: drop_formation.yaml on an n x n lattice of spacing 0.75
  local n=$1 end=$2
  [ -f "$RUNS/n$n.nc" ] && return
  $SPH run scenarios/drop_formation.yaml -o "$RUNS/n$n.nc" -q \
    --set particles.0.initial_condition.n_per_side=$n \
    --set particles.0.initial_condition.side=$(python3 -c "print(0.75*($n-1))") \
    --set run.end_time=$end --set output.every=5 > "$RUNS/n$n.log" 2>&1
}
cap() {  # n end_time: the n = 2 oscillation of the last frame of drop n (capillary_oscillation.yaml, strain rate 0.002)
  local n=$1 end=$2
  [ -f "$RUNS/cap_n$n.nc" ] && return
  $SPH run scenarios/capillary_oscillation.yaml -o "$RUNS/cap_n$n.nc" -q \
    --set particles.0.initial_condition.path="$RUNS/n$n.nc" --set run.end_time=$end > "$RUNS/cap_n$n.log" 2>&1
}
slab() {  # the slab as shipped (artificial-stress work off), and as drop_formation.yaml has it (work on)
  [ -f "$RUNS/slab.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab.nc" -q > "$RUNS/slab.log" 2>&1
  [ -f "$RUNS/slab_work.nc" ] || $SPH run scenarios/slab_vdw_2d.yaml -o "$RUNS/slab_work.nc" -q \
    --set terms.4.work=true --set run.end_time=300 > "$RUNS/slab_work.log" 2>&1
}
laneA() { drop 30 200; slab; cap 30 200; drop 36 200; }
laneB() { drop 44 300; cap 44 250; drop 56 200; cap 56 300; }
for l in ${LANES:-A B}; do lane$l & done
wait
