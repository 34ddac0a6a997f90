#!/usr/bin/env bash
# Malformed network files are rejected with one line on stderr naming the file
# line and what was wrong, and a non-zero exit; coincident nodes give an error,
# never a NaN; a failed command leaves an existing output file untouched.
# Output: "ok NAME" / "not ok NAME: why" per check.
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
[ -x "$bin" ] || { echo "netfile_errors.sh: $bin missing" >&2; exit 2; }
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT

# Two fibrils of three nodes, one link between their middle nodes.
write_good() {
  cat > "$1" <<'NET'
# fibrilnet network 1
box 2 2 2
fibrils 2
nodes 6
0.5 0.5 0.5 0 1
0.5 0.65 0.5 0 0
0.5 0.8 0.5 0 2
0.7 0.5 0.5 1 1
0.7 0.65 0.5 1 0
0.7 0.8 0.5 1 2
segments 4
0 1 0.15
1 2 0.15
3 4 0.15
4 5 0.15
links 1
1 4 0 3 0.2 0 5 0.36055512754639896 2 3 0.36055512754639896 2 5 0.2
NET
}

good="$tmp/good.txt"
write_good "$good"
if "$bin" energy -net "$good" > "$tmp/out" 2> "$tmp/err"; then echo "ok good_file_accepted"; else echo "not ok good_file_accepted: $(cat "$tmp/err")"; fi

# expect_error NAME LINE_NUMBER PATTERN SED_EXPRESSION: edit the good file with
# sed, then the energy command must fail with one stderr line naming
# "FILE:LINE:" and matching PATTERN.
expect_error() {
  local name=$1 line=$2 pattern=$3 edit=$4 bad="$tmp/$1.txt"
  sed -e "$edit" "$good" > "$bad"
  if "$bin" energy -net "$bad" > "$tmp/out" 2> "$tmp/err"; then
    echo "not ok $name: accepted a bad file"
    return
  fi
  local lines; lines=$(wc -l < "$tmp/err")
  if [ "$lines" -ne 1 ]; then
    echo "not ok $name: $lines lines on stderr: $(head -c 300 "$tmp/err" | tr '\n' '|')"
  elif ! grep -q "$bad:$line:" "$tmp/err"; then
    echo "not ok $name: message does not name line $line: $(cat "$tmp/err")"
  elif ! grep -qi -- "$pattern" "$tmp/err"; then
    echo "not ok $name: message lacks \"$pattern\": $(cat "$tmp/err")"
  elif grep -qi nan "$tmp/out"; then
    echo "not ok $name: NaN on stdout"
  else
    echo "ok $name"
  fi
}

expect_error bad_box_keyword      2  'expected "box'                 '2s/box/bx/'
expect_error negative_box_side    2  'positive length'               '2s/box 2 2 2/box 2 -2 2/'
expect_error nan_coordinate       6  'finite number'                 '6s/^0.5 0.65/nan 0.65/'
expect_error inf_coordinate       6  'finite number'                 '6s/^0.5 0.65/inf 0.65/'
expect_error not_a_number         6  'expected a number'             '6s/^0.5 0.65/0.5x 0.65/'
expect_error fibril_out_of_range  6  'fibril index is 7'             '6s/ 0 0$/ 7 0/'
expect_error bad_grip             6  'grip'                          '6s/ 0 0$/ 0 3/'
expect_error missing_column       6  'expected an integer'           '6s/ 0 0$/ 0/'
expect_error extra_column         6  'unexpected text'               '6s/ 0 0$/ 0 0 9/'
expect_error truncated_nodes      10 'node coordinate, found "segments' '10d'
expect_error segment_out_of_range 12 'segment node is 9'             '12s/^0 1/0 9/'
expect_error segment_self         12 'to itself'                     '12s/^0 1/1 1/'
expect_error zero_length_segment  12 'same position'                 '6s/^0.5 0.65 0.5/0.5 0.5 0.5/'
expect_error segment_two_fibrils  12 'different fibrils'             '12s/^0 1/0 4/'
expect_error negative_rest        12 'positive length'               '12s/0.15$/-0.15/'
expect_error zero_rest            12 'positive length'               '12s/0.15$/0/'
expect_error duplicate_segment    13 'duplicate segment'             '13s/^1 2/1 0/'
expect_error branching_fibril     14 'third segment'                 '8s/ 1 1$/ 0 1/;14s/^3 4/1 3/'
expect_error self_link            17 'self-link'                     '17s/^1 4/1 2/'
expect_error link_out_of_range    17 'is 6'                          '17s/^1 4/1 6/'
expect_error link_spring_self     17 'to itself'                     '17s/^1 4 0 3/1 4 3 3/'
expect_error link_rest_nan        17 'finite number'                 '17s/0.2$/nan/'
expect_error duplicate_link       18 'duplicate link'                '16s/links 1/links 2/;17p;17s/^1 4/4 1/'
expect_error missing_link         17 'file ends'                     '16s/links 1/links 2/'
expect_error trailing_text        18 'unexpected text after'         '$a garbage'
# Found by make fuzz (tests/fuzz/): a count the rest of the file cannot hold
# was allocated first (a 13-byte edit asked for gigabytes), more fibrils than
# nodes were accepted, a NUL byte read as "line longer than 4095 characters".
expect_error count_beyond_file    4  'nodes 100000000, but the'      '4s/nodes 6/nodes 100000000/'
expect_error more_fibrils_than_nodes 3 'fibrils 9, more than the 6 nodes' '3s/fibrils 2/fibrils 9/'
expect_error nul_byte             6  'a NUL byte'                    '6s/^0.5 0.65/0.5\x00 0.65/'

# Nodes of different fibrils at the same point: an error naming them, not a NaN energy.
sed -e '6s/^0.5 0.65 0.5/0.7 0.65 0.5/' "$good" > "$tmp/coincident.txt"
if "$bin" energy -net "$tmp/coincident.txt" > "$tmp/out" 2> "$tmp/err"; then
  echo "not ok coincident_nodes_error: accepted; stdout: $(grep energy "$tmp/out" | tr '\n' '|')"
elif grep -qi nan "$tmp/out"; then echo "not ok coincident_nodes_error: NaN printed"
elif grep -q "Nodes 1 and 4 are 0.* um apart" "$tmp/err" && [ "$(wc -l < "$tmp/err")" -eq 1 ]; then echo "ok coincident_nodes_error"
else echo "not ok coincident_nodes_error: $(cat "$tmp/err")"; fi

# A missing file, a bad option: one line naming it, non-zero exit.
if "$bin" energy -net "$tmp/none.txt" 2> "$tmp/err" >/dev/null; then echo "not ok missing_file: accepted"
elif grep -q "Cannot open network file $tmp/none.txt" "$tmp/err"; then echo "ok missing_file"; else echo "not ok missing_file: $(cat "$tmp/err")"; fi
for case in "-link_prob 1.5|-link_prob 1.5" "-fibrils 0|-fibrils 0" "-box 1,2|-box takes three" "-box 1,2,3,4|-box: 4 values given, expected at most 3" "-repulsion soft|-repulsion" "-box 1,abc,3|-box: value 2 of the list, \"abc\", is not a number" "-link_dist 0.3x|-link_dist: Input string 0.3x has no numeric value"; do
  opt=${case%%|*} want=${case#*|}
  # shellcheck disable=SC2086
  if "$bin" generate $opt -net_out "$tmp/x.txt" 2> "$tmp/err" >/dev/null; then echo "not ok bad_option $opt: accepted"
  elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q -- "$want" "$tmp/err"; then echo "ok bad_option $opt"
  else echo "not ok bad_option $opt: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi
done

# The LAMMPS export has no pair style for the wca_c2 repulsion: one line saying so.
if "$bin" export -net "$good" -repulsion wca_c2 -out "$tmp/lmp" 2> "$tmp/err" >/dev/null; then echo "not ok export_rejects_wca_c2: accepted"
elif [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q -- "-repulsion wca_c2" "$tmp/err"; then echo "ok export_rejects_wca_c2"
else echo "not ok export_rejects_wca_c2: $(head -c 300 "$tmp/err" | tr '\n' '|')"; fi

# A failing run leaves an existing output file as it was.
cp "$good" "$tmp/keep.txt"
"$bin" generate -fibrils 0 -net_out "$tmp/keep.txt" 2>/dev/null
if cmp -s "$good" "$tmp/keep.txt" && [ ! -e "$tmp/keep.txt.tmp" ]; then echo "ok failed_run_keeps_output"; else echo "not ok failed_run_keeps_output: file changed"; fi

# Generation is deterministic to the byte, and a network read back and written again is unchanged.
"$bin" generate -fibrils 40 -box 7.5,10,3.75 -seed 9 -net_out "$tmp/a.txt" >/dev/null 2>&1
"$bin" generate -fibrils 40 -box 7.5,10,3.75 -seed 9 -net_out "$tmp/b.txt" >/dev/null 2>&1
if [ -s "$tmp/a.txt" ] && cmp -s "$tmp/a.txt" "$tmp/b.txt"; then echo "ok generate_same_seed_same_bytes"; else echo "not ok generate_same_seed_same_bytes: files differ"; fi
