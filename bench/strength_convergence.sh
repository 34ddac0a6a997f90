#!/usr/bin/env bash
# Convergence of the strength sigma_c: the peak stress of a ramp to
# failure against the strain increment, with the first-break location off
# (-break_locate false: breaks are found at the end of whatever increment
# overshot them) and on (-break_locate_rtol r: an overshooting increment is
# shortened until it lands on the first break within strain/threshold in
# [1, 1 + r]), against run time, in one invocation. Each run's sigma_c, strain
# at the peak, run time and what broke are compared with a reference run:
# increment REF_STEP 0.001 with location rtol REF_LOCATE 1e-4.
#
# Every run uses -strain_step s -strain_step_max s (no growth above the
# nominal increment). Time = curve.csv's last `seconds` (the ramp; network
# read and set-up excluded; the process's wall time is printed beside it).
# sigma_c and the strain at the peak come from fracture.csv; the breaks at the
# peak from curve.csv's row of largest stress, those at the end from
# fracture.csv. A run that stops on a solver failure after its peak (exit 1,
# fracture.csv failed = 0) still has a peak: it is kept and marked.
#
# Default scene: 30 fibrils (51 nodes, as the paper's) in 7.5 x 4 x 0.5625 um,
# seed 1 (the paper's density in a thin slab, 1530 nodes, 3110 links: the
# 200-fibril 7.5 x 4 x 3.75 um network breaks hundreds of links one located
# break at a time before its peak, minutes per run); links break at a Weibull
# (shape 4, scale 0.1) spring strain, segments at Weibull (shape 4, scale
# 0.2); the sample has failed when the stress falls below 0.6 of its peak
# (the run stops soon after the collapse instead of following the tail).
# Generation options given as arguments are added after the defaults, NET=FILE
# uses an existing network, BREAK_OPTS replaces the breaking options. Runs one
# fibrilnet process at a time.
#
# Writes into the output directory (default bench/out/strength_convergence):
#   table.txt                 the table printed on stdout
#   strength_convergence.dat  one block per location setting: step seconds ratio sigma_c error ...
#   strength_convergence.gp   the gnuplot script; strength_convergence.png the plot
#                             (|sigma_c error|, log, against seconds, log; one
#                             series per location setting, points labelled with the increment)
#   runs/NAME/                each run's curve.csv, fracture.csv, breaks, log
#
# Usage: bench/strength_convergence.sh [-o DIR] [generate options]
# Environment: FIBRILNET=/path/to/fibrilnet (default bin/fibrilnet, rebuilt
#   with make; a given path is used as is), NET=FILE, STRAIN_MAX=0.5,
#   STEPS="0.02 0.01 0.005 0.0025", LOCATES="off 1e-2 1e-3" (off or a
#   -break_locate_rtol), REF_STEP=0.001, REF_LOCATE=1e-4, BREAK_OPTS="...",
#   RAMP_OPTS="extra ramp options", REPLOT=1 (no runs: the table and plot
#   again from the runs already in the output directory, same settings).
set -eu
cd "$(dirname "$0")/.."
# shellcheck source=bench/sweep_common.sh
. bench/sweep_common.sh strength_convergence bench/out/strength_convergence "$@"
set -- "${sweep_args[@]}"
smax=${STRAIN_MAX:-0.5}
read -r -a steps <<< "${STEPS:-0.02 0.01 0.005 0.0025}"
read -r -a locates <<< "${LOCATES:-off 1e-2 1e-3}"
ref_step=${REF_STEP:-0.001}
ref_locate=${REF_LOCATE:-1e-4}
break_opts_text=${BREAK_OPTS:--break_link_strain 0.1 -break_fibril_strain 0.2 -break_disorder weibull -break_weibull_shape 4 -seed 1 -failure_stress_fraction 0.6}
read -r -a break_opts <<< "$break_opts_text"
read -r -a ramp_opts <<< "${RAMP_OPTS:-}"
sweep_network -fibrils 30 -box 7.5,4,0.5625 -seed 1
echo "breaking: $break_opts_text"

# run NAME STEP LOCATE: one ramp to failure into $out/runs/NAME
run() {
  local name=$1 step=$2 locate=$3 loc
  if [ "$locate" = off ]; then loc=(-break_locate false); else loc=(-break_locate true -break_locate_rtol "$locate"); fi
  sweep_ramp "$name" -strain_max "$smax" -strain_step "$step" -strain_step_max "$step" "${break_opts[@]}" "${loc[@]}" ${ramp_opts[@]+"${ramp_opts[@]}"}
  if [ ! -f "$out/runs/$name/fracture.csv" ] || [ ! -f "$out/runs/$name/curve.csv" ]; then
    echo "  run $name wrote no fracture.csv (exit $ramp_rc): $(sweep_ramp_message "$name")"
  elif [ "$ramp_rc" != 0 ]; then
    echo "  run $name stopped (exit $ramp_rc): $(sweep_ramp_message "$name")"
  fi
  return 0
}

[ "$replot" = 1 ] || echo "reference: increment $ref_step, location rtol $ref_locate, to failure ..."
[ "$replot" = 1 ] || run ref "$ref_step" "$ref_locate"
[ -f "$out/runs/ref/fracture.csv" ] || { echo "strength_convergence: the reference has no fracture.csv" >&2; exit 1; }
names=()
for l in "${locates[@]}"; do
  for s in "${steps[@]}"; do
    if [ "$replot" != 1 ]; then
      echo "increment $s, location $l ..."
      run "s${s}_loc${l}" "$s" "$l"
    fi
    names+=("s${s}_loc${l}|$s|$l")
  done
done
sweep_totals

# one line per run:
# step locate sigma_c peak_strain seconds wall newton links_peak segs_peak links_end segs_end avalanches failed rc
summarise() { # NAME STEP LOCATE
  local d=$out/runs/$1
  if [ ! -f "$d/fracture.csv" ]; then echo "$2 $3 - - - $(cut -d' ' -f1 "$d/wall") - - - - - - - $(cut -d' ' -f2 "$d/wall")"; return; fi
  awk -v step="$2" -v loc="$3" -v frac="$d/fracture.csv" -v wallfile="$d/wall" '
    function cols(line, idx,   n, h, i) { n = split(line, h, ","); for (i = 1; i <= n; i++) idx[h[i]] = i }
    BEGIN {
      FS = ","
      getline hl < frac; cols(hl, F); getline fl < frac; split(fl, f, ",")
      getline wl < wallfile; split(wl, w, " ")
      best = -1e300
    }
    NR == 1 { cols($0, C); next }
    {
      newton += $C["newton_its"]; t = $C["seconds"]
      if ($C["stress"] > best) { best = $C["stress"]; lp = $C["broken_links"]; sp = $C["broken_segments"] }
    }
    END {
      printf "%s %s %.10g %.6g %.3f %.2f %d %d %d %d %d %d %d %d\n", step, loc, f[F["peak_stress_MPa"]], f[F["peak_strain"]], t, w[1], newton, \
        lp, sp, f[F["broken_links"]], f[F["broken_segments"]], f[F["avalanches"]], f[F["failed"]], w[2]
    }' "$d/curve.csv"
}
summarise ref "$ref_step" "$ref_locate" > "$out/ref.line"
for e in "${names[@]}"; do
  IFS='|' read -r name s l <<< "$e"
  summarise "$name" "$s" "$l"
done > "$out/runs.txt"
read -r _ _ ref_sc ref_eps ref_sec ref_wall ref_newton ref_lp ref_sp ref_le ref_se ref_av ref_failed ref_rc < "$out/ref.line"
[ "$ref_sc" != - ] || { echo "strength_convergence: the reference has no sigma_c" >&2; exit 1; }

# the table
{
  echo "Strength sigma_c against the increment, with and without break location, to failure (strain_max $smax)"
  echo "network: $net_text; binary: $bin"
  echo "breaking: $break_opts_text"
  ref_note=""
  [ "$ref_failed" = 1 ] || ref_note=" (NOT failed: stopped, exit $ref_rc)"
  echo "reference: increment $ref_step, location rtol $ref_locate: sigma_c $ref_sc MPa at strain $ref_eps, $ref_sec s in the ramp ($ref_wall s wall),"
  echo "  $ref_newton Newton its, broken at the peak $ref_lp links / $ref_sp segments, at failure $ref_le / $ref_se, $ref_av avalanches$ref_note"
  echo "error = (sigma_c - sigma_c,ref) / sigma_c,ref; seconds = curve.csv's last (the ramp), wall = the whole process;"
  echo "broken = links/segments at the peak | at the end (failure); outcome: failed, or stopped (solver failure after the peak; the peak is kept)"
  echo "load average at the end of the runs: $load_end (2 shared cores: times carry the noise of the other jobs)"
  echo
  printf "%7s %7s %10s %10s %8s %8s %7s %7s %6s %11s %11s %4s %s\n" step locate "sigma_c" error "eps_peak" seconds wall "t/t_ref" newton "broken pk" "broken end" aval outcome
  while read -r s l sc eps t w newton lp sp le se av failed rc; do
    if [ "$sc" = - ]; then
      printf "%7s %7s %10s %10s %8s %8s %7.2f %7s %6s %11s %11s %4s %s\n" "$s" "$l" - - - - "$w" - - - - - "no fracture.csv (exit $rc)"
      continue
    fi
    if [ "$failed" = 1 ]; then outcome=failed; else outcome="stopped (exit $rc)"; fi
    awk -v s="$s" -v l="$l" -v sc="$sc" -v eps="$eps" -v t="$t" -v w="$w" -v n="$newton" -v lp="$lp" -v sp="$sp" -v le="$le" -v se="$se" \
      -v av="$av" -v o="$outcome" -v rsc="$ref_sc" -v rt="$ref_sec" 'BEGIN {
        printf "%7s %7s %10.5f %+10.2e %8.5f %8.2f %7.2f %7.3f %6d %11s %11s %4d %s\n", s, l, sc, (sc - rsc) / rsc, eps, t, w, t / rt, n, lp "/" sp, le "/" se, av, o }'
  done < "$out/runs.txt"
  echo
  echo "(whole sweep: $t_total s wall, reference included)"
} | tee "$out/table.txt"

# the plot data: one block per location setting; |error| floored at 1e-16 for the log axis
awk -v locs="${locates[*]}" -v rsc="$ref_sc" -v rt="$ref_sec" '
  BEGIN { n = split(locs, L, " ") }
  { line[NR] = $0; lo[NR] = $2 }
  END {
    for (i = 1; i <= n; i++) {
      printf "# location %s: step seconds ratio sigma_c error |error|_plotted\n", L[i]
      for (k = 1; k <= NR; k++) if (lo[k] == L[i]) {
        split(line[k], c, " ")
        if (c[3] == "-") continue
        e = (c[3] - rsc) / rsc; a = e < 0 ? -e : e
        printf "%s %s %.4f %s %.6e %.6e\n", c[1], c[5], c[5] / rt, c[3], e, (a < 1e-16 ? 1e-16 : a)
      }
      printf "\n\n"
    }
  }' "$out/runs.txt" > "$out/strength_convergence.dat"

xmax=$(awk -v r="$ref_sec" '$5 != "-" { if ($5 > m) m = $5 } END { if (r > m) m = r; print 1.3 * m }' "$out/runs.txt")
cat > "$out/strength_convergence.gp" << EOF
# gnuplot script written by bench/strength_convergence.sh; run from $out
set terminal pngcairo size 1050,700 font "Sans,12"
set output "strength_convergence.png"
set title "Strength sigma_c against run time ($net_text)\nreference: increment $ref_step, location rtol $ref_locate: sigma_c = $(printf '%.4f' "$ref_sc") MPa in $ref_sec s; labels: increment" noenhanced
set logscale xy
set format y "10^{%L}"
set xlabel "run time of the ramp to failure (s, log scale)"
set ylabel "|sigma_c - sigma_c,ref| / sigma_c,ref" noenhanced
set grid xtics ytics mxtics mytics lc rgb "#dddddd"
set mxtics 10
set key outside right top Left reverse title "break location"
set arrow from $ref_sec, graph 0 to $ref_sec, graph 1 nohead dt 2 lc rgb "#888888"
set label "reference" at $ref_sec, graph 0.97 right offset -0.5,0 tc rgb "#666666"
set autoscale fix
set xrange [*:$xmax]
set xtics add ("0.2" 0.2, "0.5" 0.5, "2" 2, "5" 5, "20" 20, "50" 50, "200" 200, "500" 500)
set offsets graph 0.08, graph 0.1, graph 0.12, graph 0.12
EOF
{
  printf 'plot '
  for i in "${!locates[@]}"; do
    l=${locates[$i]}
    if [ "$l" = off ]; then title=off; else title="rtol $l"; fi
    [ "$i" = 0 ] || printf ', \\\n     '
    printf '"strength_convergence.dat" index %d using 2:6 with linespoints lw 2 pt %d ps 1.4 lc %d title "%s", \\\n' "$i" $((5 + 2 * i)) $((i + 1)) "$title"
    printf '     "" index %d every 2 using 2:6:1 with labels offset 0.7,0.8 left font ",9" tc lt %d notitle, \\\n' "$i" $((i + 1))
    printf '     "" index %d every 2::1 using 2:6:1 with labels offset 0.7,-0.8 left font ",9" tc lt %d notitle' "$i" $((i + 1))
  done
  printf '\n'
} >> "$out/strength_convergence.gp"
if command -v gnuplot > /dev/null 2>&1; then
  # (a series of one point leaves the every-2::1 label set empty: gnuplot warns, harmlessly)
  (cd "$out" && gnuplot strength_convergence.gp 2>&1 | { grep -v "no valid points" || true; } >&2) && echo "plot: $out/strength_convergence.png"
fi
