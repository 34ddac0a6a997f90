/* The lowest curvature of the energy at an equilibrium: the smallest
   eigenvalue of the Hessian over the free nodes, by a SLEPc eigensolver
   preconditioned with the preconditioner the Newton solve already has:
   LOBPCG with its CHOLMOD factor, Jacobi-Davidson with the PETSc
   preconditioner -pc_type chose (GAMG). A negative one says the
   equilibrium is a saddle, and its eigenvector is the direction to leave
   it along. */
#include "fibrilnet.h"
#include "fibrilnet/solver.h"
#include <slepceps.h>
#include <petscblaslapack.h>

static PetscLogEvent event_stability = -1;

struct _p_FNStability {
  EPS             eps;
  FNCholmod       chol;      /* the preconditioner, or NULL: */
  PC              newton_pc; /* the Newton solve's, or NULL (none) */
  FNDistributedPC dist;      /* a network over ranks: the eigensolver on their shares; else NULL */
  Vec             share;     /* then the start and the eigenvector in the distributed layout */
  Vec             guess;     /* the last eigenvector (serial, whole on every rank) */
  PetscBool       have_guess;
  PetscInt        seed;      /* of the eigensolver's random start, drawn anew for each solve */
  PetscReal       ritz;      /* the eigensolver's last approximation of the lowest eigenvalue */
  PetscInt        dense_max; /* up to this many unknowns, LAPACK's dense solver instead */
  PetscBool       warned;    /* that a check did not converge (said once per run) */
};

/* Keeps the eigensolver's current approximation: where it does not
   converge, the Ritz value it reached is the Rayleigh quotient of its
   iterate, an upper bound of the lowest eigenvalue (its vectors past the
   converged ones are not in the EPS's basis). */
static PetscErrorCode KeepRitzValue(EPS eps, PetscInt its, PetscInt nconv, PetscScalar *eigr, PetscScalar *eigi, PetscReal *errest, PetscInt nest, void *ctx)
{
  FNStability s = (FNStability)ctx;

  PetscFunctionBeginUser;
  if (nest > 0) s->ritz = PetscRealPart(eigr[0]);
  PetscFunctionReturn(0);
}

static PetscErrorCode ApplyNewtonPC(PC pc, Vec b, Vec x)
{
  PC newton_pc;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &newton_pc));
  PetscCall(PCApply(newton_pc, b, x));
  PetscFunctionReturn(0);
}

static PetscErrorCode ApplyOverRanks(PC pc, Vec b, Vec x)
{
  FNDistributedPC dist;
  PC              inner;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &dist));
  PetscCall(FNDistributedPCGetInner(dist, &inner)); /* BDDC's is made again as the elements' nodes change */
  PetscCall(PCApply(inner, b, x));
  PetscFunctionReturn(0);
}

static PetscErrorCode ApplyFactor(PC pc, Vec b, Vec x)
{
  FNCholmod chol;
  PetscBool has;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &chol));
  PetscCall(FNCholmodHasFactor(chol, &has));
  /* A solve that converged before any linear solve has no factor yet. */
  if (has)
    PetscCall(FNCholmodApply(chol, b, x));
  else
    PetscCall(VecCopy(b, x));
  PetscFunctionReturn(0);
}

PetscErrorCode FNStabilityCreate(FNCholmod chol, PC newton_pc, FNDistributedPC dist, FNStability *stability_out)
{
  FNStability s;
  ST          st;
  KSP         ksp;
  PC          pc;
  PetscBool   initialized;

  PetscFunctionBeginUser;
  PetscCall(SlepcInitialized(&initialized));
  if (!initialized) PetscCall(SlepcInitialize(NULL, NULL, NULL, NULL));
  if (event_stability < 0) {
    PetscClassId id;
    PetscCall(PetscClassIdRegister("fibrilnet stability", &id));
    PetscCall(PetscLogEventRegister("FNStability", id, &event_stability));
  }
  PetscCall(PetscNew(&s));
  s->chol      = chol;
  s->newton_pc = chol ? NULL : newton_pc;
  s->dist      = dist;
  s->seed      = 1;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-seed", &s->seed, NULL));
  s->dense_max = 600;
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-stability_dense_max", &s->dense_max, NULL));
  PetscCheck(s->dense_max >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-stability_dense_max %" PetscInt_FMT ": expected a number of unknowns >= 0", s->dense_max);
  if (dist) {
    PC       inner;
    MPI_Comm comm;
    PetscCall(FNDistributedPCGetInner(dist, &inner));
    PetscCall(PetscObjectGetComm((PetscObject)inner, &comm));
    PetscCall(EPSCreate(comm, &s->eps));
  } else
    PetscCall(EPSCreate(PETSC_COMM_SELF, &s->eps));
  PetscCall(EPSSetOptionsPrefix(s->eps, "stability_"));
  PetscCall(EPSSetProblemType(s->eps, EPS_HEP));
  /* With a PETSc preconditioner (GAMG, an approximation of the convex
     part's inverse) LOBPCG on one vector did not converge in 300
     iterations at 1500 fibrils, on three it took 212 and 66 (each three
     preconditioner applications) and at 12 000 fibrils ran out of its 300;
     generalized Davidson, one application per iteration, took 300 and 75
     at 1500 fibrils; Jacobi-Davidson, its correction solved by 10
     preconditioned CG iterations, 32 and 8, in half GD's time (5 CG: 59
     and 16; 20: 17 and 6, neither faster). With the factor LOBPCG on one
     vector is the cheaper (bench/RESULTS.md). */
  PetscCall(EPSSetType(s->eps, s->newton_pc ? EPSJD : EPSLOBPCG));
  PetscCall(EPSLOBPCGSetBlockSize(s->eps, 1));
  PetscCall(EPSSetWhichEigenpairs(s->eps, EPS_SMALLEST_REAL));
  PetscCall(EPSSetDimensions(s->eps, 1, PETSC_DEFAULT, PETSC_DEFAULT));
  PetscCall(EPSSetConvergenceTest(s->eps, EPS_CONV_NORM));
  /* The residual ||Hv - lambda v|| converged to 1e-8 of ||H|| (of order
     1e3 N/m: stretching and contacts), not SLEPc's 1e-6, which leaves
     residuals far above the soft modes' curvatures: started from the last
     state's mode, LOBPCG then stopped on a stiffer one (a 750-fibril state:
     2.8e-4 N/m where the lowest is 2.7e-5; a floppy 100-fibril ramp
     reported 7.7e-6 where one state's is 3.5e-8, another +1.8e-6 where one
     is -2.7e-8). 1e-7 still missed that negative one (bench/RESULTS.md). */
  PetscCall(EPSSetTolerances(s->eps, 1e-8, 300));
  PetscCall(EPSGetST(s->eps, &st));
  PetscCall(STSetType(st, STPRECOND));
  PetscCall(STGetKSP(st, &ksp));
  if (s->newton_pc) {
    /* Near convergence JD's correction operator is positive on the
       complement of its Ritz vector: CG for it. */
    PetscCall(KSPSetType(ksp, KSPCG));
    PetscCall(KSPSetTolerances(ksp, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT, 10));
  } else
    PetscCall(KSPSetType(ksp, KSPPREONLY));
  PetscCall(KSPGetPC(ksp, &pc));
  if (dist) {
    PetscCall(PCSetType(pc, PCSHELL));
    PetscCall(PCShellSetName(pc, "the Newton solve's preconditioner over the ranks"));
    PetscCall(PCShellSetContext(pc, dist));
    PetscCall(PCShellSetApply(pc, ApplyOverRanks));
  } else if (chol) {
    PetscCall(PCSetType(pc, PCSHELL));
    PetscCall(PCShellSetName(pc, "the Newton solve's CHOLMOD factor"));
    PetscCall(PCShellSetContext(pc, chol));
    PetscCall(PCShellSetApply(pc, ApplyFactor));
  } else if (newton_pc) {
    /* Applied as built for the Newton solve (PCApply sets it up if no
       solve has yet). */
    PetscCall(PCSetType(pc, PCSHELL));
    PetscCall(PCShellSetName(pc, "the Newton solve's preconditioner"));
    PetscCall(PCShellSetContext(pc, newton_pc));
    PetscCall(PCShellSetApply(pc, ApplyNewtonPC));
  } else
    PetscCall(PCSetType(pc, PCNONE));
  PetscCall(EPSSetFromOptions(s->eps));
  PetscCall(EPSMonitorSet(s->eps, KeepRitzValue, s, NULL));
  *stability_out = s;
  PetscFunctionReturn(0);
}

PetscErrorCode FNStabilityDestroy(FNStability *s)
{
  PetscFunctionBeginUser;
  if (!*s) PetscFunctionReturn(0);
  PetscCall(EPSDestroy(&(*s)->eps));
  PetscCall(VecDestroy(&(*s)->share));
  PetscCall(VecDestroy(&(*s)->guess));
  PetscCall(PetscFree(*s));
  PetscFunctionReturn(0);
}

/* *lambda: the lowest eigenvalue found of H (N/m, for a unit displacement
   vector), v (may be NULL) its eigenvector; *its the eigensolver's iterations. The
   previous call's eigenvector starts the next. */
/* Small Hessians: LAPACK's dense eigensolver, exact and robust where an
   iterative eigensolver can break down (a subspace of dimension near n). */
static PetscErrorCode LowestDense(Mat H, PetscReal *lambda, Vec v)
{
  Mat          D;
  PetscScalar *a, *z, *work;
  PetscReal   *w, abstol = 0, unused = 0;
  PetscBLASInt n, one = 1, found, lwork, *iwork, *fail, info;
  PetscInt     size;
  PetscBool    shell;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(H, &size, NULL));
  PetscCall(PetscBLASIntCast(size, &n));
  lwork = 8 * n;
  PetscCall(PetscObjectTypeCompare((PetscObject)H, MATSHELL, &shell));
  if (shell) /* a network over ranks: the operator of the distributed Hessian */
    PetscCall(MatComputeOperator(H, MATSEQDENSE, &D));
  else
    PetscCall(MatConvert(H, MATSEQDENSE, MAT_INITIAL_MATRIX, &D));
  PetscCall(MatDenseGetArray(D, &a));
  PetscCall(PetscMalloc5(n, &w, n, &z, lwork, &work, 5 * n, &iwork, n, &fail));
  PetscCallBLAS("LAPACKsyevx", LAPACKsyevx_("V", "I", "L", &n, a, &n, &unused, &unused, &one, &one, &abstol, &found, w, z, &n, work, &lwork, iwork, fail, &info));
  PetscCheck(!info && found == 1, PETSC_COMM_SELF, PETSC_ERR_LIB, "LAPACK syevx failed (info %d)", (int)info);
  *lambda = w[0];
  if (v) {
    PetscScalar *out;
    PetscCall(VecGetArrayWrite(v, &out));
    PetscCall(PetscArraycpy(out, z, n));
    PetscCall(VecRestoreArrayWrite(v, &out));
  }
  PetscCall(PetscFree5(w, z, work, iwork, fail));
  PetscCall(MatDenseRestoreArray(D, &a));
  PetscCall(MatDestroy(&D));
  PetscFunctionReturn(0);
}

/* The eigensolver's name for messages (-stability_eps_type may have
   chosen another). */
static const char *MethodName(FNStability s)
{
  PetscBool lobpcg = PETSC_FALSE, gd = PETSC_FALSE, jd = PETSC_FALSE;
  EPSType   type = NULL;

  (void)EPSGetType(s->eps, &type);
  (void)PetscObjectTypeCompare((PetscObject)s->eps, EPSLOBPCG, &lobpcg);
  (void)PetscObjectTypeCompare((PetscObject)s->eps, EPSGD, &gd);
  (void)PetscObjectTypeCompare((PetscObject)s->eps, EPSJD, &jd);
  return lobpcg ? "LOBPCG" : gd ? "generalized Davidson" : jd ? "Jacobi-Davidson" : type ? type : "eigensolver";
}

/* A random stream started afresh from -seed: the same numbers for every
   solve, whatever solves came before. */
static PetscErrorCode SeedAfresh(FNStability s, PetscRandom rng)
{
  PetscFunctionBeginUser;
  PetscCall(PetscRandomSetSeed(rng, (unsigned long)s->seed + 3000017UL));
  PetscCall(PetscRandomSeed(rng));
  PetscFunctionReturn(0);
}

/* EPSSolve with errors returned, not raised: LOBPCG breaks down when its
   search directions become dependent (a start that already is an
   eigenvector). SLEPc's random vectors (a start without a guess, a
   restart) come from a stream seeded afresh from -seed for every solve, so
   a solve is a function of its matrix and start alone, not of how many
   solves came before it (a resumed run has made fewer). */
static PetscErrorCode TrySolve(FNStability s, PetscBool *ok)
{
  BV             bv;
  PetscRandom    rng;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(EPSGetBV(s->eps, &bv));
  PetscCall(BVGetRandomContext(bv, &rng));
  PetscCall(SeedAfresh(s, rng));
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  ierr = EPSSolve(s->eps);
  PetscCall(PetscPopErrorHandler());
  *ok = (PetscBool)(ierr == 0);
  PetscFunctionReturn(0);
}

PetscErrorCode FNStabilityLowest(FNStability s, Mat H, PetscReal *lambda, Vec v, PetscInt *its)
{
  PetscInt    nconv, n;
  PetscScalar ki;
  PetscBool   ok;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(event_stability, 0, 0, 0, 0));
  PetscCall(MatGetSize(H, &n, NULL));
  *its = 0;
  if (n <= s->dense_max) {
    PetscCall(LowestDense(H, lambda, v));
    PetscCall(PetscLogEventEnd(event_stability, 0, 0, 0, 0));
    PetscFunctionReturn(0);
  }
  if (!s->guess) PetscCall(MatCreateVecs(H, &s->guess, NULL));
  s->ritz = 0;
  if (s->dist) {
    Mat H_ranks;
    PetscCall(FNDistributedPCGetHessian(s->dist, &H_ranks));
    if (!s->share) PetscCall(MatCreateVecs(H_ranks, &s->share, NULL));
    /* The preconditioner as the Newton solve has it, set up if no solve
       has yet (it is then applied directly). */
    PetscCall(PCSetUp(s->newton_pc));
    PetscCall(EPSSetOperators(s->eps, H_ranks, NULL));
    if (s->have_guess)
      PetscCall(FNDistributedPCToShare(s->dist, s->guess, s->share));
    else {
      /* A random start drawn whole (every rank alike), so that it is the
         same vector on any number of ranks. */
      PetscRandom rng;
      Vec         start;
      PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
      PetscCall(SeedAfresh(s, rng));
      PetscCall(VecDuplicate(s->guess, &start));
      PetscCall(VecSetRandom(start, rng));
      PetscCall(FNDistributedPCToShare(s->dist, start, s->share));
      PetscCall(VecDestroy(&start));
      PetscCall(PetscRandomDestroy(&rng));
    }
    PetscCall(EPSSetInitialSpace(s->eps, 1, &s->share));
  } else {
    PetscCall(EPSSetOperators(s->eps, H, NULL));
    if (s->have_guess) PetscCall(EPSSetInitialSpace(s->eps, 1, &s->guess));
  }
  PetscCall(TrySolve(s, &ok));
  if (!ok) {
    /* Again from a random start. */
    PetscCall(EPSSetInitialSpace(s->eps, 0, NULL));
    PetscCall(TrySolve(s, &ok));
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_LIB, "%s failed twice on the Hessian's lowest eigenvalue", MethodName(s));
  }
  PetscCall(EPSGetIterationNumber(s->eps, its));
  PetscCall(EPSGetConverged(s->eps, &nconv));
  if (nconv > 0) {
    if (s->dist) {
      PetscCall(EPSGetEigenpair(s->eps, 0, lambda, &ki, s->share, NULL));
      PetscCall(FNDistributedPCFromAll(s->dist, s->share, s->guess));
    } else
      PetscCall(EPSGetEigenpair(s->eps, 0, lambda, &ki, s->guess, NULL));
    s->have_guess = PETSC_TRUE;
  } else {
    /* Not converged (a preconditioner much weaker than the factor): the
       Ritz value reached, an upper bound, and the last eigenvector, if
       any, as the direction and the next start. */
    PetscInt max_its;
    PetscCall(EPSGetTolerances(s->eps, NULL, &max_its));
    *lambda = s->ritz;
    if (!s->warned)
      PetscCall(PetscFPrintf(PETSC_COMM_WORLD, PETSC_STDERR,
                             "fibrilnet: warning: the stability check did not converge in %" PetscInt_FMT
                             " %s iterations (-stability_eps_max_it) with this preconditioner; lowest_curvature is then its last Ritz value, an upper bound of the lowest curvature (said once per run)\n",
                             max_its, MethodName(s)));
    s->warned = PETSC_TRUE;
  }
  if (v) PetscCall(VecCopy(s->guess, v));
  PetscCall(PetscLogEventEnd(event_stability, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode FNStabilitySave(FNStability s, FILE *f)
{
  const PetscScalar *v = NULL;
  PetscInt           n = 0;

  PetscFunctionBeginUser;
  if (s->have_guess) {
    PetscCall(VecGetLocalSize(s->guess, &n));
    PetscCall(VecGetArrayRead(s->guess, &v));
  }
  PetscCall(FNRecordWrite(f, "lowest_mode", sizeof(PetscScalar), n, v));
  if (s->have_guess) PetscCall(VecRestoreArrayRead(s->guess, &v));
  PetscFunctionReturn(0);
}

PetscErrorCode FNStabilityLoad(FNStability s, Mat H, FILE *f, const char path[])
{
  PetscScalar *saved;
  PetscInt     n, size;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(H, &size, NULL));
  PetscCall(FNRecordReadAlloc(f, path, "lowest_mode", sizeof(PetscScalar), size, &n, &saved));
  s->have_guess = (PetscBool)(n > 0);
  if (!n) PetscFunctionReturn(0);
  PetscCheck(n == size, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the lowest mode has %" PetscInt_FMT " entries, this network %" PetscInt_FMT " unknowns", path, n, size);
  if (!s->guess) PetscCall(MatCreateVecs(H, &s->guess, NULL));
  {
    PetscScalar *v;
    PetscCall(VecGetArrayWrite(s->guess, &v));
    PetscCall(PetscArraycpy(v, saved, n));
    PetscCall(VecRestoreArrayWrite(s->guess, &v));
  }
  PetscCall(PetscFree(saved));
  PetscFunctionReturn(0);
}
