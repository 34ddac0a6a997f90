#!/usr/bin/env bash
# fibrilnet ramp -resume, end to end: a ramp to failure killed with SIGKILL
# at three points (between increments, while an increment is aimed at a
# break, inside an avalanche) and resumed from its last checkpoint, and one
# stopped by SIGINT and resumed, each give the uninterrupted run's files
# byte for byte (curve.csv but its seconds column, breaks.csv,
# avalanches.csv, fracture.csv, broken.vtk). A finished run leaves no
# checkpoint; a checkpoint of another network, a truncated one, other
# thresholds are refused in one line; a run with -log_view resumes without
# it.
# Output: "ok NAME" / "not ok NAME: why".
set -u
cd "$(dirname "$0")/../.." || exit 2
. tests/e2e/lib/resume.sh
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d) || exit 2
pid=""
trap '[ -n "$pid" ] && kill -9 $pid 2> /dev/null; rm -rf "$tmp"' EXIT
# Checkpoints at every increment: the run killed at any point has one.
run="ramp -fibrils 40 -nodes_per_fibril 11 -box 1.2,2.4,1.2 -grip_width 0.3 -strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform -failure_stress_fraction 0.7 -checkpoint_interval 0 -info :sys"

# Starts the run into $tmp/$1 and sends signal $2 once the command $3 (given
# the run's directory and log) succeeds.
# shellcheck disable=SC2086
interrupt() { interrupt_run "$tmp/$1" "$2" "$3" "$bin" $run -out "$tmp/$1"; }
# Where to stop: after 30 rows; once an increment is aimed at a break (the
# log says so); once the last row is a re-solve inside an avalanche (the
# strain of the row before it) and more than 60 rows are written.
after_30_rows() { [ "$(rows "$1")" -gt 30 ]; }
aiming_at_a_break() { [ "$(rows "$1")" -gt 20 ] && tail -n 3 "$2" | grep -q -e "aiming at its first break" -e "overshoots a break"; }
inside_an_avalanche() { [ "$(rows "$1")" -gt 60 ] && tail -n 2 "$1/curve.csv" 2> /dev/null | awk -F, 'NR == 1 { s = $1 } NR == 2 { exit !($1 == s) }'; }

# Compares the resumed run in $tmp/$1 with the uninterrupted one, byte for byte.
same_as_uninterrupted() {
  local why
  why=$(files_differing "$tmp/full" "$tmp/$1")
  if [ -z "$why" ]; then echo "ok $1"; else echo "not ok $1: differs in$why"; fi
}

# shellcheck disable=SC2086
if "$bin" $run -out "$tmp/full" > "$tmp/full.log" 2> "$tmp/err" && grep -q "the sample failed" "$tmp/full.log"; then echo "ok resume_reference_run_fails"; else echo "not ok resume_reference_run_fails: $(head -c 300 "$tmp/err")"; fi
if [ ! -e "$tmp/full/checkpoint.bin" ] && [ -s "$tmp/full/options.txt" ]; then echo "ok resume_finished_run_leaves_no_checkpoint"; else echo "not ok resume_finished_run_leaves_no_checkpoint: $(ls "$tmp/full" | tr '\n' ' ')"; fi

for point in after_30_rows aiming_at_a_break inside_an_avalanche; do
  interrupt "killed_$point" KILL $point
  rows_killed=$(($(rows "$tmp/killed_$point") - 1))
  [ "$point" = after_30_rows ] && cp "$tmp/killed_$point/checkpoint.bin" "$tmp/checkpoint.bin"
  if [ -s "$tmp/killed_$point/checkpoint.bin" ] && [ "$rows_killed" -lt "$(($(rows "$tmp/full") - 1))" ]; then echo "ok resume_killed_${point}_has_checkpoint"; else echo "not ok resume_killed_${point}_has_checkpoint: $rows_killed rows, $(ls "$tmp/killed_$point" | tr '\n' ' ')"; fi
  if "$bin" ramp -resume "$tmp/killed_$point" > "$tmp/killed_$point.log2" 2> "$tmp/err" && grep -q "^resumed from .* at strain" "$tmp/killed_$point.log2"; then echo "ok resume_after_sigkill_${point}_runs"; else echo "not ok resume_after_sigkill_${point}_runs: $(head -c 300 "$tmp/err")"; fi
  same_as_uninterrupted "killed_$point"
done

if interrupt stopped INT after_30_rows; then echo "not ok resume_sigint_stops_with_error_status: exit 0"; else echo "ok resume_sigint_stops_with_error_status"; fi
if grep -q "continue with: fibrilnet ramp -resume" "$tmp/stopped.log" && grep -q "interrupted at strain" "$tmp/stopped.err" && [ -s "$tmp/stopped/checkpoint.bin" ]; then echo "ok resume_sigint_writes_checkpoint"; else echo "not ok resume_sigint_writes_checkpoint: $(tail -c 300 "$tmp/stopped.err")"; fi
if "$bin" ramp -resume "$tmp/stopped" > "$tmp/stopped2.log" 2> "$tmp/err"; then echo "ok resume_after_sigint_runs"; else echo "not ok resume_after_sigint_runs: $(head -c 300 "$tmp/err")"; fi
same_as_uninterrupted stopped

# A run with -log_view, resumed without it: the options PETSc reads only at
# start-up are not carried over (set after it, -log_view ended the resumed
# run with "Must use -log_view").
# shellcheck disable=SC2086
interrupt_run "$tmp/logged" INT after_30_rows "$bin" $run -log_view ":$tmp/logged.txt" -out "$tmp/logged"
if "$bin" ramp -resume "$tmp/logged" > "$tmp/logged2.log" 2> "$tmp/err" && ! grep -q "log_view" "$tmp/err"; then echo "ok resume_leaves_startup_options_out"; else echo "not ok resume_leaves_startup_options_out: $(head -c 300 "$tmp/err")"; fi

# Refusals: one line each, naming the file and what is wrong.
refuse() {
  local name=$1 want=$2
  shift 2
  if "$bin" ramp "$@" > /dev/null 2> "$tmp/err"; then echo "not ok $name: accepted"
  elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q -- "$want" "$tmp/err"; then echo "ok $name"
  else echo "not ok $name: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi
}
refuse resume_finished_run_refused "leaves no checkpoint" -resume "$tmp/full"
mkdir -p "$tmp/bad"
cp "$tmp/killed_after_30_rows/options.txt" "$tmp/bad/"
cp "$tmp/checkpoint.bin" "$tmp/bad/"
refuse resume_other_network_refused "written for another network" -resume "$tmp/bad" -seed 2
refuse resume_other_thresholds_refused "these options draw" -resume "$tmp/bad" -break_link_strain 0.2
head -c 3000 "$tmp/checkpoint.bin" > "$tmp/bad/checkpoint.bin"
refuse resume_truncated_checkpoint_refused "checkpoint.bin: ends inside its section" -resume "$tmp/bad"
refuse resume_no_run_refused "options.txt" -resume "$tmp/nothing"
