#!/usr/bin/env bash
# Cost against size: networks of the paper's density (the 1500-fibril
# network's box scaled by (N/1500)^(1/3) on every side, fibrils of 51 nodes),
# ramped without breaking from 0 to STRAIN (default 2 %) in 0.5 % increments
# with each solver configuration, on 1 or more MPI ranks; per run the time per
# increment, Newton and CG iterations per increment, preconditioner builds
# and the peak memory (summed over ranks); then per configuration the log-log
# slope of time per increment against unknowns (3 per node, the grips' few
# included; least squares over the sizes it completed). A run past TIMEOUT seconds (default 3600) is reported as such.
# Each run is alone on the machine: run nothing else beside this script.
# Usage: [SIZES="750 1500 ..."] [STRAIN=s] [TIMEOUT=s] [CONFIGS="label ..."] bench/scale.sh
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sizes=${SIZES:-750 1500 3000 6000 12000}
strain=${STRAIN:-0.02}
timeout=${TIMEOUT:-3600}
# label|ranks|options
configs=(
  "cholmod|1|"
  "gamg|1|-options_file petsc-options/solver-iterative.opts"
  "bjacobi-cholmod|2|"
  "gamg|2|-options_file petsc-options/solver-iterative.opts"
  "bddc|2|-options_file petsc-options/solver-bddc.opts"
)
printf "%-16s %5s %7s %9s %9s %8s %8s %7s %9s %8s\n" solver ranks fibrils unknowns increments s/incr newton/i cg/i builds peak_GB
for n in $sizes; do
  scale=$(awk -v n="$n" 'BEGIN {printf "%.6f", (n / 1500) ^ (1 / 3)}')
  box=$(awk -v s="$scale" 'BEGIN {printf "%.4f,%.4f,%.4f", 7.5 * s, 30 * s, 3.75 * s}')
  "$bin" generate -options_file petsc-options/paper-1500.opts -fibrils "$n" -box "$box" -net_out "$tmp/net$n.txt" > "$tmp/gen$n.log"
  nodes=$(awk '/^box/ {for (i = 1; i <= NF; i++) if ($i == "nodes") print $(i + 1)}' "$tmp/gen$n.log" | tr -d ,)
  for c in "${configs[@]}"; do
    label=${c%%|*}
    rest=${c#*|}
    ranks=${rest%%|*}
    options=${rest#*|}
    if [ -n "${CONFIGS:-}" ] && ! [[ " $CONFIGS " == *" $label/$ranks "* ]]; then continue; fi
    launch=()
    [ "$ranks" -gt 1 ] && launch=(env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n "$ranks")
    out="$tmp/$label-$ranks-$n"
    # shellcheck disable=SC2086
    if timeout -s KILL "$timeout" "${launch[@]}" "$bin" ramp -net "$tmp/net$n.txt" -out "$out" -fracture false -strain_max "$strain" -strain_step 0.005 -strain_step_max 0.005 $options > "$out.log" 2>&1; then
      peak=$(sed -n 's/.*peak memory \([0-9.e+-]*\) GB.*/\1/p' "$out.log")
      awk -F, -v label="$label" -v ranks="$ranks" -v n="$n" -v u=$((3 * nodes)) -v peak="$peak" '
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        NR > 2 { k++; newton += $c["newton_its"]; cg += $c["linear_its"] }
        { t = $c["seconds"]; f = $c["factorizations"] }
        END { printf "%-16s %5d %7d %9d %9d %8.1f %8.1f %7.1f %9d %8s\n", label, ranks, n, u, k, t / k, newton / k, cg / k, f, peak }' "$out/curve.csv"
    else
      printf "%-16s %5d %7d %9d %s\n" "$label" "$ranks" "$n" $((3 * nodes)) "did not complete in $timeout s: $(tail -c 160 "$out.log" | tr '\n' ' ')"
    fi
  done
done | tee "$tmp/table"
echo "log-log slope of time per increment against unknowns:"
awk 'NF == 10 && $1 != "solver" { key = $1 " on " $2; x = log($4); y = log($6); n[key]++; sx[key] += x; sy[key] += y; sxx[key] += x * x; sxy[key] += x * y }
  END { for (k in n) if (n[k] > 1) printf "  %-24s %.2f (%d sizes)\n", k, (n[k] * sxy[k] - sx[k] * sy[k]) / (n[k] * sxx[k] - sx[k] * sx[k]), n[k] }' "$tmp/table"
