#!/usr/bin/env bash
# The repository speaks of the program only: no words about how it was
# developed in README.md, doc/, bench/, src/, include/, tests/,
# petsc-options/, the Makefile, install.sh or CI. It looks for the numbered
# stops of a development ("stop" or "stops" followed by a number; "stop"
# after since, before, this, earlier and the like), the word for a working
# sitting (singular or plural, anywhere) and issue numbers ("issue" followed
# by a number), case-insensitive, as whole words, so that "the ramp stops",
# "stopped" or "non-stop" pass. The examples below are assembled at run
# time, so that this file itself matches no pattern.
# Output: "ok NAME" / "not ok NAME: why" per check.
set -u
cd "$(dirname "$0")/../.." || exit 2
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT

pattern='\bstops? [0-9]+|\b(since|before|after|at|in|from|until) stop\b|\b(this|earlier|next|previous|last|each|every) stops?\b|\bsessions?\b|\bissues? ?#?[0-9]+'
places="README.md doc bench src include tests petsc-options Makefile install.sh .ci"

# The pattern itself, on lines it must and must not match.
n=19 s=sess st=stop
printf '%s\n' "since $st $n" "Stop $n's build" "${s}ion $n's code" "as in issue $n" "What this $st found" "a ${s}ions log" "earlier ${st}s'" > "$tmp/bad"
printf '%s\n' "the ramp stops with a message" "it stopped at 0.057 %" "stops at 1e-1 of the gradient" "a non-stop run" "-strain_step_min, then stops" "the issue is the factor" > "$tmp/good"
caught=$(grep -ciE "$pattern" "$tmp/bad") passed=$(grep -ciE "$pattern" "$tmp/good")
if [ "$caught" -eq "$(wc -l < "$tmp/bad")" ] && [ "$passed" -eq 0 ]; then echo "ok doc_words_pattern_matches_what_it_should"
else echo "not ok doc_words_pattern_matches_what_it_should: caught $caught of $(wc -l < "$tmp/bad"), flagged $passed legitimate lines"; fi

# shellcheck disable=SC2086
found=$(grep -rnIiE "$pattern" $places --exclude-dir=runs --exclude-dir=out 2> /dev/null)
if [ -z "$found" ]; then echo "ok doc_words_repository_speaks_of_the_program_only"
else echo "not ok doc_words_repository_speaks_of_the_program_only: $(wc -l <<< "$found") lines, e.g. $(head -3 <<< "$found" | cut -c1-160 | tr '\n' '|')"; fi
