/* fibrilnet ramp: the quasi-static strain ramp of one network, generated or
   read (-net). Writes DIR/curve.csv (one row per equilibrium), observables
   and VTK snapshots at chosen strains, and one progress line per increment.
   A long run keeps a checkpoint, DIR/checkpoint.bin, of its last resume
   point every -checkpoint_interval seconds and when SIGINT or SIGTERM
   arrives, and the options it runs with in DIR/options.txt: -resume DIR
   continues it. */
#include "fibrilnet.h"
#include <errno.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#define CHECKPOINT_VERSION 3

typedef struct {
  char       dir[PETSC_MAX_PATH_LEN];
  FNEnergy   energy;
  PetscInt   n_rows, capacity;
  FNRampRow *rows;
  PetscReal *observe, *snapshot;
  PetscInt   n_observe, n_snapshot;
  PetscBool  snapshot_snaps; /* a snapshot before and after each snap */
  PetscReal *x_previous;     /* the previous row's positions (for those) */
  FNFracture fracture;       /* NULL when breaking is off */
  PetscInt   n_written;      /* breaks already in DIR/breaks.csv */

  FNNetwork   net;
  const char *net_out; /* -net_out FILE, or NULL: also a network file at each snapshot */

  /* checkpoints */
  PetscReal      checkpoint_interval; /* s; 0: at every resume point; negative: never */
  PetscLogDouble last_checkpoint;
  PetscInt       checkpoints;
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
  fprintf(f, ",energy_total,fibril_energy_fraction,newton_its,linear_its,factorizations,gradient_norm,relative_gradient,seconds%s,lowest_curvature,snaps,released_energy,moved_nodes\n", out->fracture ? ",broken_links,broken_segments" : "");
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
    fprintf(f, ",%.6g,%" PetscInt_FMT ",%.6g,%" PetscInt_FMT "\n", (double)row->lowest_curvature, row->snaps, (double)row->released_energy, row->moved_nodes);
  }
  PetscFunctionReturn(0);
}

static PetscBool IsListed(PetscReal strain, const PetscReal *list, PetscInt n)
{
  for (PetscInt i = 0; i < n; i++)
    if (PetscAbsReal(list[i] - strain) <= 1e-9 * PetscMax(1, PetscAbsReal(strain))) return PETSC_TRUE;
  return PETSC_FALSE;
}

/* The network at positions x as a network file (broken elements left out);
   the network itself keeps its reference positions (a checkpoint's
   fingerprint is taken from them). */
static PetscErrorCode WriteDeformedNetwork(FNNetwork net, const PetscReal *x, const char path[])
{
  PetscReal     *reference = net->x;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  net->x = (PetscReal *)x;
  ierr   = FNNetworkWrite(net, path);
  net->x = reference;
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* DIR/snapshots.pvd, a ParaView time series with the strain as time: the
   snapshots reached so far (the -snapshot_strains some row of the run has
   reached, so a resumed run lists those written before it), in strain
   order, then, once the run reported its fracture, broken.vtp at the last
   strain (a snapshot at that strain is the same state and gives way). */
static PetscErrorCode WriteSnapshotSeries(const RampOutput *out, PetscBool broken, PetscReal broken_strain)
{
  const PetscInt n_max = out->n_snapshot + 1;
  PetscReal     *strain;
  char          *name, path[PETSC_MAX_PATH_LEN], last[32] = "";
  const char   **files;
  PetscInt       n = 0, kept = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(n_max, &strain, 32 * n_max, &name, n_max, &files));
  for (PetscInt i = 0; i < out->n_snapshot; i++)
    for (PetscInt r = 0; r < out->n_rows; r++)
      if (IsListed(out->rows[r].strain, &out->snapshot[i], 1)) {
        strain[n++] = out->snapshot[i];
        break;
      }
  PetscCall(PetscSortReal(n, strain));
  if (broken) PetscCall(PetscSNPrintf(last, sizeof(last), "snapshot_%.4f.vtp", (double)broken_strain));
  for (PetscInt i = 0; i < n; i++) {
    char *file = name + 32 * kept;
    PetscCall(PetscSNPrintf(file, 32, "snapshot_%.4f.vtp", (double)strain[i]));
    if ((kept && !strcmp(file, files[kept - 1])) || !strcmp(file, last)) continue; /* one file, one time */
    files[kept]    = file;
    strain[kept++] = strain[i];
  }
  if (broken) {
    files[kept]    = "broken.vtp";
    strain[kept++] = broken_strain;
  }
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/snapshots.pvd", out->dir));
  if (kept) PetscCall(FNWriteVTKSeries(path, kept, files, strain));
  PetscCall(PetscFree3(strain, name, files));
  PetscFunctionReturn(0);
}

/* The network at x as stem.vtk (legacy VTK) and stem.vtp (VTK XML, for
   the .pvd series). */
static PetscErrorCode WriteSnapshot(const RampOutput *out, const PetscReal *x, const char stem[])
{
  char path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s.vtk", stem));
  PetscCall(FNWriteVTK(out->energy, out->fracture, x, path));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s.vtp", stem));
  PetscCall(FNWriteVTK(out->energy, out->fracture, x, path));
  PetscFunctionReturn(0);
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
  PetscCall(PetscArraycpy(&out->rows[out->n_rows++], row, 1));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/curve.csv", out->dir));
  PetscCall(FNFileWrite(path, WriteCurve, out));
  if (out->fracture && row->broken_links + row->broken_segments != out->n_written) {
    PetscCall(FNFractureWrite(out->fracture, out->dir));
    out->n_written = row->broken_links + row->broken_segments;
  }
  if (IsListed(row->strain, out->observe, out->n_observe)) PetscCall(FNObserve(out->energy, x, row->strain, out->dir));
  if (out->snapshot_snaps) {
    /* Before: the equilibrium the snapping solve started from (the
       previous row); after: the one it reached. */
    if (row->snaps && out->n_rows > 1) {
      PetscCall(PetscSNPrintf(path, sizeof(path), "%s/snap_%04" PetscInt_FMT "_before", out->dir, out->n_rows - 1));
      PetscCall(WriteSnapshot(out, out->x_previous, path));
      PetscCall(PetscSNPrintf(path, sizeof(path), "%s/snap_%04" PetscInt_FMT "_after", out->dir, out->n_rows - 1));
      PetscCall(WriteSnapshot(out, x, path));
    }
    PetscCall(PetscArraycpy(out->x_previous, x, 3 * out->net->n_nodes));
  }
  if (IsListed(row->strain, out->snapshot, out->n_snapshot)) {
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/snapshot_%.4f", out->dir, (double)row->strain));
    PetscCall(WriteSnapshot(out, x, path));
    PetscCall(WriteSnapshotSeries(out, PETSC_FALSE, 0));
    if (out->net_out) {
      PetscCall(PetscSNPrintf(path, sizeof(path), "%s/snapshot_%.4f.net", out->dir, (double)row->strain));
      PetscCall(WriteDeformedNetwork(out->net, x, path));
    }
  }
  {
    /* The time left to the end of the strain path, at the pace so far; with
       breaking that is a bound (the sample usually fails first), and the
       re-solves of an avalanche (progress 0) have none. */
    const PetscReal remaining  = row->progress > 0 ? row->seconds * (1 - row->progress) / row->progress : 0;
    char            broken[64] = "", left[48] = "", snapped[64] = "";
    if (out->fracture) PetscCall(PetscSNPrintf(broken, sizeof(broken), "  broken %" PetscInt_FMT " links %" PetscInt_FMT " segments", row->broken_links, row->broken_segments));
    if (row->snaps) PetscCall(PetscSNPrintf(snapped, sizeof(snapped), "  snaps %" PetscInt_FMT " (%" PetscInt_FMT " nodes, %.3g pJ)", row->snaps, row->moved_nodes, (double)row->released_energy));
    if (row->progress > 0)
      PetscCall(PetscSNPrintf(left, sizeof(left), out->fracture ? "  at most ~%.0f s more" : "  remaining ~%.0f s", (double)remaining));
    else if (row->strain != 0)
      PetscCall(PetscStrncpy(left, "  (re-solve after breaking)", sizeof(left)));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "strain %.5f  stress %10.5g MPa  newton %2" PetscInt_FMT "  cg %4" PetscInt_FMT "  factorizations %3" PetscInt_FMT "  |g|/g0 %8.2e  elapsed %7.1f s%s%s%s\n", (double)row->strain, (double)row->stress,
                          row->newton_its, row->linear_its, row->factorizations, (double)row->relative_gradient, (double)row->seconds, left, broken, snapped));
  }
  PetscFunctionReturn(0);
}

/* ---- checkpoints ---- */

/* The signal that asked the run to stop (0: none). The handler only notes it
   (and says so); the ramp checkpoints and stops at its next resume point. A
   second signal, with the default action restored, ends the process at once. */
static volatile sig_atomic_t stop_signal;

static void NoteStopSignal(int sig)
{
  static const char note[] = "\nfibrilnet: signal received: the ramp will write its checkpoint and stop after the current increment (signal again to stop at once)\n";
  stop_signal              = sig;
  (void)!write(STDERR_FILENO, note, sizeof(note) - 1);
}

FN_CHECKPOINT_STRUCTS_BEGIN
typedef struct {
  PetscInt version, n_nodes, n_links, n_segments;
  uint64_t fingerprint;
  char     revision[40]; /* of the build that wrote it */
} CheckpointHeader;
FN_CHECKPOINT_STRUCTS_END

typedef struct {
  RampOutput *out;
  FNRamp      ramp;
} CheckpointContext;

static PetscErrorCode FillHeader(FNNetwork net, CheckpointHeader *h)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(h, sizeof(*h)));
  h->version    = CHECKPOINT_VERSION;
  h->n_nodes    = net->n_nodes;
  h->n_links    = net->n_links;
  h->n_segments = net->n_segments;
  PetscCall(FNNetworkFingerprint(net, &h->fingerprint));
  PetscCall(PetscStrncpy(h->revision, FNBuildRevision(), sizeof(h->revision)));
  PetscFunctionReturn(0);
}

/* The rows go in without their clock (seconds is 0 there; a resumed run
   reads it from curve.csv), so two checkpoints of one state are
   byte-identical. */
static PetscErrorCode WriteCheckpoint(FILE *f, const void *ctx)
{
  const CheckpointContext *c = (const CheckpointContext *)ctx;
  CheckpointHeader         h;
  FNRampRow               *rows;

  PetscFunctionBeginUser;
  PetscCall(FillHeader(c->out->net, &h));
  PetscCall(FNRecordWrite(f, "fibrilnet_ckpt", sizeof(h), 1, &h));
  PetscCall(PetscMalloc1(c->out->n_rows, &rows));
  PetscCall(PetscArraycpy(rows, c->out->rows, c->out->n_rows));
  for (PetscInt r = 0; r < c->out->n_rows; r++) rows[r].seconds = 0;
  PetscCall(FNRecordWrite(f, "curve_rows", sizeof(FNRampRow), c->out->n_rows, rows));
  PetscCall(PetscFree(rows));
  PetscCall(FNRampSave(c->ramp, f));
  PetscFunctionReturn(0);
}

/* At each resume point: a checkpoint when the interval has passed or a
   signal asked to stop, and then the stop. The clock decides only when a
   file is written: saving changes nothing in the run. */
static PetscErrorCode ResumePoint(FNRamp ramp, void *ctx, PetscBool *stop)
{
  RampOutput          *out = (RampOutput *)ctx;
  const PetscLogDouble now = MPI_Wtime();

  PetscFunctionBeginUser;
  /* The ranks of one network stop together, whichever saw the signal. */
  {
    int signalled = stop_signal != 0, any;
    PetscCallMPI(MPI_Allreduce(&signalled, &any, 1, MPI_INT, MPI_MAX, out->net->comm));
    *stop = (PetscBool)any;
  }
  if (*stop || (out->checkpoint_interval >= 0 && now - out->last_checkpoint >= out->checkpoint_interval)) {
    CheckpointContext c = {out, ramp};
    char              path[PETSC_MAX_PATH_LEN];
    struct stat       written;
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/checkpoint.bin", out->dir));
    PetscCall(FNFileWrite(path, WriteCheckpoint, &c));
    out->last_checkpoint = MPI_Wtime();
    out->checkpoints++;
    PetscCall(PetscInfo(NULL, "Checkpoint %" PetscInt_FMT " written to %s at strain %g: %.3f MB in %.3f s\n", out->checkpoints, path, (double)out->rows[out->n_rows - 1].strain, stat(path, &written) ? 0.0 : written.st_size / 1e6,
                        (double)(out->last_checkpoint - now)));
  }
  PetscFunctionReturn(0);
}

/* The seconds column of the first n rows of dir/curve.csv (the run's own
   clock, which the checkpoint does not hold) into rows; rows it cannot read
   keep 0. */
static PetscErrorCode ReadSeconds(const char dir[], PetscInt n, FNRampRow rows[])
{
  char     path[PETSC_MAX_PATH_LEN], line[8192];
  FILE    *f;
  PetscInt column = -1, r = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/curve.csv", dir));
  f = fopen(path, "r");
  if (!f) PetscFunctionReturn(0);
  if (fgets(line, sizeof(line), f)) {
    PetscInt k = 0;
    for (char *name = strtok(line, ",\n"); name; name = strtok(NULL, ",\n"), k++)
      if (!strcmp(name, "seconds")) column = k;
  }
  while (column >= 0 && r < n && fgets(line, sizeof(line), f)) {
    const char *field = line;
    char       *end;
    double      value;
    for (PetscInt k = 0; k < column && field; k++) field = (field = strchr(field, ',')) ? field + 1 : NULL;
    if (!field) break;
    value = strtod(field, &end);
    if (end == field || !(value >= 0)) break;
    rows[r++].seconds = value;
  }
  (void)fclose(f);
  PetscFunctionReturn(0);
}

/* dir/checkpoint.bin back into the ramp and the rows; the files the rows
   describe are rewritten in the -out directory (dir unless -out names
   another), so rows written after the checkpoint are gone. */
static PetscErrorCode LoadCheckpoint(RampOutput *out, FNRamp ramp, const char dir[])
{
  char             path[PETSC_MAX_PATH_LEN];
  FILE            *f;
  CheckpointHeader saved, expected;
  PetscErrorCode   ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/checkpoint.bin", dir));
  f = fopen(path, "rb");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-resume %s: cannot open %s: %s (a run that finished, or one stopped before its first checkpoint, leaves no checkpoint)", dir, path, strerror(errno));
  PetscCall(FillHeader(out->net, &expected));
  ierr = FNRecordRead(f, path, "fibrilnet_ckpt", sizeof(saved), 1, &saved);
  if (!ierr && saved.version != CHECKPOINT_VERSION)
    ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, PETSC_ERR_FILE_UNEXPECTED, PETSC_ERROR_INITIAL, "%s: checkpoint version %" PetscInt_FMT ", this build reads version %d", path, saved.version, CHECKPOINT_VERSION);
  if (!ierr && (saved.n_nodes != expected.n_nodes || saved.n_links != expected.n_links || saved.n_segments != expected.n_segments || saved.fingerprint != expected.fingerprint))
    ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, PETSC_ERR_ARG_INCOMP, PETSC_ERROR_INITIAL,
                      "%s: written for another network (%" PetscInt_FMT " nodes, %" PetscInt_FMT " links, %" PetscInt_FMT " segments; this one has %" PetscInt_FMT ", %" PetscInt_FMT ", %" PetscInt_FMT "%s): resume with the run's network options",
                      path, saved.n_nodes, saved.n_links, saved.n_segments, expected.n_nodes, expected.n_links, expected.n_segments,
                      saved.n_nodes == expected.n_nodes && saved.n_links == expected.n_links && saved.n_segments == expected.n_segments ? ", but other positions or topology" : "");
  if (!ierr && strncmp(saved.revision, expected.revision, sizeof(saved.revision)))
    ierr = PetscFPrintf(PETSC_COMM_WORLD, PETSC_STDERR, "fibrilnet: warning: %s was written by build %.40s, this is %s: the resumed run equals the uninterrupted one only within the solver's tolerance\n", path, saved.revision, expected.revision);
  /* The rows first: the clock they had (from curve.csv) sets the ramp's. */
  if (!ierr) ierr = FNRecordReadAlloc(f, path, "curve_rows", sizeof(FNRampRow), PETSC_MAX_INT, &out->n_rows, &out->rows);
  if (!ierr && out->n_rows == 0) ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, PETSC_ERR_FILE_UNEXPECTED, PETSC_ERROR_INITIAL, "%s: holds no curve rows", path);
  if (!ierr) ierr = ReadSeconds(dir, out->n_rows, out->rows);
  if (!ierr) ierr = FNRampLoad(ramp, f, path, out->rows[out->n_rows - 1].seconds);
  if (!ierr && fgetc(f) != EOF) ierr = PetscError(PETSC_COMM_SELF, __LINE__, PETSC_FUNCTION_NAME, __FILE__, PETSC_ERR_FILE_UNEXPECTED, PETSC_ERROR_INITIAL, "%s: has data after its last section (damaged?)", path);
  (void)fclose(f);
  PetscCall(ierr);
  out->capacity = out->n_rows;
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "resumed from %s at strain %g after %.1f s (%" PetscInt_FMT " equilibria)\n", path, (double)out->rows[out->n_rows - 1].strain, (double)out->rows[out->n_rows - 1].seconds, out->n_rows));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/curve.csv", out->dir));
  PetscCall(FNFileWrite(path, WriteCurve, out));
  if (out->fracture) PetscCall(FNFractureWrite(out->fracture, out->dir));
  out->n_written = out->rows[out->n_rows - 1].broken_links + out->rows[out->n_rows - 1].broken_segments;
  PetscFunctionReturn(0);
}

/* Options PETSc reads only in PetscInitialize (diagnostics, not the run's
   numbers): set after it, -log_view would end the run with "Must use
   -log_view" instead of a log. A resumed run has them if its command line
   gives them. */
static const char *const startup_only[] = {"-info", "-log_view", "-log_all", "-log_trace", "-malloc_debug", "-malloc_dump", "-malloc_view", "-history"};

/* -resume DIR: the options of the run in DIR/options.txt, each unless the
   command line gives it too (so a resumed run may change, say, -strain_max
   or the solver's options; the checkpoint refuses another network). */
static PetscErrorCode ApplyRunOptions(const char dir[])
{
  char     path[PETSC_MAX_PATH_LEN], line[4096];
  FILE    *f;
  PetscInt number = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/options.txt", dir));
  f = fopen(path, "r");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-resume %s: cannot open %s: %s (is it the -out directory of a ramp?)", dir, path, strerror(errno));
  while (fgets(line, sizeof(line), f)) {
    char     *name = line, *value;
    size_t    length;
    PetscBool given, skip;
    number++;
    PetscCall(PetscStrlen(line, &length));
    if (length == sizeof(line) - 1 && line[length - 1] != '\n') {
      (void)fclose(f);
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s line %" PetscInt_FMT ": longer than %zu characters", path, number, sizeof(line) - 2);
    }
    while (length && (line[length - 1] == '\n' || line[length - 1] == '\r')) line[--length] = 0;
    {
      int         saved_ranks;
      PetscMPIInt ranks;
      PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &ranks));
      if (sscanf(line, "# ranks: %d;", &saved_ranks) == 1 && saved_ranks != (int)ranks)
        PetscCall(PetscFPrintf(PETSC_COMM_WORLD, PETSC_STDERR, "fibrilnet: warning: the run in %s was on %d ranks, this one is on %d: it goes on equal to the uninterrupted run only within the solver's tolerance\n", dir, saved_ranks, (int)ranks));
    }
    if (!length || line[0] == '#') continue;
    if (line[0] != '-') {
      (void)fclose(f);
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s line %" PetscInt_FMT ": \"%s\" is not an option (expected -name [value])", path, number, line);
    }
    value = strchr(line, ' ');
    if (value) *value++ = 0;
    PetscCall(PetscStrcmp(name, "-resume", &skip));
    for (size_t i = 0; i < sizeof(startup_only) / sizeof(startup_only[0]) && !skip; i++) PetscCall(PetscStrcmp(name, startup_only[i], &skip));
    PetscCall(PetscOptionsHasName(NULL, NULL, name, &given));
    if (!skip && !given) PetscCall(PetscOptionsSetValue(NULL, name, value));
  }
  (void)fclose(f);
  PetscFunctionReturn(0);
}

/* The run's options, and as comments what its numbers depend on beyond
   them: the build and the BLAS threads. */
static PetscErrorCode WriteRunOptions(FILE *f, const void *ctx)
{
  PetscViewer viewer;
  char        build[512];
  PetscInt    factor_threads = FN_CHOLMOD_FACTOR_THREADS;
  PetscMPIInt ranks;

  PetscFunctionBeginUser;
  PetscCall(FNBuildDescribe(build, sizeof(build)));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-cholmod_factor_threads", &factor_threads, NULL));
  PetscCallMPI(MPI_Comm_size(((const FNNetwork_s *)ctx)->comm, &ranks));
  fprintf(f, "# build: %s\n", build);
  fprintf(f, "# ranks: %d; BLAS threads: 1, and %" PetscInt_FMT " in CHOLMOD's factorisations (-cholmod_factor_threads); this build with these options, ranks and threads gives the same files bit for bit\n", (int)ranks, factor_threads);
  PetscCall(PetscViewerASCIIOpenWithFILE(PETSC_COMM_SELF, f, &viewer));
  PetscCall(PetscOptionsView(NULL, viewer));
  PetscCall(PetscViewerDestroy(&viewer));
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
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/broken", out->dir));
  PetscCall(WriteSnapshot(out, x, path));
  PetscCall(WriteSnapshotSeries(out, PETSC_TRUE, out->n_rows ? out->rows[out->n_rows - 1].strain : 0));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: strength sigma_c %.6g MPa at strain %.6g; work %.6g MJ/m^3; broken: %" PetscInt_FMT " links, %" PetscInt_FMT " segments in %" PetscInt_FMT " avalanches (%s/breaks.csv, %s/broken.vtk)\n",
                        s.failed ? "failed" : "not failed", (double)s.peak_stress, (double)s.peak_strain, (double)s.work, s.broken_links, s.broken_segments, s.avalanches, out->dir, out->dir));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCommandRamp(void)
{
  RampOutput       out;
  FNNetwork        net;
  FNRamp           ramp;
  PetscBool        completed, help;
  const char      *message;
  char             why[512];
  PetscReal       *stops;
  char             net_out[PETSC_MAX_PATH_LEN], resume[PETSC_MAX_PATH_LEN] = "", path[PETSC_MAX_PATH_LEN];
  PetscBool        resuming, out_given;
  struct sigaction on_stop, saved_int, saved_term;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&out, sizeof(out)));
  PetscCall(PetscStrncpy(out.dir, "out", sizeof(out.dir)));
  /* Before anything reads an option: a resumed run's options are its own. */
  PetscCall(PetscOptionsGetString(NULL, NULL, "-resume", resume, sizeof(resume), &resuming));
  PetscCheck(!resuming || resume[0], PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-resume: expected the -out directory of the run to resume");
  if (resuming) {
    PetscCall(PetscOptionsHasName(NULL, NULL, "-out", &out_given));
    PetscCall(ApplyRunOptions(resume));
    if (!out_given) PetscCall(PetscOptionsSetValue(NULL, "-out", resume));
  }
  PetscCall(FNOptionsCheckRealList("-observe_strains"));
  PetscCall(FNOptionsCheckRealList("-snapshot_strains"));
  PetscCall(FNOptionsListLength("-observe_strains", &out.n_observe));
  PetscCall(FNOptionsListLength("-snapshot_strains", &out.n_snapshot));
  /* Zeroed: -help shows the first entry as the default. */
  PetscCall(PetscCalloc2(PetscMax(out.n_observe, 1), &out.observe, PetscMax(out.n_snapshot, 1), &out.snapshot));
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "fibrilnet ramp", NULL);
  PetscCall(PetscOptionsString("-out", "Directory for curve.csv, observables and snapshots", NULL, out.dir, out.dir, sizeof(out.dir), NULL));
  PetscCall(PetscOptionsRealArray("-observe_strains", "Strains at which to write the paper's observables (angles, energy per fibril and link)", NULL, out.observe, &out.n_observe, NULL));
  PetscCall(PetscOptionsRealArray("-snapshot_strains", "Strains at which to write VTK snapshots", NULL, out.snapshot, &out.n_snapshot, NULL));
  PetscCall(PetscOptionsBool("-snapshot_snaps", "A VTK snapshot before and after each snap (DIR/snap_<row>_before.vtk, _after.vtk)", NULL, out.snapshot_snaps, &out.snapshot_snaps, NULL));
  net_out[0] = 0;
  PetscCall(PetscOptionsString("-net_out", "At the end, write the deformed (and broken) network as a network file, to start another ramp from (and DIR/snapshot_<strain>.net at each -snapshot_strains)", NULL, net_out, net_out, sizeof(net_out), NULL));
  out.checkpoint_interval = 300;
  PetscCall(
      PetscOptionsReal("-checkpoint_interval", "Seconds between checkpoints of the last equilibrium (DIR/checkpoint.bin; 0: after every increment; negative: only on SIGINT/SIGTERM)", NULL, out.checkpoint_interval, &out.checkpoint_interval, NULL));
  PetscCall(PetscOptionsString("-resume", "Continue the run whose -out directory this is from its checkpoint, with its options (those given here win)", NULL, resume, resume, sizeof(resume), NULL));
  PetscOptionsEnd();
  PetscCheck(!PetscIsNanReal(out.checkpoint_interval), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-checkpoint_interval: expected a number of seconds");
  PetscCall(FNMakeDirectory(out.dir));
  PetscCall(FNNetworkFromOptions(PETSC_COMM_WORLD, &net));
  {
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(net->comm, &rank));
    FNFileSetWriting((PetscBool)(rank == 0)); /* every rank computes the same */
  }
  out.net     = net;
  out.net_out = net_out[0] ? net_out : NULL;
  if (out.snapshot_snaps) PetscCall(PetscMalloc1(3 * net->n_nodes, &out.x_previous));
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
  } else {
    if (resuming) PetscCall(LoadCheckpoint(&out, ramp, resume));
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/options.txt", out.dir));
    PetscCall(FNFileWrite(path, WriteRunOptions, net));
    PetscCall(FNRampSetResumePoint(ramp, ResumePoint, &out));
    out.last_checkpoint = MPI_Wtime();
    stop_signal         = 0;
    on_stop.sa_handler  = NoteStopSignal;
    on_stop.sa_flags    = SA_RESETHAND;
    sigemptyset(&on_stop.sa_mask);
    PetscCheck(!sigaction(SIGINT, &on_stop, &saved_int) && !sigaction(SIGTERM, &on_stop, &saved_term), PETSC_COMM_SELF, PETSC_ERR_SYS, "Cannot install the SIGINT/SIGTERM handler: %s", strerror(errno));
    PetscCall(FNRampRun(ramp, Monitor, &out, &completed, &message));
    (void)sigaction(SIGINT, &saved_int, NULL);
    (void)sigaction(SIGTERM, &saved_term, NULL);
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/checkpoint.bin", out.dir));
    if (completed) {
      /* Nothing is left to resume. */
      if (remove(path) && errno != ENOENT) PetscCall(PetscInfo(NULL, "Cannot remove %s: %s\n", path, strerror(errno)));
    } else if (stop_signal)
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s: the checkpoint is %s; continue with: fibrilnet ramp -resume %s\n", stop_signal == SIGINT ? "SIGINT" : "SIGTERM", path, out.dir));
  }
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
    PetscCall(WriteDeformedNetwork(net, x, net_out));
  }
  if (completed) {
    FNRampSummary s;
    struct rusage usage;
    double        peak, total;
    PetscMPIInt   ranks;
    char          over[32] = "";
    PetscCall(FNRampGetSummary(ramp, &s));
    getrusage(RUSAGE_SELF, &usage); /* ru_maxrss: kB on Linux */
    peak = (double)usage.ru_maxrss / (1024.0 * 1024.0);
    PetscCallMPI(MPI_Allreduce(&peak, &total, 1, MPI_DOUBLE, MPI_SUM, net->comm));
    PetscCallMPI(MPI_Comm_size(net->comm, &ranks));
    if (ranks > 1) PetscCall(PetscSNPrintf(over, sizeof(over), " over %d ranks", (int)ranks));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "ramp completed: %s; %" PetscInt_FMT " equilibria in %s/curve.csv; %" PetscInt_FMT " snaps released %.6g pJ; peak memory %.3g GB%s\n", message, out.n_rows, out.dir, s.snaps, (double)s.released_energy,
                          total, over));
  }
  /* The message is the ramp's own (freed with it), the error comes after. */
  PetscCall(PetscStrncpy(why, message, sizeof(why)));
  PetscCall(PetscFree(out.rows));
  PetscCall(PetscFree(out.x_previous));
  PetscCall(PetscFree2(out.observe, out.snapshot));
  PetscCall(FNRampDestroy(&ramp));
  PetscCall(FNEnergyDestroy(&out.energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscCheck(completed, PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "ramp stopped: %s; the %" PetscInt_FMT " equilibria reached are in %s/curve.csv", why, out.n_rows, out.dir);
  PetscFunctionReturn(0);
}
