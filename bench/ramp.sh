#!/usr/bin/env bash
# The paper's ramp benchmark: 0 to -strain_max (default 10 %) in 0.5 %
# increments, each to |g|/g0 <= 1e-8, on the paper's network (default 1500
# fibrils; pass e.g. -options_file petsc-options/paper-750.opts to change).
# Prints a table per increment (Newton and CG iterations, factorisations,
# seconds, lowest curvature) and where the time went from PETSc's -log_view
# (factorisations, CG's triangular solves, assembly, local relaxations, the
# stability check). With BASELINE=path/to/another/fibrilnet the same network
# is ramped by that build too, after this one (each alone on the machine: a
# factorisation uses both cores), with the ratios of the totals and the
# largest stress difference between the two curves. RANKS=N runs this build's
# ramp on N MPI ranks (one network across them), BASELINE_RANKS the
# baseline's (default 1): BASELINE=bin/fibrilnet RANKS=2 compares 2 ranks
# with 1 on the same build. OPTIONS="..." are given to this build's ramp
# only (a solver for several ranks against the one-rank baseline).
# Usage: [BASELINE=old/fibrilnet] [RANKS=N] [BASELINE_RANKS=N] [OPTIONS=...] [OUT=DIR] bench/ramp.sh [fibrilnet options]
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" generate -options_file petsc-options/paper-1500.opts "$@" -net_out "$tmp/net.txt" > /dev/null

# ramp NAME BINARY RANKS: the ramp into $tmp/NAME (curve.csv and the -log_view output in log).
ramp() {
  local launch=()
  [ "$3" -gt 1 ] && launch=(env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n "$3")
  "${launch[@]}" "$2" ramp -net "$tmp/net.txt" -out "$tmp/$1" -fracture false -strain_max 0.1 -strain_step 0.005 -strain_step_max 0.005 -log_view "${@:4}" > "$tmp/$1.log" 2>&1 || true
}

# table NAME: one row per increment, columns of curve.csv found by name.
table() {
  echo "$1:"
  printf "%8s %10s %7s %6s %8s %9s %12s\n" strain "stress/MPa" newton cg factors seconds "lowest_N/m"
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    NR > 2 { printf "%8.4f %10.4f %7d %6d %8d %9.1f %12s\n", $c["strain"], $c["stress"], $c["newton_its"], $c["linear_its"], $c["factorizations"] - f, $c["seconds"] - t,
             ("lowest_curvature" in c) ? sprintf("%.3g", $c["lowest_curvature"]) : "-" }
    { f = $c["factorizations"]; t = $c["seconds"]; newton += $c["newton_its"]; cg += $c["linear_its"] }
    END { printf "%8s %10s %7d %6d %8d %9.1f\n", "total", "", newton, cg, f, t }' "$tmp/$1/curve.csv"
  echo "where the time went (-log_view, seconds, calls):"
  grep -E "^(SNESSolve|KSPSolve|FNCholFactor|FNCholAnalyse|FNCholSolve|FNHessian|FNHessianConvex|FNHessianPattern|FNEnergy|FNRelax|FNStability|MatMult|PCSetUp|PCApply|FNDistRows|FNDistCopy|MatCholFctrNum|MatSolve) " "$tmp/$1.log" | awk '{printf "  %-17s %9s %7s\n", $1, $4, $2}'
  tail -n 3 "$tmp/$1.log" | grep -E "ramp (completed|stopped)" || grep "fibrilnet:" "$tmp/$1.log" || true
}

# totals NAME: Newton, CG, factorisations, seconds.
totals() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { n += $c["newton_its"]; g += $c["linear_its"]; f = $c["factorizations"]; t = $c["seconds"] } END { print n, g, f, t }' "$tmp/$1/curve.csv"
}

# shellcheck disable=SC2086
ramp this "$bin" "${RANKS:-1}" "$@" ${OPTIONS:-}
table this
if [ -n "${BASELINE:-}" ]; then
  ramp baseline "$BASELINE" "${BASELINE_RANKS:-1}" "$@"
  table baseline
  read -r n1 g1 f1 t1 < <(totals this)
  read -r n0 g0 f0 t0 < <(totals baseline)
  printf "baseline / this: time %.2f, Newton iterations %.2f, CG iterations %.2f, factorisations %.2f\n" "$(echo "$t0 / $t1" | bc -l)" "$(echo "$n0 / $n1" | bc -l)" "$(echo "$g0 / $g1" | bc -l)" "$(echo "$f0 / $f1" | bc -l)"
  # The two curves at the strains both reached: largest relative stress difference.
  awk -F, 'FNR == 1 { next } NR == FNR { s[$1] = $2; next } ($1 in s) && $2 != 0 { d = (s[$1] - $2) / $2; if (d < 0) d = -d; if (d > m) { m = d; at = $1 } }
    END { printf "largest relative stress difference between the curves: %.2e (strain %s)\n", m, at }' "$tmp/this/curve.csv" "$tmp/baseline/curve.csv"
fi
# OUT=DIR keeps the curves and the -log_view output.
if [ -n "${OUT:-}" ]; then
  mkdir -p "$OUT"
  cp "$tmp/this/curve.csv" "$OUT/curve.csv"
  cp "$tmp/this.log" "$OUT/log"
  if [ -n "${BASELINE:-}" ]; then cp "$tmp/baseline/curve.csv" "$OUT/baseline_curve.csv" && cp "$tmp/baseline.log" "$OUT/baseline_log"; fi
fi
