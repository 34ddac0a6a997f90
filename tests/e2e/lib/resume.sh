# shellcheck shell=bash
# Shared by the end-to-end tests that interrupt a ramp and resume it
# (sourced; not a test itself).

# Lines of DIR/curve.csv (0 while there is none).
rows() { { wc -l < "$1/curve.csv"; } 2> /dev/null || echo 0; }
more_than_15_rows() { [ "$(rows "$1")" -gt 15 ]; }

# interrupt_run DIR SIGNAL CONDITION COMMAND...: runs COMMAND in the
# background (stdout into DIR.log, stderr into DIR.err) and sends it SIGNAL
# once `CONDITION DIR DIR.log` succeeds or it has ended by itself; a SIGKILL
# also goes to every process whose command line names DIR (an mpirun's
# ranks). Returns the command's status; pid is set while it runs, for the
# caller's EXIT trap.
interrupt_run() {
  local dir=$1 signal=$2 condition=$3 status
  shift 3
  "$@" > "$dir.log" 2> "$dir.err" &
  pid=$!
  for _ in $(seq 3000); do
    "$condition" "$dir" "$dir.log" && break
    kill -0 "$pid" 2> /dev/null || break
    sleep 0.01
  done
  {
    [ "$signal" = KILL ] && pkill -9 -f "$dir"
    kill "-$signal" "$pid"
    wait "$pid"
  } 2> /dev/null
  status=$?
  pid=""
  return $status
}

# files_differing FULL OTHER: the output files of the run in OTHER that are
# not those of the run in FULL byte for byte (curve.csv but its seconds
# column, with both row counts; breaks.csv, avalanches.csv, fracture.csv,
# broken.vtk), as " name name ..."; empty when none.
files_differing() {
  local full=$1 other=$2 column why=""
  column=$(head -1 "$full/curve.csv" | tr , '\n' | grep -n '^seconds$' | cut -d: -f1)
  cmp -s <(cut -d, -f"$column" --complement "$full/curve.csv") <(cut -d, -f"$column" --complement "$other/curve.csv") || why="$why curve.csv ($(($(rows "$other") - 1)) rows against $(($(rows "$full") - 1)))"
  for f in breaks.csv avalanches.csv fracture.csv broken.vtk; do cmp -s "$full/$f" "$other/$f" || why="$why $f"; done
  echo "$why"
}
