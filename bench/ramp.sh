#!/usr/bin/env bash
# The paper's ramp benchmark: 0 to -strain_max (default 10 %) in 0.5 %
# increments, each to |g|/g0 <= 1e-8, on the paper's network (default 1500
# fibrils; pass e.g. -options_file petsc-options/paper-750.opts to change).
# Prints a table per increment (Newton and CG iterations, factorisations,
# seconds) and the share of time in factorisation, CG solves and assembly
# from PETSc's -log_view, so choices can be compared as ratios in one run.
# Usage: bench/ramp.sh [fibrilnet options]
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bin/fibrilnet generate -options_file petsc-options/paper-1500.opts "$@" -net_out "$tmp/net.txt" > /dev/null
bin/fibrilnet ramp -net "$tmp/net.txt" -out "$tmp/out" -strain_max 0.1 -strain_step 0.005 -strain_step_max 0.005 -log_view "$@" > "$tmp/log" 2>&1 || true
printf "%8s %10s %7s %6s %8s %9s\n" strain "stress/MPa" newton cg factors seconds
awk -F, 'NR > 1 {printf "%8.4f %10.4f %7d %6d %8d %9.1f\n", $1, $2, $9, $10, $11, $14}' "$tmp/out/curve.csv"
grep -E "^(FNCholAnalyse|FNCholFactor|FNCholSolve|FNHessian|FNHessianConvex|FNHessianPattern|FNEnergy|KSPSolve|SNESSolve) " "$tmp/log" | awk '{printf "%-20s %10s s\n", $1, $4}'
tail -n 3 "$tmp/log" | grep -E "ramp (completed|stopped)" || grep "fibrilnet:" "$tmp/log" || true
