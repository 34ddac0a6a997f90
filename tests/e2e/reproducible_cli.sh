#!/usr/bin/env bash
# Same build, same options, same files, whatever the clock, the environment
# or the rank count: a ramp to failure writes the same files byte for byte
# (curve.csv but its seconds column, breaks.csv, avalanches.csv,
# fracture.csv, broken.vtk) with -checkpoint_interval -1 and 0 and with
# OPENBLAS_NUM_THREADS and OMP_NUM_THREADS set; two runs that stop at the
# same state leave byte-identical checkpoints; an ensemble writes the same
# files on 1 and 2 MPI ranks; options.txt records the build and the BLAS
# threads; the source calls no reduction whose rounding follows an array's
# address. Output: "ok NAME" / "not ok NAME: why".
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
scene="-fibrils 40 -nodes_per_fibril 11 -box 1.2,2.4,1.2 -grip_width 0.3"
breaking="-strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform -failure_stress_fraction 0.7"

# same_files A B: nothing, or the files of ramp directory B that differ from A's.
same_files() {
  local column why=""
  column=$(head -1 "$1/curve.csv" | tr , '\n' | grep -n '^seconds$' | cut -d: -f1)
  cmp -s <(cut -d, -f"$column" --complement "$1/curve.csv") <(cut -d, -f"$column" --complement "$2/curve.csv") || why="$why curve.csv"
  for f in breaks.csv avalanches.csv fracture.csv broken.vtk; do cmp -s "$1/$f" "$2/$f" || why="$why $f"; done
  echo "$why"
}

# shellcheck disable=SC2086
"$bin" ramp $scene $breaking -checkpoint_interval -1 -out "$tmp/never" > "$tmp/never.log" 2>&1
# shellcheck disable=SC2086
"$bin" ramp $scene $breaking -checkpoint_interval 0 -out "$tmp/always" > "$tmp/always.log" 2>&1
if grep -q "the sample failed" "$tmp/never.log" && grep -q "the sample failed" "$tmp/always.log"; then echo "ok reproducible_runs_fail"; else echo "not ok reproducible_runs_fail: $(tail -1 "$tmp/always.log")"; fi
why=$(same_files "$tmp/never" "$tmp/always")
if [ -z "$why" ]; then echo "ok reproducible_checkpoint_interval_changes_nothing"; else echo "not ok reproducible_checkpoint_interval_changes_nothing: differ in$why"; fi
# shellcheck disable=SC2086
OPENBLAS_NUM_THREADS=2 OMP_NUM_THREADS=2 "$bin" ramp $scene $breaking -out "$tmp/threads" > /dev/null 2>&1
why=$(same_files "$tmp/never" "$tmp/threads")
if [ -z "$why" ]; then echo "ok reproducible_blas_environment_changes_nothing"; else echo "not ok reproducible_blas_environment_changes_nothing: differ in$why"; fi
if grep -q "^# build: fibrilnet [^ ]*, gcc .*; PETSc 3\.[0-9.]*, SLEPc .*, CHOLMOD .*, BLAS " "$tmp/never/options.txt" && grep -q "^# ranks: 1; BLAS threads: 1, and 2 in CHOLMOD's factorisations" "$tmp/never/options.txt"; then echo "ok reproducible_options_record_build_and_threads"
else echo "not ok reproducible_options_record_build_and_threads: $(head -2 "$tmp/never/options.txt" | tr '\n' '|')"; fi

# A run that stops inside an avalanche (no equilibrium after a break) keeps
# the checkpoint of its last resume point: two runs, one with other BLAS
# environment variables, leave the same bytes.
stops="ramp $scene -strain_max 0.05 -strain_step 0.005 -break_link_strain 0.003 -repulsion cut -break_resolve_rtol 0 -checkpoint_interval 0"
# shellcheck disable=SC2086
"$bin" $stops -out "$tmp/stop1" > /dev/null 2>&1
# shellcheck disable=SC2086
OPENBLAS_NUM_THREADS=3 OMP_NUM_THREADS=2 "$bin" $stops -out "$tmp/stop2" > /dev/null 2>&1
if [ -s "$tmp/stop1/checkpoint.bin" ] && cmp -s "$tmp/stop1/checkpoint.bin" "$tmp/stop2/checkpoint.bin"; then echo "ok reproducible_checkpoints_of_one_state_identical"
else echo "not ok reproducible_checkpoints_of_one_state_identical: $(ls -l "$tmp"/stop?/checkpoint.bin 2>&1 | tr '\n' '|')"; fi

# An ensemble on 1 and on 2 ranks (with BLAS environment variables set):
# every file the same. Densely linked, so that a factorisation costs more
# than the lagging rule's floor: a refactor decision that depended on the
# rank count (the thread count) would show here.
ensemble="ensemble -samples 2 -fibrils 80 -box 3.75,12,1.875 -link_prob 1 -link_dist 0.5 -strain_max 0.1 -strain_step 0.01 -break_link_strain 0.02 -break_fibril_strain 0.03 -break_disorder uniform -failure_stress_fraction 0.9 -stats_strain_bin 0.002 -stats_bootstrap 99 -stats_plots false"
if command -v mpirun > /dev/null; then
  # shellcheck disable=SC2086
  "$bin" $ensemble -out "$tmp/e1" > "$tmp/e1.log" 2>&1
  # shellcheck disable=SC2086
  OPENBLAS_NUM_THREADS=2 OMP_NUM_THREADS=3 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 --oversubscribe "$bin" $ensemble -out "$tmp/e2" > "$tmp/e2.log" 2>&1
  why=""
  for f in $(cd "$tmp/e1" && find . -type f | sort); do cmp -s "$tmp/e1/$f" "$tmp/e2/$f" || why="$why $f"; done
  if [ -s "$tmp/e1/stats/summary.csv" ] && [ -z "$why" ]; then echo "ok reproducible_ensemble_one_and_two_ranks_identical"; else echo "not ok reproducible_ensemble_one_and_two_ranks_identical: differ in${why:- (no statistics)}"; fi
else echo "ok reproducible_ensemble_one_and_two_ranks_identical # skip: mpirun not installed"; fi

# No reduction whose rounding depends on an array's address: OpenBLAS's
# dasum (behind VecNorm NORM_1 and NORM_1_AND_2, and BLASasum) peels to a
# 64-byte boundary, so the same vector at another heap address sums
# differently, and a run without breaking (where the line search's shift is
# scaled by the mean diagonal) left other files from run to run.
found=$(grep -rnE "VecNorm(Begin)?\([^,]*, *NORM_1(_AND_2)?\b|[ds]asum_?\(|BLASasum" src include)
if [ -z "$found" ]; then echo "ok reproducible_no_address_dependent_reductions"; else echo "not ok reproducible_no_address_dependent_reductions: $(head -3 <<< "$found" | tr '\n' '|')"; fi
