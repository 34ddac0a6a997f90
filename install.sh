#!/usr/bin/env bash
# Installs what fibrilnet needs from Debian's packages (run as root), only if
# something is missing: PETSc 3.18, CHOLMOD, METIS, OpenBLAS (the reference
# BLAS makes CHOLMOD many times slower), gnuplot for plots, LAMMPS for
# comparisons, python3 for the independent reference in the tests, clang-format
# for the format check in CI.
# make fuzz (tests/fuzz/, optional, not needed by make test) needs clang and
# libFuzzer besides: apt-get install clang libclang-rt-14-dev (Debian 12);
# without them make fuzz says so and stops.
set -eu
packages="make gcc clang-format pkg-config petsc-dev slepc-dev libsuitesparse-dev libmetis-dev libblas-dev liblapack-dev libopenblas0-pthread gnuplot-nox lammps python3 bc"
missing=""
for p in $packages; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "install.sh: installing$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  # shellcheck disable=SC2086
  apt-get install -y -q --no-install-recommends $missing
fi
