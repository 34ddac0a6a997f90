#!/usr/bin/env bash
# Every option fibrilnet reads is documented exactly once in doc/, with a
# default, and every option documented there exists.
#
# The options fibrilnet reads are collected from the program and its source:
# - `bin/fibrilnet <command> -help` for each command: the options listed
#   under the help sections fibrilnet opens (the titles of the
#   PetscOptionsBegin/PetscOptionsHeadBegin calls in src/: "fibrilnet ramp",
#   "Strain ramp (strains as fractions)", "SNES line search fibrilnet ...",
#   ...). PETSc's own generic options (-snes_*, -ksp_*, -pc_*, -mat_*,
#   -log_*, -info, -options_file, -help, ...) are listed under PETSc's
#   sections and are not fibrilnet's to document;
# - the option names in src/ read by PetscOptions*() calls outside such a
#   section (e.g. -cholmod_*, read when the preconditioner is built, which
#   -help does not list);
# - the options prefixes fibrilnet gives PETSc objects (*SetOptionsPrefix in
#   src/: "stability_", "stats_fit_"), each documented as one entry
#   `-<prefix><object>_*`.
# Documented options are the first-column entries of the doc/*.md tables
# whose header is "| option | default | meaning |". A documented option
# exists when it is one of the above or an option of some command's -help
# (the PETSc options whose defaults fibrilnet sets, e.g. -ksp_rtol).
# Output: "ok NAME" / "not ok NAME: why" per check; a "#" line with the count.
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
root=$(pwd)
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
command -v python3 > /dev/null || { echo "doc_options.sh: python3 not found" >&2; exit 2; }

# -help reads every option of a command (on a tiny network) and runs nothing.
for command in generate energy ramp ensemble analyze export; do
  (cd "$tmp" && "$root/$bin" "$command" -help -fibrils 12 -nodes_per_fibril 7 -box 0.8,1.2,0.8 -grip_width 0.25 > "help_$command.txt" 2> "help_$command.err") ||
    echo "not ok doc_options_help_$command: exit status $?: $(head -c 200 "$tmp/help_$command.err")"
done

TMP="$tmp" python3 - <<'PY'
import glob, os, re

tmp = os.environ["TMP"]

def report(ok, name, why=""):
    print("ok " + name if ok else "not ok %s: %s" % (name, why))

source = {f: open(f).read() for f in glob.glob("src/*/*.c")}
titles = set()
for text in source.values():
    titles.update(re.findall(r'PetscOptions(?:Begin\([^,]*,[^,]*,|HeadBegin\(PetscOptionsObject,)\s*"([^"]+)"', text))
prefixes = set()  # documented as -<prefix><object>_*, e.g. -stability_eps_*
for text in source.values():
    prefixes.update("-%s%s_*" % (p, o.lower()) for o, p in re.findall(r'\b([A-Z][A-Za-z]*)SetOptionsPrefix\([^,]+,\s*"([a-z_]+)"\)', text))
read_in_source = set()
for text in source.values():
    read_in_source.update(re.findall(r'(?:PetscOptions[A-Za-z]*|FNOptions[A-Za-z]*)\((?:NULL, NULL, |PetscOptionsObject, )?"(-[a-z][a-z0-9_]*[a-z0-9])"', text))
read_in_source.discard("-help")

from_help, every_help = set(), set()
for path in glob.glob(os.path.join(tmp, "help_*.txt")):
    section = ""
    for line in open(path, errors="replace"):
        line = line.rstrip("\n")
        option = re.match(r"^\s+(-[a-z][a-z0-9_]*)[\s:<]", line)
        if option:
            every_help.add(option.group(1))
            if section in titles:
                from_help.add(option.group(1))
        elif line and not line.startswith("-----") and not line.startswith("    "):
            section = line.strip().rstrip(":")
collected = from_help | read_in_source
report(len(titles) >= 10 and len(from_help) >= 60, "doc_options_collected_from_help",
       "%d sections in src/, %d of fibrilnet's options found in -help" % (len(titles), len(from_help)))

documented = {}  # option -> list of files
patterns = {}
rows_without_default = []
for path in sorted(glob.glob("doc/*.md")):
    in_table = False
    for number, line in enumerate(open(path), 1):
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]] if line.startswith("|") else None
        if cells is None:
            in_table = False
            continue
        if cells and cells[0] == "option":
            in_table = True
            continue
        if not in_table or set(cells[0]) <= set("-: "):
            continue
        names = re.findall(r"`(-[a-z][a-z0-9_]*\*?)", cells[0])
        if not names:
            rows_without_default.append("%s:%d: no option in %r" % (path, number, cells[0]))
        if len(cells) < 3 or not cells[1]:
            rows_without_default.append("%s:%d: %s has no default" % (path, number, cells[0]))
        for name in names:
            (patterns if name.endswith("*") else documented).setdefault(name, []).append("%s:%d" % (path, number))

print("# %d options fibrilnet reads (%d listed by -help, %d more read in src/ only), %d options prefixes; %d options and %d prefix entries documented in doc/"
      % (len(collected), len(from_help), len(collected - from_help), len(prefixes), len(documented), len(patterns)))
missing = sorted(collected - set(documented))
report(not missing, "doc_options_every_option_documented", "not in any doc/ option table: " + " ".join(missing))
twice = sorted("%s (%s)" % (o, ", ".join(w)) for o, w in documented.items() if len(w) > 1)
twice += sorted("%s (%s)" % (o, ", ".join(w)) for o, w in patterns.items() if len(w) > 1)
report(not twice, "doc_options_each_documented_once", "; ".join(twice))
unknown = sorted(o for o in documented if o not in collected and o not in every_help)
report(not unknown, "doc_options_documented_exist", "documented but read by no command: " + " ".join(unknown))
unknown_patterns = sorted(set(patterns) - prefixes)
report(not unknown_patterns, "doc_options_prefix_entries_exist", "no such options prefix in src/: " + " ".join(unknown_patterns))
undocumented_prefixes = sorted(prefixes - set(patterns))
report(not undocumented_prefixes, "doc_options_every_prefix_documented", "options prefix without a doc/ entry: " + " ".join(undocumented_prefixes))
report(not rows_without_default, "doc_options_rows_have_defaults", "; ".join(rows_without_default))
PY
