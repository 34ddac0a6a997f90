#!/usr/bin/env bash
# Why long samples cost more Newton iterations: samples of the paper's
# density (petsc-options/paper-1500.opts) of increasing length, ramped
# without breaking, with how often CG met negative curvature (the Hessian
# indefinite: buckling), how often the line search had to cut the Newton
# step and how often it relaxed a region alone (nonlinear elimination,
# doc/ramp.md). Iteration counts are deterministic, so runs of different days
# compare; the wall time is only a guide (bench/RESULTS.md).
# Usage: [OUT=DIR] [STRAIN=0.0125] bench/curvature.sh [fibrils:length ...]
#   default scenes 400:8 750:15 1500:30 (box 7.5 x length x 3.75 um)
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
out=${OUT:-$(mktemp -d)}
[ -n "${OUT:-}" ] || trap 'rm -rf "$out"' EXIT
mkdir -p "$out"
strain=${STRAIN:-0.0125}
[ $# -gt 0 ] || set -- 400:8 750:15 1500:30
export OPENBLAS_NUM_THREADS=1

printf "%-8s %9s %7s %7s %9s %11s %10s %8s %9s\n" fibrils length_um strain newton cg neg_curve cut_steps relaxed wall_s
for scene in "$@"; do
  fibrils=${scene%%:*} length=${scene#*:}
  [[ $scene =~ ^[0-9]+:[0-9.]+$ ]] || { echo "curvature: scene \"$scene\": expected fibrils:length, e.g. 400:8" >&2; exit 2; }
  log=$out/ramp_$fibrils.log
  start=$(date +%s.%N)
  bin/fibrilnet ramp -options_file petsc-options/paper-1500.opts -fibrils "$fibrils" -box "7.5,$length,3.75" \
    -strain_max "$strain" -fracture false -out "$out/ramp_$fibrils" \
    -snes_monitor -ksp_converged_reason -info :sneslinesearch > "$log" 2>&1 || { echo "curvature: the ramp of $scene failed; see $log" >&2; exit 1; }
  wall=$(echo "$(date +%s.%N) - $start" | bc)
  awk -v f="$fibrils" -v l="$length" -v e="$strain" -v wall="$wall" '
    /^strain/ { for (i = 1; i < NF; i++) { if ($i == "newton") newton += $(i + 1); if ($i == "cg") cg += $(i + 1) } }
    /DIVERGED_INDEFINITE_MAT/ { negative++ }
    /<sneslinesearch> Apply\(\): step / && $5 != "1.," { cut++ }
    /<sneslinesearch> Eliminate\(\): relaxed/ { relaxed++ }
    END { printf "%-8s %9s %7s %7d %9d %11d %10d %8d %9.1f\n", f, l, e, newton, cg, negative, cut, relaxed, wall }' "$log"
done
