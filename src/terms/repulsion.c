/* Repulsion between nodes of different fibrils: the purely repulsive
   Lennard-Jones, smooth WCA form by default or the paper's cut form.
   Its elements are the node pairs within range + skin (a Verlet list found
   with a cell list), rebuilt only once some node has moved more than half
   the skin relative to an affine fit of all displacements (ListMayBeIncomplete);
   the pair set, and so the Hessian pattern, stays fixed in between. */
#include "fibrilnet.h"
#include <petscblaslapack.h>

typedef struct {
  FNPairTerm            pair; /* first: the pair-term operations read it */
  FNRepulsionParameters parameters;
  PetscReal             range, skin;
  PetscReal            *x_at_build; /* positions at the last build */
  PetscInt              builds;
} Repulsion;

static void Potential(const void *ctx, PetscInt e, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi)
{
  const Repulsion *rep = (const Repulsion *)ctx;

  (void)e;
  if (r >= rep->range)
    *phi = *dphi = *d2phi = 0;
  else
    FNRepulsionPotential(&rep->parameters, r, phi, dphi, d2phi);
}

static int CompareInt(const void *a, const void *b)
{
  const PetscInt x = *(const PetscInt *)a, y = *(const PetscInt *)b;
  return x < y ? -1 : x > y;
}

/* Rebuilds the pair list: pairs (p < q) of different fibrils closer than
   range + skin, ordered by p then q, so the list depends on positions only. */
static PetscErrorCode BuildPairs(FNTerm term, const PetscReal *x, PetscBool *changed)
{
  Repulsion      *rep    = (Repulsion *)term->data;
  const FNNetwork net    = term->net;
  const PetscReal cutoff = rep->range + rep->skin;
  PetscReal       lo[3], hi[3];
  FNPairList      list = {0, 0, NULL};
  PetscInt       *row;
  FNCells         cells;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 3; k++) {
    lo[k] = PETSC_MAX_REAL;
    hi[k] = PETSC_MIN_REAL;
  }
  for (PetscInt n = 0; n < net->n_nodes; n++)
    for (PetscInt k = 0; k < 3; k++) {
      lo[k] = PetscMin(lo[k], x[3 * n + k]);
      hi[k] = PetscMax(hi[k], x[3 * n + k]);
    }
  PetscCall(FNCellsCreate(lo, hi, cutoff, net->n_nodes, &cells));
  for (PetscInt n = net->n_nodes - 1; n >= 0; n--) FNCellsInsert(&cells, n, &x[3 * n]);
  PetscCall(PetscMalloc1(net->n_nodes, &row));
  for (PetscInt p = 0; p < net->n_nodes; p++) {
    PetscInt c_lo[3], c_hi[3], n_row = 0;

    FNCellsNeighbourRange(&cells, &x[3 * p], c_lo, c_hi);
    for (PetscInt cz = c_lo[2]; cz <= c_hi[2]; cz++)
      for (PetscInt cy = c_lo[1]; cy <= c_hi[1]; cy++)
        for (PetscInt cx = c_lo[0]; cx <= c_hi[0]; cx++)
          for (PetscInt q = cells.head[(cz * cells.n[1] + cy) * cells.n[0] + cx]; q >= 0; q = cells.next[q]) {
            PetscReal r2 = 0;
            if (q <= p || net->fibril[q] == net->fibril[p]) continue;
            for (PetscInt k = 0; k < 3; k++) r2 += PetscSqr(x[3 * q + k] - x[3 * p + k]);
            if (r2 < cutoff * cutoff) row[n_row++] = q;
          }
    qsort(row, (size_t)n_row, sizeof(PetscInt), CompareInt);
    for (PetscInt i = 0; i < n_row; i++) PetscCall(FNPairListAppend(&list, p, row[i]));
  }
  PetscCall(PetscFree(row));
  PetscCall(FNCellsDestroy(&cells));

  *changed = (PetscBool)(list.n != term->n_elements);
  if (!*changed) {
    PetscBool same;
    PetscCall(PetscArraycmp(list.pair, term->element, 2 * list.n, &same));
    *changed = (PetscBool)!same;
  }
  PetscCall(PetscFree(term->element));
  term->element    = list.pair;
  term->n_elements = list.n;
  rep->builds++;
  PetscCall(PetscArraycpy(rep->x_at_build, x, 3 * net->n_nodes));
  PetscFunctionReturn(0);
}

/* Whether the pair list may have missed a pair now inside the range. Under a
   stretch every node moves, but neighbours move together: the displacements
   since the build are split into their best affine fit a + B x and a
   residual. A pair at least range + skin apart at the build is now at least
   (range + skin)(1 - |B|) - 2 max|residual| apart, so the list stays complete
   while that exceeds the range. Falls back to plain displacements when the
   nodes are too few or flat for a fit. */
static PetscErrorCode ListMayBeIncomplete(FNTerm term, const PetscReal *x, PetscBool *stale)
{
  Repulsion       *rep   = (Repulsion *)term->data;
  const PetscInt   n     = term->net->n_nodes;
  const PetscReal *x0    = rep->x_at_build;
  PetscScalar      M[16] = {0}, coefficients[12] = {0}; /* normal equations; columns: d_x, d_y, d_z */
  PetscBLASInt     four = 4, three = 3, pivots[4], info = 1;
  PetscReal        residual2 = 0, B2 = 0;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal basis[4] = {1, x0[3 * i], x0[3 * i + 1], x0[3 * i + 2]};
    for (PetscInt a = 0; a < 4; a++) {
      for (PetscInt b = 0; b < 4; b++) M[4 * b + a] += basis[a] * basis[b];
      for (PetscInt k = 0; k < 3; k++) coefficients[4 * k + a] += basis[a] * (x[3 * i + k] - x0[3 * i + k]);
    }
  }
  if (n >= 4) PetscCallBLAS("LAPACKgesv", LAPACKgesv_(&four, &three, M, &four, pivots, coefficients, &four, &info));
  if (info) PetscCall(PetscArrayzero(coefficients, 12)); /* no fit: plain displacements */
  for (PetscInt k = 0; k < 3; k++)
    for (PetscInt a = 1; a < 4; a++) B2 += PetscSqr(coefficients[4 * k + a]);
  for (PetscInt i = 0; i < n; i++) {
    PetscReal r2 = 0;
    for (PetscInt k = 0; k < 3; k++) {
      const PetscReal fit = coefficients[4 * k] + coefficients[4 * k + 1] * x0[3 * i] + coefficients[4 * k + 2] * x0[3 * i + 1] + coefficients[4 * k + 3] * x0[3 * i + 2];
      r2 += PetscSqr(x[3 * i + k] - x0[3 * i + k] - fit);
    }
    residual2 = PetscMax(residual2, r2);
  }
  *stale = (PetscBool)(2 * PetscSqrtReal(residual2) + PetscSqrtReal(B2) * (rep->range + rep->skin) >= rep->skin);
  PetscFunctionReturn(0);
}

static PetscErrorCode Update(FNTerm term, const PetscReal *x, PetscBool *changed)
{
  Repulsion *rep   = (Repulsion *)term->data;
  PetscBool  stale = PETSC_TRUE;

  PetscFunctionBeginUser;
  *changed = PETSC_FALSE;
  if (rep->builds) PetscCall(ListMayBeIncomplete(term, x, &stale));
  if (stale) PetscCall(BuildPairs(term, x, changed));
  PetscFunctionReturn(0);
}

/* A pair the step would bring closer than σ (where the repulsion's energy
   reaches ε and its curvature is some 40 times the stretching stiffness) is
   a contact the Newton model did not see: both nodes' steps are scaled to
   stop at σ (the root of |d + α Δ| = σ), so the contact enters the next
   Hessian instead of being crushed by this step. */
static PetscErrorCode LimitStep(FNTerm term, const PetscReal *x, const PetscReal *step, PetscReal *scale)
{
  const Repulsion *rep   = (const Repulsion *)term->data;
  const PetscReal  floor = rep->parameters.form == FN_REPULSION_CUT ? 0.9 * rep->parameters.sigma : rep->parameters.sigma;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < term->n_elements; e++) {
    const PetscInt p = term->element[2 * e], q = term->element[2 * e + 1];
    PetscReal      d[3], D[3], dd = 0, dD = 0, DD = 0, r1, alpha, disc;

    for (PetscInt k = 0; k < 3; k++) {
      d[k] = x[3 * q + k] - x[3 * p + k];
      D[k] = step[3 * q + k] - step[3 * p + k];
      dd += d[k] * d[k];
      dD += d[k] * D[k];
      DD += D[k] * D[k];
    }
    if (dd <= floor * floor || dD >= 0) continue; /* already that close, or moving apart */
    r1 = dd + 2 * dD + DD;
    if (r1 >= floor * floor) {
      /* Ends outside; but does it pass through on the way? Closest approach at -dD/DD. */
      const PetscReal t = -dD / DD;
      if (t >= 1 || dd - dD * dD / DD >= floor * floor) continue;
    }
    disc     = dD * dD - DD * (dd - floor * floor);
    alpha    = disc > 0 ? (-dD - PetscSqrtReal(disc)) / DD : 0;
    alpha    = PetscMin(PetscMax(alpha, 0), 1);
    scale[p] = PetscMin(scale[p], alpha);
    scale[q] = PetscMin(scale[q], alpha);
  }
  PetscFunctionReturn(0);
}

/* The list is a function of the positions it was built at: those are its
   state, and the list is built from them again. */
static PetscErrorCode GetState(FNTerm term, PetscReal *state)
{
  const Repulsion *rep = (const Repulsion *)term->data;

  PetscFunctionBeginUser;
  PetscCheck(rep->builds > 0, PETSC_COMM_SELF, PETSC_ERR_ORDER, "The contact list has no state before it is built");
  PetscCall(PetscArraycpy(state, rep->x_at_build, term->n_state));
  PetscFunctionReturn(0);
}

static PetscErrorCode SetState(FNTerm term, const PetscReal *state)
{
  PetscBool changed;

  PetscFunctionBeginUser;
  PetscCall(BuildPairs(term, state, &changed));
  PetscFunctionReturn(0);
}

/* The pairs apart at x (beyond the range: no curvature in the Newton
   model) that the step would bring within range, with the potential's
   curvature just inside it (72 eps / r_c^2 for WCA: about 1676 N/m). */
static PetscErrorCode Engaging(FNTerm term, const PetscReal *x, const PetscReal *step, FNEngagements *list)
{
  const Repulsion *rep = (const Repulsion *)term->data;
  PetscReal        phi, dphi, stiffness;

  PetscFunctionBeginUser;
  FNRepulsionPotential(&rep->parameters, rep->range * (1 - 1e-12), &phi, &dphi, &stiffness);
  if (!(stiffness > 0)) PetscFunctionReturn(0);
  for (PetscInt e = 0; e < term->n_elements; e++) {
    const PetscInt p = term->element[2 * e], q = term->element[2 * e + 1];
    PetscReal      d[3], D[3], r2 = 0, R2 = 0;
    for (PetscInt k = 0; k < 3; k++) {
      d[k] = x[3 * q + k] - x[3 * p + k];
      D[k] = d[k] + step[3 * q + k] - step[3 * p + k];
      r2 += d[k] * d[k];
      R2 += D[k] * D[k];
    }
    if (r2 < rep->range * rep->range || R2 >= rep->range * rep->range) continue;
    {
      const PetscReal r = PetscSqrtReal(r2), n[3] = {d[0] / r, d[1] / r, d[2] / r};
      PetscCall(FNEngagementsAdd(list, p, q, n, rep->range - r, stiffness));
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Setup(FNTerm term)
{
  Repulsion *rep;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&rep));
  rep->parameters = term->net->material.repulsion;
  rep->range      = FNRepulsionRange(&rep->parameters);
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Repulsion neighbour list", NULL);
  /* Generous: the list (and the Hessian pattern it adds) then survives the
     relaxation that follows each grip move without a rebuild. */
  rep->skin = 0.1;
  PetscCall(PetscOptionsReal("-repulsion_skin", "Extra distance beyond the repulsion's range kept in its pair list (um)", NULL, rep->skin, &rep->skin, NULL));
  PetscOptionsEnd();
  PetscCheck(rep->skin > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-repulsion_skin %g: expected a positive distance", (double)rep->skin);
  PetscCall(PetscCalloc1(3 * term->net->n_nodes, &rep->x_at_build));
  rep->pair.potential     = Potential;
  rep->pair.reference_all = rep->range;
  term->data              = rep;
  term->npe               = 2;
  term->n_state           = 3 * term->net->n_nodes;
  term->owns_elements     = PETSC_TRUE;
  PetscFunctionReturn(0);
}

static PetscErrorCode View(FNTerm term, PetscViewer viewer)
{
  const Repulsion *rep = (const Repulsion *)term->data;

  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "repulsion: %s, epsilon %g pJ, sigma %g um, range %g um, %" PetscInt_FMT " pairs within range + skin %g um, %" PetscInt_FMT " list builds\n", FNRepulsionForms[rep->parameters.form],
                                   (double)rep->parameters.epsilon, (double)rep->parameters.sigma, (double)rep->range, term->n_elements, (double)rep->skin, rep->builds));
  PetscFunctionReturn(0);
}

static PetscErrorCode Destroy(FNTerm term)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(((Repulsion *)term->data)->x_at_build));
  PetscFunctionReturn(0);
}

PetscErrorCode FNTermCreate_Repulsion(FNTerm term)
{
  PetscFunctionBeginUser;
  term->ops = (FNTermOps){.setup         = Setup,
                          .update        = Update,
                          .energy        = FNPairTermEnergy,
                          .hessian       = FNPairTermHessian,
                          .element_state = FNPairTermElementState,
                          .view          = View,
                          .destroy       = Destroy,
                          .limit_step    = LimitStep,
                          .get_state     = GetState,
                          .set_state     = SetState,
                          .engaging      = Engaging};
  PetscFunctionReturn(0);
}
