#!/usr/bin/env bash
# End-to-end test of `fibrilnet export` against LAMMPS (the paper's engine).
#
# Generates a small network, displaces it (random jitter and a few pairs of
# nodes of different fibrils pulled into the repulsion's range), exports it and
# compares LAMMPS's energy (in.energy: pe, ebond, eangle, evdwl) with
# `fibrilnet energy` term by term to a relative 1e-8, for -repulsion wca and
# -repulsion cut. Then runs in.minimize (a few iterations at strain 0.01) and
# in.dynamics (a few hundred steps) on the undisplaced network, checking only
# that they run and report finite numbers.
# FIBRILNET=PATH runs another binary instead of bin/fibrilnet.
#
# Output: one line per check, "ok NAME" or "not ok NAME: DETAIL". Exit status
# is 0 whenever the test ran (failed checks included); non-zero only if it
# could not run at all.
set -u
if ! command -v lmp >/dev/null 2>&1; then
  echo "ok lammps_energy # skip: lmp not installed"
  exit 0
fi
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
cd "$root" || exit 2
command -v python3 >/dev/null || { echo "lammps_energy.sh: python3 not found" >&2; exit 2; }
bin=${FIBRILNET:-$root/bin/fibrilnet}
[ -x "$bin" ] || { echo "lammps_energy.sh: $bin not found or not executable (run make)" >&2; exit 2; }
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT

if ! "$bin" generate -fibrils 20 -box 7.5,10,3.75 -seed 5 -net_out "$tmp/net.txt" >"$tmp/generate.log" 2>&1; then
  echo "lammps_energy.sh: fibrilnet generate failed: $(tail -n 1 "$tmp/generate.log")" >&2
  exit 2
fi

# A displaced copy: jitter of 5 nm, then the five closest pairs of nodes of
# different fibrils set to 0.070-0.082 um apart (three inside sigma, so both
# repulsion forms see contacts).
python3 - "$tmp/net.txt" "$tmp/net2.txt" <<'PY' || { echo "lammps_energy.sh: cannot displace the network" >&2; exit 2; }
import math, random, sys
lines = open(sys.argv[1]).read().split("\n")
rng = random.Random(11)
at = next(k for k, l in enumerate(lines) if l.split()[:1] == ["nodes"])
n, rows, x, fib = int(lines[at].split()[1]), [], [], []
for k in range(at + 1, len(lines)):
    if len(rows) == n:
        break
    if lines[k].strip() and not lines[k].startswith("#"):
        t = lines[k].split()
        rows.append((k, t[3:]))
        x.append([float(c) + rng.gauss(0, 0.005) for c in t[:3]])
        fib.append(t[3])
cells = {}
for a, p in enumerate(x):
    cells.setdefault(tuple(int(c // 0.3) for c in p), []).append(a)
pairs = []
for (cx, cy, cz), members in cells.items():
    near = [b for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1) for b in cells.get((cx + dx, cy + dy, cz + dz), [])]
    pairs += [(math.dist(x[a], x[b]), a, b) for a in members for b in near if b > a and fib[a] != fib[b]]
used, targets = set(), [0.070, 0.0725, 0.074, 0.078, 0.082]
for r, a, b in sorted(pairs):
    if not targets:
        break
    if a in used or b in used:
        continue
    used.update((a, b))
    t = targets.pop(0)
    for c in range(3):
        mid, half = (x[a][c] + x[b][c]) / 2, (x[b][c] - x[a][c]) / 2 * t / r
        x[a][c], x[b][c] = mid - half, mid + half
if targets:
    sys.exit("fewer than five candidate pairs")
for (k, rest), p in zip(rows, x):
    lines[k] = " ".join(["%.17g" % c for c in p] + rest)
open(sys.argv[2], "w").write("\n".join(lines))
PY

# ok/not ok for |a - b| <= 1e-8 max(|a|, |b|); a missing number fails.
compare() { # name label_a a label_b b
  python3 - "$@" <<'PY'
import math, sys
name, la, a, lb, b = sys.argv[1:6]
try:
    x, y = float(a), float(b)
except ValueError:
    print("not ok %s: %s '%s', %s '%s' (not both numbers)" % (name, la, a, lb, b))
    sys.exit(0)
if math.isfinite(x) and math.isfinite(y) and abs(x - y) <= 1e-8 * max(abs(x), abs(y)):
    print("ok %s" % name)
else:
    print("not ok %s: %s %.17g, %s %.17g (rel diff %.3g)" % (name, la, x, lb, y, abs(x - y) / max(abs(x), abs(y), 1e-300)))
PY
}
value() { # file word1 word2: the third field of the line starting "word1 word2"
  awk -v a="$2" -v b="$3" '$1 == a && $2 == b { v = $3 } END { print v }' "$1"
}
last_line() { tail -n 1 "$1" | cut -c1-200; }
why() { # the message of a failed fibrilnet run: PETSc's error text, else the last line
  local m
  m=$(grep 'PETSC ERROR: [^-]' "$1" | head -n 2 | sed 's/.*PETSC ERROR: //' | paste -sd ' ' -)
  [ -n "$m" ] && echo "$m" | cut -c1-200 || last_line "$1"
}

for form in wca cut; do
  name=lammps_energy_$form
  dir=$tmp/lmp_$form
  if ! "$bin" export -net "$tmp/net2.txt" -repulsion "$form" -out "$dir" >"$tmp/export_$form.log" 2>&1; then
    echo "not ok ${name}_export: fibrilnet export -repulsion $form failed: $(why "$tmp/export_$form.log")"
    continue
  fi
  if ! "$bin" energy -net "$tmp/net2.txt" -repulsion "$form" >"$tmp/energy_$form.out" 2>&1; then
    echo "not ok ${name}_fibrilnet: fibrilnet energy -repulsion $form failed: $(why "$tmp/energy_$form.out")"
    continue
  fi
  if ! (cd "$dir" && lmp -in in.energy -log log.energy) >"$tmp/lammps_$form.out" 2>&1; then
    echo "not ok ${name}_lammps: lmp -in in.energy failed: $(grep -m1 ERROR "$tmp/lammps_$form.out" || last_line "$tmp/lammps_$form.out")"
    continue
  fi
  f=$tmp/energy_$form.out
  l=$tmp/lammps_$form.out
  stretch=$(value "$f" energy stretch)
  link=$(value "$f" energy link)
  bond=$(python3 -c "import sys; print(repr(float(sys.argv[1]) + float(sys.argv[2])))" "$stretch" "$link" 2>/dev/null)
  compare "${name}_total" lammps_pe "$(value "$l" lammps pe)" fibrilnet_total "$(value "$f" energy total)"
  compare "${name}_bond" lammps_ebond "$(value "$l" lammps ebond)" fibrilnet_stretch+link "$bond"
  compare "${name}_bend" lammps_eangle "$(value "$l" lammps eangle)" fibrilnet_bend "$(value "$f" energy bend)"
  repulsion=$(value "$f" energy repulsion)
  if python3 -c "import sys; sys.exit(not float(sys.argv[1]) > 0)" "$repulsion" 2>/dev/null; then
    compare "${name}_repulsion" lammps_evdwl "$(value "$l" lammps evdwl)" fibrilnet_repulsion "$repulsion"
  else
    echo "not ok ${name}_repulsion: fibrilnet repulsion '$repulsion', lammps evdwl '$(value "$l" lammps evdwl)': the displaced network should have contacts"
  fi
done

# The loading scripts, on the undisplaced (stress-free) network: do they run?
dir=$tmp/lmp_load
finite() { python3 -c "import math, sys; sys.exit(not all(math.isfinite(float(v)) for v in sys.argv[1:]))" "$@" 2>/dev/null; }
if ! "$bin" export -net "$tmp/net.txt" -out "$dir" >"$tmp/export_load.log" 2>&1; then
  echo "not ok lammps_minimize: fibrilnet export failed: $(why "$tmp/export_load.log")"
  echo "not ok lammps_dynamics: fibrilnet export failed"
else
  out=$tmp/minimize.out
  if ! (cd "$dir" && lmp -in in.minimize -log log.minimize -var strain 0.01 -var maxiter 20 -var maxeval 200) >"$out" 2>&1; then
    echo "not ok lammps_minimize: lmp -in in.minimize failed: $(grep -m1 ERROR "$out" || last_line "$out")"
  else
    pe=$(value "$out" lammps pe) fnorm=$(value "$out" lammps fnorm) stress=$(value "$out" lammps stress)
    if finite "$pe" "$fnorm" "$stress" && python3 -c "import sys; sys.exit(not float(sys.argv[1]) > 0)" "$pe"; then
      echo "ok lammps_minimize"
    else
      echo "not ok lammps_minimize: at strain 0.01 pe '$pe' pJ (expected > 0), fnorm '$fnorm' uN, stress '$stress' MPa"
    fi
  fi
  out=$tmp/dynamics.out
  if ! (cd "$dir" && lmp -in in.dynamics -log log.dynamics -var steps 300 -var every 100) >"$out" 2>&1; then
    echo "not ok lammps_dynamics: lmp -in in.dynamics failed: $(grep -m1 ERROR "$out" || last_line "$out")"
  else
    strain=$(value "$out" lammps strain) stress=$(value "$out" lammps stress) pe=$(value "$out" lammps pe) ke=$(value "$out" lammps ke)
    rows=$(grep -c . "$dir/curve.csv" 2>/dev/null)
    if finite "$strain" "$stress" "$pe" "$ke" && [ "${rows:-0}" -ge 4 ]; then
      echo "ok lammps_dynamics"
    else
      echo "not ok lammps_dynamics: after 300 steps strain '$strain', stress '$stress' MPa, pe '$pe' pJ, ke '$ke' pJ, curve.csv ${rows:-no} lines (expected 4)"
    fi
  fi
fi
exit 0
