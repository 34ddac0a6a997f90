/* The SNES line search "fibrilnet", for minimising the network's energy:
   - Armijo on the energy while the decrease a step should bring is above the
     energy's round-off (1e-10 |E|); below that a step is taken when it lowers
     |g| (an energy-based test stalls there).
   - No node moves more than a cap in one step: only the nodes over it are
     scaled back, so one mechanism does not throttle the whole network; the
     cap doubles while capped steps are taken whole (a released piece may
     have far to go) and returns to -snes_linesearch_max_displacement after a
     cut step and at each solve.
   - Nonlinear elimination: where the whole step fails (or barely lowers |g|),
     the residual after it sits in a few nodes that left the quadratic model;
     those nodes, with layers of neighbours, are relaxed alone (FNRelax)
     from the step, or from where they were when that is lower, and the
     result is taken when it passes the same test. Only then is the step cut.
   - When Armijo rejects the Newton direction down to 2⁻¹¹ of it, the
     preconditioned gradient is tried from a full step.
   - Before a solve's first step, a residual held by a few nodes is relaxed
     the same way (FNLineSearchRelaxStart): the tangent predictor drives
     nodes of contacts it does not see into each other (up to 230 pJ of
     repulsion at 750 fibrils, against 1e-4 pJ at the equilibria), and
     Newton pushes them apart only by a factor e in |g| per iteration
     against a power-law wall.
   - Levenberg-Marquardt on the Newton model (FNLineSearchShiftHessian,
     -snes_linesearch_shift; its default is the equilibrium's to set,
     FNLineSearchSetDefaultShift, and 0 here):
     after a cut step the Hessian is shifted by mu times its mean diagonal,
     mu grown while steps are cut and faded by the gain ratio (Nielsen's
     rule) back to zero, so the soft modes of a floppy network (curvatures
     of 1e-6 N/m against 1-1e4) take damped steps where the model fails
     them, every stiffer mode its Newton step; where no step is cut the
     iteration is Newton's. */
#include "fibrilnet.h"
#include <petsc/private/linesearchimpl.h>

typedef struct {
  FNEnergy   energy; /* for the contact-aware step limit; NULL: none */
  PetscReal *x;      /* full positions the energy reads (shared) */
  PetscBool  limit_contacts;
  PetscInt   limited; /* nodes whose step a contact limited, since creation */
  FNRelax    relax;   /* NULL: no elimination */
  FNCholmod  chol;    /* the preconditioner's factor, applied without a set-up; NULL: PCApply */
  PetscReal  max_displacement, cap, largest_cap;
  PetscBool  eliminate, relax_start;
  /* Levenberg-Marquardt: mu (relative to the mean diagonal; 0: Newton), its
     growth factor, the start value (0: never) and the shift in the Jacobian. */
  PetscReal mu, mu_growth, mu_start, shift;
  PetscReal relax_fraction, relax_rtol, gradient_floor;
  PetscInt  relax_layers, relax_max_nodes, relax_max_it;
  PetscInt *region;
  Vec       u_trial, g_trial;
  PetscInt  tried, accepted, iterations;
  /* Contacts a step would engage, resolved in its direction (Engage). */
  PetscBool     engage;
  FNEngagements engagements;
  KSP           engage_ksp;
  PC            newton_pc; /* without the factor: the Newton solve's, for engage_ksp */
  Mat           engage_op;
  Mat           H; /* the Hessian the engaged contacts are added to */
  Vec           engage_rhs, engage_y;
} LineSearch_FN;

/* No node moves more than ls->cap: the nodes over it are scaled back, or,
   should that clipped step not be a descent direction, the whole step
   (*lambda). *capped says whether the cap acted. W is workspace. */
static PetscErrorCode CapStep(LineSearch_FN *fn, Vec F, Vec Y, Vec W, PetscReal *slope, PetscReal *lambda, PetscBool *capped)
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
  if (largest <= fn->cap) PetscFunctionReturn(0);
  *capped = PETSC_TRUE;
  PetscCall(VecCopy(Y, W));
  PetscCall(VecGetArray(W, &w));
  PetscCall(VecGetArrayRead(F, &f));
  for (PetscInt i = 0; i < n; i += 3) {
    const PetscReal length = PetscSqrtReal(w[i] * w[i] + w[i + 1] * w[i + 1] + w[i + 2] * w[i + 2]);
    if (length > fn->cap)
      for (PetscInt k = 0; k < 3; k++) w[i + k] *= fn->cap / length;
    for (PetscInt k = 0; k < 3; k++) clipped_slope -= f[i + k] * w[i + k];
  }
  PetscCall(VecRestoreArrayRead(F, &f));
  PetscCall(VecRestoreArray(W, &w));
  if (clipped_slope < 0) {
    PetscCall(VecCopy(W, Y));
    *slope = clipped_slope;
  } else
    *lambda = fn->cap / largest;
  PetscFunctionReturn(0);
}

/* y = (H + sum_i k_i c_i c_i^T) v: the Hessian with the engaged contacts'
   springs, c_i the change of contact i's distance per unit step (n at its
   second node, -n at its first, free nodes only). */
static PetscErrorCode EngagedMult(Mat A, Vec v, Vec y)
{
  LineSearch_FN     *fn;
  const PetscScalar *a;
  PetscScalar       *b;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &fn));
  PetscCall(MatMult(fn->H, v, y));
  PetscCall(VecGetArrayRead(v, &a));
  PetscCall(VecGetArray(y, &b));
  for (PetscInt i = 0; i < fn->engagements.n; i++) {
    const PetscInt   p = fn->energy->dof[fn->engagements.node[2 * i]], q = fn->energy->dof[fn->engagements.node[2 * i + 1]];
    const PetscReal *n = &fn->engagements.normal[3 * i];
    PetscReal        s = 0;
    for (PetscInt k = 0; k < 3; k++) s += n[k] * ((q >= 0 ? a[3 * q + k] : 0) - (p >= 0 ? a[3 * p + k] : 0));
    s *= fn->engagements.stiffness[i];
    for (PetscInt k = 0; k < 3; k++) {
      if (q >= 0) b[3 * q + k] += s * n[k];
      if (p >= 0) b[3 * p + k] -= s * n[k];
    }
  }
  PetscCall(VecRestoreArray(y, &b));
  PetscCall(VecRestoreArrayRead(v, &a));
  PetscFunctionReturn(0);
}

/* The Newton solve's preconditioner as it stands: the CHOLMOD factor, or
   the PETSc preconditioner its KSP keeps (not rebuilt here: its matrix is
   the one the Newton direction was solved with). */
static PetscErrorCode EngagedPC(PC pc, Vec b, Vec x)
{
  LineSearch_FN *fn;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &fn));
  if (fn->chol)
    PetscCall(FNCholmodApply(fn->chol, b, x));
  else
    PetscCall(PCApply(fn->newton_pc, b, x));
  PetscFunctionReturn(0);
}

/* The contacts the move -y from X engages (out of range at X), into list. */
static PetscErrorCode Engaged(LineSearch_FN *fn, Vec X, Vec y, FNEngagements *list)
{
  const PetscScalar *x, *a;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(X, &x));
  FNEnergyScatterFree(fn->energy, x, fn->x);
  PetscCall(VecRestoreArrayRead(X, &x));
  PetscCall(VecGetArrayRead(y, &a));
  PetscCall(FNEnergyEngaging(fn->energy, fn->x, -1, a, list));
  PetscCall(VecRestoreArrayRead(y, &a));
  PetscFunctionReturn(0);
}

/* Contacts the step would engage: out of the repulsion's range at X, the
   Newton model has no curvature for them, so its step can drive two nodes
   deep into each other, and stopping them there costs a contact's energy
   (about eps at sigma) that no step's decrease pays for: the step is cut
   to nothing and Newton creeps. Their springs (the potential's curvature
   just inside the range, from where they would engage) are added to the
   model and the direction solved again, so the step stops them where the
   model balances them, its neighbours following; a contact the new
   direction would leave apart is pulled to touching instead (the spring
   is a quadratic), which the next iteration's exact model sorts out. With
   the contacts the new direction engages besides, up to three times; the
   new direction is kept when it descends. */
static PetscErrorCode Engage(SNES snes, LineSearch_FN *fn, Vec X, Vec F, Vec Y, PetscReal *slope)
{
  KSP                ksp;
  KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
  PetscReal          rtol, fnorm, new_slope = 0;
  PetscInt           its = 0, rounds = 0;
  PetscBool          has, kept, settled = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (fn->chol) {
    PetscCall(FNCholmodHasFactor(fn->chol, &has));
    if (!has) PetscFunctionReturn(0);
  }
  /* Where the Hessian is indefinite the model has no minimum to balance the
     contacts in (CG would run to its limit): the step stands as it is. */
  PetscCall(SNESGetKSP(snes, &ksp));
  if (!fn->chol) PetscCall(KSPGetPC(ksp, &fn->newton_pc));
  PetscCall(KSPGetConvergedReason(ksp, &reason));
  if (reason == KSP_DIVERGED_INDEFINITE_MAT) PetscFunctionReturn(0);
  reason = KSP_CONVERGED_ITERATING;
  PetscCall(Engaged(fn, X, Y, &fn->engagements));
  if (!fn->engagements.n) PetscFunctionReturn(0);
  if (!fn->engage_ksp) {
    PC       pc;
    PetscInt size;
    PetscCall(VecGetLocalSize(X, &size));
    PetscCall(MatCreateShell(PETSC_COMM_SELF, size, size, size, size, fn, &fn->engage_op));
    PetscCall(MatShellSetOperation(fn->engage_op, MATOP_MULT, (void (*)(void))EngagedMult));
    PetscCall(KSPCreate(PETSC_COMM_SELF, &fn->engage_ksp));
    PetscCall(KSPSetType(fn->engage_ksp, KSPCG));
    PetscCall(KSPSetOperators(fn->engage_ksp, fn->engage_op, fn->engage_op));
    PetscCall(KSPGetPC(fn->engage_ksp, &pc));
    PetscCall(PCSetType(pc, PCSHELL));
    PetscCall(PCShellSetContext(pc, fn));
    PetscCall(PCShellSetApply(pc, EngagedPC));
    PetscCall(KSPSetInitialGuessNonzero(fn->engage_ksp, PETSC_TRUE));
    PetscCall(VecDuplicate(X, &fn->engage_rhs));
    PetscCall(VecDuplicate(X, &fn->engage_y));
  }
  PetscCall(SNESGetJacobian(snes, &fn->H, NULL, NULL, NULL));
  PetscCall(KSPGetTolerances(ksp, &rtol, NULL, NULL, NULL));
  /* To the Newton step's tolerance on the gradient: the contacts' terms
     make the right-hand side far larger than |g|, and a tolerance relative
     to it leaves the direction wrong by more than |g|. */
  PetscCall(VecNorm(F, NORM_2, &fnorm));
  PetscCall(KSPSetTolerances(fn->engage_ksp, PETSC_SMALL, rtol * fnorm, PETSC_MAX_REAL, 500));
  PetscCall(VecCopy(Y, fn->engage_y));
  for (rounds = 1; rounds <= 3 && !settled; rounds++) {
    PetscScalar *b;
    PetscInt     round_its;
    /* (H + K) y = F - sum_i k_i a_i c_i: the move -y minimises the model
       with the engaged contacts' energies 1/2 k (a - c.s)^2. */
    PetscCall(VecCopy(F, fn->engage_rhs));
    PetscCall(VecGetArray(fn->engage_rhs, &b));
    for (PetscInt i = 0; i < fn->engagements.n; i++) {
      const PetscInt   p = fn->energy->dof[fn->engagements.node[2 * i]], q = fn->energy->dof[fn->engagements.node[2 * i + 1]];
      const PetscReal *nrm = &fn->engagements.normal[3 * i], ka = fn->engagements.stiffness[i] * fn->engagements.gap[i];
      for (PetscInt k = 0; k < 3; k++) {
        if (q >= 0) b[3 * q + k] -= ka * nrm[k];
        if (p >= 0) b[3 * p + k] += ka * nrm[k];
      }
    }
    PetscCall(VecRestoreArray(fn->engage_rhs, &b));
    PetscCall(KSPSolve(fn->engage_ksp, fn->engage_rhs, fn->engage_y));
    PetscCall(KSPGetConvergedReason(fn->engage_ksp, &reason));
    PetscCall(KSPGetIterationNumber(fn->engage_ksp, &round_its));
    its += round_its;
    if (reason < 0 && reason != KSP_DIVERGED_INDEFINITE_MAT && reason != KSP_DIVERGED_ITS) break;
    /* The contacts this direction engages besides: once more with them. */
    {
      FNEngagements now = {0};
      PetscCall(Engaged(fn, X, fn->engage_y, &now));
      settled = PETSC_TRUE;
      for (PetscInt j = 0; j < now.n; j++) {
        PetscBool known = PETSC_FALSE;
        for (PetscInt i = 0; i < fn->engagements.n && !known; i++) known = (PetscBool)(fn->engagements.node[2 * i] == now.node[2 * j] && fn->engagements.node[2 * i + 1] == now.node[2 * j + 1]);
        if (known) continue;
        PetscCall(FNEngagementsAdd(&fn->engagements, now.node[2 * j], now.node[2 * j + 1], &now.normal[3 * j], now.gap[j], now.stiffness[j]));
        settled = PETSC_FALSE;
      }
      PetscCall(FNEngagementsDestroy(&now));
    }
  }
  PetscCall(VecDot(F, fn->engage_y, &new_slope));
  /* CG stopped by its limit or by negative curvature still gives a direction. */
  kept = (PetscBool)((reason > 0 || reason == KSP_DIVERGED_INDEFINITE_MAT || reason == KSP_DIVERGED_ITS) && -new_slope < 0);
  if (kept) {
    PetscCall(VecCopy(fn->engage_y, Y));
    *slope = -new_slope;
  }
  PetscCall(PetscInfo(snes, "contacts: %" PetscInt_FMT " engaged by the step, its direction solved again with their springs (%" PetscInt_FMT " rounds, %" PetscInt_FMT " CG iterations, %s)%s\n", fn->engagements.n, rounds - 1, its,
                      KSPConvergedReasons[reason], kept ? "" : ": not a descent direction, kept the first"));
  PetscFunctionReturn(0);
}

/* Contacts the step would crush: the quadratic model has no curvature for
   a pair out of the repulsion's range, so a Newton step can drive two nodes
   deep into each other (energies of 1e7 pJ were seen at 1500 fibrils). The
   nodes of such pairs have their steps scaled to stop at the pair's floor
   (FNEnergyLimitStep); the contact is then in the next Hessian. Kept only
   when the limited step is still a descent direction. W is workspace. */
static PetscErrorCode LimitContacts(SNES snes, LineSearch_FN *fn, Vec X, Vec F, Vec Y, Vec W, PetscReal lambda, PetscReal *slope)
{
  const PetscScalar *x;
  PetscScalar       *y;
  PetscInt           limited;
  PetscReal          limited_slope;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(X, &x));
  FNEnergyScatterFree(fn->energy, x, fn->x);
  PetscCall(VecRestoreArrayRead(X, &x));
  PetscCall(VecCopy(Y, W));
  PetscCall(VecGetArray(W, &y));
  PetscCall(FNEnergyLimitStep(fn->energy, fn->x, -lambda, y, &limited));
  PetscCall(VecRestoreArray(W, &y));
  if (!limited) PetscFunctionReturn(0);
  PetscCall(VecDot(F, W, &limited_slope));
  limited_slope = -limited_slope;
  if (limited_slope < 0) {
    PetscCall(VecCopy(W, Y));
    *slope = limited_slope;
    fn->limited += limited;
    PetscCall(PetscInfo(snes, "contacts: the steps of %" PetscInt_FMT " nodes limited\n", limited));
  }
  PetscFunctionReturn(0);
}

/* Y = P⁻¹F, the preconditioned gradient (descent: P is positive definite),
   or F itself should round-off spoil that; *slope = -F·Y. The CHOLMOD
   factor is applied as it is: a set-up here could factor a matrix whose
   values a relaxation's new pattern has cleared. */
static PetscErrorCode GradientDirection(LineSearch_FN *fn, SNES snes, Vec F, PetscReal fnorm, Vec Y, PetscReal *slope)
{
  PetscBool factored = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (fn->chol) PetscCall(FNCholmodHasFactor(fn->chol, &factored));
  if (factored)
    PetscCall(FNCholmodApply(fn->chol, F, Y));
  else if (fn->chol)
    PetscCall(VecCopy(F, Y));
  else {
    KSP ksp;
    PC  pc;
    PetscCall(SNESGetKSP(snes, &ksp));
    PetscCall(KSPGetPC(ksp, &pc));
    PetscCall(PCApply(pc, F, Y));
  }
  PetscCall(VecDot(F, Y, slope));
  *slope = -*slope;
  if (!(*slope < 0)) {
    PetscCall(VecCopy(F, Y));
    *slope = -fnorm * fnorm;
  }
  PetscFunctionReturn(0);
}

/* The step's acceptance test: Armijo on the energy while the decrease
   expected at this step, -λ slope/2, is above round-off; below it a lower |g|
   and an energy not above E0 beyond round-off. */
static PetscBool Acceptable(PetscReal E0, PetscReal E1, PetscReal lambda, PetscReal slope, PetscReal noise, PetscReal fnorm, PetscReal gnorm)
{
  if (PetscIsInfOrNanReal(E1)) return PETSC_FALSE;
  if (-0.5 * lambda * slope > noise) return (PetscBool)(E1 - E0 <= 1e-4 * lambda * slope);
  return (PetscBool)(gnorm < fnorm && E1 - E0 <= noise);
}

/* The relaxation's workspace, and the largest core it relaxes alone. */
static PetscErrorCode RegionWork(LineSearch_FN *fn, Vec X, PetscInt *max_nodes)
{
  PetscInt size;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(X, &size));
  if (!fn->region) {
    PetscCall(PetscMalloc1(size / 3, &fn->region));
    PetscCall(VecDuplicate(X, &fn->u_trial));
    PetscCall(VecDuplicate(X, &fn->g_trial));
  }
  /* At most 4000 (5 % of the 1500-fibril network's): each relaxation
     iteration factors the region, and at 12 000 fibrils regions of up to
     30 000 nodes held an increment past 30 minutes at 16 GB, against 615 s
     and 7.7 GB with 3750 (bench/RESULTS.md). */
  *max_nodes = fn->relax_max_nodes > 0 ? fn->relax_max_nodes : PetscMin(PetscMax(50, size / 3 / 20), 4000);
  PetscFunctionReturn(0);
}

/* The full step W (energy E1, gradient G) failed or barely lowered |g|:
   relax the nodes where G sits, starting them from the step or from X,
   whichever is lower, and take the result (into W, G, *E1, *gnorm) when it
   passes the step's test. */
static PetscErrorCode Eliminate(SNESLineSearch ls, LineSearch_FN *fn, Vec X, Vec W, Vec G, PetscReal E0, PetscReal *E1, PetscReal slope, PetscReal noise, PetscReal fnorm, PetscReal *gnorm, PetscBool *accepted)
{
  SNES               snes;
  PetscInt           n, max_nodes;
  const PetscScalar *g, *x;
  PetscScalar       *u;
  PetscReal          E_held, E_start, E_try, gnorm_try;
  FNRelaxResult      result;

  PetscFunctionBeginUser;
  PetscCall(SNESLineSearchGetSNES(ls, &snes));
  PetscCall(RegionWork(fn, X, &max_nodes));
  PetscCall(VecGetArrayRead(G, &g));
  PetscCall(FNRelaxSelectRegion(fn->relax, g, fn->relax_fraction, max_nodes, fn->relax_layers, &n, fn->region));
  PetscCall(VecRestoreArrayRead(G, &g));
  if (!n) PetscFunctionReturn(0);
  fn->tried++;
  /* The region where it was, the rest at the step: lower when the step
     drove the region into a wall (a contact) or across a hinge. */
  PetscCall(VecCopy(W, fn->u_trial));
  PetscCall(VecGetArrayRead(X, &x));
  PetscCall(VecGetArray(fn->u_trial, &u));
  for (PetscInt a = 0; a < n; a++)
    for (PetscInt k = 0; k < 3; k++) u[3 * fn->region[a] + k] = x[3 * fn->region[a] + k];
  PetscCall(VecRestoreArray(fn->u_trial, &u));
  PetscCall(VecRestoreArrayRead(X, &x));
  PetscCall(SNESComputeObjective(snes, fn->u_trial, &E_held));
  E_start = E_held;
  if (!(E_held < *E1)) {
    PetscCall(VecCopy(W, fn->u_trial));
    E_start = *E1;
  }
  PetscCall(VecGetArray(fn->u_trial, &u));
  PetscCall(FNRelaxSolve(fn->relax, n, fn->region, u, PetscMax(fn->relax_rtol * fnorm, fn->gradient_floor), fn->relax_max_it, fn->cap, &result));
  PetscCall(VecRestoreArray(fn->u_trial, &u));
  fn->iterations += result.iterations;
  E_try = E_start + result.energy_change;
  PetscCall(SNESComputeFunction(snes, fn->u_trial, fn->g_trial));
  PetscCall(VecNorm(fn->g_trial, NORM_2, &gnorm_try));
  PetscCall(PetscInfo(ls, "relaxed %" PetscInt_FMT " nodes (%" PetscInt_FMT " iterations, region |g| %g -> %g): |g| %g -> %g (the step alone %g), energy change %g (the step alone %g)\n", n, result.iterations, (double)result.initial_gradient_norm,
                      (double)result.gradient_norm, (double)fnorm, (double)gnorm_try, (double)*gnorm, (double)(E_try - E0), (double)(*E1 - E0)));
  /* Taken when it passes the test, and beats the step alone if that passed too. */
  if (Acceptable(E0, E_try, 1, slope, noise, fnorm, gnorm_try) && (!*accepted || (-0.5 * slope > noise ? E_try < *E1 : gnorm_try < *gnorm))) {
    PetscCall(VecCopy(fn->u_trial, W));
    PetscCall(VecCopy(fn->g_trial, G));
    *E1       = E_try;
    *gnorm    = gnorm_try;
    *accepted = PETSC_TRUE;
    fn->accepted++;
  }
  PetscFunctionReturn(0);
}

/* y^T H y for the unshifted Hessian H (the Jacobian less the shift in it). W is workspace. */
static PetscErrorCode ModelCurvature(SNES snes, LineSearch_FN *fn, Vec Y, Vec W, PetscReal *yHy)
{
  Mat       J;
  PetscReal yy;

  PetscFunctionBeginUser;
  PetscCall(SNESGetJacobian(snes, &J, NULL, NULL, NULL));
  PetscCall(MatMult(J, Y, W));
  PetscCall(VecDot(Y, W, yHy));
  PetscCall(VecDot(Y, Y, &yy));
  *yHy -= fn->shift * yy;
  PetscFunctionReturn(0);
}

/* mu from the step just taken: a cut step or an energy that rose at the
   first trial grows it (from -snes_linesearch_shift, by a factor that
   doubles while it goes on); otherwise the gain ratio rho, the first
   trial's decrease over the model's, shrinks it by Nielsen's rule, to zero
   once 1e-3 of its start. */
static void UpdateShift(LineSearch_FN *fn, PetscBool cut, PetscReal decrease, PetscReal predicted, PetscReal noise)
{
  const PetscReal rho = decrease / predicted;

  if (cut || (predicted > noise && !(rho > 0))) {
    fn->mu = fn->mu > 0 ? PetscMin(fn->mu * fn->mu_growth, 1) : fn->mu_start;
    fn->mu_growth *= 2;
    return;
  }
  fn->mu *= predicted > noise ? FNMarquardtShrink(rho) : 1.0 / 3.0;
  fn->mu_growth = 2;
  if (fn->mu < 1e-3 * fn->mu_start) fn->mu = 0;
}

static PetscErrorCode Apply(SNESLineSearch ls)
{
  LineSearch_FN *fn = (LineSearch_FN *)ls->data;
  SNES           snes;
  Vec            X, F, Y, W, G;
  PetscReal      E0, E1 = 0, fnorm, gnorm = 0, slope, lambda = 1, lambda_capped, noise, yHy = 0, E_first = 0;
  PetscBool      accepted = PETSC_FALSE, have_gradient = PETSC_FALSE, gradient_tried = PETSC_FALSE, capped, cut;

  PetscFunctionBeginUser;
  PetscCall(SNESLineSearchGetSNES(ls, &snes));
  PetscCall(SNESLineSearchGetVecs(ls, &X, &F, &Y, &W, &G));
  PetscCall(VecNorm(F, NORM_2, &fnorm));
  PetscCall(VecDot(F, Y, &slope));
  slope = -slope; /* dE/dλ along X − λY */
  /* Not a descent direction (CG stopped early): the preconditioned gradient instead. */
  if (!(slope < 0)) PetscCall(GradientDirection(fn, snes, F, fnorm, Y, &slope));
  if (fn->energy && fn->engage) PetscCall(Engage(snes, fn, X, F, Y, &slope));
  PetscCall(CapStep(fn, F, Y, W, &slope, &lambda, &capped));
  if (fn->energy && fn->limit_contacts) PetscCall(LimitContacts(snes, fn, X, F, Y, W, lambda, &slope));
  lambda_capped = lambda;
  if (fn->mu_start > 0) PetscCall(ModelCurvature(snes, fn, Y, G, &yHy));
  PetscCall(SNESComputeObjective(snes, X, &E0));
  /* Energy differences below ~1e-10 |E| are round-off (sums of many small
     terms, each with its own cancellation). */
  noise = 1e-10 * PetscMax(PetscAbsReal(E0), PETSC_SMALL);
  /* Eleven halvings of the Newton direction, then twenty of the gradient's:
     a step below 1e-6 of it is no progress, and failing then lets the
     caller restart or cut the increment rather than creep on. */
  for (PetscInt k = 0; k < (gradient_tried ? 20 : 12) + 1; k++, lambda *= 0.5) {
    if (k == 12 && !gradient_tried) {
      PetscCall(GradientDirection(fn, snes, F, fnorm, Y, &slope));
      PetscCall(CapStep(fn, F, Y, W, &slope, &lambda, &capped));
      gradient_tried = PETSC_TRUE;
      k              = 0;
      PetscCall(PetscInfo(ls, "Newton direction rejected down to step 2^-11, trying the preconditioned gradient\n"));
    }
    PetscCall(VecWAXPY(W, -lambda, Y, X));
    PetscCall(SNESComputeObjective(snes, W, &E1));
    if (k == 0 && !gradient_tried) E_first = E1;
    have_gradient = PETSC_FALSE;
    if (PetscIsInfOrNanReal(E1)) continue;
    if (-0.5 * lambda * slope <= noise || (k == 0 && !gradient_tried && fn->eliminate && fn->relax)) {
      PetscCall(SNESComputeFunction(snes, W, G));
      PetscCall(VecNorm(G, NORM_2, &gnorm));
      have_gradient = PETSC_TRUE;
    }
    accepted = Acceptable(E0, E1, lambda, slope, noise, fnorm, gnorm);
    /* The whole step failed, or lowered |g| by less than half. */
    if (k == 0 && !gradient_tried && fn->eliminate && fn->relax && (!accepted || gnorm > 0.5 * fnorm)) PetscCall(Eliminate(ls, fn, X, W, G, E0, &E1, lambda * slope, noise, fnorm, &gnorm, &accepted));
    if (accepted) break;
  }
  cut = (PetscBool)(!accepted || gradient_tried || lambda < lambda_capped);
  if (fn->mu_start > 0) UpdateShift(fn, cut, E0 - E_first, -(lambda_capped * slope + 0.5 * lambda_capped * lambda_capped * yHy), noise);
  /* A capped Newton step taken whole says the model held that far. */
  if (cut)
    fn->cap = fn->max_displacement;
  else if (capped)
    fn->cap = PetscMin(2 * fn->cap, fn->largest_cap);
  if (!accepted) {
    PetscCall(SNESLineSearchSetReason(ls, SNES_LINESEARCH_FAILED_REDUCT));
    PetscFunctionReturn(0);
  }
  if (!have_gradient) {
    PetscCall(SNESComputeFunction(snes, W, G));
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
  PetscCall(PetscInfo(ls, "step %g%s, |g| %g -> %g, energy change %g; next cap %g um, shift %g x mean diagonal\n", (double)lambda, capped ? " (capped)" : "", (double)fnorm, (double)gnorm, (double)(E1 - E0), (double)fn->cap, (double)fn->mu));
  PetscCall(SNESLineSearchSetReason(ls, SNES_LINESEARCH_SUCCEEDED));
  PetscFunctionReturn(0);
}

static PetscErrorCode SetFromOptions(SNESLineSearch ls, PetscOptionItems *PetscOptionsObject)
{
  LineSearch_FN *fn = (LineSearch_FN *)ls->data;

  PetscFunctionBeginUser;
  PetscOptionsHeadBegin(PetscOptionsObject, "SNES line search fibrilnet (energy minimisation with local relaxation)");
  PetscCall(PetscOptionsReal("-snes_linesearch_max_displacement", "Cap on a node's move in one Newton step (um), at the start of each solve; doubled while capped steps are taken whole", NULL, fn->max_displacement, &fn->max_displacement, NULL));
  PetscCall(PetscOptionsBool("-snes_linesearch_limit_contacts", "Stop the nodes of a pair the step would bring within the repulsion's floor there (the model does not see contacts out of range)", NULL, fn->limit_contacts, &fn->limit_contacts, NULL));
  PetscCall(PetscOptionsBool("-snes_linesearch_engage", "Add the springs of the contacts a step would engage (out of range, so not in the Newton model) to the model, and solve for the direction again", NULL, fn->engage, &fn->engage, NULL));
  PetscCall(PetscOptionsBool("-snes_linesearch_relax", "Where the whole step fails, relax the few nodes where the residual sits before cutting it (nonlinear elimination)", NULL, fn->eliminate, &fn->eliminate, NULL));
  PetscCall(PetscOptionsReal("-snes_linesearch_shift",
                             "Levenberg-Marquardt: after a cut step, the Newton model's Hessian shifted by this times its mean diagonal, grown while steps are cut, faded by the gain ratio (0: never; default 1e-6, or 0 with breaking)", NULL,
                             fn->mu_start, &fn->mu_start, NULL));
  PetscCall(PetscOptionsBool("-snes_linesearch_relax_start", "Before a solve's first step, relax alone the few nodes where the residual sits (the contacts a prediction drove into each other)", NULL, fn->relax_start, &fn->relax_start, NULL));
  PetscCall(PetscOptionsReal("-snes_linesearch_relax_fraction", "The region's core: the fewest nodes holding this fraction of |g|^2 after the step", NULL, fn->relax_fraction, &fn->relax_fraction, NULL));
  PetscCall(PetscOptionsInt("-snes_linesearch_relax_layers", "Layers of neighbours added to the region's core", NULL, fn->relax_layers, &fn->relax_layers, NULL));
  PetscCall(PetscOptionsInt("-snes_linesearch_relax_max_nodes", "Largest core to relax alone (0: 5% of the free nodes, at least 50 and at most 4000)", NULL, fn->relax_max_nodes, &fn->relax_max_nodes, NULL));
  PetscCall(PetscOptionsReal("-snes_linesearch_relax_rtol", "Relax the region to this fraction of |g| before the step", NULL, fn->relax_rtol, &fn->relax_rtol, NULL));
  PetscCall(PetscOptionsInt("-snes_linesearch_relax_max_it", "Iterations of one relaxation", NULL, fn->relax_max_it, &fn->relax_max_it, NULL));
  PetscOptionsHeadEnd();
  PetscCheck(fn->max_displacement > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-snes_linesearch_max_displacement %g: expected a positive distance", (double)fn->max_displacement);
  PetscCheck(fn->mu_start >= 0 && fn->mu_start < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-snes_linesearch_shift %g: expected a number in [0, 1) (times the Hessian's mean diagonal)", (double)fn->mu_start);
  PetscCheck(fn->relax_fraction > 0 && fn->relax_fraction <= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-snes_linesearch_relax_fraction %g: expected a fraction in (0, 1]", (double)fn->relax_fraction);
  PetscCheck(fn->relax_layers >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-snes_linesearch_relax_layers %" PetscInt_FMT ": expected a number >= 0", fn->relax_layers);
  PetscCheck(fn->relax_rtol > 0 && fn->relax_rtol < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-snes_linesearch_relax_rtol %g: expected a number in (0, 1)", (double)fn->relax_rtol);
  PetscCheck(fn->relax_max_it > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-snes_linesearch_relax_max_it %" PetscInt_FMT ": expected a positive count", fn->relax_max_it);
  fn->cap = fn->max_displacement;
  PetscFunctionReturn(0);
}

static PetscErrorCode View(SNESLineSearch ls, PetscViewer viewer)
{
  LineSearch_FN *fn = (LineSearch_FN *)ls->data;

  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "  step cap %g um; local relaxation %s: %" PetscInt_FMT " tried, %" PetscInt_FMT " accepted, %" PetscInt_FMT " iterations\n", (double)fn->max_displacement, fn->eliminate && fn->relax ? "on" : "off",
                                   fn->tried, fn->accepted, fn->iterations));
  PetscFunctionReturn(0);
}

static PetscErrorCode Destroy(SNESLineSearch ls)
{
  LineSearch_FN *fn = (LineSearch_FN *)ls->data;

  PetscFunctionBeginUser;
  PetscCall(PetscFree(fn->region));
  PetscCall(VecDestroy(&fn->u_trial));
  PetscCall(VecDestroy(&fn->g_trial));
  PetscCall(FNEngagementsDestroy(&fn->engagements));
  PetscCall(KSPDestroy(&fn->engage_ksp));
  PetscCall(MatDestroy(&fn->engage_op));
  PetscCall(VecDestroy(&fn->engage_rhs));
  PetscCall(VecDestroy(&fn->engage_y));
  PetscCall(PetscFree(ls->data));
  PetscFunctionReturn(0);
}

static PetscErrorCode Create(SNESLineSearch ls)
{
  LineSearch_FN *fn = NULL;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&fn));
  fn->max_displacement    = 0.05;
  fn->cap                 = fn->max_displacement;
  fn->largest_cap         = PETSC_MAX_REAL;
  fn->eliminate           = PETSC_TRUE;
  fn->relax_start         = PETSC_TRUE;
  fn->mu_start            = 0;
  fn->limit_contacts      = PETSC_TRUE;
  fn->engage              = PETSC_TRUE;
  fn->relax_fraction      = 0.9;
  fn->relax_layers        = 2;
  fn->relax_rtol          = 1e-3;
  fn->relax_max_it        = 100;
  ls->data                = fn;
  ls->ops->apply          = Apply;
  ls->ops->setfromoptions = SetFromOptions;
  ls->ops->view           = View;
  ls->ops->destroy        = Destroy;
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchRegister(void)
{
  static PetscBool registered = PETSC_FALSE;

  PetscFunctionBeginUser;
  if (registered) PetscFunctionReturn(0);
  PetscCall(SNESLineSearchRegister(SNESLINESEARCHFIBRILNET, Create));
  registered = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* The line search is "fibrilnet" unless the user chose another type. */
static PetscErrorCode GetContext(SNESLineSearch ls, LineSearch_FN **fn)
{
  PetscBool is;

  PetscFunctionBeginUser;
  PetscCall(PetscObjectTypeCompare((PetscObject)ls, SNESLINESEARCHFIBRILNET, &is));
  *fn = is ? (LineSearch_FN *)ls->data : NULL;
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchSetEnergy(SNESLineSearch ls, FNEnergy energy, PetscReal *x, FNRelax relax, FNCholmod chol, PetscReal box_size)
{
  LineSearch_FN *fn = NULL;

  PetscFunctionBeginUser;
  PetscCall(GetContext(ls, &fn));
  if (!fn) PetscFunctionReturn(0);
  fn->energy      = energy;
  fn->x           = x;
  fn->relax       = relax;
  fn->chol        = chol;
  fn->largest_cap = box_size;
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchSetDefaultShift(SNESLineSearch ls, PetscReal shift)
{
  LineSearch_FN *fn = NULL;

  PetscFunctionBeginUser;
  PetscCall(GetContext(ls, &fn));
  if (fn) fn->mu_start = shift;
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchStartSolve(SNESLineSearch ls, PetscReal gradient_floor)
{
  LineSearch_FN *fn = NULL;

  PetscFunctionBeginUser;
  PetscCall(GetContext(ls, &fn));
  if (!fn) PetscFunctionReturn(0);
  fn->cap            = fn->max_displacement;
  fn->gradient_floor = gradient_floor;
  fn->mu             = 0;
  fn->mu_growth      = 2;
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchEndSolve(SNESLineSearch ls)
{
  LineSearch_FN *fn = NULL;

  PetscFunctionBeginUser;
  PetscCall(GetContext(ls, &fn));
  if (fn) fn->mu = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchShiftHessian(SNESLineSearch ls, Mat H)
{
  LineSearch_FN *fn = NULL;
  Vec            d;
  PetscReal      sum;
  PetscInt       n;

  PetscFunctionBeginUser;
  PetscCall(GetContext(ls, &fn));
  if (!fn) PetscFunctionReturn(0);
  fn->shift = 0;
  if (!(fn->mu > 0)) PetscFunctionReturn(0);
  PetscCall(MatCreateVecs(H, &d, NULL));
  PetscCall(MatGetDiagonal(H, d));
  /* Not VecNorm(NORM_1): OpenBLAS's dasum rounds by the array's address
     (it peels to a 64-byte boundary), so the shift, and the run, would
     depend on where the heap put d. VecSum is a plain loop. */
  PetscCall(VecAbs(d));
  PetscCall(VecSum(d, &sum));
  PetscCall(VecGetSize(d, &n));
  PetscCall(VecDestroy(&d));
  fn->shift = fn->mu * sum / n;
  PetscCall(MatShift(H, fn->shift));
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchGetStats(SNESLineSearch ls, PetscInt *tried, PetscInt *accepted, PetscInt *iterations)
{
  LineSearch_FN *fn = NULL;

  PetscFunctionBeginUser;
  PetscCall(GetContext(ls, &fn));
  *tried = *accepted = *iterations = 0;
  if (!fn) PetscFunctionReturn(0);
  *tried      = fn->tried;
  *accepted   = fn->accepted;
  *iterations = fn->iterations;
  PetscFunctionReturn(0);
}

PetscErrorCode FNLineSearchRelaxStart(SNESLineSearch ls, Vec X, PetscReal g_limit)
{
  LineSearch_FN     *fn = NULL;
  SNES               snes;
  PetscInt           n, max_nodes;
  PetscReal          gnorm;
  const PetscScalar *g;
  PetscScalar       *u;
  FNRelaxResult      result;

  PetscFunctionBeginUser;
  PetscCall(GetContext(ls, &fn));
  if (!fn || !fn->relax || !fn->eliminate || !fn->relax_start) PetscFunctionReturn(0);
  PetscCall(SNESLineSearchGetSNES(ls, &snes));
  PetscCall(RegionWork(fn, X, &max_nodes));
  PetscCall(SNESComputeFunction(snes, X, fn->g_trial));
  PetscCall(VecNorm(fn->g_trial, NORM_2, &gnorm));
  if (gnorm <= g_limit) PetscFunctionReturn(0);
  PetscCall(VecGetArrayRead(fn->g_trial, &g));
  PetscCall(FNRelaxSelectRegion(fn->relax, g, fn->relax_fraction, max_nodes, fn->relax_layers, &n, fn->region));
  PetscCall(VecRestoreArrayRead(fn->g_trial, &g));
  if (!n) PetscFunctionReturn(0); /* the residual is spread: Newton's own */
  fn->tried++;
  PetscCall(VecCopy(X, fn->u_trial));
  PetscCall(VecGetArray(fn->u_trial, &u));
  PetscCall(FNRelaxSolve(fn->relax, n, fn->region, u, PetscMax(fn->relax_rtol * gnorm, fn->gradient_floor), fn->relax_max_it, fn->cap, &result));
  PetscCall(VecRestoreArray(fn->u_trial, &u));
  fn->iterations += result.iterations;
  /* The relaxation only lowers the energy; kept when it did. */
  if (!(result.energy_change < 0)) PetscFunctionReturn(0);
  PetscCall(VecCopy(fn->u_trial, X));
  fn->accepted++;
  PetscCall(PetscInfo(ls, "start: relaxed %" PetscInt_FMT " nodes (%" PetscInt_FMT " iterations, region |g| %g -> %g, |g| %g before), energy change %g\n", n, result.iterations, (double)result.initial_gradient_norm, (double)result.gradient_norm,
                      (double)gnorm, (double)result.energy_change));
  PetscFunctionReturn(0);
}
