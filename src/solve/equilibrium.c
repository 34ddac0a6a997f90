/* The equilibrium at prescribed grips. PETSc's SNES (newtonls) minimises the
   energy over the free nodes: the gradient is the function, the exact
   Hessian its Jacobian, the energy its objective. Linear systems are solved
   by CG preconditioned with a lagged CHOLMOD factor (solve/cholmod.c) of the
   Hessian's element-wise convex part, which stays positive definite where
   the Hessian is not, or with a PETSc preconditioner of it (-pc_type, for
   networks whose factor does not fit) lagged by the same rule (solve/lag.c),
   or, on a network that spans ranks, a parallel one (solve/distributed.c);
   the line search "fibrilnet" (solve/linesearch.c)
   relaxes the few nodes a step leaves its quadratic model with, and
   (-snes_linesearch_shift, on without breaking) damps the model
   (Levenberg-Marquardt) while its steps are cut. A state
   converged to -ramp_rtol is then checked to be a minimum: the lowest
   curvature of the Hessian (solve/stability.c); at a saddle the state is
   moved along its negative curvature and solved again. */
#include "fibrilnet.h"

struct _p_FNEquilibrium {
  FNEnergy        energy;
  PetscReal      *x;        /* full positions, shared with the owner */
  PetscReal      *gradient; /* all nodes */
  SNES            snes;
  FNCholmod       chol;      /* NULL when the user chose another -pc_type: */
  FNLag           pc_lag;    /* when that PETSc preconditioner is rebuilt */
  PetscInt        pc_builds; /* and how many times it was */
  FNDistributedPC dist;      /* on a network that spans ranks: the preconditioner (the PC owns it) */
  FNRelax         relax;
  FNStability     stability; /* NULL: -ramp_stability false */
  Vec             u, v, u_try;
  PetscReal       g0, rtol, atol, stall_rtol;
  PetscReal       solve_rtol;        /* this solve's: -ramp_rtol or looser */
  PetscReal       checkpoint_gnorm;  /* |g| at the last tenth Newton iteration, for the creep test */
  PetscReal       checkpoint_energy; /* the energy then, and at the solve's start */
  PetscReal       start_energy;
  PetscInt        budget, budgets; /* iterations a solve is given, and how many times that while it progresses */
  PetscInt        refactor_its, max_escapes;
  /* The full positions the CHOLMOD factor in use was computed at (the
     energy keeps the elements it was computed from): a checkpoint holds
     them, not the factor, which is computed from them again. */
  PetscReal *x_factor;
};

PetscErrorCode FNEquilibriumScatter(FNEquilibrium eq, Vec u)
{
  const PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(u, &a));
  FNEnergyScatterFree(eq->energy, a, eq->x);
  PetscCall(VecRestoreArrayRead(u, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumGather(FNEquilibrium eq, const PetscReal *full, Vec u)
{
  PetscScalar *a;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayWrite(u, &a));
  FNEnergyGatherFree(eq->energy, full, a);
  PetscCall(VecRestoreArrayWrite(u, &a));
  PetscFunctionReturn(0);
}

static PetscErrorCode FormObjective(SNES snes, Vec u, PetscReal *E, void *ctx)
{
  FNEquilibrium eq = (FNEquilibrium)ctx;

  PetscFunctionBeginUser;
  PetscCall(FNEquilibriumScatter(eq, u));
  PetscCall(FNEnergyEvaluate(eq->energy, eq->x, NULL, E, NULL));
  PetscFunctionReturn(0);
}

static PetscErrorCode FormGradient(SNES snes, Vec u, Vec g, void *ctx)
{
  FNEquilibrium eq = (FNEquilibrium)ctx;
  PetscReal     E;

  PetscFunctionBeginUser;
  PetscCall(FNEquilibriumScatter(eq, u));
  PetscCall(FNEnergyEvaluate(eq->energy, eq->x, NULL, &E, eq->gradient));
  PetscCall(FNEquilibriumGather(eq, eq->gradient, g));
  if (PetscIsInfOrNanReal(E)) PetscCall(SNESSetFunctionDomainError(snes));
  PetscFunctionReturn(0);
}

/* The exact Hessian at eq->x: the energy's matrix, or on a network that
   spans ranks the operator of each rank's rows (solve/distributed.c). */
static PetscErrorCode Hessian(FNEquilibrium eq, Mat *H)
{
  PetscFunctionBeginUser;
  if (eq->dist)
    PetscCall(FNDistributedPCHessian(eq->dist, eq->x, H));
  else
    PetscCall(FNEnergyHessian(eq->energy, eq->x, H));
  PetscFunctionReturn(0);
}

/* The exact Hessian (shifted while the line search's Levenberg-Marquardt
   mu is on, -snes_linesearch_shift: after a cut step), and its
   element-wise convex part as the matrix the preconditioner is built from:
   for the CHOLMOD factor assembled only when it will be factored; for a
   PETSc preconditioner every time (a new pattern
   clears the matrix, and its finest level may apply the matrix itself),
   the preconditioner rebuilt only when the lagging rule says so; over
   several ranks only when it is rebuilt, each rank its own rows. */
static PetscErrorCode FormHessian(SNES snes, Vec u, Mat J, Mat P, void *ctx)
{
  FNEquilibrium eq = (FNEquilibrium)ctx;
  Mat           H, H_convex;
  PetscBool     build;

  PetscFunctionBeginUser;
  PetscCall(FNEquilibriumScatter(eq, u));
  PetscCall(Hessian(eq, &H));
  {
    SNESLineSearch ls;
    PetscCall(SNESGetLineSearch(eq->snes, &ls));
    PetscCall(FNLineSearchShiftHessian(ls, H));
  }
  if (eq->chol)
    PetscCall(FNCholmodRefactorPending(eq->chol, P, &build));
  else
    build = (PetscBool)(eq->pc_lag.due || !eq->pc_builds);
  if (eq->dist) {
    if (build) PetscCall(FNDistributedPCAssembleRows(eq->dist, eq->x, P));
  } else if (build || !eq->chol)
    PetscCall(FNEnergyConvexHessian(eq->energy, eq->x, &H_convex));
  if (build) {
    PetscCall(PetscArraycpy(eq->x_factor, eq->x, 3 * eq->energy->net->n_nodes));
    PetscCall(FNEnergyKeep(eq->energy));
  }
  if (!eq->chol) {
    KSP ksp;
    PetscCall(SNESGetKSP(eq->snes, &ksp));
    PetscCall(KSPSetReusePreconditioner(ksp, (PetscBool)!build));
    /* SNES sets the KSP's reuse flag after this callback from its lag:
       -2 rebuilds once, -1 reuses. */
    PetscCall(SNESSetLagPreconditioner(eq->snes, build ? -2 : -1));
    if (build) {
      eq->pc_builds++;
      FNLagBuilt(&eq->pc_lag);
    }
  }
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
  FNEquilibrium      eq = (FNEquilibrium)ctx;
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
  if (eq->chol)
    PetscCall(FNCholmodSolveDone(eq->chol, its, (PetscBool)(reason < 0 && reason != KSP_DIVERGED_INDEFINITE_MAT)));
  else {
    FNLagSolveDone(&eq->pc_lag, its, (PetscBool)(reason < 0 && reason != KSP_DIVERGED_INDEFINITE_MAT));
    /* The preconditioner is kept until FormHessian() rebuilds it: one set
       up outside a Newton step (by the stability check's or a saddle's
       PCApply()) would be built from a convex part that a local
       relaxation's new pattern has cleared since. */
    PetscCall(KSPSetReusePreconditioner(ksp, PETSC_TRUE));
  }
  PetscFunctionReturn(0);
}

/* Converged when |g| <= rtol g0 or |g| <= atol; the energy and the step
   size are not criteria. Every ten iterations, Newton is progressing when
   |g| halved over them or the energy fell by more than a thousandth of its
   fall since the solve began (a snap on its way to the next minimum may
   travel far with |g| high). A solve that is not progressing ends at its
   budget of iterations (-snes_max_it, times the caller's scale), or, once
   |g| is within -ramp_stall_rtol of g0 and the energy no longer falls
   beyond round-off, at once as a stall; FNEquilibriumSolve() accepts a
   stall, or a solve that ends at its budget within -ramp_stall_rtol. One
   that progresses goes on, up to -ramp_budgets budgets. */
static PetscErrorCode Converged(SNES snes, PetscInt it, PetscReal xnorm, PetscReal snorm, PetscReal fnorm, SNESConvergedReason *reason, void *ctx)
{
  FNEquilibrium eq = (FNEquilibrium)ctx;
  PetscInt      max_it;
  PetscReal     E;
  Vec           X;

  PetscFunctionBeginUser;
  PetscCall(SNESGetTolerances(snes, NULL, NULL, NULL, &max_it, NULL));
  *reason = SNES_CONVERGED_ITERATING;
  if (PetscIsInfOrNanReal(fnorm))
    *reason = SNES_DIVERGED_FNORM_NAN;
  else if (fnorm <= eq->solve_rtol * eq->g0 || fnorm <= eq->atol)
    *reason = SNES_CONVERGED_FNORM_ABS;
  else if (it >= max_it)
    *reason = SNES_DIVERGED_MAX_IT;
  else if (it == 0 || it % 10 == 0) {
    PetscCall(SNESGetSolution(snes, &X));
    PetscCall(SNESComputeObjective(snes, X, &E));
    if (it == 0)
      eq->start_energy = E;
    else {
      const PetscBool progressing = (PetscBool)(fnorm < 0.5 * eq->checkpoint_gnorm || eq->checkpoint_energy - E > 1e-3 * (eq->start_energy - E));
      /* Still above the energy's round-off: a creep that moves, which goes
         on to its budget (it often picks up and converges), not a stall. */
      const PetscBool descending = (PetscBool)(eq->checkpoint_energy - E > 1e-10 * PetscAbsReal(E));
      if (!progressing && !descending && fnorm <= eq->stall_rtol * eq->g0) {
        PetscCall(PetscInfo(snes, "Newton creeps (|g| %g, %g ten iterations ago; energy %g lower): stopped as a stall\n", (double)fnorm, (double)eq->checkpoint_gnorm, (double)(eq->checkpoint_energy - E)));
        *reason = SNES_DIVERGED_MAX_IT;
      } else if (!progressing && it >= eq->budget) {
        *reason = SNES_DIVERGED_MAX_IT;
      } else if (progressing && it >= eq->budget && it % eq->budget == 0)
        PetscCall(PetscInfo(snes, "Newton still progressing after %" PetscInt_FMT " iterations (|g| %g, %g ten iterations ago; energy %g lower): going on\n", it, (double)fnorm, (double)eq->checkpoint_gnorm, (double)(eq->checkpoint_energy - E)));
    }
    eq->checkpoint_gnorm  = fnorm;
    eq->checkpoint_energy = E;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadOptions(FNEquilibrium eq, PetscReal default_rtol)
{
  PetscBool stability = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Equilibrium solve", NULL);
  eq->rtol = default_rtol;
  PetscCall(PetscOptionsReal("-ramp_rtol", "Converged when |g| <= ramp_rtol * |g0|, g0 the gradient an increment starts from (at least that of a nominal increment); 1e-8, or 1e-6 with breaking", NULL, eq->rtol, &eq->rtol, NULL));
  eq->stall_rtol = 1e-5;
  PetscCall(PetscOptionsReal(
      "-ramp_stall_rtol",
      "A solve whose line search stalls, that runs out of iterations or creeps (|g| not halved in ten, the energy no longer falling beyond round-off), with |g| <= ramp_stall_rtol * |g0| is accepted as an equilibrium (counted and reported; 0: never)",
      NULL, eq->stall_rtol, &eq->stall_rtol, NULL));
  eq->atol = 1e-11;
  PetscCall(PetscOptionsReal("-ramp_atol", "Converged when |g| <= ramp_atol (uN), whatever g0", NULL, eq->atol, &eq->atol, NULL));
  eq->refactor_its = 0;
  PetscCall(PetscOptionsInt("-ramp_refactor_its",
                            "Refactor the CHOLMOD preconditioner (rebuild another -pc_type) when CG needed more iterations than this (0: when a solve costs more than the average solve since the last factorisation, the factorisation included)", NULL,
                            eq->refactor_its, &eq->refactor_its, NULL));
  eq->pc_lag.cost = 40;
  PetscCall(PetscOptionsReal("-ramp_pc_cost", "What building a -pc_type other than the CHOLMOD factor costs, in CG iterations, for the lagging rule", NULL, eq->pc_lag.cost, &eq->pc_lag.cost, NULL));
  PetscCall(PetscOptionsBool("-ramp_stability", "Check that every equilibrium is a minimum (lowest curvature of the Hessian, SLEPc) and leave saddles along their negative curvature", NULL, stability, &stability, NULL));
  eq->budgets = 20;
  PetscCall(PetscOptionsInt("-ramp_budgets", "A solve still progressing (|g| halved or the energy materially lower over ten iterations) at -snes_max_it iterations goes on, up to this many times -snes_max_it", NULL, eq->budgets, &eq->budgets, NULL));
  eq->max_escapes = 5;
  PetscCall(PetscOptionsInt("-ramp_stability_escapes", "Saddles left per solve before the state is kept as it is (flagged)", NULL, eq->max_escapes, &eq->max_escapes, NULL));
  PetscOptionsEnd();
  PetscCheck(eq->rtol > 0 && eq->rtol < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_rtol %g: expected a number in (0, 1)", (double)eq->rtol);
  PetscCheck(eq->stall_rtol >= 0 && eq->stall_rtol < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_stall_rtol %g: expected a number in [0, 1)", (double)eq->stall_rtol);
  PetscCheck(eq->atol >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_atol %g: expected a number >= 0", (double)eq->atol);
  PetscCheck(eq->pc_lag.cost >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_pc_cost %g: expected a number >= 0 (CG iterations)", (double)eq->pc_lag.cost);
  eq->pc_lag.fixed_its = eq->refactor_its;
  PetscCheck(eq->budgets >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_budgets %" PetscInt_FMT ": expected at least 1", eq->budgets);
  PetscCheck(eq->max_escapes >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-ramp_stability_escapes %" PetscInt_FMT ": expected a number >= 0", eq->max_escapes);
  if (!stability) eq->max_escapes = -1; /* no check */
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumCreate(FNEnergy energy, PetscReal *x, PetscBool breaking, FNEquilibrium *eq_out)
{
  FNEquilibrium  eq;
  SNESLineSearch ls;
  KSP            ksp;
  PC             pc, built = NULL; /* the PETSc preconditioner the lagging rule rebuilds, if any */
  Mat            H, H_convex;
  Vec            r;
  PCType         type;
  PetscMPIInt    ranks;
  PetscReal      box_size;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&eq));
  eq->energy = energy;
  eq->x      = x;
  /* Without breaking the curve is the product, and 1e-8 gives it to 10
     digits; with breaking a located break lands up to -break_locate_rtol
     past its threshold (0.4 % on sigma_c), far above the errors of 1e-6
     (1e-9 to 4e-8 of the stress, README: error against run time), which
     at 400 fibrils reached the peak in 0.79 of 1e-8's time with the same
     sigma_c to 8 digits. */
  PetscCall(ReadOptions(eq, breaking ? 1e-6 : 1e-8));
  PetscCall(PetscMalloc2(3 * energy->net->n_nodes, &eq->gradient, 3 * energy->net->n_nodes, &eq->x_factor));
  PetscCall(FNEnergyHessian(energy, x, &H));
  PetscCall(FNEnergyConvexHessian(energy, x, &H_convex));
  PetscCall(MatCreateVecs(H, &eq->u, &r));
  PetscCall(VecDuplicate(eq->u, &eq->v));
  PetscCall(VecDuplicate(eq->u, &eq->u_try));
  PetscCall(FNEquilibriumGather(eq, x, eq->u));
  PetscCall(SNESCreate(PETSC_COMM_SELF, &eq->snes));
  PetscCall(SNESSetType(eq->snes, SNESNEWTONLS));
  PetscCall(SNESSetObjective(eq->snes, FormObjective, eq));
  PetscCall(SNESSetFunction(eq->snes, r, FormGradient, eq));
  PetscCall(SNESSetJacobian(eq->snes, H, H_convex, FormHessian, eq));
  PetscCall(VecDestroy(&r));
  PetscCall(SNESSetConvergenceTest(eq->snes, Converged, eq, NULL));
  PetscCall(SNESSetTolerances(eq->snes, 0, 0, 0, 50, 100000));
  PetscCall(SNESSetMaxLinearSolveFailures(eq->snes, PETSC_MAX_INT));
  PetscCall(FNLineSearchRegister());
  PetscCall(SNESGetLineSearch(eq->snes, &ls));
  PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHFIBRILNET));
  /* With breaking the shift lands snaps and avalanches in other minima and
     doubled the quick start's time to failure; without, it carries the
     paper's 750-fibril scene to 7.6 % in 15 minutes (2.9 % without). */
  PetscCall(FNLineSearchSetDefaultShift(ls, breaking ? 0 : 1e-6));
  PetscCall(SNESGetKSP(eq->snes, &ksp));
  PetscCall(KSPSetType(ksp, KSPCG));
  /* Inexact Newton with a fixed forcing term: CG to 1e-1 of the gradient
     (README, The strain ramp: fewer CG iterations in all than 1e-6, and far
     fewer Newton iterations than Eisenstat-Walker's -snes_ksp_ew). */
  PetscCall(KSPSetTolerances(ksp, 1e-1, PETSC_DEFAULT, PETSC_DEFAULT, 500));
  PetscCall(KSPSetPostSolve(ksp, PostSolve, eq));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(FNCholmodCreate(pc, &eq->chol));
  PetscCall(SNESSetFromOptions(eq->snes));
  /* -pc_type replaced the CHOLMOD shell (and freed it); on a network that
     spans ranks a parallel preconditioner replaces either. */
  PetscCall(PCGetType(pc, &type));
  PetscCallMPI(MPI_Comm_size(energy->net->comm, &ranks));
  if (ranks > 1) {
    eq->chol = NULL;
    PetscCall(FNDistributedPCCreate(energy, x, energy->net->comm, pc, &eq->dist));
    PetscCall(FNDistributedPCGetInner(eq->dist, &built));
    /* Newton's, the line search's and the check's products with the
       Hessian are the distributed matrix's. */
    PetscCall(Hessian(eq, &H));
    PetscCall(SNESSetJacobian(eq->snes, H, NULL, NULL, NULL));
  } else if (strcmp(type, PCSHELL)) {
    PetscCheck(strcmp(type, PCBDDC), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
               "-pc_type bddc: BDDC splits the network over the ranks of mpirun -n N (N > 1), this run has one; on one rank leave -pc_type out (the CHOLMOD factor) or use -options_file petsc-options/solver-iterative.opts");
    eq->chol = NULL;
    built    = pc;
  } else
    PetscCall(FNCholmodSetRefactorIterations(eq->chol, eq->refactor_its));
  if (built) {
    PetscBool is_gamg, given;
    /* GAMG reuses its first interpolation in every rebuild by default, so a
       rebuilt preconditioner would depend on the run's history and a
       resumed run, whose first build is another, would leave the
       uninterrupted one's path. */
    PetscCall(PetscObjectTypeCompare((PetscObject)built, PCGAMG, &is_gamg));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-pc_gamg_reuse_interpolation", &given));
    if (is_gamg && !given) PetscCall(PCGAMGSetReuseInterpolation(built, PETSC_FALSE));
    /* On one rank its Galerkin products as R = P^T formed, then R (A P):
       a third off a set-up at 1500 to 12 000 fibrils for 20-40 % more of
       its memory (bench/RESULTS.md). Parallel matrices have no such
       algorithm. */
    PetscCall(PetscOptionsHasName(NULL, NULL, "-matptap_via", &given));
    if (is_gamg && ranks == 1 && !given) PetscCall(PetscOptionsSetValue(NULL, "-matptap_via", "rap"));
  }
  box_size = PetscMax(energy->net->box[0], PetscMax(energy->net->box[1], energy->net->box[2]));
  PetscCall(FNRelaxCreate(energy, x, &eq->relax));
  PetscCall(SNESGetLineSearch(eq->snes, &ls));
  PetscCall(FNLineSearchSetEnergy(ls, energy, x, eq->relax, eq->chol, box_size));
  if (eq->max_escapes >= 0) PetscCall(FNStabilityCreate(eq->chol, pc, eq->dist, &eq->stability));
  *eq_out = eq;
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumDestroy(FNEquilibrium *eq)
{
  PetscFunctionBeginUser;
  if (!*eq) PetscFunctionReturn(0);
  PetscCall(SNESDestroy(&(*eq)->snes));
  PetscCall(FNRelaxDestroy(&(*eq)->relax));
  PetscCall(FNStabilityDestroy(&(*eq)->stability));
  PetscCall(VecDestroy(&(*eq)->u));
  PetscCall(VecDestroy(&(*eq)->v));
  PetscCall(VecDestroy(&(*eq)->u_try));
  PetscCall(PetscFree2((*eq)->gradient, (*eq)->x_factor));
  PetscCall(PetscFree(*eq));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumGetSolution(FNEquilibrium eq, Vec *u)
{
  PetscFunctionBeginUser;
  *u = eq->u;
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumGradientNorm(FNEquilibrium eq, Vec u, PetscReal *gnorm)
{
  Vec g;

  PetscFunctionBeginUser;
  PetscCall(SNESGetFunction(eq->snes, &g, NULL, NULL));
  PetscCall(FormGradient(eq->snes, u, g, eq));
  PetscCall(VecNorm(g, NORM_2, gnorm));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumTangentSolve(FNEquilibrium eq, Vec b, Vec t, PetscReal rtol)
{
  KSP       ksp;
  Mat       H, P;
  PetscReal newton_rtol;

  PetscFunctionBeginUser;
  PetscCall(SNESGetKSP(eq->snes, &ksp));
  /* The Hessian at the solution, and its convex part if a factor is due
     (a relaxation's new pattern may have cleared the old values). */
  PetscCall(SNESGetJacobian(eq->snes, &H, &P, NULL, NULL));
  PetscCall(FormHessian(eq->snes, eq->u, H, P, eq));
  PetscCall(KSPSetOperators(ksp, H, P));
  PetscCall(KSPGetTolerances(ksp, &newton_rtol, NULL, NULL, NULL));
  PetscCall(KSPSetTolerances(ksp, rtol, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT));
  PetscCall(KSPSolve(ksp, b, t));
  PetscCall(KSPSetTolerances(ksp, newton_rtol, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumGradient(FNEquilibrium eq, Vec u, Vec g)
{
  PetscFunctionBeginUser;
  PetscCall(FormGradient(eq->snes, u, g, eq));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumRequestRefactor(FNEquilibrium eq)
{
  PetscFunctionBeginUser;
  if (eq->chol)
    PetscCall(FNCholmodRequestRefactor(eq->chol));
  else
    eq->pc_lag.due = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumGetStats(FNEquilibrium eq, PetscInt *factorizations, PetscInt *relaxations, PetscInt *relaxations_accepted, PetscInt *relax_its)
{
  SNESLineSearch ls;
  PetscInt       tried, accepted, its;

  PetscFunctionBeginUser;
  if (factorizations) {
    *factorizations = 0;
    if (eq->chol)
      PetscCall(FNCholmodGetStats(eq->chol, factorizations, NULL, NULL));
    else
      *factorizations = eq->pc_builds;
  }
  PetscCall(SNESGetLineSearch(eq->snes, &ls));
  PetscCall(FNLineSearchGetStats(ls, &tried, &accepted, &its));
  if (relaxations) *relaxations = tried;
  if (relaxations_accepted) *relaxations_accepted = accepted;
  if (relax_its) *relax_its = its;
  PetscFunctionReturn(0);
}

/* Where a failed solve is stuck: the nodes holding most of |g|, and their fibrils. */
static PetscErrorCode DescribeResidual(FNEquilibrium eq, char text[], size_t size)
{
  const FNNetwork net = eq->energy->net;
  PetscInt        order[8], n = 0;
  PetscReal       share[8];
  size_t          used;

  PetscFunctionBeginUser;
  PetscCall(FNEquilibriumScatter(eq, eq->u));
  {
    PetscReal E;
    PetscCall(FNEnergyEvaluate(eq->energy, eq->x, NULL, &E, eq->gradient));
  }
  /* The eight largest nodal forces, largest first. */
  for (PetscInt node = 0; node < net->n_nodes; node++) {
    PetscReal f2;
    PetscInt  at;
    if (eq->energy->dof[node] < 0) continue;
    f2 = PetscSqr(eq->gradient[3 * node]) + PetscSqr(eq->gradient[3 * node + 1]) + PetscSqr(eq->gradient[3 * node + 2]);
    if (n == 8 && f2 <= share[7]) continue;
    at = n < 8 ? n++ : 7;
    while (at > 0 && share[at - 1] < f2) {
      share[at] = share[at - 1];
      order[at] = order[at - 1];
      at--;
    }
    share[at] = f2;
    order[at] = node;
  }
  PetscCall(PetscSNPrintf(text, size, "the residual sits at nodes"));
  for (PetscInt i = 0; i < n; i++) {
    PetscCall(PetscStrlen(text, &used));
    PetscCall(PetscSNPrintf(text + used, size - used, " %" PetscInt_FMT, order[i]));
  }
  PetscCall(PetscStrlen(text, &used));
  PetscCall(PetscSNPrintf(text + used, size - used, " (fibrils"));
  for (PetscInt i = 0; i < n; i++) {
    PetscBool repeat = PETSC_FALSE;
    for (PetscInt j = 0; j < i; j++) repeat = (PetscBool)(repeat || net->fibril[order[j]] == net->fibril[order[i]]);
    if (repeat) continue;
    PetscCall(PetscStrlen(text, &used));
    PetscCall(PetscSNPrintf(text + used, size - used, " %" PetscInt_FMT, net->fibril[order[i]]));
  }
  PetscCall(PetscStrlen(text, &used));
  PetscCall(PetscSNPrintf(text + used, size - used, ")"));
  PetscFunctionReturn(0);
}

/* The lowest curvature at u, and its direction in eq->v. */
static PetscErrorCode LowestCurvature(FNEquilibrium eq, PetscReal *lambda)
{
  Mat      H;
  PetscInt its;

  PetscFunctionBeginUser;
  PetscCall(FNEquilibriumScatter(eq, eq->u));
  PetscCall(Hessian(eq, &H));
  PetscCall(FNStabilityLowest(eq->stability, H, lambda, eq->v, &its));
  PetscCall(PetscInfo(eq->snes, "lowest curvature %g N/m (%" PetscInt_FMT " eigensolver iterations)\n", (double)*lambda, its));
  PetscFunctionReturn(0);
}

/* Leaves a saddle along its negative curvature direction v: the largest
   node moves 1, 2, 4 ... 64 nm either way, and u goes to the lowest energy
   met; *moved is false when none is lower than the saddle beyond round-off
   (a curvature too slight to matter). */
static PetscErrorCode LeaveSaddle(FNEquilibrium eq, PetscBool *moved)
{
  PetscReal          E0, best, largest = 0, noise;
  PetscReal          best_step = 0;
  PetscInt           n;
  const PetscScalar *v;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(eq->v, &n));
  PetscCall(VecGetArrayRead(eq->v, &v));
  for (PetscInt i = 0; i < n; i += 3) largest = PetscMax(largest, PetscSqrtReal(v[i] * v[i] + v[i + 1] * v[i + 1] + v[i + 2] * v[i + 2]));
  PetscCall(VecRestoreArrayRead(eq->v, &v));
  PetscCall(FormObjective(eq->snes, eq->u, &E0, eq));
  best  = E0;
  noise = 1e-10 * PetscMax(PetscAbsReal(E0), PETSC_SMALL);
  for (PetscInt sign = 1; sign >= -1 && largest > 0; sign -= 2)
    for (PetscReal step = 1e-3; step <= 0.0641; step *= 2) {
      PetscReal E;
      PetscCall(VecWAXPY(eq->u_try, sign * step / largest, eq->v, eq->u));
      PetscCall(FormObjective(eq->snes, eq->u_try, &E, eq));
      if (E < best - noise) {
        best      = E;
        best_step = sign * step;
      }
    }
  *moved = (PetscBool)(best_step != 0);
  if (*moved) PetscCall(VecAXPY(eq->u, best_step / largest, eq->v));
  PetscCall(PetscInfo(eq->snes, "saddle: moved %g um along the negative curvature, energy change %g\n", (double)best_step, (double)(best - E0)));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumSolve(FNEquilibrium eq, PetscReal g0, PetscReal rtol, PetscInt scale, PetscBool predicted, FNEquilibriumOutcome *out)
{
  SNESLineSearch ls;
  PetscInt       max_it;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(out, sizeof(*out)));
  eq->g0         = g0;
  eq->solve_rtol = PetscMax(rtol, eq->rtol);
  PetscCall(SNESGetLineSearch(eq->snes, &ls));
  PetscCall(SNESGetTolerances(eq->snes, NULL, NULL, NULL, &max_it, NULL));
  /* The budget in tens (the progress test's period); the hard limit. */
  eq->budget = PetscMax(10 * ((scale * max_it + 9) / 10), 10);
  PetscCall(SNESSetTolerances(eq->snes, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT, eq->budgets * eq->budget, PETSC_DEFAULT));
  for (;;) {
    PetscInt  its, linear_its;
    PetscReal lambda;
    PetscBool moved = PETSC_FALSE;

    PetscCall(FNLineSearchStartSolve(ls, 0.1 * eq->solve_rtol * g0));
    /* A prediction whose residual is above g0 (that of the last
       equilibrium under the new grips) overshot somewhere: at 750 fibrils
       a few crushed contacts, |g| up to 300 g0. Below it the start is left
       to Newton (relaxing there cost the sparse p = 0.05 sample 9 % more
       Newton iterations). */
    if (predicted && !out->escapes) PetscCall(FNLineSearchRelaxStart(ls, eq->u, g0));
    PetscCall(SNESSolve(eq->snes, NULL, eq->u));
    PetscCall(SNESGetConvergedReason(eq->snes, &out->reason));
    PetscCall(SNESGetIterationNumber(eq->snes, &its));
    PetscCall(SNESGetLinearSolveIterations(eq->snes, &linear_its));
    PetscCall(SNESGetFunctionNorm(eq->snes, &out->gradient_norm));
    out->newton_its += its;
    out->linear_its += linear_its;
    out->converged = (PetscBool)(out->reason > 0);
    /* A stall (no step lowers E or |g| any more: a contact sitting at the
       repulsion's cut-off, where the curvature jumps, can do this), or a run
       out of iterations, within -ramp_stall_rtol of g0 is an equilibrium. */
    if (!out->converged && (out->reason == SNES_DIVERGED_LINE_SEARCH || out->reason == SNES_DIVERGED_MAX_IT) && out->gradient_norm <= eq->stall_rtol * g0) {
      PetscCall(PetscInfo(eq->snes, "Newton stalled (%s) at |g|/g0 %g <= -ramp_stall_rtol %g: accepted as an equilibrium\n", SNESConvergedReasons[out->reason], (double)(out->gradient_norm / g0), (double)eq->stall_rtol));
      out->converged = out->stall = PETSC_TRUE;
    }
    if (!out->converged) {
      PetscCall(DescribeResidual(eq, out->stuck, sizeof(out->stuck)));
      break;
    }
    /* A solve looser than -ramp_rtol is a state inside an avalanche, which
       breaks further and is solved again, or is solved on to -ramp_rtol and
       checked then: at 1500 fibrils a check costs about 1.5 s against a
       re-solve's 5-10 s. */
    if (!eq->stability || eq->solve_rtol > eq->rtol) break;
    PetscCall(LowestCurvature(eq, &lambda));
    out->checked          = PETSC_TRUE;
    out->lowest_curvature = lambda;
    /* A Rayleigh quotient below -1e-8 N/m, far beyond the round-off of vᵀHv
       (~1e-12 N/m here), is a direction of negative curvature: a saddle.
       Zero modes (a detached piece, a free rotation) are not. */
    out->saddle = (PetscBool)(lambda < -1e-8);
    if (!out->saddle || out->escapes >= eq->max_escapes) break;
    PetscCall(LeaveSaddle(eq, &moved));
    if (!moved) break;
    out->escapes++;
  }
  PetscCall(FNLineSearchEndSolve(ls));
  PetscCall(SNESSetTolerances(eq->snes, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT, max_it, PETSC_DEFAULT));
  PetscCall(FNEquilibriumScatter(eq, eq->u));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumSave(FNEquilibrium eq, FILE *f)
{
  FNCholmodState state;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&state, sizeof(state)));
  if (eq->chol)
    PetscCall(FNCholmodGetState(eq->chol, &state));
  else {
    state.factorizations = eq->pc_builds;
    state.solves_since   = eq->pc_lag.solves_since;
    state.its_since      = eq->pc_lag.its_since;
    state.refactor       = eq->pc_lag.due;
    state.has_factor     = (PetscBool)(eq->pc_builds > 0);
  }
  PetscCall(FNRecordWrite(f, "solver", sizeof(state), 1, &state));
  PetscCall(FNRecordWrite(f, "factor_at", sizeof(PetscReal), state.has_factor ? 3 * eq->energy->net->n_nodes : 0, eq->x_factor));
  if (eq->stability)
    PetscCall(FNStabilitySave(eq->stability, f));
  else
    PetscCall(FNRecordWrite(f, "lowest_mode", sizeof(PetscScalar), 0, NULL));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEquilibriumLoad(FNEquilibrium eq, FILE *f, const char path[])
{
  const PetscInt n = 3 * eq->energy->net->n_nodes;
  FNCholmodState state, current;
  PetscReal     *x_factor;
  PetscInt       n_factor;
  Mat            H, P;

  PetscFunctionBeginUser;
  PetscCall(FNRecordRead(f, path, "solver", sizeof(state), 1, &state));
  PetscCheck(state.factorizations >= 0 && state.solves_since >= 0 && state.its_since >= 0 && state.shift >= 0 && !PetscIsInfOrNanReal(state.shift), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the solver's state is damaged", path);
  PetscCall(FNRecordReadAlloc(f, path, "factor_at", sizeof(PetscReal), n, &n_factor, &x_factor));
  PetscCheck(n_factor == (state.has_factor ? n : 0), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"factor_at\" has %" PetscInt_FMT " entries, expected %" PetscInt_FMT, path, n_factor, state.has_factor ? n : 0);
  PetscCall(SNESGetJacobian(eq->snes, &H, &P, NULL, NULL));
  if (eq->stability)
    PetscCall(FNStabilityLoad(eq->stability, H, f, path));
  else {
    PetscInt     n_mode;
    PetscScalar *mode;
    PetscCall(FNRecordReadAlloc(f, path, "lowest_mode", sizeof(PetscScalar), 3 * eq->energy->n_free, &n_mode, &mode));
    PetscCall(PetscFree(mode));
  }
  if (eq->chol) {
    PetscCall(FNCholmodGetState(eq->chol, &current));
    if (state.has_factor && current.factor_threads != state.factor_threads)
      PetscCall(PetscFPrintf(PETSC_COMM_WORLD, PETSC_STDERR,
                             "fibrilnet: warning: the run factored with %" PetscInt_FMT " BLAS threads, this one with %" PetscInt_FMT " (-cholmod_factor_threads): it goes on equal to the uninterrupted run only within the solver's tolerance\n",
                             state.factor_threads, current.factor_threads));
  }
  if (state.has_factor) {
    /* The preconditioner in use again (the factor or a PETSc one): its
       matrix assembled at the positions it was built at, from the elements
       it was built from (kept by the energy), built from it again, then the
       elements of now back in place. */
    for (PetscInt i = 0; i < n; i++) PetscCheck(!PetscIsInfOrNanReal(x_factor[i]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"factor_at\" holds %g at entry %" PetscInt_FMT, path, (double)x_factor[i], i);
    PetscCall(PetscArraycpy(eq->x_factor, x_factor, n));
    PetscCall(PetscArraycpy(eq->x, x_factor, n));
    PetscCall(FNEnergySwapKept(eq->energy));
    PetscCall(FNEnergyConvexHessianAsIs(eq->energy, eq->x, &P));
  }
  if (eq->chol)
    PetscCall(FNCholmodRestore(eq->chol, P, &state));
  else {
    if (state.has_factor) {
      KSP ksp;
      PC  pc;
      PetscCall(SNESGetKSP(eq->snes, &ksp));
      PetscCall(KSPSetOperators(ksp, H, P));
      PetscCall(KSPSetReusePreconditioner(ksp, PETSC_FALSE));
      PetscCall(KSPGetPC(ksp, &pc));
      PetscCall(PCSetUp(pc));
      PetscCall(KSPSetReusePreconditioner(ksp, PETSC_TRUE));
    }
    eq->pc_builds           = state.factorizations;
    eq->pc_lag.solves_since = state.solves_since;
    eq->pc_lag.its_since    = state.its_since;
    eq->pc_lag.due          = state.refactor;
  }
  if (state.has_factor) PetscCall(FNEnergySwapKept(eq->energy));
  PetscCall(PetscFree(x_factor));
  PetscFunctionReturn(0);
}
