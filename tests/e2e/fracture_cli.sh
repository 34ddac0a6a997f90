#!/usr/bin/env bash
# fibrilnet ramp with breaking, end to end: the run ends at failure with its
# strength, the break and avalanche files, the broken snapshot, the extra
# curve columns; bad breaking options are rejected with one line. Then
# fibrilnet ensemble: statistics of a few samples, the same after a kill and
# a resume (on 2 MPI ranks: tests/e2e/reproducible_cli.sh). Output: "ok
# NAME" / "not ok NAME: why".
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d) || exit 2
trap 'kill $pid 2> /dev/null; rm -rf "$tmp"' EXIT
pid=""
scene="-fibrils 40 -nodes_per_fibril 11 -box 1.2,2.4,1.2 -grip_width 0.3"
breaking="-strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform -failure_stress_fraction 0.7"

# shellcheck disable=SC2086
if "$bin" ramp $scene $breaking -out "$tmp/ramp" > "$tmp/log" 2> "$tmp/err"; then echo "ok fracture_ramp_runs"; else echo "not ok fracture_ramp_runs: $(head -c 300 "$tmp/err")"; fi
if grep -q "^failed: strength sigma_c [0-9.]* MPa at strain" "$tmp/log" && grep -q "ramp completed: the sample failed" "$tmp/log"; then echo "ok fracture_reports_failure_and_strength"; else echo "not ok fracture_reports_failure_and_strength: $(tail -2 "$tmp/log")"; fi
if head -1 "$tmp/ramp/curve.csv" | grep -q ',broken_links,broken_segments,'; then echo "ok fracture_curve_has_broken_columns"; else echo "not ok fracture_curve_has_broken_columns: $(head -1 "$tmp/ramp/curve.csv")"; fi
breaks=$(($(wc -l < "$tmp/ramp/breaks.csv") - 1))
summary_breaks=$(awk -F, 'NR == 2 {print $5 + $6}' "$tmp/ramp/fracture.csv")
if [ "$breaks" -gt 0 ] && [ "$breaks" -eq "$summary_breaks" ]; then echo "ok fracture_breaks_file_lists_every_break"; else echo "not ok fracture_breaks_file_lists_every_break: $breaks rows, summary says $summary_breaks"; fi
# Each break's x,y,z is its element's midpoint in the network as built (the
# same network, generated to a file): a link's centre nodes, a segment's ends.
# shellcheck disable=SC2086
"$bin" generate $scene -net_out "$tmp/net.txt" > /dev/null 2>&1
misplaced=$(awk -F, '
  FILENAME ~ /net.txt/ { split($0, w, " ") }
  FILENAME ~ /net.txt/ && w[1] == "nodes" { section = "nodes"; k = 0; next }
  FILENAME ~ /net.txt/ && w[1] == "segments" { section = "segments"; k = 0; next }
  FILENAME ~ /net.txt/ && w[1] == "links" { section = "links"; k = 0; next }
  FILENAME ~ /net.txt/ && /^[^#]/ && section == "nodes" { x[k] = w[1]; y[k] = w[2]; z[k] = w[3]; k++; next }
  FILENAME ~ /net.txt/ && /^[^#]/ && section == "segments" { sa[k] = w[1]; sb[k] = w[2]; k++; next }
  FILENAME ~ /net.txt/ && /^[^#]/ && section == "links" { la[k] = w[1]; lb[k] = w[2]; k++; next }
  FILENAME ~ /net.txt/ { next }
  FNR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; if (!("x" in c)) { print "no x,y,z columns"; exit } next }
  {
    e = $c["element"]; a = $c["kind"] == "link" ? la[e] : sa[e]; b = $c["kind"] == "link" ? lb[e] : sb[e]
    d = ($c["x"] - (x[a] + x[b]) / 2) ^ 2 + ($c["y"] - (y[a] + y[b]) / 2) ^ 2 + ($c["z"] - (z[a] + z[b]) / 2) ^ 2
    if (d > 1e-10) bad++
  }
  END { print bad + 0 }' "$tmp/net.txt" "$tmp/ramp/breaks.csv")
if [ "$misplaced" = 0 ]; then echo "ok fracture_breaks_located_at_their_elements"; else echo "not ok fracture_breaks_located_at_their_elements: $misplaced"; fi
# A gauge section (-break_grip_margin): no break within the margin of either
# grip's inner edge (the highest fixed and the lowest moving node of the
# network file), where the run without one breaks elements.
# shellcheck disable=SC2086
"$bin" ramp $scene $breaking -break_grip_margin 0.4 -out "$tmp/gauge" > "$tmp/gauge.log" 2>&1
# near_grips RUN: breaks of RUN within 0.4 um of a grip edge (-1: none listed).
near_grips() {
  awk -F, '
    FILENAME ~ /net.txt/ { split($0, w, " ") }
    FILENAME ~ /net.txt/ && w[1] == "nodes" { nodes = 1; next }
    FILENAME ~ /net.txt/ && w[1] == "segments" { nodes = 0; next }
    FILENAME ~ /net.txt/ && nodes && /^[^#]/ { if (w[5] == 1 && (top == "" || w[2] > top)) top = w[2]; if (w[5] == 2 && (bottom == "" || w[2] < bottom)) bottom = w[2] }
    FILENAME ~ /net.txt/ { next }
    FNR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { listed++; if ($c["y"] < top + 0.4 || $c["y"] > bottom - 0.4) near++ }
    END { print listed ? near + 0 : -1 }' "$tmp/net.txt" "$tmp/$1/breaks.csv"
}
near_default=$(near_grips ramp) near_gauge=$(near_grips gauge)
if [ "$near_default" -gt 0 ] && [ "$near_gauge" -eq 0 ] && grep -q "the sample failed" "$tmp/gauge.log"; then echo "ok fracture_gauge_section_keeps_breaks_off_the_grips"; else echo "not ok fracture_gauge_section_keeps_breaks_off_the_grips: $near_default breaks near the grips without a margin, $near_gauge with one; $(tail -1 "$tmp/gauge.log")"; fi
if awk -F, 'NR > 1 {n += $3} END {exit !(n > 0)}' "$tmp/ramp/avalanches.csv" && [ "$(awk -F, 'NR > 1 {n += $3} END {print n}' "$tmp/ramp/avalanches.csv")" -eq "$breaks" ]; then echo "ok fracture_avalanches_add_up"; else echo "not ok fracture_avalanches_add_up"; fi
lines=$(awk '/^LINES/ {print $2}' "$tmp/ramp/broken.vtk")
if [ -n "$lines" ] && ! grep -qi nan "$tmp/ramp/broken.vtk" && ! grep -qi 'nan\|inf' "$tmp/ramp/curve.csv"; then echo "ok fracture_broken_snapshot_and_no_nan"; else echo "not ok fracture_broken_snapshot_and_no_nan: LINES $lines"; fi
for case in "-break_link_strain -0.1|-break_link_strain" "-break_link_strain 0.1 -break_disorder gauss|-break_disorder" "-break_link_strain 0.1 -break_weibull_shape 0|-break_weibull_shape" "-break_fibril_strain 0.1 -failure_stress_fraction 1|-failure_stress_fraction" "-break_link_strain 0.1 -break_grip_margin -1|-break_grip_margin"; do
  opt=${case%%|*} want=${case#*|}
  # shellcheck disable=SC2086
  if "$bin" ramp $scene -out "$tmp/bad" $opt > /dev/null 2> "$tmp/err"; then echo "not ok fracture_bad_option $opt: accepted"
  elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q -- "$want" "$tmp/err"; then echo "ok fracture_bad_option $opt"
  else echo "not ok fracture_bad_option $opt: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi
done

# Loose re-solves inside avalanches (-break_resolve_rtol, default 1e-2)
# against every state solved to -ramp_rtol: the same strength and work to
# failure (within 1e-4), nearly the same broken elements (at most 2 % of
# them differ: an element within the loose solve's error of its threshold
# can break in the avalanche before or after, or not at all), and the last
# state of each avalanche, and the one the sample fails at (here near the
# failure stress), is still an equilibrium to -ramp_rtol (1e-6 with
# breaking).
# shellcheck disable=SC2086
if "$bin" ramp $scene $breaking -break_resolve_rtol 0 -out "$tmp/tight" > "$tmp/tight.log" 2>&1 && "$bin" ramp $scene $breaking -out "$tmp/loose" > "$tmp/loose.log" 2>&1; then
  read -r sigma_tight work_tight < <(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i } NR == 2 { print $c["peak_stress_MPa"], $c["work_to_failure_MJ_per_m3"] }' "$tmp/tight/fracture.csv")
  read -r sigma_loose work_loose < <(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i } NR == 2 { print $c["peak_stress_MPa"], $c["work_to_failure_MJ_per_m3"] }' "$tmp/loose/fracture.csv")
  last_states=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } NR > 2 && $1 != strain && g > 1e-6 { bad++ } { strain = $1; g = $c["relative_gradient"] } END { if (g > 1e-6) bad++; print bad + 0 }' "$tmp/loose/curve.csv")
  # Broken elements (kind, element) in one run and not the other, against all of the tight run's.
  differ=$(comm -3 <(cut -d, -f2,3 "$tmp/tight/breaks.csv" | sed 1d | sort) <(cut -d, -f2,3 "$tmp/loose/breaks.csv" | sed 1d | sort) | wc -l)
  breaks=$(($(wc -l < "$tmp/tight/breaks.csv") - 1))
  if awk -v a="$sigma_tight" -v b="$sigma_loose" -v w="$work_tight" -v v="$work_loose" -v d="$differ" -v n="$breaks" 'function off(x, y) { return (x > y ? x - y : y - x) / x } BEGIN { exit !(off(a, b) <= 1e-4 && off(w, v) <= 1e-4 && n > 0 && d <= 0.02 * n) }' && [ "$last_states" -eq 0 ]; then echo "ok fracture_loose_resolves_same_breaks_and_strength"
  else echo "not ok fracture_loose_resolves_same_breaks_and_strength: sigma_c $sigma_tight against $sigma_loose, work $work_tight against $work_loose, $differ of $breaks broken elements differ, $last_states avalanche ends above -ramp_rtol"; fi
else echo "not ok fracture_loose_resolves_same_breaks_and_strength: a run failed: $(tail -c 200 "$tmp/loose.log")"; fi

# An avalanche whose re-solve finds no equilibrium: the cut repulsion's force
# jump, with thresholds low enough that links break before the grips pass it
# (each re-solve to -ramp_rtol: with the loose ones this scene stops in an
# increment instead). The run stops, and every file describes the
# equilibrium before the batch that could not be re-solved: the breaks
# listed, the broken counts of the last curve row and of fracture.csv, the
# avalanches' sum and the snapshot's intact lines all agree.
# shellcheck disable=SC2086
"$bin" ramp $scene -strain_max 0.05 -strain_step 0.005 -break_link_strain 0.003 -repulsion cut -break_resolve_rtol 0 -out "$tmp/stop" > "$tmp/log" 2> "$tmp/err"
status=$?
if [ "$status" -ne 0 ] && grep -q "after breaking .* more element(s) over threshold.*the output describes the equilibrium before them" "$tmp/err"; then
  listed=$(($(wc -l < "$tmp/stop/breaks.csv") - 1))
  in_curve=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { n = $c["broken_links"] + $c["broken_segments"] } END { print n }' "$tmp/stop/curve.csv")
  in_summary=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { print $c["broken_links"] + $c["broken_segments"] }' "$tmp/stop/fracture.csv")
  in_avalanches=$(awk -F, 'NR > 1 { n += $3 } END { print n + 0 }' "$tmp/stop/avalanches.csv")
  links=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { print $c["broken_links"] }' "$tmp/stop/fracture.csv")
  segments=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { print $c["broken_segments"] }' "$tmp/stop/fracture.csv")
  lines_ok=$(sed -n 2p "$tmp/stop/broken.vtk" | awk -v l="$links" -v s="$segments" '{ for (i = 1; i <= NF; i++) if ($(i + 1) == "lines" && $(i + 2) ~ /^broken/) n = $i; print (n == s + 4 * l) }')
  if [ "$listed" -gt 0 ] && [ "$listed" -eq "$in_curve" ] && [ "$listed" -eq "$in_summary" ] && [ "$listed" -eq "$in_avalanches" ] && [ "$lines_ok" = 1 ]; then echo "ok fracture_stopped_avalanche_files_agree"
  else echo "not ok fracture_stopped_avalanche_files_agree: breaks.csv $listed, curve.csv $in_curve, fracture.csv $in_summary, avalanches.csv $in_avalanches, broken.vtk lines agree: $lines_ok"; fi
else echo "not ok fracture_stopped_avalanche_files_agree: the scene no longer stops in an avalanche (status $status: $(tail -c 200 "$tmp/err")); choose another that does"; fi

# Ensembles: straight through, killed and resumed.
ensemble="ensemble -samples 2 $scene $breaking -stats_strain_bin 0.005 -stats_bootstrap 99 -stats_plots false"
# shellcheck disable=SC2086
if "$bin" $ensemble -out "$tmp/e1" > "$tmp/e1.log" 2> "$tmp/err"; then echo "ok ensemble_runs"; else echo "not ok ensemble_runs: $(head -c 300 "$tmp/err")"; fi
for f in sample_0000/curve.csv sample_0000/result.csv sample_0001/result.csv stats/summary.csv stats/samples.csv; do
  if [ -s "$tmp/e1/$f" ]; then echo "ok ensemble_writes_$f"; else echo "not ok ensemble_writes_$f: missing"; fi
done
# shellcheck disable=SC2086
"$bin" $ensemble -out "$tmp/e2" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 600); do [ -s "$tmp/e2/sample_0000/result.csv" ] && break; sleep 0.1; done
kill -9 "$pid" 2> /dev/null
wait "$pid" 2> /dev/null
pid=""
# shellcheck disable=SC2086
"$bin" $ensemble -out "$tmp/e2" > "$tmp/e2.log" 2>&1
if grep -q "done before: skipped" "$tmp/e2.log" && cmp -s "$tmp/e1/stats/summary.csv" "$tmp/e2/stats/summary.csv" && cmp -s "$tmp/e1/stats/samples.csv" "$tmp/e2/stats/samples.csv"; then echo "ok ensemble_resumed_gives_same_statistics"
else echo "not ok ensemble_resumed_gives_same_statistics: $(grep -c skipped "$tmp/e2.log") skipped; $(diff "$tmp/e1/stats/summary.csv" "$tmp/e2/stats/summary.csv" | head -4 | tr '\n' '|')"; fi
# A failing sample (its network cannot be placed with so few attempts: seed 2
# fails, seed 3 does not) is recorded with its reason, the ensemble goes on
# and ends on both ranks (none waits at a collective call).
failing="ensemble -samples 2 -seed 2 -fibrils 70 -nodes_per_fibril 11 -box 1.6,3,1.6 -grip_width 0.3 -place_attempts 700 $breaking -stats_strain_bin 0.005 -stats_bootstrap 99 -stats_plots false"
if command -v mpirun > /dev/null; then
  # shellcheck disable=SC2086
  if timeout 300 env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 --oversubscribe "$bin" $failing -out "$tmp/e4" > "$tmp/e4.log" 2>&1 &&
    grep -q '^0,2,.*,0,0,.*"error: Could not place fibril' "$tmp/e4/sample_0000/result.csv" && grep -q '^1,3,.*,1,1,' "$tmp/e4/sample_0001/result.csv" &&
    grep -q "^sample_0000,0,.*,excluded," "$tmp/e4/stats/samples.csv" && grep -q "2 samples (1 used in the statistics)" "$tmp/e4.log"; then echo "ok ensemble_records_a_failing_sample_and_goes_on"
  else echo "not ok ensemble_records_a_failing_sample_and_goes_on: $(tail -3 "$tmp/e4.log" | tr '\n' '|')"; fi
else echo "ok ensemble_records_a_failing_sample_and_goes_on # skip: mpirun not installed"; fi
# shellcheck disable=SC2086
if "$bin" ensemble $scene -out "$tmp/bad" > /dev/null 2> "$tmp/err"; then echo "not ok ensemble_needs_samples: accepted"
elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q -- "-samples" "$tmp/err"; then echo "ok ensemble_needs_samples"; else echo "not ok ensemble_needs_samples: $(head -c 300 "$tmp/err")"; fi
