#!/usr/bin/env bash
# Ensemble speed-up: the same ensemble (M samples to failure) on 1 and on 2
# MPI ranks, in one run, with wall times, the speed-up and a check that both
# give the same statistics. The default is 30 samples of the 750-fibril
# scene; SAMPLES and SCENE override the defaults (e.g. a small scene, to see
# the speed-up in minutes).
# Usage: [SAMPLES=30] [SCENE="-options_file petsc-options/paper-750.opts ..."] bench/ensemble.sh [more options]
# The small scene of bench/RESULTS.md's figures:
#   SAMPLES=16 SCENE="-fibrils 40 -nodes_per_fibril 11 -box 1.2,2.4,1.2 -grip_width 0.3
#     -strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform
#     -failure_stress_fraction 0.7 -stats_strain_bin 0.005 -stats_bootstrap 99" bench/ensemble.sh
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
bin=${FIBRILNET:-bin/fibrilnet}
samples=${SAMPLES:-30}
scene=${SCENE:--options_file petsc-options/paper-750.opts}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
printf "%6s %8s %10s %8s\n" ranks samples seconds speedup
t1=""
for ranks in 1 2; do
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  mpirun -n "$ranks" --oversubscribe "$bin" ensemble -samples "$samples" $scene -stats_plots false -out "$tmp/r$ranks" "$@" > "$tmp/log$ranks" 2>&1 || { echo "ensemble on $ranks ranks failed:"; tail -3 "$tmp/log$ranks"; exit 1; }
  t=$(echo "$(date +%s.%N) - $start" | bc)
  [ -z "$t1" ] && t1=$t
  printf "%6d %8d %10.1f %8.2f\n" "$ranks" "$samples" "$t" "$(echo "$t1 / $t" | bc -l)"
done
if cmp -s "$tmp/r1/stats/summary.csv" "$tmp/r2/stats/summary.csv"; then echo "statistics identical on 1 and 2 ranks"; else echo "statistics DIFFER between 1 and 2 ranks"; fi
grep -E "^sigma_c|^E\*" "$tmp/log1" || true
