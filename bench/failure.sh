#!/usr/bin/env bash
# One sample ramped to failure: wall time, time to the peak, equilibria (by
# kind: strain increments and re-solves after breaks), Newton and CG
# iterations, factorisations, breaks and avalanches, σ_c and how the run
# ended. With BASELINE=path/to/an/older/fibrilnet the same sample is run
# with it too, one after the other, and the ratios (baseline / this) are
# printed: compare the two in one invocation, not against a figure from
# another day. The default scene is the 400-fibril sample of the paper's
# density (doc/fracture.md), without the gauge section (-break_grip_margin 0:
# 3 um at each end would leave 2 um of its 8 um breakable), the sample of
# bench/RESULTS.md's figures; the paper's sample itself is
# `bench/failure.sh -options_file petsc-options/paper-1500.opts`. Set OUT=DIR
# to keep the runs. Columns of curve.csv and
# fracture.csv are read by their header names.
# Usage: [BASELINE=old/fibrilnet] [OUT=DIR] bench/failure.sh [ramp options]
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
bin=${FIBRILNET:-bin/fibrilnet}
out=${OUT:-$(mktemp -d)}
[ -n "${OUT:-}" ] || trap 'rm -rf "$out"' EXIT
mkdir -p "$out"
[ $# -gt 0 ] || set -- -options_file petsc-options/paper-1500.opts -fibrils 400 -box 7.5,8,3.75 -break_grip_margin 0
export OPENBLAS_NUM_THREADS=1

# run NAME BINARY: the ramp into $out/NAME, its wall time in $out/NAME/wall.
run() {
  local name=$1 binary=$2 start
  rm -rf "${out:?}/$name"
  mkdir -p "$out/$name"
  start=$(date +%s.%N)
  "$binary" ramp -out "$out/$name" "${@:3}" > "$out/$name/log" 2>&1 || true
  echo "$(date +%s.%N) - $start" | bc > "$out/$name/wall"
}

# row NAME: one line of the table from curve.csv, fracture.csv and the log.
row() {
  local dir=$out/$1
  awk -F, -v name="$1" -v wall="$(cat "$dir/wall")" -v ended="$(grep -cE '^failed:' "$dir/log")" '
    FNR == 1 && FILENAME ~ /curve/ { for (i = 1; i <= NF; i++) c[$i] = i; next }
    FNR == 1 && FILENAME ~ /fracture/ { for (i = 1; i <= NF; i++) f[$i] = i; next }
    FILENAME ~ /curve/ {
      if ($1 != last_strain) increments++; else resolves++
      last_strain = $1; newton += $c["newton_its"]; cg += $c["linear_its"]; fact = $c["factorizations"]
      if ($2 > peak) { peak = $2; t_peak = $c["seconds"] }
      breaks = $c["broken_links"] + $c["broken_segments"]
    }
    FILENAME ~ /fracture/ && FNR == 2 { avalanches = $f["avalanches"] }
    END {
      printf "%-10s %9.1f %9.1f %6d %7d %7d %7d %6d %7d %6d %12.8g %s\n", name, wall, t_peak, increments - 1, resolves, newton, cg, fact, breaks, avalanches, peak, ended ? "failed" : "not failed"
    }' "$dir/curve.csv" "$dir/fracture.csv"
}

# costs NAME: seconds per equilibrium by kind, from the curve's seconds: an
# increment that lands on a break (a re-solve follows it) carries the
# rejected solves that located it; re-solves before and after the peak.
costs() {
  awk -F, -v name="$1" '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { t[NR] = $c["seconds"]; s[NR] = $1; n = NR; if ($2 > peak) { peak = $2; at = NR } }
    END {
      for (i = 3; i <= n; i++) {
        dt = t[i] - t[i - 1]
        if (s[i] != s[i - 1]) { if (i < n && s[i + 1] == s[i]) { lb++; tlb += dt } else { pi++; tpi += dt } }
        else if (i <= at) { rb++; trb += dt } else { ra++; tra += dt }
      }
      printf "%-10s s/increment %.2f (%d), s/increment onto a break %.2f (%d), s/re-solve to the peak %.2f (%d), after it %.2f (%d)\n", name, pi ? tpi / pi : 0, pi, lb ? tlb / lb : 0, lb, rb ? trb / rb : 0, rb, ra ? tra / ra : 0, ra
    }' "$out/$1/curve.csv"
}

echo "sample: $*"
printf "%-10s %9s %9s %6s %7s %7s %7s %6s %7s %6s %12s %s\n" run wall_s peak_s incr resolve newton cg factor breaks aval sigma_c_MPa end
run this "$bin" "$@"
row this
costs this
# peak_seconds NAME: when the run reached its peak stress (curve.csv seconds).
peak_seconds() { awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } $2 > p { p = $2; t = $c["seconds"] } END { print t }' "$out/$1/curve.csv"; }
if [ -n "${BASELINE:-}" ]; then
  run baseline "$BASELINE" "$@"
  row baseline
  costs baseline
  printf "baseline / this, wall time: %.2f\n" "$(echo "$(cat "$out/baseline/wall") / $(cat "$out/this/wall")" | bc -l)"
  printf "baseline / this, peak time: %.2f\n" "$(echo "$(peak_seconds baseline) / $(peak_seconds this)" | bc -l)"
fi
grep -hE "^(failed|not failed|note|fibrilnet:)" "$out/this/log" || true
