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
"${FIBRILNET:-bin/fibrilnet}" generate -options_file petsc-options/paper-1500.opts "$@" -net_out "$tmp/net.txt" > /dev/null
"${FIBRILNET:-bin/fibrilnet}" ramp -net "$tmp/net.txt" -out "$tmp/out" -fracture false -strain_max 0.1 -strain_step 0.005 -strain_step_max 0.005 -log_view "$@" > "$tmp/log" 2>&1 || true
printf "%8s %10s %7s %6s %8s %9s\n" strain "stress/MPa" newton cg factors seconds
awk -F, 'NR > 1 {printf "%8.4f %10.4f %7d %6d %8d %9.1f\n", $1, $2, $9, $10, $11, $14}' "$tmp/out/curve.csv"
grep -E "^(FNCholAnalyse|FNCholFactor|FNCholSolve|FNHessian|FNHessianConvex|FNHessianPattern|FNEnergy|KSPSolve|SNESSolve) " "$tmp/log" | awk '{printf "%-20s %10s s\n", $1, $4}'
tail -n 3 "$tmp/log" | grep -E "ramp (completed|stopped)" || grep "fibrilnet:" "$tmp/log" || true
# Baseline in the same run: plain Newton with a fresh factorisation every
# iteration would pay one factorisation (this run's mean) plus a solve per
# Newton iteration; the ratio is what lagging and CG saved.
awk -F, 'NR > 1 {newton += $9} END {print newton}' "$tmp/out/curve.csv" > "$tmp/newton"
grep -E "^(FNCholFactor|FNCholSolve) " "$tmp/log" | awk -v newton="$(cat "$tmp/newton")" '
  $1 == "FNCholFactor" {fc = $2; ft = $4} $1 == "FNCholSolve" {sc = $2; st = $4}
  END {if (fc > 0 && sc > 0) {base = newton * (ft / fc + st / sc); printf "fresh-factor Newton baseline: %d iterations x (%.1f s factor + %.2f s solve) = %.0f s; this run spent %.0f s in factorisations and solves (ratio %.2f)\n", newton, ft / fc, st / sc, base, ft + st, (ft + st) / base}}'
# OUT=DIR keeps the curve and the -log_view output.
if [ -n "${OUT:-}" ]; then mkdir -p "$OUT" && cp "$tmp/out/curve.csv" "$tmp/log" "$OUT/"; fi
