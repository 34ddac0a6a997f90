/* fibrilnet ensemble: M samples run to failure (ramp with breaking), with
   seeds -seed, -seed + 1, ...; optionally the link probability, the link
   stiffness and the breaking thresholds vary from sample to sample. MPI ranks
   take the samples in turn from a shared counter, each sample on its own
   communicator, so a rank that finishes early takes the next sample instead
   of waiting on a fixed share. Each finished sample is written at once to
   DIR/sample_NNNN/ (curve.csv, then result.csv, which marks it done); a run
   of the same command skips the samples already done. The statistics (one
   module, src/stats/) are computed from the files, so a resumed ensemble
   gives the same numbers as one run straight through. */
#include "fibrilnet.h"

typedef struct {
  PetscInt   n, capacity;
  PetscReal *strain, *stress;
  PetscInt  *broken; /* links + segments so far */
} SampleCurve;

static PetscErrorCode KeepRow(FNRamp ramp, const FNRampRow *row, const PetscReal *x, void *ctx)
{
  SampleCurve *c = (SampleCurve *)ctx;

  PetscFunctionBeginUser;
  if (c->n == c->capacity) {
    c->capacity = PetscMax(2 * c->capacity, 128);
    PetscCall(PetscRealloc(c->capacity * sizeof(PetscReal), &c->strain));
    PetscCall(PetscRealloc(c->capacity * sizeof(PetscReal), &c->stress));
    PetscCall(PetscRealloc(c->capacity * sizeof(PetscInt), &c->broken));
  }
  c->strain[c->n] = row->strain;
  c->stress[c->n] = row->stress;
  c->broken[c->n] = row->broken_links + row->broken_segments;
  c->n++;
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteSampleCurve(FILE *f, const void *ctx)
{
  const SampleCurve *c = (const SampleCurve *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "strain,stress,broken\n");
  for (PetscInt i = 0; i < c->n; i++) fprintf(f, "%.10g,%.10g,%" PetscInt_FMT "\n", (double)c->strain[i], (double)c->stress[i], c->broken[i]);
  PetscFunctionReturn(0);
}

/* What varies between samples, and the values one sample got. */
typedef struct {
  PetscReal link_prob_cv, link_k_cv, break_strain_cv;    /* coefficients of variation; 0: fixed */
  PetscReal link_prob, link_k, break_link, break_fibril; /* nominal values (break: < 0 when not given) */
} Variation;

typedef struct {
  PetscInt      index, seed;
  PetscReal     link_prob, link_k, break_link, break_fibril;
  PetscBool     completed;
  char          status[256];
  FNRampSummary summary;
} SampleResult;

static PetscErrorCode WriteResult(FILE *f, const void *ctx)
{
  const SampleResult *r = (const SampleResult *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "sample,seed,link_prob,link_k_N_per_m,break_link_strain,break_fibril_strain,completed,failed,sigma_c_MPa,peak_strain,work_MJ_per_m3,broken_links,broken_segments,avalanches,status\n");
  fprintf(f, "%" PetscInt_FMT ",%" PetscInt_FMT ",%.10g,%.10g,%.10g,%.10g,%d,%d,%.10g,%.10g,%.10g,%" PetscInt_FMT ",%" PetscInt_FMT ",%" PetscInt_FMT ",\"%s\"\n", r->index, r->seed, (double)r->link_prob, (double)r->link_k, (double)r->break_link,
          (double)r->break_fibril, (int)r->completed, (int)r->summary.failed, (double)r->summary.peak_stress, (double)r->summary.peak_strain, (double)r->summary.work, r->summary.broken_links, r->summary.broken_segments, r->summary.avalanches,
          r->status);
  PetscFunctionReturn(0);
}

/* A log-normal factor of mean 1 and coefficient of variation cv. */
static PetscErrorCode LogNormalFactor(PetscRandom rng, PetscReal cv, PetscReal *factor)
{
  PetscReal u1, u2, s, z;

  PetscFunctionBeginUser;
  PetscCall(PetscRandomGetValueReal(rng, &u1));
  PetscCall(PetscRandomGetValueReal(rng, &u2));
  z       = PetscSqrtReal(-2 * PetscLogReal(1 - u1)) * PetscCosReal(2 * PETSC_PI * u2); /* Box-Muller; 1 - u1 > 0 */
  s       = PetscSqrtReal(PetscLogReal(1 + cv * cv));
  *factor = cv > 0 ? PetscExpReal(s * z - 0.5 * s * s) : 1;
  PetscFunctionReturn(0);
}

static PetscErrorCode SetRealOption(const char name[], PetscReal value)
{
  char text[64];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(text, sizeof(text), "%.17g", (double)value));
  PetscCall(PetscOptionsSetValue(NULL, name, text));
  PetscFunctionReturn(0);
}

/* Sets -seed and the varied parameters in the options database for sample i,
   draws from the sample's own stream (seeded by its seed) in a fixed order. */
static PetscErrorCode PrepareSample(const Variation *v, PetscInt seed0, PetscInt i, SampleResult *r)
{
  PetscRandom rng;
  PetscReal   f_prob, f_k, f_break;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(r, sizeof(*r)));
  r->index = i;
  r->seed  = seed0 + i;
  PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
  PetscCall(PetscRandomSetType(rng, PETSCRANDER48));
  PetscCall(PetscRandomSetSeed(rng, (unsigned long)r->seed + 2000003UL));
  PetscCall(PetscRandomSeed(rng));
  PetscCall(LogNormalFactor(rng, v->link_prob_cv, &f_prob));
  PetscCall(LogNormalFactor(rng, v->link_k_cv, &f_k));
  PetscCall(LogNormalFactor(rng, v->break_strain_cv, &f_break));
  PetscCall(PetscRandomDestroy(&rng));
  r->link_prob    = PetscMin(v->link_prob * f_prob, 1);
  r->link_k       = v->link_k * f_k;
  r->break_link   = v->break_link >= 0 ? v->break_link * f_break : -1;
  r->break_fibril = v->break_fibril >= 0 ? v->break_fibril * f_break : -1;
  {
    char text[32];
    PetscCall(PetscSNPrintf(text, sizeof(text), "%" PetscInt_FMT, r->seed));
    PetscCall(PetscOptionsSetValue(NULL, "-seed", text));
  }
  if (v->link_prob_cv > 0) PetscCall(SetRealOption("-link_prob", r->link_prob));
  if (v->link_k_cv > 0) PetscCall(SetRealOption("-link_k", r->link_k));
  if (v->break_strain_cv > 0 && r->break_link >= 0) PetscCall(SetRealOption("-break_link_strain", r->break_link));
  if (v->break_strain_cv > 0 && r->break_fibril >= 0) PetscCall(SetRealOption("-break_fibril_strain", r->break_fibril));
  PetscFunctionReturn(0);
}

/* One sample: generate (or read -net) and ramp to failure; r and curve are
   the caller's, so what was reached survives an error. */
static PetscErrorCode RunSampleSteps(SampleResult *r, SampleCurve *curve, FNNetwork *net, FNEnergy *energy, FNRamp *ramp)
{
  const char *message;

  PetscFunctionBeginUser;
  PetscCall(FNNetworkFromOptions(PETSC_COMM_SELF, net));
  PetscCall(FNEnergyCreate(*net, energy));
  PetscCall(FNRampCreate(*energy, ramp));
  PetscCall(FNRampRun(*ramp, KeepRow, curve, &r->completed, &message));
  PetscCall(FNRampGetSummary(*ramp, &r->summary));
  PetscCall(PetscStrncpy(r->status, message, sizeof(r->status)));
  PetscFunctionReturn(0);
}

static PetscErrorCode RunSample(SampleResult *r, SampleCurve *curve)
{
  FNNetwork      net    = NULL;
  FNEnergy       energy = NULL;
  FNRamp         ramp   = NULL;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  ierr = RunSampleSteps(r, curve, &net, &energy, &ramp);
  /* Also after an error: the ensemble goes on to the next sample, so a
     failed sample must not keep its network and solver (make test SAN=1
     found each failing sample leaking them). */
  PetscCall(FNRampDestroy(&ramp));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(ierr);
}

/* PETSc's error handler while a sample runs: keeps the first message and
   returns the error, so a failing sample ends alone and the ensemble goes
   on (on every rank: none leaves the collective calls behind). */
typedef struct {
  char first[256]; /* the first error's message, "" while none */
} ErrorRecord;

static PetscErrorCode RecordError(MPI_Comm comm, int line, const char *function, const char *file, PetscErrorCode n, PetscErrorType p, const char *message, void *ctx)
{
  ErrorRecord *record = (ErrorRecord *)ctx;

  if (p == PETSC_ERROR_INITIAL && !record->first[0]) {
    PetscSNPrintf(record->first, sizeof(record->first), "error: %s (%s)", message && message[0] ? message : "PETSc error", function ? function : "?");
    for (char *c = record->first; *c; c++)
      if (*c == '"' || *c == '\n') *c = '\'';
  }
  return n;
}

/* Sample i: run, then its files, also when it failed (completed 0 and the
   error as its status; the curve so far). */
static PetscErrorCode Sample(const Variation *v, PetscInt seed0, PetscInt i, const char sample_dir[])
{
  SampleResult   r;
  SampleCurve    curve = {0};
  char           path[PETSC_MAX_PATH_LEN];
  ErrorRecord    error = {""};
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PrepareSample(v, seed0, i, &r));
  PetscCall(PetscPushErrorHandler(RecordError, &error));
  ierr = RunSample(&r, &curve);
  PetscCall(PetscPopErrorHandler());
  if (ierr) {
    r.completed = PETSC_FALSE;
    PetscCall(PetscStrncpy(r.status, error.first[0] ? error.first : "error", sizeof(r.status)));
  }
  PetscCall(FNMakeDirectory(sample_dir));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/curve.csv", sample_dir));
  PetscCall(FNFileWrite(path, WriteSampleCurve, &curve));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/result.csv", sample_dir));
  PetscCall(FNFileWrite(path, WriteResult, &r));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "sample %4" PetscInt_FMT "  seed %6" PetscInt_FMT "  sigma_c %9.4g MPa at strain %.4f  %s  (%s)\n", i, r.seed, (double)r.summary.peak_stress, (double)r.summary.peak_strain,
                        r.completed ? (r.summary.failed ? "failed" : "not failed") : "STOPPED", r.status));
  PetscCall(PetscFree(curve.strain));
  PetscCall(PetscFree(curve.stress));
  PetscCall(PetscFree(curve.broken));
  PetscFunctionReturn(0);
}

/* A sample is done when its result.csv exists with the expected seed; its
   completed flag and status come back from there. */
static PetscErrorCode ReadResult(const char sample_dir[], PetscInt seed, PetscBool *done, PetscBool *completed, char status[], size_t status_size)
{
  char  path[PETSC_MAX_PATH_LEN], line[4096];
  FILE *f;
  int   index, file_seed = (int)seed, ok, failed;

  PetscFunctionBeginUser;
  *done = PETSC_FALSE;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/result.csv", sample_dir));
  f = fopen(path, "r");
  if (!f) PetscFunctionReturn(0);
  if (fgets(line, sizeof(line), f) && fgets(line, sizeof(line), f)) {
    double p, k, bl, bf;
    char  *quote = strchr(line, '"');
    if (sscanf(line, "%d,%d,%lf,%lf,%lf,%lf,%d,%d", &index, &file_seed, &p, &k, &bl, &bf, &ok, &failed) == 8 && file_seed == seed) {
      *done      = PETSC_TRUE;
      *completed = (PetscBool)ok;
      if (status) {
        PetscCall(PetscStrncpy(status, quote ? quote + 1 : "", status_size));
        if (strchr(status, '"')) *strchr(status, '"') = 0;
      }
    }
  }
  fclose(f);
  PetscCheck(*done || file_seed == seed, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: written for seed %d, but this ensemble gives the sample seed %" PetscInt_FMT ": use another -out or the same -seed", path, file_seed, seed);
  PetscFunctionReturn(0);
}

/* The index of the next sample to run, shared by all ranks: a counter in
   rank 0's memory that each rank increments atomically (MPI one-sided
   fetch-and-add), so samples go to whichever rank is free. Which rank ran a
   sample changes nothing in its result: its seed is its index. */
typedef struct {
  MPI_Win win;
  long   *value;
} SampleCounter;

static PetscErrorCode SampleCounterCreate(SampleCounter *c)
{
  PetscMPIInt rank;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Win_allocate(rank ? 0 : (MPI_Aint)sizeof(long), (PetscMPIInt)sizeof(long), MPI_INFO_NULL, PETSC_COMM_WORLD, &c->value, &c->win));
  if (!rank) *c->value = 0;
  PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD));
  PetscCallMPI(MPI_Win_lock_all(MPI_MODE_NOCHECK, c->win));
  PetscFunctionReturn(0);
}

static PetscErrorCode SampleCounterTake(SampleCounter *c, long *index)
{
  const long one = 1;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Fetch_and_op(&one, index, MPI_LONG, 0, 0, MPI_SUM, c->win));
  PetscCallMPI(MPI_Win_flush(0, c->win));
  PetscFunctionReturn(0);
}

static PetscErrorCode SampleCounterDestroy(SampleCounter *c)
{
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Win_unlock_all(c->win));
  PetscCallMPI(MPI_Win_free(&c->win));
  PetscFunctionReturn(0);
}

/* A sample that ended in an error, as an empty curve (it may not have a
   single row), so the statistics list it with its reason. */
static PetscErrorCode AppendFailedSample(PetscInt i, const char sample_dir[], PetscInt *n_curves, FNCurve **curves)
{
  char label[32];

  PetscFunctionBeginUser;
  PetscCall(PetscRealloc((*n_curves + 1) * sizeof(**curves), curves));
  PetscCall(PetscSNPrintf(label, sizeof(label), "sample_%04" PetscInt_FMT, i));
  PetscCall(FNCurveCreate(label, sample_dir, 0, NULL, NULL, &(*curves)[(*n_curves)++]));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCommandEnsemble(void)
{
  char           dir[PETSC_MAX_PATH_LEN] = "ensemble", sample_dir[PETSC_MAX_PATH_LEN + 16];
  PetscInt       samples = 0, seed0 = 1, n_curves = 0, done_here = 0;
  PetscMPIInt    rank;
  PetscBool      given, help, link_given, fibril_given;
  Variation      v = {0};
  FNMaterial     material;
  FNStatsOptions stats_options;
  FNCurveFormat  format;
  SampleCounter  counter;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "fibrilnet ensemble: samples run to failure and their statistics", NULL);
  PetscCall(PetscOptionsInt("-samples", "Number of samples M", NULL, samples, &samples, &given));
  PetscCall(PetscOptionsInt("-seed", "Seed of sample 0; sample i uses seed + i", NULL, seed0, &seed0, NULL));
  PetscCall(PetscOptionsString("-out", "Directory for the samples (sample_NNNN/) and the statistics (stats/)", NULL, dir, dir, sizeof(dir), NULL));
  PetscCall(PetscOptionsReal("-vary_link_prob", "Coefficient of variation of the link probability between samples (log-normal; 0: fixed)", NULL, v.link_prob_cv, &v.link_prob_cv, NULL));
  PetscCall(PetscOptionsReal("-vary_link_k", "Coefficient of variation of the link stiffness between samples (log-normal; 0: fixed)", NULL, v.link_k_cv, &v.link_k_cv, NULL));
  PetscCall(PetscOptionsReal("-vary_break_strain", "Coefficient of variation of the breaking thresholds' scale between samples (log-normal; 0: fixed)", NULL, v.break_strain_cv, &v.break_strain_cv, NULL));
  PetscOptionsEnd();
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  PetscCheck(help || (given && samples >= 1), PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-samples %" PetscInt_FMT ": expected a number of samples >= 1", samples);
  PetscCheck(v.link_prob_cv >= 0 && v.link_k_cv >= 0 && v.break_strain_cv >= 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-vary_*: expected coefficients of variation >= 0");
  /* Nominal values: as given, or the defaults of the modules that read them. */
  v.link_prob = FN_DEFAULT_LINK_PROBABILITY;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-link_prob", &v.link_prob, NULL));
  PetscCall(FNMaterialFromOptions(&material));
  v.link_k     = material.link.k1;
  v.break_link = v.break_fibril = -1;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-break_link_strain", &v.break_link, &link_given));
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-break_fibril_strain", &v.break_fibril, &fibril_given));
  PetscCheck(v.break_strain_cv == 0 || link_given || fibril_given, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "-vary_break_strain needs -break_link_strain or -break_fibril_strain");
  if (!link_given && !fibril_given) PetscCall(PetscPrintf(PETSC_COMM_WORLD, "fibrilnet: warning: breaking is off (no -break_link_strain or -break_fibril_strain): samples run to -strain_max and sigma_c is the largest stress reached\n"));
  PetscCall(FNStatsOptionsFromOptions(PETSC_COMM_WORLD, &stats_options));
  if (help) PetscFunctionReturn(0);
  if (rank == 0) PetscCall(FNMakeDirectory(dir));
  PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD));

  PetscCall(SampleCounterCreate(&counter));
  for (;;) {
    PetscBool done, completed;
    long      next;
    PetscInt  i;

    PetscCall(SampleCounterTake(&counter, &next));
    if (next >= samples) break;
    i = (PetscInt)next;
    PetscCall(PetscSNPrintf(sample_dir, sizeof(sample_dir), "%s/sample_%04" PetscInt_FMT, dir, i));
    PetscCall(ReadResult(sample_dir, seed0 + i, &done, &completed, NULL, 0));
    if (done) {
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "sample %4" PetscInt_FMT "  seed %6" PetscInt_FMT "  done before: skipped\n", i, seed0 + i));
      continue;
    }
    PetscCall(Sample(&v, seed0, i, sample_dir));
    done_here++;
  }
  PetscCall(SampleCounterDestroy(&counter));
  PetscCallMPI(MPI_Barrier(PETSC_COMM_WORLD));

  /* Statistics on rank 0, from the files of every sample. */
  if (rank == 0) {
    FNCurve *curves = NULL;
    FNStats  stats;
    char     stats_dir[PETSC_MAX_PATH_LEN + 8];

    PetscCall(PetscMemzero(&format, sizeof(format)));
    for (PetscInt i = 0; i < samples; i++) {
      PetscBool done, completed;
      char      status[256];
      PetscCall(PetscSNPrintf(sample_dir, sizeof(sample_dir), "%s/sample_%04" PetscInt_FMT, dir, i));
      PetscCall(ReadResult(sample_dir, seed0 + i, &done, &completed, status, sizeof(status)));
      PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Sample %" PetscInt_FMT " has no result in %s", i, sample_dir);
      if (!strncmp(status, "error:", 6))
        PetscCall(AppendFailedSample(i, sample_dir, &n_curves, &curves));
      else
        PetscCall(FNCurvesRead(sample_dir, &format, &n_curves, &curves));
      if (!completed) PetscCall(FNCurveExclude(&curves[n_curves - 1], status));
    }
    PetscCall(FNStatsCompute(n_curves, curves, &stats_options, &stats));
    PetscCall(FNStatsView(stats, PETSC_VIEWER_STDOUT_SELF));
    PetscCall(PetscSNPrintf(stats_dir, sizeof(stats_dir), "%s/stats", dir));
    PetscCall(FNStatsWrite(PETSC_COMM_SELF, stats, curves, stats_dir));
    PetscCall(PetscPrintf(PETSC_COMM_SELF, "\nensemble: %" PetscInt_FMT " samples (%" PetscInt_FMT " used in the statistics) in %s/sample_*/, statistics and figures in %s/\n", samples, stats->n_used, dir, stats_dir));
    PetscCall(FNStatsDestroy(&stats));
    PetscCall(FNCurvesDestroy(n_curves, &curves));
  }
  PetscFunctionReturn(0);
}
