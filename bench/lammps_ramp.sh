#!/usr/bin/env bash
# fibrilnet's strain ramp against LAMMPS's minimisers (cg, fire) on the same
# network at the same strains, in one run: stress, the force norm reached and
# seconds per increment. Default: the paper's 750-fibril scene, 0 to 2 % in
# 0.5 % increments.
#
# fibrilnet runs one ramp (each increment continues from the previous
# equilibrium, to |g|/g0 <= 1e-8). LAMMPS minimises each strain separately,
# starting from the affine-displaced *initial* network (the exported
# in.minimize), with maxiter 10000, maxeval 100000, ftol 1e-8, etol 0; its time
# per increment is the wall time of the lmp run less that of an in.energy run
# (read_data + run 0) on the same data, i.e. less the start-up and read cost.
# in.minimize sets no time step, and FIRE integrates with units lj's default
# (0.005 s, which blows the network apart), so fire runs a copy of in.minimize
# with `timestep` set to in.dynamics's dt (the step at which the exported node
# mass turns the stiffest mode by ~1 radian). lmp runs with OMP_NUM_THREADS=1
# (fibrilnet is single-threaded too).
#
# Usage: bench/lammps_ramp.sh [fibrilnet options]
#   extra options go to generate, ramp and export (material options must
#   reach all three), e.g. -options_file petsc-options/paper-1500.opts, or
#   -fibrils 200 -box 7.5,8,3.75 for a quick run.
# Environment: STRAINS="0.005 0.01 0.015 0.02" (increasing, > 0; fibrilnet
#   ramps to the last with its smallest gap as step), KEEP=1 keeps the
#   working directory.
set -eu
cd "$(dirname "$0")/.."
if ! command -v lmp > /dev/null 2>&1; then
    echo "lammps_ramp: lmp not found; nothing to compare (install Debian's lammps)"
    exit 0
fi
make -s bin/fibrilnet
strains=${STRAINS:-"0.005 0.01 0.015 0.02"}
read -r -a S <<< "$strains"
[ "${#S[@]}" -gt 0 ] || { echo "lammps_ramp: STRAINS is empty" >&2; exit 1; }
# ramp end and step from the strain list
read -r smax sstep <<< "$(printf '%s\n' "${S[@]}" | awk '
    { if ($1 <= prev) { print "bad"; exit } g = $1 - prev; if (NR == 1 || g < m) m = g; prev = $1 }
    END { printf "%.12g %.12g\n", prev, m }')"
[ "$smax" != bad ] || { echo "lammps_ramp: STRAINS must be positive and increasing: $strains" >&2; exit 1; }

tmp=$(mktemp -d)
if [ "${KEEP:-0}" = 1 ]; then echo "working directory $tmp (kept)"; else trap 'rm -rf "$tmp"' EXIT; fi
opts=(-options_file petsc-options/paper-750.opts "$@")
now() { date +%s.%N; }
t_script=$(now)

bin/fibrilnet generate "${opts[@]}" -net_out "$tmp/net.txt" > "$tmp/generate.log" 2>&1 ||
    { cat "$tmp/generate.log" >&2; exit 1; }
grep -E "^(box|grips)" "$tmp/generate.log" || true

echo "fibrilnet ramp to $smax in steps of $sstep ..."
ramp_rc=0
bin/fibrilnet ramp "${opts[@]}" -fracture false -net "$tmp/net.txt" -strain_max "$smax" -strain_step "$sstep" \
    -strain_step_max "$sstep" -out "$tmp/fn" > "$tmp/ramp.log" 2>&1 || ramp_rc=$?
grep -E "ramp (completed|stopped)|^fibrilnet:" "$tmp/ramp.log" | grep -v warning || true
[ -f "$tmp/fn/curve.csv" ] || { cat "$tmp/ramp.log" >&2; exit 1; }

bin/fibrilnet export "${opts[@]}" -net "$tmp/net.txt" -out "$tmp/lmp" > "$tmp/export.log" 2>&1 ||
    { cat "$tmp/export.log" >&2; exit 1; }
grep "^wrote" "$tmp/export.log" | sed "s|$tmp/lmp/||g" || true
dt=$(awk '$1 == "variable" && $2 == "dt" && $3 == "index" { print $4; exit }' "$tmp/lmp/in.dynamics")
[ -n "$dt" ] || { echo "lammps_ramp: no dt in in.dynamics" >&2; exit 1; }
sed "/^min_style/i timestep        $dt" "$tmp/lmp/in.minimize" > "$tmp/lmp/in.minimize_fire"

# lmp_run NAME ARGS...: runs lmp in $tmp/lmp, output to NAME.out, wall seconds to NAME.time
lmp_run() {
    local name=$1 t0 t1 rc=0
    shift
    t0=$(now)
    (cd "$tmp/lmp" && OMP_NUM_THREADS=1 lmp -log none "$@" > "$name.out" 2>&1) || rc=$?
    t1=$(now)
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", b - a }' > "$tmp/lmp/$name.time"
    return $rc
}
val() { awk -v k="$2" '$1 == "lammps" && $2 == k { print $3 }' "$tmp/lmp/$1.out" | tail -n 1; }

# start-up cost: read_data, set-up and run 0 (the faster of two runs)
lmp_run energy1 -in in.energy && lmp_run energy2 -in in.energy ||
    { tail -n 20 "$tmp/lmp/energy1.out" "$tmp/lmp/energy2.out" >&2; exit 1; }
t_start=$(cat "$tmp/lmp/energy1.time" "$tmp/lmp/energy2.time" | sort -g | head -n 1)
echo "LAMMPS start-up (in.energy: read_data + run 0): $t_start s, subtracted from every minimisation"

for m in cg fire; do
    input=in.minimize
    [ "$m" = fire ] && input=in.minimize_fire
    for s in "${S[@]}"; do
        name="min_${m}_$s"
        if lmp_run "$name" -in "$input" -var strain "$s" -var min_style "$m" \
            -var maxiter 10000 -var maxeval 100000 -var etol 0.0 -var ftol 1e-8; then
            out="$tmp/lmp/$name.out"
            stop=$(sed -n 's/^ *Stopping criterion = //p' "$out" | tail -n 1)
            its=$(sed -n 's/^ *Iterations, force evaluations = //p' "$out" | tail -n 1)
            loop=$(awk '/^Loop time of/ { t = $4 } END { print t }' "$out")
            printf "  lammps %-4s strain %-6s pe %.10g pJ  fnorm %.4g uN  stress %.6g MPa  %s its/evals %s  loop %s s  wall %s s\n" \
                "$m" "$s" "$(val "$name" pe)" "$(val "$name" fnorm)" "$(val "$name" stress)" \
                "$stop;" "$its" "$loop" "$(cat "$tmp/lmp/$name.time")"
        else
            echo "  lammps $m strain $s FAILED: $(grep -m1 ERROR "$tmp/lmp/$name.out" || tail -n 1 "$tmp/lmp/$name.out")"
            rm -f "$tmp/lmp/$name.out"
        fi
    done
done
t_total=$(awk -v a="$t_script" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }')

# the table: one row per strain; fibrilnet from curve.csv (stress col 2, total
# energy col 7, |g| col 12, seconds col 14), LAMMPS from the runs above
{
    for s in "${S[@]}"; do
        line="$s"
        for m in cg fire; do
            f="$tmp/lmp/min_${m}_$s.out"
            if [ -f "$f" ]; then
                line="$line $(val "min_${m}_$s" stress) $(val "min_${m}_$s" fnorm) $(val "min_${m}_$s" pe)"
                line="$line $(awk -v a="$(cat "$tmp/lmp/min_${m}_$s.time")" -v b="$t_start" 'BEGIN { printf "%.3f", a - b }')"
            else
                line="$line - - - -"
            fi
        done
        echo "$line"
    done
} > "$tmp/lammps.txt"

echo
echo "fibrilnet: one ramp, each increment from the previous equilibrium (secant predictor) to |g|/g0 <= 1e-8;"
echo "  s = that increment's seconds (differences of curve.csv's column 14)."
echo "LAMMPS: each strain minimised on its own from the affine-displaced INITIAL network (in.minimize),"
echo "  maxiter 10000, maxeval 100000, ftol 1e-8, etol 0; s = lmp wall time - in.energy wall time ($t_start s);"
echo "  fnorm = force norm over the free nodes (grips held), like fibrilnet's |g|. fire: timestep $dt s."
awk -v curve="$tmp/fn/curve.csv" -v ramp_rc="$ramp_rc" '
    BEGIN {
        FS = ","
        while ((getline l < curve) > 0) {
            if (l ~ /^strain/) continue
            split(l, c, ","); n++; cs[n] = c[1]; cst[n] = c[2]; ce[n] = c[7]; cg[n] = c[12]; ct[n] = c[14]
        }
        FS = " "
        printf "%-7s | %-30s | %-30s | %-30s\n", "", "fibrilnet (continued)", "LAMMPS cg (affine initial)", "LAMMPS fire (affine initial)"
        printf "%-7s | %10s %10s %8s | %10s %10s %8s | %10s %10s %8s\n", "strain", "stress MPa", "|g| uN", "s", \
            "stress MPa", "fnorm uN", "s", "stress MPa", "fnorm uN", "s"
        prev_t = (n > 0 && cs[1] + 0 == 0) ? ct[1] : 0
    }
    function fmt(x, f) { return (x == "-" || x == "") ? "-" : sprintf(f, x) }
    {
        s = $1; found = 0
        for (i = 1; i <= n; i++) if (cs[i] - s < 1e-12 && s - cs[i] < 1e-12) { found = i; break }
        if (found) { fst = cst[found]; fg = cg[found]; ft = ct[found] - prev_t; prev_t = ct[found]; fe = ce[found] }
        else { fst = "-"; fg = "-"; ft = "-"; fe = "-" }
        printf "%-7s | %10s %10s %8s | %10s %10s %8s | %10s %10s %8s\n", s, \
            fmt(fst, "%.5f"), fmt(fg, "%.3g"), fmt(ft, "%.2f"), \
            fmt($2, "%.5f"), fmt($3, "%.3g"), fmt($5, "%.2f"), \
            fmt($6, "%.5f"), fmt($7, "%.3g"), fmt($9, "%.2f")
        if (found) {
            for (k = 0; k < 2; k++) {
                st = $(2 + 4 * k); fn = $(3 + 4 * k); pe = $(4 + 4 * k); t = $(5 + 4 * k)
                if (st == "-") continue
                tl[k] += t; tf[k] += ft; lr[k] += log(fn / (fg > 0 ? fg : 1e-300)); nr[k]++
                d = (st - fst) / fst; if (d < 0) d = -d; if (d > dmax[k]) dmax[k] = d
                de = (pe - fe) / fe; if (de > demax[k] || nr[k] == 1) demax[k] = de
            }
        }
    }
    END {
        if (ramp_rc != 0) print "fibrilnet ramp stopped early (exit " ramp_rc "); missing strains shown as -"
        name[0] = "cg"; name[1] = "fire"
        for (k = 0; k < 2; k++) if (nr[k])
            printf "LAMMPS %s vs fibrilnet: largest |stress difference| %.2g %%, largest (pe - E)/E %.2g (>0: LAMMPS higher)\n", \
                name[k], 100 * dmax[k], demax[k]
        line = "ratios:"
        for (k = 0; k < 2; k++) if (nr[k])
            line = line sprintf("  %s: time/fibrilnet %.3g (sums over %d increments), fnorm/|g| %.3g (geometric mean)", \
                name[k], tf[k] > 0 ? tl[k] / tf[k] : 0, nr[k], exp(lr[k] / nr[k]))
        print line
    }' "$tmp/lammps.txt"
echo "(whole script: $t_total s wall)"
