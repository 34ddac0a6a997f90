#!/usr/bin/env bash
# fibrilnet analyze end to end: synthetic curves with known E* and sigma_c
# (E(eps) exactly E0 + (E* - E0)(1 - exp(-eps/eps0)) up to a vertical drop at
# eps_f) give them back; one long file with a sample column, strain in % and
# stress in Pa gives the same numbers; a headerless blank-separated file and
# a ramp's own curve.csv (read through its directory) are read; a curve too
# short for the E(eps) fit is reported, not dropped; the files and the five
# figures are written (and without gnuplot, the data and the script with one
# warning); two runs give identical files; bad files and options fail with one
# line naming FILE:LINE or the option, leaving earlier output untouched.
# Output: "ok NAME" / "not ok NAME: why" per check.
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
[ -x "$bin" ] || { echo "analyze_cli.sh: $bin missing" >&2; exit 2; }
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT

# name E0 E* eps0 eps_f: rows every 0.001 to eps_f, then the drop to 30 % and a tail.
params="s1 50 300 0.02 0.15
s2 40 250 0.03 0.12
s3 60 350 0.025 0.14
s4 45 280 0.02 0.16
s5 55 320 0.015 0.13
s6 50 270 0.02 0.11
s7 40 330 0.03 0.17
s8 50 290 0.02 0.145"
files=""
while read -r name E0 Es e0 ef; do
  awk -v E0="$E0" -v Es="$Es" -v e0="$e0" -v ef="$ef" 'BEGIN {
    print "# synthetic curve: E0 " E0 " MPa, E* " Es " MPa, eps0 " e0; print "strain,stress"
    n = int(ef / 0.001 + 0.5)
    for (j = 0; j <= n; j++) { e = j * 0.001; s = Es * e - (Es - E0) * e0 * (1 - exp(-e / e0)); printf "%.6f,%.12g\n", e, s }
    for (j = 0; j < 15; j++) printf "%.6f,%.12g\n", ef + j * 0.001, 0.3 * s * (1 - j / 30) }' > "$tmp/$name.csv"
  awk -v E0="$E0" -v Es="$Es" -v e0="$e0" -v ef="$ef" -v name="$name" 'BEGIN { n = int(ef / 0.001 + 0.5); e = n * 0.001
    printf "%s %s %.12g %s %s\n", name, Es, Es * e - (Es - E0) * e0 * (1 - exp(-e / e0)), E0, e0 }' >> "$tmp/known.txt"
  files="$files${files:+,}$tmp/$name.csv"
done <<< "$params"

if "$bin" analyze -curves "$files" -out "$tmp/a" -stats_plots 0 > "$tmp/log" 2> "$tmp/err"; then echo "ok analyze_runs"; else echo "not ok analyze_runs: $(head -c 300 "$tmp/err")"; fi
if grep -q '^s1 ' "$tmp/log" && grep -q '^average ' "$tmp/log" && grep -q 'Weibull fit of sigma_c' "$tmp/log" && grep -q 'Pearson r' "$tmp/log"; then echo "ok analyze_prints_table"; else echo "not ok analyze_prints_table: $(head -c 300 "$tmp/log")"; fi
[ -s "$tmp/err" ] && echo "not ok analyze_quiet_on_good_input: $(head -c 300 "$tmp/err")" || echo "ok analyze_quiet_on_good_input"

# samples.csv: sample,points,peak_strain,sigma_c,E_star,... against the known values.
check_known() { # NAME DIR
  awk -F, -v name="$1" 'NR == FNR { Es[$1] = $2; sc[$1] = $3; E0[$1] = $4; e0[$1] = $5; next }
    FNR == 1 { next }
    { n++; d = $5 / Es[$1] - 1; if (d < 0) d = -d; if (d > worst) worst = d
      d = $4 / sc[$1] - 1; if (d < 0) d = -d; if (d > worst_s) worst_s = d
      d = $7 / E0[$1] - 1; if (d < 0) d = -d; if (d > worst_0) worst_0 = d
      d = $9 / e0[$1] - 1; if (d < 0) d = -d; if (d > worst_e) worst_e = d
      if ($16 != "ok") bad = bad " " $1 ":" $16 }
    END { if (n == 8 && worst < 1e-4 && worst_s < 1e-9 && worst_0 < 0.01 && worst_e < 0.01 && bad == "") print "ok " name
          else printf "not ok %s: %d rows, worst relative error E* %g, sigma_c %g, E0 %g, eps0 %g;%s\n", name, n, worst, worst_s, worst_0, worst_e, bad }' \
    FS=" " "$tmp/known.txt" FS="," "$2/samples.csv"
}
check_known analyze_recovers_E_star_sigma_c "$tmp/a"

# summary.csv: a unit on every row; the Weibull intervals around the estimate.
if awk -F, 'NR == 1 { if ($0 != "quantity,value,standard_error,ci_low,ci_high,unit,n,method") bad = 1; next } $6 == "" { bad = 1 } END { exit bad }' "$tmp/a/summary.csv"; then echo "ok analyze_summary_has_units"; else echo "not ok analyze_summary_has_units: $(head -3 "$tmp/a/summary.csv")"; fi
if awk -F, '$1 == "weibull_shape" || $1 == "weibull_scale" { n++; if (!($4 < $2 && $2 < $5)) bad = 1 } $1 == "E_star_mean" { if ($2 < 298.74 || $2 > 298.76) bad = 1; n++ } END { exit !(n == 3 && !bad) }' "$tmp/a/summary.csv"; then echo "ok analyze_summary_values"
else echo "not ok analyze_summary_values: $(grep -E '^(weibull_shape|weibull_scale|E_star_mean),' "$tmp/a/summary.csv" | tr '\n' '|')"; fi

# The same curves as one long file: sample column, ';', strain in %, stress in Pa, a unit in each header name.
{
  echo "# exported by a tensile tester"
  echo "Specimen;Strain (%);Stress [Pa]"
  for f in "$tmp"/s?.csv; do name=$(basename "$f" .csv); awk -F, -v name="$name" '/^[0-9]/ { printf "%s;%.6f;%.12g\n", name, $1 * 100, $2 * 1e6 }' "$f"; done
} > "$tmp/long.txt"
if "$bin" analyze -curves "$tmp/long.txt" -sample_column specimen -strain_unit percent -stress_unit Pa -out "$tmp/long" -stats_plots 0 > /dev/null 2> "$tmp/err"; then
  check_known analyze_long_file_percent_pa "$tmp/long"
  if awk -F, 'NR == FNR { for (i = 3; i <= 9; i += (i < 5 ? 1 : 2)) v[FNR, i] = $i; next } FNR > 1 { for (i = 3; i <= 9; i += (i < 5 ? 1 : 2)) { d = $i - v[FNR, i]; if (d < 0) d = -d; s = v[FNR, i] < 0 ? -v[FNR, i] : v[FNR, i]; if (d > 1e-7 * s + 1e-12) bad = 1 } } END { exit bad }' "$tmp/a/samples.csv" "$tmp/long/samples.csv"
  then echo "ok analyze_long_file_same_as_files"; else echo "not ok analyze_long_file_same_as_files: $(diff "$tmp/a/samples.csv" "$tmp/long/samples.csv" | head -4 | tr '\n' '|')"; fi
else echo "not ok analyze_long_file_percent_pa: $(head -c 300 "$tmp/err")"; echo "not ok analyze_long_file_same_as_files: no run"; fi
# Strain in % read as a fraction: a warning names -strain_unit.
"$bin" analyze -curves "$tmp/long.txt" -sample_column specimen -stress_unit Pa -out "$tmp/wrong" -stats_plots 0 > /dev/null 2> "$tmp/err"
if grep -q -- '-strain_unit percent' "$tmp/err"; then echo "ok analyze_warns_about_percent"; else echo "not ok analyze_warns_about_percent: $(head -c 300 "$tmp/err")"; fi

# No header, blank-separated: columns 1 and 2.
awk -F, '/^[0-9]/ { print $1 "  " $2 }' "$tmp/s1.csv" > "$tmp/plain.dat"
if "$bin" analyze -curves "$tmp/plain.dat" -out "$tmp/plain" -stats_plots 0 > /dev/null 2> "$tmp/err" && awk -F, 'NR == 2 { exit !($1 == "plain" && $5 > 299.97 && $5 < 300.03) }' "$tmp/plain/samples.csv"; then echo "ok analyze_headerless_blank_separated"
else echo "not ok analyze_headerless_blank_separated: $(head -c 300 "$tmp/err") $(sed -n 2p "$tmp/plain/samples.csv" 2>&1)"; fi

# A curve of four points: sigma_c kept, E(eps) fit reported as not possible.
printf 'strain,stress\n0,0\n0.05,12\n0.1,20\n0.11,3\n' > "$tmp/short.csv"
"$bin" analyze -curves "$files,$tmp/short.csv" -out "$tmp/short" -stats_plots 0 > "$tmp/log" 2> "$tmp/err"
status=$?
if [ "$status" -eq 0 ] && grep -q 'short.*not possible' "$tmp/err" && grep -q '^short,4,0.1,20,.*too_few_points' "$tmp/short/samples.csv" && grep -q '^short:.*not possible' <(sed 's/^ *//' "$tmp/log") && awk -F, '$1 == "samples_with_E_star" { exit $2 != 8 } $1 == "sigma_c_mean" { exit $7 != 9 }' "$tmp/short/summary.csv"
then echo "ok analyze_reports_short_curve"; else echo "not ok analyze_reports_short_curve: status $status; $(head -c 200 "$tmp/err"); $(grep '^short' "$tmp/short/samples.csv")"; fi

# fibrilnet's own output: ramp DIR/curve.csv read through the directory.
if "$bin" generate -fibrils 70 -nodes_per_fibril 11 -box 1.6,3,1.6 -grip_width 0.3 -net_out "$tmp/net.txt" > /dev/null 2>&1 &&
   "$bin" ramp -net "$tmp/net.txt" -out "$tmp/run1" -strain_max 0.05 -strain_step 0.005 > /dev/null 2>&1; then
  if "$bin" analyze -curves "$tmp/run1" -out "$tmp/ramp" -stats_plots 0 > /dev/null 2> "$tmp/err"; then
    peak=$(awk -F, 'NR > 1 && (NR == 2 || $2 > m) { m = $2 } END { printf "%.6g", m }' "$tmp/run1/curve.csv")
    got=$(awk -F, 'NR == 2 { printf "%s %.6g %s %s", $1, $4, ($5 > 0 ? "E*>0" : "E*=" $5), $16 }' "$tmp/ramp/samples.csv")
    if [ "$got" = "run1 $peak E*>0 ok" ]; then echo "ok analyze_reads_ramp_curve"; else echo "not ok analyze_reads_ramp_curve: got \"$got\", want \"run1 $peak E*>0 ok\""; fi
  else echo "not ok analyze_reads_ramp_curve: $(head -c 300 "$tmp/err")"; fi
else echo "not ok analyze_reads_ramp_curve: generate or ramp failed"; fi

# Figures and files; then without gnuplot: one warning, data and script, no figure.
figures="curves.png modulus.png cdf.png weibull.png sigma_c_vs_E_star.png"
data="summary.csv samples.csv average.csv modulus_samples.csv curves.csv ecdf_E_star.csv ecdf_sigma_c.csv weibull.csv weibull_fit.csv plots.gp"
if command -v gnuplot > /dev/null 2>&1; then
  "$bin" analyze -curves "$files" -out "$tmp/plots" > /dev/null 2> "$tmp/err"
  missing=""
  for f in $figures; do head -c 8 "$tmp/plots/$f" 2>/dev/null | grep -q 'PNG' || missing="$missing $f"; done
  if [ -z "$missing" ] && [ ! -s "$tmp/err" ]; then echo "ok analyze_writes_figures"; else echo "not ok analyze_writes_figures: missing$missing; $(head -c 300 "$tmp/err")"; fi
else echo "ok analyze_writes_figures # skip: gnuplot not installed"; fi
"$bin" analyze -curves "$files" -out "$tmp/nognuplot" -stats_gnuplot /nonexistent/gnuplot > /dev/null 2> "$tmp/err"
status=$?
missing=""
for f in $data; do [ -s "$tmp/nognuplot/$f" ] || missing="$missing $f"; done
pngs=$(ls "$tmp/nognuplot" | grep -c '\.png$')
if [ "$status" -eq 0 ] && [ -z "$missing" ] && [ "$pngs" -eq 0 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q 'gnuplot.*not found' "$tmp/err"; then echo "ok analyze_without_gnuplot"
else echo "not ok analyze_without_gnuplot: status $status, missing$missing, $pngs PNG, stderr: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi

# Deterministic: a second run writes the same files byte for byte.
"$bin" analyze -curves "$files" -out "$tmp/again" -stats_plots 0 > /dev/null 2>&1
same=1
for f in $data; do cmp -s "$tmp/a/$f" "$tmp/again/$f" || { same=0; echo "not ok analyze_deterministic: $f differs"; }; done
[ "$same" -eq 1 ] && echo "ok analyze_deterministic"

# Bad input: one line on stderr naming FILE:LINE (or the option), a non-zero exit, earlier output untouched.
cp "$tmp/a/summary.csv" "$tmp/summary.before"
expect_error() { # NAME FILE PATTERN CONTENT [OPTIONS...]: PATTERN a literal, @ standing for the file's path
  local name=$1 bad="$tmp/$2.csv" pattern=${3//@/$tmp/$2.csv} content=$4
  shift 4
  printf '%b' "$content" > "$bad"
  if "$bin" analyze -curves "$bad" -out "$tmp/a" -stats_plots 0 "$@" > /dev/null 2> "$tmp/err"; then echo "not ok $name: accepted"
  elif [ "$(wc -l < "$tmp/err")" -ne 1 ]; then echo "not ok $name: $(wc -l < "$tmp/err") lines on stderr: $(head -c 300 "$tmp/err" | tr '\n' '|')"
  elif ! grep -qF -- "$pattern" "$tmp/err"; then echo "not ok $name: message lacks \"$pattern\": $(cat "$tmp/err")"
  elif ! cmp -s "$tmp/a/summary.csv" "$tmp/summary.before"; then echo "not ok $name: earlier output changed"
  else echo "ok $name"; fi
}
expect_error analyze_bad_number       number     '@:4: expected a number for the stress (column 2), found "12.5x"' 'strain,stress\n0,0\n0.01,3\n0.02,12.5x\n'
expect_error analyze_missing_column   missing    '@:3: 1 field, expected at least 2'                               'strain,stress\n0,0\n0.01\n'
expect_error analyze_nan              nan        '@:4: the stress is nan, expected a finite number'                '# comment\nstrain,stress\n0,0\n0.01,nan\n'
expect_error analyze_inf_strain       inf        '@:2: the strain is inf, expected a finite number'                'strain,stress\ninf,0\n'
expect_error analyze_strain_decreases decreasing "@:5: strain 0.01 is below the previous row's 0.02 (line 4)"      'strain,stress\n0,0\n0.01,1\n0.02,2\n0.01,3\n'
expect_error analyze_no_such_column   columns    '@:1: no column "stress" in the header'                           'eps,sigma\n0,0\n0.01,1\n' -strain_column eps
expect_error analyze_no_data          empty      '@: no data rows'                                                 '# nothing\n\nstrain,stress\n'
expect_error analyze_no_sample_column sample     '@:1: no column "specimen" in the header'                         'strain,stress\n0,0\n' -sample_column specimen
expect_error analyze_bad_strain_unit  unit       'permille for -strain_unit'                                       'strain,stress\n0,0\n' -strain_unit permille
expect_error analyze_bad_confidence   confidence '-stats_confidence 2'                                             'strain,stress\n0,0\n' -stats_confidence 2
# Found by make fuzz (tests/fuzz/): a column number past INT_MAX (undefined
# in atoi()), a column name longer than its array (cut without a word), a NUL byte.
expect_error analyze_column_overflow  overflow   '-strain_column 99999999999: columns are numbered from 1 to'      'strain,stress\n0,0\n' -strain_column 99999999999
expect_error analyze_long_column_name long       '-stress_column: a name of 70 characters, expected at most 63'   'strain,stress\n0,0\n' -stress_column "$(printf 'x%.0s' $(seq 70))"
expect_error analyze_nul_byte         nul        '@:3: a NUL byte in the line'                                     'strain,stress\n0,0\n0.01,1\0\n'
if "$bin" analyze -curves "$tmp/nonexistent.csv" -out "$tmp/a" > /dev/null 2> "$tmp/err"; then echo "not ok analyze_missing_file: accepted"
elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "Cannot open curve file $tmp/nonexistent.csv" "$tmp/err"; then echo "ok analyze_missing_file"; else echo "not ok analyze_missing_file: $(cat "$tmp/err")"; fi
if "$bin" analyze -out "$tmp/a" > /dev/null 2> "$tmp/err"; then echo "not ok analyze_needs_curves: accepted"
elif grep -q -- '-curves' "$tmp/err"; then echo "ok analyze_needs_curves"; else echo "not ok analyze_needs_curves: $(cat "$tmp/err")"; fi
if "$bin" analyze -help > "$tmp/help" 2>&1 && grep -q -- '-curves' "$tmp/help" && grep -q -- '-stats_strain_bin' "$tmp/help" && grep -q -- '-stress_unit' "$tmp/help"; then echo "ok analyze_help"; else echo "not ok analyze_help: $(head -c 300 "$tmp/help")"; fi
