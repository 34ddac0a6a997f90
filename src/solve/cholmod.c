/* A CHOLMOD Cholesky factor as a PETSc preconditioner (PCSHELL). PETSc's own
   CHOLMOD interface refactors whenever the matrix changes and stops on a
   matrix that is not positive definite; this one lags the factor (a factor of
   an earlier Hessian is an excellent preconditioner for CG on the current one)
   and shifts the diagonal until the factorisation succeeds. */
#include "fibrilnet.h"
#include "fibrilnet/solver.h"
#include <cholmod.h>
#include <unistd.h>

/* CHOLMOD is called with int indices on PetscInt arrays, real scalars. */
_Static_assert(sizeof(PetscInt) == sizeof(int), "fibrilnet's CHOLMOD calls need 32-bit PetscInt");
_Static_assert(sizeof(PetscScalar) == sizeof(double), "fibrilnet's CHOLMOD calls need real double scalars");

/* OpenBLAS's thread count, where OpenBLAS is the BLAS (weak: any BLAS links). */
extern void openblas_set_num_threads(int) __attribute__((weak));

/* -log_view events: analysis, factorisation (all attempts), solves. */
static PetscLogEvent event_analyse = -1, event_factor, event_solve;

struct _p_FNCholmod {
  cholmod_common  common;
  cholmod_factor *factor;
  /* The factor in single precision, for solves that read half the memory
     (-cholmod_single_solve): NULL when off or the factor is not supernodal. */
  float           *single;
  size_t           single_size, work_size;
  float           *work_y, *work_t; /* single-precision solve workspace */
  PetscBool        single_solve, single_valid;
  cholmod_dense   *x, *y, *e; /* solve workspace */
  Mat              analysed;  /* the matrix whose pattern was analysed */
  PetscObjectState nonzero_state;
  PetscReal        shift; /* β of the current factor, relative to the mean diagonal */
  PetscInt         factorizations;
  PetscReal        seconds;
  FNLag            lag;            /* when to refactor; its cost: a factorisation in CG iterations */
  PetscReal        shift_min;      /* smallest shift, relative to the mean diagonal */
  PetscReal        max_memory;     /* GB the factor may take (-cholmod_max_memory) */
  PetscInt         factor_threads; /* BLAS threads during a factorisation */
};

/* The symmetric SeqAIJ matrix as CHOLMOD's CSC (the same arrays: CSR of a
   symmetric matrix is its CSC), using the upper triangle. The arrays are
   PETSc's, borrowed from Wrap to Unwrap. */
typedef struct {
  Mat                A;
  cholmod_sparse     S;
  const PetscInt    *ia, *ja;
  const PetscScalar *values;
  PetscInt           n;
} Wrapped;

static PetscErrorCode Wrap(Mat A, Wrapped *w)
{
  PetscBool done;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(w, sizeof(*w)));
  w->A = A;
  PetscCall(MatGetRowIJ(A, 0, PETSC_FALSE, PETSC_FALSE, &w->n, &w->ia, &w->ja, &done));
  PetscCheck(done, PETSC_COMM_SELF, PETSC_ERR_SUP, "Cannot get the matrix's CSR arrays");
  PetscCall(MatSeqAIJGetArrayRead(A, &w->values));
  w->S.nrow   = (size_t)w->n;
  w->S.ncol   = (size_t)w->n;
  w->S.nzmax  = (size_t)w->ia[w->n];
  w->S.p      = (void *)w->ia;
  w->S.i      = (void *)w->ja;
  w->S.x      = (void *)w->values;
  w->S.stype  = 1;
  w->S.itype  = CHOLMOD_INT;
  w->S.xtype  = CHOLMOD_REAL;
  w->S.dtype  = CHOLMOD_DOUBLE;
  w->S.sorted = 1;
  w->S.packed = 1;
  PetscFunctionReturn(0);
}

static PetscErrorCode Unwrap(Wrapped *w)
{
  PetscBool done;

  PetscFunctionBeginUser;
  PetscCall(MatSeqAIJRestoreArrayRead(w->A, &w->values));
  PetscCall(MatRestoreRowIJ(w->A, 0, PETSC_FALSE, PETSC_FALSE, &w->n, &w->ia, &w->ja, &done));
  PetscFunctionReturn(0);
}

/* Single-precision BLAS, from the same BLAS library as the double one. */
extern void strsv_(const char *, const char *, const char *, const int *, const float *, const int *, float *, const int *);
extern void sgemv_(const char *, const int *, const int *, const float *, const float *, const int *, const float *, const int *, const float *, float *, const int *);

/* The supernodal LLᵀ factor's values in single precision. */
static PetscErrorCode MakeSingle(FNCholmod chol)
{
  const cholmod_factor *L = chol->factor;
  const double         *x = (const double *)L->x;

  PetscFunctionBeginUser;
  if (!chol->single_solve || !L->is_super || !L->is_ll) PetscFunctionReturn(0);
  if (chol->single_size < L->xsize || chol->work_size < L->maxesize + 1) {
    PetscCall(PetscFree(chol->single));
    PetscCall(PetscFree2(chol->work_y, chol->work_t));
    PetscCall(PetscMalloc1(L->xsize, &chol->single));
    PetscCall(PetscMalloc2(L->n, &chol->work_y, L->maxesize + 1, &chol->work_t));
    chol->single_size = L->xsize;
    chol->work_size   = L->maxesize + 1;
  }
  for (size_t k = 0; k < L->xsize; k++) chol->single[k] = (float)x[k];
  chol->single_valid = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* x = A⁻¹ b through the single-precision factor: A(p,p) = L Lᵀ, so
   y = b(p), L Lᵀ z = y by supernodes (a dense triangle and a rectangle
   below it each), x(p) = z. As a preconditioner its 1e-7 relative error is
   far below CG's tolerance. */
static void SolveSingle(FNCholmod chol, const PetscScalar *b, PetscScalar *out)
{
  const cholmod_factor *L    = chol->factor;
  const int            *perm = (const int *)L->Perm, *super = (const int *)L->super, *pi = (const int *)L->pi, *px = (const int *)L->px, *rows = (const int *)L->s;
  const int             n = (int)L->n, one = 1;
  const float           minus = -1, plus = 1, zero = 0;
  float                *y = chol->work_y, *t = chol->work_t;

  for (int i = 0; i < n; i++) y[i] = (float)b[perm[i]];
  for (size_t k = 0; k < L->nsuper; k++) {
    const int    k1 = super[k], nscol = super[k + 1] - k1, nsrow = pi[k + 1] - pi[k], m = nsrow - nscol;
    const float *A = chol->single + px[k];
    strsv_("L", "N", "N", &nscol, A, &nsrow, y + k1, &one);
    if (m > 0) {
      sgemv_("N", &m, &nscol, &plus, A + nscol, &nsrow, y + k1, &one, &zero, t, &one);
      for (int i = 0; i < m; i++) y[rows[pi[k] + nscol + i]] -= t[i];
    }
  }
  for (size_t kk = L->nsuper; kk-- > 0;) {
    const int    k1 = super[kk], nscol = super[kk + 1] - k1, nsrow = pi[kk + 1] - pi[kk], m = nsrow - nscol;
    const float *A = chol->single + px[kk];
    if (m > 0) {
      for (int i = 0; i < m; i++) t[i] = y[rows[pi[kk] + nscol + i]];
      sgemv_("T", &m, &nscol, &minus, A + nscol, &nsrow, t, &one, &plus, y + k1, &one);
    }
    strsv_("L", "T", "N", &nscol, A, &nsrow, y + k1, &one);
  }
  for (int i = 0; i < n; i++) out[perm[i]] = y[i];
}

/* The symbolic analysis of A's pattern, and what a factorisation of it
   costs in CG iterations (for the lagging rule). */
static PetscErrorCode Analyse(FNCholmod chol, Mat A)
{
  Wrapped  csc;
  PetscInt unknowns;

  PetscFunctionBeginUser;
  if (chol->factor) cholmod_free_factor(&chol->factor, &chol->common);
  /* The old factor's single-precision copy goes too: kept through the
     analysis (whose ordering takes some 5 GB at 6000 fibrils) and the new
     factorisation, it took the process past this machine's 24 GB there. */
  PetscCall(PetscFree(chol->single));
  chol->single_size  = 0;
  chol->single_valid = PETSC_FALSE;
  PetscCall(Wrap(A, &csc));
  PetscCall(PetscLogEventBegin(event_analyse, 0, 0, 0, 0));
  chol->factor = cholmod_analyze(&csc.S, &chol->common);
  PetscCall(PetscLogEventEnd(event_analyse, 0, 0, 0, 0));
  PetscCall(Unwrap(&csc));
  /* A factor too large for 32-bit indices, or for this machine, is said
     before any numeric work, with the way out. */
  PetscCall(MatGetSize(A, &unknowns, NULL));
  PetscCheck(chol->factor || chol->common.status != CHOLMOD_TOO_LARGE, PETSC_COMM_SELF, PETSC_ERR_MEM,
             "the Cholesky factor of this network's Hessian (%" PetscInt_FMT
             " unknowns) has more than 2^31 entries (more than 17 GB), beyond CHOLMOD's 32-bit indices: too large for the direct preconditioner; use the iterative one, -options_file petsc-options/solver-iterative.opts (CG with GAMG)",
             unknowns);
  PetscCheck(chol->factor, PETSC_COMM_SELF, PETSC_ERR_LIB, "CHOLMOD analysis failed (status %d)", chol->common.status);
  {
    /* The factor's values (a supernodal one's with the supernodes'
       padding) in double precision and their single-precision copy, and
       the factorisation's update workspace. */
    const double values = PetscMax((double)chol->factor->xsize, chol->common.lnz);
    const double need   = values * (8.0 + (chol->single_solve ? 4.0 : 0.0)) + 8.0 * (double)chol->factor->maxcsize;
    PetscCheck(
        need <= chol->max_memory * 1e9, PETSC_COMM_SELF, PETSC_ERR_MEM,
        "the Cholesky factor of this network's Hessian would need %.3g GB, more than -cholmod_max_memory %.3g GB: too large for the direct preconditioner; use the iterative one, -options_file petsc-options/solver-iterative.opts (CG with GAMG)",
        need / 1e9, (double)chol->max_memory);
  }
  /* A factorisation runs BLAS-3 kernels; a CG iteration (two triangular
     solves, 4 flops per factor entry, plus a product with A) is
     memory-bound. On this machine at 1500 fibrils one single-threaded
     factorisation took as long as about 115 CG iterations with double-
     precision solves, which is fl / (25 lnz); two BLAS threads (the default
     -cholmod_factor_threads) make the factorisation 0.68 of that,
     single-precision solves halve a CG iteration (bench/factor,
     bench/ramp.sh). Small factors run far below BLAS-3 speed: on a
     40-fibril network one took as long as about 70 CG iterations, hence the
     floor of 60. The cost is a model, counted, not timed, and the same
     whatever the thread count: a decision that read the clock or the
     threads would make the run's path depend on them. */
  chol->lag.cost = 0.68 * chol->common.fl / (25 * PetscMax(chol->common.lnz, 1));
  if (chol->single_solve) chol->lag.cost /= 0.5;
  chol->lag.cost = PetscMax(chol->lag.cost, 60);
  chol->analysed = A;
  PetscCall(MatGetNonzeroState(A, &chol->nonzero_state));
  PetscFunctionReturn(0);
}

/* The numeric factorisation of A + β I, β = chol->shift times A's mean
   diagonal: unless `exact`, the previous shift reduced first (so a shift is
   dropped once no longer needed), then grown until the factorisation
   succeeds. */
static PetscErrorCode Factor(FNCholmod chol, Mat A, PetscBool exact)
{
  Wrapped   csc;
  PetscReal mean_diagonal, t0;
  Vec       diagonal;
  PetscInt  n;

  PetscFunctionBeginUser;
  t0 = MPI_Wtime();
  PetscCall(PetscLogEventBegin(event_factor, 0, 0, 0, 0));
  PetscCall(MatCreateVecs(A, &diagonal, NULL));
  PetscCall(MatGetDiagonal(A, diagonal));
  PetscCall(VecSum(diagonal, &mean_diagonal));
  PetscCall(VecGetSize(diagonal, &n));
  PetscCall(VecDestroy(&diagonal));
  mean_diagonal = n ? PetscAbsReal(mean_diagonal) / n : 1;
  PetscCheck(!PetscIsInfOrNanReal(mean_diagonal), PETSC_COMM_SELF, PETSC_ERR_FP, "The Hessian to factor has a non-finite diagonal (nodes too close together?)");
  {
    PetscReal norm;
    PetscCall(MatNorm(A, NORM_FROBENIUS, &norm));
    PetscCheck(!PetscIsInfOrNanReal(norm), PETSC_COMM_SELF, PETSC_ERR_FP, "The Hessian to factor has non-finite entries");
  }
  PetscCall(Wrap(A, &csc));
  if (!exact) {
    chol->shift = chol->shift > 1e-10 ? chol->shift / 10 : 0;
    chol->shift = PetscMax(chol->shift, chol->shift_min);
  }
  /* The factorisation's BLAS-3 kernels gain from a second thread (1.5x at
     1500 fibrils, bench/factor); the memory-bound solves do not, and an
     OpenBLAS thread left running busy-waits beside them. */
  if (openblas_set_num_threads && chol->factor_threads > 1) openblas_set_num_threads((int)chol->factor_threads);
  for (;;) {
    double beta[2] = {chol->shift * mean_diagonal, 0};
    int    ok      = cholmod_factorize_p(&csc.S, beta, NULL, 0, chol->factor, &chol->common);
    if (ok && chol->common.status == CHOLMOD_OK && chol->factor->minor == chol->factor->n) break;
    PetscCheck(chol->common.status == CHOLMOD_NOT_POSDEF || chol->common.status == CHOLMOD_OK, PETSC_COMM_SELF, PETSC_ERR_LIB, "CHOLMOD factorisation failed (status %d)", chol->common.status);
    PetscCheck(chol->shift < 1e4, PETSC_COMM_SELF, PETSC_ERR_MAT_CH_ZRPVT, "The Hessian stays indefinite even with a diagonal shift of %g times its mean diagonal", (double)chol->shift);
    chol->shift = chol->shift > 0 ? 10 * chol->shift : 1e-10;
    PetscCall(PetscInfo(NULL, "Hessian not positive definite: refactoring with a shift of %g of the mean diagonal\n", (double)chol->shift));
  }
  if (openblas_set_num_threads && chol->factor_threads > 1) openblas_set_num_threads(1);
  PetscCall(Unwrap(&csc));
  PetscCall(PetscLogEventEnd(event_factor, 0, 0, 0, 0));
  PetscCall(MakeSingle(chol));
  FNLagBuilt(&chol->lag);
  chol->factorizations++;
  chol->seconds += MPI_Wtime() - t0;
  PetscFunctionReturn(0);
}

static PetscErrorCode SetUp(PC pc)
{
  FNCholmod        chol;
  Mat              A;
  PetscObjectState state;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &chol));
  PetscCall(PCGetOperators(pc, NULL, &A));
  PetscCall(MatGetNonzeroState(A, &state));
  /* A grown pattern (new contacts) does not by itself retire the factor: the
     old one, of the old pattern, still preconditions the new Hessian, and is
     kept until the lagging rule asks for a new one; only then is the new
     pattern analysed. */
  if (!chol->factor || A != chol->analysed || (state != chol->nonzero_state && chol->lag.due)) {
    PetscCall(Analyse(chol, A));
    chol->lag.due = PETSC_TRUE;
  }
  if (chol->lag.due) PetscCall(Factor(chol, A, PETSC_FALSE));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodApply(FNCholmod chol, Vec b, Vec x)
{
  cholmod_dense      B;
  const PetscScalar *rhs;
  PetscScalar       *out;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCheck(chol->factor, PETSC_COMM_SELF, PETSC_ERR_ORDER, "The CHOLMOD preconditioner has no factor yet");
  PetscCall(VecGetLocalSize(b, &n));
  PetscCall(VecGetArrayRead(b, &rhs));
  if (chol->single_valid) {
    PetscCall(PetscLogEventBegin(event_solve, 0, 0, 0, 0));
    PetscCall(VecGetArrayWrite(x, &out));
    SolveSingle(chol, rhs, out);
    PetscCall(VecRestoreArrayWrite(x, &out));
    PetscCall(VecRestoreArrayRead(b, &rhs));
    PetscCall(PetscLogEventEnd(event_solve, 0, 0, 0, 0));
    PetscFunctionReturn(0);
  }
  PetscCall(PetscMemzero(&B, sizeof(B)));
  B.nrow  = (size_t)n;
  B.ncol  = 1;
  B.nzmax = (size_t)n;
  B.d     = (size_t)n;
  B.x     = (void *)rhs;
  B.xtype = CHOLMOD_REAL;
  B.dtype = CHOLMOD_DOUBLE;
  PetscCall(PetscLogEventBegin(event_solve, 0, 0, 0, 0));
  PetscCheck(cholmod_solve2(CHOLMOD_A, chol->factor, &B, NULL, &chol->x, NULL, &chol->y, &chol->e, &chol->common), PETSC_COMM_SELF, PETSC_ERR_LIB, "CHOLMOD solve failed (status %d)", chol->common.status);
  PetscCall(PetscLogEventEnd(event_solve, 0, 0, 0, 0));
  PetscCall(VecRestoreArrayRead(b, &rhs));
  PetscCall(VecGetArrayWrite(x, &out));
  PetscCall(PetscArraycpy(out, (const PetscScalar *)chol->x->x, n));
  PetscCall(VecRestoreArrayWrite(x, &out));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodHasFactor(FNCholmod chol, PetscBool *has)
{
  PetscFunctionBeginUser;
  *has = (PetscBool)(chol->factor && chol->factorizations > 0);
  PetscFunctionReturn(0);
}

static PetscErrorCode Apply(PC pc, Vec b, Vec x)
{
  FNCholmod chol;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &chol));
  PetscCall(FNCholmodApply(chol, b, x));
  PetscFunctionReturn(0);
}

static PetscErrorCode Destroy(PC pc)
{
  FNCholmod chol;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &chol));
  if (chol->factor) cholmod_free_factor(&chol->factor, &chol->common);
  PetscCall(PetscFree(chol->single));
  PetscCall(PetscFree2(chol->work_y, chol->work_t));
  if (chol->x) cholmod_free_dense(&chol->x, &chol->common);
  if (chol->y) cholmod_free_dense(&chol->y, &chol->common);
  if (chol->e) cholmod_free_dense(&chol->e, &chol->common);
  cholmod_finish(&chol->common);
  PetscCall(PetscFree(chol));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodCreate(PC pc, FNCholmod *chol_out)
{
  FNCholmod chol;

  PetscFunctionBeginUser;
  if (event_analyse < 0) {
    PetscClassId id;
    PetscCall(PetscClassIdRegister("fibrilnet CHOLMOD", &id));
    PetscCall(PetscLogEventRegister("FNCholAnalyse", id, &event_analyse));
    PetscCall(PetscLogEventRegister("FNCholFactor", id, &event_factor));
    PetscCall(PetscLogEventRegister("FNCholSolve", id, &event_solve));
  }
  PetscCall(PetscNew(&chol));
  cholmod_start(&chol->common);
  chol->common.print                      = 0; /* statuses are checked here, not printed */
  chol->common.quick_return_if_not_posdef = 1;
  /* The better of AMD (small or sparse networks) and CHOLMOD's nested
     dissection, which at 1500 fibrils makes 8 % fewer flops than METIS's
     (bench/factor). */
  chol->common.nmethods           = 2;
  chol->common.method[0].ordering = CHOLMOD_AMD;
  chol->common.method[1].ordering = CHOLMOD_NESDIS;
  chol->lag.due                   = PETSC_TRUE;
  /* A piece the crack has nearly freed (held by one contact or hinge) makes
     the convex part singular to round-off, and P⁻¹g huge on it, so the step
     cap then stalls Newton; a floor on the shift keeps P⁻¹ bounded there
     (measured: a 30-fibril run to failure stalled after its peak without it,
     and failed cleanly with 1e-4). */
  chol->shift_min = 1e-4;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-cholmod_shift_min", &chol->shift_min, NULL));
  chol->single_solve = PETSC_TRUE;
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-cholmod_single_solve", &chol->single_solve, NULL));
  /* Four fifths of the memory: the rest of the run needs some. Only a
     check, so the machine decides nothing in the numerical path. */
  chol->max_memory = 0.8e-9 * (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-cholmod_max_memory", &chol->max_memory, NULL));
  PetscCheck(chol->max_memory > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-cholmod_max_memory %g: expected a positive size (GB)", (double)chol->max_memory);
  PetscCheck(chol->shift_min >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-cholmod_shift_min %g: expected a shift >= 0", (double)chol->shift_min);
  /* The thread count changes the factor's rounding (OpenBLAS splits its
     dpotrf differently), so it is a setting of the run, the same on any
     number of ranks, never derived from the machine or the rank count. */
  chol->factor_threads = FN_CHOLMOD_FACTOR_THREADS;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-cholmod_factor_threads", &chol->factor_threads, NULL));
  PetscCheck(chol->factor_threads >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-cholmod_factor_threads %" PetscInt_FMT ": expected at least 1", chol->factor_threads);
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetName(pc, "CHOLMOD Cholesky, lagged, shifted when not positive definite"));
  PetscCall(PCShellSetContext(pc, chol));
  PetscCall(PCShellSetSetUp(pc, SetUp));
  PetscCall(PCShellSetApply(pc, Apply));
  PetscCall(PCShellSetDestroy(pc, Destroy));
  *chol_out = chol;
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodRequestRefactor(FNCholmod chol)
{
  PetscFunctionBeginUser;
  chol->lag.due = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodSolveDone(FNCholmod chol, PetscInt its, PetscBool failed)
{
  PetscFunctionBeginUser;
  FNLagSolveDone(&chol->lag, its, failed);
  if (chol->lag.due)
    PetscCall(
        PetscInfo(NULL, "CHOLMOD factor %" PetscInt_FMT " (cost %.0f CG iterations) retired after %" PetscInt_FMT " solves, %" PetscInt_FMT " iterations\n", chol->factorizations, (double)chol->lag.cost, chol->lag.solves_since, chol->lag.its_since));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodSetRefactorIterations(FNCholmod chol, PetscInt its)
{
  PetscFunctionBeginUser;
  chol->lag.fixed_its = its;
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodRefactorPending(FNCholmod chol, Mat P, PetscBool *pending)
{
  PetscFunctionBeginUser;
  *pending = (PetscBool)(chol->lag.due || !chol->factor || P != chol->analysed);
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodGetState(FNCholmod chol, FNCholmodState *state)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(state, sizeof(*state)));
  state->shift          = chol->shift;
  state->factorizations = chol->factorizations;
  state->solves_since   = chol->lag.solves_since;
  state->its_since      = chol->lag.its_since;
  state->factor_threads = chol->factor_threads;
  state->refactor       = chol->lag.due;
  state->has_factor     = (PetscBool)(chol->factor && chol->factorizations > 0);
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodRestore(FNCholmod chol, Mat P, const FNCholmodState *state)
{
  PetscFunctionBeginUser;
  if (state->has_factor) {
    chol->shift = state->shift;
    PetscCall(Analyse(chol, P));
    PetscCall(Factor(chol, P, PETSC_TRUE));
  }
  chol->factorizations   = state->factorizations;
  chol->lag.solves_since = state->solves_since;
  chol->lag.its_since    = state->its_since;
  chol->lag.due          = state->refactor;
  PetscFunctionReturn(0);
}

PetscErrorCode FNCholmodGetStats(FNCholmod chol, PetscInt *factorizations, PetscReal *seconds, PetscReal *shift)
{
  PetscFunctionBeginUser;
  if (factorizations) *factorizations = chol->factorizations;
  if (seconds) *seconds = chol->seconds;
  if (shift) *shift = chol->shift;
  PetscFunctionReturn(0);
}
