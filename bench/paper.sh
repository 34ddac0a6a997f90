#!/usr/bin/env bash
# The paper's simulation findings (Ovaska et al., "Deformation and fracture of
# echinoderm collagen networks"), reproduced point by point: runs the scenes,
# writes PNG figures and REPORT.md into the output directory (default
# bench/paper), each finding beside the paper's statement with numbers.
#
# Scenes (every ramp quasi-static, -fracture false unless said; the paper's
# 750-fibril (half density) and 1500-fibril networks, nothing smaller; the
# 750-fibril ramps end at EMAX_750 = 0.02, since past 2.5 % that network's
# solve crawls, the 1500-fibril ones at EMAX_1500 = 0.04):
#   orientation, energy   750 and 1500 fibrils, seed 1, observables (angles,
#                         energy per fibril and per link) at 0, EMAX_750 / 2
#                         and EMAX_750, and at 1500 also EMAX_1500
#   orientation at 12 000 with N12000=1 (or FULL=1): the paper's largest
#                         network (paper-12000.opts, with
#                         solver-iterative.opts: its factor does not fit) to
#                         EMAX_12000 = 0.1, angles every 2 %; some 6 hours on
#                         one core, so it runs first, beside the other ramps
#   cross-linking         p = 0.5, 0.75, 1 at 750 fibrils (at 0.25 that
#                         network creeps from 0.7 % strain), p = 0.5, 1 and
#                         k_l = 13.3, 1330 N/m at 1500; E* from analyze's fit
#                         of E(eps)
#   stiffening            1500 fibrils, bilinear links 13.3 -> 1330 N/m against
#                         the linear limits 13.3 and 1330 N/m
#   spread                1500 fibrils (at 750 a sample of low link
#                         probability creeps), seeds 2..SPREAD_SAMPLES+1 (4)
#                         at fixed parameters, and the same seeds with the
#                         link probability varied per sample (log-normal, CV
#                         0.5), to SPREAD_EMAX (0.02): the secant modulus
#                         there, E* when SPREAD_EMAX >= 0.06 (FULL=1);
#                         ensembles, MPI over samples
#   strength              FRACTURE_SAMPLES (8) samples of 400 fibrils of the
#                         1500-fibril density (7.5 x 8 x 3.75 um, no gauge
#                         section) to 0.95 of their peak: sigma_c, its Weibull
#                         fit, sigma_c against E* (ensemble, MPI)
#   rate                  bench/rate.sh: LAMMPS's damped dynamics (in.dynamics)
#                         at the paper's 10 1/s and slower against fibrilnet
#                         on a small network (skipped without lmp)
# The single ramps run RANKS (2) at a time, longest first; the ensembles on
# RANKS MPI ranks; equilibria to -ramp_rtol 1e-6 in the solver's 0.5 %
# increments. The report gives the time the sweep took (about an hour on this
# machine's 2 cores). FULL=1 is the paper's sweep: both sizes to 0.1, p = 0.1
# ... 1 and k_l = 13.3 ... 1330 at both, bilinear links at both, 10 spread
# samples (E*), 30 strength samples (many hours; the 750-fibril ramps may not
# get there).
# A run again with the same settings keeps the scenes and samples done (an
# interrupted sweep goes on); other settings are refused until DIR/runs is
# removed.
# A scene whose ramp the sweep's own end cut short (killed, or the machine
# stopped) goes on from its checkpoint.
#
# Usage: bench/paper.sh [-o DIR]
# Environment: FIBRILNET (binary), RANKS, FULL=1, N12000=1, REPLOT=1 (figures
#   and report again from DIR/runs, nothing run), EMAX_750, EMAX_1500,
#   EMAX_12000, SCENE_TIMEOUT (s, 1800), SCENE_TIMEOUT_12000 (s, 43200),
#   SPREAD_SAMPLES, SPREAD_EMAX, FRACTURE_SAMPLES, RATE=0 (no LAMMPS
#   comparison), SMOKE=1 (tiny networks in place of the paper's: checks the
#   script end to end in a minute; its numbers mean nothing).
# Writes DIR/REPORT.md, DIR/*.png, DIR/tables/*.csv (the numbers behind the
# figures); the runs stay in DIR/runs (not committed).
set -eu
cd "$(dirname "$0")/.."
# shellcheck source=bench/sweep_common.sh
. bench/sweep_common.sh paper bench/paper "$@"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OPENBLAS_NUM_THREADS=1
ranks=${RANKS:-2}
full=${FULL:-0}
runs=$out/runs
tables=$out/tables
mkdir -p "$runs" "$tables"

p750=(-options_file petsc-options/paper-750.opts)
p1500=(-options_file petsc-options/paper-1500.opts)
p12000=(-options_file petsc-options/paper-12000.opts -options_file petsc-options/solver-iterative.opts)
strength=(-options_file petsc-options/paper-1500.opts -fibrils 400 -box 7.5,8,3.75 -break_grip_margin 0 -failure_stress_fraction 0.95)
if [ "${SMOKE:-0}" = 1 ]; then
  small=(-nodes_per_fibril 11 -box 1.2,2.4,1.2 -grip_width 0.3 -link_dist 0.3 -link_k 13.3 -repulsion wca -seed 1)
  p750=(-fibrils 30 "${small[@]}")
  p1500=(-fibrils 45 "${small[@]}")
  p12000=(-fibrils 60 "${small[@]}" -options_file petsc-options/solver-iterative.opts)
  strength=(-fibrils 40 "${small[@]}" -strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform -failure_stress_fraction 0.7)
fi
# the ramps' end at each size: the half-density network's solve crawls past
# 2.5 % strain (doc/ramp.md, Limits)
emax_750=${EMAX_750:-0.02}
emax_1500=${EMAX_1500:-0.04}
emax_12000=${EMAX_12000:-0.1}
n12000=${N12000:-$full}
spread_samples=${SPREAD_SAMPLES:-4}
spread_emax=${SPREAD_EMAX:-0.02}
fracture_samples=${FRACTURE_SAMPLES:-8}
# the strength samples: 400 fibrils of the paper's density (an ensemble in
# minutes), or with FULL=1 the paper's own 1500-fibril default scene to failure
strength_fibrils=400
# the link probabilities and stiffnesses swept at each size (comma lists);
# the bilinear links at 1500 fibrils (at 750 too with FULL=1)
probs_750=0.5,0.75,1 ks_750=13.3
probs_1500=0.5,1 ks_1500=13.3,1330
bilinear=1500
if [ "$full" = 1 ]; then
  emax_750=${EMAX_750:-0.1}
  emax_1500=${EMAX_1500:-0.1}
  spread_samples=${SPREAD_SAMPLES:-10}
  spread_emax=${SPREAD_EMAX:-$emax_1500}
  fracture_samples=${FRACTURE_SAMPLES:-30}
  probs_750=0.1,0.25,0.5,0.75,1 ks_750=13.3,133,1330
  probs_1500=$probs_750 ks_1500=$ks_750
  bilinear=750,1500
  strength_fibrils=1500
fi
# REPLOT=1 takes the settings the runs were made with
if [ "$replot" = 1 ]; then
  [ -s "$runs/settings" ] || { echo "paper: REPLOT=1 needs the runs of an earlier sweep in $runs" >&2; exit 1; }
  read -r emax_750 emax_1500 spread_samples spread_emax fracture_samples ranks probs_750 ks_750 probs_1500 ks_1500 bilinear strength_fibrils n12000 emax_12000 < "$runs/settings"
else
  settings="$emax_750 $emax_1500 $spread_samples $spread_emax $fracture_samples $ranks $probs_750 $ks_750 $probs_1500 $ks_1500 $bilinear $strength_fibrils $n12000 $emax_12000"
  if [ -s "$runs/settings" ] && [ "$(cat "$runs/settings")" != "$settings" ]; then
    echo "paper: the runs in $runs were made with other settings ($(cat "$runs/settings"), now $settings): remove $runs or run with those" >&2
    exit 1
  fi
  echo "$settings" > "$runs/settings"
  # what the report names: the day and the source the sweep ran with
  [ -s "$runs/sweep_date" ] || date -u +%Y-%m-%d > "$runs/sweep_date"
  [ -s "$runs/sweep_commit" ] || git rev-parse --short HEAD > "$runs/sweep_commit" 2> /dev/null || echo "?" > "$runs/sweep_commit"
fi
[ "$strength_fibrils" = 400 ] || [ "${SMOKE:-0}" = 1 ] || strength=("${p1500[@]}")
# The observables at 0, half way and the end at 750 fibrils; at 1500 at 0, at
# the 750-fibril end (so the sizes compare at one strain) and at the end.
observe_750=0,$(awk -v e="$emax_750" 'BEGIN { printf "%g", e / 2 }'),$emax_750
if [ "$emax_750" = "$emax_1500" ]; then observe_1500=$observe_750; else observe_1500=0,$emax_750,$emax_1500; fi
# at 12 000 every 2 % (and the end)
observe_12000=$(awk -v e="$emax_12000" 'BEGIN { s = "0"; for (i = 1; 0.02 * i < e - 1e-9; i++) s = s "," 0.02 * i; print s "," e }')
label() { awk -v e="$1" 'BEGIN { printf "%.4f", e }'; } # the observables' file suffix
# size_of SCENE: its fibril count (750, 1500 or 12000)
size_of() { local n=${1%%_*}; echo "${n#n}"; }
# strains_of SCENE: its observed strains, blank-separated
strains_of() { local v=observe_$(size_of "$1"); echo "${!v//,/ }"; }
# emax_of SCENE: the end of its ramp
emax_of() { local v=emax_$(size_of "$1"); echo "${!v}"; }
# E(eps) in strain bins of 0.5 % (the increment) on short ramps, else 1 %
stats_bin=$(awk -v e="$emax_1500" 'BEGIN { print (e <= 0.05 ? 0.005 : 0.01) }')

# scene_options NAME: the options of a single-ramp scene (its name says them:
# n<fibrils>_p<prob>, n<fibrils>_k<k_l>, n<fibrils>_bilinear).
scene_options() {
  local name=$1 n=${1%%_*} rest=${1#*_} base
  case $n in
    n12000) base=("${p12000[@]}") ;;
    n1500) base=("${p1500[@]}") ;;
    *) base=("${p750[@]}") ;;
  esac
  case $rest in
    p*) echo "${base[*]} -link_prob ${rest#p}" ;;
    k*) echo "${base[*]} -link_k ${rest#k}" ;;
    bilinear) echo "${base[*]} -options_file petsc-options/stiffening-links.opts" ;;
    *) echo "paper: unknown scene $name" >&2; exit 1 ;;
  esac
}

# The single ramps, the 12 000- and 1500-fibril ones (the longest) first, so
# the last to start are short ones.
order=()
[ "$n12000" = 1 ] && order+=(n12000_p0.5)
for n in 1500 750; do
  probs=probs_$n ks=ks_$n
  order+=("n${n}_p0.5")
  for k in ${!ks//,/ }; do [ "$k" = 13.3 ] || order+=("n${n}_k$k"); done
  for p in ${!probs//,/ }; do [ "$p" = 0.5 ] || order+=("n${n}_p$p"); done
  case ",$bilinear," in *",$n,"*) order+=("n${n}_bilinear") ;; esac
done
[ "$(printf '%s\n' "${order[@]}" | sort -u | wc -l)" = "${#order[@]}" ] || { echo "paper: a scene is listed twice" >&2; exit 1; }

# run_scene NAME: generate its network (for the counts) and ramp it; the
# wall seconds and exit status in runs/NAME/wall. A ramp still going after
# SCENE_TIMEOUT seconds (SCENE_TIMEOUT_12000 at 12 000 fibrils) gets SIGTERM
# (it ends the increment under way, writes its checkpoint and stops), a
# minute later SIGKILL: a network that creeps cannot hold the sweep up; the
# report lists it as stopped and leaves it out of the fits. A scene that
# completed before (same settings, see above) is kept, and one whose ramp
# was cut short by the sweep's own end (no wall, a checkpoint) is resumed:
# an interrupted sweep run again goes on where it stopped. A resumed scene's
# wall is its ramp's seconds over all its parts (curve.csv).
scene_timeout=${SCENE_TIMEOUT:-1800}
scene_timeout_12000=${SCENE_TIMEOUT_12000:-43200}
# done_before NAME: true (and NAME noted as kept) when runs/NAME ended well
# in an earlier run of the sweep
done_before() {
  [ "$(cut -d' ' -f2 "$runs/$1/wall" 2> /dev/null)" = 0 ] || return 1
  echo "  $1: done before ($(cut -d' ' -f1 "$runs/$1/wall") s)"
  echo "$1" >> "$runs/kept"
}
# write_wall DIR T0 RC: the seconds since T0 and the exit status, DIR/wall
write_wall() { awk -v a="$2" -v b="$(now)" -v rc="$3" 'BEGIN { printf "%.1f %d\n", b - a, rc }' > "$1/wall"; }
run_scene() {
  local name=$1 dir=$runs/$1 t0 rc=0 limit=$scene_timeout
  local -a opts
  read -r -a opts <<< "$(scene_options "$name")"
  done_before "$name" && return 0
  [ "$(size_of "$name")" = 12000 ] && limit=$scene_timeout_12000
  t0=$(now)
  if [ ! -e "$dir/wall" ] && [ -s "$dir/checkpoint.bin" ] && [ -s "$dir/generate.log" ]; then
    echo "  $name: resumed from its checkpoint at strain $(tail -n 1 "$dir/curve.csv" | cut -d, -f1)"
    timeout --kill-after=60 "$limit" "$bin" ramp -resume "$dir" >> "$dir/log" 2>&1 || rc=$?
    awk -F, -v rc="$rc" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "seconds") c = i; next } { s = $c } END { printf "%.1f %d\n", s, rc }' "$dir/curve.csv" > "$dir/wall"
  else
    rm -rf "$dir"
    mkdir -p "$dir"
    { "$bin" generate "${opts[@]}" -net_out "$dir/net.txt" > "$dir/generate.log" 2>&1 &&
      timeout --kill-after=60 "$limit" "$bin" ramp "${opts[@]}" -fracture false -strain_max "$(emax_of "$name")" -ramp_rtol 1e-6 -observe_strains "$(strains_of "$name" | tr ' ' ,)" \
        -net "$dir/net.txt" -out "$dir" > "$dir/log" 2>&1; } || rc=$?
    write_wall "$dir" "$t0" "$rc"
  fi
  echo "  $name: $(cut -d' ' -f1 "$dir/wall") s$([ "$rc" = 0 ] || echo ", exit $rc: $(grep -m1 '^fibrilnet:' "$dir/log" || tail -n1 "$dir/log")")"
}

# run_ensemble NAME SAMPLES OPTIONS...: an ensemble on $ranks ranks into
# runs/NAME, its wall time in runs/NAME/wall (an interrupted one run again
# skips the samples it finished, as ensemble does).
run_ensemble() {
  local name=$1 samples=$2 dir=$runs/$1 t0 rc=0
  shift 2
  done_before "$name" && return 0
  mkdir -p "$dir"
  t0=$(now)
  mpirun -n "$ranks" --oversubscribe "$bin" ensemble -samples "$samples" "$@" -stats_plots false -out "$dir" > "$dir/log" 2>&1 || rc=$?
  write_wall "$dir" "$t0" "$rc"
  echo "  $name ($samples samples on $ranks ranks): $(cut -d' ' -f1 "$dir/wall") s$([ "$rc" = 0 ] || echo ", exit $rc: $(tail -n1 "$dir/log")")"
}

# The link counts of an ensemble's samples, generated again (seconds each)
# with each sample's seed and link probability (from its result.csv).
count_links() {
  local name=$1 i seed prob
  shift
  while IFS=, read -r i seed prob _; do
    "$bin" generate "$@" -seed "$seed" -link_prob "$prob" -net_out "$runs/$name/net.txt" 2> /dev/null |
      awk -v i="$i" '/ links /{ for (f = 1; f <= NF; f++) if ($f == "links") { print i "," $(f + 1); exit } }'
  done < "$runs/$name/results.csv" > "$runs/$name/links.csv"
  rm -f "$runs/$name/net.txt"
}

if [ "$replot" != 1 ]; then
  rm -f "$runs/kept"
  echo "paper: ${#order[@]} ramps (to $emax_750 at 750 fibrils, $emax_1500 at 1500; $ranks at a time), then ensembles on $ranks ranks"
  t_phase=$(now)
  for s in "${order[@]}"; do
    while [ "$(jobs -rp | wc -l)" -ge "$ranks" ]; do wait -n || true; done
    run_scene "$s" &
  done
  wait
  awk -v a="$t_phase" -v b="$(now)" 'BEGIN { printf "%.0f\n", b - a }' > "$runs/ramps_seconds"

  spread_common=("${p1500[@]}" -fracture false -strain_max "$spread_emax" -ramp_rtol 1e-6 -seed 2)
  run_ensemble spread_fixed "$spread_samples" "${spread_common[@]}"
  run_ensemble spread_varied_p "$spread_samples" "${spread_common[@]}" -vary_link_prob 0.5
  for e in spread_fixed spread_varied_p; do
    for r in "$runs/$e"/sample_*/result.csv; do tail -n 1 "$r"; done > "$runs/$e/results.csv"
    count_links "$e" "${p1500[@]}"
  done
  run_ensemble strength "$fracture_samples" "${strength[@]}"
  if [ -s "$runs/rate.csv" ]; then
    echo "  rate: done before"
  elif [ "${RATE:-1}" = 1 ] && command -v lmp > /dev/null 2>&1 && [ -x bench/rate.sh ]; then
    t0=$(now)
    if [ "${SMOKE:-0}" = 1 ]; then
      OUT_CSV=$runs/rate.csv bench/rate.sh "${small[@]}" -fibrils 30 > "$runs/rate.log" 2>&1 || echo "  rate: failed (runs/rate.log)"
    else
      OUT_CSV=$runs/rate.csv bench/rate.sh > "$runs/rate.log" 2>&1 || echo "  rate: failed (runs/rate.log)"
    fi
    echo "  rate: $(awk -v a="$t0" -v b="$(now)" 'BEGIN { printf "%.0f", b - a }') s"
  fi
fi
sweep_totals

# ---- tables: the numbers behind the figures and the report ----
have() { [ -s "$runs/$1/wall" ] && [ -s "$runs/$1/curve.csv" ]; } # ended (a failed one with its curve so far)
done_scenes=()
for s in "${order[@]}"; do have "$s" && done_scenes+=("$s"); done
[ "${#done_scenes[@]}" -gt 0 ] || { echo "paper: no scene has a curve in $runs" >&2; exit 1; }
dirs=$(printf "$runs/%s," "${done_scenes[@]}")
# analyze_into NAME CURVES: analyze's tables of the curves in runs/NAME
analyze_into() {
  "$bin" analyze -curves "$2" -stats_strain_bin "$stats_bin" -stats_plots false -stats_bootstrap 0 -out "$runs/$1" > "$runs/$1.log" 2>&1 ||
    { cat "$runs/$1.log" >&2; exit 1; }
}
analyze_into analysis "${dirs%,}"
for e in spread_fixed spread_varied_p; do
  [ -s "$runs/$e/results.csv" ] || continue
  d=$(printf "%s," "$runs/$e"/sample_*)
  analyze_into "$e/analysis" "${d%,}"
done

# orientation.csv: the segment angles' mean and the fraction below 30 degrees,
# of each size's p = 0.5 scene
orient_scenes=(n750_p0.5 n1500_p0.5)
[ "$n12000" = 1 ] && orient_scenes+=(n12000_p0.5)
echo "scene,strain,mean_angle_deg,fraction_below_30deg" > "$tables/orientation.csv"
for s in "${orient_scenes[@]}"; do
  for e in $(strains_of "$s"); do
    f=$runs/$s/angles_$(label "$e").csv
    [ -s "$f" ] || continue
    awk -F, -v s="$s" -v e="$e" '!/^#/ && $1 != "theta_low_deg" { m += 0.5 * ($1 + $2) * $4; if ($2 <= 30) low += $4 }
      END { printf "%s,%s,%.2f,%.4f\n", s, e, m, low }' "$f" >> "$tables/orientation.csv"
  done
done

# energy.csv: per fibril and per link, the mean (the comment line), the decay
# scale of an exponential fitted to the histogram (least squares of ln density
# over bins with at least 5 entries), both over eps^2, and the fraction in fibrils
energy_row() { # FILE: mean, decay scale
  awk -F, '/^#/ { n = split($0, w, " "); for (i = 1; i <= n; i++) if (w[i] ~ /^mean_pJ=/) { sub("mean_pJ=", "", w[i]); mean = w[i] } next }
    $1 ~ /^energy/ { next }
    $3 >= 5 && $4 > 0 { x = 0.5 * ($1 + $2); y = log($4); k++; sx += x; sy += y; sxx += x * x; sxy += x * y }
    END { slope = (k >= 2) ? (k * sxy - sx * sy) / (k * sxx - sx * sx) : 0; printf "%.6g,%s", mean, (slope < 0 ? sprintf("%.6g", -1 / slope) : "") }' "$1"
}
echo "scene,strain,fibril_mean_pJ,fibril_decay_pJ,link_mean_pJ,link_decay_pJ,fibril_mean_over_eps2,link_mean_over_eps2,fibril_energy_fraction" > "$tables/energy.csv"
for s in n750_p0.5 n1500_p0.5; do
  for e in $(strains_of "$s"); do
    [ "$e" = 0 ] && continue
    ff=$runs/$s/fibril_energy_$(label "$e").csv lf=$runs/$s/link_energy_$(label "$e").csv
    [ -s "$ff" ] && [ -s "$lf" ] || continue
    frac=$(awk -F, -v e="$e" 'NR > 1 && ($1 - e) ^ 2 < 1e-12 { v = $8 } END { print v }' "$runs/$s/curve.csv")
    echo "$s,$e,$(energy_row "$ff"),$(energy_row "$lf")" | awk -F, -v OFS=, -v f="$frac" '{ print $0, $3 / ($2 * $2), $5 / ($2 * $2), f }' >> "$tables/energy.csv"
  done
done

# scenes.csv: each single ramp's parameters, link count, E* and stress at the end
# opt NAME DEFAULT: the last value of option NAME in the array o
opt() { local v=$2 i; for ((i = 0; i < ${#o[@]}; i++)); do [ "${o[i]}" = "$1" ] && v=${o[i + 1]}; done; echo "$v"; }
echo "scene,fibrils,link_prob,link_k,link_law,links,E_star_MPa,E_star_se_MPa,plateau_reached,stress_at_end_MPa,strain_end,wall_s,exit" > "$tables/scenes.csv"
for s in "${done_scenes[@]}"; do
  read -r -a o <<< "$(scene_options "$s")"
  law=linear
  case $s in *bilinear) law=bilinear ;; esac
  links=$(awk '/ links /{ for (f = 1; f <= NF; f++) if ($f == "links") print $(f + 1) }' "$runs/$s/generate.log")
  fibrils=$(awk '/^box/{ for (f = 1; f <= NF; f++) if ($f == "fibrils") { v = $(f + 1); sub(",", "", v); print v } }' "$runs/$s/generate.log")
  fit=$(awk -F, -v s="$s" '$1 == s { print $5 "," $6 "," $15 }' "$runs/analysis/samples.csv")
  end=$(tail -n 1 "$runs/$s/curve.csv" | awk -F, '{ print $2 "," $1 }')
  echo "$s,$fibrils,$(opt -link_prob 0.5),$(opt -link_k 13.3),$law,$links,${fit:-,,},$end,$(tr ' ' , < "$runs/$s/wall")" >> "$tables/scenes.csv"
done

# spread.csv: the ensembles' samples (seed, link probability, links, E*, the
# largest stress and the secant modulus at the end)
echo "ensemble,sample,seed,link_prob,links,E_star_MPa,sigma_max_MPa,secant_modulus_MPa" > "$tables/spread.csv"
for e in spread_fixed spread_varied_p; do
  [ -s "$runs/$e/analysis/samples.csv" ] || continue
  for c in "$runs/$e"/sample_*/curve.csv; do
    i=${c%/curve.csv}
    i=${i##*sample_}
    tail -n 1 "$c" | awk -F, -v i="$((10#$i))" '{ print i "," ($1 > 0 ? $2 / $1 : "") }'
  done > "$runs/$e/secant.csv"
  awk -F, -v e="$e" 'FILENAME ~ /secant.csv$/ { secant[$1] = $2; next }
    FILENAME ~ /links.csv$/ { links[$1] = $2; next }
    FILENAME ~ /results.csv$/ { seed[$1] = $2; prob[$1] = $3; next }
    FNR > 1 { i = $1; sub("sample_", "", i); i += 0; printf "%s,%d,%s,%s,%s,%s,%s,%s\n", e, i, seed[i], prob[i], links[i], $5, $4, secant[i] }' \
    "$runs/$e/secant.csv" "$runs/$e/links.csv" "$runs/$e/results.csv" "$runs/$e/analysis/samples.csv" >> "$tables/spread.csv"
done
# The spread of E* needs ramps past the plateau; short spread ramps give that
# of the secant modulus at their end instead.
if awk -v a="$spread_emax" 'BEGIN { exit !(a < 0.06) }'; then
  spread_column=8 spread_name="secant modulus σ(ε)/ε at ε = $spread_emax"
else
  spread_column=6 spread_name="E*"
fi
cp "$runs/strength/stats/samples.csv" "$tables/strength_samples.csv" 2> /dev/null || true
cp "$runs/strength/stats/summary.csv" "$tables/strength_summary.csv" 2> /dev/null || true
if [ -s "$runs/rate.csv" ]; then cp "$runs/rate.csv" "$tables/rate.csv"; fi

# ---- figures (gnuplot, small PNGs) ----
# plot NAME WIDTH HEIGHT: runs the gnuplot script on stdin into DIR/NAME.png
plot() {
  command -v gnuplot > /dev/null 2>&1 || { cat > /dev/null; return 0; }
  { printf "set terminal pngcairo size %s,%s font 'DejaVu Sans,10'\nset output '%s/%s.png'\nset datafile separator ','\n" "$2" "$3" "$out" "$1"; cat; } |
    gnuplot 2> "$runs/$1.gnuplot.log" || { echo "paper: gnuplot failed on $1 (runs/$1.gnuplot.log)" >&2; }
}
data() { echo "< grep -v '^[#a-z]' $1"; } # a table without its comment and header lines
curve() { echo "$runs/$1/curve.csv"; }

{
  echo "set multiplot layout 1,${#orient_scenes[@]}"
  echo "set xlabel 'angle to the loading axis (degrees)'; set ylabel 'fraction of segments per bin'; set key top right"
  for s in "${orient_scenes[@]}"; do
    echo "set title '$(size_of "$s") fibrils'"
    line="plot"
    for e in $(strains_of "$s"); do
      line="$line \"$(data "$runs/$s/angles_$(label "$e").csv")\" using (0.5*(\$1+\$2)):4 with linespoints title 'strain $e',"
    done
    echo "${line%,}"
  done
} | plot fig1_orientation $((450 * ${#orient_scenes[@]})) 360

{
  echo "set multiplot layout 1,3"
  echo "set title 'stress-strain, linear links 13.3 N/m'; set xlabel 'strain (%)'; set ylabel 'stress (MPa)'; set key top left"
  line="plot"
  for s in "${done_scenes[@]}"; do
    case $s in *_p*) line="$line '$(curve "$s")' using (100*\$1):2 every ::1 with lines title '$(size_of "$s") fibrils, p = ${s##*_p}'," ;; esac
  done
  echo "${line%,}"
  echo "set title 'E* against the number of links'; set xlabel 'N_{link}'; set ylabel 'E* (MPa)'; set logscale xy; set key top left"
  ok="awk -F, \"\\\$13 == 0\" $tables/scenes.csv | grep" # the scenes that ended at their strain
  echo "plot '< $ok n750_p' using 6:7:8 with yerrorbars pt 7 title '750 fibrils', '< $ok n1500_p' using 6:7:8 with yerrorbars pt 5 title '1500 fibrils'"
  echo "set title 'E* against k_l (p = 0.5)'; set xlabel 'k_l (N/m)'; set ylabel 'E* (MPa)'"
  echo "plot '< $ok -E \"n750_(k|p0.5,)\"' using 4:7:8 with yerrorbars pt 7 title '750 fibrils', '< $ok -E \"n1500_(k|p0.5,)\"' using 4:7:8 with yerrorbars pt 5 title '1500 fibrils'"
} | plot fig2_crosslinking 1200 380

{
  echo "set multiplot layout 1,3"
  echo "set logscale y; set format y '10^{%L}'; set key top right"
  for kind in fibril link; do
    echo "set title 'energy per $kind, rescaled by strain^2'; set xlabel 'energy / strain^2 (pJ)'; set ylabel 'density x strain^2 (1/pJ)'"
    line="plot"
    for s in n750_p0.5 n1500_p0.5; do
      for e in $(strains_of "$s"); do
        [ "$e" = 0 ] && continue
        line="$line \"$(data "$runs/$s/${kind}_energy_$(label "$e").csv")\" using (0.5*(\$1+\$2)/$e**2):(\$4>0 ? \$4*$e**2 : NaN) with points title '$(size_of "$s") fibrils, strain $e',"
      done
    done
    echo "${line%,}"
  done
  echo "unset logscale y; set format y '%g'; set title 'fraction of the elastic energy in fibrils'; set xlabel 'strain (%)'; set ylabel 'fraction'; set key bottom right"
  echo "plot '$(curve n750_p0.5)' using (100*\$1):8 every ::2 with linespoints title '750', '$(curve n1500_p0.5)' using (100*\$1):8 every ::2 with linespoints title '1500'"
} | plot fig3_energy 1200 380

{
  echo "set multiplot layout 1,2"
  echo "set title 'stress-strain, 1500 fibrils'; set xlabel 'strain (%)'; set ylabel 'stress (MPa)'; set logscale y; set key top left"
  positive='(100*$1):($1 > 0 ? $2 : NaN)' # the unstrained row has no place on a log scale
  echo "plot '$(curve n1500_p0.5)' using $positive every ::1 with lines title 'linear 13.3 N/m', '$(curve n1500_bilinear)' using $positive every ::1 with lines title 'bilinear 13.3 -> 1330 N/m', '$(curve n1500_k1330)' using $positive every ::1 with lines title 'linear 1330 N/m'"
  echo "unset logscale y; set title 'E(strain) / E(first bin)'; set ylabel 'relative modulus'; set key top left"
  m=$runs/analysis/modulus_samples.csv
  line="plot"
  for s in n1500_p0.5 n1500_bilinear n1500_k1330; do
    e0=$(awk -F, -v s="$s" '$2 == s { print $5; exit }' "$m")
    [ -n "$e0" ] && line="$line '< grep ,$s, $m' using (100*\$3):(\$5/$e0) with linespoints title '$s' noenhanced,"
  done
  echo "${line%,}"
} | plot fig4_stiffening 900 360

{
  echo "set title '1500-fibril samples, seeds 2-$((spread_samples + 1))'; set xlabel 'N_{link}'; set ylabel '${spread_name/σ(ε)\/ε at ε =/at strain} (MPa)'; set key top left"
  echo "plot '< grep spread_fixed, $tables/spread.csv' using 5:$spread_column with points pt 7 ps 1.5 title 'p = 0.5 fixed', '< grep spread_varied_p, $tables/spread.csv' using 5:$spread_column with points pt 5 ps 1.5 title 'p varied (CV 0.5)'"
} | plot fig5_spread 520 380

if [ -s "$runs/rate.csv" ]; then
  {
    echo "set title 'LAMMPS in.dynamics against fibrilnet, same network'; set xlabel 'strain (%)'; set ylabel '(dynamic - quasi-static) / quasi-static (%)'; set key top right"
    awk -F, 'NR == 1 { line = "plot"; for (i = 1; i <= NF; i++) if ($i ~ /^rel_diff_/) { r = $i; sub("rel_diff_", "", r)
        line = line sprintf(" \"%s\" using (100*$1):(100*$%d) every ::1 with linespoints title \"%s 1/s\",", FILENAME, i, r) }
      sub(",$", "", line); print line; exit }' "$runs/rate.csv"
  } | plot fig7_rate 560 380
fi
if [ -s "$runs/strength/stats/weibull.csv" ]; then
  {
    st=$runs/strength/stats
    a=$(awk -F, '$1 == "regression_intercept" { print $2 }' "$st/summary.csv")
    b=$(awk -F, '$1 == "regression_slope" { print $2 }' "$st/summary.csv")
    echo "set multiplot layout 1,2"
    echo "set title 'Weibull plot of sigma_c'; set xlabel 'ln sigma_c (MPa)'; set ylabel 'ln(-ln(1 - P))'; set key top left"
    echo "plot \"$(data "$st/weibull.csv")\" using 4:5 with points pt 7 title 'samples', \"$(data "$st/weibull_fit.csv")\" using (log(\$1)):5 with lines title 'maximum-likelihood fit'"
    echo "set title 'sigma_c against E*'; set xlabel 'E* (MPa)'; set ylabel 'sigma_c (MPa)'"
    echo "plot '< tail -n +2 $st/samples.csv' using 5:4 with points pt 7 title 'samples'${a:+, $a + $b*x with lines title 'least squares'}"
  } | plot fig6_strength 900 360
fi

# ---- the report ----
# col TABLE KEY1 [KEY2] COLUMN: the value in COLUMN (by header name) of the
# row whose first field is KEY1 (and second KEY2)
col() {
  local t=$1 k1=$2 k2=$3 c=$4
  awk -F, -v k1="$k1" -v k2="$k2" -v c="$c" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) n = i; next }
    $1 == k1 && (k2 == "" || $2 + 0 == k2 + 0) { print $n; exit }' "$t"
}
fmt() { awk -v v="$1" -v f="${2:-%.3g}" 'BEGIN { if (v == "") print "n/a"; else printf f "\n", v }'; }
summary() { col "$runs/$1/stats/summary.csv" "$2" "" "${3:-value}"; }
sc=$tables/scenes.csv
mean_angle() { col "$tables/orientation.csv" "$1" "$2" mean_angle_deg; }
script_seconds=$(cat "$out/sweep_seconds" 2> /dev/null || echo "?")

# affine_turn SCENE STRAIN: the mean angle's change if the segments of the
# initial histogram were stretched affinely along y alone (no lateral
# contraction): tan(theta') = tan(theta) / (1 + eps)
affine_turn() {
  awk -F, -v e="$2" '!/^#/ && $1 != "theta_low_deg" { t = 0.5 * ($1 + $2) * atan2(0, -1) / 180
      d += $4 * (atan2(sin(t), (1 + e) * cos(t)) - t) * 180 / atan2(0, -1) }
    END { printf "%.2f", d }' "$runs/$1/angles_$(label 0).csv"
}
# turn SCENE STRAIN: the mean angle's change from 0 to STRAIN
turn() { awk -v a="$(mean_angle "$1" 0)" -v b="$(mean_angle "$1" "$2")" 'BEGIN { if (a == "" || b == "") print ""; else printf "%.2f", b - a }'; }
orientation_text() {
  local s e
  for s in "${orient_scenes[@]}"; do
    for e in $(strains_of "$s"); do
      [ "$e" = 0 ] && continue
      echo "| $(size_of "$s") | $e | $(mean_angle "$s" 0)° → $(mean_angle "$s" "$e")° | $(turn "$s" "$e")° | $(affine_turn "$s" "$e")° | $(fmt "$(col "$tables/orientation.csv" "$s" 0 fraction_below_30deg)" %.3f) → $(fmt "$(col "$tables/orientation.csv" "$s" "$e" fraction_below_30deg)" %.3f) |"
    done
  done
}
scenes_text() {
  awk -F, 'NR > 1 && $13 == 0 { printf "| %s | %s | %s | %s | %s | %s | %.4g ± %.2g | %s | %.4g at %.4g | %s s |\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12 }
    NR > 1 && $13 != 0 { printf "| %s | %s | %s | %s | %s | %s | – | stopped (exit %s) | %.4g at %.4g | %s s |\n", $1, $2, $3, $4, $5, $6, $13, $10, $11, $12 }' "$sc"
}
energy_text() {
  awk -F, 'function ratio(a, b) { return a == "" ? "n/a" : sprintf("%.3g", a / b) }
    NR > 1 { printf "| %s | %s | %.4g | %.4g | %s | %.4g | %.4g | %s | %.4f |\n", $1, $2, $3, $7, ratio($4, $3), $5, $8, ratio($6, $5), $9 }' "$tables/energy.csv" |
    sed 's/^| n\([0-9]*\)_p0.5/| \1/'
}
# the modulus's rise over the ramp: E in the last full bin over E in the first
rise() { awk -F, -v s="$1" '$2 == s { if (first == "") first = $5; last = $5 } END { if (first > 0) printf "%.3f", last / first; else print "n/a" }' "$runs/analysis/modulus_samples.csv"; }
spread_stats() { # ENSEMBLE: n, mean modulus, its CV, the CV of N_link
  awk -F, -v e="$1" -v c="$spread_column" '$1 == e && $c != "" { n++; s += $c; ss += $c * $c; l += $5; ll += $5 * $5 }
    END { if (n < 2) { print "n/a n/a n/a n/a"; exit } m = s / n; ml = l / n
      printf "%d %.4g %.3f %.3f\n", n, m, sqrt((ss - n * m * m) / (n - 1)) / m, sqrt((ll - n * ml * ml) / (n - 1)) / ml }' "$tables/spread.csv"
}
# total_seconds: the parts' walls added up, the single ramps divided among the slots
total_seconds() {
  { for s in "${done_scenes[@]}"; do awk -v r="$ranks" '{ print $1 / r }' "$runs/$s/wall"; done
    for e in spread_fixed spread_varied_p strength; do [ -s "$runs/$e/wall" ] && cut -d' ' -f1 "$runs/$e/wall"; done
    sed -n 's/.*whole script: \([0-9.]*\) s wall.*/\1/p' "$runs/rate.log" 2> /dev/null; } | awk '{ t += $1 } END { printf "%.0f", t }'
}
read -r n_fixed m_fixed cv_fixed cvl_fixed <<< "$(spread_stats spread_fixed)"
read -r n_varied m_varied cv_varied cvl_varied <<< "$(spread_stats spread_varied_p)"

{
  cat << TEXT
# The paper's simulation findings, reproduced

Generated by \`bench/paper.sh\`$([ "${SMOKE:-0}" = 1 ] && echo " **with SMOKE=1: tiny networks, the numbers mean nothing**")
on $(cat "$runs/sweep_date" 2> /dev/null || echo "?") with fibrilnet built from $(cat "$runs/sweep_commit" 2> /dev/null || echo "?"), on $(nproc) cores (the single
ramps $ranks at a time, the ensembles on $ranks MPI ranks; the parts' run times are
at the end).
The paper is Ovaska et al., "Deformation and fracture of echinoderm collagen
networks" (J. Mech. Behav. Biomed. Mater.; arXiv:1609.06847). Its
statements below are those of the project's model specification
([doc/model.md](../../doc/model.md), Observables), which gives the paper's
findings and the experiments' numbers; values read off the paper's own
figures are not quoted here. fibrilnet's answer is the
quasi-static one (each state an energy minimum); the paper's is damped
dynamics at a strain rate of 10 1/s (finding 7 measures how much that
matters).

This run ramps the paper's 750-fibril (half density) and 1500-fibril
networks in the 7.5 × 30 × 3.75 µm box in 0.5 % increments (equilibria to
|g| ≤ 1e-6 g0) to strain $emax_750 at 750 fibrils (past 2.5 % the
half-density network's solve crawls: doc/ramp.md, Limits)
and $emax_1500 at 1500, with fewer points than the paper's: link
probabilities ${probs_750//,/, } at 750 fibrils and ${probs_1500//,/, } at 1500, link stiffnesses
${ks_750//,/, } N/m at 750 and ${ks_1500//,/, } at 1500, bilinear links at ${bilinear//,/ and }.$([ "$n12000" = 1 ] && echo " For the reorientation it also ramps the paper's 12 000-fibril network (15 × 60 × 7.5 µm, 612 000 nodes; CG with GAMG, its factor does not fit) to strain $emax_12000.") The paper's
full sweep (strain 0.1; p = 0.1 … 1 and k_l = 13.3 … 1330 N/m at 750 and
1500 fibrils; 10 spread samples, 30 strength samples) is
\`FULL=1 bench/paper.sh\` (many hours). Tables behind every figure are in
\`tables/\`.

## 1. Fibrils reorient

*Paper:* the distribution of segment angles to the loading axis shifts to
smaller angles as the strain grows, more markedly for larger samples.

![orientation](fig1_orientation.png)

| fibrils | strain | mean angle (from 0) | change | affine change | fraction below 30° (from 0) |
|---|---|---|---|---|---|
$(orientation_text)

TEXT
  awk -v a="$(turn n750_p0.5 "$emax_750")" -v b="$(turn n1500_p0.5 "$emax_750")" -v e="$emax_750" 'BEGIN {
    if (a == "" || b == "") { print "*Not measured:* a size has no angles at strain " e "."; exit }
    if (a < 0 && b < 0) printf "*Agrees:* the mean angle falls with strain in both (%.2f° and %.2f° by strain %s)", a, b, e;
    else printf "*Does not agree:* the mean angle changes by %.2f° (750) and %.2f° (1500) by strain %s", a, b, e;
    if (b < a) print ", more in the denser 1500-fibril network.";
    else print "; the 1500-fibril network does not reorient more than the 750 one here."
    print "\"Affine change\" is what a stretch along y alone would do to the initial angles (tan θ divided by 1 + ε): the measured turn set against it says how far the network deforms affinely."
  }'
  if [ "$n12000" = 1 ]; then
    echo
    awk -v a="$(turn n1500_p0.5 "$emax_1500")" -v aa="$(affine_turn n1500_p0.5 "$emax_1500")" -v b="$(turn n12000_p0.5 "$emax_1500")" -v ba="$(affine_turn n12000_p0.5 "$emax_1500")" \
      -v a0="$(mean_angle n1500_p0.5 0)" -v b0="$(mean_angle n12000_p0.5 0)" -v e="$emax_1500" -v end="$emax_12000" -v bend="$(turn n12000_p0.5 "$emax_12000")" 'BEGIN {
      if (a == "" || b == "") { print "*Not measured at 12 000 fibrils:* no angles at strain " e " for both the 1500- and the 12 000-fibril network."; exit }
      printf "At 12 000 fibrils (the paper'"'"'s largest network, in a box twice the size each way, with CG and GAMG: petsc-options/solver-iterative.opts) the mean angle falls by %.2f° by strain %s, against %.2f° at 1500 fibrils", -b, e, -a
      if (bend != "") printf " (%.2f° by strain %s)", -bend, end
      if (b0 > a0) printf ". Its fibrils start less aligned (%.2f° against %.2f°), and so have more to turn", b0, a0
      else printf ". Its fibrils start as aligned or more (%.2f° against %.2f°)", b0, a0
      printf ": against the affine change the turns are %.2f (12 000) and %.2f (1500) times it", b / ba, a / aa
      if (b < a) printf "; the larger network turns more, as the paper says, "
      else printf "; the larger network does not turn more here, "
      if (b / ba > 1.05 * a / aa) print "also measured against its affine turn."
      else print "but in proportion to its affine turn alike, so the difference here is that of the starting angles."
    }'
  fi
  cat << TEXT

## 2. Cross-linking controls stiffness

*Paper:* stress–strain curves for several link probabilities p; E* from
the exponential fit of E(ε) grows with the number of links N_link, at 750
fibrils and at 1500, and with the link stiffness k_l (the paper's inset).

![cross-linking](fig2_crosslinking.png)

| scene | fibrils | p | k_l (N/m) | law | N_link | E* (MPa, ± SE) | plateau in the fit range | stress (MPa) at the end | wall |
|---|---|---|---|---|---|---|---|---|---|
$(scenes_text)

TEXT
  for n in 750 1500; do
    awk -F, -v n="$n" 'NR > 1 && $1 ~ "^n" n "_p" && $13 == 0 && $7 != "" { m++; x[m] = $6; y[m] = $7 }
      END { if (m < 2) { printf "*Not measured:* fewer than two link probabilities ran at %s fibrils.\n", n; exit }
        ok = 1; for (i = 1; i <= m; i++) for (j = 1; j <= m; j++) if (x[i] < x[j] && y[i] >= y[j]) ok = 0
        # the exponent of E* ~ N_link^a between the extremes
        imin = 1; imax = 1; for (i = 2; i <= m; i++) { if (x[i] < x[imin]) imin = i; if (x[i] > x[imax]) imax = i }
        printf "%s at %s fibrils E* %s with N_link over %d link probabilities, as E* ∝ N_link^%.2f between the extremes (%d to %d links).\n", (ok ? "*Agrees:*" : "*Does not agree:*"), n, (ok ? "rises" : "does not rise steadily"), m, log(y[imax] / y[imin]) / log(x[imax] / x[imin]), x[imin], x[imax] }' "$sc"
    echo
  done
  for n in 750 1500; do
    awk -F, -v n="$n" 'NR > 1 && ($1 == "n" n "_p0.5" || $1 ~ "^n" n "_k") && $13 == 0 && $7 != "" { m++; k[m] = $4; y[m] = $7 }
      END { if (m < 2) exit; imin = 1; imax = 1; for (i = 2; i <= m; i++) { if (k[i] < k[imin]) imin = i; if (k[i] > k[imax]) imax = i }
        printf "%s at %s fibrils, with k_l from %g to %g N/m, E* goes from %.4g to %.4g MPa (× %.3g for × %.3g in k_l).\n\n", (y[imax] > y[imin] ? "*Agrees:*" : "*Does not agree:*"), n, k[imin], k[imax], y[imin], y[imax], y[imax] / y[imin], k[imax] / k[imin] }' "$sc"
  done
  echo "\"plateau\" says whether E(ε) levels off inside the fitted range (ε0 below a third of it); where it does not, E* is an extrapolation of the fit and larger strains (\`FULL=1\`, or \`EMAX_750\`, \`EMAX_1500\`) are needed."
  cat << TEXT

## 3. Elastic energy

*Paper:* the distributions of energy per fibril and per link decay
exponentially, collapse when rescaled by ε², and the fraction of the
energy carried by fibrils grows with strain.

![energy](fig3_energy.png)

| fibrils | strain | mean per fibril (pJ) | / ε² | fitted decay / mean | mean per link (pJ) | / ε² | fitted decay / mean | fraction in fibrils |
|---|---|---|---|---|---|---|---|---|
$(energy_text)

TEXT
  awk -F, 'function expo(d, m) { return d != "" && d / m > 2 / 3 && d / m < 1.5 }
    NR > 1 { k = $1; if (!expo($4, $3)) fexp = 1; if (!expo($6, $5)) lexp = 1
      if (!(k in a)) { order[++n] = k; a[k] = $7; b[k] = $8; f0[k] = $9 } else { a2[k] = $7; b2[k] = $8; f1[k] = $9 } }
    END { collapse = 1; grows = 1
      for (i = 1; i <= n; i++) { k = order[i]; if (!(k in a2)) continue; m = k; sub("_p0.5", "", m); sub("n", "", m)
        da = a2[k] / a[k] - 1; db = b2[k] / b[k] - 1; if (da * da > 0.01 || db * db > 0.01) collapse = 0; if (f1[k] <= f0[k]) grows = 0
        text = text sprintf("- %s fibrils: the mean energy per fibril over ε² changes by %+.1f %% and per link by %+.1f %% between the two strains (a collapse gives 0); the fraction in fibrils goes from %.4f to %.4f.\n", m, 100 * da, 100 * db, f0[k], f1[k]) }
      if (text == "") { print "*Not measured:* no observables were written."; exit }
      good = collapse + grows + !fexp + !lexp
      printf "%s the distribution per fibril %s exponential and per link %s (fitted decay within a factor 1.5 of the mean), the rescaled means %s within 10 %%, and the fraction carried by fibrils %s.\n\n%s",
        (good == 4 ? "*Agrees:*" : (good > 0 ? "*Partly:*" : "*Does not agree:*")), (fexp ? "is not" : "is"), (lexp ? "is not" : "is"),
        (collapse ? "collapse" : "do not collapse"), (grows ? "grows with strain" : "does not grow with strain"), text }' "$tables/energy.csv"
  cat << TEXT

For an exponential distribution the fitted decay scale equals the mean
(ratio 1); the fit is a least-squares line through ln(density) over the
histogram bins holding at least 5 elements. The histograms have 30 bins
from 0 to the largest value (\`-observe_energy_bins\`): where that value
lies far out in the tail, most elements share the first bins and the fit
rests on few of them, so a ratio well above 1 says the tail is heavier than
an exponential's rather than giving its shape.

## 4. Stiffening

*Paper:* linear links give weak stiffening; bilinear links (13.3 → 1330 N/m
above a spring strain of 0.1) give curves between the two linear limits and
a more pronounced rise of E(ε), closer to the experiments.

![stiffening](fig4_stiffening.png)

| links (1500 fibrils) | stress at $emax_1500 (MPa) | E(ε) rise over the ramp (last bin / first) |
|---|---|---|
| linear 13.3 N/m | $(fmt "$(col "$sc" n1500_p0.5 "" stress_at_end_MPa)" %.4g) | $(rise n1500_p0.5) |
| bilinear 13.3 → 1330 N/m | $(fmt "$(col "$sc" n1500_bilinear "" stress_at_end_MPa)" %.4g) | $(rise n1500_bilinear) |
| linear 1330 N/m | $(fmt "$(col "$sc" n1500_k1330 "" stress_at_end_MPa)" %.4g) | $(rise n1500_k1330) |

TEXT
  awk -v l="$(col "$sc" n1500_p0.5 "" stress_at_end_MPa)" -v b="$(col "$sc" n1500_bilinear "" stress_at_end_MPa)" -v h="$(col "$sc" n1500_k1330 "" stress_at_end_MPa)" \
    -v rl="$(rise n1500_p0.5)" -v rb="$(rise n1500_bilinear)" -v rh="$(rise n1500_k1330)" -v e="$emax_1500" 'BEGIN {
    if (l == "" || b == "" || h == "") { print "*Not measured:* a stiffening scene did not run."; exit }
    between = (b >= l && b <= h); more = (rb > rl)
    printf "%s the bilinear curve lies %s the linear limits at %s, and its E(ε) rises %s (× %s against × %s", (between && more ? "*Agrees:*" : "*Partly:*"), (between ? "between" : "outside"), e, (more ? "more than the soft linear one'"'"'s" : "no more than the soft linear one'"'"'s"), rb, rl
    printf "; the stiff linear limit'"'"'s × %s).", rh
    print " The second branch starts at a spring strain of 0.1, so the rise depends on how many springs have passed it by the ramp'"'"'s end (strain " e "; `EMAX_1500`)."
  }'
  cat << TEXT

## 5. Sample-to-sample spread

*Paper:* at fixed parameters E* varies by about 5 % between fibril
arrangements, against about 50 % in the experiments; the paper suggests the
experimental spread comes from a variation of the cross-link probability or
stiffness between samples.

![spread](fig5_spread.png)

Measured: the $spread_name.

| 1500-fibril samples | n | mean (MPa) | CV | CV of N_link |
|---|---|---|---|---|
| fixed p = 0.5, seeds 2–$((spread_samples + 1)) | $n_fixed | $m_fixed | $cv_fixed | $cvl_fixed |
| p varied per sample (log-normal, CV 0.5), same seeds | $n_varied | $m_varied | $cv_varied | $cvl_varied |

TEXT
  awk -v a="$cv_fixed" -v b="$cv_varied" 'BEGIN { if (a == "n/a" || b == "n/a") { print "*Not measured:* an ensemble did not run."; exit }
    printf "%s at fixed parameters the modulus varies by %.1f %% between arrangements (paper: about 5 %% for E*); with p varied by 50 %% it varies by %.1f %% (experiments: about 50 %%). ", (a < 0.1 && b >= 0.35 ? "*Agrees:*" : (a < 0.1 || b >= 0.35 ? "*Partly:*" : "*Does not agree:*")), 100 * a, 100 * b
    print "With " '"$spread_samples"' " samples each, a CV is known to about ±" sprintf("%.0f", 100 / sqrt(2 * ('"$spread_samples"' - 1))) " % of itself." }'
  st=strength
  cat << TEXT

## 6. With fracture on: strength statistics

*Paper (experiments):* σ_c 20–50 MPa and E* 100–500 MPa; strengths follow
a Weibull distribution; σ_c correlates with E* (r = 0.73, σ_c ≈ 0.12 E*).
The paper's dynamics cannot break, so this is fibrilnet's extension:
$fracture_samples samples (seeds 1–$fracture_samples) $(if [ "$strength_fibrils" = 400 ]; then
  echo "of 400 fibrils at the 1500-fibril network's density (7.5 × 8 × 3.75
µm, thresholds 12 % and 15 %, ±20 % per element, no gauge section) ramped
to 0.95 of their peak, on $ranks ranks in $(cut -d' ' -f1 "$runs/strength/wall" 2> /dev/null || echo "?") s. The sample is shorter
than the paper's 30 µm so that an ensemble runs in minutes (\`FULL=1\` runs
the paper's own sample to failure, hours each; bench/RESULTS.md, failure.sh)."
else
  echo "of the paper's 1500-fibril default scene (thresholds 12 % and 15 %,
±20 % per element, a 3 µm gauge section) ramped to failure, on $ranks ranks
in $(cut -d' ' -f1 "$runs/strength/wall" 2> /dev/null || echo "?") s."
fi)

![strength](fig6_strength.png)

| quantity | fibrilnet | experiments |
|---|---|---|
| σ_c mean ± sd (MPa) | $(fmt "$(summary $st sigma_c_mean)" %.2f) ± $(fmt "$(summary $st sigma_c_sd)" %.2f) (range $(fmt "$(summary $st sigma_c_min)" %.2f)–$(fmt "$(summary $st sigma_c_max)" %.2f)) | 20–50 |
| E* mean ± sd (MPa) | $(fmt "$(summary $st E_star_mean)" %.0f) ± $(fmt "$(summary $st E_star_sd)" %.0f) | 100–500 |
| Weibull shape k (95 % interval) | $(fmt "$(summary $st weibull_shape)" %.2f) ($(fmt "$(summary $st weibull_shape ci_low)" %.2f)–$(fmt "$(summary $st weibull_shape ci_high)" %.2f)) | |
| Weibull scale σ_0 (MPa) | $(fmt "$(summary $st weibull_scale)" %.2f) ($(fmt "$(summary $st weibull_scale ci_low)" %.2f)–$(fmt "$(summary $st weibull_scale ci_high)" %.2f)) | |
| Pearson r of σ_c and E* | $(fmt "$(summary $st pearson_r)" %.2f) | 0.73 |
| σ_c / E* mean | $(fmt "$(summary $st sigma_c_over_E_star_mean)" %.3f) | 0.12 |

TEXT
  awk -v m="$(summary $st sigma_c_mean)" -v e="$(summary $st E_star_mean)" -v r="$(summary $st pearson_r)" -v cv="$(summary $st E_star_cv)" 'BEGIN {
    if (m == "") { print "*Not measured:* the strength ensemble did not run."; exit }
    ins = (m >= 20 && m <= 50) + (e >= 100 && e <= 500) + (r > 0.5)
    printf "%s σ_c %s the experiments'"'"' range, E* %s theirs. ", (ins == 3 ? "*Agrees:*" : (ins > 0 ? "*Partly:*" : "*Does not agree:*")), (m >= 20 && m <= 50 ? "lies inside" : "lies outside"), (e >= 100 && e <= 500 ? "inside" : "outside")
    printf "The correlation of σ_c with E* is %s (r = %.2f against 0.73), and the samples'"'"' E* varies by %.0f %% (CV) against the experiments'"'"' 50 %%: they differ only in their arrangement and thresholds.\n", (r > 0.5 ? "strong" : (r > 0.2 ? "weak" : "absent")), r, 100 * cv }'
  cat << TEXT

## 7. How much of the difference is rate

The paper integrates damped dynamics at 10 1/s; fibrilnet finds
equilibria. \`bench/rate.sh\` runs the exported LAMMPS model
(\`in.dynamics\`) on a small network at the paper's rate and slower, beside
fibrilnet's curve on the same network:

TEXT
  if [ -s "$runs/rate.csv" ]; then
    echo "![rate](fig7_rate.png)"
    echo
    echo '```'
    grep -v -e '^\s*$' -e '^wrote ' "$runs/rate.log"
    echo '```'
    echo
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i ~ /^rel_diff_/) { c[++n] = i; r[n] = $i; sub("rel_diff_", "", r[n]) } next }
      { for (j = 1; j <= n; j++) { d = $c[j] < 0 ? -$c[j] : $c[j]; if (d > m[j]) m[j] = d } }
      END { printf "*Measured:* the largest difference from the quasi-static stress is"; for (j = 1; j <= n; j++) printf "%s %.3g %% at %s 1/s", (j > 1 ? "," : ""), 100 * m[j], r[j]
        print ". The export raises the node mass so that the paper'"'"'s time step can be integrated (LAMMPS export), which makes its nominal rate far harsher in inertia than the paper'"'"'s own; a stress this close to the quasi-static one at that rate means rate explains no difference larger than these figures on this network (2.5 µm long, so waves cross it quickly, and nothing breaks; a longer or breaking sample may lag more)." }' "$runs/rate.csv"
  elif [ -s "$runs/rate.log" ]; then
    echo "bench/rate.sh failed: $(tail -n 1 "$runs/rate.log")"
  else
    echo "Not run (no \`lmp\` on this machine, or bench/rate.sh missing)."
  fi
  cat << TEXT

## Run times

| part | wall |
|---|---|
$(for s in "${done_scenes[@]}"; do echo "| ramp $s | $(cut -d' ' -f1 "$runs/$s/wall") s |"; done)
$([ -s "$runs/kept" ] || echo "| the ramps, $ranks at a time | $(cat "$runs/ramps_seconds" 2> /dev/null || echo "?") s |")
$(for e in spread_fixed spread_varied_p strength; do [ -s "$runs/$e/wall" ] && echo "| ensemble $e ($ranks ranks) | $(cut -d' ' -f1 "$runs/$e/wall") s |"; done)
$([ -s "$runs/rate.log" ] && echo "| bench/rate.sh | $(sed -n 's/.*whole script: \([0-9.]*\) s wall.*/\1/p' "$runs/rate.log") s |")
| the whole script | ${script_seconds} s, load average $(cat "$out/sweep_load" 2> /dev/null || echo "?") at its end$([ -s "$runs/kept" ] && echo " (its last run, which kept what earlier runs had done: $(sort -u "$runs/kept" | tr '\n' ' ' | sed 's/ $//'))") |
$([ -s "$runs/kept" ] && echo "| the parts added up (the ramps shared among $ranks slots): one sweep straight through | $(total_seconds) s |")
TEXT
} > "$out/REPORT.md.tmp"
mv "$out/REPORT.md.tmp" "$out/REPORT.md"
echo "paper: report in $out/REPORT.md (${script_seconds} s)"
