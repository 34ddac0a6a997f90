#!/usr/bin/env bash
# Pictures of the network: a ramp to failure with -snapshot_strains writes
# DIR/snapshots.pvd, a ParaView time series of VTK XML PolyData files with the
# strain as time, and a legacy .vtk beside each. Checks that the .pvd opens:
# every file it lists exists and parses (XML, counts consistent with the
# arrays, node indices in range), times ascending and equal to the strains of
# the files, broken.vtp last at the run's last strain, the fields each
# element carries (kind, broken, strain, strain_over_threshold, energy)
# agreeing with curve.csv (broken count) and the fracture rule (no intact
# element over its threshold at an equilibrium), the .vtk holding the same
# content, and doc/render.sh drawing PNGs from the series (with gnuplot).
# Output: "ok NAME" / "not ok NAME: why" per check.
set -u
cd "$(dirname "$0")/../.." || exit 2
bin=${FIBRILNET:-bin/fibrilnet}
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
command -v python3 > /dev/null || { echo "snapshots_pvd.sh: python3 not found" >&2; exit 2; }

scene="-fibrils 12 -nodes_per_fibril 7 -box 0.8,1.2,0.8 -grip_width 0.25 -strain_max 0.4 -strain_step 0.05 -break_link_strain 0.05 -break_fibril_strain 0.3 -break_disorder uniform -failure_stress_fraction 0.9"
# shellcheck disable=SC2086
if "$bin" ramp $scene -snapshot_strains 0.05,0.01,0.03 -out "$tmp/run" > "$tmp/log" 2>&1; then echo "ok pvd_ramp_runs"; else echo "not ok pvd_ramp_runs: $(tail -2 "$tmp/log" | tr '\n' '|')"; exit 0; fi

DIR="$tmp/run" python3 - <<'PY'
import csv, os, re, xml.etree.ElementTree as ET

d = os.environ["DIR"]

def check(ok, name, why=""):
    print("ok " + name if ok else "not ok %s: %s" % (name, why))

CELL = ["kind", "broken", "strain", "strain_over_threshold", "energy"]
POINT = ["fibril", "grip", "bend_energy"]

def read_vtp(path):
    root = ET.parse(path).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "PolyData", "not a PolyData VTKFile"
    piece = root.find("PolyData/Piece")
    n_points, n_lines = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfLines"))
    def arrays(section):
        return {a.get("Name"): [float(t) for t in (a.text or "").split()] for a in piece.find(section).findall("DataArray")}
    cells, points = arrays("CellData"), arrays("PointData")
    coords = [float(t) for t in piece.find("Points/DataArray").text.split()]
    lines = {a.get("Name"): [int(t) for t in a.text.split()] for a in piece.find("Lines").findall("DataArray")}
    assert len(coords) == 3 * n_points, "%d coordinates for %d points" % (len(coords), n_points)
    for name in CELL:
        assert name in cells and len(cells[name]) == n_lines, "cell array %s: %s values for %d lines" % (name, len(cells.get(name, [])), n_lines)
    for name in POINT:
        assert name in points and len(points[name]) == n_points, "point array %s missing or of the wrong length" % name
    conn, offs = lines["connectivity"], lines["offsets"]
    assert len(conn) == 2 * n_lines and offs == [2 * (i + 1) for i in range(n_lines)], "connectivity/offsets do not describe %d two-node lines" % n_lines
    assert all(0 <= i < n_points for i in conn), "a line names a node out of range"
    return n_points, n_lines, cells

def read_vtk(path):
    with open(path) as f:
        words = f.read().split()
    assert words[:5] == ["#", "vtk", "DataFile", "Version", "3.0"], "not a legacy VTK file"
    i = words.index("POINTS"); n_points = int(words[i + 1])
    i = words.index("LINES"); n_lines = int(words[i + 1])
    cells = {}
    i = words.index("CELL_DATA"); end = words.index("POINT_DATA")
    while i < end:
        if words[i] == "SCALARS":
            cells[words[i + 1]] = [float(t) for t in words[i + 6:i + 6 + n_lines]]
            i += 6 + n_lines
        else:
            i += 1
    return n_points, n_lines, cells

pvd = os.path.join(d, "snapshots.pvd")
try:
    root = ET.parse(pvd).getroot()
    sets = root.findall("Collection/DataSet")
    ok = root.tag == "VTKFile" and root.get("type") == "Collection" and len(sets) > 0
    check(ok, "pvd_parses_as_a_collection", "root %s type %s, %d DataSets" % (root.tag, root.get("type"), len(sets)))
except Exception as e:
    check(False, "pvd_parses_as_a_collection", str(e)); raise SystemExit(0)

files = [s.get("file") for s in sets]
times = [float(s.get("timestep")) for s in sets]
rows = list(csv.DictReader(open(os.path.join(d, "curve.csv"))))
last = rows[-1]
reached = {round(float(r["strain"]), 10) for r in rows}
want = ["snapshot_%.4f.vtp" % s for s in sorted([0.01, 0.03, 0.05]) if round(s, 10) in reached]
check(files[:-1] == want and files[-1] == "broken.vtp", "pvd_lists_snapshots_then_broken", "lists %s, expected %s + broken.vtp" % (files, want))
check(times == sorted(times) and all(abs(t - float(re.search(r"_(\d+\.\d+)\.vtp", f).group(1))) < 1e-4 for f, t in zip(files[:-1], times[:-1])),
      "pvd_times_are_the_strains", "times %s for %s" % (times, files))
check(abs(times[-1] - float(last["strain"])) <= 1e-9, "pvd_broken_at_the_last_strain", "broken.vtp at %g, last row at %s" % (times[-1], last["strain"]))

missing = [f for f in files if not os.path.isfile(os.path.join(d, f))]
check(not missing, "pvd_files_exist", "missing %s" % missing)
parsed = {}
for f in files:
    try:
        parsed[f] = read_vtp(os.path.join(d, f))
    except Exception as e:
        check(False, "pvd_file_parses_" + f, str(e))
check(len(parsed) == len(files), "pvd_every_file_parses", "%d of %d parsed" % (len(parsed), len(files)))
if "broken.vtp" in parsed:
    n_points, n_lines, cells = parsed["broken.vtp"]
    springs = sum(1 for k, b in zip(cells["kind"], cells["broken"]) if k == 1 and b == 1)
    segments = sum(1 for k, b in zip(cells["kind"], cells["broken"]) if k == 0 and b == 1)
    check(springs == 4 * int(last["broken_links"]) and segments == int(last["broken_segments"]), "pvd_broken_flags_match_curve",
          "%d broken springs, %d segments; curve.csv: %s links, %s segments" % (springs, segments, last["broken_links"], last["broken_segments"]))
    check(all(e == 0 for e, b in zip(cells["energy"], cells["broken"]) if b == 1), "pvd_broken_elements_carry_no_energy", "a broken element has energy")
    check(any(r > 0 for r in cells["strain_over_threshold"]), "pvd_ratio_filled_with_breaking_on", "strain_over_threshold all zero")
# Every listed state is an equilibrium after its avalanche: nothing intact
# is over its threshold (1 + the location tolerance, 1e-2).
over = [(f, max((r for r, b in zip(c["strain_over_threshold"], c["broken"]) if b == 0), default=0)) for f, (_, _, c) in parsed.items()]
check(all(m <= 1.01 for _, m in over), "pvd_no_intact_element_over_threshold", "largest intact ratio per file: %s" % over)
# The legacy .vtk beside each file holds the same content.
same = []
for f, (n_points, n_lines, cells) in parsed.items():
    try:
        vp, vl, vc = read_vtk(os.path.join(d, f[:-4] + ".vtk"))
        same.append(vp == n_points and vl == n_lines and all(vc.get(a) == cells[a] for a in CELL))
    except Exception as e:
        same.append(False)
check(same and all(same), "pvd_vtk_beside_each_file_has_the_same_content", "agreement per file: %s" % same)
PY

# Without breaking: the snapshots alone, strain_over_threshold all zero.
# shellcheck disable=SC2086
if "$bin" ramp -fibrils 12 -nodes_per_fibril 7 -box 0.8,1.2,0.8 -grip_width 0.25 -strain_max 0.02 -strain_step 0.01 -snapshot_strains 0.02 -out "$tmp/plain" > "$tmp/log" 2>&1 &&
  grep -c '<DataSet ' "$tmp/plain/snapshots.pvd" | grep -qx 1 && grep -q 'file="snapshot_0.0200.vtp"' "$tmp/plain/snapshots.pvd" &&
  awk '/^SCALARS strain_over_threshold/{on=1; getline; next} on && /^[A-Z]/{on=0} on && $1 != 0 {bad=1} END{exit bad}' "$tmp/plain/snapshot_0.0200.vtk"; then
  echo "ok pvd_without_breaking_lists_the_snapshots"
else echo "not ok pvd_without_breaking_lists_the_snapshots: $(cat "$tmp/plain/snapshots.pvd" 2>&1 | tr '\n' ' ' | head -c 300)"; fi

# doc/render.sh draws every file of the series and the curve.
if ! command -v gnuplot > /dev/null; then
  echo "ok render_series_pngs # skip: gnuplot not found"
elif doc/render.sh series "$tmp/run" > "$tmp/render.log" 2>&1; then
  n=$(grep -c '<DataSet ' "$tmp/run/snapshots.pvd") bad=""
  for png in $(sed -n 's/.* file="\([^"]*\)\.vtp".*/\1.png/p' "$tmp/run/snapshots.pvd") curve.png; do
    head -c 8 "$tmp/run/$png" 2> /dev/null | od -An -c | grep -q 'P   N   G' || bad="$bad $png"
  done
  if [ -z "$bad" ] && [ "$(grep -c '\.png$' "$tmp/render.log")" -eq $((n + 1)) ]; then echo "ok render_series_pngs"; else echo "not ok render_series_pngs: not PNG:$bad; $(tail -2 "$tmp/render.log" | tr '\n' '|')"; fi
else echo "not ok render_series_pngs: $(tail -2 "$tmp/render.log" | tr '\n' '|')"; fi
if doc/render.sh network "$tmp/run/none.vtk" "$tmp/x.png" > /dev/null 2> "$tmp/err"; then echo "not ok render_bad_file_rejected: exit status 0"
elif grep -q 'none.vtk: cannot read' "$tmp/err" && [ "$(wc -l < "$tmp/err")" -eq 1 ]; then echo "ok render_bad_file_rejected"
else echo "not ok render_bad_file_rejected: $(head -c 200 "$tmp/err")"; fi
