#!/usr/bin/env bash
# Preconditioners for CG on the Hessian of a paper network (build/bench/precond:
# the Hessian at a 1 % affine stretch, a random right-hand side, CG to 1e-1
# and 1e-6 true relative residual), each in its own process so that its peak
# memory is its own. The first row that runs is the baseline (fibrilnet's
# CHOLMOD factor; where it does not fit, as at 12 000 fibrils, GAMG as in
# petsc-options/solver-iterative.opts): every row's set-up plus 1e-1 solve
# is also given as a ratio to the baseline's. A set-up of 0 s is one done at
# the first solve (ASM's subdomain factors).
# The candidates: fibrilnet's CHOLMOD factor; MUMPS's Cholesky factor
# (refused past 16 GB of working memory); GAMG without and with the
# rigid-body modes as near-null space; ML with them; hypre's BoomerAMG;
# additive Schwarz over 8 METIS subdomains with CHOLMOD subdomain factors,
# without and with a coarse space of the subdomains' rigid-body modes (and
# over 32 with it); ICC(0); Jacobi. ONLY="label ..." runs those rows alone.
# RANKS=N: instead, the preconditioners over N ranks (one network across
# them, mpirun -n N) against the one-rank factor: block Jacobi with a
# CHOLMOD factor per rank (the default there), BDDC (solver-bddc.opts) and
# BDDC with adaptive constraints, MUMPS's parallel Cholesky, GAMG.
# Usage: [NET=file] [TIMEOUT=s] [ONLY=labels] [RANKS=N] bench/precond.sh [generation options, default the 1500-fibril network]
set -eu
cd "$(dirname "$0")/.."
make -s bin/fibrilnet build/bench/precond
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ -n "${NET:-}" ]; then
  net=$NET
else
  net=$tmp/net.txt
  [ $# -gt 0 ] || set -- -options_file petsc-options/paper-1500.opts
  bin/fibrilnet generate "$@" -net_out "$net" > /dev/null
fi
timeout=${TIMEOUT:-1800}
candidates=(
  "cholmod|"
  "mumps|-pc_type cholesky -pc_factor_mat_solver_type mumps -mat_mumps_icntl_24 1 -mat_mumps_icntl_23 16000"
  "gamg|-pc_type gamg -pc_gamg_threshold 0.01"
  "gamg+rbm|-pc_type gamg -pc_gamg_threshold 0.01 -rigid_body_modes"
  "gamg+rbm,t0.05|-pc_type gamg -pc_gamg_threshold 0.05 -rigid_body_modes"
  "ml+rbm|-pc_type ml -pc_ml_nullspace user -rigid_body_modes"
  "boomeramg|-pc_type hypre -pc_hypre_type boomeramg -pc_hypre_boomeramg_strong_threshold 0.5"
  "asm8-metis+cholmod|-pc_type asm -pc_asm_type basic -metis_parts 8 -pc_asm_overlap 1 -sub_pc_type cholesky -sub_pc_factor_mat_solver_type cholmod"
  "asm8+coarse|-metis_parts 8 -two_level -sub_0_pc_asm_type basic -sub_0_pc_asm_overlap 1 -sub_0_sub_pc_type cholesky -sub_0_sub_pc_factor_mat_solver_type cholmod"
  "asm32+coarse|-metis_parts 32 -two_level -sub_0_pc_asm_type basic -sub_0_pc_asm_overlap 1 -sub_0_sub_pc_type cholesky -sub_0_sub_pc_factor_mat_solver_type cholmod"
  "icc(0)|-pc_type icc"
  "jacobi|-pc_type jacobi"
)
ranks=${RANKS:-1}
if [ "$ranks" -gt 1 ]; then
  candidates=(
    "cholmod,1rank|"
    "bjacobi+cholmod,${ranks}ranks|"
    "bddc,${ranks}ranks|-options_file petsc-options/solver-bddc.opts"
    "bddc-adaptive,${ranks}ranks|-options_file petsc-options/solver-bddc.opts -pc_bddc_schur_layers 1 -pc_bddc_adaptive_threshold 10"
    "mumps,${ranks}ranks|-pc_type cholesky -pc_factor_mat_solver_type mumps"
    "gamg,${ranks}ranks|-pc_type gamg -pc_gamg_threshold 0.01"
  )
fi
printf "%-28s %9s %9s %7s %8s %7s %8s %8s %8s\n" preconditioner unknowns setup/s its_1e-1 s its_1e-6 s peak_GB ratio
base=""
for c in "${candidates[@]}"; do
  label=${c%%|*}
  if [ -n "${ONLY:-}" ] && ! [[ " $ONLY " == *" $label "* ]]; then continue; fi
  # shellcheck disable=SC2086
  launch=()
  [[ "$label" == *",${ranks}ranks" ]] && launch=(env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n "$ranks")
  if line=$(timeout -s KILL "$timeout" "${launch[@]}" build/bench/precond -net "$net" -label "$label" ${c#*|} 2> "$tmp/err"); then
    # Ratio: (set-up + solve to 1e-1) against the baseline's.
    t=$(echo "$line" | awk '{print $3 + $5}')
    [ -n "$base" ] || base=$t
    echo "$line $(awk -v t="$t" -v b="$base" 'BEGIN {printf "%8.2f", t / b}')"
  else
    status=$?
    if [ $status -ge 128 ]; then why="killed after $timeout s"; else why=$(grep -m1 -E "set-up failed|would need|fibrilnet:" "$tmp/err" | sed 's/^\[0\]PETSC ERROR: //' | cut -c1-160); fi
    printf "%-28s %s\n" "$label" "failed: $why"
  fi
done
echo "(negative iterations: not converged within 2000)"
