#!/usr/bin/env bash
# Error of the stress curve against run time. Sweeps the strain
# increment (-strain_step, with -strain_step_max equal, so every increment has
# that size) and the Newton tolerance (-ramp_rtol) on one network and compares
# each run's stress with a tightly converged reference ramp on the same
# network, in one invocation.
#
# Error of a run = max over the strain grid of |sigma_run - sigma_ref| / |sigma_ref|,
# the grid being the multiples of the coarsest increment up to STRAIN_MAX
# (0.02, 0.04, 0.06 by default), where every run lands since every increment
# divides the coarsest. Time = curve.csv's last `seconds` (the ramp itself:
# network read and set-up excluded; the wall time of the whole process is
# printed beside it), and its ratio to the reference's. The reference is
# REF_STEP 0.00125 (half the finest swept increment, so no swept run shares its
# path) to REF_RTOL 1e-11: 1e-12 is below the round-off floor of |g| on the
# default network (|g| stalls near 1.2e-11 uN with g0 ~ 9 uN, and the line
# search fails at the first increment), so it cannot be the reference.
# curve.csv prints the stress to 10 significant digits, so errors below one
# unit in that digit (relative ~1e-10 to 5e-10) read as 0: the table marks
# them with *, the plot draws them on a dashed line at that resolution.
#
# Default network: 200 fibrils in 7.5 x 4 x 3.75 um (the paper's density),
# seed 1; generation options given as arguments are added after the defaults
# (PETSc takes the last value of a repeated option), NET=FILE uses an
# existing network file instead. Runs one fibrilnet process at a time.
#
# Writes into the output directory (default bench/out/ramp_error):
#   table.txt        the table printed on stdout
#   ramp_error.dat   one block per increment: step rtol seconds ratio error ...
#   ramp_error.gp    the gnuplot script, ramp_error.png the plot (error, log,
#                    against seconds, log; one series per increment, each
#                    point labelled with its rtol)
#   runs/NAME/       each run's curve.csv and log (NAME ref, or s<step>_r<rtol>)
#
# Usage: bench/ramp_error.sh [-o DIR] [generate options]
# Environment: FIBRILNET=/path/to/fibrilnet (default bin/fibrilnet, rebuilt
#   with make; a given path is used as is), NET=FILE, STRAIN_MAX=0.06,
#   STEPS="0.02 0.01 0.005 0.0025", RTOLS="1e-4 1e-6 1e-8 1e-10",
#   REF_STEP=0.00125, REF_RTOL=1e-11, RAMP_OPTS="extra ramp options",
#   REPLOT=1 (no runs: the table and plot again from the runs already in the
#   output directory, same settings).
set -eu
cd "$(dirname "$0")/.."
# shellcheck source=bench/sweep_common.sh
. bench/sweep_common.sh ramp_error bench/out/ramp_error "$@"
set -- "${sweep_args[@]}"
smax=${STRAIN_MAX:-0.06}
read -r -a steps <<< "${STEPS:-0.02 0.01 0.005 0.0025}"
read -r -a rtols <<< "${RTOLS:-1e-4 1e-6 1e-8 1e-10}"
ref_step=${REF_STEP:-0.00125}
ref_rtol=${REF_RTOL:-1e-11}
read -r -a ramp_opts <<< "${RAMP_OPTS:-}"

# the grid: multiples of the coarsest increment; every increment must divide it
grid_step=$(printf '%s\n' "${steps[@]}" | sort -g | tail -n 1)
grid=$(awk -v g="$grid_step" -v m="$smax" -v list="${steps[*]} $ref_step" 'BEGIN {
    n = int(m / g + 0.5)
    if (n < 1 || m / g - n > 1e-9 || n - m / g > 1e-9) { print "bad: STRAIN_MAX " m " is not a multiple of the coarsest increment " g; exit }
    k = split(list, s, " ")
    for (i = 1; i <= k; i++) { r = g / s[i]; if (r - int(r + 0.5) > 1e-9 || int(r + 0.5) - r > 1e-9) { print "bad: increment " s[i] " does not divide " g; exit } }
    for (i = 1; i <= n; i++) printf "%s%.12g", (i > 1 ? " " : ""), i * g
}')
case $grid in bad:*) echo "ramp_error: ${grid#bad: }" >&2; exit 1 ;; esac

sweep_network -fibrils 200 -box 7.5,4,3.75 -seed 1

# run NAME STEP RTOL: one ramp into $out/runs/NAME
run() {
  local name=$1 step=$2 rtol=$3
  sweep_ramp "$name" -strain_max "$smax" -strain_step "$step" -strain_step_max "$step" -ramp_rtol "$rtol" ${ramp_opts[@]+"${ramp_opts[@]}"}
  [ -f "$out/runs/$name/curve.csv" ] || { echo "ramp_error: run $name wrote no curve.csv:" >&2; tail -n 3 "$out/runs/$name/log" >&2; exit 1; }
  [ "$ramp_rc" = 0 ] || echo "  run $name stopped (exit $ramp_rc): $(sweep_ramp_message "$name")"
  return 0
}

[ "$replot" = 1 ] || echo "reference: increment $ref_step, rtol $ref_rtol, to strain $smax ..."
[ "$replot" = 1 ] || run ref "$ref_step" "$ref_rtol"
[ "$(cut -d' ' -f2 "$out/runs/ref/wall")" = 0 ] || { echo "ramp_error: the reference did not complete" >&2; exit 1; }
names=()
for s in "${steps[@]}"; do
  for r in "${rtols[@]}"; do
    if [ "$replot" != 1 ]; then
      echo "increment $s, rtol $r ..."
      run "s${s}_r${r}" "$s" "$r"
    fi
    names+=("s${s}_r${r}|$s|$r")
  done
done
sweep_totals

# One line per run: step rtol seconds wall ratio newton cg factors err at worst_rel_g rc.
# curve.csv columns by name (header), so added columns do not shift them.
summarise() { # NAME STEP RTOL
  awk -v grid="$grid" -v step="$2" -v rtol="$3" -v ref="$out/runs/ref/curve.csv" -v wallfile="$out/runs/$1/wall" '
    function cols(line, idx,   n, h, i) { n = split(line, h, ","); for (i = 1; i <= n; i++) idx[h[i]] = i }
    function near(a, b) { return (a - b < 1e-9 && b - a < 1e-9) }
    BEGIN {
      FS = ","
      getline hl < ref; cols(hl, R)
      while ((getline l < ref) > 0) { split(l, c, ","); nr++; rs[nr] = c[R["strain"]]; rst[nr] = c[R["stress"]]; rt = c[R["seconds"]] }
      getline wl < wallfile; split(wl, w, " ")
      ng = split(grid, g, " ")
    }
    NR == 1 { cols($0, C); next }
    {
      newton += $C["newton_its"]; cg += $C["linear_its"]; f = $C["factorizations"]; t = $C["seconds"]
      if ($C["strain"] > 0 && $C["relative_gradient"] > worst) worst = $C["relative_gradient"]
      for (i = 1; i <= ng; i++) if (near($C["strain"], g[i])) { got[i] = $C["stress"] }
    }
    END {
      err = -1; missing = 0
      for (i = 1; i <= ng; i++) {
        if (!(i in got)) { missing++; continue }
        for (j = 1; j <= nr; j++) if (near(rs[j], g[i])) break
        if (j > nr) { missing++; continue }
        e = (got[i] - rst[j]) / rst[j]; if (e < 0) e = -e
        if (e > err) { err = e; at = g[i] }
      }
      if (err < 0) { err = "-"; at = "-" } else if (err == 0) at = "-"
      printf "%s %s %.3f %.2f %.3f %d %d %d %s %s %.2e %d %d\n", step, rtol, t, w[1], t / rt, newton, cg, f, err, at, worst, w[2], missing
    }' "$out/runs/$1/curve.csv"
}
{
  summarise ref "$ref_step" "$ref_rtol" > "$out/ref.line"
  for e in "${names[@]}"; do
    IFS='|' read -r name s r <<< "$e"
    summarise "$name" "$s" "$r"
  done
} > "$out/runs.txt"

# curve.csv prints the stress with 10 significant digits: one unit in the last
# digit, relative to the reference stress, at the worst grid strain, is the
# smallest error the files can show (two runs agreeing to it read as 0)
resolution=$(awk -F, -v grid="$grid" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "strain") cs = i; else if ($i == "stress") cst = i; next }
  { for (k = 1; k <= ng; k++) { d = $cs - g[k]; if (d < 1e-9 && d > -1e-9) { a = $cst < 0 ? -$cst : $cst; u = 10 ^ (int(log(a) / log(10) + 1000) - 1000 - 9) / a; if (u > r) r = u } } }
  BEGIN { ng = split(grid, g, " ") }
  END { printf "%.2g\n", r }' "$out/runs/ref/curve.csv")

# the table
{
  echo "Stress-curve error against run time: increments x Newton tolerances, ramp to strain $smax"
  echo "network: $net_text; binary: $bin"
  read -r _ _ rsec rwall _ rnewton rcg rfac _ _ rworst _ < "$out/ref.line"
  echo "reference: increment $ref_step, rtol $ref_rtol: $rsec s in the ramp ($rwall s wall), $rnewton Newton, $rcg CG its, $rfac factorizations, worst |g|/g0 $rworst"
  echo "error = max over strains ${grid// /, } of |sigma - sigma_ref| / |sigma_ref|; seconds = curve.csv's last (the ramp), wall = the whole process"
  echo "* = error at or below $resolution, one unit in the 10th (last printed) digit of curve.csv's stress: indistinguishable from 0"
  echo "load average at the end of the runs: $load_end (2 shared cores: times carry the noise of the other jobs)"
  echo
  printf "%8s %7s %9s %8s %8s %7s %6s %8s %10s %7s %12s %s\n" step rtol seconds wall "t/t_ref" newton cg factors "max error" "at" "worst |g|/g0" note
  while read -r s r t w ratio newton cg f err at worst rc missing; do
    note=""
    [ "$rc" = 0 ] || note="stopped (exit $rc)"
    [ "$missing" = 0 ] || note="$note; $missing grid strain(s) missing"
    if [ "$err" = - ]; then errs=-; else errs=$(awk -v e="$err" -v r="$resolution" 'BEGIN { printf "%s%.2e", (e <= r ? "*" : ""), e }'); fi
    printf "%8s %7s %9.2f %8.2f %8.3f %7d %6d %8d %10s %7s %12s %s\n" "$s" "$r" "$t" "$w" "$ratio" "$newton" "$cg" "$f" "$errs" "$at" "$worst" "$note"
  done < "$out/runs.txt"
  echo
  echo "(whole sweep: $t_total s wall, reference included)"
} | tee "$out/table.txt"

# the plot data: one block per increment (gnuplot index), errors below the resolution drawn at it
awk -v steps="${steps[*]}" -v res="$resolution" '
  BEGIN { n = split(steps, s, " ") }
  { line[NR] = $0; st[NR] = $1 }
  END {
    for (i = 1; i <= n; i++) {
      printf "# step %s: step rtol seconds ratio error error_plotted\n", s[i]
      for (k = 1; k <= NR; k++) if (st[k] == s[i]) {
        split(line[k], c, " ")
        if (c[9] == "-") continue
        printf "%s %s %s %s %s %.6e\n", c[1], c[2], c[3], c[5], c[9], (c[9] < res ? res : c[9])
      }
      printf "\n\n"
    }
  }' "$out/runs.txt" > "$out/ramp_error.dat"

ref_sec=$(cut -d' ' -f3 "$out/ref.line")
xmax=$(awk -v r="$ref_sec" '{ if ($3 > m) m = $3 } END { if (r > m) m = r; print 1.3 * m }' "$out/runs.txt")
cat > "$out/ramp_error.gp" << EOF
# gnuplot script written by bench/ramp_error.sh; run from $out
set terminal pngcairo size 1050,700 font "Sans,12"
set output "ramp_error.png"
set title "Stress-curve error against run time ($(printf '%s' "${NET:-200 fibrils, 7.5x4x3.75 um}"), ramp to strain $smax)\nreference: increment $ref_step, rtol $ref_rtol ($ref_sec s); labels: -ramp_rtol" noenhanced
set logscale xy
set format y "10^{%L}"
set xlabel "run time of the ramp (s, log scale)"
set ylabel "max relative stress error over strains ${grid// /, }"
set grid xtics ytics mxtics mytics lc rgb "#dddddd"
set key outside right top Left reverse title "increment (strain)"
set mxtics 10
set arrow from $ref_sec, graph 0 to $ref_sec, graph 1 nohead dt 2 lc rgb "#888888"
set label "reference" at $ref_sec, graph 0.97 right offset -0.5,0 tc rgb "#666666"
set autoscale fix
set xrange [*:$xmax]
set xtics add ("0.2" 0.2, "0.5" 0.5, "2" 2, "5" 5, "20" 20, "50" 50, "200" 200, "500" 500)
set offsets graph 0.08, graph 0.1, graph 0.12, graph 0.12
set arrow from graph 0, first $resolution to graph 1, first $resolution nohead dt 3 lw 1.5 lc rgb "#555555"
EOF
{
  printf 'plot '
  for i in "${!steps[@]}"; do
    [ "$i" = 0 ] || printf ', \\\n     '
    printf '"ramp_error.dat" index %d using 3:6 with linespoints lw 2 pt 7 ps 1.3 lc %d title "%s", \\\n' "$i" $((i + 1)) "${steps[$i]}"
    printf '     "" index %d every 2 using 3:6:2 with labels offset 0.7,0.8 left font ",9" tc lt %d notitle, \\\n' "$i" $((i + 1))
    printf '     "" index %d every 2::1 using 3:6:2 with labels offset 0.7,-0.8 left font ",9" tc lt %d notitle' "$i" $((i + 1))
  done
  printf ', \\\n     NaN with lines dt 3 lw 1.5 lc rgb "#555555" title "floor: 10 digits (%s)"\n' "$resolution"
} >> "$out/ramp_error.gp"
if command -v gnuplot > /dev/null 2>&1; then
  # (a series of one point leaves the every-2::1 label set empty: gnuplot warns, harmlessly)
  (cd "$out" && gnuplot ramp_error.gp 2>&1 | { grep -v "no valid points" || true; } >&2) && echo "plot: $out/ramp_error.png"
fi
