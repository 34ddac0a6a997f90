#!/usr/bin/env bash
# The ramp with a PETSc preconditioner instead of the CHOLMOD factor
# (petsc-options/solver-iterative.opts), end to end, on a 40-fibril network
# of 1320 unknowns (Jacobi-Davidson, not the dense eigensolver, checks
# stability):
# without breaking its curve is the CHOLMOD run's to 1e-6 and its lowest
# curvatures agree; the preconditioner is rebuilt far less often than Newton
# iterates (the lagging rule; GAMG's own count of its set-ups says the
# same); the closing line reports the peak memory; to failure, a run
# killed after 15 rows and resumed gives the uninterrupted run's files byte
# for byte; the stability check converges with GAMG too; a step that
# engages contacts has its direction solved again with GAMG as with the
# factor; a negative -ramp_pc_cost is refused.
# Output: "ok NAME" / "not ok NAME: why".
set -u
cd "$(dirname "$0")/../.." || exit 2
. tests/e2e/lib/resume.sh
. tests/e2e/lib/stability.sh
command -v python3 > /dev/null || { echo "iterative_cli.sh: python3 not found" >&2; exit 2; }
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d) || exit 2
pid=""
trap '[ -n "$pid" ] && kill -9 $pid 2> /dev/null; rm -rf "$tmp"' EXIT
net="-fibrils 40 -nodes_per_fibril 11 -box 1.2,2.4,1.2 -grip_width 0.3"
iterative="-options_file petsc-options/solver-iterative.opts"

# shellcheck disable=SC2086
"$bin" ramp $net -strain_max 0.04 -out "$tmp/direct" > "$tmp/direct.log" 2>&1
# shellcheck disable=SC2086
"$bin" ramp $net $iterative -strain_max 0.04 -log_view -out "$tmp/iterative" > "$tmp/iterative.log" 2>&1
TMP="$tmp" python3 - <<'PY'
import csv, os, re
TMP = os.environ["TMP"]
def check(name, ok, why):
    print("ok " + name if ok else "not ok %s: %s" % (name, why))
def rows(run):
    try:
        return list(csv.DictReader(open(os.path.join(TMP, run, "curve.csv"))))
    except OSError as e:
        return []
direct, iterative = rows("direct"), rows("iterative")
log = open(os.path.join(TMP, "iterative.log")).read()
if len(direct) < 5 or len(direct) != len(iterative):
    check("iterative_ramp_runs", False, "%d rows against %d: %s" % (len(iterative), len(direct), log[-300:]))
else:
    check("iterative_ramp_runs", True, "")
    scale = max(abs(float(r["stress"])) for r in direct)
    worst = max(abs(float(a["stress"]) - float(b["stress"])) for a, b in zip(direct, iterative)) / scale
    check("iterative_curve_is_the_direct_one", worst < 1e-6, "stresses differ by %.3g of the largest" % worst)
    pairs = [(float(a["lowest_curvature"]), float(b["lowest_curvature"])) for a, b in zip(direct, iterative) if a["lowest_curvature"] and b["lowest_curvature"]]
    off = [abs(a - b) / max(abs(a), 1e-9) for a, b in pairs]
    check("iterative_lowest_curvature_agrees", len(pairs) >= 4 and max(off) < 1e-3, "%d pairs, worst relative difference %s" % (len(pairs), max(off) if off else "-"))
    newton = sum(int(r["newton_its"]) for r in iterative)
    builds = int(iterative[-1]["factorizations"])
    # GAMG's own count of its set-ups (-log_view): the lag must reach PETSc.
    setups = re.search(r"^PCSetUp_GAMG\+\s+(\d+)", log, re.M)
    check("iterative_preconditioner_lagged", 1 <= builds < newton / 2 and setups is not None and int(setups.group(1)) == builds,
          "%d builds (GAMG set up %s times) for %d Newton iterations" % (builds, setups.group(1) if setups else "?", newton))
m = re.search(r"ramp completed: .*; peak memory ([0-9.e+-]+) GB", log)
check("iterative_reports_peak_memory", m is not None and float(m.group(1)) > 0, log[-200:])
PY

# To failure, killed after 15 rows and resumed: the same files.
run="ramp $net $iterative -strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform -failure_stress_fraction 0.7 -checkpoint_interval 0"
# shellcheck disable=SC2086
"$bin" $run -out "$tmp/full" > "$tmp/full.log" 2>&1
# shellcheck disable=SC2086
interrupt_run "$tmp/killed" KILL more_than_15_rows "$bin" $run -out "$tmp/killed"
"$bin" ramp -resume "$tmp/killed" > "$tmp/resumed.log" 2>&1
why=""
grep -q "the sample failed" "$tmp/full.log" || why=" the uninterrupted run did not fail: $(tail -c 200 "$tmp/full.log")"
why="$why$(files_differing "$tmp/full" "$tmp/killed")"
if [ -z "$why" ]; then echo "ok iterative_resume_same_files"; else echo "not ok iterative_resume_same_files: differs in$why"; fi

# With GAMG the stability check converges to LAPACK's dense answer: on a
# loosely packed network of 2328 unknowns, Jacobi-Davidson converges
# where LOBPCG on one vector ran out of its 300 iterations.
loose_network "$bin" "$tmp/loose.txt"
# shellcheck disable=SC2086
if "$bin" ramp -net "$tmp/loose.txt" $iterative -out "$tmp/loose_gamg" -fracture false -strain_max 0.02 > /dev/null 2> "$tmp/err" &&
  "$bin" ramp -net "$tmp/loose.txt" -out "$tmp/loose_dense" -fracture false -strain_max 0.02 -stability_dense_max 100000 > /dev/null 2>> "$tmp/err" &&
  ! grep -q "did not converge" "$tmp/err" &&
  lowest_curvatures_agree "$tmp/loose_dense" "$tmp/loose_gamg"; then echo "ok iterative_stability_check_converges"
else echo "not ok iterative_stability_check_converges: $(head -c 200 "$tmp/err" | tr '\n' '|') dense, GAMG: $(lowest_curvatures "$tmp/loose_dense" "$tmp/loose_gamg")"; fi

# Contacts a step engages (out of the repulsion's range, so not in the
# Newton model): their springs added and the direction solved again,
# preconditioned by GAMG (the quick start's network to 1 %, whose steps
# engage some with either preconditioner).
quick="-options_file petsc-options/quick-start.opts -fracture false -strain_max 0.01"
# shellcheck disable=SC2086
"$bin" ramp $quick $iterative -info :snes -out "$tmp/engage" > "$tmp/engage.log" 2>&1
if grep -q "engaged by the step, its direction solved again with their springs (.*, CONVERGED_" "$tmp/engage.log"; then echo "ok iterative_step_engages_contacts"
else echo "not ok iterative_step_engages_contacts: no engaged contacts resolved with GAMG: $(grep -m1 "engaged by the step" "$tmp/engage.log" | cut -c1-200) $(tail -c 200 "$tmp/engage.log")"; fi

# shellcheck disable=SC2086
if "$bin" ramp $net $iterative -ramp_pc_cost -1 -out "$tmp/bad" > "$tmp/bad.log" 2>&1; then
  echo "not ok iterative_bad_pc_cost_refused: accepted"
elif grep -q -e "-ramp_pc_cost -1.*expected a number >= 0" "$tmp/bad.log"; then
  echo "ok iterative_bad_pc_cost_refused"
else
  echo "not ok iterative_bad_pc_cost_refused: $(head -c 300 "$tmp/bad.log")"
fi
