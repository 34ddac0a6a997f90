/* What a checkpoint keeps of the energy beyond the network: the Hessian's
   pattern (grown since the start, so a function of the run's history), the
   state of terms whose elements change (the contact list), and a kept copy
   of the elements the solver's factor was computed from (FNEnergyKeep), so
   that a resumed run computes that factor again bit for bit. The records
   are compact: the pattern as its blocks beyond the bonded elements', the
   kept copy as its differences from the elements of now. */
#include "fibrilnet.h"
#include "energyimpl.h"

/* The broken flags, one array per kind (segments, links, bends), their
   lengths, and the kept copy's. */
static void BrokenFlags(FNEnergy e, PetscBool *flags[3], PetscBool *kept[3], PetscInt n[3])
{
  const FNNetwork net = e->net;

  flags[0] = net->segment_broken;
  flags[1] = net->link_broken;
  flags[2] = net->bend_broken;
  kept[0]  = e->kept.segment_broken;
  kept[1]  = e->kept.link_broken;
  kept[2]  = e->kept.bend_broken;
  n[0]     = net->n_segments;
  n[1]     = net->n_links;
  n[2]     = net->n_bends;
}

PetscErrorCode FNEnergyFreeKept(FNEnergy e)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(e->kept.row_start, e->kept.column));
  PetscCall(PetscFree3(e->kept.segment_broken, e->kept.link_broken, e->kept.bend_broken));
  for (PetscInt t = 0; t < e->n_terms; t++) PetscCall(PetscFree(e->kept.element[t]));
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyKeep(FNEnergy e)
{
  const PetscInt n = e->n_free, n_columns = e->row_start[n];
  PetscBool     *flags[3], *kept[3];
  PetscInt       count[3];

  PetscFunctionBeginUser;
  if (!e->kept.segment_broken) PetscCall(PetscMalloc3(PetscMax(e->net->n_segments, 1), &e->kept.segment_broken, PetscMax(e->net->n_links, 1), &e->kept.link_broken, PetscMax(e->net->n_bends, 1), &e->kept.bend_broken));
  if (!e->kept.row_start || e->kept.capacity < n_columns) {
    PetscCall(PetscFree2(e->kept.row_start, e->kept.column));
    e->kept.capacity = PetscMax(n_columns, 5 * (e->kept.capacity / 4));
    PetscCall(PetscMalloc2(n + 1, &e->kept.row_start, e->kept.capacity, &e->kept.column));
  }
  PetscCall(PetscArraycpy(e->kept.row_start, e->row_start, n + 1));
  PetscCall(PetscArraycpy(e->kept.column, e->column, n_columns));
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm   term = e->term[t];
    const PetscInt size = term->n_elements * term->npe;
    if (!term->n_state) continue;
    if (e->kept.element_capacity[t] < size || !e->kept.element[t]) {
      PetscCall(PetscFree(e->kept.element[t]));
      e->kept.element_capacity[t] = PetscMax(PetscMax(size, 5 * (e->kept.element_capacity[t] / 4)), 1);
      PetscCall(PetscMalloc1(e->kept.element_capacity[t], &e->kept.element[t]));
    }
    PetscCall(PetscArraycpy(e->kept.element[t], term->element, size));
    e->kept.n_elements[t] = term->n_elements;
  }
  BrokenFlags(e, flags, kept, count);
  for (PetscInt k = 0; k < 3; k++) PetscCall(PetscArraycpy(kept[k], flags[k], count[k]));
  PetscFunctionReturn(0);
}

/* Whether two sets of node rows are the same. */
static PetscBool SameRows(PetscInt n, const PetscInt *a_start, const PetscInt *a_column, const PetscInt *b_start, const PetscInt *b_column)
{
  PetscBool same;

  if (PetscArraycmp(a_start, b_start, n + 1, &same) || !same) return PETSC_FALSE;
  if (PetscArraycmp(a_column, b_column, a_start[n], &same)) return PETSC_FALSE;
  return same;
}

PetscErrorCode FNEnergySwapKept(FNEnergy e)
{
  const PetscInt n = e->n_free;
  PetscBool     *flags[3], *kept[3], same_rows, complete;
  PetscInt       count[3];

  PetscFunctionBeginUser;
  PetscCheck(e->kept.row_start, PETSC_COMM_SELF, PETSC_ERR_ORDER, "No elements were kept");
  BrokenFlags(e, flags, kept, count);
  for (PetscInt k = 0; k < 3; k++)
    for (PetscInt i = 0; i < count[k]; i++) {
      const PetscBool b = flags[k][i];
      flags[k][i]       = kept[k][i];
      kept[k][i]        = b;
    }
  for (PetscInt t = 0; t < e->n_terms; t++) {
    FNTerm    term    = e->term[t];
    PetscInt *element = term->element, n_elements = term->n_elements;
    if (!term->n_state) continue;
    term->element               = e->kept.element[t];
    term->n_elements            = e->kept.n_elements[t];
    e->kept.element[t]          = element;
    e->kept.n_elements[t]       = n_elements;
    e->kept.element_capacity[t] = n_elements * term->npe;
    e->offsets_stale[t]         = PETSC_TRUE;
  }
  same_rows = SameRows(n, e->row_start, e->column, e->kept.row_start, e->kept.column);
  {
    PetscInt *start = e->row_start, *column = e->column;
    e->row_start      = e->kept.row_start;
    e->column         = e->kept.column;
    e->kept.row_start = start;
    e->kept.column    = column;
    e->kept.capacity  = start[n];
  }
  if (!same_rows) {
    PetscCall(FNEnergyFreeOffsets(e)); /* the strides follow the rows */
    PetscCall(FNEnergyPatternIntoMats(e));
  }
  /* The rows in place hold every block of the elements in place, or grow
     at the next Hessian, as they would have before the swap. */
  PetscCall(FNEnergyComputeOffsets(e, &complete));
  e->pattern_valid = complete;
  PetscFunctionReturn(0);
}

/* The node pairs (i < j) of rows a missing from rows b, into a new array
   (PetscFree it; 2 per pair); b must lie within a. */
static PetscErrorCode RowsMinus(PetscInt n, const PetscInt *a_start, const PetscInt *a_column, const PetscInt *b_start, const PetscInt *b_column, PetscInt *n_pairs, PetscInt **pairs)
{
  PetscFunctionBeginUser;
  *pairs = NULL;
  for (PetscInt pass = 0; pass < 2; pass++) {
    *n_pairs = 0;
    for (PetscInt i = 0; i < n; i++) {
      PetscInt kb = b_start[i];
      for (PetscInt ka = a_start[i]; ka < a_start[i + 1]; ka++) {
        const PetscInt j = a_column[ka];
        if (kb < b_start[i + 1] && b_column[kb] == j) {
          kb++;
          continue;
        }
        PetscCheck(kb == b_start[i + 1] || b_column[kb] > j, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Node rows that should lie within others do not (row %" PetscInt_FMT ")", i);
        if (j <= i) continue;
        if (pass) {
          (*pairs)[2 * *n_pairs]     = i;
          (*pairs)[2 * *n_pairs + 1] = j;
        }
        (*n_pairs)++;
      }
      PetscCheck(kb == b_start[i + 1], PETSC_COMM_SELF, PETSC_ERR_PLIB, "Node rows that should lie within others do not (row %" PetscInt_FMT ")", i);
    }
    if (!pass) PetscCall(PetscMalloc1(2 * *n_pairs + 1, pairs));
  }
  PetscFunctionReturn(0);
}

static int CompareInt(const void *a, const void *b)
{
  const PetscInt x = *(const PetscInt *)a, y = *(const PetscInt *)b;
  return x < y ? -1 : x > y;
}

/* The kept rows: the rows of now without the n node pairs of pairs (both
   ways), each of which must be in them. */
static PetscErrorCode KeptRowsWithout(FNEnergy e, const char path[], PetscInt n_pairs, const PetscInt *pairs)
{
  const PetscInt n     = e->n_free;
  PetscInt       total = 0;
  PetscBool     *removed;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(e->kept.row_start[n] + 1, &removed));
  for (PetscInt p = 0; p < 2 * n_pairs; p++) {
    const PetscInt  i = pairs[p], j = pairs[p ^ 1];
    const PetscInt *row = &e->kept.column[e->kept.row_start[i]];
    const PetscInt *hit = (const PetscInt *)bsearch(&j, row, (size_t)(e->kept.row_start[i + 1] - e->kept.row_start[i]), sizeof(PetscInt), CompareInt);
    if (!hit || removed[hit - e->kept.column]) {
      PetscCall(PetscFree(removed));
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"kept_rows_less\" removes a block the pattern does not hold (entry %" PetscInt_FMT ")", path, p / 2);
    }
    removed[hit - e->kept.column] = PETSC_TRUE;
  }
  for (PetscInt i = 0; i < n; i++) {
    const PetscInt first = total;
    for (PetscInt k = e->kept.row_start[i]; k < e->kept.row_start[i + 1]; k++)
      if (!removed[k]) e->kept.column[total++] = e->kept.column[k];
    e->kept.row_start[i] = first;
  }
  e->kept.row_start[n] = total;
  PetscCall(PetscFree(removed));
  PetscFunctionReturn(0);
}

/* Lexicographic order of npe-tuples. */
static int CompareTuple(const PetscInt *a, const PetscInt *b, PetscInt npe)
{
  for (PetscInt k = 0; k < npe; k++)
    if (a[k] != b[k]) return a[k] < b[k] ? -1 : 1;
  return 0;
}

/* The elements of a (sorted, n_a of npe nodes) not in b (sorted), into a
   new array (PetscFree it). */
static PetscErrorCode TuplesMinus(PetscInt npe, PetscInt n_a, const PetscInt *a, PetscInt n_b, const PetscInt *b, PetscInt *n_out, PetscInt **out)
{
  PetscInt kb = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(npe * n_a + 1, out));
  *n_out = 0;
  for (PetscInt ka = 0; ka < n_a; ka++) {
    int c = 1;
    PetscCheck(ka == 0 || CompareTuple(&a[npe * (ka - 1)], &a[npe * ka], npe) < 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "A term's changing elements are not in increasing order");
    while (kb < n_b && (c = CompareTuple(&b[npe * kb], &a[npe * ka], npe)) < 0) kb++;
    if (kb < n_b && c == 0) continue;
    PetscCall(PetscArraycpy(&(*out)[npe * (*n_out)++], &a[npe * ka], npe));
  }
  PetscFunctionReturn(0);
}

/* The kept elements of term t: those of now without lost, with gained
   (each sorted, lost within now, gained apart from it), in order. */
static PetscErrorCode KeptElements(FNEnergy e, PetscInt t, const char path[], PetscInt n_lost, const PetscInt *lost, PetscInt n_gained, const PetscInt *gained)
{
  const FNTerm   term = e->term[t];
  const PetscInt npe = term->npe, n = term->n_elements - n_lost + n_gained;
  PetscInt       kl = 0, kg = 0, kept = 0;

  PetscFunctionBeginUser;
  PetscCheck(n >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the kept %s elements lose more than there are", path, term->name);
  PetscCall(PetscFree(e->kept.element[t]));
  PetscCall(PetscMalloc1(npe * n + 1, &e->kept.element[t]));
  e->kept.element_capacity[t] = npe * n + 1;
  for (PetscInt k = 0; k <= term->n_elements; k++) {
    const PetscInt *now = k < term->n_elements ? &term->element[npe * k] : NULL;
    while (kg < n_gained && (!now || CompareTuple(&gained[npe * kg], now, npe) < 0)) {
      PetscCheck(kept < n, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the kept %s elements do not add up", path, term->name);
      PetscCall(PetscArraycpy(&e->kept.element[t][npe * kept++], &gained[npe * kg++], npe));
    }
    if (!now) break;
    PetscCheck(kg == n_gained || CompareTuple(&gained[npe * kg], now, npe) != 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: a kept %s element is gained twice", path, term->name);
    if (kl < n_lost && CompareTuple(&lost[npe * kl], now, npe) == 0) {
      kl++;
      continue;
    }
    PetscCheck(kept < n, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the kept %s elements do not add up", path, term->name);
    PetscCall(PetscArraycpy(&e->kept.element[t][npe * kept++], now, npe));
  }
  PetscCheck(kl == n_lost && kg == n_gained && kept == n, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the kept %s elements do not match these (the sections are damaged)", path, term->name);
  e->kept.n_elements[t] = n;
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergySave(FNEnergy e, FILE *f)
{
  const PetscInt  n = e->n_free;
  PetscInt       *start, *column, *pairs, n_pairs, n_extra, n_changed = 0, count[3], n_differ = 0, *differ = NULL;
  PetscBool      *flags[3], *kept[3];
  const PetscBool have_kept = (PetscBool)(e->kept.row_start != NULL);

  PetscFunctionBeginUser;
  /* The pattern: the bonded elements' rows are the network's; only the
     blocks beyond them (the contacts met so far) are written. */
  PetscCall(FNEnergyBuildRows(e, PETSC_TRUE, NULL, NULL, 0, NULL, &start, &column));
  PetscCall(RowsMinus(n, e->row_start, e->column, start, column, &n_pairs, &pairs));
  PetscCall(PetscFree2(start, column));
  PetscCall(FNRecordWrite(f, "pattern_extra", 2 * sizeof(PetscInt), n_pairs, pairs));
  PetscCall(PetscFree(pairs));
  n_extra = n_pairs;
  for (PetscInt t = 0; t < e->n_terms; t++) {
    PetscReal *state;
    if (!e->term[t]->n_state) continue;
    PetscCall(PetscMalloc1(e->term[t]->n_state, &state));
    PetscCall(e->term[t]->ops.get_state(e->term[t], state));
    PetscCall(FNRecordWrite(f, "term_state", sizeof(PetscReal), e->term[t]->n_state, state));
    PetscCall(PetscFree(state));
  }
  /* The kept copy as its differences from now: the blocks the pattern has
     gained since, each changing term's elements gained and lost since, the
     broken flags that differ. */
  n_pairs = 0;
  pairs   = NULL;
  if (have_kept) PetscCall(RowsMinus(n, e->row_start, e->column, e->kept.row_start, e->kept.column, &n_pairs, &pairs));
  PetscCall(FNRecordWrite(f, "kept_rows_less", 2 * sizeof(PetscInt), n_pairs, pairs));
  PetscCall(PetscFree(pairs));
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm term     = e->term[t];
    PetscInt     n_gained = 0, n_lost = 0, *gained = NULL, *lost = NULL;
    if (!term->n_state) continue;
    if (have_kept) {
      PetscCall(TuplesMinus(term->npe, e->kept.n_elements[t], e->kept.element[t], term->n_elements, term->element, &n_gained, &gained));
      PetscCall(TuplesMinus(term->npe, term->n_elements, term->element, e->kept.n_elements[t], e->kept.element[t], &n_lost, &lost));
    }
    n_changed += n_gained + n_lost;
    PetscCall(FNRecordWrite(f, "kept_gained", term->npe * sizeof(PetscInt), n_gained, gained));
    PetscCall(FNRecordWrite(f, "kept_lost", term->npe * sizeof(PetscInt), n_lost, lost));
    PetscCall(PetscFree(gained));
    PetscCall(PetscFree(lost));
  }
  BrokenFlags(e, flags, kept, count);
  for (PetscInt pass = 0; pass < 2 && have_kept; pass++) {
    n_differ = 0;
    for (PetscInt k = 0; k < 3; k++)
      for (PetscInt i = 0; i < count[k]; i++)
        if (flags[k][i] != kept[k][i]) {
          if (pass) {
            differ[2 * n_differ]     = k;
            differ[2 * n_differ + 1] = i;
          }
          n_differ++;
        }
    if (!pass) PetscCall(PetscMalloc1(2 * n_differ + 1, &differ));
  }
  PetscCall(FNRecordWrite(f, "kept_broken", 2 * sizeof(PetscInt), n_differ, differ));
  PetscCall(PetscFree(differ));
  PetscCall(PetscInfo(NULL, "Saved the energy: %" PetscInt_FMT " pattern blocks beyond the bonded ones; the factor's elements differ from now in %" PetscInt_FMT " blocks, %" PetscInt_FMT " contacts, %" PetscInt_FMT " broken flags\n", n_extra,
                      n_pairs, n_changed, n_differ));
  PetscFunctionReturn(0);
}

/* Node pairs (i, j) of record tag, each two distinct free nodes. */
static PetscErrorCode ReadPairs(FILE *f, const char path[], const char tag[], PetscInt n, PetscInt max, PetscInt *n_pairs, PetscInt **pairs)
{
  PetscFunctionBeginUser;
  PetscCall(FNRecordReadAlloc(f, path, tag, 2 * sizeof(PetscInt), max, n_pairs, pairs));
  for (PetscInt p = 0; p < *n_pairs; p++) {
    const PetscInt i = (*pairs)[2 * p], j = (*pairs)[2 * p + 1];
    if (i >= 0 && i < n && j >= 0 && j < n && i != j) continue;
    PetscCall(PetscFree(*pairs));
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"%s\" names no node pair of this network at entry %" PetscInt_FMT, path, tag, p);
  }
  PetscFunctionReturn(0);
}

/* Elements of record tag for term: npe nodes each, of this network, in
   increasing order. */
static PetscErrorCode ReadTuples(FILE *f, const char path[], const char tag[], FNTerm term, PetscInt *n, PetscInt **tuples)
{
  const PetscInt npe = term->npe;

  PetscFunctionBeginUser;
  PetscCall(FNRecordReadAlloc(f, path, tag, npe * sizeof(PetscInt), PETSC_MAX_INT / (2 * npe), n, tuples));
  for (PetscInt k = 0; k < *n; k++) {
    PetscBool fine = (PetscBool)(k == 0 || CompareTuple(&(*tuples)[npe * (k - 1)], &(*tuples)[npe * k], npe) < 0);
    for (PetscInt a = 0; a < npe; a++) fine = (PetscBool)(fine && (*tuples)[npe * k + a] >= 0 && (*tuples)[npe * k + a] < term->net->n_nodes);
    if (fine) continue;
    PetscCall(PetscFree(*tuples));
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"%s\" of term %s names no element of this network, or not in order, at entry %" PetscInt_FMT, path, tag, term->name, k);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNEnergyLoad(FNEnergy e, FILE *f, const char path[])
{
  const PetscInt n = e->n_free;
  PetscInt      *pairs, n_pairs, count[3], *differ, n_differ;
  PetscBool     *flags[3], *kept[3], complete;

  PetscFunctionBeginUser;
  /* The changing terms' elements from their state, then the pattern: the
     bonded elements' rows with the blocks beyond them. Where the rows miss
     a block of the elements (the contact list changed after the last
     Hessian), they grow at the next one, as in the run that saved them. */
  PetscCall(ReadPairs(f, path, "pattern_extra", n, PETSC_MAX_INT / 4, &n_pairs, &pairs));
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm term = e->term[t];
    PetscReal   *state;
    PetscInt     n_state;
    if (!term->n_state) continue;
    PetscCall(FNRecordReadAlloc(f, path, "term_state", sizeof(PetscReal), term->n_state, &n_state, &state));
    PetscCheck(n_state == term->n_state, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the state of term %s has %" PetscInt_FMT " entries, expected %" PetscInt_FMT, path, term->name, n_state, term->n_state);
    for (PetscInt i = 0; i < n_state; i++) PetscCheck(!PetscIsInfOrNanReal(state[i]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: the state of term %s holds %g at entry %" PetscInt_FMT, path, term->name, (double)state[i], i);
    PetscCall(term->ops.set_state(term, state));
    PetscCall(PetscFree(state));
  }
  PetscCall(FNEnergyFreeRows(e));
  PetscCall(FNEnergyBuildRows(e, PETSC_TRUE, NULL, NULL, n_pairs, pairs, &e->row_start, &e->column));
  PetscCall(PetscFree(pairs));
  PetscCall(FNEnergyPatternIntoMats(e));
  PetscCall(FNEnergyComputeOffsets(e, &complete));
  e->pattern_valid = complete;

  /* The kept copy: the elements of now but where the records differ. */
  PetscCall(FNEnergyKeep(e));
  PetscCall(ReadPairs(f, path, "kept_rows_less", n, e->row_start[n] / 2, &n_pairs, &pairs));
  PetscCall(KeptRowsWithout(e, path, n_pairs, pairs));
  PetscCall(PetscFree(pairs));
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm term = e->term[t];
    PetscInt     n_gained, n_lost, *gained, *lost;
    if (!term->n_state) continue;
    PetscCall(ReadTuples(f, path, "kept_gained", term, &n_gained, &gained));
    PetscCall(ReadTuples(f, path, "kept_lost", term, &n_lost, &lost));
    PetscCall(KeptElements(e, t, path, n_lost, lost, n_gained, gained));
    PetscCall(PetscFree(gained));
    PetscCall(PetscFree(lost));
  }
  BrokenFlags(e, flags, kept, count);
  PetscCall(FNRecordReadAlloc(f, path, "kept_broken", 2 * sizeof(PetscInt), count[0] + count[1] + count[2], &n_differ, &differ));
  for (PetscInt d = 0; d < n_differ; d++) {
    const PetscInt k = differ[2 * d], i = differ[2 * d + 1];
    if (k < 0 || k > 2 || i < 0 || i >= count[k]) {
      PetscCall(PetscFree(differ));
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"kept_broken\" names no element of this network at entry %" PetscInt_FMT, path, d);
    }
    kept[k][i] = (PetscBool)!flags[k][i];
  }
  PetscCall(PetscFree(differ));
  PetscFunctionReturn(0);
}
