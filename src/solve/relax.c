/* Local relaxation (nonlinear elimination, Cai and Li, SIAM J. Sci. Comput.
   33, 2011): the energy minimised over a small region of free nodes while
   every other node is held. Where a global Newton step fails because a few
   nodes leave its quadratic model (a contact entering the repulsion's range,
   a fibril end swinging on its last link, a fibril buckling), those nodes
   are relaxed alone with their exact Hessian, so the rest of the network
   keeps its full Newton step. Only the elements touching the region are
   evaluated, so a relaxation costs in proportion to its region. */
#include "fibrilnet.h"
#include <cholmod.h>

/* CHOLMOD is called with int indices on PetscInt arrays. */
_Static_assert(sizeof(PetscInt) == sizeof(int), "fibrilnet's CHOLMOD calls need 32-bit PetscInt");

static PetscLogEvent event_relax = -1;

struct _p_FNRelax {
  FNEnergy       energy;
  PetscReal     *x; /* full positions, shared with the owner */
  cholmod_common common;
  PetscInt      *local;  /* per free node: its index in the region, -1 outside */
  PetscInt      *node;   /* per free node: its network node */
  PetscReal     *x_save; /* the region's positions before a trial step */
  PetscReal     *gradient;
  PetscScalar   *values; /* Hessian values in the pattern's layout; only the region's rows are read */
  PetscInt       n_values;
};

PetscErrorCode FNRelaxCreate(FNEnergy energy, PetscReal *x, FNRelax *relax_out)
{
  FNRelax relax;

  PetscFunctionBeginUser;
  if (event_relax < 0) {
    PetscClassId id;
    PetscCall(PetscClassIdRegister("fibrilnet relaxation", &id));
    PetscCall(PetscLogEventRegister("FNRelax", id, &event_relax));
  }
  PetscCall(PetscNew(&relax));
  relax->energy = energy;
  relax->x      = x;
  cholmod_start(&relax->common);
  relax->common.print                      = 0; /* statuses are checked here */
  relax->common.quick_return_if_not_posdef = 1;
  PetscCall(PetscMalloc3(energy->n_free, &relax->local, energy->n_free, &relax->node, 3 * energy->net->n_nodes, &relax->gradient));
  PetscCall(PetscMalloc1(3 * energy->n_free, &relax->x_save));
  for (PetscInt i = 0; i < energy->n_free; i++) relax->local[i] = -1;
  for (PetscInt node = 0; node < energy->net->n_nodes; node++)
    if (energy->dof[node] >= 0) relax->node[energy->dof[node]] = node;
  *relax_out = relax;
  PetscFunctionReturn(0);
}

PetscErrorCode FNRelaxDestroy(FNRelax *relax)
{
  PetscFunctionBeginUser;
  if (!*relax) PetscFunctionReturn(0);
  cholmod_finish(&(*relax)->common);
  PetscCall(PetscFree3((*relax)->local, (*relax)->node, (*relax)->gradient));
  PetscCall(PetscFree((*relax)->x_save));
  PetscCall(PetscFree((*relax)->values));
  PetscCall(PetscFree(*relax));
  PetscFunctionReturn(0);
}

/* A free node's share of |g|^2, for ordering the nodes largest first. */
typedef struct {
  PetscReal share;
  PetscInt  node;
} NodeShare;

/* Largest share first; equal shares by node index, so the region is a
   function of g alone. */
static int CompareShares(const void *a, const void *b)
{
  const NodeShare *x = (const NodeShare *)a, *y = (const NodeShare *)b;

  if (x->share != y->share) return x->share > y->share ? -1 : 1;
  return x->node < y->node ? -1 : x->node > y->node;
}

PetscErrorCode FNRelaxSelectRegion(FNRelax relax, const PetscScalar *g, PetscReal fraction, PetscInt max_nodes, PetscInt layers, PetscInt *n, PetscInt region[])
{
  const FNEnergy e      = relax->energy;
  const PetscInt n_free = e->n_free;
  NodeShare     *share;
  PetscReal      total = 0, covered = 0;
  PetscInt      *order, core        = 0, count;

  PetscFunctionBeginUser;
  *n = 0;
  PetscCall(PetscMalloc2(n_free, &share, n_free, &order));
  for (PetscInt i = 0; i < n_free; i++) {
    share[i] = (NodeShare){PetscSqr(g[3 * i]) + PetscSqr(g[3 * i + 1]) + PetscSqr(g[3 * i + 2]), i};
    total += share[i].share;
  }
  qsort(share, (size_t)n_free, sizeof(*share), CompareShares);
  for (PetscInt i = 0; i < n_free; i++) order[i] = share[i].node;
  while (core < n_free && core <= max_nodes && covered < fraction * total) covered += share[core++].share;
  if (total > 0 && core <= max_nodes) {
    /* Layers of neighbours through the Hessian's node rows. */
    for (PetscInt i = 0; i < core; i++) relax->local[order[i]] = 0;
    count = core;
    for (PetscInt layer = 0, start = 0; layer < layers; layer++) {
      const PetscInt end = count;
      for (PetscInt k = start; k < end; k++)
        for (PetscInt c = e->row_start[order[k]]; c < e->row_start[order[k] + 1]; c++)
          if (relax->local[e->column[c]] < 0) {
            relax->local[e->column[c]] = 0;
            order[count++]             = e->column[c];
          }
      start = end;
    }
    for (PetscInt k = 0; k < count; k++) relax->local[order[k]] = -1;
    PetscCall(PetscArraycpy(region, order, count));
    PetscCall(PetscSortInt(count, region));
    *n = count;
  }
  PetscCall(PetscFree2(share, order));
  PetscFunctionReturn(0);
}

/* The region's gradient (3 per region node) and its norm. */
static PetscReal RegionGradient(FNRelax relax, PetscInt n, const PetscInt region[], PetscReal *g_region)
{
  PetscReal sum = 0;

  for (PetscInt a = 0; a < n; a++)
    for (PetscInt k = 0; k < 3; k++) {
      g_region[3 * a + k] = relax->gradient[3 * relax->node[region[a]] + k];
      sum += PetscSqr(g_region[3 * a + k]);
    }
  return PetscSqrtReal(sum);
}

/* The region's block of the exact Hessian at x as CHOLMOD's symmetric CSC
   (the CSR of a symmetric matrix; CHOLMOD reads its upper triangle), and the
   block's mean diagonal. */
static PetscErrorCode AssembleBlock(FNRelax relax, PetscInt n, const PetscInt region[], cholmod_sparse *S, PetscReal *mean_diagonal)
{
  const FNEnergy e = relax->energy;
  PetscInt       n_values, nnz = 0, *p, *i;
  PetscReal     *v;

  PetscFunctionBeginUser;
  PetscCall(FNEnergyHessianPattern(e, relax->x, &n_values));
  if (n_values > relax->n_values) {
    PetscCall(PetscFree(relax->values));
    PetscCall(PetscMalloc1(n_values, &relax->values));
    relax->n_values = n_values;
  }
  for (PetscInt a = 0; a < n; a++) PetscCall(PetscArrayzero(&relax->values[9 * e->row_start[region[a]]], 9 * (e->row_start[region[a] + 1] - e->row_start[region[a]])));
  PetscCall(FNEnergyAddHessianValues(e, relax->x, relax->values));
  for (PetscInt a = 0; a < n; a++) relax->local[region[a]] = a;
  for (PetscInt a = 0; a < n; a++)
    for (PetscInt c = e->row_start[region[a]]; c < e->row_start[region[a] + 1]; c++)
      if (relax->local[e->column[c]] >= 0) nnz += 9;
  PetscCall(PetscMalloc3(3 * n + 1, &p, nnz, &i, nnz, &v));
  *mean_diagonal = 0;
  p[0]           = 0;
  nnz            = 0;
  for (PetscInt a = 0; a < n; a++) {
    const PetscInt f = region[a], first = e->row_start[f], len = e->row_start[f + 1] - first;
    for (PetscInt r = 0; r < 3; r++) {
      for (PetscInt c = first; c < first + len; c++) {
        const PetscInt b = relax->local[e->column[c]];
        if (b < 0) continue;
        for (PetscInt s = 0; s < 3; s++) {
          const PetscReal value = relax->values[9 * first + r * 3 * len + 3 * (c - first) + s];
          i[nnz]                = 3 * b + s;
          v[nnz++]              = value;
          if (b == a && s == r) *mean_diagonal += value;
        }
      }
      p[3 * a + r + 1] = nnz;
    }
  }
  for (PetscInt a = 0; a < n; a++) relax->local[region[a]] = -1;
  *mean_diagonal = PetscAbsReal(*mean_diagonal) / (3 * n);
  PetscCall(PetscMemzero(S, sizeof(*S)));
  S->nrow = S->ncol = (size_t)(3 * n);
  S->nzmax          = (size_t)nnz;
  S->p              = p;
  S->i              = i;
  S->x              = v;
  S->stype          = 1;
  S->itype          = CHOLMOD_INT;
  S->xtype          = CHOLMOD_REAL;
  S->dtype          = CHOLMOD_DOUBLE;
  S->sorted         = 1;
  S->packed         = 1;
  PetscFunctionReturn(0);
}

/* Moves the region's nodes in x by step (3 per region node), or back to x_save. */
static void MoveRegion(FNRelax relax, PetscInt n, const PetscInt region[], const PetscReal *step)
{
  for (PetscInt a = 0; a < n; a++)
    for (PetscInt k = 0; k < 3; k++) relax->x[3 * relax->node[region[a]] + k] = relax->x_save[3 * a + k] + (step ? step[3 * a + k] : 0);
}

/* Each iteration is a Newton step with the region's exact Hessian shifted by
   μ I (Levenberg-Marquardt): μ grows until the shifted Hessian is positive
   definite and the step lowers the energy (negative curvature, a buckling
   fibril, is so handled), and shrinks after a step the quadratic model
   predicted well (Nielsen's rule), so the last steps are Newton's. */
PetscErrorCode FNRelaxSolve(FNRelax relax, PetscInt n, const PetscInt region[], PetscScalar *u, PetscReal gtol, PetscInt max_it, PetscReal cap, FNRelaxResult *result)
{
  const FNEnergy e = relax->energy;
  const PetscInt m = 3 * n;
  PetscReal     *g_region, *step, E, E_start, gnorm, mu = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(result, sizeof(*result)));
  if (!n) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(event_relax, 0, 0, 0, 0));
  PetscCall(PetscMalloc2(m, &g_region, m, &step));
  FNEnergyScatterFree(e, u, relax->x);
  PetscCall(FNEnergySetRegion(e, n, region));
  PetscCall(FNEnergyEvaluate(e, relax->x, NULL, &E, relax->gradient));
  E_start                       = E;
  gnorm                         = RegionGradient(relax, n, region, g_region);
  result->initial_gradient_norm = gnorm;
  while (gnorm > gtol && result->iterations < max_it) {
    cholmod_sparse  S;
    cholmod_factor *L;
    cholmod_dense   B, *X;
    PetscReal       mean_diagonal = 0, gnorm_before = gnorm;
    PetscBool       accepted = PETSC_FALSE, below_noise = PETSC_FALSE;

    PetscCall(AssembleBlock(relax, n, region, &S, &mean_diagonal));
    L = cholmod_analyze(&S, &relax->common);
    PetscCheck(L, PETSC_COMM_SELF, PETSC_ERR_LIB, "CHOLMOD analysis of a relaxation region failed (status %d)", relax->common.status);
    PetscCall(PetscMemzero(&B, sizeof(B)));
    B.nrow = B.nzmax = B.d = (size_t)m;
    B.ncol                 = 1;
    B.x                    = g_region;
    B.xtype                = CHOLMOD_REAL;
    B.dtype                = CHOLMOD_DOUBLE;
    for (PetscInt a = 0; a < n; a++)
      for (PetscInt k = 0; k < 3; k++) relax->x_save[3 * a + k] = relax->x[3 * relax->node[region[a]] + k];
    for (PetscInt attempt = 0; attempt < 60 && !accepted; attempt++) {
      double          beta[2] = {mu * mean_diagonal, 0};
      const PetscReal noise   = 1e-10 * PetscMax(PetscAbsReal(E), PETSC_SMALL);
      PetscReal       largest = 0, predicted = 0, E_trial;

      result->factorizations++;
      if (!cholmod_factorize_p(&S, beta, NULL, 0, L, &relax->common) || relax->common.status != CHOLMOD_OK || L->minor < L->n) {
        mu = mu > 0 ? 4 * mu : 1e-6;
        continue;
      }
      X = cholmod_solve(CHOLMOD_A, L, &B, &relax->common);
      PetscCheck(X, PETSC_COMM_SELF, PETSC_ERR_LIB, "CHOLMOD solve in a relaxation region failed (status %d)", relax->common.status);
      for (PetscInt k = 0; k < m; k++) step[k] = -((double *)X->x)[k];
      cholmod_free_dense(&X, &relax->common);
      for (PetscInt a = 0; a < n; a++) largest = PetscMax(largest, PetscSqrtReal(PetscSqr(step[3 * a]) + PetscSqr(step[3 * a + 1]) + PetscSqr(step[3 * a + 2])));
      if (largest > cap)
        for (PetscInt k = 0; k < m; k++) step[k] *= cap / largest;
      /* The unshifted model's decrease, -(gᵀs + ½ sᵀHs), over the block's upper triangle. */
      for (PetscInt c = 0; c < m; c++) {
        predicted -= g_region[c] * step[c];
        for (PetscInt k = ((PetscInt *)S.p)[c]; k < ((PetscInt *)S.p)[c + 1]; k++) {
          const PetscInt r = ((PetscInt *)S.i)[k];
          if (r < c)
            predicted -= step[r] * ((double *)S.x)[k] * step[c];
          else if (r == c)
            predicted -= 0.5 * step[c] * ((double *)S.x)[k] * step[c];
        }
      }
      MoveRegion(relax, n, region, step);
      PetscCall(FNEnergyEvaluate(e, relax->x, NULL, &E_trial, NULL));
      if (PetscIsInfOrNanReal(E_trial))
        accepted = PETSC_FALSE;
      else if (predicted > noise) {
        const PetscReal rho = (E - E_trial) / predicted;
        accepted            = (PetscBool)(rho > 1e-4);
        if (accepted) mu *= FNMarquardtShrink(rho);
      } else {
        accepted    = (PetscBool)(E_trial - E <= noise); /* below round-off: judged by the gradient next */
        below_noise = PETSC_TRUE;
      }
      if (!accepted) {
        MoveRegion(relax, n, region, NULL);
        mu = mu > 0 ? 4 * mu : 1e-6;
      } else if (mu < 1e-9)
        mu = 0;
    }
    cholmod_free_factor(&L, &relax->common);
    PetscCall(PetscFree3(S.p, S.i, S.x));
    if (!accepted) break;
    PetscCall(FNEnergyEvaluate(e, relax->x, NULL, &E, relax->gradient));
    gnorm = RegionGradient(relax, n, region, g_region);
    if (below_noise && gnorm >= gnorm_before) {
      /* Round-off decides the energy and the gradient did not fall: done. */
      MoveRegion(relax, n, region, NULL);
      PetscCall(FNEnergyEvaluate(e, relax->x, NULL, &E, relax->gradient));
      gnorm = RegionGradient(relax, n, region, g_region);
      break;
    }
    result->iterations++;
  }
  PetscCall(FNEnergySetRegion(e, 0, NULL));
  for (PetscInt a = 0; a < n; a++)
    for (PetscInt k = 0; k < 3; k++) u[3 * region[a] + k] = relax->x[3 * relax->node[region[a]] + k];
  result->gradient_norm = gnorm;
  result->energy_change = E - E_start;
  PetscCall(PetscFree2(g_region, step));
  PetscCall(PetscLogEventEnd(event_relax, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}
