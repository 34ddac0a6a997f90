/* Observables and VTK output on a hand-built network of two fibrils and one
   cross-link: the angle histogram (counts, the y axis in the first bin, 90° in
   the last, a bin width that does not divide 90), the energy histograms
   against the term energies of FNEnergyEvaluate, the fibril energy fraction,
   empty and all-zero sets (valid files, zero counts, no NaN), and the VTK
   file parsed back section by section. Files go to a fresh temporary
   directory, removed at the end. */
#include "fibrilnet.h"
#include "check.h"
#include <ctype.h>
#include <dirent.h>

#define MAX_ROWS  64
#define MAX_ITEMS 64

/* Fibril A (nodes 0-2) runs along y, fibril B (nodes 3-5) along x, 0.1 um
   above A's middle node (outside the repulsion range); one link with centres
   1 (A) and 4 (B), its springs at their initial (rest) lengths. */
static PetscErrorCode BuildTwoFibrils(PetscBool with_link, FNNetwork *net_out)
{
  FNNetwork net;

  PetscFunctionBeginUser;
  PetscCall(FNNetworkCreate(&net));
  net->box[0] = net->box[1] = net->box[2] = 1.5;
  net->n_fibrils                          = 2;
  PetscCall(FNNetworkAllocateNodes(net, 6));
  for (PetscInt i = 0; i < 3; i++) {
    PetscReal *a = &net->x[3 * i], *b = &net->x[3 * (3 + i)];
    a[0]               = 0.5;
    a[1]               = 0.5 + 0.15 * i;
    a[2]               = 0.5;
    b[0]               = 0.35 + 0.15 * i;
    b[1]               = 0.65;
    b[2]               = 0.6;
    net->fibril[i]     = 0;
    net->fibril[3 + i] = 1;
  }
  net->grip[0] = FN_GRIP_FIXED;
  net->grip[2] = FN_GRIP_MOVING;
  PetscCall(FNNetworkAllocateSegments(net, 4));
  for (PetscInt f = 0, s = 0; f < 2; f++)
    for (PetscInt i = 0; i < 2; i++, s++) {
      net->segment[2 * s]     = 3 * f + i;
      net->segment[2 * s + 1] = 3 * f + i + 1;
      net->segment_rest[s]    = 0.15;
    }
  if (with_link) {
    PetscCall(FNNetworkAllocateLinks(net, 1));
    net->link_centre[0] = 1;
    net->link_centre[1] = 4;
    for (PetscInt s = 0; s < FN_LINK_SPRINGS; s++) {
      PetscReal d[3], r;
      net->link_spring[2 * s]     = 1 + (s < 2 ? -1 : 1);
      net->link_spring[2 * s + 1] = 4 + (s % 2 ? 1 : -1);
      PetscCall(FNSeparation(net->x, net->link_spring[2 * s], net->link_spring[2 * s + 1], d, &r));
      net->link_rest[s] = r;
    }
  }
  PetscCall(FNNetworkFinalize(net));
  *net_out = net;
  PetscFunctionReturn(0);
}

/* Moves the moving-grip end of A along y (stretch, and the link springs at
   node 2), A's middle node sideways (a bend of ~4°, A's segments stay within
   2° of y) and B's middle node along z (bend and stretch of B, whose
   segments stay at 90° to y). */
static void Displace(const FNNetwork net, PetscReal *x)
{
  for (PetscInt i = 0; i < 3 * net->n_nodes; i++) x[i] = net->x[i];
  x[3 * 2 + 1] += 0.01;
  x[3 * 1 + 0] += 0.005;
  x[3 * 4 + 2] += 0.02;
}

typedef struct {
  char      comment[1024], header[256];
  PetscInt  n_rows;
  PetscReal row[MAX_ROWS][4];
  PetscBool parsed, finite; /* every data line had 4 numbers; no nan/inf anywhere */
} CSV;

static PetscErrorCode ReadCSV(const char *path, CSV *csv)
{
  FILE *f;
  char  line[1024];

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(csv, sizeof(*csv)));
  csv->parsed = csv->finite = PETSC_TRUE;
  f                         = fopen(path, "r");
  if (!f) {
    csv->parsed = PETSC_FALSE;
    PetscFunctionReturn(0);
  }
  while (fgets(line, sizeof(line), f)) {
    double v[4];
    char   lower[1024];
    size_t k = 0;
    for (char *c = line; *c; c++) *c = (char)(*c == '\n' ? '\0' : *c);
    for (; line[k]; k++) lower[k] = (char)tolower((unsigned char)line[k]);
    lower[k] = '\0';
    if (line[0] != '#' && (strstr(lower, "nan") || strstr(lower, "inf"))) csv->finite = PETSC_FALSE;
    if (line[0] == '#') {
      PetscCall(PetscStrncpy(csv->comment, line, sizeof(csv->comment)));
    } else if (!csv->header[0]) {
      PetscCall(PetscStrncpy(csv->header, line, sizeof(csv->header)));
    } else if (csv->n_rows < MAX_ROWS && sscanf(line, "%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3]) == 4) {
      for (PetscInt k = 0; k < 4; k++) csv->row[csv->n_rows][k] = v[k];
      csv->n_rows++;
    } else {
      csv->parsed = PETSC_FALSE;
    }
  }
  fclose(f);
  PetscFunctionReturn(0);
}

/* The value after key (e.g. "total_pJ=") in the comment line; NaN if missing. */
static PetscReal CommentValue(const CSV *csv, const char *key)
{
  const char *at = strstr(csv->comment, key);
  double      v;

  if (!at || sscanf(at + strlen(key), "%lf", &v) != 1) return NAN;
  return v;
}

static PetscReal CountSum(const CSV *csv)
{
  PetscReal sum = 0;
  for (PetscInt r = 0; r < csv->n_rows; r++) sum += csv->row[r][2];
  return sum;
}

/* Checks shared by both energy files: header, bins, counts, density. */
static PetscErrorCode CheckEnergyFile(const char *label, const CSV *csv, PetscInt n_items, PetscInt n_bins, PetscReal want_total)
{
  char      name[128];
  PetscReal integral = 0, total = CommentValue(csv, "total_pJ="), mean = CommentValue(csv, "mean_pJ="), maximum = CommentValue(csv, "max_pJ="), upper;
  PetscBool contiguous = PETSC_TRUE;

  PetscFunctionBeginUser;
  for (PetscInt r = 0; r < csv->n_rows; r++) {
    integral += csv->row[r][3] * (csv->row[r][1] - csv->row[r][0]);
    if (r > 0 && csv->row[r][0] != csv->row[r - 1][1]) contiguous = PETSC_FALSE;
  }
  upper = csv->n_rows ? csv->row[csv->n_rows - 1][1] : NAN;
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_file_valid", label));
  CheckReport((PetscBool)(csv->parsed && csv->finite && !strcmp(csv->header, "energy_low_pJ,energy_high_pJ,count,density") && csv->n_rows == n_bins && contiguous && csv->n_rows && csv->row[0][0] == 0), name,
              "parsed %d, finite %d, header \"%s\", %" PetscInt_FMT " rows (want %" PetscInt_FMT "), contiguous %d", (int)csv->parsed, (int)csv->finite, csv->header, csv->n_rows, n_bins, (int)contiguous);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_counts_sum_to_items", label));
  CheckReport((PetscBool)(CountSum(csv) == n_items), name, "counts sum to %g, want %" PetscInt_FMT, (double)CountSum(csv), n_items);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_total_matches_terms", label));
  CheckReport(CheckClose(total, want_total, 1e-12, PetscMax(want_total, 1e-30)), name, "total %.17g pJ in the file, %.17g from FNEnergyEvaluate", (double)total, (double)want_total);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_mean_is_total_over_items", label));
  CheckReport(CheckClose(mean, n_items ? want_total / n_items : 0, 1e-12, PetscMax(want_total, 1e-30)), name, "mean %.17g pJ, total %.17g over %" PetscInt_FMT, (double)mean, (double)want_total, n_items);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_density_integrates_to_one", label));
  CheckReport(CheckClose(integral, n_items ? 1 : 0, 1e-7, 1), name, "sum density*width %.17g", (double)integral);
  if (maximum > 0) {
    PetscCall(PetscSNPrintf(name, sizeof(name), "%s_bins_end_at_maximum_which_is_counted", label));
    CheckReport((PetscBool)(CheckClose(upper, maximum, 1e-8, maximum) && csv->row[csv->n_rows - 1][2] >= 1), name, "last bin ends at %g (max %g) with count %g", (double)upper, (double)maximum, (double)csv->row[csv->n_rows - 1][2]);
  }
  PetscFunctionReturn(0);
}

typedef struct {
  PetscBool parsed;
  PetscInt  n_points, n_lines, line_size, n_cell_data, n_point_data, bad_cells;
  PetscReal cell[3][MAX_ITEMS], point[3][MAX_ITEMS]; /* kind, strain, energy; fibril, grip, bend_energy */
  PetscInt  cell_found, point_found;                 /* bit per array */
} VTK;

/* Parses the legacy VTK file section by section; parsed is false on any
   deviation from the expected layout. */
static PetscErrorCode ReadVTK(const char *path, VTK *v)
{
  static const char *cell_names[3] = {"kind", "strain", "energy"}, *point_names[3] = {"fibril", "grip", "bend_energy"};
  FILE              *f;
  char               line[512], token[64], type[64], table[64], table_name[64];
  int                n_components, in_points = 0, count;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(v, sizeof(*v)));
  f = fopen(path, "r");
  if (!f) PetscFunctionReturn(0);
  if (!fgets(line, sizeof(line), f) || strcmp(line, "# vtk DataFile Version 3.0\n")) goto done;
  if (!fgets(line, sizeof(line), f)) goto done; /* title */
  if (!fgets(line, sizeof(line), f) || strcmp(line, "ASCII\n")) goto done;
  if (!fgets(line, sizeof(line), f) || strcmp(line, "DATASET POLYDATA\n")) goto done;
  if (fscanf(f, "POINTS %d %63s", &count, type) != 2 || count > MAX_ITEMS || strcmp(type, "double")) goto done;
  v->n_points = count;
  for (PetscInt i = 0; i < 3 * v->n_points; i++) {
    double c;
    if (fscanf(f, "%lf", &c) != 1) goto done;
  }
  {
    int n, size;
    if (fscanf(f, " LINES %d %d", &n, &size) != 2 || n > MAX_ITEMS) goto done;
    v->n_lines   = n;
    v->line_size = size;
  }
  for (PetscInt l = 0; l < v->n_lines; l++) {
    int k, p, q;
    if (fscanf(f, "%d %d %d", &k, &p, &q) != 3) goto done;
    if (k != 2 || p < 0 || q < 0 || p >= v->n_points || q >= v->n_points || p == q) v->bad_cells++;
  }
  if (fscanf(f, " CELL_DATA %d", &count) != 1) goto done;
  v->n_cell_data = count;
  while (fscanf(f, "%63s", token) == 1) {
    char      name[64];
    PetscInt  n = in_points ? v->n_point_data : v->n_cell_data, slot = -1;
    PetscReal sink[MAX_ITEMS];
    if (!strcmp(token, "POINT_DATA")) {
      if (fscanf(f, "%d", &count) != 1 || count > MAX_ITEMS) goto done;
      v->n_point_data = count;
      in_points       = 1;
      continue;
    }
    if (strcmp(token, "SCALARS") || fscanf(f, "%63s %63s %d %63s %63s", name, type, &n_components, table, table_name) != 5 || n_components != 1 || strcmp(table, "LOOKUP_TABLE") || n > MAX_ITEMS) goto done;
    for (PetscInt a = 0; a < 3; a++)
      if (!strcmp(name, in_points ? point_names[a] : cell_names[a])) slot = a;
    for (PetscInt i = 0; i < n; i++) {
      double value;
      if (fscanf(f, "%lf", &value) != 1) goto done;
      sink[i] = value;
    }
    if (slot < 0) continue;
    for (PetscInt i = 0; i < n; i++) (in_points ? v->point : v->cell)[slot][i] = sink[i];
    if (in_points)
      v->point_found |= 1 << slot;
    else
      v->cell_found |= 1 << slot;
  }
  v->parsed = (PetscBool)feof(f);
done:
  fclose(f);
  PetscFunctionReturn(0);
}

static PetscErrorCode Path(const char *dir, const char *file, char path[PETSC_MAX_PATH_LEN])
{
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, PETSC_MAX_PATH_LEN, "%s/%s", dir, file));
  PetscFunctionReturn(0);
}

/* Number of entries in dir besides . and .. */
static PetscInt DirectoryEntries(const char *dir)
{
  DIR           *d = opendir(dir);
  struct dirent *entry;
  PetscInt       n = 0;

  if (!d) return -1;
  while ((entry = readdir(d)))
    if (strcmp(entry->d_name, ".") && strcmp(entry->d_name, "..")) n++;
  closedir(d);
  return n;
}

static PetscErrorCode CheckDisplaced(const char *dir)
{
  FNNetwork net;
  FNEnergy  energy;
  PetscReal x[18], term_energy[FN_MAX_TERMS], total, stretch = 0, bend = 0, link = 0, fraction, want_fraction;
  CSV       csv;
  VTK       vtk;
  char      path[PETSC_MAX_PATH_LEN];
  PetscReal sum_kind[2] = {0, 0}, energy_by_kind[2] = {0, 0}, bend_sum = 0, strain0;
  PetscBool kinds_ordered = PETSC_TRUE, points_match = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(BuildTwoFibrils(PETSC_TRUE, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  Displace(net, x);
  PetscCall(FNEnergyEvaluate(energy, x, term_energy, &total, NULL));
  for (PetscInt t = 0; t < energy->n_terms; t++) {
    if (!strcmp(energy->term[t]->name, "stretch")) stretch = term_energy[t];
    if (!strcmp(energy->term[t]->name, "bend")) bend = term_energy[t];
    if (!strcmp(energy->term[t]->name, "link")) link = term_energy[t];
  }
  CheckReport((PetscBool)(stretch > 0 && bend > 0 && link > 0), "displaced_network_carries_every_elastic_energy", "stretch %g, bend %g, link %g pJ", (double)stretch, (double)bend, (double)link);
  PetscCall(FNObserve(energy, x, 0.05, dir));
  CheckReport((PetscBool)(DirectoryEntries(dir) == 3), "observe_writes_three_files_only", "%" PetscInt_FMT " entries in %s", DirectoryEntries(dir), dir);

  /* Angles: A's two segments within 2 degrees of y, B's two at exactly 90. */
  PetscCall(Path(dir, "angles_0.0500.csv", path));
  PetscCall(ReadCSV(path, &csv));
  CheckReport((PetscBool)(csv.parsed && csv.finite && !strcmp(csv.header, "theta_low_deg,theta_high_deg,count,fraction") && csv.n_rows == 18), "angles_file_valid_18_bins", "parsed %d, finite %d, header \"%s\", %" PetscInt_FMT " rows",
              (int)csv.parsed, (int)csv.finite, csv.header, csv.n_rows);
  if (csv.n_rows == 18) {
    PetscReal fractions = 0;
    for (PetscInt r = 0; r < csv.n_rows; r++) fractions += csv.row[r][3];
    CheckReport((PetscBool)(CountSum(&csv) == net->n_segments), "angles_counts_sum_to_segments", "counts sum to %g, %" PetscInt_FMT " segments", (double)CountSum(&csv), net->n_segments);
    CheckReport(CheckClose(fractions, 1, 1e-8, 1), "angles_fractions_sum_to_one", "fractions sum to %.17g", (double)fractions);
    CheckReport((PetscBool)(csv.row[0][0] == 0 && csv.row[0][1] == 5 && csv.row[0][2] == 2), "angles_along_y_in_first_bin", "first bin [%g, %g] count %g, want [0, 5] count 2", csv.row[0][0], csv.row[0][1], csv.row[0][2]);
    CheckReport((PetscBool)(csv.row[17][0] == 85 && csv.row[17][1] == 90 && csv.row[17][2] == 2), "angles_at_90_in_last_bin", "last bin [%g, %g] count %g, want [85, 90] count 2", csv.row[17][0], csv.row[17][1], csv.row[17][2]);
  }

  /* Energy per fibril and per link against the term energies. */
  PetscCall(Path(dir, "fibril_energy_0.0500.csv", path));
  PetscCall(ReadCSV(path, &csv));
  PetscCall(CheckEnergyFile("fibril_energy", &csv, 2, 30, stretch + bend));
  want_fraction = (stretch + bend) / (stretch + bend + link);
  CheckReport(CheckClose(CommentValue(&csv, "fibril_energy_fraction="), want_fraction, 1e-12, 1), "fibril_energy_file_reports_fraction", "%.17g in the file, want %.17g", (double)CommentValue(&csv, "fibril_energy_fraction="), (double)want_fraction);
  CheckReport(CheckClose(CommentValue(&csv, "strain="), 0.05, 1e-12, 1), "fibril_energy_file_reports_strain", "comment \"%s\"", csv.comment);
  PetscCall(Path(dir, "link_energy_0.0500.csv", path));
  PetscCall(ReadCSV(path, &csv));
  PetscCall(CheckEnergyFile("link_energy", &csv, 1, 30, link));
  /* One link: its energy is the maximum, so it sits in the last bin. */
  CheckReport((PetscBool)(csv.n_rows == 30 && csv.row[29][2] == 1), "link_energy_single_link_in_last_bin", "last-bin count %g", csv.n_rows ? csv.row[csv.n_rows - 1][2] : -1.0);

  PetscCall(FNFibrilEnergyFraction(energy, x, &fraction));
  CheckReport((PetscBool)(CheckClose(fraction, want_fraction, 1e-14, 1) && fraction > 0 && fraction < 1), "fibril_energy_fraction_matches_terms", "fraction %.17g, want %.17g", (double)fraction, (double)want_fraction);

  /* A bin width that does not divide 90: the last bin is cut at 90. */
  PetscCall(PetscOptionsSetValue(NULL, "-observe_angle_bin", "7"));
  PetscCall(PetscOptionsSetValue(NULL, "-observe_energy_bins", "4"));
  PetscCall(FNObserve(energy, x, -0.125, dir));
  PetscCall(Path(dir, "angles_-0.1250.csv", path));
  PetscCall(ReadCSV(path, &csv));
  CheckReport((PetscBool)(csv.parsed && csv.n_rows == 13 && csv.row[12][0] == 84 && csv.row[12][1] == 90 && csv.row[12][2] == 2 && csv.row[0][2] == 2), "angles_bin_7_degrees_last_bin_cut_at_90", "%" PetscInt_FMT " rows, last [%g, %g] count %g",
              csv.n_rows, csv.n_rows ? csv.row[csv.n_rows - 1][0] : -1.0, csv.n_rows ? csv.row[csv.n_rows - 1][1] : -1.0, csv.n_rows ? csv.row[csv.n_rows - 1][2] : -1.0);
  PetscCall(Path(dir, "fibril_energy_-0.1250.csv", path));
  PetscCall(ReadCSV(path, &csv));
  PetscCall(CheckEnergyFile("fibril_energy_4_bins", &csv, 2, 4, stretch + bend));

  /* VTK: 6 points, 4 segments then 4 link springs. */
  PetscCall(Path(dir, "network.vtk", path));
  PetscCall(FNWriteVTK(energy, NULL, x, path));
  PetscCall(ReadVTK(path, &vtk));
  CheckReport((PetscBool)(vtk.parsed && vtk.n_points == 6 && vtk.n_lines == 8 && vtk.line_size == 24 && vtk.bad_cells == 0 && vtk.n_cell_data == 8 && vtk.n_point_data == 6 && vtk.cell_found == 7 && vtk.point_found == 7), "vtk_counts_consistent",
              "parsed %d, POINTS %" PetscInt_FMT ", LINES %" PetscInt_FMT " %" PetscInt_FMT ", bad cells %" PetscInt_FMT ", CELL_DATA %" PetscInt_FMT ", POINT_DATA %" PetscInt_FMT ", arrays %" PetscInt_FMT "/%" PetscInt_FMT, (int)vtk.parsed,
              vtk.n_points, vtk.n_lines, vtk.line_size, vtk.bad_cells, vtk.n_cell_data, vtk.n_point_data, vtk.cell_found, vtk.point_found);
  if (vtk.parsed && vtk.n_lines == 8) {
    PetscReal d[3], r;
    for (PetscInt l = 0; l < 8; l++) {
      const PetscInt kind = (PetscInt)vtk.cell[0][l];
      if (kind != (l < 4 ? 0 : 1)) kinds_ordered = PETSC_FALSE;
      sum_kind[kind != 0]++;
      energy_by_kind[kind != 0] += vtk.cell[2][l];
    }
    for (PetscInt n = 0; n < 6; n++) {
      bend_sum += vtk.point[2][n];
      if (vtk.point[0][n] != net->fibril[n] || vtk.point[1][n] != net->grip[n]) points_match = PETSC_FALSE;
    }
    PetscCall(FNSeparation(x, 1, 2, d, &r));
    strain0 = (r - 0.15) / 0.15;
    CheckReport(kinds_ordered, "vtk_segments_then_link_springs", "kind per line not 0,0,0,0,1,1,1,1");
    CheckReport((PetscBool)(CheckClose(energy_by_kind[0], stretch, 1e-8, stretch) && CheckClose(energy_by_kind[1], link, 1e-8, link) && CheckClose(bend_sum, bend, 1e-8, bend)), "vtk_energies_sum_to_terms",
                "segments %g (stretch %g), springs %g (link %g), nodes %g (bend %g)", (double)energy_by_kind[0], (double)stretch, (double)energy_by_kind[1], (double)link, (double)bend_sum, (double)bend);
    CheckReport(CheckClose(vtk.cell[1][1], strain0, 1e-8, strain0), "vtk_segment_strain", "segment 1 strain %.17g, want %.17g", (double)vtk.cell[1][1], (double)strain0);
    CheckReport(points_match, "vtk_point_fibril_and_grip", "fibril or grip differs from the network");
  }
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* No links at all, and a run without elastic terms: valid files, zero counts
   where the set is empty, zero energies in the first bin, never NaN. */
static PetscErrorCode CheckEmptyAndZero(const char *dir)
{
  FNNetwork net;
  FNEnergy  energy;
  PetscReal x[18], fraction, d[3], r, strain1;
  CSV       csv;
  char      path[PETSC_MAX_PATH_LEN];
  VTK       vtk;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(BuildTwoFibrils(PETSC_FALSE, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  Displace(net, x);
  PetscCall(FNObserve(energy, x, 0.1, dir));
  PetscCall(Path(dir, "link_energy_0.1000.csv", path));
  PetscCall(ReadCSV(path, &csv));
  CheckReport((PetscBool)(csv.parsed && csv.finite && csv.n_rows == 30 && CountSum(&csv) == 0 && CommentValue(&csv, "mean_pJ=") == 0), "no_links_valid_file_zero_counts", "parsed %d, finite %d, %" PetscInt_FMT " rows, count sum %g, comment \"%s\"",
              (int)csv.parsed, (int)csv.finite, csv.n_rows, (double)CountSum(&csv), csv.comment);
  for (PetscInt r = 0; r < csv.n_rows; r++)
    if (csv.row[r][3] != 0) csv.finite = PETSC_FALSE;
  CheckReport(csv.finite, "no_links_zero_density", "a nonzero density in an empty histogram");
  PetscCall(FNFibrilEnergyFraction(energy, x, &fraction));
  CheckReport((PetscBool)(fraction == 1), "no_links_fraction_one", "fraction %.17g", (double)fraction);
  PetscCall(Path(dir, "network_no_links.vtk", path));
  PetscCall(FNWriteVTK(energy, NULL, x, path));
  PetscCall(ReadVTK(path, &vtk));
  CheckReport((PetscBool)(vtk.parsed && vtk.n_points == 6 && vtk.n_lines == 4 && vtk.n_cell_data == 4), "no_links_vtk_counts", "parsed %d, POINTS %" PetscInt_FMT ", LINES %" PetscInt_FMT, (int)vtk.parsed, vtk.n_points, vtk.n_lines);
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));

  /* Only repulsion selected: no elastic energy anywhere. */
  PetscCall(PetscOptionsSetValue(NULL, "-terms", "repulsion"));
  PetscCall(BuildTwoFibrils(PETSC_TRUE, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  Displace(net, x);
  PetscCall(FNObserve(energy, x, 0.2, dir));
  PetscCall(Path(dir, "fibril_energy_0.2000.csv", path));
  PetscCall(ReadCSV(path, &csv));
  CheckReport((PetscBool)(csv.parsed && csv.finite && csv.n_rows == 30 && csv.row[0][2] == 2 && CountSum(&csv) == 2 && csv.row[0][1] > 0), "absent_terms_zero_energies_in_first_bin", "parsed %d, finite %d, %" PetscInt_FMT " rows, first-bin count %g",
              (int)csv.parsed, (int)csv.finite, csv.n_rows, csv.n_rows ? csv.row[0][2] : -1.0);
  PetscCall(Path(dir, "link_energy_0.2000.csv", path));
  PetscCall(ReadCSV(path, &csv));
  CheckReport((PetscBool)(csv.parsed && csv.finite && CountSum(&csv) == 1 && CommentValue(&csv, "fibril_energy_fraction=") == 0), "absent_terms_link_file_valid", "parsed %d, finite %d, comment \"%s\"", (int)csv.parsed, (int)csv.finite, csv.comment);
  PetscCall(FNFibrilEnergyFraction(energy, x, &fraction));
  CheckReport((PetscBool)(fraction == 0), "absent_terms_fraction_zero", "fraction %.17g", (double)fraction);
  PetscCall(FNSeparation(x, 1, 2, d, &r));
  strain1 = (r - 0.15) / 0.15;
  PetscCall(Path(dir, "network_repulsion.vtk", path));
  PetscCall(FNWriteVTK(energy, NULL, x, path));
  PetscCall(ReadVTK(path, &vtk));
  CheckReport((PetscBool)(vtk.parsed && vtk.n_lines == 8 && vtk.cell[2][0] == 0 && CheckClose(vtk.cell[1][1], strain1, 1e-8, strain1)), "absent_terms_vtk_geometric_strain_zero_energy", "parsed %d, energy %g, strain %.17g (want %.17g)",
              (int)vtk.parsed, (double)vtk.cell[2][0], (double)vtk.cell[1][1], (double)strain1);
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  char dir[PETSC_MAX_PATH_LEN] = "/tmp/fibrilnet_observe_XXXXXX";

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscMkdtemp(dir));
  PetscCall(CheckDisplaced(dir));
  PetscCall(PetscRMTree(dir));
  PetscCall(PetscStrcpy(dir, "/tmp/fibrilnet_observe_XXXXXX"));
  PetscCall(PetscMkdtemp(dir));
  PetscCall(CheckEmptyAndZero(dir));
  PetscCall(PetscRMTree(dir));
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscFinalize());
  return 0;
}
