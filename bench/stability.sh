#!/usr/bin/env bash
# Stability table: the ramp on stiff and extreme scenes, each with its outcome,
# Newton iterations, the worst final |g|/g0 and time, against the default
# scene in the same run. The network is the paper's density in a shorter box
# (400 fibrils, 7.5 x 8 x 3.75 um) so the table takes minutes, not hours;
# pass generation options to change it (e.g. -options_file petsc-options/paper-750.opts).
# Usage: bench/stability.sh [generation options]
set -u
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ramp="-strain_max 0.02 -strain_step 0.005"
scenes=(
  "default|"
  "k_l 133|-link_k 133"
  "k_l 1330|-link_k 1330"
  "bilinear links|-link_law bilinear"
  "p = 0.05|gen:-link_prob 0.05"
  "p = 1|gen:-link_prob 1"
  "b = 0.15|gen:-link_dist 0.15"
  "b = 0.45|gen:-link_dist 0.45"
  "cut repulsion|-repulsion cut"
  "compression (buckling)|-strain_max -0.02"
)
printf "%-24s %-10s %7s %6s %8s %12s %9s\n" scene outcome newton cg factors "worst |g|/g0" seconds
base_time=""
for entry in "${scenes[@]}"; do
  name=${entry%%|*} opts=${entry#*|} gen="" run=""
  case $opts in gen:*) gen=${opts#gen:} ;; *) run=$opts ;; esac
  # shellcheck disable=SC2086
  bin/fibrilnet generate -fibrils 400 -box 7.5,8,3.75 "$@" $gen -net_out "$tmp/net.txt" > /dev/null 2>&1 || { printf "%-24s %-10s\n" "$name" "no network"; continue; }
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  if bin/fibrilnet ramp -net "$tmp/net.txt" -out "$tmp/out" $ramp $run > "$tmp/log" 2> "$tmp/err"; then outcome=completed; else outcome=stopped; fi
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  awk -F, -v n="$name" -v o="$outcome" -v s="$seconds" 'NR > 1 {newton += $9; cg += $10; if ($13 > worst) worst = $13; f = $11}
    END {printf "%-24s %-10s %7d %6d %8d %12.2e %9.1f\n", n, o, newton, cg, f, worst, s}' "$tmp/out/curve.csv"
  [ "$outcome" = stopped ] && sed 's/^/    /' "$tmp/err"
done
