/* The equilibrium at prescribed grips: the energy minimised over the free
   nodes by Newton's method (PETSc SNES), with a lagged CHOLMOD factor as
   CG's preconditioner, a line search that relaxes the few nodes where a
   step leaves its quadratic model (nonlinear elimination), and a check that
   the state reached is a minimum, not a saddle. */
#pragma once
#include <petsc.h>
#include "fibrilnet/energy.h"
#include "fibrilnet/util.h"

/* When to rebuild a lagged preconditioner (solve/lag.c): after a solve that
   cost more CG iterations than the average solve since the newest build, the
   build's cost counted in; or, with fixed_its > 0, after one of more than
   fixed_its iterations; or after a failed solve. */
typedef struct {
  PetscReal cost;      /* a build, in CG iterations */
  PetscInt  fixed_its; /* > 0: the fixed rule instead */
  PetscInt  solves_since, its_since;
  PetscBool due; /* rebuild at the next set-up */
} FNLag;
void FNLagSolveDone(FNLag *lag, PetscInt its, PetscBool failed);
void FNLagBuilt(FNLag *lag);

/* A PCSHELL holding a CHOLMOD Cholesky factor of the operator (+ β I). The
   factor is kept (lagged) across Newton iterations and increments and redone
   only when FNCholmodRequestRefactor() asked for it or the pattern changed;
   when the matrix is not positive definite (floating pieces, buckling) the
   factorisation is retried with a growing diagonal shift β. */
typedef struct _p_FNCholmod *FNCholmod;
PetscErrorCode               FNCholmodCreate(PC pc, FNCholmod *chol);
PetscErrorCode               FNCholmodRequestRefactor(FNCholmod chol);
/* Reports a linear solve's CG iterations (and whether it failed); decides
   whether the next set-up refactors: when this solve cost more than the
   average solve since the last factorisation, the factorisation counted in. */
PetscErrorCode FNCholmodSolveDone(FNCholmod chol, PetscInt its, PetscBool failed);
/* its > 0: refactor when a solve needs more than its iterations instead. */
PetscErrorCode FNCholmodSetRefactorIterations(FNCholmod chol, PetscInt its);
/* Whether the next set-up with matrix P will factor it (so P must be current). */
PetscErrorCode FNCholmodRefactorPending(FNCholmod chol, Mat P, PetscBool *pending);
/* Whether a factor exists (none before the first linear solve). */
PetscErrorCode FNCholmodHasFactor(FNCholmod chol, PetscBool *has);
/* x = the current factor's solve of b. */
PetscErrorCode FNCholmodApply(FNCholmod chol, Vec b, Vec x);
/* Factorisations done, time in them (s), the shift of the current factor. */
PetscErrorCode FNCholmodGetStats(FNCholmod chol, PetscInt *factorizations, PetscReal *seconds, PetscReal *shift);
/* BLAS threads during a factorisation unless -cholmod_factor_threads says
   otherwise: a constant, so that a run's numbers do not depend on the rank
   count or the machine. */
#define FN_CHOLMOD_FACTOR_THREADS 2
/* What a checkpoint keeps of the factor: the lagging rule's counters, the
   shift, and whether a factor exists (the matrix it was computed from is
   the caller's to keep). */
FN_CHECKPOINT_STRUCTS_BEGIN
typedef struct {
  PetscReal shift;
  PetscInt  factorizations, solves_since, its_since, factor_threads;
  PetscBool refactor, has_factor;
} FNCholmodState;
FN_CHECKPOINT_STRUCTS_END
PetscErrorCode FNCholmodGetState(FNCholmod chol, FNCholmodState *state);
/* Back to a saved state: with a factor, P (the matrix that factor was
   computed from, assembled again) is analysed and factored with exactly the
   saved shift, which gives the same factor bit for bit (same matrix,
   ordering and thread count). */
PetscErrorCode FNCholmodRestore(FNCholmod chol, Mat P, const FNCholmodState *state);

/* The preconditioner of the Hessian's convex part over the ranks of comm
   (solve/distributed.c), for a network every rank holds whole and solves
   alike: pc (serial, each rank's) becomes a shell that copies its matrix's
   rows of this rank's nodes (FNDistributedPCAssembleRows(), its only rows
   assembled) to a MATMPIAIJ split by METIS over the ranks and applies a PETSc
   parallel preconditioner of it (-pc_type; default block Jacobi over the
   ranks, a CHOLMOD factor of each block), the result coming back whole to
   every rank. With -pc_type bddc, BDDC of a MATIS made of each rank's
   elements, assembled at x, the positions the convex part is assembled at
   before every set-up. Set up and applied collectively. */
typedef struct _p_FNDistributedPC *FNDistributedPC;
PetscErrorCode                     FNDistributedPCCreate(FNEnergy energy, const PetscReal *x, MPI_Comm comm, PC pc, FNDistributedPC *dist);
/* The parallel preconditioner itself (for its options and statistics;
   BDDC's is made again whenever the nodes a rank's elements touch change). */
PetscErrorCode FNDistributedPCGetInner(FNDistributedPC dist, PC *inner);
/* The convex part at x of the elements that touch this rank's nodes, into
   the serial matrix S: its rows of those nodes are the whole convex part's,
   to the last bit; the others hold parts of theirs, which the
   preconditioner does not read. */
PetscErrorCode FNDistributedPCAssembleRows(FNDistributedPC dist, const PetscReal *x, Mat S);
/* The exact Hessian at x over the ranks (the elements refreshed at x
   first): each rank assembles its nodes' rows as above into the energy's
   serial Hessian and copies them into a MATMPIAIJ; *H is a serial operator,
   the same on every rank, whose products, diagonal, norm and shift are
   that matrix's (the result whole on every rank). Collective. */
PetscErrorCode FNDistributedPCHessian(FNDistributedPC dist, const PetscReal *x, Mat *H);
/* That Hessian itself, the MATMPIAIJ of the last FNDistributedPCHessian()
   (laid out again when the pattern grows: ask after each), for solvers that
   work on the ranks' shares. */
PetscErrorCode FNDistributedPCGetHessian(FNDistributedPC dist, Mat *H);
/* A serial vector (every rank's the same) to this rank's share of a
   distributed one in that matrix's layout, and a distributed vector back
   whole into a serial one on every rank, in the serial order. */
PetscErrorCode FNDistributedPCToShare(FNDistributedPC dist, Vec serial, Vec share);
PetscErrorCode FNDistributedPCFromAll(FNDistributedPC dist, Vec share, Vec serial);

/* Local relaxation (nonlinear elimination): the energy minimised over a
   region of free nodes while every other node is held. */
typedef struct _p_FNRelax *FNRelax;
typedef struct {
  PetscInt  iterations, factorizations;
  PetscReal initial_gradient_norm, gradient_norm; /* over the region */
  PetscReal energy_change;                        /* of the whole network */
} FNRelaxResult;

/* Nielsen's rule (Technical report IMM-REP-1999-05, DTU) for a
   Levenberg-Marquardt shift after a step the quadratic model predicted
   with gain ratio rho > 0 (actual decrease over the model's): the factor
   it shrinks by. The local relaxation and the line search both use it. */
static inline PetscReal FNMarquardtShrink(PetscReal rho)
{
  return PetscMax(1.0 / 3.0, 1 - PetscPowReal(2 * rho - 1, 3));
}
/* x: the full positions (3 per node) that evaluations read, shared with the
   caller, whose prescribed nodes the caller keeps current. */
PetscErrorCode FNRelaxCreate(FNEnergy energy, PetscReal *x, FNRelax *relax);
PetscErrorCode FNRelaxDestroy(FNRelax *relax);
/* The fewest free nodes that hold `fraction` of |g|² (g over free nodes),
   grown by `layers` of neighbours; *n = 0 when that core would pass
   max_nodes. region[] (n_free long) gets sorted free-node indices. */
PetscErrorCode FNRelaxSelectRegion(FNRelax relax, const PetscScalar *g, PetscReal fraction, PetscInt max_nodes, PetscInt layers, PetscInt *n, PetscInt region[]);
/* Relaxes the region's nodes in u (free-node unknowns, overwritten) until
   their gradient norm is at most gtol, or max_it iterations; no node moves
   more than cap per iteration. */
PetscErrorCode FNRelaxSolve(FNRelax relax, PetscInt n, const PetscInt region[], PetscScalar *u, PetscReal gtol, PetscInt max_it, PetscReal cap, FNRelaxResult *result);

/* The line search "fibrilnet" (SNESLINESEARCHFIBRILNET): Armijo on the
   energy while its change is resolvable, on |g| below round-off; a per-node
   cap on the step; where the whole step fails, the nodes that left its
   quadratic model are relaxed alone before anything is cut. */
#define SNESLINESEARCHFIBRILNET "fibrilnet"
PetscErrorCode FNLineSearchRegister(void);
/* The energy and the full positions it reads (shared; the owner keeps the
   prescribed nodes current), for the contact-aware step limit; the
   relaxation to use (NULL: none); the CHOLMOD factor for the preconditioned
   gradient (NULL: the KSP's PC); the size beyond which no cap grows. */
PetscErrorCode FNLineSearchSetEnergy(SNESLineSearch ls, FNEnergy energy, PetscReal *x, FNRelax relax, FNCholmod chol, PetscReal box_size);
/* The -snes_linesearch_shift used when the option is not given; before
   SNESSetFromOptions. */
PetscErrorCode FNLineSearchSetDefaultShift(SNESLineSearch ls, PetscReal shift);
/* At the start of a solve: the cap back to -snes_linesearch_max_displacement,
   no Levenberg-Marquardt shift, and the gradient norm below which relaxing
   is pointless; at its end no shift (a Hessian formed for another use, the
   tangent, is the exact one). */
PetscErrorCode FNLineSearchStartSolve(SNESLineSearch ls, PetscReal gradient_floor);
PetscErrorCode FNLineSearchEndSolve(SNESLineSearch ls);
/* The Newton model's Hessian H shifted by the Levenberg-Marquardt mu times
   its mean diagonal (nothing while mu is 0). */
PetscErrorCode FNLineSearchShiftHessian(SNESLineSearch ls, Mat H);
/* Before a solve's first step from X: a residual above g_limit and held
   by a few nodes (at most -snes_linesearch_relax_max_nodes hold
   -snes_linesearch_relax_fraction of |g|^2) is relaxed there alone, X
   updated when that lowered the energy. */
PetscErrorCode FNLineSearchRelaxStart(SNESLineSearch ls, Vec X, PetscReal g_limit);
/* Relaxations tried and accepted, and their iterations, since creation. */
PetscErrorCode FNLineSearchGetStats(SNESLineSearch ls, PetscInt *tried, PetscInt *accepted, PetscInt *iterations);

/* The lowest curvature of the energy: the smallest eigenvalue of a Hessian
   over free nodes, by LOBPCG preconditioned with a CHOLMOD factor or, when
   chol is NULL, by Jacobi-Davidson with the Newton solve's PETSc
   preconditioner (either may be NULL: none), each call starting from the
   previous call's eigenvector. On a network over ranks (dist, else NULL)
   the eigensolver works on the ranks' shares: the distributed Hessian, its
   parallel preconditioner. */
typedef struct _p_FNStability *FNStability;
PetscErrorCode                 FNStabilityCreate(FNCholmod chol, PC newton_pc, FNDistributedPC dist, FNStability *stability);
PetscErrorCode                 FNStabilityDestroy(FNStability *stability);
/* *lambda (N/m, per unit displacement) and its eigenvector v (may be NULL). */
PetscErrorCode FNStabilityLowest(FNStability stability, Mat H, PetscReal *lambda, Vec v, PetscInt *its);
/* The eigenvector the next call starts from, as a checkpoint record, and
   back (H: a Hessian of the same size). */
PetscErrorCode FNStabilitySave(FNStability stability, FILE *f);
PetscErrorCode FNStabilityLoad(FNStability stability, Mat H, FILE *f, const char path[]);

/* The outcome of one equilibrium solve. */
typedef struct {
  PetscBool           converged;
  SNESConvergedReason reason; /* SNES's, for messages */
  PetscBool           stall;  /* converged: a stall accepted within -ramp_stall_rtol */
  PetscInt            newton_its, linear_its;
  PetscReal           gradient_norm;    /* |g| at the end (µN) */
  PetscBool           checked;          /* the lowest curvature was computed */
  PetscReal           lowest_curvature; /* N/m; 0 when not checked */
  PetscBool           saddle;           /* the lowest curvature is negative: left as a saddle */
  PetscInt            escapes;          /* saddles left along their negative curvature */
  char                stuck[160];       /* not converged: where the residual sits (nodes, fibrils) */
} FNEquilibriumOutcome;

typedef struct _p_FNEquilibrium *FNEquilibrium;
/* Reads -ramp_rtol, -ramp_atol, -ramp_stall_rtol, -ramp_refactor_its,
   -ramp_stability and the solver's -snes_*, -ksp_*, -pc_* options; breaking
   (the states feed break decisions) sets two defaults: -ramp_rtol 1e-6
   (1e-8 without) and no -snes_linesearch_shift (1e-6 without). x: the full
   positions (3 per node), shared with the caller, who sets the prescribed
   nodes' entries; the energy's prescribed nodes must be set. */
PetscErrorCode FNEquilibriumCreate(FNEnergy energy, PetscReal *x, PetscBool breaking, FNEquilibrium *eq);
PetscErrorCode FNEquilibriumDestroy(FNEquilibrium *eq);
/* The free-node unknowns the solve starts from and ends at. */
PetscErrorCode FNEquilibriumGetSolution(FNEquilibrium eq, Vec *u);
/* u into the free entries of x, and back. */
PetscErrorCode FNEquilibriumScatter(FNEquilibrium eq, Vec u);
PetscErrorCode FNEquilibriumGather(FNEquilibrium eq, const PetscReal *full, Vec u);
/* |g| at u with the current prescribed positions. */
PetscErrorCode FNEquilibriumGradientNorm(FNEquilibrium eq, Vec u, PetscReal *gnorm);
/* Newton from the solution vector to |g| <= rtol g0 (or atol; rtol below
   -ramp_rtol, e.g. 0, is -ramp_rtol), with scale times the -snes_max_it
   iterations (a re-solve after breaks may need many). Stalls are accepted
   within -ramp_stall_rtol of g0 whatever rtol. Only a solve to -ramp_rtol
   is checked to be a minimum (-ramp_stability; outcome->checked): a looser
   one is a state inside an avalanche, solved again. predicted: the start
   is a predictor's guess at a new strain, whose residual a few crushed
   contacts may hold (FNLineSearchRelaxStart relaxes them first). */
PetscErrorCode FNEquilibriumSolve(FNEquilibrium eq, PetscReal g0, PetscReal rtol, PetscInt scale, PetscBool predicted, FNEquilibriumOutcome *outcome);
/* g = the gradient at u (free nodes) with the current prescribed positions. */
PetscErrorCode FNEquilibriumGradient(FNEquilibrium eq, Vec u, Vec g);
/* H t = b, H the Hessian at the solution, by CG with the factor the solves
   have, to rtol (a tangent of the equilibrium path). */
PetscErrorCode FNEquilibriumTangentSolve(FNEquilibrium eq, Vec b, Vec t, PetscReal rtol);
/* The next solve starts with a fresh factor. */
PetscErrorCode FNEquilibriumRequestRefactor(FNEquilibrium eq);
/* The solver's state as checkpoint records (util.h): the factor's counters
   and shift and the positions it was computed at, the stability check's
   last vector. */
PetscErrorCode FNEquilibriumSave(FNEquilibrium eq, FILE *f);
/* Back into a solver created from the same network and options, after the
   energy's state (FNEnergyLoad) and what is broken: the factor in use is
   computed again from its positions and the elements the energy kept, bit
   for bit. Overwrites the shared positions x: the caller sets them again. */
PetscErrorCode FNEquilibriumLoad(FNEquilibrium eq, FILE *f, const char path[]);
/* Factorisations so far (0 without the CHOLMOD preconditioner), and the
   line search's relaxations tried, accepted and their iterations. */
PetscErrorCode FNEquilibriumGetStats(FNEquilibrium eq, PetscInt *factorizations, PetscInt *relaxations, PetscInt *relaxations_accepted, PetscInt *relax_its);
