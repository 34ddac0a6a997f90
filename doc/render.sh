#!/usr/bin/env bash
# Renders a ramp's output as PNG pictures, headless, with gnuplot alone:
#   doc/render.sh network FILE.vtk OUT.png [FIELD [TITLE]]   one VTK file
#   doc/render.sh curve DIR OUT.png                  DIR/curve.csv to failure
#   doc/render.sh series DIR                         every file DIR/snapshots.pvd
#                                                    lists, DIR/<name>.png each,
#                                                    and DIR/curve.png
# The network is drawn in 3-D with the loading axis y upright: fibril
# segments as lines coloured by FIELD (a cell array of the file:
# strain_over_threshold by default where breaking is on, else strain),
# cross-link springs as thin grey lines, broken elements left out, so a crack
# shows as the gap it opened. The .pvd lists VTK XML files (.vtp); the legacy
# .vtk beside each, the same content, is the one read here.
# Needs gnuplot (with the pngcairo terminal: Debian's gnuplot-nox) and awk.
set -eu

usage() {
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

die() {
  echo "render.sh: $*" >&2
  exit 1
}

command -v gnuplot > /dev/null || die "gnuplot not found (Debian: apt-get install gnuplot-nox)"

# network FILE.vtk OUT.png [FIELD] [TITLE]
render_network() {
  local vtk=$1 png=$2 field=${3:-} title=${4:-} tmp
  [ -r "$vtk" ] || die "$vtk: cannot read"
  head -1 "$vtk" | grep -q '^# vtk DataFile' || die "$vtk: not a legacy VTK file"
  if [ -z "$field" ]; then
    field=strain
    # Breaking on: some element has a threshold, so a nonzero ratio.
    awk '/^SCALARS strain_over_threshold /{on=1; getline; next} on && /^[A-Z]/{exit} on && $1 != 0 {found=1; exit} END{exit !found}' "$vtk" && field=strain_over_threshold
  fi
  grep -q "^SCALARS $field " "$vtk" || die "$vtk: no cell array \"$field\" (it has: $(awk '/^POINT_DATA/{exit} /^SCALARS/{printf "%s ", $2}' "$vtk"))"
  tmp=$(mktemp -d)
  # shellcheck disable=SC2064
  trap "rm -rf '$tmp'" RETURN
  # Segments and springs as gnuplot line blocks (x, z, y, value), y upright;
  # the value's range for the colour scale; the box from the points.
  awk -v field="$field" -v seg="$tmp/segments" -v spr="$tmp/springs" -v info="$tmp/info" '
    $1 == "POINTS" { np = $2; mode = "points"; i = 0; next }
    $1 == "LINES" { nl = $2; mode = "lines"; l = 0; next }
    $1 == "CELL_DATA" { mode = "cells"; next }
    $1 == "POINT_DATA" { mode = "pointdata"; next }
    $1 == "SCALARS" && mode != "pointdata" { name = $2; getline; mode = "array"; k = 0; next }
    mode == "points" { for (f = 1; f <= NF; f++) c[i++] = $f; if (i >= 3 * np) mode = ""; next }
    mode == "lines" { a[l] = $2; b[l] = $3; l++; if (l >= nl) mode = ""; next }
    mode == "array" {
      if (name == "kind") kind[k] = $1
      else if (name == "broken") broken[k] = $1
      else if (name == field) value[k] = $1
      if (++k >= nl) mode = "cells"
      next
    }
    END {
      lo = 1e300; hi = -1e300
      xmin = ymin = zmin = 1e300; xmax = ymax = zmax = -1e300
      for (n = 0; n < np; n++) {
        x = c[3 * n]; y = c[3 * n + 1]; z = c[3 * n + 2]
        if (x < xmin) xmin = x; if (x > xmax) xmax = x
        if (y < ymin) ymin = y; if (y > ymax) ymax = y
        if (z < zmin) zmin = z; if (z > zmax) zmax = z
      }
      for (l = 0; l < nl; l++) {
        if (broken[l] == 1) { nbroken++; continue }
        out = kind[l] == 0 ? seg : spr
        p = a[l]; q = b[l]
        printf "%.6g %.6g %.6g %.6g\n%.6g %.6g %.6g %.6g\n\n\n", c[3*p], c[3*p+2], c[3*p+1], value[l], c[3*q], c[3*q+2], c[3*q+1], value[l] > out
        if (kind[l] == 0) { if (value[l] < lo) lo = value[l]; if (value[l] > hi) hi = value[l]; nseg++ } else nspr++
      }
      if (nseg == 0) { lo = 0; hi = 1 }
      if (hi <= lo) hi = lo + 1
      printf "%d %d %d %.6g %.6g %.6g %.6g %.6g %.6g %.6g %.6g\n", nseg, nspr, nbroken, lo, hi, xmin, xmax, ymin, ymax, zmin, zmax > info
    }' "$vtk"
  read -r nseg nspr nbroken lo hi xmin xmax ymin ymax zmin zmax < "$tmp/info"
  [ "$nseg" -gt 0 ] || [ "$nspr" -gt 0 ] || die "$vtk: no intact element to draw"
  # Springs thin and grey under the segments; an empty set is left out.
  plots=""
  [ "$nspr" -gt 0 ] && plots="\"$tmp/springs\" using 1:2:3 with lines lc rgb \"#b0b0b0\" lw 0.4"
  [ "$nseg" -gt 0 ] && plots="${plots:+$plots, }\"$tmp/segments\" using 1:2:3:4 with lines lc palette lw 1.6"
  # strain_over_threshold: 0 to 1 (1 = at the threshold); others: their range.
  if [ "$field" = strain_over_threshold ]; then lo=0 hi=1; fi
  gnuplot <<EOF || die "gnuplot failed on $vtk"
set terminal pngcairo size 720,880 font "sans,11" noenhanced
set output "$png"
set label 10 "${title:-$(basename "$vtk")}: $nseg segments, $((nspr / 4)) links intact, $nbroken lines broken" at screen 0.5, 0.975 center
set view 84, 8, 0.92, 1
set view equal xyz
set xrange [$xmin:$xmax]
set yrange [$zmin:$zmax]
set zrange [$ymin:$ymax]
set xlabel "x (µm)" offset 0,-1
set ylabel "z (µm)"
set zlabel "y (µm), loading axis" rotate parallel offset -1,0
set ticslevel 0
set xtics 1 offset 0,-0.5
set ytics 1
set ztics 1
set border 4095 lc rgb "#808080"
set cbrange [$lo:$hi]
set cblabel "$field" offset 1,0
set palette defined (0 "#9ecae1", 0.45 "#3182bd", 0.75 "#fd8d3c", 1 "#a50f15")
set colorbox user origin 0.86,0.25 size 0.025,0.5
unset key
splot $plots
EOF
}

# curve DIR OUT.png: stress against strain, the peak marked.
render_curve() {
  local dir=$1 png=$2 csv peak
  csv=$dir/curve.csv
  [ -r "$csv" ] || die "$csv: cannot read"
  head -1 "$csv" | grep -q '^strain,stress' || die "$csv: not a ramp's curve.csv (no strain,stress header)"
  peak=$(awk -F, 'NR > 1 && $2 > s { s = $2; e = $1 } END { printf "%.6g %.6g", e, s }' "$csv")
  set -- $peak
  gnuplot <<EOF || die "gnuplot failed on $csv"
set terminal pngcairo size 720,480 font "sans,11" noenhanced
set output "$png"
set datafile separator ","
set xlabel "strain (%)"
set ylabel "stress (MPa)"
set grid
set key top left
set label 1 sprintf("σ_c = %.2f MPa at %.2f %%", $2, 100 * $1) at 100 * $1, $2 offset -2,1.2 right
plot "$csv" every ::1 using (100 * \$1):2 with lines lw 2 lc rgb "#3b4cc0" title "$(basename "$(cd "$dir" && pwd)")/curve.csv", \
     "< echo '$1,$2'" using (100 * \$1):2 with points pt 7 ps 1.5 lc rgb "#b40426" notitle
EOF
}

# series DIR: each file of DIR/snapshots.pvd, and the curve.
render_series() {
  local dir=$1 pvd entries file time vtk
  pvd=$dir/snapshots.pvd
  [ -r "$pvd" ] || die "$pvd: cannot read (a ramp writes it with -snapshot_strains or breaking on)"
  entries=$(sed -n 's/.*<DataSet timestep="\([^"]*\)".* file="\([^"]*\)".*/\1 \2/p' "$pvd")
  [ -n "$entries" ] || die "$pvd: lists no DataSet"
  while read -r time file; do
    vtk=$dir/${file%.vtp}.vtk
    render_network "$vtk" "$dir/${file%.vtp}.png" "" "strain $(awk -v t="$time" 'BEGIN { printf "%.2f %%", 100 * t }')"
    echo "$dir/${file%.vtp}.png"
  done <<< "$entries"
  if [ -r "$dir/curve.csv" ]; then
    render_curve "$dir" "$dir/curve.png"
    echo "$dir/curve.png"
  fi
}

[ $# -ge 1 ] || usage
case $1 in
  network) [ $# -ge 3 ] && [ $# -le 5 ] || usage; render_network "$2" "$3" "${4:-}" "${5:-}" ;;
  curve) [ $# -eq 3 ] || usage; render_curve "$2" "$3" ;;
  series) [ $# -eq 2 ] || usage; render_series "$2" ;;
  *) usage ;;
esac
