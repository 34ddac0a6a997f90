/* The paper's observables at one strain (angle histogram, distributions of
   elastic energy per fibril and per cross-link, the fibrils' share of the
   elastic energy) and VTK snapshots. Everything is read from positions x and
   the terms' per-element state; nothing here changes the energy or x. Terms
   are looked up by name, and a term left out by -terms counts as zero energy. */
#include "fibrilnet.h"

typedef struct {
  PetscReal angle_bin;   /* degrees */
  PetscInt  energy_bins; /* linear bins from 0 to the maximum */
} ObserveOptions;

static PetscErrorCode ObserveOptionsFromOptions(ObserveOptions *o)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Observables", NULL);
  o->angle_bin = 5;
  PetscCall(PetscOptionsReal("-observe_angle_bin", "Bin width of the segment-angle histogram (degrees, 0-90]", NULL, o->angle_bin, &o->angle_bin, NULL));
  o->energy_bins = 30;
  PetscCall(PetscOptionsInt("-observe_energy_bins", "Number of bins of the energy-per-fibril and energy-per-link histograms", NULL, o->energy_bins, &o->energy_bins, NULL));
  PetscOptionsEnd();
  PetscCheck(o->angle_bin > 0 && o->angle_bin <= 90, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-observe_angle_bin %g: must be in (0, 90] degrees", (double)o->angle_bin);
  PetscCheck(o->energy_bins >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-observe_energy_bins %" PetscInt_FMT ": must be at least 1", o->energy_bins);
  PetscFunctionReturn(0);
}

/* The term called name, or NULL when -terms left it out. */
static FNTerm FindTerm(FNEnergy energy, const char name[])
{
  const PetscInt t = FNEnergyTermIndex(energy, name);
  return t >= 0 ? energy->term[t] : NULL;
}

/* Per-element energy and strain of the term called name, which must have
   n_expected elements; both arrays are NULL when the term is absent. */
static PetscErrorCode TermElementState(FNEnergy energy, const char name[], PetscInt n_expected, const PetscReal *x, PetscReal **element_energy, PetscReal **element_strain)
{
  const FNTerm term = FindTerm(energy, name);

  PetscFunctionBeginUser;
  *element_energy = NULL;
  if (element_strain) *element_strain = NULL;
  if (!term) PetscFunctionReturn(0);
  PetscCheck(term->n_elements == n_expected, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE, "Term %s has %" PetscInt_FMT " elements but the network has %" PetscInt_FMT, name, term->n_elements, n_expected);
  PetscCall(PetscMalloc1(PetscMax(n_expected, 1), element_energy));
  if (element_strain) PetscCall(PetscMalloc1(PetscMax(n_expected, 1), element_strain));
  PetscCall(term->ops.element_state(term, x, *element_energy, element_strain ? *element_strain : NULL));
  PetscFunctionReturn(0);
}

/* Elastic energy per fibril (stretch of its segments + bending at its
   interior nodes) and per cross-link (its four springs), pJ. */
typedef struct {
  PetscInt   n_fibrils, n_links;
  PetscReal *fibril, *link; /* n_fibrils and n_links values */
} EnergyPartition;

static PetscErrorCode EnergyPartitionCompute(FNEnergy energy, const PetscReal *x, EnergyPartition *p)
{
  const FNNetwork net = energy->net;
  PetscReal      *stretch, *bend, *link;

  PetscFunctionBeginUser;
  p->n_fibrils = net->n_fibrils;
  p->n_links   = net->n_links;
  PetscCall(PetscCalloc2(PetscMax(p->n_fibrils, 1), &p->fibril, PetscMax(p->n_links, 1), &p->link));
  PetscCall(TermElementState(energy, "stretch", net->n_segments, x, &stretch, NULL));
  PetscCall(TermElementState(energy, "bend", net->n_bends, x, &bend, NULL));
  PetscCall(TermElementState(energy, "link", FN_LINK_SPRINGS * net->n_links, x, &link, NULL));
  if (stretch) {
    for (PetscInt s = 0; s < net->n_segments; s++) {
      const PetscInt f = net->fibril[net->segment[2 * s]];
      PetscCheck(f >= 0 && f < p->n_fibrils, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Segment %" PetscInt_FMT " belongs to fibril %" PetscInt_FMT " of %" PetscInt_FMT, s, f, p->n_fibrils);
      p->fibril[f] += stretch[s];
    }
  }
  if (bend) {
    for (PetscInt b = 0; b < net->n_bends; b++) {
      const PetscInt f = net->fibril[net->bend[3 * b + 1]];
      PetscCheck(f >= 0 && f < p->n_fibrils, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Bend %" PetscInt_FMT " belongs to fibril %" PetscInt_FMT " of %" PetscInt_FMT, b, f, p->n_fibrils);
      p->fibril[f] += bend[b];
    }
  }
  if (link) {
    /* Intact links only: broken ones are no longer part of the distribution. */
    p->n_links = 0;
    for (PetscInt l = 0; l < net->n_links; l++) {
      if (net->link_broken[l]) continue;
      for (PetscInt k = 0; k < FN_LINK_SPRINGS; k++) p->link[p->n_links] += link[FN_LINK_SPRINGS * l + k];
      p->n_links++;
    }
  }
  PetscCall(PetscFree(stretch));
  PetscCall(PetscFree(bend));
  PetscCall(PetscFree(link));
  PetscFunctionReturn(0);
}

static PetscErrorCode EnergyPartitionDestroy(EnergyPartition *p)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(p->fibril, p->link));
  PetscFunctionReturn(0);
}

/* ---- angle histogram ---- */

typedef struct {
  PetscReal strain, width;
  PetscInt  n_bins, n_segments;
  PetscInt *count;
} AngleHistogram;

/* θ in [0, 90] degrees between the segment p-q and the y axis. */
static PetscErrorCode SegmentAngle(const PetscReal *x, PetscInt p, PetscInt q, PetscReal *theta)
{
  PetscReal d[3], r;

  PetscFunctionBeginUser;
  PetscCall(FNSeparation(x, p, q, d, &r));
  *theta = PetscAcosReal(PetscMin(PetscAbsReal(d[1]) / r, 1.0)) * 180 / PETSC_PI;
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteAngles(FILE *f, const void *ctx)
{
  const AngleHistogram *h = (const AngleHistogram *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "# strain=%.9g segments=%" PetscInt_FMT " bin_deg=%.9g (angle between segment and the loading axis y; an isotropic network gives fraction ~ sin(theta))\n", (double)h->strain, h->n_segments, (double)h->width);
  fprintf(f, "theta_low_deg,theta_high_deg,count,fraction\n");
  for (PetscInt b = 0; b < h->n_bins; b++) {
    const PetscReal low = b * h->width, high = PetscMin((b + 1) * h->width, 90.0);
    fprintf(f, "%.9g,%.9g,%" PetscInt_FMT ",%.9g\n", (double)low, (double)high, h->count[b], h->n_segments ? (double)h->count[b] / (double)h->n_segments : 0.0);
  }
  PetscFunctionReturn(0);
}

/* ---- energy histograms ---- */

typedef struct {
  const char      *what; /* "fibrils" or "links" */
  PetscReal        strain;
  PetscInt         n, n_bins;
  const PetscReal *value; /* n energies, pJ */
  PetscReal        fibril_fraction;
} EnergyHistogram;

/* Linear bins from 0 to the maximum energy; when every energy is 0 (or the
   set is empty) the bins span a nominal 0-1 pJ so no width is zero. */
static PetscErrorCode WriteEnergies(FILE *f, const void *ctx)
{
  const EnergyHistogram *h     = (const EnergyHistogram *)ctx;
  PetscReal              total = 0, maximum = 0, mean, upper, width;
  PetscInt              *count;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < h->n; i++) {
    total += h->value[i];
    maximum = PetscMax(maximum, h->value[i]);
  }
  mean  = h->n ? total / h->n : 0;
  upper = maximum > 0 ? maximum : 1;
  width = upper / h->n_bins;
  PetscCall(PetscCalloc1(h->n_bins, &count));
  for (PetscInt i = 0; i < h->n; i++) {
    const PetscInt b = (PetscInt)PetscFloorReal(h->value[i] / width);
    count[PetscMin(PetscMax(b, 0), h->n_bins - 1)]++;
  }
  fprintf(f, "# strain=%.9g %s=%" PetscInt_FMT " total_pJ=%.17g mean_pJ=%.17g max_pJ=%.17g fibril_energy_fraction=%.17g (for an exponential distribution the mean is its decay scale)\n", (double)h->strain, h->what, h->n, (double)total, (double)mean,
          (double)maximum, (double)h->fibril_fraction);
  fprintf(f, "energy_low_pJ,energy_high_pJ,count,density\n");
  for (PetscInt b = 0; b < h->n_bins; b++) {
    const PetscReal low = b * width, high = b + 1 == h->n_bins ? upper : (b + 1) * width;
    fprintf(f, "%.9g,%.9g,%" PetscInt_FMT ",%.9g\n", (double)low, (double)high, count[b], h->n ? (double)count[b] / ((double)h->n * (double)width) : 0.0);
  }
  PetscCall(PetscFree(count));
  PetscFunctionReturn(0);
}

PetscErrorCode FNObserve(FNEnergy energy, const PetscReal *x, PetscReal strain, const char dir[])
{
  const FNNetwork net = energy->net;
  ObserveOptions  options;
  AngleHistogram  angles;
  EnergyPartition partition;
  EnergyHistogram histogram;
  PetscBool       exists;
  char            path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(ObserveOptionsFromOptions(&options));
  PetscCall(PetscTestDirectory(dir, 'r', &exists));
  if (!exists) PetscCall(PetscMkdir(dir));

  angles.strain     = strain;
  angles.width      = options.angle_bin;
  angles.n_bins     = (PetscInt)PetscCeilReal(90 / options.angle_bin - 1e-9);
  angles.n_bins     = PetscMax(angles.n_bins, 1);
  angles.n_segments = 0;
  PetscCall(PetscCalloc1(angles.n_bins, &angles.count));
  for (PetscInt s = 0; s < net->n_segments; s++) {
    PetscReal theta = 0;
    if (net->segment_broken[s]) continue;
    angles.n_segments++;
    PetscCall(SegmentAngle(x, net->segment[2 * s], net->segment[2 * s + 1], &theta));
    angles.count[PetscMin((PetscInt)PetscFloorReal(theta / options.angle_bin), angles.n_bins - 1)]++;
  }
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/angles_%.4f.csv", dir, (double)strain));
  PetscCall(FNFileWrite(path, WriteAngles, &angles));
  PetscCall(PetscFree(angles.count));

  PetscCall(EnergyPartitionCompute(energy, x, &partition));
  histogram.strain = strain;
  histogram.n_bins = options.energy_bins;
  PetscCall(FNFibrilEnergyFraction(energy, x, &histogram.fibril_fraction));
  histogram.what  = "fibrils";
  histogram.n     = partition.n_fibrils;
  histogram.value = partition.fibril;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/fibril_energy_%.4f.csv", dir, (double)strain));
  PetscCall(FNFileWrite(path, WriteEnergies, &histogram));
  histogram.what  = "links";
  histogram.n     = partition.n_links;
  histogram.value = partition.link;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/link_energy_%.4f.csv", dir, (double)strain));
  PetscCall(FNFileWrite(path, WriteEnergies, &histogram));
  PetscCall(EnergyPartitionDestroy(&partition));
  PetscFunctionReturn(0);
}

PetscErrorCode FNFibrilEnergyFraction(FNEnergy energy, const PetscReal *x, PetscReal *fraction)
{
  PetscReal term_energy[FN_MAX_TERMS], total;

  PetscFunctionBeginUser;
  PetscCall(FNEnergyEvaluate(energy, x, term_energy, &total, NULL));
  *fraction = FNEnergyFibrilFraction(energy, term_energy);
  PetscFunctionReturn(0);
}

/* ---- VTK ---- */

typedef struct {
  FNNetwork        net;
  const PetscReal *x;
  PetscInt         n_lines;
  PetscReal       *strain, *energy; /* per line: segments, then link springs */
  PetscReal       *ratio;           /* per line: strain / threshold of its element (0: cannot break) */
  PetscReal       *bend_energy;     /* per node: bending energy at the node (pJ) */
} VTKData;

/* Line l (segments first, then link springs) was removed by fracture. */
static PetscBool LineBroken(FNNetwork net, PetscInt l)
{
  return l < net->n_segments ? net->segment_broken[l] : net->link_broken[(l - net->n_segments) / FN_LINK_SPRINGS];
}

static const PetscInt *LineNodes(FNNetwork net, PetscInt l)
{
  return l < net->n_segments ? &net->segment[2 * l] : &net->link_spring[2 * (l - net->n_segments)];
}

static PetscInt BrokenLines(const VTKData *v)
{
  PetscInt n = 0;

  for (PetscInt l = 0; l < v->n_lines; l++)
    if (LineBroken(v->net, l)) n++;
  return n;
}

/* The cell arrays, in file order: name, integer or not, value of line l. */
#define VTK_CELL_ARRAYS 5
static const char *const cell_array_name[VTK_CELL_ARRAYS] = {"kind", "broken", "strain", "strain_over_threshold", "energy"};

static double CellValue(const VTKData *v, PetscInt a, PetscInt l)
{
  switch (a) {
  case 0:
    return l < v->net->n_segments ? 0 : 1;
  case 1:
    return LineBroken(v->net, l) ? 1 : 0;
  case 2:
    return (double)v->strain[l];
  case 3:
    return (double)v->ratio[l];
  default:
    return (double)v->energy[l];
  }
}

#define VTK_POINT_ARRAYS 3
static const char *const point_array_name[VTK_POINT_ARRAYS] = {"fibril", "grip", "bend_energy"};

static double PointValue(const VTKData *v, PetscInt a, PetscInt n)
{
  return a == 0 ? (double)v->net->fibril[n] : a == 1 ? (double)v->net->grip[n] : (double)v->bend_energy[n];
}

/* Legacy ASCII VTK; every element is a line, broken ones flagged. */
static PetscErrorCode WriteVTK(FILE *f, const void *ctx)
{
  const VTKData  *v         = (const VTKData *)ctx;
  const FNNetwork net       = v->net;
  const PetscInt  n_springs = FN_LINK_SPRINGS * net->n_links;

  PetscFunctionBeginUser;
  fprintf(f, "# vtk DataFile Version 3.0\n");
  fprintf(f, "fibrilnet network: %" PetscInt_FMT " nodes, %" PetscInt_FMT " segments, %" PetscInt_FMT " link springs, %" PetscInt_FMT " lines broken; um, pJ\n", net->n_nodes, net->n_segments, n_springs, BrokenLines(v));
  fprintf(f, "ASCII\nDATASET POLYDATA\n");
  fprintf(f, "POINTS %" PetscInt_FMT " double\n", net->n_nodes);
  for (PetscInt n = 0; n < net->n_nodes; n++) fprintf(f, "%.9g %.9g %.9g\n", (double)v->x[3 * n], (double)v->x[3 * n + 1], (double)v->x[3 * n + 2]);
  fprintf(f, "LINES %" PetscInt_FMT " %" PetscInt_FMT "\n", v->n_lines, 3 * v->n_lines);
  for (PetscInt l = 0; l < v->n_lines; l++) fprintf(f, "2 %" PetscInt_FMT " %" PetscInt_FMT "\n", LineNodes(net, l)[0], LineNodes(net, l)[1]);
  fprintf(f, "CELL_DATA %" PetscInt_FMT "\n", v->n_lines);
  for (PetscInt a = 0; a < VTK_CELL_ARRAYS; a++) {
    fprintf(f, "SCALARS %s %s 1\nLOOKUP_TABLE default\n", cell_array_name[a], a < 2 ? "int" : "double");
    for (PetscInt l = 0; l < v->n_lines; l++) fprintf(f, "%.9g\n", CellValue(v, a, l));
  }
  fprintf(f, "POINT_DATA %" PetscInt_FMT "\n", net->n_nodes);
  for (PetscInt a = 0; a < VTK_POINT_ARRAYS; a++) {
    fprintf(f, "SCALARS %s %s 1\nLOOKUP_TABLE default\n", point_array_name[a], a < 2 ? "int" : "double");
    for (PetscInt n = 0; n < net->n_nodes; n++) fprintf(f, "%.9g\n", PointValue(v, a, n));
  }
  PetscFunctionReturn(0);
}

/* The same content as VTK XML PolyData (ASCII), which ParaView's .pvd time
   series can list (it reads XML files only). */
static PetscErrorCode WriteVTP(FILE *f, const void *ctx)
{
  const VTKData  *v   = (const VTKData *)ctx;
  const FNNetwork net = v->net;

  PetscFunctionBeginUser;
  fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
  fprintf(f, "<Piece NumberOfPoints=\"%" PetscInt_FMT "\" NumberOfVerts=\"0\" NumberOfLines=\"%" PetscInt_FMT "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n", net->n_nodes, v->n_lines);
  fprintf(f, "<PointData Scalars=\"fibril\">\n");
  for (PetscInt a = 0; a < VTK_POINT_ARRAYS; a++) {
    fprintf(f, "<DataArray type=\"%s\" Name=\"%s\" format=\"ascii\">\n", a < 2 ? "Int32" : "Float64", point_array_name[a]);
    for (PetscInt n = 0; n < net->n_nodes; n++) fprintf(f, "%.9g\n", PointValue(v, a, n));
    fprintf(f, "</DataArray>\n");
  }
  fprintf(f, "</PointData>\n<CellData Scalars=\"kind\">\n");
  for (PetscInt a = 0; a < VTK_CELL_ARRAYS; a++) {
    fprintf(f, "<DataArray type=\"%s\" Name=\"%s\" format=\"ascii\">\n", a < 2 ? "Int32" : "Float64", cell_array_name[a]);
    for (PetscInt l = 0; l < v->n_lines; l++) fprintf(f, "%.9g\n", CellValue(v, a, l));
    fprintf(f, "</DataArray>\n");
  }
  fprintf(f, "</CellData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
  for (PetscInt n = 0; n < net->n_nodes; n++) fprintf(f, "%.9g %.9g %.9g\n", (double)v->x[3 * n], (double)v->x[3 * n + 1], (double)v->x[3 * n + 2]);
  fprintf(f, "</DataArray>\n</Points>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (PetscInt l = 0; l < v->n_lines; l++) fprintf(f, "%" PetscInt_FMT " %" PetscInt_FMT "\n", LineNodes(net, l)[0], LineNodes(net, l)[1]);
  fprintf(f, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
  for (PetscInt l = 0; l < v->n_lines; l++) fprintf(f, "%" PetscInt_FMT "\n", 2 * (l + 1));
  fprintf(f, "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n");
  PetscFunctionReturn(0);
}

/* Strain (r - rest)/rest and energy of n pair elements into strain[], energy[]:
   from the term called name when present, geometric strain and zero energy
   when -terms left it out. */
static PetscErrorCode PairLineState(FNEnergy energy, const char name[], const PetscReal *x, PetscInt n, const PetscInt *pair, const PetscReal *rest, PetscReal *strain, PetscReal *line_energy)
{
  PetscReal *term_energy, *term_strain;

  PetscFunctionBeginUser;
  PetscCall(TermElementState(energy, name, n, x, &term_energy, &term_strain));
  for (PetscInt e = 0; e < n; e++) {
    if (term_energy) {
      strain[e]      = term_strain[e];
      line_energy[e] = term_energy[e];
    } else {
      PetscReal d[3], r;
      PetscCall(FNSeparation(x, pair[2 * e], pair[2 * e + 1], d, &r));
      strain[e]      = (r - rest[e]) / rest[e];
      line_energy[e] = 0;
    }
  }
  PetscCall(PetscFree(term_energy));
  PetscCall(PetscFree(term_strain));
  PetscFunctionReturn(0);
}

PetscErrorCode FNWriteVTK(FNEnergy energy, FNFracture fracture, const PetscReal *x, const char path[])
{
  const FNNetwork net       = energy->net;
  const PetscInt  n_springs = FN_LINK_SPRINGS * net->n_links;
  VTKData         v;
  PetscReal      *bend, *link_ratio;
  size_t          length;

  PetscFunctionBeginUser;
  v.net     = net;
  v.x       = x;
  v.n_lines = net->n_segments + n_springs;
  PetscCall(PetscMalloc3(PetscMax(v.n_lines, 1), &v.strain, PetscMax(v.n_lines, 1), &v.energy, PetscMax(v.n_lines, 1), &v.ratio));
  PetscCall(PetscCalloc1(PetscMax(net->n_nodes, 1), &v.bend_energy));
  PetscCall(PairLineState(energy, "stretch", x, net->n_segments, net->segment, net->segment_rest, v.strain, v.energy));
  PetscCall(PairLineState(energy, "link", x, n_springs, net->link_spring, net->link_rest, v.strain + net->n_segments, v.energy + net->n_segments));
  PetscCall(TermElementState(energy, "bend", net->n_bends, x, &bend, NULL));
  if (bend)
    for (PetscInt b = 0; b < net->n_bends; b++) v.bend_energy[net->bend[3 * b + 1]] += bend[b];
  /* The critical ratio per element, on each of a link's springs; a broken
     element carries no energy (its terms are gone), its strain is the
     distance its ends have moved apart. */
  PetscCall(PetscArrayzero(v.ratio, v.n_lines));
  if (fracture) {
    PetscCall(PetscMalloc1(PetscMax(net->n_links, 1), &link_ratio));
    PetscCall(FNFractureElementRatios(fracture, x, link_ratio, v.ratio));
    for (PetscInt k = 0; k < n_springs; k++) v.ratio[net->n_segments + k] = link_ratio[k / FN_LINK_SPRINGS];
    PetscCall(PetscFree(link_ratio));
  }
  for (PetscInt l = 0; l < v.n_lines; l++) {
    v.ratio[l] += 0; /* no -0 in the file */
    if (LineBroken(net, l)) {
      const PetscReal rest = l < net->n_segments ? net->segment_rest[l] : net->link_rest[l - net->n_segments];
      PetscReal       d[3], r;
      PetscCall(FNSeparation(x, LineNodes(net, l)[0], LineNodes(net, l)[1], d, &r));
      v.strain[l] = (r - rest) / rest;
      v.energy[l] = 0;
    }
  }
  PetscCall(PetscStrlen(path, &length));
  PetscCall(FNFileWrite(path, length > 4 && !strcmp(path + length - 4, ".vtp") ? WriteVTP : WriteVTK, &v));
  PetscCall(PetscFree(bend));
  PetscCall(PetscFree3(v.strain, v.energy, v.ratio));
  PetscCall(PetscFree(v.bend_energy));
  PetscFunctionReturn(0);
}

/* A ParaView collection: one DataSet per file, its time the strain. */
typedef struct {
  PetscInt           n;
  const char *const *files;
  const PetscReal   *times;
} Series;

static PetscErrorCode WriteSeries(FILE *f, const void *ctx)
{
  const Series *s = (const Series *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n");
  for (PetscInt i = 0; i < s->n; i++) fprintf(f, "<DataSet timestep=\"%.10g\" group=\"\" part=\"0\" file=\"%s\"/>\n", (double)s->times[i], s->files[i]);
  fprintf(f, "</Collection>\n</VTKFile>\n");
  PetscFunctionReturn(0);
}

PetscErrorCode FNWriteVTKSeries(const char path[], PetscInt n, const char *const files[], const PetscReal times[])
{
  Series s = {n, files, times};

  PetscFunctionBeginUser;
  PetscCall(FNFileWrite(path, WriteSeries, &s));
  PetscFunctionReturn(0);
}
