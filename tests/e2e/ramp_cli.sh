#!/usr/bin/env bash
# fibrilnet ramp end to end: curve.csv (header, one row per equilibrium, no
# NaN), one progress line per increment, observables and VTK snapshots at the
# strains asked for, bad options rejected with one line. Output: "ok NAME" /
# "not ok NAME: why" per check.
set -u
cd "$(dirname "$0")/../.." || exit 2
. tests/e2e/lib/stability.sh
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT

"$bin" generate -fibrils 70 -nodes_per_fibril 11 -box 1.6,3,1.6 -grip_width 0.3 -net_out "$tmp/net.txt" > /dev/null 2>&1 || { echo "not ok ramp_generate: generate failed"; exit 0; }
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/out" -strain_max 0.02 -strain_step 0.005 -observe_strains 0.01 -snapshot_strains 0.02 > "$tmp/log" 2> "$tmp/err"; then echo "ok ramp_runs"; else echo "not ok ramp_runs: $(head -c 300 "$tmp/err")"; fi
curve="$tmp/out/curve.csv"
if head -1 "$curve" 2>/dev/null | grep -q '^strain,stress,'; then echo "ok ramp_curve_header"; else echo "not ok ramp_curve_header: $(head -1 "$curve" 2>&1)"; fi
rows=$(($(wc -l < "$curve") - 1))
progress=$(grep -c '^strain ' "$tmp/log")
if [ "$rows" -eq 5 ] && [ "$progress" -eq 5 ]; then echo "ok ramp_row_and_progress_line_per_equilibrium"; else echo "not ok ramp_row_and_progress_line_per_equilibrium: $rows rows, $progress progress lines"; fi
if grep -qi 'nan\|inf' "$curve"; then echo "not ok ramp_curve_finite: NaN or Inf in curve.csv"; else echo "ok ramp_curve_finite"; fi
# Stress rises with strain and the last row is at -strain_max.
if awk -F, 'NR > 2 && $2 <= prev {bad = 1} NR > 1 {prev = $2; last = $1} END {exit (bad || last != 0.02)}' "$curve"; then echo "ok ramp_stress_rises_to_strain_max"; else echo "not ok ramp_stress_rises_to_strain_max: $(cut -d, -f1,2 "$curve" | tr '\n' ' ')"; fi
for f in angles_0.0100.csv fibril_energy_0.0100.csv link_energy_0.0100.csv snapshot_0.0200.vtk; do
  if [ -s "$tmp/out/$f" ]; then echo "ok ramp_writes_$f"; else echo "not ok ramp_writes_$f: missing; $(ls "$tmp/out" | tr '\n' ' ')"; fi
done
nodes=$(awk '/^nodes/ {print $2}' "$tmp/net.txt")
if grep -q "^POINTS $nodes " "$tmp/out/snapshot_0.0200.vtk"; then echo "ok ramp_snapshot_has_every_node"; else echo "not ok ramp_snapshot_has_every_node: $(grep POINTS "$tmp/out/snapshot_0.0200.vtk")"; fi
# -net_out: the deformed network at the end and at each snapshot strain; a
# ramp started from the end's file holds the grips where the first ended, so
# its first row carries the first ramp's last stress.
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/deformed" -strain_max 0.02 -snapshot_strains 0.01 -net_out "$tmp/deformed.txt" > /dev/null 2>&1 &&
  [ -s "$tmp/deformed/snapshot_0.0100.net" ] && "$bin" ramp -net "$tmp/deformed.txt" -out "$tmp/again" -strain_max 0.005 > /dev/null 2>&1; then
  last=$(tail -1 "$tmp/deformed/curve.csv" | cut -d, -f2) first=$(sed -n 2p "$tmp/again/curve.csv" | cut -d, -f2)
  if awk -v a="$last" -v b="$first" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-5 * a) }'; then echo "ok ramp_net_out_continues_at_the_last_stress"; else echo "not ok ramp_net_out_continues_at_the_last_stress: ended at $last MPa, restarted at $first"; fi
else echo "not ok ramp_net_out_continues_at_the_last_stress: the runs or the snapshot network file failed"; fi
# An unreachable -ramp_rtol: Newton stalls at round-off. Within
# -ramp_stall_rtol that is an equilibrium, counted in a note; with 0 the ramp
# stops with a message.
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/stall" -strain_max 0.01 -ramp_rtol 1e-30 -ramp_atol 0 > "$tmp/log" 2>&1 &&
  grep -q "^note: 2 equilibria were accepted where Newton stalled" "$tmp/log"; then echo "ok ramp_accepts_stall_within_stall_rtol"
else echo "not ok ramp_accepts_stall_within_stall_rtol: $(tail -3 "$tmp/log" | tr '\n' '|')"; fi
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/stall0" -strain_max 0.01 -ramp_rtol 1e-30 -ramp_atol 0 -ramp_stall_rtol 0 > "$tmp/log" 2>&1; then echo "not ok ramp_stops_on_stall_without_stall_rtol: completed"
elif grep -q "ramp stopped: no equilibrium found" "$tmp/log"; then echo "ok ramp_stops_on_stall_without_stall_rtol"
else echo "not ok ramp_stops_on_stall_without_stall_rtol: $(tail -2 "$tmp/log" | tr '\n' '|')"; fi
# The stop names where the solve is stuck: nodes and their fibrils.
if grep -qE "the residual sits at nodes [0-9]+( [0-9]+)* \(fibrils [0-9]+( [0-9]+)*\)" "$tmp/log"; then echo "ok ramp_stop_names_the_stuck_region"
else echo "not ok ramp_stop_names_the_stuck_region: $(tail -1 "$tmp/log")"; fi
# A curve's states are minima: the lowest_curvature column is filled and not negative.
if awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; if (!("lowest_curvature" in c)) bad = 1; next }
  NR > 2 && !($c["lowest_curvature"] + 0 > -1e-8 && $c["lowest_curvature"] != "") { bad = 1 } END { exit bad }' "$tmp/out/curve.csv"; then echo "ok ramp_lowest_curvature_column"
else echo "not ok ramp_lowest_curvature_column: $(head -3 "$tmp/out/curve.csv" | tr '\n' '|')"; fi
for case in "-strain_step -1|-strain_step" "-strain_path 0.1,2|-strain_path" "-terms stretch,bend,link,repulsion,link|-terms: 5 values given" "-ramp_rtol 0|-ramp_rtol" "-ramp_stall_rtol 1|-ramp_stall_rtol" "-cholmod_max_memory 0|-cholmod_max_memory" "-snap_distance 0|-snap_distance" "-ramp_budgets 0|-ramp_budgets" "-snes_linesearch_shift -1|-snes_linesearch_shift"; do
  opt=${case%%|*} want=${case#*|}
  # shellcheck disable=SC2086
  if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/bad" $opt > /dev/null 2> "$tmp/err"; then echo "not ok ramp_bad_option $opt: accepted"
  elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q -- "$want" "$tmp/err"; then echo "ok ramp_bad_option $opt"
  else echo "not ok ramp_bad_option $opt: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi
done
# The step control decides the path to each equilibrium, not the
# equilibrium: without the start's relaxation, or without the
# Levenberg-Marquardt shift (on by default without breaking), the curve is
# the same to 1e-7 of the stress (the states are solved to |g|/g0 1e-8).
for variant in "-snes_linesearch_relax_start false" "-snes_linesearch_shift 0"; do
  # shellcheck disable=SC2086
  if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/variant" -strain_max 0.02 -strain_step 0.005 $variant > /dev/null 2>&1 &&
    paste -d, <(cut -d, -f1,2 "$curve") <(cut -d, -f1,2 "$tmp/variant/curve.csv") | awk -F, 'NR > 1 { n++; d = $2 - $4; if (d < 0) d = -d; if ($1 != $3 || d > 1e-7 * ($2 < 0 ? -$2 : $2) + 1e-12) bad = 1 } END { exit bad || n != 5 }'; then echo "ok ramp_step_control_leaves_the_curve $variant"
  else echo "not ok ramp_step_control_leaves_the_curve $variant: $(paste -d' ' <(cut -d, -f2 "$curve") <(cut -d, -f2 "$tmp/variant/curve.csv") | tr '\n' '|')"; fi
done
# A factor larger than the memory it may take is said at the first
# factorisation, with the preconditioner that fits.
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/big" -strain_max 0.01 -cholmod_max_memory 1e-9 > /dev/null 2> "$tmp/err"; then echo "not ok ramp_factor_too_large_names_the_way_out: accepted"
elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "more than -cholmod_max_memory 1e-09 GB.*-options_file petsc-options/solver-iterative.opts" "$tmp/err"; then echo "ok ramp_factor_too_large_names_the_way_out"
else echo "not ok ramp_factor_too_large_names_the_way_out: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi
# A stability check that does not converge (here cut to 2 LOBPCG
# iterations) reports LOBPCG's Ritz value, an upper bound of the converged
# lowest curvature, and says so once.
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/unconverged" -strain_max 0.02 -strain_step 0.005 -stability_eps_max_it 2 > /dev/null 2> "$tmp/err" &&
  [ "$(grep -c "warning: the stability check did not converge in 2 LOBPCG iterations" "$tmp/err")" -eq 1 ] &&
  paste -d, <(cut -d, -f15 "$curve") <(cut -d, -f15 "$tmp/unconverged/curve.csv") | awk -F, 'NR > 2 { n++; if ($2 == "" || $2 < $1 * (1 - 1e-6) || $2 > 1e3 * $1 + 1) bad = 1 } END { exit bad || n != 4 }'; then echo "ok ramp_unconverged_stability_check_is_an_upper_bound"
else echo "not ok ramp_unconverged_stability_check_is_an_upper_bound: $(head -c 200 "$tmp/err" | tr '\n' '|') $(paste -d' ' <(cut -d, -f15 "$curve") <(cut -d, -f15 "$tmp/unconverged/curve.csv") | tr '\n' '|')"; fi
# The stability check finds the lowest curvature, not a stiffer mode near its
# start: on a loosely packed network of 2328 unknowns LOBPCG's values equal
# LAPACK's dense ones (-stability_dense_max) to 1e-5 at every state (with
# SLEPc's default tolerance they were up to 2 % higher).
loose_network "$bin" "$tmp/loose.txt"
if "$bin" ramp -net "$tmp/loose.txt" -out "$tmp/lobpcg" -fracture false -strain_max 0.02 > /dev/null 2> "$tmp/err" &&
  "$bin" ramp -net "$tmp/loose.txt" -out "$tmp/dense" -fracture false -strain_max 0.02 -stability_dense_max 100000 > /dev/null 2>> "$tmp/err" &&
  lowest_curvatures_agree "$tmp/dense" "$tmp/lobpcg"; then echo "ok ramp_stability_check_finds_the_lowest_curvature"
else echo "not ok ramp_stability_check_finds_the_lowest_curvature: $(head -c 200 "$tmp/err" | tr '\n' '|') dense, LOBPCG: $(lowest_curvatures "$tmp/dense" "$tmp/lobpcg")"; fi
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/dense_bad" -strain_max 0.01 -stability_dense_max -1 > /dev/null 2> "$tmp/err"; then echo "not ok ramp_stability_dense_max_negative_refused: accepted"
elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "^fibrilnet: -stability_dense_max -1: expected" "$tmp/err"; then echo "ok ramp_stability_dense_max_negative_refused"
else echo "not ok ramp_stability_dense_max_negative_refused: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi
# BDDC needs the network over several ranks: refused on one, in one line
# naming what to use instead.
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/bddc" -strain_max 0.01 -options_file petsc-options/solver-bddc.opts > /dev/null 2> "$tmp/err"; then echo "not ok ramp_bddc_on_one_rank_refused: accepted"
elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "^fibrilnet: -pc_type bddc: .*mpirun -n N.*solver-iterative.opts" "$tmp/err"; then echo "ok ramp_bddc_on_one_rank_refused"
else echo "not ok ramp_bddc_on_one_rank_refused: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi
# Lists of any length are read whole (PETSc's readers stop silently at the
# array's size): a path of 33 strains ends at its 33rd, 70 snapshot strains
# give 70 snapshots.
path=$(for i in $(seq 16); do printf "0.001,0,"; done)0.002
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/long" -strain_path "$path" > "$tmp/log" 2>&1 &&
  [ "$(tail -1 "$tmp/long/curve.csv" | cut -d, -f1)" = 0.002 ]; then echo "ok ramp_reads_a_long_strain_path"
else echo "not ok ramp_reads_a_long_strain_path: last row $(tail -1 "$tmp/long/curve.csv" | cut -d, -f1), $(tail -1 "$tmp/log")"; fi
snapshots=$(LC_ALL=C seq -s, 0.0002 0.0002 0.014)
if "$bin" ramp -net "$tmp/net.txt" -out "$tmp/snaps" -strain_max 0.014 -snapshot_strains "$snapshots" > "$tmp/log" 2>&1 &&
  [ "$(ls "$tmp/snaps" | grep -c '^snapshot_.*vtk$')" -eq 70 ]; then echo "ok ramp_writes_every_listed_snapshot"
else echo "not ok ramp_writes_every_listed_snapshot: $(ls "$tmp/snaps" | grep -c '^snapshot_') snapshots, $(tail -1 "$tmp/log")"; fi
