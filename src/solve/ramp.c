/* The quasi-static strain ramp. At each increment the moving grip is set to
   the new strain and the energy is minimised over the free nodes by PETSc's
   SNES (newtonls): the gradient is the function, the exact Hessian its
   Jacobian, the energy its objective. Linear systems are solved by CG
   preconditioned with a lagged CHOLMOD factor (solve/cholmod.c) of the
   Hessian's element-wise convex part, which stays positive definite where
   the Hessian is not, refactored only when CG needs many iterations. The line
   search tests the energy while its change is above round-off and the
   gradient norm below that, so tight tolerances stay reachable. Increments
   start from a secant predictor (an affine one at the first) and are cut when
   a solve fails and grown back when solves are easy. With breaking, the
   predictor also says where the next break is due, and the increment is cut
   to land there (a located first break), checked after the solve. */
#include "fibrilnet.h"

struct _p_FNRamp {
  FNEnergy   energy;
  FNNetwork  net;
  PetscReal *x, *x_reference, *gradient; /* all nodes */
  PetscReal  L0, section, y_fixed_top;
  PetscReal  strain; /* prescribed at the grips now */

  /* options */
  PetscReal strain_max, strain_step, strain_step_min, strain_step_max;
  PetscReal path[32]; /* strains to ramp through in turn, from 0 */
  PetscInt  n_path;
  PetscReal rtol, atol, stall_rtol;
  PetscInt  easy_its, refactor_its;
  PetscReal max_displacement;
  PetscReal cap; /* this Newton step's cap on a node's move: -ramp_max_displacement, doubled while capped steps are taken whole */

  SNES       snes;
  FNCholmod  chol; /* NULL when the user chose another -pc_type */
  Vec        u, u_saved, u_previous, u_trial;
  PetscReal  g0;               /* gradient norm the increment starts from, at least nominal_g0 */
  PetscReal  nominal_g0;       /* g0 of the last increment scaled to a nominal one (-strain_step) */
  PetscReal  checkpoint_gnorm; /* |g| at the last tenth Newton iteration, for the creep test */
  PetscInt   n_stops;
  PetscReal *stops; /* strains the ramp must land on, sorted */

  FNFracture    fracture; /* NULL when breaking is off */
  FNRampSummary summary;
  FNRampRow     last_row; /* the previous equilibrium, for the work */
};

static PetscErrorCode SetPrescribed(FNRamp ramp, PetscReal strain)
{
  const FNNetwork net = ramp->net;

  PetscFunctionBeginUser;
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    if (ramp->energy->dof[n] >= 0) continue;
    for (PetscInt k = 0; k < 3; k++) ramp->x[3 * n + k] = ramp->x_reference[3 * n + k];
    if (net->grip[n] == FN_GRIP_MOVING) ramp->x[3 * n + 1] += strain * ramp->L0;
  }
  ramp->strain = strain;
  PetscFunctionReturn(0);
}

/* Free-node unknowns u into the full positions x, and back. */
static PetscErrorCode Scatter(FNRamp ramp, Vec u)
{
  const PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(u, &a));
  for (PetscInt n = 0; n < ramp->net->n_nodes; n++) {
    const PetscInt d = ramp->energy->dof[n];
    if (d >= 0)
      for (PetscInt k = 0; k < 3; k++) ramp->x[3 * n + k] = a[3 * d + k];
  }
  PetscCall(VecRestoreArrayRead(u, &a));
  PetscFunctionReturn(0);
}

static PetscErrorCode Gather(FNRamp ramp, const PetscReal *full, Vec u)
{
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayWrite(u, &a));
  for (PetscInt n = 0; n < ramp->net->n_nodes; n++) {
    const PetscInt d = ramp->energy->dof[n];
    if (d >= 0)
      for (PetscInt k = 0; k < 3; k++) a[3 * d + k] = full[3 * n + k];
  }
  PetscCall(VecRestoreArrayWrite(u, &a));
  PetscFunctionReturn(0);
}

/* Back to the saved equilibrium (ramp->u_saved) at the given strain. */
static PetscErrorCode ReturnToSaved(FNRamp ramp, PetscReal strain)
{
  PetscFunctionBeginUser;
  PetscCall(VecCopy(ramp->u_saved, ramp->u));
  PetscCall(SetPrescribed(ramp, strain));
  PetscCall(Scatter(ramp, ramp->u));
  PetscFunctionReturn(0);
}

static PetscErrorCode FormObjective(SNES snes, Vec u, PetscReal *E, void *ctx)
{
  FNRamp ramp = (FNRamp)ctx;

  PetscFunctionBeginUser;
  PetscCall(Scatter(ramp, u));
  PetscCall(FNEnergyEvaluate(ramp->energy, ramp->x, NULL, E, NULL));
  PetscFunctionReturn(0);
}

static PetscErrorCode FormGradient(SNES snes, Vec u, Vec g, void *ctx)
{
  FNRamp    ramp = (FNRamp)ctx;
  PetscReal E;

  PetscFunctionBeginUser;
  PetscCall(Scatter(ramp, u));
  PetscCall(FNEnergyEvaluate(ramp->energy, ramp->x, NULL, &E, ramp->gradient));
  PetscCall(Gather(ramp, ramp->gradient, g));
  if (PetscIsInfOrNanReal(E)) PetscCall(SNESSetFunctionDomainError(snes));
  PetscFunctionReturn(0);
}

/* The exact Hessian, and its element-wise convex part as the matrix the
   preconditioner is built from, assembled only when it will be factored. */
static PetscErrorCode FormHessian(SNES snes, Vec u, Mat J, Mat P, void *ctx)
{
  FNRamp    ramp = (FNRamp)ctx;
  Mat       H, H_convex;
  PetscBool needed = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(Scatter(ramp, u));
  PetscCall(FNEnergyHessian(ramp->energy, ramp->x, &H));
  if (ramp->chol) PetscCall(FNCholmodRefactorPending(ramp->chol, P, &needed));
  if (needed) PetscCall(FNEnergyConvexHessian(ramp->energy, ramp->x, &H_convex));
  PetscFunctionReturn(0);
}

/* After each linear solve: a slow CG asks for a fresh factor. Where CG met
   negative curvature (the Hessian is indefinite: buckling, compressed
   contacts, or a mechanism whose curvature is zero to round-off) its iterate
   so far is kept: a truncated Newton step, a descent direction. Only when
   that happens at the first iteration does the step become the
   preconditioned gradient step P⁻¹g (descent, since P is positive definite). */
static PetscErrorCode PostSolve(KSP ksp, Vec b, Vec x, void *ctx)
{
  FNRamp             ramp = (FNRamp)ctx;
  KSPConvergedReason reason;
  PetscInt           its;

  PetscFunctionBeginUser;
  PetscCall(KSPGetConvergedReason(ksp, &reason));
  PetscCall(KSPGetIterationNumber(ksp, &its));
  if (reason == KSP_DIVERGED_INDEFINITE_MAT && its == 0) {
    PC pc;
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCApply(pc, b, x));
    PetscCall(PetscInfo(ksp, "Negative curvature at the first CG iteration: taking the preconditioned gradient step\n"));
  } else if (reason == KSP_DIVERGED_INDEFINITE_MAT)
    PetscCall(PetscInfo(ksp, "Negative curvature after %" PetscInt_FMT " CG iterations: taking the truncated Newton step\n", its));
  if (ramp->chol) PetscCall(FNCholmodSolveDone(ramp->chol, its, (PetscBool)(reason < 0 && reason != KSP_DIVERGED_INDEFINITE_MAT)));
  PetscFunctionReturn(0);
}

/* No node moves more than ramp->cap in one step: along a mechanism
   (near-zero curvature: a dangling piece, a hinge) the Newton step is huge
   and the quadratic model meaningless there. Only the nodes over the cap are
   scaled back, so one mechanism does not throttle the step of the whole
   network; should that clipped step not be a descent direction, the whole
   step is scaled instead (*lambda). *capped says whether the cap acted. W is
   workspace. */
static PetscErrorCode CapStep(FNRamp ramp, Vec F, Vec Y, Vec W, PetscReal *slope, PetscReal *lambda, PetscBool *capped)
{
  PetscReal          largest = 0, clipped_slope = 0;
  PetscInt           n;
  const PetscScalar *y, *f;
  PetscScalar       *w;

  PetscFunctionBeginUser;
  *lambda = 1;
  *capped = PETSC_FALSE;
  PetscCall(VecGetLocalSize(Y, &n));
  PetscCall(VecGetArrayRead(Y, &y));
  for (PetscInt i = 0; i < n; i += 3) largest = PetscMax(largest, PetscSqrtReal(y[i] * y[i] + y[i + 1] * y[i + 1] + y[i + 2] * y[i + 2]));
  PetscCall(VecRestoreArrayRead(Y, &y));
  if (largest <= ramp->cap) PetscFunctionReturn(0);
  *capped = PETSC_TRUE;
  PetscCall(VecCopy(Y, W));
  PetscCall(VecGetArray(W, &w));
  PetscCall(VecGetArrayRead(F, &f));
  for (PetscInt i = 0; i < n; i += 3) {
    const PetscReal length = PetscSqrtReal(w[i] * w[i] + w[i + 1] * w[i + 1] + w[i + 2] * w[i + 2]);
    if (length > ramp->cap)
      for (PetscInt k = 0; k < 3; k++) w[i + k] *= ramp->cap / length;
    for (PetscInt k = 0; k < 3; k++) clipped_slope -= f[i + k] * w[i + k];
  }
  PetscCall(VecRestoreArrayRead(F, &f));
  PetscCall(VecRestoreArray(W, &w));
  if (clipped_slope < 0) {
    PetscCall(VecCopy(W, Y));
    *slope = clipped_slope;
  } else
    *lambda = ramp->cap / largest;
  PetscFunctionReturn(0);
}

/* Y = P⁻¹F, the preconditioned gradient (descent: P is positive definite),
   or F itself should round-off spoil that; *slope = -F·Y. */
static PetscErrorCode GradientDirection(SNES snes, Vec F, PetscReal fnorm, Vec Y, PetscReal *slope)
{
  KSP ksp;
  PC  pc;

  PetscFunctionBeginUser;
  PetscCall(SNESGetKSP(snes, &ksp));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(PCApply(pc, F, Y));
  PetscCall(VecDot(F, Y, slope));
  *slope = -*slope;
  if (!(*slope < 0)) {
    PetscCall(VecCopy(F, Y));
    *slope = -fnorm * fnorm;
  }
  PetscFunctionReturn(0);
}

/* Armijo on the energy while its change is resolvable; below round-off the
   step is taken when it reduces the gradient norm. */
static PetscErrorCode LineSearch(SNESLineSearch ls, void *ctx)
{
  FNRamp    ramp = (FNRamp)ctx;
  SNES      snes;
  Vec       X, F, Y, W, G;
  PetscReal E0, E1, fnorm, gnorm = 0, slope, lambda = 1, lambda_capped, noise;
  PetscBool accepted = PETSC_FALSE, have_gradient = PETSC_FALSE, gradient_tried = PETSC_FALSE, capped;

  PetscFunctionBeginUser;
  PetscCall(SNESLineSearchGetSNES(ls, &snes));
  PetscCall(SNESLineSearchGetVecs(ls, &X, &F, &Y, &W, &G));
  PetscCall(VecNorm(F, NORM_2, &fnorm));
  PetscCall(VecDot(F, Y, &slope));
  slope = -slope; /* dE/dλ along X − λY */
  /* Not a descent direction (CG stopped early): the preconditioned gradient instead. */
  if (!(slope < 0)) PetscCall(GradientDirection(snes, F, fnorm, Y, &slope));
  PetscCall(CapStep(ramp, F, Y, W, &slope, &lambda, &capped));
  lambda_capped = lambda;
  PetscCall(FormObjective(snes, X, &E0, ramp));
  /* Energy differences below ~1e-10 |E| are round-off (sums of many small
     terms, each with its own cancellation); where the decrease the step
     should bring, -λ slope/2, is below that, the energy cannot judge it. */
  noise = 1e-10 * PetscMax(PetscAbsReal(E0), PETSC_SMALL);
  /* Eleven halvings of the Newton direction, then twenty of the gradient's:
     a step below 1e-6 of it is no progress, and failing then lets the
     caller restart or cut the step rather than creep on. */
  for (PetscInt k = 0; k < (gradient_tried ? 20 : 12) + 1 && !accepted; k++, lambda *= 0.5) {
    if (k == 12 && !gradient_tried) {
      /* The Newton direction needs a step below 1e-3 of itself: near a
         saddle or a wall its model is poor there. Take the preconditioned
         gradient, a descent direction, from a full step instead. */
      PetscCall(GradientDirection(snes, F, fnorm, Y, &slope));
      PetscCall(CapStep(ramp, F, Y, W, &slope, &lambda, &capped));
      gradient_tried = PETSC_TRUE;
      k              = 0;
      PetscCall(PetscInfo(snes, "line search: Newton direction rejected down to step 2^-11, trying the preconditioned gradient\n"));
    }
    PetscCall(VecWAXPY(W, -lambda, Y, X));
    PetscCall(FormObjective(snes, W, &E1, ramp));
    have_gradient = PETSC_FALSE;
    if (PetscIsInfOrNanReal(E1)) continue;
    if (-0.5 * lambda * slope > noise)
      accepted = (PetscBool)(E1 - E0 <= 1e-4 * lambda * slope);
    else {
      PetscCall(FormGradient(snes, W, G, ramp));
      PetscCall(VecNorm(G, NORM_2, &gnorm));
      have_gradient = PETSC_TRUE;
      accepted      = (PetscBool)(gnorm < fnorm && E1 - E0 <= noise);
    }
    if (accepted) break;
  }
  /* A capped Newton step taken whole says the model held that far: the next
     may go twice as far (a released piece recoiling, a hinge swinging, takes
     hundreds of steps at the nominal cap). A cut step restores the cap. */
  if (!accepted || gradient_tried || lambda < lambda_capped) ramp->cap = ramp->max_displacement;
  else if (capped) ramp->cap = PetscMin(2 * ramp->cap, PetscMax(ramp->net->box[0], PetscMax(ramp->net->box[1], ramp->net->box[2])));
  if (!accepted) {
    PetscCall(SNESLineSearchSetReason(ls, SNES_LINESEARCH_FAILED_REDUCT));
    PetscFunctionReturn(0);
  }
  if (!have_gradient) {
    PetscCall(FormGradient(snes, W, G, ramp));
    PetscCall(VecNorm(G, NORM_2, &gnorm));
  }
  PetscCall(VecCopy(W, X));
  PetscCall(VecCopy(G, F));
  {
    PetscReal xnorm, ynorm;
    PetscCall(VecNorm(X, NORM_2, &xnorm));
    PetscCall(VecNorm(Y, NORM_2, &ynorm));
    PetscCall(SNESLineSearchSetNorms(ls, xnorm, gnorm, lambda * ynorm));
  }
  PetscCall(SNESLineSearchSetLambda(ls, lambda));
  PetscCall(PetscInfo(snes, "line search: step %g, |g| %g -> %g, energy change %g\n", (double)lambda, (double)fnorm, (double)gnorm, (double)(E1 - E0)));
  PetscCall(SNESLineSearchSetReason(ls, SNES_LINESEARCH_SUCCEEDED));
  PetscFunctionReturn(0);
}

/* Converged when |g| <= rtol g0 (g0: the gradient the increment started
   from, at least a nominal increment's) or |g| <= atol; the energy and the
   step size are not criteria. Newton that creeps (|g| not halved in ten
   iterations: steps cut to a few per cent each time, as on a hinge whose
   energy is flatter than quadratic) once |g| is within -ramp_stall_rtol of
   g0 is stopped there as a stall, which Solve accepts, rather than left to
   creep for hundreds of iterations. */
static PetscErrorCode Converged(SNES snes, PetscInt it, PetscReal xnorm, PetscReal snorm, PetscReal fnorm, SNESConvergedReason *reason, void *ctx)
{
  FNRamp   ramp = (FNRamp)ctx;
  PetscInt max_it;

  PetscFunctionBeginUser;
  PetscCall(SNESGetTolerances(snes, NULL, NULL, NULL, &max_it, NULL));
  *reason = SNES_CONVERGED_ITERATING;
  if (PetscIsInfOrNanReal(fnorm))
    *reason = SNES_DIVERGED_FNORM_NAN;
  else if (fnorm <= ramp->rtol * ramp->g0 || fnorm <= ramp->atol)
    *reason = SNES_CONVERGED_FNORM_ABS;
  else if (it >= max_it)
    *reason = SNES_DIVERGED_MAX_IT;
  else if (it > 0 && it % 10 == 0) {
    if (fnorm > 0.5 * ramp->checkpoint_gnorm && fnorm <= ramp->stall_rtol * ramp->g0) {
      PetscCall(PetscInfo(snes, "Newton creeps (|g| %g, %g ten iterations ago): stopped as a stall\n", (double)fnorm, (double)ramp->checkpoint_gnorm));
      *reason = SNES_DIVERGED_MAX_IT;
    }
    ramp->checkpoint_gnorm = fnorm;
  } else if (it == 0)
    ramp->checkpoint_gnorm = fnorm;
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadOptions(FNRamp ramp)
{
  PetscBool path_given;

  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Strain ramp (strains as fractions)", NULL);
  ramp->strain_max = 0.1;
  PetscCall(PetscOptionsReal("-strain_max", "End of the ramp (negative: compression)", NULL, ramp->strain_max, &ramp->strain_max, NULL));
  ramp->n_path = PETSC_STATIC_ARRAY_LENGTH(ramp->path);
  PetscCall(PetscOptionsRealArray("-strain_path", "Strains to ramp through in turn from 0, e.g. 0.05,0 to load and unload (default: -strain_max)", NULL, ramp->path, &ramp->n_path, &path_given));
  if (!path_given) {
    ramp->path[0] = ramp->strain_max;
    ramp->n_path  = 1;
  }
  ramp->strain_step = 0.005;
  PetscCall(PetscOptionsReal("-strain_step", "Initial (and nominal) strain increment", NULL, ramp->strain_step, &ramp->strain_step, NULL));
  ramp->strain_step_max = ramp->strain_step;
  PetscCall(PetscOptionsReal("-strain_step_max", "Largest increment the step control may grow to", NULL, ramp->strain_step_max, &ramp->strain_step_max, NULL));
  ramp->strain_step_min = 1e-4 * ramp->strain_step;
  PetscCall(PetscOptionsReal("-strain_step_min", "Smallest increment before the ramp gives up", NULL, ramp->strain_step_min, &ramp->strain_step_min, NULL));
  ramp->rtol = 1e-8;
  PetscCall(PetscOptionsReal("-ramp_rtol", "Converged when |g| <= ramp_rtol * |g0|, g0 the gradient an increment starts from (at least that of a nominal increment)", NULL, ramp->rtol, &ramp->rtol, NULL));
  ramp->stall_rtol = 1e-5;
  PetscCall(PetscOptionsReal("-ramp_stall_rtol", "A solve whose line search stalls, that runs out of iterations or creeps (|g| not halved in ten), with |g| <= ramp_stall_rtol * |g0| is accepted as an equilibrium (counted and reported; 0: never)",
                             NULL, ramp->stall_rtol, &ramp->stall_rtol, NULL));
  ramp->atol = 1e-11;
  PetscCall(PetscOptionsReal("-ramp_atol", "Converged when |g| <= ramp_atol (uN), whatever g0", NULL, ramp->atol, &ramp->atol, NULL));
  ramp->easy_its = 4;
  PetscCall(PetscOptionsInt("-ramp_easy_its", "An increment solved in at most this many Newton iterations lets the next one grow", NULL, ramp->easy_its, &ramp->easy_its, NULL));
  ramp->max_displacement = 0.05;
  PetscCall(PetscOptionsReal("-ramp_max_displacement", "Cap on a node's move in a Newton step (um), at the start of each solve: doubled while capped steps are taken whole", NULL, ramp->max_displacement, &ramp->max_displacement, NULL));
  ramp->refactor_its = 0;
  PetscCall(PetscOptionsInt("-ramp_refactor_its", "Refactor the CHOLMOD preconditioner when CG needed more iterations than this (0: when a solve costs more than the average solve since the last factorisation, the factorisation included)", NULL,
                            ramp->refactor_its, &ramp->refactor_its, NULL));
  PetscOptionsEnd();
  PetscCheck(ramp->strain_max != 0 && !PetscIsInfOrNanReal(ramp->strain_max), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_max %g: expected a non-zero strain", (double)ramp->strain_max);
  PetscCheck(ramp->n_path > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_path: expected at least one strain");
  for (PetscInt i = 0; i < ramp->n_path; i++)
    PetscCheck(!PetscIsInfOrNanReal(ramp->path[i]) && PetscAbsReal(ramp->path[i]) < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_path: strain %g is not a strain between -1 and 1", (double)ramp->path[i]);
  PetscCheck(ramp->strain_step > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_step %g: expected a positive increment", (double)ramp->strain_step);
  PetscCheck(ramp->strain_step_max >= ramp->strain_step, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_step_max %g: expected at least -strain_step %g", (double)ramp->strain_step_max, (double)ramp->strain_step);
  PetscCheck(ramp->strain_step_min > 0 && ramp->strain_step_min <= ramp->strain_step, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_step_min %g: expected a positive increment no larger than -strain_step %g", (double)ramp->strain_step_min,
             (double)ramp->strain_step);
  PetscCheck(ramp->rtol > 0 && ramp->rtol < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_rtol %g: expected a number in (0, 1)", (double)ramp->rtol);
  PetscCheck(ramp->stall_rtol >= 0 && ramp->stall_rtol < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_stall_rtol %g: expected a number in [0, 1)", (double)ramp->stall_rtol);
  PetscCheck(ramp->max_displacement > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_max_displacement %g: expected a positive distance", (double)ramp->max_displacement);
  PetscCheck(ramp->atol >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_atol %g: expected a number >= 0", (double)ramp->atol);
  PetscFunctionReturn(0);
}

static PetscErrorCode CreateSolver(FNRamp ramp)
{
  SNESLineSearch ls;
  KSP            ksp;
  PC             pc;
  Mat            H, H_convex;
  Vec            r;
  PCType         type;

  PetscFunctionBeginUser;
  PetscCall(FNEnergyHessian(ramp->energy, ramp->x, &H));
  PetscCall(FNEnergyConvexHessian(ramp->energy, ramp->x, &H_convex));
  PetscCall(MatCreateVecs(H, &ramp->u, &r));
  PetscCall(VecDuplicate(ramp->u, &ramp->u_saved));
  PetscCall(VecDuplicate(ramp->u, &ramp->u_previous));
  PetscCall(VecDuplicate(ramp->u, &ramp->u_trial));
  PetscCall(SNESCreate(PETSC_COMM_SELF, &ramp->snes));
  PetscCall(SNESSetType(ramp->snes, SNESNEWTONLS));
  PetscCall(SNESSetObjective(ramp->snes, FormObjective, ramp));
  PetscCall(SNESSetFunction(ramp->snes, r, FormGradient, ramp));
  PetscCall(SNESSetJacobian(ramp->snes, H, H_convex, FormHessian, ramp));
  PetscCall(VecDestroy(&r));
  PetscCall(SNESSetConvergenceTest(ramp->snes, Converged, ramp, NULL));
  PetscCall(SNESSetTolerances(ramp->snes, 0, 0, 0, 50, 100000));
  PetscCall(SNESSetMaxLinearSolveFailures(ramp->snes, PETSC_MAX_INT));
  PetscCall(SNESGetLineSearch(ramp->snes, &ls));
  PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHSHELL));
  PetscCall(SNESLineSearchShellSetUserFunc(ls, LineSearch, ramp));
  PetscCall(SNESGetKSP(ramp->snes, &ksp));
  PetscCall(KSPSetType(ksp, KSPCG));
  /* Inexact Newton with a fixed forcing term: CG to 1e-1 of the gradient.
     Measured on the paper's networks (README, The strain ramp), this costs a
     few more Newton iterations than 1e-6 but less than half the CG
     iterations, the bulk of the time; Eisenstat-Walker's looser early
     tolerances (-snes_ksp_ew) cost far more Newton iterations. */
  PetscCall(KSPSetTolerances(ksp, 1e-1, PETSC_DEFAULT, PETSC_DEFAULT, 500));
  PetscCall(KSPSetPostSolve(ksp, PostSolve, ramp));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(FNCholmodCreate(pc, &ramp->chol));
  PetscCall(SNESSetFromOptions(ramp->snes));
  /* -pc_type replaced the CHOLMOD shell (and freed it). */
  PetscCall(PCGetType(pc, &type));
  if (strcmp(type, PCSHELL))
    ramp->chol = NULL;
  else
    PetscCall(FNCholmodSetRefactorIterations(ramp->chol, ramp->refactor_its));
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampCreate(FNEnergy energy, FNRamp *ramp_out)
{
  FNRamp     ramp;
  FNNetwork  net = energy->net;
  PetscBool *prescribed;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&ramp));
  ramp->energy = energy;
  ramp->net    = net;
  PetscCall(ReadOptions(ramp));
  PetscCall(FNNetworkGaugeLength(net, &ramp->L0));
  ramp->section = net->box[0] * net->box[2];
  PetscCall(PetscMalloc3(3 * net->n_nodes, &ramp->x, 3 * net->n_nodes, &ramp->x_reference, 3 * net->n_nodes, &ramp->gradient));
  PetscCall(PetscArraycpy(ramp->x, net->x, 3 * net->n_nodes));
  PetscCall(PetscArraycpy(ramp->x_reference, net->x, 3 * net->n_nodes));
  ramp->y_fixed_top = PETSC_MIN_REAL;
  PetscCall(PetscMalloc1(net->n_nodes, &prescribed));
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    prescribed[n] = (PetscBool)(net->grip[n] != FN_GRIP_FREE);
    if (net->grip[n] == FN_GRIP_FIXED) ramp->y_fixed_top = PetscMax(ramp->y_fixed_top, net->x[3 * n + 1]);
  }
  PetscCall(FNEnergySetPrescribed(energy, prescribed));
  PetscCall(PetscFree(prescribed));
  PetscCall(CreateSolver(ramp));
  PetscCall(FNFractureCreate(net, &ramp->fracture));
  *ramp_out = ramp;
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampSetStops(FNRamp ramp, PetscInt n, const PetscReal strains[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(ramp->stops));
  PetscCall(PetscMalloc1(PetscMax(n, 1), &ramp->stops));
  PetscCall(PetscArraycpy(ramp->stops, strains, n));
  PetscCall(PetscSortReal(n, ramp->stops));
  ramp->n_stops = n;
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampDestroy(FNRamp *ramp)
{
  PetscFunctionBeginUser;
  if (!*ramp) PetscFunctionReturn(0);
  PetscCall(SNESDestroy(&(*ramp)->snes));
  PetscCall(VecDestroy(&(*ramp)->u));
  PetscCall(VecDestroy(&(*ramp)->u_saved));
  PetscCall(VecDestroy(&(*ramp)->u_previous));
  PetscCall(VecDestroy(&(*ramp)->u_trial));
  PetscCall(PetscFree3((*ramp)->x, (*ramp)->x_reference, (*ramp)->gradient));
  PetscCall(PetscFree((*ramp)->stops));
  PetscCall(FNFractureDestroy(&(*ramp)->fracture));
  PetscCall(PetscFree(*ramp));
  PetscFunctionReturn(0);
}

/* The equilibrium at the current strain as a curve row. */
static PetscErrorCode MakeRow(FNRamp ramp, PetscInt newton_its, PetscInt linear_its, PetscReal gradient_norm, PetscLogDouble t_start, FNRampRow *row)
{
  FNEnergy  energy = ramp->energy;
  PetscReal force = 0, fibril = 0, elastic = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(row, sizeof(*row)));
  PetscCall(FNEnergyEvaluate(energy, ramp->x, row->term_energy, &row->energy, ramp->gradient));
  /* The force the moving grip exerts on the network along y. */
  for (PetscInt n = 0; n < ramp->net->n_nodes; n++)
    if (ramp->net->grip[n] == FN_GRIP_MOVING) force += ramp->gradient[3 * n + 1];
  for (PetscInt t = 0; t < energy->n_terms; t++) {
    const char *name = energy->term[t]->name;
    if (!strcmp(name, "repulsion")) continue;
    elastic += row->term_energy[t];
    if (!strcmp(name, "stretch") || !strcmp(name, "bend")) fibril += row->term_energy[t];
  }
  row->strain            = ramp->strain;
  row->stress            = force / ramp->section;
  row->fibril_fraction   = elastic > 0 ? fibril / elastic : 0;
  row->newton_its        = newton_its;
  row->linear_its        = linear_its;
  row->gradient_norm     = gradient_norm;
  row->relative_gradient = ramp->g0 > 0 ? gradient_norm / ramp->g0 : 0;
  row->seconds           = MPI_Wtime() - t_start;
  if (ramp->chol) PetscCall(FNCholmodGetStats(ramp->chol, &row->factorizations, NULL, NULL));
  if (ramp->fracture) PetscCall(FNFractureGetCounts(ramp->fracture, &row->broken_links, &row->broken_segments));
  PetscFunctionReturn(0);
}

/* First guess at a new strain: the last increment's displacement, scaled
   (secant), or an affine stretch between the grips at the first increment. */
static PetscErrorCode Predict(FNRamp ramp, PetscBool have_previous, PetscReal step, PetscReal previous_step)
{
  PetscFunctionBeginUser;
  if (have_previous) {
    PetscCall(VecAXPBYPCZ(ramp->u, step / previous_step, -step / previous_step, 1, ramp->u_saved, ramp->u_previous));
  } else {
    PetscScalar *a;
    PetscCall(VecGetArray(ramp->u, &a));
    for (PetscInt n = 0; n < ramp->net->n_nodes; n++) {
      const PetscInt d = ramp->energy->dof[n];
      PetscReal      s;
      if (d < 0) continue;
      s = (ramp->x_reference[3 * n + 1] - ramp->y_fixed_top) / ramp->L0;
      a[3 * d + 1] += step * ramp->L0 * PetscMin(PetscMax(s, 0), 1);
    }
    PetscCall(VecRestoreArray(ramp->u, &a));
  }
  PetscFunctionReturn(0);
}

/* The next strain to solve for: one step from strain toward goal, not past
   it nor past a stop on the way. */
static PetscReal NextTarget(FNRamp ramp, PetscReal strain, PetscReal goal, PetscReal step)
{
  const PetscReal direction = goal > strain ? 1 : -1;
  PetscReal       target    = PetscAbsReal(goal - strain) <= step ? goal : strain + direction * step;

  for (PetscInt i = 0; i < ramp->n_stops; i++) {
    const PetscReal s = ramp->stops[i];
    if (direction * (s - strain) > 1e-12 && direction * (target - s) > 1e-12) target = s;
  }
  return target;
}

/* Newton from ramp->u at the prescribed strain; g0 is the gradient there,
   before the predictor moved u. A solve that stalls (no step lowers E or
   |g| any more: a contact sitting at the repulsion's cut-off, where the
   curvature jumps, can do this) or runs out of iterations, but has brought
   |g| within -ramp_stall_rtol of g0, is accepted as an equilibrium; such
   equilibria are counted and reported, and their rows show their |g|/g0. */
static PetscErrorCode Solve(FNRamp ramp, SNESConvergedReason *reason, PetscInt *its, PetscInt *linear_its, PetscReal *gnorm)
{
  PetscFunctionBeginUser;
  ramp->cap = ramp->max_displacement;
  PetscCall(SNESSolve(ramp->snes, NULL, ramp->u));
  PetscCall(SNESGetConvergedReason(ramp->snes, reason));
  PetscCall(SNESGetIterationNumber(ramp->snes, its));
  PetscCall(SNESGetLinearSolveIterations(ramp->snes, linear_its));
  PetscCall(SNESGetFunctionNorm(ramp->snes, gnorm));
  if ((*reason == SNES_DIVERGED_LINE_SEARCH || *reason == SNES_DIVERGED_MAX_IT) && *gnorm <= ramp->stall_rtol * ramp->g0) {
    PetscCall(PetscInfo(ramp->snes, "Newton stalled (%s) at |g|/g0 %g <= -ramp_stall_rtol %g: accepted as an equilibrium\n", SNESConvergedReasons[*reason], (double)(*gnorm / ramp->g0), (double)ramp->stall_rtol));
    *reason = SNES_CONVERGED_FNORM_RELATIVE;
    ramp->summary.stalls_accepted++;
    ramp->summary.worst_stall = PetscMax(ramp->summary.worst_stall, *gnorm / ramp->g0);
  }
  PetscFunctionReturn(0);
}

/* The grips from strain `from` to the strain target; g0 is the gradient
   there at the state the increment starts from (the last equilibrium, not
   the prediction), or a re-solve's (target == from) after breaking.
   g0 grows with the grip move. Scaled to a nominal increment it sets the
   force level that every solve converges to: a short increment that locates
   a break, or a re-solve after one, is not held to a tighter absolute
   tolerance than a nominal increment. */
static PetscErrorCode StartIncrement(FNRamp ramp, PetscReal from, PetscReal target, Vec start)
{
  Vec g;

  PetscFunctionBeginUser;
  PetscCall(SetPrescribed(ramp, target));
  PetscCall(SNESGetFunction(ramp->snes, &g, NULL, NULL));
  PetscCall(FormGradient(ramp->snes, start, g, ramp));
  PetscCall(VecNorm(g, NORM_2, &ramp->g0));
  if (target != from) ramp->nominal_g0 = ramp->g0 * ramp->strain_step / PetscAbsReal(target - from);
  ramp->g0 = PetscMax(ramp->g0, ramp->nominal_g0);
  PetscFunctionReturn(0);
}

/* Peak stress, work and failure, after every equilibrium of a run with
   breaking: failed once the stress has fallen below the failure fraction of
   its peak after something broke, or when no cluster joins the grips. */
static PetscErrorCode UpdateSummary(FNRamp ramp, const FNRampRow *row, PetscBool first, const char **failure)
{
  FNRampSummary *sum = &ramp->summary;
  PetscReal      failure_fraction, spanning;

  PetscFunctionBeginUser;
  *failure = NULL;
  if (!first) sum->work += 0.5 * (ramp->last_row.stress + row->stress) * (row->strain - ramp->last_row.strain);
  ramp->last_row = *row;
  if (first || row->stress > sum->peak_stress) {
    sum->peak_stress = row->stress;
    sum->peak_strain = row->strain;
  }
  if (!ramp->fracture) PetscFunctionReturn(0);
  PetscCall(FNFractureGetCounts(ramp->fracture, &sum->broken_links, &sum->broken_segments));
  if (sum->broken_links + sum->broken_segments == 0) PetscFunctionReturn(0);
  PetscCall(FNFractureGetControl(ramp->fracture, NULL, &failure_fraction));
  if (sum->peak_stress > 0 && row->stress < failure_fraction * sum->peak_stress) *failure = "the stress fell below the failure fraction of its peak";
  PetscCall(FNNetworkSpanningFraction(ramp->net, &spanning));
  if (spanning == 0) *failure = "no load path is left between the grips";
  if (*failure) sum->failed = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* Breaks what is over threshold at the current equilibrium and re-solves at
   the same strain until nothing is: one avalanche, each state a curve row.
   *ratio is the critical ratio of the equilibrium it starts from, and of the
   one it ends at. *failure is set when the sample failed; *stopped when a
   re-solve did not converge (message in why). */
static PetscErrorCode Avalanche(FNRamp ramp, FNRampRow *row, FNRampMonitor monitor, void *ctx, PetscLogDouble t_start, PetscReal *ratio, const char **failure, PetscBool *stopped, char why[], size_t why_size)
{
  const PetscReal stress_before = row->stress;
  PetscInt        total = 0, batch = PETSC_MAX_INT;

  PetscFunctionBeginUser;
  *stopped = PETSC_FALSE;
  *failure = NULL;
  while (*ratio >= 1 && !*failure) {
    SNESConvergedReason reason;
    PetscInt            n, its, linear_its, max_it;
    PetscReal           gnorm;

    PetscCall(FNFractureBreak(ramp->fracture, ramp->x, ramp->strain, row->stress, batch, &n));
    PetscCall(StartIncrement(ramp, ramp->strain, ramp->strain, ramp->u));
    PetscCall(VecCopy(ramp->u, ramp->u_saved));
    /* Released pieces may travel far (under a step cap that only doubles
       per step, see LineSearch), and the strain cannot be cut here: allow
       many more iterations than an increment gets. */
    PetscCall(SNESGetTolerances(ramp->snes, NULL, NULL, NULL, &max_it, NULL));
    PetscCall(SNESSetTolerances(ramp->snes, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT, 10 * max_it, PETSC_DEFAULT));
    PetscCall(Solve(ramp, &reason, &its, &linear_its, &gnorm));
    /* A large avalanche can leave Newton stuck (a failed line search near a
       saddle as the crack opens): restart once from where it stopped, with a
       fresh factor. g0 stays the avalanche's. */
    if (reason <= 0) {
      PetscInt more_its, more_linear;
      if (ramp->chol) PetscCall(FNCholmodRequestRefactor(ramp->chol));
      PetscCall(PetscInfo(ramp->snes, "Re-solve after breaking %" PetscInt_FMT " stopped (%s, |g|/g0 %g): restarting from its last iterate\n", n, SNESConvergedReasons[reason], (double)(gnorm / ramp->g0)));
      PetscCall(Solve(ramp, &reason, &more_its, &more_linear, &gnorm));
      its += more_its;
      linear_its += more_linear;
    }
    PetscCall(SNESSetTolerances(ramp->snes, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT, max_it, PETSC_DEFAULT));
    if (reason <= 0 && n > 1) {
      /* Still stuck: mend the batch and break it in halves, most
         overstretched first, re-solving after each. */
      PetscCall(FNFractureUndo(ramp->fracture, n));
      PetscCall(ReturnToSaved(ramp, ramp->strain));
      batch = (n + 1) / 2;
      PetscCall(PetscInfo(ramp->snes, "No equilibrium after breaking %" PetscInt_FMT " elements at once: breaking at most %" PetscInt_FMT " at a time\n", n, batch));
      continue;
    }
    total += n;
    if (reason <= 0) {
      PetscCall(ReturnToSaved(ramp, ramp->strain));
      PetscCall(PetscSNPrintf(why, why_size, "no equilibrium found at strain %g after breaking %" PetscInt_FMT " elements (%s, |g|/g0 = %.3g)", (double)ramp->strain, total, SNESConvergedReasons[reason], (double)(gnorm / ramp->g0)));
      *stopped = PETSC_TRUE;
      break;
    }
    PetscCall(Scatter(ramp, ramp->u));
    PetscCall(MakeRow(ramp, its, linear_its, gnorm, t_start, row));
    PetscCall(UpdateSummary(ramp, row, PETSC_FALSE, failure));
    PetscCall(monitor(ramp, row, ramp->x, ctx));
    PetscCall(FNFractureCriticalRatio(ramp->fracture, ramp->x, ratio, NULL, NULL));
  }
  if (total) {
    PetscCall(FNFractureRecordAvalanche(ramp->fracture, ramp->strain, stress_before, row->stress, total));
    ramp->summary.avalanches++;
  }
  PetscFunctionReturn(0);
}

/* The critical ratio the predictor gives at the fraction s of the increment
   from strain (ramp->u_saved) to target (ramp->u, predicted): the predictor
   is linear in the increment, so that state is u_saved + s (u - u_saved). */
static PetscErrorCode PredictedRatio(FNRamp ramp, PetscReal strain, PetscReal target, PetscReal s, PetscReal *ratio)
{
  PetscFunctionBeginUser;
  PetscCall(SetPrescribed(ramp, strain + s * (target - strain)));
  PetscCall(VecAXPBYPCZ(ramp->u_trial, 1 - s, s, 0, ramp->u_saved, ramp->u));
  PetscCall(Scatter(ramp, ramp->u_trial));
  PetscCall(FNFractureCriticalRatio(ramp->fracture, ramp->x, ratio, NULL, NULL));
  PetscFunctionReturn(0);
}

/* Where the predictor says the increment to *target first breaks something
   (critical ratio over 1 + rtol), *target is shortened to where the
   predicted ratio is 1 + rtol/2, found by bisection on the predicted states
   (each an O(elements) evaluation, no solve): most first breaks are then
   located by one solve, not by an overshooting solve that is thrown away.
   *shortened tells whether it was; ramp->u is left at the state predicted
   at *target. */
static PetscErrorCode AimPredictorAtThreshold(FNRamp ramp, PetscReal strain, PetscReal *target, PetscReal rtol, PetscBool *shortened)
{
  const PetscReal aim = 1 + 0.5 * rtol, smallest = ramp->strain_step_min / PetscAbsReal(*target - strain);
  PetscReal       r, low = 0, high = 1;

  PetscFunctionBeginUser;
  *shortened = PETSC_FALSE;
  PetscCall(PredictedRatio(ramp, strain, *target, 1, &r));
  if (r > 1 + rtol && smallest < 1) {
    for (PetscInt k = 0; k < 40 && high - low > 1e-4 * high; k++) {
      const PetscReal s = 0.5 * (low + high);
      PetscCall(PredictedRatio(ramp, strain, *target, s, &r));
      if (r > aim)
        high = s;
      else
        low = s;
    }
    high = PetscMax(high, smallest);
    PetscCall(VecAXPBY(ramp->u, 1 - high, high, ramp->u_saved));
    *target    = strain + high * (*target - strain);
    *shortened = PETSC_TRUE;
  }
  PetscFunctionReturn(0);
}

/* The increment that should bring the critical ratio from r (at the current
   strain) to just above 1, from its slope: a located first break. */
static PetscReal AimAtThreshold(PetscReal r, PetscReal slope, PetscReal rtol, PetscReal smallest, PetscReal largest)
{
  const PetscReal aim = slope > 0 ? (1 + 0.5 * rtol - r) / slope : largest;
  return PetscMin(PetscMax(aim, smallest), largest);
}

PetscErrorCode FNRampRun(FNRamp ramp, FNRampMonitor monitor, void *ctx, PetscBool *completed, const char **message)
{
  static char          why[256];
  const PetscLogDouble t_start = MPI_Wtime();
  PetscReal            strain = 0, step = ramp->strain_step, previous_step = 0, path_length = 0, travelled = 0;
  PetscReal            locate_rtol = 0, ratio = 0, nominal_step = 0;
  PetscBool            have_previous = PETSC_FALSE, locating = PETSC_FALSE;
  const char          *failure = NULL;
  FNRampRow            row;

  PetscFunctionBeginUser;
  *completed = PETSC_TRUE;
  *message   = "reached the end of the strain path";
  if (ramp->fracture) PetscCall(FNFractureGetControl(ramp->fracture, &locate_rtol, NULL));
  for (PetscInt w = 0; w < ramp->n_path; w++) path_length += PetscAbsReal(ramp->path[w] - (w ? ramp->path[w - 1] : 0));
  PetscCall(PetscMemzero(&ramp->summary, sizeof(ramp->summary)));
  PetscCall(SetPrescribed(ramp, 0));
  PetscCall(Gather(ramp, ramp->x, ramp->u));
  ramp->g0 = ramp->nominal_g0 = 0;
  PetscCall(MakeRow(ramp, 0, 0, 0, t_start, &row));
  PetscCall(UpdateSummary(ramp, &row, PETSC_TRUE, &failure));
  PetscCall(monitor(ramp, &row, ramp->x, ctx));
  for (PetscInt w = 0; w < ramp->n_path && *completed && !failure; w++) {
    const PetscReal goal = ramp->path[w];
    while (PetscAbsReal(goal - strain) > 1e-12 * PetscMax(1, PetscAbsReal(goal)) && !failure) {
      PetscReal           target = NextTarget(ramp, strain, goal, step), gnorm, new_ratio = 0;
      SNESConvergedReason reason;
      PetscInt            its, linear_its;
      /* The secant predictor extrapolates along the path only while it keeps its direction. */
      const PetscBool secant = (PetscBool)(have_previous && previous_step * (target - strain) > 0);

      PetscCall(VecCopy(ramp->u, ramp->u_saved));
      PetscCall(Predict(ramp, secant, target - strain, previous_step));
      if (ramp->fracture && locate_rtol > 0) {
        PetscBool shortened;
        PetscCall(AimPredictorAtThreshold(ramp, strain, &target, locate_rtol, &shortened));
        if (shortened) {
          PetscCall(PetscInfo(ramp->snes, "The predictor breaks something before strain %g: aiming at its first break, strain %g\n", (double)NextTarget(ramp, strain, goal, step), (double)target));
          if (!locating) nominal_step = step;
          locating = PETSC_TRUE;
        }
      }
      PetscCall(StartIncrement(ramp, strain, target, ramp->u_saved));
      PetscCall(Solve(ramp, &reason, &its, &linear_its, &gnorm));
      if (reason > 0) PetscCall(Scatter(ramp, ramp->u));
      if (reason > 0 && ramp->fracture) {
        PetscCall(FNFractureCriticalRatio(ramp->fracture, ramp->x, &new_ratio, NULL, NULL));
        if (locate_rtol > 0 && new_ratio > 1 + locate_rtol && PetscAbsReal(target - strain) > ramp->strain_step_min) {
          /* Overshot the first break: back to the last equilibrium, aiming at the threshold. */
          const PetscReal slope = (new_ratio - ratio) / PetscAbsReal(target - strain);
          if (!locating) nominal_step = step;
          locating = PETSC_TRUE;
          step     = AimAtThreshold(ratio, slope, locate_rtol, ramp->strain_step_min, 0.9 * PetscAbsReal(target - strain));
          PetscCall(ReturnToSaved(ramp, strain));
          PetscCall(PetscInfo(ramp->snes, "Strain %g overshoots a break (strain/threshold %g): retrying with increment %g\n", (double)target, (double)new_ratio, (double)step));
          continue;
        }
      }
      if (reason > 0) {
        const PetscReal slope = (new_ratio - ratio) / PetscAbsReal(target - strain);
        PetscBool       stopped;

        PetscCall(VecCopy(ramp->u_saved, ramp->u_previous));
        travelled += PetscAbsReal(target - strain);
        previous_step = target - strain;
        have_previous = PETSC_TRUE;
        strain        = target;
        PetscCall(MakeRow(ramp, its, linear_its, gnorm, t_start, &row));
        row.progress = travelled / path_length;
        PetscCall(UpdateSummary(ramp, &row, PETSC_FALSE, &failure));
        PetscCall(monitor(ramp, &row, ramp->x, ctx));
        if (!locating && its <= ramp->easy_its) step = PetscMin(1.5 * step, ramp->strain_step_max);
        if (!ramp->fracture) continue;
        if (new_ratio >= 1) {
          /* The secant predictor keeps the last increment's displacement
             per unit strain: u_previous moves with the avalanche's
             relaxation, so the crack's opening is not extrapolated. */
          PetscCall(VecAXPY(ramp->u_previous, -1, ramp->u));
          PetscCall(Avalanche(ramp, &row, monitor, ctx, t_start, &new_ratio, &failure, &stopped, why, sizeof(why)));
          if (stopped) {
            *completed = PETSC_FALSE;
            *message   = why;
            break;
          }
          PetscCall(VecAXPY(ramp->u_previous, 1, ramp->u));
          if (locating) step = nominal_step;
          locating = PETSC_FALSE;
        } else if (locating)
          step = AimAtThreshold(new_ratio, slope, locate_rtol, ramp->strain_step_min, nominal_step);
        ratio = new_ratio;
      } else {
        /* Back to the last equilibrium, with a fresh factor and half the step. */
        PetscCall(ReturnToSaved(ramp, strain));
        if (ramp->chol) PetscCall(FNCholmodRequestRefactor(ramp->chol));
        PetscCall(PetscInfo(ramp->snes, "Increment to strain %g failed (%s after %" PetscInt_FMT " iterations, |g|/g0 %g): halving the step\n", (double)target, SNESConvergedReasons[reason], its, (double)(gnorm / ramp->g0)));
        step = 0.5 * PetscAbsReal(target - strain);
        if (step < ramp->strain_step_min) {
          PetscCall(
              PetscSNPrintf(why, sizeof(why), "no equilibrium found beyond strain %g: the solver failed (%s, |g|/g0 = %.3g) with increments down to %g", (double)strain, SNESConvergedReasons[reason], (double)(gnorm / ramp->g0), (double)(2 * step)));
          *completed = PETSC_FALSE;
          *message   = why;
          break;
        }
      }
    }
  }
  if (failure) {
    PetscCall(PetscSNPrintf(why, sizeof(why), "the sample failed at strain %g: %s", (double)strain, failure));
    *message = why;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampGetSummary(FNRamp ramp, FNRampSummary *summary)
{
  PetscFunctionBeginUser;
  *summary = ramp->summary;
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampGetFracture(FNRamp ramp, FNFracture *fracture)
{
  PetscFunctionBeginUser;
  *fracture = ramp->fracture;
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampGetPositions(FNRamp ramp, const PetscReal **x)
{
  PetscFunctionBeginUser;
  *x = ramp->x;
  PetscFunctionReturn(0);
}
