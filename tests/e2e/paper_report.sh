#!/usr/bin/env bash
# bench/paper.sh end to end on tiny networks (SMOKE=1, 4 strength samples,
# no LAMMPS, the 12 000-fibril scene's stand-in in): every scene runs, the
# tables have their rows, REPORT.md has its seven findings, each with a
# verdict and no NaN, the figures are written (with gnuplot, which reports
# no error), REPLOT=1 rebuilds the same report from the runs, and a scene
# whose ramp the sweep's end cut short is resumed to the same rows.
# Output: "ok NAME" / "not ok NAME: why" per check.
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
[ -x "$bin" ] || { echo "paper_report.sh: $bin missing" >&2; exit 2; }
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
export FIBRILNET=$bin SMOKE=1 RATE=0 FRACTURE_SAMPLES=4 RANKS=2 N12000=1

if bench/paper.sh -o "$tmp/p" > "$tmp/log" 2>&1; then echo "ok paper_runs"; else echo "not ok paper_runs: $(tail -n 3 "$tmp/log")"; fi
report=$tmp/p/REPORT.md
rows() { [ -s "$1" ] && echo $(($(wc -l < "$1") - 1)) || echo 0; }
check_rows() { # NAME FILE EXPECTED
  local n
  n=$(rows "$2")
  if [ "$n" = "$3" ]; then echo "ok $1"; else echo "not ok $1: $n rows in $(basename "$2"), expected $3"; fi
}
check_rows paper_scenes_table "$tmp/p/tables/scenes.csv" 8
check_rows paper_orientation_table "$tmp/p/tables/orientation.csv" 12
check_rows paper_energy_table "$tmp/p/tables/energy.csv" 4
check_rows paper_spread_table "$tmp/p/tables/spread.csv" 8
check_rows paper_strength_table "$tmp/p/tables/strength_samples.csv" 4
[ -s "$report" ] || { echo "not ok paper_report: no REPORT.md"; exit 0; }
sections=$(grep -c '^## [1-7]\. ' "$report")
if [ "$sections" = 7 ]; then echo "ok paper_report_sections"; else echo "not ok paper_report_sections: $sections of 7"; fi
verdicts=$(grep -c -E '^\*(Agrees|Does not agree|Partly|Not measured):\*' "$report")
if [ "$verdicts" -ge 5 ]; then echo "ok paper_report_verdicts"; else echo "not ok paper_report_verdicts: $verdicts verdict lines"; fi
if grep -q -i -E '(^|[^a-z])-?nan([^a-z]|$)|inf MPa' "$report"; then echo "not ok paper_report_numbers: $(grep -i -m1 -E 'nan|inf MPa' "$report")"; else echo "ok paper_report_numbers"; fi
if grep -q -E '\| *\|' <(grep -E '^\| (750|1500|12000|n750|n1500|n12000)' "$report"); then echo "not ok paper_report_cells: an empty cell in $(grep -m1 -E '\| *\|' "$report")"; else echo "ok paper_report_cells"; fi
if command -v gnuplot > /dev/null 2>&1; then
  if grep -q "gnuplot failed" "$tmp/log"; then echo "not ok paper_gnuplot: $(grep -m1 "gnuplot failed" "$tmp/log")"; else echo "ok paper_gnuplot"; fi
  missing=""
  for f in fig1_orientation fig2_crosslinking fig3_energy fig4_stiffening fig5_spread fig6_strength; do [ -s "$tmp/p/$f.png" ] || missing="$missing $f"; done
  if [ -z "$missing" ]; then echo "ok paper_figures"; else echo "not ok paper_figures: missing$missing"; fi
else
  echo "ok paper_figures # skip: no gnuplot"
fi
cp "$report" "$tmp/first.md"
if REPLOT=1 bench/paper.sh -o "$tmp/p" > "$tmp/log2" 2>&1 && cmp -s "$report" "$tmp/first.md"; then
  echo "ok paper_replot_same_report"
else
  echo "not ok paper_replot_same_report: $(diff "$tmp/first.md" "$report" | head -n 4 | tr '\n' ' ')"
fi

# The 12 000-fibril stand-in ramped again and stopped by SIGTERM after a few
# increments (its checkpoint written, no wall: as a sweep killed under way
# leaves it); the sweep run again resumes it, and its rows are the same.
scene=$tmp/p/runs/n12000_p0.5
cp "$tmp/p/tables/orientation.csv" "$tmp/orientation.csv"
read -r -a opts <<< "$(grep -v '^#' "$scene/options.txt" | tr '\n' ' ')"
find "$scene" -type f ! -name net.txt ! -name generate.log -delete
"$bin" ramp "${opts[@]}" > "$scene/log" 2>&1 &
ramp=$!
for _ in $(seq 600); do
  [ "$({ wc -l < "$scene/curve.csv"; } 2> /dev/null || echo 0)" -ge 3 ] && break
  sleep 0.05
done
kill -TERM "$ramp" 2> /dev/null
wait "$ramp"
if [ ! -s "$scene/checkpoint.bin" ]; then
  echo "not ok paper_resumes_interrupted_scene: the stand-in left no checkpoint ($(tail -n 1 "$scene/log"))"
elif bench/paper.sh -o "$tmp/p" > "$tmp/log3" 2>&1 && grep -q "n12000_p0.5: resumed from its checkpoint" "$tmp/log3" &&
  cmp -s "$tmp/p/tables/orientation.csv" "$tmp/orientation.csv"; then
  echo "ok paper_resumes_interrupted_scene"
else
  echo "not ok paper_resumes_interrupted_scene: $(grep -m1 n12000 "$tmp/log3") $(diff "$tmp/orientation.csv" "$tmp/p/tables/orientation.csv" | head -n 3 | tr '\n' ' ')"
fi
