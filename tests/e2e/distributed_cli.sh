#!/usr/bin/env bash
# One network on 2 MPI ranks (mpirun -n 2 fibrilnet ramp) against 1, end to
# end, on a 40-fibril network of 1320 unknowns: without breaking, solved to
# -ramp_rtol 1e-10, the curve is the one-rank curve to 1e-8 at every strain
# and the lowest curvatures agree to 1e-5; with breaking (every state to
# -ramp_rtol 1e-10, breaks located to 1e-8, finer than the sigma_c compared:
# located to 1e-6, a link whose strain sits at its threshold within that
# band breaks one locating step apart on 1 and 2 ranks), the same elements
# break in the same avalanches and sigma_c agrees to 1e-6; the files are written once (by
# the first rank), options.txt records the ranks, a second 2-rank run gives
# the same files byte for byte, and a 2-rank run killed after 15 rows and
# resumed on 2 ranks gives the uninterrupted run's files (resumed on 1, it
# warns that it agrees only within the solver's tolerance). The same with
# BDDC (petsc-options/solver-bddc.opts): the curve, the breaks and a
# resumed run's files. With GAMG (solver-iterative.opts) 2 ranks take no
# more CG iterations than one (within 10 %), and a resumed run's files are
# the uninterrupted run's. The quick start's 40-fibril sample fails on 2
# ranks with the one-rank sigma_c to 1 % (default tolerances). Then the unit checks that need 2 ranks
# (tests/unit/mpi_distributed.c: the preconditioner from each rank's own
# rows of the convex part is the one from the whole matrix).
# Output: "ok NAME" / "not ok NAME: why" (skipped without mpirun).
set -u
cd "$(dirname "$0")/../.." || exit 2
. tests/e2e/lib/resume.sh
command -v python3 > /dev/null || { echo "distributed_cli.sh: python3 not found" >&2; exit 2; }
bin=${FIBRILNET:-bin/fibrilnet}
tests="distributed_curve_is_the_one_rank_curve distributed_lowest_curvature_agrees distributed_files_written_once distributed_same_files_twice distributed_breaks_are_the_one_rank_breaks distributed_resume_elsewhere_warns distributed_resume_same_files distributed_bddc_curve_is_the_one_rank_curve distributed_bddc_breaks_are_the_one_rank_breaks distributed_bddc_resume_same_files distributed_gamg_iterates_as_one_rank distributed_gamg_resume_same_files distributed_quick_start_to_failure distributed_own_rows_give_the_whole_matrix_preconditioner_bjacobi distributed_own_rows_give_the_whole_matrix_preconditioner_gamg distributed_own_rows_give_the_whole_matrix_preconditioner_bddc"
if ! command -v mpirun > /dev/null; then
  for t in $tests; do echo "ok $t # skip: mpirun not installed"; done
  exit 0
fi
tmp=$(mktemp -d) || exit 2
pid=""
trap '[ -n "$pid" ] && kill -9 $pid 2> /dev/null; pkill -9 -f "$tmp/" 2> /dev/null; rm -rf "$tmp"' EXIT
mpi() { timeout 600 env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 --oversubscribe "$@"; }
net="-fibrils 40 -nodes_per_fibril 11 -box 1.2,2.4,1.2 -grip_width 0.3"
smooth="$net -strain_max 0.04 -ramp_rtol 1e-10"
breaking="$net -strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform -failure_stress_fraction 0.7 -ramp_rtol 1e-10 -break_resolve_rtol 0 -break_locate_rtol 1e-8"

# shellcheck disable=SC2086
"$bin" ramp $smooth -out "$tmp/one" > "$tmp/one.log" 2>&1
# shellcheck disable=SC2086
mpi "$bin" ramp $smooth -out "$tmp/two" > "$tmp/two.log" 2>&1
# shellcheck disable=SC2086
mpi "$bin" ramp $smooth -out "$tmp/again" > "$tmp/again.log" 2>&1
# shellcheck disable=SC2086
"$bin" ramp $breaking -out "$tmp/break1" > "$tmp/break1.log" 2>&1
# shellcheck disable=SC2086
mpi "$bin" ramp $breaking -out "$tmp/break2" > "$tmp/break2.log" 2>&1
bddc="-options_file petsc-options/solver-bddc.opts"
# shellcheck disable=SC2086
mpi "$bin" ramp $smooth $bddc -out "$tmp/bddc" > "$tmp/bddc.log" 2>&1
# shellcheck disable=SC2086
mpi "$bin" ramp $breaking $bddc -out "$tmp/bddc_break" > "$tmp/bddc_break.log" 2>&1
# GAMG over the ranks aggregates as on one rank (the distributed copy of
# the convex part in blocks of a node's 3 unknowns).
gamg="$net -strain_max 0.04 -fracture false -options_file petsc-options/solver-iterative.opts"
# shellcheck disable=SC2086
"$bin" ramp $gamg -out "$tmp/gamg1" > "$tmp/gamg1.log" 2>&1
# shellcheck disable=SC2086
mpi "$bin" ramp $gamg -out "$tmp/gamg2" > "$tmp/gamg2.log" 2>&1
# The quick start's options to failure (default tolerances), 40 fibrils:
# the preconditioner is set up again only by a Newton step, never by the
# stability check from a convex part a relaxation's new pattern cleared.
quick="-options_file petsc-options/quick-start.opts -fibrils 40 -strain_max 0.4"
# shellcheck disable=SC2086
"$bin" ramp $quick -out "$tmp/quick1" > "$tmp/quick1.log" 2>&1
# shellcheck disable=SC2086
mpi "$bin" ramp $quick -out "$tmp/quick2" > "$tmp/quick2.log" 2>&1
TMP="$tmp" python3 - <<'PY'
import csv, os, re
TMP = os.environ["TMP"]
def check(name, ok, why):
    print("ok " + name if ok else "not ok %s: %s" % (name, why))
def rows(run, name="curve.csv"):
    try:
        return list(csv.DictReader(open(os.path.join(TMP, run, name))))
    except OSError:
        return []
def same_curve(name, one, two, log):
    """The stress of two curves to 1e-8 of its value at every strain."""
    if len(one) < 5 or len(one) != len(two):
        check(name, False, "%d rows against %d: %s" % (len(two), len(one), log[-300:]))
        return False
    scale = max(abs(float(r["stress"])) for r in one)
    worst = max(abs(float(a["stress"]) - float(b["stress"])) / max(abs(float(a["stress"])), 1e-6 * scale) for a, b in zip(one, two))
    check(name, worst < 1e-8, "stresses differ by %.3g of their value" % worst)
    return True
one, two = rows("one"), rows("two")
log = open(os.path.join(TMP, "two.log")).read()
same_curve("distributed_bddc_curve_is_the_one_rank_curve", one, rows("bddc"), open(os.path.join(TMP, "bddc.log")).read())
if not same_curve("distributed_curve_is_the_one_rank_curve", one, two, log):
    check("distributed_lowest_curvature_agrees", False, "no curve")
else:
    pairs = [(float(a["lowest_curvature"]), float(b["lowest_curvature"])) for a, b in zip(one, two) if a["lowest_curvature"] and b["lowest_curvature"]]
    off = [abs(a - b) / max(abs(a), 1e-9) for a, b in pairs]
    check("distributed_lowest_curvature_agrees", len(pairs) >= 4 and max(off) < 1e-5, "%d pairs, worst relative difference %s" % (len(pairs), max(off) if off else "-"))
options = open(os.path.join(TMP, "two", "options.txt")).read() if os.path.exists(os.path.join(TMP, "two", "options.txt")) else ""
left = [f for f in os.listdir(os.path.join(TMP, "two")) if f.endswith(".tmp")] if os.path.isdir(os.path.join(TMP, "two")) else ["no directory"]
closing = re.search(r"ramp completed: .*; peak memory [0-9.e+-]+ GB over 2 ranks\n", log)
check("distributed_files_written_once", "# ranks: 2;" in options and not left and closing is not None and log.count("ramp completed") == 1, "options.txt ranks line %s, left %s, log %s" % ("# ranks: 2;" in options, left, log[-200:]))
def without_seconds(run):
    try:
        lines = open(os.path.join(TMP, run, "curve.csv")).read().splitlines()
    except OSError:
        return None
    column = lines[0].split(",").index("seconds")
    return [",".join(v for i, v in enumerate(line.split(",")) if i != column) for line in lines]
same = without_seconds("two") is not None and without_seconds("two") == without_seconds("again")
check("distributed_same_files_twice", same, "two 2-rank runs' curve.csv differ")
def same_breaks(name, run):
    """The same (avalanche, kind, element) breaks as one rank, as many avalanches, sigma_c to 1e-6."""
    b1, b2 = rows("break1", "breaks.csv"), rows(run, "breaks.csv")
    f1, f2 = rows("break1", "fracture.csv"), rows(run, "fracture.csv")
    a1, a2 = rows("break1", "avalanches.csv"), rows(run, "avalanches.csv")
    key = lambda r: (r["avalanche"], r["kind"], r["element"])
    if not (b1 and f1 and f2 and f1[0]["failed"] == "1"):
        check(name, False, "a run did not fail: %s" % open(os.path.join(TMP, run + ".log")).read()[-300:])
        return
    s1, s2 = float(f1[0]["peak_stress_MPa"]), float(f2[0]["peak_stress_MPa"])
    check(name, [key(r) for r in b1] == [key(r) for r in b2] and len(a1) == len(a2) and abs(s1 - s2) <= 1e-6 * s1,
          "%d breaks against %d, %d avalanches against %d, sigma_c %.10g against %.10g" % (len(b2), len(b1), len(a2), len(a1), s2, s1))
def linear_its(run):
    return sum(int(r["linear_its"]) for r in rows(run))
g1, g2 = linear_its("gamg1"), linear_its("gamg2")
check("distributed_gamg_iterates_as_one_rank", len(rows("gamg2")) == 9 and 0 < g2 <= 1.1 * g1, "CG iterations %d on 2 ranks against %d on one, %d rows" % (g2, g1, len(rows("gamg2"))))
q1, q2 = rows("quick1", "fracture.csv"), rows("quick2", "fracture.csv")
if q1 and q2 and q1[0]["failed"] == "1" and q2[0]["failed"] == "1":
    s1, s2 = float(q1[0]["peak_stress_MPa"]), float(q2[0]["peak_stress_MPa"])
    check("distributed_quick_start_to_failure", abs(s1 - s2) <= 0.01 * s1, "sigma_c %.6g on 2 ranks against %.6g on one" % (s2, s1))
else:
    check("distributed_quick_start_to_failure", False, "a run did not fail: %s" % open(os.path.join(TMP, "quick2.log")).read()[-300:])
same_breaks("distributed_breaks_are_the_one_rank_breaks", "break2")
same_breaks("distributed_bddc_breaks_are_the_one_rank_breaks", "bddc_break")
PY

# On 2 ranks, killed after 15 rows and resumed on 2 ranks: the same files.
run="ramp $net -strain_max 0.4 -strain_step 0.04 -break_link_strain 0.1 -break_disorder uniform -failure_stress_fraction 0.7 -checkpoint_interval 0"
# resumed_same_files NAME DIR [options]: the check on a run in $tmp/DIR.
resumed_same_files() {
  local name=$1 dir=$tmp/$2 why=""
  shift 2
  # shellcheck disable=SC2086
  mpi "$bin" $run "$@" -out "$dir.full" > "$dir.full.log" 2>&1
  # shellcheck disable=SC2086
  interrupt_run "$dir" KILL more_than_15_rows mpi "$bin" $run "$@" -out "$dir"
  [ "$name" = distributed_resume_same_files ] && cp -r "$dir" "$tmp/killed1"
  mpi "$bin" ramp -resume "$dir" > "$dir.resumed.log" 2>&1
  grep -q "the sample failed" "$dir.full.log" || why=" the uninterrupted run did not fail: $(tail -c 200 "$dir.full.log")"
  grep -q "resumed from" "$dir.resumed.log" || why="$why not resumed: $(tail -c 200 "$dir.resumed.log")"
  why="$why$(files_differing "$dir.full" "$dir")"
  if [ -z "$why" ]; then echo "ok $name"; else echo "not ok $name: differs in$why"; fi
}
resumed_same_files distributed_resume_same_files killed
"$bin" ramp -resume "$tmp/killed1" > "$tmp/resumed1.log" 2>&1
if grep -q "warning: the run in .* was on 2 ranks, this one is on 1" "$tmp/resumed1.log"; then echo "ok distributed_resume_elsewhere_warns"; else echo "not ok distributed_resume_elsewhere_warns: $(head -c 300 "$tmp/resumed1.log")"; fi
# shellcheck disable=SC2086
resumed_same_files distributed_bddc_resume_same_files bddc_killed $bddc
resumed_same_files distributed_gamg_resume_same_files gamg_killed -options_file petsc-options/solver-iterative.opts
unit=${FIBRILNET_BUILD:-build}/tests/mpi_distributed
out=$(mpi "$unit" 2>&1)
status=$?
grep -e "^ok " -e "^not ok " <<<"$out"
if [ "$status" -ne 0 ] && ! grep -q "^not ok " <<<"$out"; then echo "not ok distributed_unit_checks: $unit on 2 ranks exited with $status: $(tail -c 300 <<<"$out")"; fi
