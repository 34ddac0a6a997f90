/* Assembly of the selected terms. The Hessian over free nodes is a SeqAIJ
   matrix of 3x3 blocks: the row of free node i holds the sorted free nodes j
   it interacts with, and each of its three scalar rows holds 3 entries per j.
   At pattern build, every element block gets the index of its (0,0) value, so
   assembly writes straight into the matrix's value array. */
#include "fibrilnet.h"
#include "energyimpl.h"

/* -log_view events: energy (with or without gradient), Hessian values, the
   convex part's values, pattern builds. */
static PetscLogEvent event_energy = -1, event_hessian, event_convex, event_pattern;

static PetscErrorCode RegisterEvents(void)
{
  PetscClassId id;

  PetscFunctionBeginUser;
  if (event_energy >= 0) PetscFunctionReturn(0);
  PetscCall(PetscClassIdRegister("fibrilnet energy", &id));
  PetscCall(PetscLogEventRegister("FNEnergy", id, &event_energy));
  PetscCall(PetscLogEventRegister("FNHessian", id, &event_hessian));
  PetscCall(PetscLogEventRegister("FNHessianConvex", id, &event_convex));
  PetscCall(PetscLogEventRegister("FNHessianPattern", id, &event_pattern));
  PetscFunctionReturn(0);
}

/* The terms -terms names (all by default) after checking the whole list, so
   that a bad list leaves nothing allocated. */
static PetscErrorCode ChooseTerms(PetscInt n_names, const char *const names[], PetscInt n_chosen, char *const chosen[], PetscInt *n_terms, PetscInt term_index[])
{
  PetscFunctionBeginUser;
  *n_terms = n_chosen;
  for (PetscInt c = 0; c < n_chosen; c++) {
    PetscInt i;

    for (i = 0; i < n_names; i++)
      if (!strcmp(chosen[c], names[i])) break;
    PetscCheck(i < n_names, PETSC_COMM_SELF, PETSC_ERR_ARG_UNKNOWN_TYPE, "-terms: unknown term \"%.64s\"; expected stretch, bend, repulsion or link", chosen[c]);
    for (PetscInt d = 0; d < c; d++) PetscCheck(term_index[d] != i, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-terms: \"%s\" is listed twice", chosen[c]);
    term_index[c] = i;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyCreate(FNNetwork net, FNEnergy *energy)
{
  const char *const *names;
  char              *chosen[FN_MAX_TERMS];
  PetscInt           n_names, n_chosen = FN_MAX_TERMS, n_terms, term_index[FN_MAX_TERMS];
  PetscBool          given;
  FNEnergy           e;
  PetscErrorCode     ierr = 0;

  PetscFunctionBeginUser;
  PetscCall(RegisterEvents());
  PetscCall(FNTermNames(&n_names, &names));
  PetscCall(FNOptionsCheckListLength("-terms", n_names, "one of each term"));
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Energy", NULL);
  PetscCall(PetscOptionsStringArray("-terms", "Energy terms to include, comma-separated: stretch,bend,repulsion,link (default all)", NULL, chosen, &n_chosen, &given));
  PetscOptionsEnd();
  if (given) {
    ierr = ChooseTerms(n_names, names, n_chosen, chosen, &n_terms, term_index);
    for (PetscInt c = 0; c < n_chosen; c++) PetscCall(PetscFree(chosen[c]));
    PetscCall(ierr);
  } else {
    n_terms = n_names;
    for (PetscInt t = 0; t < n_names; t++) term_index[t] = t;
  }
  PetscCall(PetscNew(&e));
  e->net = net;
  /* A term whose parameters are refused leaves nothing behind either. */
  for (PetscInt t = 0; t < n_terms && !ierr; t++) {
    ierr = FNTermCreate(names[term_index[t]], net, &e->term[e->n_terms]);
    if (!ierr) e->n_terms++;
  }
  if (!ierr) ierr = PetscMalloc1(net->n_nodes, &e->dof);
  if (ierr) {
    PetscCall(FNEnergyDestroy(&e));
    PetscCall(ierr);
  }
  for (PetscInt n = 0; n < net->n_nodes; n++) e->dof[n] = n;
  e->n_free = net->n_nodes;
  for (PetscInt t = 0; t < e->n_terms; t++) e->offsets_stale[t] = PETSC_TRUE;
  *energy = e;
  PetscFunctionReturn(0);
}

static int CompareInt(const void *a, const void *b)
{
  const PetscInt x = *(const PetscInt *)a, y = *(const PetscInt *)b;
  return x < y ? -1 : x > y;
}

/* The element offsets (redone whenever the elements change) and the node
   rows (kept while they still hold every element's blocks, so the pattern
   only grows during a run and the Mats keep it, see BuildPattern()). */
PetscErrorCode FNEnergyFreeOffsets(FNEnergy e)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(e->stride));
  for (PetscInt t = 0; t < e->n_terms; t++) {
    PetscCall(PetscFree(e->base[t]));
    e->offsets_stale[t] = PETSC_TRUE;
  }
  e->pattern_valid = PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyFreeRows(FNEnergy e)
{
  PetscFunctionBeginUser;
  PetscCall(FNEnergyFreeOffsets(e));
  PetscCall(PetscFree2(e->row_start, e->column));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyDestroy(FNEnergy *energy)
{
  PetscFunctionBeginUser;
  if (!*energy) PetscFunctionReturn(0);
  PetscCall(FNEnergySetRegion(*energy, 0, NULL));
  PetscCall(FNEnergyFreeRows(*energy));
  PetscCall(FNEnergyFreeKept(*energy));
  PetscCall(MatDestroy(&(*energy)->H));
  PetscCall(MatDestroy(&(*energy)->H_convex));
  for (PetscInt t = 0; t < (*energy)->n_terms; t++) PetscCall(FNTermDestroy(&(*energy)->term[t]));
  PetscCall(PetscFree((*energy)->dof));
  PetscCall(PetscFree(*energy));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergySetPrescribed(FNEnergy e, const PetscBool *prescribed)
{
  PetscFunctionBeginUser;
  e->n_free = 0;
  for (PetscInt n = 0; n < e->net->n_nodes; n++) e->dof[n] = prescribed[n] ? -1 : e->n_free++;
  PetscCall(FNEnergyFreeRows(e));
  PetscCall(MatDestroy(&e->H));
  PetscCall(MatDestroy(&e->H_convex));
  PetscFunctionReturn(0);
}

/* The elements of term t that touch the region. */
static PetscErrorCode SelectSubset(FNEnergy e, PetscInt t)
{
  const FNTerm term = e->term[t];
  PetscInt     n    = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscFree(e->subset[t]));
  PetscCall(PetscMalloc1(PetscMax(term->n_elements, 1), &e->subset[t]));
  for (PetscInt el = 0; el < term->n_elements; el++)
    for (PetscInt a = 0; a < term->npe; a++)
      if (e->in_region[term->element[el * term->npe + a]]) {
        e->subset[t][n++] = el;
        break;
      }
  term->subset   = e->subset[t];
  term->n_subset = n;
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergySetRegion(FNEnergy e, PetscInt n, const PetscInt free_nodes[])
{
  PetscFunctionBeginUser;
  if (!n) {
    for (PetscInt t = 0; t < e->n_terms; t++) {
      PetscCall(PetscFree(e->subset[t]));
      e->term[t]->subset   = NULL;
      e->term[t]->n_subset = 0;
    }
    PetscCall(PetscFree(e->in_region));
    PetscFunctionReturn(0);
  }
  if (!e->in_region) PetscCall(PetscMalloc1(e->net->n_nodes, &e->in_region));
  PetscCall(PetscArrayzero(e->in_region, e->net->n_nodes));
  for (PetscInt node = 0; node < e->net->n_nodes; node++) {
    const PetscInt f = e->dof[node];
    if (f >= 0 && bsearch(&f, free_nodes, (size_t)n, sizeof(PetscInt), CompareInt)) e->in_region[node] = PETSC_TRUE;
  }
  for (PetscInt t = 0; t < e->n_terms; t++) PetscCall(SelectSubset(e, t));
  PetscFunctionReturn(0);
}

static PetscErrorCode UpdateTerms(FNEnergy e, const PetscReal *x)
{
  PetscFunctionBeginUser;
  for (PetscInt t = 0; t < e->n_terms; t++) {
    PetscBool changed = PETSC_FALSE;
    if (!e->term[t]->ops.update) continue;
    PetscCall(e->term[t]->ops.update(e->term[t], x, &changed));
    if (changed) {
      e->pattern_valid    = PETSC_FALSE;
      e->offsets_stale[t] = PETSC_TRUE;
    }
    /* New elements (a rebuilt pair list): the region's subset again. */
    if (changed && e->in_region) PetscCall(SelectSubset(e, t));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyEvaluate(FNEnergy e, const PetscReal *x, PetscReal term_energy[], PetscReal *total, PetscReal *gradient)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(event_energy, 0, 0, 0, 0));
  PetscCall(UpdateTerms(e, x));
  if (gradient) PetscCall(PetscArrayzero(gradient, 3 * e->net->n_nodes));
  *total = 0;
  for (PetscInt t = 0; t < e->n_terms; t++) {
    PetscReal value = 0;
    PetscCall(e->term[t]->ops.energy(e->term[t], x, &value, gradient));
    if (term_energy) term_energy[t] = value;
    *total += value;
  }
  PetscCall(PetscLogEventEnd(event_energy, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscReal FNEnergyFibrilFraction(FNEnergy e, const PetscReal term_energy[])
{
  PetscReal fibril = 0, elastic = 0;

  for (PetscInt t = 0; t < e->n_terms; t++) {
    if (e->term[t]->role == FN_TERM_CONTACT) continue;
    elastic += term_energy[t];
    if (e->term[t]->role == FN_TERM_FIBRIL) fibril += term_energy[t];
  }
  return elastic > 0 ? fibril / elastic : 0;
}

PetscErrorCode FNEnergyBuildRows(FNEnergy e, PetscBool bonded_only, const PetscInt *old_start, const PetscInt *old_column, PetscInt n_pairs, const PetscInt *pairs, PetscInt **start_out, PetscInt **column_out)
{
  const PetscInt n = e->n_free;
  PetscInt      *count, *fill, total, *start, *column;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc2(n + 1, &count, n + 1, &fill));
  for (PetscInt i = 0; i < n; i++) count[i] = 1 + (old_start ? old_start[i + 1] - old_start[i] : 0);
  for (PetscInt p = 0; p < n_pairs; p++) {
    count[pairs[2 * p]]++;
    count[pairs[2 * p + 1]]++;
  }
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm term = e->term[t];
    if (bonded_only && term->n_state) continue;
    for (PetscInt el = 0; el < term->n_elements; el++)
      for (PetscInt a = 0; a < term->npe; a++) {
        const PetscInt row_node = e->dof[term->element[el * term->npe + a]];
        if (row_node < 0) continue;
        for (PetscInt b = 0; b < term->npe; b++)
          if (b != a && e->dof[term->element[el * term->npe + b]] >= 0) count[row_node]++;
      }
  }
  total = 0;
  for (PetscInt i = 0; i < n; i++) total += count[i];
  PetscCall(PetscMalloc2(n + 1, &start, total, &column));
  start[0] = 0;
  for (PetscInt i = 0; i < n; i++) start[i + 1] = start[i] + count[i];
  for (PetscInt i = 0; i < n; i++) {
    column[start[i]] = i;
    fill[i]          = start[i] + 1;
    if (old_start)
      for (PetscInt k = old_start[i]; k < old_start[i + 1]; k++) column[fill[i]++] = old_column[k];
  }
  for (PetscInt p = 0; p < n_pairs; p++) {
    column[fill[pairs[2 * p]]++]     = pairs[2 * p + 1];
    column[fill[pairs[2 * p + 1]]++] = pairs[2 * p];
  }
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm term = e->term[t];
    if (bonded_only && term->n_state) continue;
    for (PetscInt el = 0; el < term->n_elements; el++)
      for (PetscInt a = 0; a < term->npe; a++) {
        const PetscInt row_node = e->dof[term->element[el * term->npe + a]];
        if (row_node < 0) continue;
        for (PetscInt b = 0; b < term->npe; b++) {
          const PetscInt col_node = e->dof[term->element[el * term->npe + b]];
          if (b != a && col_node >= 0) column[fill[row_node]++] = col_node;
        }
      }
  }
  /* Sort and compact each row in place. */
  total = 0;
  for (PetscInt i = 0; i < n; i++) {
    PetscInt *row = &column[start[i]], len = start[i + 1] - start[i], first = total;
    qsort(row, (size_t)len, sizeof(PetscInt), CompareInt);
    for (PetscInt k = 0; k < len; k++)
      if (k == 0 || row[k] != row[k - 1]) column[total++] = row[k];
    start[i] = first;
  }
  start[n] = total;
  PetscCall(PetscFree2(count, fill));
  *start_out  = start;
  *column_out = column;
  PetscFunctionReturn(0);
}

/* Each element block's offset in the value arrays; *complete is false when
   the rows miss a block. */
PetscErrorCode FNEnergyComputeOffsets(FNEnergy e, PetscBool *complete)
{
  const PetscInt nodes = e->net->n_nodes;

  PetscFunctionBeginUser;
  *complete = PETSC_TRUE;
  if (!e->stride) {
    PetscCall(PetscCalloc1(nodes, &e->stride));
    for (PetscInt node = 0; node < nodes; node++) {
      const PetscInt row_node = e->dof[node];
      if (row_node >= 0) e->stride[node] = 3 * (e->row_start[row_node + 1] - e->row_start[row_node]);
    }
  }
  /* Only the terms whose elements changed (the repulsion's pairs) since
     their offsets were computed against these rows. */
  for (PetscInt t = 0; t < e->n_terms && *complete; t++) {
    const FNTerm   term = e->term[t];
    const PetscInt npe  = term->npe;
    if (!e->offsets_stale[t]) continue;
    PetscCall(PetscFree(e->base[t]));
    PetscCall(PetscMalloc1(PetscMax(term->n_elements * npe * npe, 1), &e->base[t]));
    for (PetscInt el = 0; el < term->n_elements && *complete; el++)
      for (PetscInt a = 0; a < npe; a++)
        for (PetscInt b = 0; b < npe; b++) {
          const PetscInt row_node = e->dof[term->element[el * npe + a]], col_node = e->dof[term->element[el * npe + b]];
          PetscInt       base = -1;
          if (row_node >= 0 && col_node >= 0) {
            const PetscInt *row = &e->column[e->row_start[row_node]];
            const PetscInt *hit = (const PetscInt *)bsearch(&col_node, row, (size_t)(e->row_start[row_node + 1] - e->row_start[row_node]), sizeof(PetscInt), CompareInt);
            if (!hit)
              *complete = PETSC_FALSE;
            else
              base = 9 * e->row_start[row_node] + 3 * (PetscInt)(hit - row);
          }
          e->base[t][(el * npe + a) * npe + b] = base;
        }
    if (*complete) e->offsets_stale[t] = PETSC_FALSE;
  }
  PetscFunctionReturn(0);
}

/* When the elements change (the repulsion's pair list) the old rows are kept
   if they still hold every block: the Mats then keep their pattern, and a
   factorisation its symbolic analysis. Otherwise the rows grow to the union of
   the old ones and the new blocks. */
static PetscErrorCode BuildPattern(FNEnergy e)
{
  PetscInt *old_start = e->row_start, *old_column = e->column;
  PetscBool complete = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(event_pattern, 0, 0, 0, 0));
  if (e->row_start) PetscCall(FNEnergyComputeOffsets(e, &complete));
  if (complete) {
    e->pattern_valid = PETSC_TRUE;
    PetscCall(PetscLogEventEnd(event_pattern, 0, 0, 0, 0));
    PetscFunctionReturn(0);
  }
  PetscCall(FNEnergyFreeOffsets(e)); /* new rows: every term's offsets, and the strides, again */
  e->row_start = e->column = NULL;
  PetscCall(FNEnergyBuildRows(e, PETSC_FALSE, old_start, old_column, 0, NULL, &e->row_start, &e->column));
  PetscCall(PetscFree2(old_start, old_column));
  PetscCall(FNEnergyComputeOffsets(e, &complete));
  PetscCheck(complete, PETSC_COMM_SELF, PETSC_ERR_PLIB, "The Hessian pattern misses an element's block");
  PetscCall(FNEnergyPatternIntoMats(e));
  e->pattern_valid = PETSC_TRUE;
  e->pattern_builds++;
  PetscCall(PetscLogEventEnd(event_pattern, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* The node rows as the Mats' pattern: scalar CSR handed to PETSc for
   preallocation. */
PetscErrorCode FNEnergyPatternIntoMats(FNEnergy e)
{
  const PetscInt n = e->n_free;
  PetscInt      *ia, *ja;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(3 * n + 1, &ia, 9 * e->row_start[n], &ja));
  ia[0] = 0;
  for (PetscInt row_node = 0; row_node < n; row_node++) {
    const PetscInt len = e->row_start[row_node + 1] - e->row_start[row_node];
    for (PetscInt r = 0; r < 3; r++) {
      PetscInt *cols           = &ja[9 * e->row_start[row_node] + r * 3 * len];
      ia[3 * row_node + r + 1] = ia[3 * row_node + r] + 3 * len;
      for (PetscInt k = 0; k < len; k++)
        for (PetscInt c = 0; c < 3; c++) cols[3 * k + c] = 3 * e->column[e->row_start[row_node] + k] + c;
    }
  }
  /* A new pattern goes into the same Mats (their nonzero state changes), so a
     solver holding them sees the new pattern. */
  for (PetscInt m = 0; m < 2; m++) {
    Mat *M = m == 0 ? &e->H : &e->H_convex;
    if (!*M) {
      PetscCall(MatCreate(PETSC_COMM_SELF, M));
      PetscCall(MatSetSizes(*M, 3 * n, 3 * n, 3 * n, 3 * n));
      PetscCall(MatSetType(*M, MATSEQAIJ));
      PetscCall(MatSetBlockSize(*M, 3));
    }
    PetscCall(MatSeqAIJSetPreallocationCSR(*M, ia, ja, NULL));
    PetscCall(MatSetOption(*M, MAT_SYMMETRIC, PETSC_TRUE));
    PetscCall(MatSetOption(*M, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
    PetscCall(MatSetOption(*M, MAT_NEW_NONZERO_LOCATION_ERR, PETSC_TRUE));
  }
  PetscCall(PetscFree2(ia, ja));
  PetscFunctionReturn(0);
}

/* Adds every evaluated element's Hessian (or its convex part) into values. */
static PetscErrorCode AddValues(FNEnergy e, const PetscReal *x, PetscBool convex, PetscScalar *values)
{
  FNHessianTarget target;

  PetscFunctionBeginUser;
  target.stride = e->stride;
  target.values = values;
  target.convex = convex;
  for (PetscInt t = 0; t < e->n_terms; t++) {
    target.npe     = e->term[t]->npe;
    target.element = e->term[t]->element;
    target.base    = e->base[t];
    PetscCall(e->term[t]->ops.hessian(e->term[t], x, &target));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Assemble(FNEnergy e, const PetscReal *x, PetscBool convex, Mat M)
{
  PetscScalar *values;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(convex ? event_convex : event_hessian, 0, 0, 0, 0));
  PetscCall(MatSeqAIJGetArrayWrite(M, &values));
  PetscCall(PetscArrayzero(values, 9 * e->row_start[e->n_free]));
  PetscCall(AddValues(e, x, convex, values));
  PetscCall(MatSeqAIJRestoreArrayWrite(M, &values));
  PetscCall(PetscLogEventEnd(convex ? event_convex : event_hessian, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

void FNEnergyScatterFree(FNEnergy e, const PetscScalar *u, PetscReal *x)
{
  for (PetscInt node = 0; node < e->net->n_nodes; node++) {
    const PetscInt d = e->dof[node];
    if (d >= 0)
      for (PetscInt k = 0; k < 3; k++) x[3 * node + k] = u[3 * d + k];
  }
}

void FNEnergyGatherFree(FNEnergy e, const PetscReal *x, PetscScalar *u)
{
  for (PetscInt node = 0; node < e->net->n_nodes; node++) {
    const PetscInt d = e->dof[node];
    if (d >= 0)
      for (PetscInt k = 0; k < 3; k++) u[3 * d + k] = x[3 * node + k];
  }
}

PetscErrorCode FNEnergyLimitStep(FNEnergy e, const PetscReal *x, PetscReal sign, PetscScalar *step, PetscInt *limited)
{
  const PetscInt n = e->net->n_nodes;
  PetscReal     *full, *scale;

  PetscFunctionBeginUser;
  *limited = 0;
  PetscCall(UpdateTerms(e, x));
  PetscCall(PetscMalloc2(3 * n, &full, n, &scale));
  for (PetscInt node = 0; node < n; node++) {
    const PetscInt d = e->dof[node];
    scale[node]      = 1;
    for (PetscInt k = 0; k < 3; k++) full[3 * node + k] = d >= 0 ? sign * step[3 * d + k] : 0;
  }
  for (PetscInt t = 0; t < e->n_terms; t++)
    if (e->term[t]->ops.limit_step) PetscCall(e->term[t]->ops.limit_step(e->term[t], x, full, scale));
  for (PetscInt node = 0; node < n; node++) {
    const PetscInt d = e->dof[node];
    if (d < 0 || scale[node] >= 1 || (step[3 * d] == 0 && step[3 * d + 1] == 0 && step[3 * d + 2] == 0)) continue;
    for (PetscInt k = 0; k < 3; k++) step[3 * d + k] *= scale[node];
    (*limited)++;
  }
  PetscCall(PetscFree2(full, scale));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyEngaging(FNEnergy e, const PetscReal *x, PetscReal sign, const PetscScalar *step, FNEngagements *list)
{
  const PetscInt n = e->net->n_nodes;
  PetscReal     *full;

  PetscFunctionBeginUser;
  list->n = 0;
  PetscCall(UpdateTerms(e, x));
  PetscCall(PetscMalloc1(3 * n, &full));
  for (PetscInt node = 0; node < n; node++) {
    const PetscInt d = e->dof[node];
    for (PetscInt k = 0; k < 3; k++) full[3 * node + k] = d >= 0 ? sign * step[3 * d + k] : 0;
  }
  for (PetscInt t = 0; t < e->n_terms; t++)
    if (e->term[t]->ops.engaging) PetscCall(e->term[t]->ops.engaging(e->term[t], x, full, list));
  PetscCall(PetscFree(full));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyHessianPattern(FNEnergy e, const PetscReal *x, PetscInt *n_values)
{
  PetscFunctionBeginUser;
  PetscCall(UpdateTerms(e, x));
  if (!e->pattern_valid) PetscCall(BuildPattern(e));
  *n_values = 9 * e->row_start[e->n_free];
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyAddHessianValues(FNEnergy e, const PetscReal *x, PetscScalar values[])
{
  PetscFunctionBeginUser;
  PetscCall(UpdateTerms(e, x));
  PetscCheck(e->pattern_valid, PETSC_COMM_SELF, PETSC_ERR_ORDER, "The Hessian pattern is out of date: call FNEnergyHessianPattern() first");
  PetscCall(PetscLogEventBegin(event_hessian, 0, 0, 0, 0));
  PetscCall(AddValues(e, x, PETSC_FALSE, values));
  PetscCall(PetscLogEventEnd(event_hessian, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* The exact Hessian (convex false) or its element-wise convex part; with
   refresh, the terms' elements first brought up to date at x. */
static PetscErrorCode HessianOf(FNEnergy e, const PetscReal *x, PetscBool convex, PetscBool refresh, Mat *M)
{
  PetscFunctionBeginUser;
  if (refresh) PetscCall(UpdateTerms(e, x));
  if (!e->pattern_valid) PetscCall(BuildPattern(e));
  *M = convex ? e->H_convex : e->H;
  PetscCall(Assemble(e, x, convex, *M));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyHessian(FNEnergy e, const PetscReal *x, Mat *H)
{
  PetscFunctionBeginUser;
  PetscCall(HessianOf(e, x, PETSC_FALSE, PETSC_TRUE, H));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyConvexHessian(FNEnergy e, const PetscReal *x, Mat *P)
{
  PetscFunctionBeginUser;
  PetscCall(HessianOf(e, x, PETSC_TRUE, PETSC_TRUE, P));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyConvexHessianAsIs(FNEnergy e, const PetscReal *x, Mat *P)
{
  PetscFunctionBeginUser;
  PetscCall(HessianOf(e, x, PETSC_TRUE, PETSC_FALSE, P));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyHessianOfElements(FNEnergy e, const PetscReal *x, PetscBool convex, PetscInt *const subset[], const PetscInt n_subset[], Mat M)
{
  const PetscInt *region[FN_MAX_TERMS];
  PetscInt        n_region[FN_MAX_TERMS];
  PetscErrorCode  ierr;

  PetscFunctionBeginUser;
  PetscCheck(e->pattern_valid, PETSC_COMM_SELF, PETSC_ERR_ORDER, "The Hessian pattern is out of date: assemble the Hessian first");
  /* The region's subsets (a local relaxation's) stand aside meanwhile. */
  for (PetscInt t = 0; t < e->n_terms; t++) {
    region[t]            = e->term[t]->subset;
    n_region[t]          = e->term[t]->n_subset;
    e->term[t]->subset   = subset[t];
    e->term[t]->n_subset = n_subset[t];
  }
  ierr = Assemble(e, x, convex, M);
  for (PetscInt t = 0; t < e->n_terms; t++) {
    e->term[t]->subset   = region[t];
    e->term[t]->n_subset = n_region[t];
  }
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyView(FNEnergy e, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  for (PetscInt t = 0; t < e->n_terms; t++) PetscCall(e->term[t]->ops.view(e->term[t], viewer));
  PetscFunctionReturn(0);
}

PetscInt FNEnergyTermIndex(FNEnergy e, const char name[])
{
  for (PetscInt t = 0; t < e->n_terms; t++)
    if (!strcmp(e->term[t]->name, name)) return t;
  return -1;
}
