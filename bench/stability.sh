#!/usr/bin/env bash
# Stability table: the ramp on stiff, sparse, floppy and extreme scenes, each
# with its outcome, Newton iterations, factorisations, the snaps recorded,
# the worst final |g|/g0, the lowest curvature of the Hessian over the ramp
# (negative: a saddle was kept) and the time. The 400-fibril scenes are the
# paper's density in a shorter box (7.5 x 8 x 3.75 um) ramped to 5 %; the
# floppy ones are 100 fibrils at half the density (3.75 x 15 x 1.875 um,
# seeds 1-5) to 10 %; the last three are the paper's 750-fibril scene 0-10 %,
# as it is (p = 0.5) and at p = 0.25 and 0.75. With BASELINE=path
# to another fibrilnet build, each scene is run with it too, after the
# current build (one at a time: both use the two cores), and its outcome and
# time are printed beside.
# FIBRILNET=path runs that build instead of bin/fibrilnet; SCENES=regex only
# the scenes whose names match; KEEP=dir keeps each run's output there
# (new<i>/, base<i>/ and their logs, i counting the scenes run); TIMEOUT=s
# stops a ramp after s seconds (outcome "stopped", its last row shown).
# Usage: [FIBRILNET=build] [BASELINE=old/fibrilnet] [SCENES="regex"] [KEEP=dir] [TIMEOUT=s] bench/stability.sh
set -u
cd "$(dirname "$0")/.."
make -s bin/fibrilnet
bin=${FIBRILNET:-bin/fibrilnet}
if [ -n "${KEEP:-}" ]; then
  tmp=$KEEP
  mkdir -p "$tmp" || exit 2
else
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
fi
dense="-options_file petsc-options/paper-1500.opts -fibrils 400 -box 7.5,8,3.75"
floppy="-options_file petsc-options/paper-1500.opts -fibrils 100 -box 3.75,15,1.875"
# name | generation options | ramp options
scenes=(
  "default|$dense|-strain_max 0.05"
  "k_l 133|$dense|-strain_max 0.05 -link_k 133"
  "k_l 1330|$dense|-strain_max 0.05 -link_k 1330"
  "bilinear links|$dense|-strain_max 0.05 -link_law bilinear"
  "p = 0.05|$dense -link_prob 0.05|-strain_max 0.05"
  "p = 0.1|$dense -link_prob 0.1|-strain_max 0.05"
  "p = 1|$dense -link_prob 1|-strain_max 0.05"
  "b = 0.15|$dense -link_dist 0.15|-strain_max 0.05"
  "b = 0.45|$dense -link_dist 0.45|-strain_max 0.05"
  "cut repulsion|$dense -repulsion cut|-strain_max 0.05 -repulsion cut"
  "compression to -5 %|$dense|-strain_max -0.05"
  "floppy, seed 1|$floppy -seed 1|-strain_max 0.1"
  "floppy, seed 2|$floppy -seed 2|-strain_max 0.1"
  "floppy, seed 3|$floppy -seed 3|-strain_max 0.1"
  "floppy, seed 4|$floppy -seed 4|-strain_max 0.1"
  "floppy, seed 5|$floppy -seed 5|-strain_max 0.1"
  "paper 750, 0-10 %|-options_file petsc-options/paper-750.opts|-strain_max 0.1"
  "paper 750, p = 0.25|-options_file petsc-options/paper-750.opts -link_prob 0.25|-strain_max 0.1"
  "paper 750, p = 0.75|-options_file petsc-options/paper-750.opts -link_prob 0.75|-strain_max 0.1"
)

# Totals over a curve.csv, its columns found by name: Newton iterations,
# factorisations (the last row's), snaps, worst |g|/g0, lowest curvature
# (over the solved states: the start is not checked).
summarise() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { newton += $c["newton_its"]; f = $c["factorizations"]; snaps += $c["snaps"]; if ($c["relative_gradient"] > worst) worst = $c["relative_gradient"] }
    NR > 2 && ("lowest_curvature" in c) && (lowest == "" || $c["lowest_curvature"] < lowest) { lowest = $c["lowest_curvature"] }
    END { printf "%7d %8d %6s %12.2e %12s", newton, f, ("snaps" in c) ? snaps : "-", worst, lowest == "" ? "-" : sprintf("%.3g", lowest) }' "$1"
}

run() { # binary, generation options, ramp options, output dir -> outcome and seconds
  local bin=$1 gen=$2 ramp=$3 out=$4 start outcome
  # shellcheck disable=SC2086
  "$bin" generate $gen -net_out "$out.net" > /dev/null 2>&1 || { echo "no-network 0"; return; }
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  if timeout -s KILL "${TIMEOUT:-0}" "$bin" ramp -net "$out.net" -out "$out" -fracture false -strain_step 0.005 $ramp > "$out.log" 2>&1; then outcome=completed; else outcome=stopped; fi
  echo "$outcome $(echo "$(date +%s.%N) - $start" | bc)"
}

printf "%-22s %-10s %7s %8s %6s %12s %12s %9s" scene outcome newton factors snaps "worst|g|/g0" "lowest_N/m" seconds
[ -n "${BASELINE:-}" ] && printf "   %-10s %9s %7s" baseline seconds ratio
printf "\n"
i=0
for entry in "${scenes[@]}"; do
  IFS='|' read -r name gen ramp <<< "$entry"
  [[ $name =~ ${SCENES:-.} ]] || continue
  i=$((i + 1))
  read -r outcome seconds < <(run "$bin" "$gen" "$ramp" "$tmp/new$i")
  printf "%-22s %-10s %s %9.1f" "$name" "$outcome" "$( [ -f "$tmp/new$i/curve.csv" ] && summarise "$tmp/new$i/curve.csv" || printf "%7s %8s %6s %12s %12s" - - - - -)" "$seconds"
  if [ -n "${BASELINE:-}" ]; then
    read -r base_outcome base_seconds < <(run "$BASELINE" "$gen" "$ramp" "$tmp/base$i")
    printf "   %-10s %9.1f %7.2f" "$base_outcome" "$base_seconds" "$(echo "$seconds / $base_seconds" | bc -l)"
  fi
  printf "\n"
  [ "$outcome" = stopped ] && tail -n 2 "$tmp/new$i.log" | sed 's/^/    /'
done
