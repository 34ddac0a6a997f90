# shellcheck shell=bash
# Shared by the end-to-end tests of the stability check against LAPACK's
# dense eigensolver (sourced; not a test itself).

# loose_network BIN FILE: a loosely packed network of 40 fibrils (2328
# unknowns), large enough for LOBPCG, small enough for the dense solver.
loose_network() {
  "$1" generate -options_file petsc-options/paper-1500.opts -fibrils 40 -nodes_per_fibril 26 -box 3.75,4,1.5 -seed 1 -net_out "$2" > /dev/null 2>&1
}

# lowest_curvatures_agree DENSE LOBPCG: the lowest_curvature columns of the
# two runs' curve.csv (the dense run's positive) agree to 1e-5 at the four
# checked states.
lowest_curvatures_agree() {
  paste -d, <(cut -d, -f15 "$1/curve.csv") <(cut -d, -f15 "$2/curve.csv") | awk -F, 'NR > 2 { n++; d = $2 - $1; if (d < 0) d = -d; if (!($1 > 0) || d > 1e-5 * $1) bad = 1 } END { exit bad || n != 4 }'
}

# lowest_curvatures DENSE LOBPCG: the two columns side by side, for a message.
lowest_curvatures() { paste -d' ' <(cut -d, -f15 "$1/curve.csv") <(cut -d, -f15 "$2/curve.csv") | tr '\n' '|'; }
