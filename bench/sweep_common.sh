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
