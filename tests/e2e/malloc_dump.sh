#!/usr/bin/env bash
# Memory held at exit, by PETSc's own accounting: a small ramp to failure, a
# small ensemble of two samples, and an ensemble whose only sample fails (its
# box is too crowded to place the fibrils: the ensemble records it and goes
# on, so the failed sample must free what it built) run with -malloc_debug
# -malloc_dump, which lists every PetscMalloc not freed and every PETSc object
# not destroyed by PetscFinalize. Any such line is a failure.
# Output: "ok NAME" / "not ok NAME: why".
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
[ -x "$bin" ] || { echo "malloc_dump.sh: $bin missing" >&2; exit 2; }
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
scene="-fibrils 12 -nodes_per_fibril 7 -box 0.8,1.2,0.8 -grip_width 0.25"
breaking="-strain_max 0.4 -strain_step 0.05 -break_link_strain 0.05 -break_disorder uniform -failure_stress_fraction 0.9"
crowded="-fibrils 60 -nodes_per_fibril 7 -box 0.8,1.2,0.8 -grip_width 0.25 -place_attempts 50"
stats="-stats_strain_bin 0.005 -stats_bootstrap 99 -stats_plots false"

# NAME WANT ARGS...: runs fibrilnet ARGS with -malloc_dump; the run must
# succeed, print WANT, and PETSc must list nothing unfreed ("[rank] N bytes
# FUNCTION() at FILE:LINE").
check() {
  local name=$1 want=$2 status blocks
  shift 2
  "$bin" "$@" -malloc_debug -malloc_dump > "$tmp/$name.log" 2>&1
  status=$?
  blocks=$(grep -cE '^\[ *[0-9]+\] *[0-9]+ bytes ' "$tmp/$name.log")
  if [ "$status" -ne 0 ]; then echo "not ok malloc_dump_$name: exited with status $status ($(tail -2 "$tmp/$name.log" | tr '\n' '|'))"
  elif ! grep -q "$want" "$tmp/$name.log"; then echo "not ok malloc_dump_$name: no \"$want\" in its output"
  elif [ "$blocks" -gt 0 ]; then echo "not ok malloc_dump_$name: $blocks blocks unfreed: $(grep -E '^\[ *[0-9]+\] *[0-9]+ bytes ' "$tmp/$name.log" | head -3 | tr '\n' '|')"
  else echo "ok malloc_dump_$name"; fi
}

# shellcheck disable=SC2086
check ramp_to_failure "ramp completed: the sample failed" ramp $scene $breaking -out "$tmp/ramp"
# shellcheck disable=SC2086
check ensemble "ensemble: 2 samples" ensemble -samples 2 $scene $breaking $stats -out "$tmp/ensemble"
# shellcheck disable=SC2086
check ensemble_failing_sample "STOPPED  (error: Could not place fibril" ensemble -samples 1 $crowded $breaking $stats -out "$tmp/failing"
