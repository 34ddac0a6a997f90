/* The quasi-static strain ramp: the walk along the strain path. At each
   increment the moving grip is set to the new strain and the equilibrium
   there is solved for (solve/equilibrium.c) from a predictor (the tangent
   du/deps at the last equilibrium, or the secant; an affine stretch at the
   first); increments are cut when a solve fails and grown
   back when solves are easy. With breaking, the predictor also says where
   the next break is due and the increment is cut to land there (a located
   first break, checked after the solve), and what is over threshold breaks
   between solves, each avalanche re-solved at the same strain. */
#include "fibrilnet.h"

typedef enum { FN_PREDICTOR_SECANT, FN_PREDICTOR_TANGENT } FNRampPredictor;
static const char *const predictors[] = {"secant", "tangent", "FNRampPredictor", "FN_PREDICTOR_", NULL};

/* Where the ramp is along its path. */
FN_CHECKPOINT_STRUCTS_BEGIN
typedef struct {
  PetscReal strain, step, previous_step; /* the last equilibrium's strain, the next increment, the last one */
  PetscBool have_previous;               /* a secant predictor exists */
  PetscBool locating;                    /* increments are aimed at a break */
  PetscReal nominal_step;                /* the step before locating began */
  PetscReal ratio;                       /* critical ratio at the last equilibrium */
  PetscReal travelled, path_length;
} Walk;
FN_CHECKPOINT_STRUCTS_END

struct _p_FNRamp {
  FNEnergy   energy;
  FNNetwork  net;
  PetscReal *x, *x_reference, *gradient; /* all nodes */
  PetscReal  L0, section, y_fixed_top;
  PetscReal  strain; /* prescribed at the grips now */

  /* options */
  PetscReal       strain_max, strain_step, strain_step_min, strain_step_max;
  PetscReal      *path; /* strains to ramp through in turn, from 0 */
  PetscInt        n_path;
  PetscInt        easy_its;
  FNRampPredictor predictor;
  PetscReal       resolve_rtol;  /* re-solves inside an avalanche (0: -ramp_rtol) */
  PetscReal       snap_distance; /* a node that moves farther than this from where a solve started it snapped (µm) */

  FNEquilibrium eq;
  Vec           u; /* the equilibrium solve's unknowns (eq's) */
  Vec           u_saved, u_previous, u_trial;
  Vec           u_start;         /* where the last solve started (the prediction, or a re-solve's start) */
  PetscBool     continuing;      /* u_start continues the path (not the first increment's affine guess) */
  PetscBool    *moved;           /* per node: moved farther than snap_distance in the last solve */
  Vec           tangent, g_work; /* du/dε at the last equilibrium (FN_PREDICTOR_TANGENT); workspace */
  PetscBool     have_tangent;
  PetscReal     g0;         /* gradient norm the increment starts from, at least nominal_g0 */
  PetscReal     nominal_g0; /* g0 of the last increment scaled to a nominal one (-strain_step) */
  PetscInt      n_stops;
  PetscReal    *stops;                    /* strains the ramp must land on, sorted */
  PetscReal     path_strain, path_target; /* the increment the break-location path spans */

  FNFracture        fracture; /* NULL when breaking is off */
  Walk              walk;
  PetscInt          path_index; /* the leg of the path under way */
  PetscLogDouble    t_start;    /* when the run started (a resumed one: as if it had run on) */
  PetscBool         resumed;    /* the state was loaded from a checkpoint */
  FNRampResumePoint resume_point;
  void             *resume_point_ctx;
  FNRampSummary     summary;
  FNRampRow         last_row; /* the previous equilibrium, for the work */
  char              why[512]; /* the run's message when it did not simply reach the end */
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

/* Back to the saved equilibrium (ramp->u_saved) at the given strain. */
static PetscErrorCode ReturnToSaved(FNRamp ramp, PetscReal strain)
{
  PetscFunctionBeginUser;
  PetscCall(VecCopy(ramp->u_saved, ramp->u));
  PetscCall(SetPrescribed(ramp, strain));
  PetscCall(FNEquilibriumScatter(ramp->eq, ramp->u));
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadOptions(FNRamp ramp)
{
  PetscBool path_given;

  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Strain ramp (strains as fractions)", NULL);
  ramp->strain_max = 0.1;
  PetscCall(PetscOptionsReal("-strain_max", "End of the ramp (negative: compression)", NULL, ramp->strain_max, &ramp->strain_max, NULL));
  PetscCall(FNOptionsCheckRealList("-strain_path"));
  PetscCall(FNOptionsListLength("-strain_path", &ramp->n_path));
  PetscCall(PetscFree(ramp->path));
  PetscCall(PetscMalloc1(PetscMax(ramp->n_path, 1), &ramp->path));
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
  ramp->predictor = FN_PREDICTOR_TANGENT;
  PetscCall(PetscOptionsEnum("-ramp_predictor", "First guess at each increment: tangent (du/deps at the last equilibrium, one linear solve) or secant (the last increment's displacement, scaled)", NULL, predictors, (PetscEnum)ramp->predictor,
                             (PetscEnum *)&ramp->predictor, NULL));
  /* Measured at 400 fibrils to failure: 1e-4 1.29x faster than 0 (1351
     against 1913 Newton iterations), the same sigma_c to 5e-8; the crack
     alone 1e-2 a third of 1e-4's time, the same work to failure, 0.8 % more
     breaks (README, Fracture: what a run to failure costs). */
  ramp->resolve_rtol = 1e-2;
  PetscCall(PetscOptionsReal("-break_resolve_rtol", "Re-solves inside an avalanche converge to |g| <= this * g0, only its last state to -ramp_rtol (0: every one to -ramp_rtol)", NULL, ramp->resolve_rtol, &ramp->resolve_rtol, NULL));
  /* A smooth increment moves nodes from the tangent's prediction by
     O(increment^2): up to 0.06 um in the floppy half-density networks at
     the nominal increment (a loose fibril end swinging), with the energy
     released no more than the trapezoid's error; a snap moves the nodes that
     snap by a sizeable part of a segment (0.15 um) and more. */
  ramp->snap_distance = 0.05;
  PetscCall(PetscOptionsReal("-snap_distance", "A node that moves farther than this from where a solve started it (the prediction) counts as snapped (um)", NULL, ramp->snap_distance, &ramp->snap_distance, NULL));
  ramp->easy_its = 4;
  PetscCall(PetscOptionsInt("-ramp_easy_its", "An increment solved in at most this many Newton iterations lets the next one grow (below -strain_step, after a cut, any converged one does)", NULL, ramp->easy_its, &ramp->easy_its, NULL));
  PetscOptionsEnd();
  PetscCheck(ramp->strain_max != 0 && !PetscIsInfOrNanReal(ramp->strain_max), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_max %g: expected a non-zero strain", (double)ramp->strain_max);
  PetscCheck(ramp->n_path > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_path: expected at least one strain");
  for (PetscInt i = 0; i < ramp->n_path; i++)
    PetscCheck(!PetscIsInfOrNanReal(ramp->path[i]) && PetscAbsReal(ramp->path[i]) < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_path: strain %g is not a strain between -1 and 1", (double)ramp->path[i]);
  PetscCheck(ramp->snap_distance > 0 && !PetscIsInfOrNanReal(ramp->snap_distance), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-snap_distance %g: expected a positive distance (um)", (double)ramp->snap_distance);
  PetscCheck(ramp->resolve_rtol >= 0 && ramp->resolve_rtol < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-break_resolve_rtol %g: expected a number in [0, 1)", (double)ramp->resolve_rtol);
  PetscCheck(ramp->strain_step > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_step %g: expected a positive increment", (double)ramp->strain_step);
  PetscCheck(ramp->strain_step_max >= ramp->strain_step, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_step_max %g: expected at least -strain_step %g", (double)ramp->strain_step_max, (double)ramp->strain_step);
  PetscCheck(ramp->strain_step_min > 0 && ramp->strain_step_min <= ramp->strain_step, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-strain_step_min %g: expected a positive increment no larger than -strain_step %g", (double)ramp->strain_step_min,
             (double)ramp->strain_step);
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampCreate(FNEnergy energy, FNRamp *ramp_out)
{
  FNRamp         ramp;
  FNNetwork      net = energy->net;
  PetscBool     *prescribed;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&ramp));
  ramp->energy = energy;
  ramp->net    = net;
  ierr         = ReadOptions(ramp);
  if (ierr) {
    /* A refused option (an ensemble records the sample and goes on): nothing kept. */
    PetscCall(PetscFree(ramp->path));
    PetscCall(PetscFree(ramp));
  }
  PetscCall(ierr);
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
  PetscCall(FNFractureCreate(net, &ramp->fracture));
  /* Breaking sets the solve's defaults (-ramp_rtol, the shift). */
  PetscCall(FNEquilibriumCreate(energy, ramp->x, (PetscBool)(ramp->fracture != NULL), &ramp->eq));
  PetscCall(FNEquilibriumGetSolution(ramp->eq, &ramp->u));
  PetscCall(VecDuplicate(ramp->u, &ramp->u_saved));
  PetscCall(VecDuplicate(ramp->u, &ramp->u_previous));
  PetscCall(VecDuplicate(ramp->u, &ramp->u_trial));
  PetscCall(VecDuplicate(ramp->u, &ramp->u_start));
  PetscCall(PetscCalloc1(net->n_nodes, &ramp->moved));
  PetscCall(VecDuplicate(ramp->u, &ramp->tangent));
  PetscCall(VecDuplicate(ramp->u, &ramp->g_work));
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
  PetscCall(FNEquilibriumDestroy(&(*ramp)->eq));
  PetscCall(VecDestroy(&(*ramp)->u_saved));
  PetscCall(VecDestroy(&(*ramp)->u_previous));
  PetscCall(VecDestroy(&(*ramp)->u_trial));
  PetscCall(VecDestroy(&(*ramp)->u_start));
  PetscCall(PetscFree((*ramp)->moved));
  PetscCall(VecDestroy(&(*ramp)->tangent));
  PetscCall(VecDestroy(&(*ramp)->g_work));
  PetscCall(PetscFree3((*ramp)->x, (*ramp)->x_reference, (*ramp)->gradient));
  PetscCall(PetscFree((*ramp)->stops));
  PetscCall(PetscFree((*ramp)->path));
  PetscCall(FNFractureDestroy(&(*ramp)->fracture));
  PetscCall(PetscFree(*ramp));
  PetscFunctionReturn(0);
}

/* The stress from the force the moving grip exerts on the network along y,
   from ramp->gradient (evaluated at the current positions). */
static PetscReal GripStress(FNRamp ramp)
{
  PetscReal force = 0;

  for (PetscInt n = 0; n < ramp->net->n_nodes; n++)
    if (ramp->net->grip[n] == FN_GRIP_MOVING) force += ramp->gradient[3 * n + 1];
  return force / ramp->section;
}

/* The equilibrium at the current strain as a curve row. */
static PetscErrorCode MakeRow(FNRamp ramp, const FNEquilibriumOutcome *solve, FNRampRow *row)
{
  FNEnergy energy = ramp->energy;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(row, sizeof(*row)));
  PetscCall(FNEnergyEvaluate(energy, ramp->x, row->term_energy, &row->energy, ramp->gradient));
  row->strain          = ramp->strain;
  row->stress          = GripStress(ramp);
  row->fibril_fraction = FNEnergyFibrilFraction(energy, row->term_energy);
  if (solve) {
    row->newton_its        = solve->newton_its;
    row->linear_its        = solve->linear_its;
    row->gradient_norm     = solve->gradient_norm;
    row->relative_gradient = ramp->g0 > 0 ? solve->gradient_norm / ramp->g0 : 0;
    row->lowest_curvature  = solve->lowest_curvature;
  }
  row->seconds = MPI_Wtime() - ramp->t_start;
  PetscCall(FNEquilibriumGetStats(ramp->eq, &row->factorizations, NULL, NULL, NULL));
  if (ramp->fracture) PetscCall(FNFractureGetCounts(ramp->fracture, &row->broken_links, &row->broken_segments));
  PetscFunctionReturn(0);
}

/* The snaps of the solve that reached row's state from ramp->u_start:
   the nodes that moved farther than -snap_distance, the clusters they form
   (each a snap) and, when there is one, the energy the solve released at
   fixed strain (released: the caller's measure of it). None where the
   start was the first increment's affine guess, not a continuation. */
static PetscErrorCode MeasureSnaps(FNRamp ramp, PetscReal released, FNRampRow *row)
{
  const PetscScalar *u, *start;
  const PetscReal    d2      = PetscSqr(ramp->snap_distance);
  PetscReal          largest = 0;

  PetscFunctionBeginUser;
  row->moved_nodes = row->snaps = 0;
  row->released_energy          = 0;
  if (!ramp->continuing) PetscFunctionReturn(0);
  PetscCall(VecGetArrayRead(ramp->u, &u));
  PetscCall(VecGetArrayRead(ramp->u_start, &start));
  for (PetscInt n = 0; n < ramp->net->n_nodes; n++) {
    const PetscInt  d  = ramp->energy->dof[n];
    const PetscReal r2 = d >= 0 ? PetscSqr(u[3 * d] - start[3 * d]) + PetscSqr(u[3 * d + 1] - start[3 * d + 1]) + PetscSqr(u[3 * d + 2] - start[3 * d + 2]) : 0;
    ramp->moved[n]     = (PetscBool)(r2 > d2);
    row->moved_nodes += ramp->moved[n];
    largest = PetscMax(largest, r2);
  }
  PetscCall(VecRestoreArrayRead(ramp->u_start, &start));
  PetscCall(VecRestoreArrayRead(ramp->u, &u));
  PetscCall(FNNetworkCountClusters(ramp->net, ramp->moved, &row->snaps));
  row->released_energy = row->snaps ? released : 0;
  PetscCall(PetscInfo(NULL, "Solve to strain %g: nodes moved up to %g um from its start; %" PetscInt_FMT " farther than %g um, in %" PetscInt_FMT " clusters; energy released %g pJ\n", (double)row->strain, (double)PetscSqrtReal(largest),
                      row->moved_nodes, (double)ramp->snap_distance, row->snaps, (double)released));
  PetscFunctionReturn(0);
}

/* du/dε at the equilibrium just accepted: H du/dε = -∂g/∂ε, with ∂g/∂ε the
   change of the gradient under a grip move of 1e-6 strain, by one CG solve
   with the factor the Newton solves have. Measured against the secant: 49
   against 58 Newton iterations on a 750-fibril sample 0-3 %, 51 against 55
   at 1500 fibrils 0-2 % (README, The strain ramp). */
static PetscErrorCode Tangent(FNRamp ramp)
{
  const PetscReal delta = 1e-6, strain = ramp->strain;

  PetscFunctionBeginUser;
  PetscCall(SetPrescribed(ramp, strain + delta));
  PetscCall(FNEquilibriumGradient(ramp->eq, ramp->u, ramp->g_work));
  PetscCall(SetPrescribed(ramp, strain - delta));
  PetscCall(FNEquilibriumGradient(ramp->eq, ramp->u, ramp->tangent));
  PetscCall(VecAXPBY(ramp->g_work, -1 / (2 * delta), 1 / (2 * delta), ramp->tangent)); /* ∂g/∂ε */
  PetscCall(SetPrescribed(ramp, strain));
  PetscCall(FNEquilibriumTangentSolve(ramp->eq, ramp->g_work, ramp->tangent, 1e-3));
  PetscCall(VecScale(ramp->tangent, -1));
  PetscCall(FNEquilibriumScatter(ramp->eq, ramp->u));
  ramp->have_tangent = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* Whether the predictor is the tangent from now on (the secant's last
   increment, u_previous, is then never read). */
static PetscBool UsesTangent(FNRamp ramp)
{
  return (PetscBool)(ramp->predictor == FN_PREDICTOR_TANGENT && ramp->have_tangent);
}

/* First guess at a new strain: along the tangent (the default), the last
   increment's displacement, scaled (secant), or an affine stretch between
   the grips at the first increment. */
static PetscErrorCode Predict(FNRamp ramp, PetscBool have_previous, PetscReal step, PetscReal previous_step)
{
  PetscFunctionBeginUser;
  ramp->continuing = PETSC_TRUE;
  if (UsesTangent(ramp)) {
    PetscCall(VecWAXPY(ramp->u, step, ramp->tangent, ramp->u_saved));
  } else if (have_previous) {
    PetscCall(VecAXPBYPCZ(ramp->u, step / previous_step, -step / previous_step, 1, ramp->u_saved, ramp->u_previous));
  } else {
    PetscScalar *a;
    ramp->continuing = PETSC_FALSE;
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

/* The grips from strain `from` to the strain target; g0 is the gradient
   there at the state the increment starts from (the last equilibrium, not
   the prediction), or a re-solve's (target == from) after breaking.
   g0 grows with the grip move. Scaled to a nominal increment it sets the
   force level that every solve converges to: a short increment that locates
   a break, or a re-solve after one, is not held to a tighter absolute
   tolerance than a nominal increment. */
static PetscErrorCode StartIncrement(FNRamp ramp, PetscReal from, PetscReal target, Vec start)
{
  PetscFunctionBeginUser;
  PetscCall(SetPrescribed(ramp, target));
  PetscCall(FNEquilibriumGradientNorm(ramp->eq, start, &ramp->g0));
  if (target != from) ramp->nominal_g0 = ramp->g0 * ramp->strain_step / PetscAbsReal(target - from);
  ramp->g0 = PetscMax(ramp->g0, ramp->nominal_g0);
  PetscFunctionReturn(0);
}

/* Solves at the prescribed strain from ramp->u with `scale` times the
   Newton iterations of an increment, to |g| <= rtol g0 (0: -ramp_rtol),
   counting accepted stalls and saddles; predicted: ramp->u is the
   predictor's guess at a new strain (not a state that broke). */
static PetscErrorCode Solve(FNRamp ramp, PetscInt scale, PetscReal rtol, PetscBool predicted, FNEquilibriumOutcome *out)
{
  PetscFunctionBeginUser;
  PetscCall(FNEquilibriumSolve(ramp->eq, ramp->g0, rtol, scale, predicted, out));
  if (out->converged && out->stall) {
    ramp->summary.stalls_accepted++;
    ramp->summary.worst_stall = PetscMax(ramp->summary.worst_stall, out->gradient_norm / ramp->g0);
  }
  if (out->converged) {
    ramp->summary.saddles_left += out->escapes;
    if (out->saddle) ramp->summary.saddles_kept++;
    if (out->checked) ramp->summary.lowest_curvature = PetscMin(ramp->summary.lowest_curvature, out->lowest_curvature);
  }
  PetscFunctionReturn(0);
}

/* Whether stress is below `margin` times -failure_stress_fraction of the peak so far. */
static PetscErrorCode BelowFailureStress(FNRamp ramp, PetscReal stress, PetscReal margin, PetscBool *below)
{
  PetscReal failure_fraction;

  PetscFunctionBeginUser;
  PetscCall(FNFractureGetControl(ramp->fracture, NULL, &failure_fraction));
  *below = (PetscBool)(ramp->summary.peak_stress > 0 && stress < margin * failure_fraction * ramp->summary.peak_stress);
  PetscFunctionReturn(0);
}

/* Peak stress, work and failure, after every equilibrium of a run with
   breaking: failed once the stress has fallen below the failure fraction of
   its peak after something broke, or when no cluster joins the grips. */
static PetscErrorCode UpdateSummary(FNRamp ramp, const FNRampRow *row, PetscBool first, const char **failure)
{
  FNRampSummary *sum = &ramp->summary;
  PetscReal      spanning;
  PetscBool      below;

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
  PetscCall(BelowFailureStress(ramp, row->stress, 1, &below));
  if (below) *failure = "the stress fell below the failure fraction of its peak";
  PetscCall(FNNetworkSpanningFraction(ramp->net, &spanning));
  if (spanning == 0) *failure = "no load path is left between the grips";
  if (*failure) sum->failed = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* A row made (MakeRow) of an accepted state: into the summary and the monitor. */
static PetscErrorCode Emit(FNRamp ramp, PetscReal progress, FNRampMonitor monitor, void *ctx, FNRampRow *row, const char **failure)
{
  PetscFunctionBeginUser;
  row->progress = progress;
  ramp->summary.snaps += row->snaps;
  ramp->summary.released_energy += row->released_energy;
  PetscCall(UpdateSummary(ramp, row, PETSC_FALSE, failure));
  PetscCall(monitor(ramp, row, ramp->x, ctx));
  PetscFunctionReturn(0);
}

/* An accepted increment's equilibrium: its row with its snaps, the
   summary, the monitor. The energy an increment released is the grips'
   work over it (the trapezoid of the two stresses) less the change of the
   stored energy: zero to O(increment^3) along a smooth path. */
static PetscErrorCode Accept(FNRamp ramp, const FNEquilibriumOutcome *solve, PetscReal progress, FNRampMonitor monitor, void *ctx, FNRampRow *row, const char **failure)
{
  const FNRampRow *last = &ramp->last_row;

  PetscFunctionBeginUser;
  PetscCall(MakeRow(ramp, solve, row));
  PetscCall(MeasureSnaps(ramp, 0.5 * (last->stress + row->stress) * ramp->section * ramp->L0 * (row->strain - last->strain) - (row->energy - last->energy), row));
  PetscCall(Emit(ramp, progress, monitor, ctx, row, failure));
  PetscFunctionReturn(0);
}

/* Breaks what is over threshold at the current equilibrium and re-solves at
   the same strain until nothing is: one avalanche, each state a curve row.
   *ratio is the critical ratio of the equilibrium it starts from, and of the
   one it ends at. *failure is set when the sample failed; *stopped when a
   re-solve did not converge (message in ramp->why). */
static PetscErrorCode Avalanche(FNRamp ramp, FNRampRow *row, FNRampMonitor monitor, void *ctx, PetscReal *ratio, const char **failure, PetscBool *stopped)
{
  const PetscReal stress_before = row->stress;
  PetscInt        total = 0, batch = PETSC_MAX_INT;

  PetscFunctionBeginUser;
  *stopped = PETSC_FALSE;
  *failure = NULL;
  /* Released pieces may travel far (under a step cap that only doubles per
     step), and the strain cannot be cut here: re-solves get ten times the
     iterations of an increment. The states inside the avalanche are solved
     only to -break_resolve_rtol: what breaks next is judged there (an
     element within that solve's error of its threshold may break a re-solve
     earlier or later), and only the last is an equilibrium to -ramp_rtol. */
  while (*ratio >= 1 && !*failure) {
    FNEquilibriumOutcome solve;
    PetscInt             n;
    PetscReal            E_start; /* of the state the re-solve starts from, the breaks made */

    PetscCall(FNFractureBreak(ramp->fracture, ramp->x, ramp->strain, row->stress, batch, &n));
    PetscCall(StartIncrement(ramp, ramp->strain, ramp->strain, ramp->u));
    PetscCall(VecCopy(ramp->u, ramp->u_saved));
    PetscCall(VecCopy(ramp->u, ramp->u_start));
    ramp->continuing = PETSC_TRUE;
    PetscCall(FNEnergyEvaluate(ramp->energy, ramp->x, NULL, &E_start, NULL));
    PetscCall(Solve(ramp, 10, ramp->resolve_rtol, PETSC_FALSE, &solve));
    /* A large avalanche can leave Newton stuck (a failed line search near a
       saddle as the crack opens): restart once from where it stopped, with a
       fresh factor. g0 stays the avalanche's. */
    if (!solve.converged) {
      FNEquilibriumOutcome more;
      PetscCall(FNEquilibriumRequestRefactor(ramp->eq));
      PetscCall(PetscInfo(NULL, "Re-solve after breaking %" PetscInt_FMT " stopped (%s, |g|/g0 %g): restarting from its last iterate\n", n, SNESConvergedReasons[solve.reason], (double)(solve.gradient_norm / ramp->g0)));
      PetscCall(Solve(ramp, 10, ramp->resolve_rtol, PETSC_FALSE, &more));
      more.newton_its += solve.newton_its;
      more.linear_its += solve.linear_its;
      solve = more;
    }
    if (!solve.converged && n > 1) {
      /* Still stuck: mend the batch and break it in halves, most
         overstretched first, re-solving after each. */
      PetscCall(FNFractureUndo(ramp->fracture, n));
      PetscCall(ReturnToSaved(ramp, ramp->strain));
      batch = (n + 1) / 2;
      PetscCall(PetscInfo(NULL, "No equilibrium after breaking %" PetscInt_FMT " elements at once: breaking at most %" PetscInt_FMT " at a time\n", n, batch));
      continue;
    }
    if (!solve.converged) {
      /* The batch is mended and the positions return to the equilibrium
         before it, so every output file describes that one state. */
      PetscCall(FNFractureUndo(ramp->fracture, n));
      PetscCall(ReturnToSaved(ramp, ramp->strain));
      PetscCall(PetscSNPrintf(ramp->why, sizeof(ramp->why), "no equilibrium found at strain %g after breaking %" PetscInt_FMT " more element(s) over threshold (%s, |g|/g0 = %.3g; %s); the output describes the equilibrium before them",
                              (double)ramp->strain, n, SNESConvergedReasons[solve.reason], (double)(solve.gradient_norm / ramp->g0), solve.stuck));
      *stopped = PETSC_TRUE;
      break;
    }
    total += n;
    PetscCall(FNFractureCriticalRatio(ramp->fracture, ramp->x, ratio, NULL, NULL));
    PetscCall(MakeRow(ramp, &solve, row));
    if (ramp->resolve_rtol > 0) {
      PetscBool below, clearly_below;
      PetscCall(BelowFailureStress(ramp, row->stress, 1, &below));
      PetscCall(BelowFailureStress(ramp, row->stress, 0.9, &clearly_below));
      /* The last state of the avalanche (nothing more breaks, or the sample
         fails there) is an equilibrium, solved on to -ramp_rtol, unless its
         stress is clearly (10 %) below the failure stress: that state ends
         the run whatever the tighter solve gives, and there the detached
         pieces make the tighter solve cost as much as a tenth of the run (56
         Newton iterations at 400 fibrils) for a row past failure. */
      if ((*ratio < 1 || below) && !clearly_below) {
        FNEquilibriumOutcome tight;
        PetscCall(VecCopy(ramp->u, ramp->u_trial));
        PetscCall(Solve(ramp, 10, 0, PETSC_FALSE, &tight));
        solve.newton_its += tight.newton_its;
        solve.linear_its += tight.linear_its;
        if (tight.converged) {
          tight.newton_its = solve.newton_its;
          tight.linear_its = solve.linear_its;
          solve            = tight;
        } else {
          /* Kept at the loose state (its |g|/g0 is in the row). */
          PetscCall(PetscInfo(NULL, "The avalanche's last state did not converge past the loose tolerance (%s, |g|/g0 %g): kept at |g|/g0 %g\n", SNESConvergedReasons[tight.reason], (double)(tight.gradient_norm / ramp->g0),
                              (double)(solve.gradient_norm / ramp->g0)));
          PetscCall(VecCopy(ramp->u_trial, ramp->u));
          PetscCall(FNEquilibriumScatter(ramp->eq, ramp->u));
        }
        PetscCall(FNFractureCriticalRatio(ramp->fracture, ramp->x, ratio, NULL, NULL));
        PetscCall(MakeRow(ramp, &solve, row));
      }
    }
    /* At fixed strain the energy released is the drop the re-solve made. */
    PetscCall(MeasureSnaps(ramp, E_start - row->energy, row));
    PetscCall(Emit(ramp, 0, monitor, ctx, row, failure)); /* progress 0: a re-solve, not a step along the path */
  }
  if (total) {
    PetscCall(FNFractureRecordAvalanche(ramp->fracture, ramp->strain, stress_before, row->stress, total));
    ramp->summary.avalanches++;
  }
  PetscFunctionReturn(0);
}

/* The state the predictor gives at the fraction s of the increment from
   ramp->path_strain (ramp->u_saved) to ramp->path_target (ramp->u,
   predicted): the predictor is linear in the increment, so that state is
   u_saved + s (u - u_saved). */
static PetscErrorCode PredictedState(void *ctx, PetscReal s, const PetscReal **x)
{
  FNRamp ramp = (FNRamp)ctx;

  PetscFunctionBeginUser;
  PetscCall(SetPrescribed(ramp, ramp->path_strain + s * (ramp->path_target - ramp->path_strain)));
  PetscCall(VecAXPBYPCZ(ramp->u_trial, 1 - s, s, 0, ramp->u_saved, ramp->u));
  PetscCall(FNEquilibriumScatter(ramp->eq, ramp->u_trial));
  *x = ramp->x;
  PetscFunctionReturn(0);
}

typedef enum { INCREMENT_ACCEPTED, INCREMENT_RETRY, INCREMENT_STOP } IncrementResult;

/* One increment toward goal: predict, aim at the first break, solve; a
   solve that overshot a break or failed leaves the ramp where it was with a
   shorter step (INCREMENT_RETRY), or ends it (INCREMENT_STOP, message in
   ramp->why); an accepted one is recorded and its avalanche run. */
static PetscErrorCode Increment(FNRamp ramp, Walk *w, PetscReal goal, FNRampMonitor monitor, void *ctx, const char **failure, IncrementResult *result)
{
  PetscReal            target = NextTarget(ramp, w->strain, goal, w->step), new_ratio = 0, locate_rtol = 0;
  FNEquilibriumOutcome solve;
  FNRampRow            row;
  /* The secant predictor extrapolates along the path only while it keeps its direction. */
  const PetscBool secant = (PetscBool)(w->have_previous && w->previous_step * (target - w->strain) > 0);

  PetscFunctionBeginUser;
  *result = INCREMENT_ACCEPTED;
  if (ramp->fracture) PetscCall(FNFractureGetControl(ramp->fracture, &locate_rtol, NULL));
  PetscCall(VecCopy(ramp->u, ramp->u_saved));
  PetscCall(Predict(ramp, secant, target - w->strain, w->previous_step));
  if (ramp->fracture && locate_rtol > 0) {
    PetscReal s;
    PetscBool shortened;
    ramp->path_strain = w->strain;
    ramp->path_target = target;
    PetscCall(FNFractureLocateOnPath(ramp->fracture, PredictedState, ramp, ramp->strain_step_min / PetscAbsReal(target - w->strain), &s, &shortened));
    if (shortened) {
      PetscCall(VecAXPBY(ramp->u, 1 - s, s, ramp->u_saved));
      target = w->strain + s * (target - w->strain);
      PetscCall(PetscInfo(NULL, "The predictor breaks something before strain %g: aiming at its first break, strain %g\n", (double)NextTarget(ramp, w->strain, goal, w->step), (double)target));
      if (!w->locating) w->nominal_step = w->step;
      w->locating = PETSC_TRUE;
    }
  }
  PetscCall(StartIncrement(ramp, w->strain, target, ramp->u_saved));
  PetscCall(VecCopy(ramp->u, ramp->u_start));
  PetscCall(Solve(ramp, 1, 0, PETSC_TRUE, &solve));
  if (!solve.converged) {
    /* Back to the last equilibrium, with a fresh factor and half the step. */
    PetscCall(ReturnToSaved(ramp, w->strain));
    PetscCall(FNEquilibriumRequestRefactor(ramp->eq));
    PetscCall(PetscInfo(NULL, "Increment to strain %g failed (%s after %" PetscInt_FMT " iterations, |g|/g0 %g): halving the step\n", (double)target, SNESConvergedReasons[solve.reason], solve.newton_its, (double)(solve.gradient_norm / ramp->g0)));
    w->step = 0.5 * PetscAbsReal(target - w->strain);
    *result = INCREMENT_RETRY;
    if (w->step < ramp->strain_step_min) {
      PetscCall(PetscSNPrintf(ramp->why, sizeof(ramp->why), "no equilibrium found beyond strain %g: the solver failed (%s, |g|/g0 = %.3g) with increments down to %g; %s", (double)w->strain, SNESConvergedReasons[solve.reason],
                              (double)(solve.gradient_norm / ramp->g0), (double)(2 * w->step), solve.stuck));
      *result = INCREMENT_STOP;
    }
    PetscFunctionReturn(0);
  }
  if (ramp->fracture) {
    PetscCall(FNFractureCriticalRatio(ramp->fracture, ramp->x, &new_ratio, NULL, NULL));
    if (locate_rtol > 0 && new_ratio > 1 + locate_rtol && PetscAbsReal(target - w->strain) > ramp->strain_step_min) {
      /* Overshot the first break: back to the last equilibrium, aiming at the threshold. */
      const PetscReal slope = (new_ratio - w->ratio) / PetscAbsReal(target - w->strain);
      if (!w->locating) w->nominal_step = w->step;
      w->locating = PETSC_TRUE;
      w->step     = FNFractureAimBySlope(ramp->fracture, w->ratio, slope, ramp->strain_step_min, 0.9 * PetscAbsReal(target - w->strain));
      PetscCall(ReturnToSaved(ramp, w->strain));
      PetscCall(PetscInfo(NULL, "Strain %g overshoots a break (strain/threshold %g): retrying with increment %g\n", (double)target, (double)new_ratio, (double)w->step));
      *result = INCREMENT_RETRY;
      PetscFunctionReturn(0);
    }
  }
  {
    const PetscReal slope = (new_ratio - w->ratio) / PetscAbsReal(target - w->strain);
    PetscBool       stopped;

    PetscCall(VecCopy(ramp->u_saved, ramp->u_previous));
    w->travelled += PetscAbsReal(target - w->strain);
    w->previous_step = target - w->strain;
    w->have_previous = PETSC_TRUE;
    w->strain        = target;
    PetscCall(Accept(ramp, &solve, w->travelled / w->path_length, monitor, ctx, &row, failure));
    /* Easy increments grow the next; below the nominal increment (cut after
       a failure) any converged one does, back toward it: otherwise one hard
       spot leaves the rest of the ramp at its tiny steps. */
    if (!w->locating && (solve.newton_its <= ramp->easy_its || w->step < ramp->strain_step)) w->step = PetscMin(1.5 * w->step, solve.newton_its <= ramp->easy_its ? ramp->strain_step_max : ramp->strain_step);
    if (ramp->fracture && new_ratio >= 1) {
      /* The secant predictor keeps the last increment's displacement per
         unit strain: u_previous moves with the avalanche's relaxation, so
         the crack's opening is not extrapolated. */
      PetscCall(VecAXPY(ramp->u_previous, -1, ramp->u));
      PetscCall(Avalanche(ramp, &row, monitor, ctx, &new_ratio, failure, &stopped));
      if (stopped) {
        *result = INCREMENT_STOP;
        PetscFunctionReturn(0);
      }
      PetscCall(VecAXPY(ramp->u_previous, 1, ramp->u));
      if (w->locating) w->step = w->nominal_step;
      w->locating = PETSC_FALSE;
    } else if (w->locating)
      w->step = FNFractureAimBySlope(ramp->fracture, new_ratio, slope, ramp->strain_step_min, w->nominal_step);
    w->ratio = new_ratio;
  }
  if (ramp->predictor == FN_PREDICTOR_TANGENT && !*failure) PetscCall(Tangent(ramp));
  PetscFunctionReturn(0);
}

/* The strain travelled along the whole path, from 0. */
static PetscReal PathLength(FNRamp ramp)
{
  PetscReal length = 0;

  for (PetscInt i = 0; i < ramp->n_path; i++) length += PetscAbsReal(ramp->path[i] - (i ? ramp->path[i - 1] : 0));
  return length;
}

PetscErrorCode FNRampRun(FNRamp ramp, FNRampMonitor monitor, void *ctx, PetscBool *completed, const char **message)
{
  Walk           *w           = &ramp->walk;
  const char     *failure     = NULL;
  IncrementResult result      = INCREMENT_ACCEPTED;
  PetscBool       interrupted = PETSC_FALSE;

  PetscFunctionBeginUser;
  *completed = PETSC_TRUE;
  *message   = "reached the end of the strain path";
  if (!ramp->resumed) {
    FNRampRow row;
    PetscCall(PetscMemzero(w, sizeof(*w)));
    w->step          = ramp->strain_step;
    w->path_length   = PathLength(ramp);
    ramp->path_index = 0;
    ramp->t_start    = MPI_Wtime();
    PetscCall(PetscMemzero(&ramp->summary, sizeof(ramp->summary)));
    ramp->summary.lowest_curvature = PETSC_MAX_REAL;
    PetscCall(SetPrescribed(ramp, 0));
    PetscCall(FNEquilibriumGather(ramp->eq, ramp->x, ramp->u));
    ramp->g0 = ramp->nominal_g0 = 0;
    PetscCall(MakeRow(ramp, NULL, &row));
    PetscCall(UpdateSummary(ramp, &row, PETSC_TRUE, &failure));
    PetscCall(monitor(ramp, &row, ramp->x, ctx));
  }
  while (ramp->path_index < ramp->n_path && result != INCREMENT_STOP && !failure && !interrupted) {
    const PetscReal goal = ramp->path[ramp->path_index];
    if (PetscAbsReal(goal - w->strain) <= 1e-12 * PetscMax(1, PetscAbsReal(goal))) {
      ramp->path_index++;
      continue;
    }
    PetscCall(Increment(ramp, w, goal, monitor, ctx, &failure, &result));
    if (result == INCREMENT_ACCEPTED && !failure && ramp->resume_point) PetscCall(ramp->resume_point(ramp, ramp->resume_point_ctx, &interrupted));
  }
  if (result == INCREMENT_STOP) {
    *completed = PETSC_FALSE;
    *message   = ramp->why;
  }
  if (interrupted) {
    PetscCall(PetscSNPrintf(ramp->why, sizeof(ramp->why), "interrupted at strain %g", (double)w->strain));
    *completed = PETSC_FALSE;
    *message   = ramp->why;
  }
  if (failure) {
    PetscCall(PetscSNPrintf(ramp->why, sizeof(ramp->why), "the sample failed at strain %g: %s", (double)w->strain, failure));
    *message = ramp->why;
  }
  if (ramp->summary.lowest_curvature == PETSC_MAX_REAL) ramp->summary.lowest_curvature = 0;
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampSetResumePoint(FNRamp ramp, FNRampResumePoint resume_point, void *ctx)
{
  PetscFunctionBeginUser;
  ramp->resume_point     = resume_point;
  ramp->resume_point_ctx = ctx;
  PetscFunctionReturn(0);
}

/* What a checkpoint holds of the ramp besides its vectors and fracture (no
   clock: two checkpoints of one state are byte-identical). */
FN_CHECKPOINT_STRUCTS_BEGIN
typedef struct {
  Walk          walk;
  PetscReal     strain, g0, nominal_g0;
  PetscInt      path_index;
  PetscBool     have_tangent, fracture;
  PetscInt      zero; /* keeps the struct free of padding */
  FNRampSummary summary;
  FNRampRow     last_row;
} SavedRamp;
FN_CHECKPOINT_STRUCTS_END

static PetscErrorCode SaveVector(FILE *f, const char tag[], Vec v)
{
  const PetscScalar *a;
  PetscInt           n;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArrayRead(v, &a));
  PetscCall(FNRecordWrite(f, tag, sizeof(PetscScalar), n, a));
  PetscCall(VecRestoreArrayRead(v, &a));
  PetscFunctionReturn(0);
}

static PetscErrorCode LoadVector(FILE *f, const char path[], const char tag[], Vec v)
{
  PetscScalar *a;
  PetscInt     n;

  PetscFunctionBeginUser;
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArray(v, &a));
  PetscCall(FNRecordRead(f, path, tag, sizeof(PetscScalar), n, a));
  for (PetscInt i = 0; i < n; i++) PetscCheck(!PetscIsInfOrNanScalar(a[i]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"%s\" holds %g at entry %" PetscInt_FMT, path, tag, (double)PetscRealPart(a[i]), i);
  PetscCall(VecRestoreArray(v, &a));
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampSave(FNRamp ramp, FILE *f)
{
  SavedRamp s;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&s, sizeof(s)));
  s.walk             = ramp->walk;
  s.path_index       = ramp->path_index;
  s.strain           = ramp->strain;
  s.g0               = ramp->g0;
  s.nominal_g0       = ramp->nominal_g0;
  s.have_tangent     = ramp->have_tangent;
  s.fracture         = (PetscBool)(ramp->fracture != NULL);
  s.summary          = ramp->summary;
  s.last_row         = ramp->last_row;
  s.last_row.seconds = 0;
  PetscCall(FNRecordWrite(f, "ramp", sizeof(s), 1, &s));
  PetscCall(SaveVector(f, "u", ramp->u));
  /* The secant's last increment is read only without a tangent. */
  if (UsesTangent(ramp))
    PetscCall(FNRecordWrite(f, "u_previous", sizeof(PetscScalar), 0, NULL));
  else
    PetscCall(SaveVector(f, "u_previous", ramp->u_previous));
  PetscCall(SaveVector(f, "tangent", ramp->tangent));
  if (ramp->fracture) PetscCall(FNFractureSave(ramp->fracture, f));
  PetscCall(FNEnergySave(ramp->energy, f));
  PetscCall(FNEquilibriumSave(ramp->eq, f));
  PetscFunctionReturn(0);
}

PetscErrorCode FNRampLoad(FNRamp ramp, FILE *f, const char path[], PetscReal seconds)
{
  SavedRamp s;

  PetscFunctionBeginUser;
  PetscCall(FNRecordRead(f, path, "ramp", sizeof(s), 1, &s));
  PetscCheck(s.path_index >= 0 && s.path_index <= ramp->n_path, PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP, "%s: the run was on leg %" PetscInt_FMT " of its strain path, these options have %" PetscInt_FMT " (resume with the run's -strain_path)", path,
             s.path_index + 1, ramp->n_path);
  PetscCheck(!PetscIsInfOrNanReal(s.strain) && PetscAbsReal(s.strain) < 1 && s.walk.step > 0 && s.walk.path_length > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the ramp's state is damaged (strain %g, increment %g)", path, (double)s.strain,
             (double)s.walk.step);
  PetscCheck(s.fracture == (PetscBool)(ramp->fracture != NULL), PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP, "%s: the run had breaking %s, these options turn it %s (resume with the run's -break_* options)", path, s.fracture ? "on" : "off",
             ramp->fracture ? "on" : "off");
  PetscCall(LoadVector(f, path, "u", ramp->u));
  ramp->have_tangent = s.have_tangent;
  {
    PetscInt     n, size;
    PetscScalar *previous;
    PetscCall(VecGetLocalSize(ramp->u_previous, &size));
    PetscCall(FNRecordReadAlloc(f, path, "u_previous", sizeof(PetscScalar), size, &n, &previous));
    PetscCheck(n == (UsesTangent(ramp) ? 0 : size), PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP, "%s: the run predicted each increment %s, these options %s (resume with the run's -ramp_predictor)", path, n ? "by the secant" : "along the tangent",
               UsesTangent(ramp) ? "along the tangent" : "by the secant");
    if (n) {
      PetscScalar *a;
      PetscCall(VecGetArrayWrite(ramp->u_previous, &a));
      PetscCall(PetscArraycpy(a, previous, n));
      PetscCall(VecRestoreArrayWrite(ramp->u_previous, &a));
    }
    PetscCall(PetscFree(previous));
  }
  PetscCall(LoadVector(f, path, "tangent", ramp->tangent));
  if (ramp->fracture) PetscCall(FNFractureLoad(ramp->fracture, f, path));
  PetscCall(FNEnergyLoad(ramp->energy, f, path));
  PetscCall(FNEquilibriumLoad(ramp->eq, f, path));
  ramp->walk             = s.walk;
  ramp->walk.path_length = PathLength(ramp); /* of this run's path, which may have been extended */
  ramp->path_index       = s.path_index;
  ramp->g0               = s.g0;
  ramp->nominal_g0       = s.nominal_g0;
  ramp->t_start          = MPI_Wtime() - seconds;
  ramp->summary          = s.summary;
  ramp->last_row         = s.last_row;
  PetscCall(SetPrescribed(ramp, s.strain));
  PetscCall(FNEquilibriumScatter(ramp->eq, ramp->u));
  ramp->resumed = PETSC_TRUE;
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
