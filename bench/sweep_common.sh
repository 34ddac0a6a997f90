# shellcheck shell=bash
# Shared start of the sweep scripts (sourced): the output directory from
# "-o DIR" (default given), the binary ($FIBRILNET, or bin/fibrilnet built
# here), a note when gnuplot is missing. Sets out, bin and sweep_args (the
# arguments left over, for generate).
# Usage: . bench/sweep_common.sh NAME DEFAULT_OUT "$@"
sweep_name=$1
out=$2
shift 2
if [ "${1:-}" = -o ]; then
  [ $# -ge 2 ] || { echo "$sweep_name: -o needs a directory" >&2; exit 1; }
  out=$2
  shift 2
fi
sweep_args=("$@")
if [ -n "${FIBRILNET:-}" ]; then
  bin=$FIBRILNET
else
  make -s bin/fibrilnet
  bin=bin/fibrilnet
fi
[ -x "$bin" ] || { echo "$sweep_name: $bin is not an executable" >&2; exit 1; }
command -v gnuplot > /dev/null 2>&1 || echo "$sweep_name: gnuplot not found; no PNG" >&2
replot=${REPLOT:-0}
mkdir -p "$out/runs"
now() { date +%s.%N; }
t_script=$(now)

# sweep_network GENERATE_OPTIONS...: the network every run uses, $NET or one
# generated into $out/net.txt (not again on REPLOT=1) from the options given
# and the script's leftover arguments; sets net and net_text and prints them.
sweep_network() {
  if [ -n "${NET:-}" ]; then
    net=$NET
    net_text=$NET
  else
    net=$out/net.txt
    net_text="generate $*${sweep_args[*]:+ ${sweep_args[*]}}"
    if [ "$replot" != 1 ]; then
      "$bin" generate "$@" ${sweep_args[@]+"${sweep_args[@]}"} -net_out "$net" > "$out/generate.log" 2>&1 ||
        { cat "$out/generate.log" >&2; exit 1; }
    fi
  fi
  echo "network: $net_text"
  grep -E "^(box|grips)" "$out/generate.log" 2> /dev/null || true
}

# sweep_ramp NAME RAMP_OPTIONS...: one ramp of $net into $out/runs/NAME (its
# log beside it), the wall seconds and exit status in $out/runs/NAME/wall;
# sets ramp_rc.
sweep_ramp() {
  local name=$1 t0
  shift
  rm -rf "$out/runs/$name"
  mkdir -p "$out/runs/$name"
  ramp_rc=0
  t0=$(now)
  "$bin" ramp -net "$net" -out "$out/runs/$name" "$@" > "$out/runs/$name/log" 2>&1 || ramp_rc=$?
  awk -v a="$t0" -v b="$(now)" -v rc="$ramp_rc" 'BEGIN { printf "%.2f %d\n", b - a, rc }' > "$out/runs/$name/wall"
}

# The first line of a run's error message (or its last line).
sweep_ramp_message() { grep -m1 '^fibrilnet:' "$out/runs/$1/log" || tail -n 1 "$out/runs/$1/log"; }

# shellcheck disable=SC2034 # t_total and load_end are for the sourcing script
# After the runs: the sweep's wall time and load (kept on REPLOT=1), as
# t_total and load_end.
sweep_totals() {
  [ "$replot" = 1 ] || awk -v a="$t_script" -v b="$(now)" 'BEGIN { printf "%.0f\n", b - a }' > "$out/sweep_seconds"
  [ "$replot" = 1 ] || cut -d' ' -f1-3 /proc/loadavg > "$out/sweep_load"
  t_total=$(cat "$out/sweep_seconds" 2> /dev/null || echo "?")
  load_end=$(cat "$out/sweep_load" 2> /dev/null || echo "?")
}
