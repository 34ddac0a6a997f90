#!/usr/bin/env bash
# A snap-through with a known answer: a shallow two-segment arch whose apex
# a link to the moving grip pushes down (compression). Along the loaded
# branch the arch's stiffness falls to zero at a fold, past which the apex
# must jump to the inverted branch, releasing a finite energy at fixed
# strain. The apex moves along y only (the arch's ends hold x, links to far
# fixed nodes hold z), so the path is that of one unknown, computed here by
# hand (bisection on dE/dy = 0) and set against the ramp: the stresses on
# both branches, the strain of the fold (inside the increment that records
# the one snap), the energy released (to the trapezoid rule's error over
# that increment), the state after the snap (the other branch), no
# increment cut below half the nominal one, and the snapshots before and
# after the snap (-snapshot_snaps).
# Output: "ok NAME" / "not ok NAME: why".
set -u
cd "$(dirname "$0")/../.." || exit 2
command -v python3 > /dev/null || { echo "snap_cli.sh: python3 not found" >&2; exit 2; }
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
BIN=${FIBRILNET:-bin/fibrilnet} TMP="$tmp" python3 - <<'PY'
import csv, math, os, subprocess

BIN, TMP = os.environ["BIN"], os.environ["TMP"]
kf, kl = 294.5, 13.3              # set on the command line
w, h, c, L, nG = 1.0, 0.54, 3.0, 2.0, 3
ox, oy, oz = 1.5, 0.5, 3.5        # the network's offset in its box
box = (3.0, h + L + 1, 7.0)
a = math.hypot(w, h)              # the arch's segments are stress-free at the start
L0, section = L, box[0] * box[2]  # gauge: apex height (highest fixed node) to the moving grip

# Nodes: the arch F1-P-F2 (ends in the fixed grip), Q in the moving grip,
# pairs of far fixed nodes G at z = -+c beside the apex.
nodes = [(-w, 0, 0, 0, 1), (0, h, 0, 0, 0), (w, 0, 0, 0, 1), (0, h + L, 0, 1, 2)]
G = []
for k in range(nG):
    G.append(len(nodes)); nodes.append((0, h, -c, 2 + 2 * k, 1))
    G.append(len(nodes)); nodes.append((0, h, c, 3 + 2 * k, 1))
with open(os.path.join(TMP, "arch.net"), "w") as f:
    f.write("# fibrilnet network 1\nbox %g %g %g\nfibrils %d\nnodes %d\n" % (box + (2 + 2 * nG, len(nodes))))
    for x, y, z, fib, grip in nodes:
        f.write("%.17g %.17g %.17g %d %d\n" % (x + ox, y + oy, z + oz, fib, grip))
    f.write("segments 2\n0 1 %.17g\n1 2 %.17g\n" % (a, a))
    f.write("links %d\n" % (1 + nG))
    f.write("1 3" + " 1 3 %.17g" % L * 4 + "\n")  # four springs apex-grip: 4 k_l
    for k in range(nG):
        f.write("1 %d" % G[2 * k] + (" 1 %d %.17g" % (G[2 * k], c)) * 2 + (" 1 %d %.17g" % (G[2 * k + 1], c)) * 2 + "\n")

# The energy of the apex at height y (over the arch's ends) with the grip
# moved by D, its derivative, and the stress: the grip's force over the section.
def E(y, D):
    return kf * (math.hypot(w, y) - a) ** 2 + 2 * kl * (h + D - y) ** 2 + 2 * nG * kl * (math.hypot(c, y - h) - c) ** 2
def Ey(y, D):
    return 2 * kf * (math.hypot(w, y) - a) * y / math.hypot(w, y) - 4 * kl * (h + D - y) + 4 * nG * kl * (math.hypot(c, y - h) - c) * (y - h) / math.hypot(c, y - h)
def Eyy(y, e=1e-6):
    return (Ey(y + e, 0) - Ey(y - e, 0)) / (2 * e)
def stress(y, D):
    return 4 * kl * (h + D - y) / section
def bisect(f, lo, hi):
    for _ in range(200):
        m = 0.5 * (lo + hi)
        if (f(lo) > 0) == (f(m) > 0): lo = m
        else: hi = m
    return 0.5 * (lo + hi)
# The fold: where the loaded branch's stiffness vanishes (Ey is linear in D).
y_fold = bisect(lambda y: Eyy(y), 0.0, 0.4)
D_fold = Ey(y_fold, 0) / (4 * kl)
strain_fold = D_fold / L0
def upper(D): return bisect(lambda y: Ey(y, D), y_fold, 2 * h)   # the loaded branch, above the fold
def lower(D): return bisect(lambda y: Ey(y, D), -2 * h, -0.1)   # the inverted branch
y_after = lower(D_fold)
released = E(y_fold, D_fold) - E(y_after, D_fold)

failed = 0
def check(name, good, why):
    global failed
    print("ok " + name if good else "not ok %s: %s" % (name, why))
    failed += not good

step = 0.01
out = os.path.join(TMP, "ramp")
run = subprocess.run([BIN, "ramp", "-net", os.path.join(TMP, "arch.net"), "-terms", "stretch,link", "-k_stretch", str(kf), "-link_k", str(kl), "-strain_max", "-0.4", "-strain_step", str(step), "-snapshot_snaps", "-out", out], capture_output=True, text=True)
check("snap_ramp_runs", run.returncode == 0, run.stderr[-300:])
rows = list(csv.DictReader(open(os.path.join(out, "curve.csv")))) if run.returncode == 0 else []
snap_rows = [i for i, r in enumerate(rows) if int(r["snaps"]) > 0]
check("snap_one_snap_recorded", len(snap_rows) == 1 and sum(int(r["snaps"]) for r in rows) == 1, "snaps at rows %s" % snap_rows)
if len(snap_rows) == 1 and snap_rows[0] > 0:
    k = snap_rows[0]
    before, after = rows[k - 1], rows[k]
    e0, e1 = float(before["strain"]), float(after["strain"])
    check("snap_at_the_fold", e1 <= strain_fold < e0, "fold at strain %.6f, snap recorded in (%.6f, %.6f]" % (strain_fold, e0, e1))
    # Branch by branch, the stress of every row against the hand computation.
    worst = 0
    for i, r in enumerate(rows[1:], 1):
        D = float(r["strain"]) * L0
        y = upper(D) if i < k else lower(D)
        worst = max(worst, abs(float(r["stress"]) - stress(y, D)) / max(abs(stress(y, D)), 1e-3))
    check("snap_branches_match_hand_solution", worst < 1e-6, "stress off by %.2e relative" % worst)
    # The energy released: exact up to the trapezoid rule's work over the
    # increment that holds the snap (the stress jumps there).
    s0, s1 = float(before["stress"]), float(after["stress"])
    bound = 0.5 * abs(s1 - s0) * section * L0 * abs(e1 - e0) + 1e-9
    got = float(after["released_energy"])
    check("snap_energy_released", abs(got - released) <= bound, "released %.6g pJ, by hand %.6g pJ (bound %.3g)" % (got, released, bound))
    check("snap_moves_the_apex_only", int(after["moved_nodes"]) == 1, "%s nodes moved" % after["moved_nodes"])
    for side in ("before", "after"):
        path = os.path.join(out, "snap_%04d_%s.vtk" % (k, side))
        check("snap_snapshot_" + side, os.path.exists(path) and open(path).readline().startswith("# vtk DataFile"), path + " missing")
steps = [abs(float(rows[i]["strain"]) - float(rows[i - 1]["strain"])) for i in range(1, len(rows))]
check("snap_increments_not_cut", steps and min(steps[:-1] or steps) >= step / 2, "smallest increment %g of %g" % (min(steps) if steps else 0, step))
check("snap_summary_counts_it", "1 snaps released" in run.stdout, run.stdout[-200:])
PY
