#!/usr/bin/env bash
# Generation time of the paper's networks (750, 1500 fibrils; 12000 in the
# doubled box), and how it scales against the 1500-fibril run in the same
# invocation: a cost linear in the number of nodes gives time ratio = node ratio.
# Then the assembly benchmark on the 1500-fibril network.
# Usage: bench/generate.sh [extra fibrilnet options]
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet build/bench/assembly
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() { # name, options...
  local name=$1; shift
  local t0 t1
  t0=$(date +%s.%N)
  bin/fibrilnet generate "$@" -net_out "$tmp/$name.txt" -info :sys "${EXTRA[@]}" > "$tmp/$name.log" 2>&1
  t1=$(date +%s.%N)
  echo "$name $(echo "$t1 - $t0" | bc) $(grep -o 'nodes [0-9]*' "$tmp/$name.log" | head -1 | cut -d' ' -f2) $(grep -o 'links [0-9]*' "$tmp/$name.log" | head -1 | cut -d' ' -f2) $(grep -o 'in [0-9]* attempts' "$tmp/$name.log" | cut -d' ' -f2)"
}
EXTRA=("$@")
{
  run paper-750 -fibrils 750
  run paper-1500 -fibrils 1500
  run paper-12000 -fibrils 12000 -box 15,60,7.5
} > "$tmp/table"
base=$(awk '$1 == "paper-1500" {print $2, $3}' "$tmp/table")
printf "%-12s %9s %9s %9s %11s %12s %12s\n" network seconds nodes links attempts "time ratio" "node ratio"
while read -r name sec nodes links attempts; do
  awk -v n="$name" -v s="$sec" -v nd="$nodes" -v l="$links" -v a="$attempts" -v base="$base" 'BEGIN { split(base, b, " "); printf "%-12s %9.2f %9d %9d %11d %12.2f %12.2f\n", n, s, nd, l, a, s / b[1], nd / b[2] }'
done < "$tmp/table"
echo
build/bench/assembly -net "$tmp/paper-1500.txt"
