/* fibrilnet ramp: the quasi-static strain ramp of one network, generated or
   read (-net). Writes DIR/curve.csv (one row per equilibrium), observables
   and VTK snapshots at chosen strains, and one progress line per increment. */
#include "fibrilnet.h"

typedef struct {
  char       dir[PETSC_MAX_PATH_LEN];
  FNEnergy   energy;
  PetscInt   n_rows, capacity;
  FNRampRow *rows;
  PetscReal *observe, *snapshot;
  PetscInt   n_observe, n_snapshot;
  FNFracture fracture;  /* NULL when breaking is off */
  PetscInt   n_written; /* breaks already in DIR/breaks.csv */
} RampOutput;

static PetscErrorCode WriteCurve(FILE *f, const void *ctx)
{
  const RampOutput  *out = (const RampOutput *)ctx;
  const char *const *names;
  PetscInt           n_names;

  PetscFunctionBeginUser;
  PetscCall(FNTermNames(&n_names, &names));
  fprintf(f, "strain,stress");
  for (PetscInt i = 0; i < n_names; i++) fprintf(f, ",energy_%s", names[i]);
  fprintf(f, ",energy_total,fibril_energy_fraction,newton_its,linear_its,factorizations,gradient_norm,relative_gradient,seconds%s,lowest_curvature\n", out->fracture ? ",broken_links,broken_segments" : "");
  for (PetscInt r = 0; r < out->n_rows; r++) {
    const FNRampRow *row = &out->rows[r];
    fprintf(f, "%.10g,%.10g", (double)row->strain, (double)row->stress);
    for (PetscInt i = 0; i < n_names; i++) {
      const PetscInt t = FNEnergyTermIndex(out->energy, names[i]);
      fprintf(f, ",%.10g", (double)(t >= 0 ? row->term_energy[t] : 0));
    }
    fprintf(f, ",%.10g,%.6g,%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT ",%.4g,%.4g,%.4g", (double)row->energy, (double)row->fibril_fraction, row->newton_its, row->linear_its, row->factorizations, (double)row->gradient_norm,
            (double)row->relative_gradient, (double)row->seconds);
    if (out->fracture) fprintf(f, ",%" PetscInt_FMT ",%" PetscInt_FMT, row->broken_links, row->broken_segments);
    fprintf(f, ",%.6g\n", (double)row->lowest_curvature);
  }
  PetscFunctionReturn(0);
}

static PetscBool IsListed(PetscReal strain, const PetscReal *list, PetscInt n)
{
  for (PetscInt i = 0; i < n; i++)
    if (PetscAbsReal(list[i] - strain) <= 1e-9 * PetscMax(1, PetscAbsReal(strain))) return PETSC_TRUE;
  return PETSC_FALSE;
}

static PetscErrorCode Monitor(FNRamp ramp, const FNRampRow *row, const PetscReal *x, void *ctx)
{
  RampOutput *out = (RampOutput *)ctx;
  char        path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  if (out->n_rows == out->capacity) {
    FNRampRow *grown;
    out->capacity = PetscMax(2 * out->capacity, 64);
    PetscCall(PetscMalloc1(out->capacity, &grown));
    PetscCall(PetscArraycpy(grown, out->rows, out->n_rows));
    PetscCall(PetscFree(out->rows));
    out->rows = grown;
  }
  out->rows[out->n_rows++] = *row;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/curve.csv", out->dir));
  PetscCall(FNFileWrite(path, WriteCurve, out));
  if (out->fracture && row->broken_links + row->broken_segments != out->n_written) {
    PetscCall(FNFractureWrite(out->fracture, out->dir));
    out->n_written = row->broken_links + row->broken_segments;
  }
  if (IsListed(row->strain, out->observe, out->n_observe)) PetscCall(FNObserve(out->energy, x, row->strain, out->dir));
  if (IsListed(row->strain, out->snapshot, out->n_snapshot)) {
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/snapshot_%.4f.vtk", out->dir, (double)row->strain));
    PetscCall(FNWriteVTK(out->energy, x, path));
  }
  {
    /* The time left to the end of the strain path, at the pace so far; with
       breaking that is a bound (the sample usually fails first), and the
       re-solves of an avalanche (progress 0) have none. */
    const PetscReal remaining  = row->progress > 0 ? row->seconds * (1 - row->progress) / row->progress : 0;
    char            broken[64] = "", left[48] = "";
    if (out->fracture) PetscCall(PetscSNPrintf(broken, sizeof(broken), "  broken %" PetscInt_FMT " links %" PetscInt_FMT " segments", row->broken_links, row->broken_segments));
    if (row->progress > 0)
      PetscCall(PetscSNPrintf(left, sizeof(left), out->fracture ? "  at most ~%.0f s more" : "  remaining ~%.0f s", (double)remaining));
    else if (row->strain != 0)
      PetscCall(PetscStrncpy(left, "  (re-solve after breaking)", sizeof(left)));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "strain %.5f  stress %10.5g MPa  newton %2" PetscInt_FMT "  cg %4" PetscInt_FMT "  factorizations %3" PetscInt_FMT "  |g|/g0 %8.2e  elapsed %7.1f s%s%s\n", (double)row->strain, (double)row->stress,
                          row->newton_its, row->linear_its, row->factorizations, (double)row->relative_gradient, (double)row->seconds, left, broken));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteSummary(FILE *f, const void *ctx)
{
  const FNRampSummary *s = (const FNRampSummary *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "failed,peak_stress_MPa,peak_strain,work_to_failure_MJ_per_m3,broken_links,broken_segments,avalanches\n");
  fprintf(f, "%d,%.10g,%.10g,%.10g,%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT "\n", (int)s->failed, (double)s->peak_stress, (double)s->peak_strain, (double)s->work, s->broken_links, s->broken_segments, s->avalanches);
  PetscFunctionReturn(0);
}

/* σ_c, the strain at the peak, the work, what broke; DIR/fracture.csv,
   the break files and a snapshot of the broken network. */
static PetscErrorCode ReportFracture(FNRamp ramp, RampOutput *out)
{
  FNRampSummary    s;
  const PetscReal *x;
  char             path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(FNRampGetSummary(ramp, &s));
  PetscCall(FNRampGetPositions(ramp, &x));
  PetscCall(FNFractureWrite(out->fracture, out->dir));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/fracture.csv", out->dir));
  PetscCall(FNFileWrite(path, WriteSummary, &s));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/broken.vtk", out->dir));
  PetscCall(FNWriteVTK(out->energy, x, path));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: strength sigma_c %.6g MPa at strain %.6g; work %.6g MJ/m^3; broken: %" PetscInt_FMT " links, %" PetscInt_FMT " segments in %" PetscInt_FMT " avalanches (%s/breaks.csv, %s/broken.vtk)\n",
                        s.failed ? "failed" : "not failed", (double)s.peak_stress, (double)s.peak_strain, (double)s.work, s.broken_links, s.broken_segments, s.avalanches, out->dir, out->dir));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCommandRamp(void)
{
  RampOutput  out;
  FNNetwork   net;
  FNRamp      ramp;
  PetscBool   completed, help;
  const char *message;
  PetscReal  *stops;
  char        net_out[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&out, sizeof(out)));
  PetscCall(PetscStrncpy(out.dir, "out", sizeof(out.dir)));
  PetscCall(FNOptionsListLength("-observe_strains", &out.n_observe));
  PetscCall(FNOptionsListLength("-snapshot_strains", &out.n_snapshot));
  PetscCall(PetscMalloc2(PetscMax(out.n_observe, 1), &out.observe, PetscMax(out.n_snapshot, 1), &out.snapshot));
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "fibrilnet ramp", NULL);
  PetscCall(PetscOptionsString("-out", "Directory for curve.csv, observables and snapshots", NULL, out.dir, out.dir, sizeof(out.dir), NULL));
  PetscCall(PetscOptionsRealArray("-observe_strains", "Strains at which to write the paper's observables (angles, energy per fibril and link)", NULL, out.observe, &out.n_observe, NULL));
  PetscCall(PetscOptionsRealArray("-snapshot_strains", "Strains at which to write VTK snapshots", NULL, out.snapshot, &out.n_snapshot, NULL));
  net_out[0] = 0;
  PetscCall(PetscOptionsString("-net_out", "At the end, write the deformed (and broken) network as a network file, to start another ramp from", NULL, net_out, net_out, sizeof(net_out), NULL));
  PetscOptionsEnd();
  PetscCall(FNMakeDirectory(out.dir));
  PetscCall(FNNetworkFromOptions(PETSC_COMM_WORLD, &net));
  PetscCall(FNEnergyCreate(net, &out.energy));
  PetscCall(FNRampCreate(out.energy, &ramp));
  PetscCall(PetscMalloc1(out.n_observe + out.n_snapshot + 1, &stops));
  PetscCall(PetscArraycpy(stops, out.observe, out.n_observe));
  PetscCall(PetscArraycpy(stops + out.n_observe, out.snapshot, out.n_snapshot));
  PetscCall(FNRampSetStops(ramp, out.n_observe + out.n_snapshot, stops));
  PetscCall(PetscFree(stops));
  PetscCall(FNRampGetFracture(ramp, &out.fracture));
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (help) {
    /* Every option has been read and listed: -help stops before the ramp. */
    completed = PETSC_TRUE;
    message   = "-help: options listed, no ramp run";
  } else
    PetscCall(FNRampRun(ramp, Monitor, &out, &completed, &message));
  if (out.fracture && !help) PetscCall(ReportFracture(ramp, &out));
  if (!help) {
    FNRampSummary s;
    PetscCall(FNRampGetSummary(ramp, &s));
    if (s.saddles_left || s.saddles_kept)
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "note: %" PetscInt_FMT " saddle points were left along their negative curvature; %" PetscInt_FMT " equilibria kept a negative lowest curvature (column lowest_curvature of curve.csv)\n", s.saddles_left,
                            s.saddles_kept));
    if (s.stalls_accepted)
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "note: %" PetscInt_FMT " equilibria were accepted where Newton stalled short of -ramp_rtol, with |g|/g0 up to %.3g (within -ramp_stall_rtol; column relative_gradient of curve.csv)\n", s.stalls_accepted,
                            (double)s.worst_stall));
  }
  if (net_out[0] && !help) {
    /* The last equilibrium's positions, its broken elements left out. */
    const PetscReal *x;
    PetscCall(FNRampGetPositions(ramp, &x));
    PetscCall(PetscArraycpy(net->x, x, 3 * net->n_nodes));
    PetscCall(FNNetworkWrite(net, net_out));
  }
  if (completed) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "ramp completed: %s; %" PetscInt_FMT " equilibria in %s/curve.csv\n", message, out.n_rows, out.dir));
  PetscCall(PetscFree(out.rows));
  PetscCall(PetscFree2(out.observe, out.snapshot));
  PetscCall(FNRampDestroy(&ramp));
  PetscCall(FNEnergyDestroy(&out.energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscCheck(completed, PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "ramp stopped: %s; the %" PetscInt_FMT " equilibria reached are in %s/curve.csv", message, out.n_rows, out.dir);
  PetscFunctionReturn(0);
}
