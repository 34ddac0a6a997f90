#include "fibrilnet.h"

PetscErrorCode FNCellsCreate(const PetscReal lo[3], const PetscReal hi[3], PetscReal cell, PetscInt capacity, FNCells *cells)
{
  PetscInt total = 1;

  PetscFunctionBeginUser;
  PetscCheck(cell > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Cell size %g must be positive", (double)cell);
  cells->cell = cell;
  for (PetscInt k = 0; k < 3; k++) {
    const PetscReal extent = PetscMax(hi[k] - lo[k], cell);
    cells->lo[k]           = lo[k];
    /* Cap the grid so a huge region of sparse points cannot exhaust memory. */
    cells->n[k] = PetscMin((PetscInt)PetscFloorReal(extent / cell) + 1, 1024);
    total *= cells->n[k];
  }
  cells->capacity = capacity;
  PetscCall(PetscMalloc2(total, &cells->head, capacity, &cells->next));
  for (PetscInt c = 0; c < total; c++) cells->head[c] = -1;
  PetscFunctionReturn(0);
}

PetscErrorCode FNCellsDestroy(FNCells *cells)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree2(cells->head, cells->next));
  PetscFunctionReturn(0);
}

void FNCellsCoordinates(const FNCells *cells, const PetscReal p[3], PetscInt c[3])
{
  for (PetscInt k = 0; k < 3; k++) {
    PetscReal s = PetscFloorReal((p[k] - cells->lo[k]) / cells->cell);
    c[k]        = s < 0 ? 0 : (s >= cells->n[k] ? cells->n[k] - 1 : (PetscInt)s);
  }
}

PetscInt FNCellsIndex(const FNCells *cells, const PetscReal p[3])
{
  PetscInt c[3];

  FNCellsCoordinates(cells, p, c);
  return (c[2] * cells->n[1] + c[1]) * cells->n[0] + c[0];
}

void FNCellsInsert(FNCells *cells, PetscInt point, const PetscReal p[3])
{
  const PetscInt c = FNCellsIndex(cells, p);

  cells->next[point] = cells->head[c];
  cells->head[c]     = point;
}

void FNCellsNeighbourRange(const FNCells *cells, const PetscReal p[3], PetscInt lo[3], PetscInt hi[3])
{
  PetscInt c[3];

  FNCellsCoordinates(cells, p, c);
  for (PetscInt k = 0; k < 3; k++) {
    lo[k] = PetscMax(c[k] - 1, 0);
    hi[k] = PetscMin(c[k] + 1, cells->n[k] - 1);
  }
}

void FNCellsNearestBlock(const FNCells *cells, const PetscReal p[3], PetscInt lo[3], PetscInt hi[3])
{
  for (PetscInt k = 0; k < 3; k++) {
    const PetscReal s = (p[k] - cells->lo[k]) / cells->cell;
    const PetscInt  c = (PetscInt)PetscFloorReal(s);
    /* In the lower half of its cell, p's half-cell neighbourhood reaches the cell below; else the one above. */
    const PetscInt first = s - c < 0.5 ? c - 1 : c;
    lo[k]                = PetscMin(PetscMax(first, 0), cells->n[k] - 1);
    hi[k]                = PetscMin(PetscMax(first + 1, 0), cells->n[k] - 1);
  }
}

PetscErrorCode FNPairListAppend(FNPairList *list, PetscInt p, PetscInt q)
{
  PetscFunctionBeginUser;
  if (list->n == list->capacity) {
    PetscInt *grown;
    list->capacity = PetscMax(2 * list->capacity, 1024);
    PetscCall(PetscMalloc1(2 * list->capacity, &grown));
    PetscCall(PetscArraycpy(grown, list->pair, 2 * list->n));
    PetscCall(PetscFree(list->pair));
    list->pair = grown;
  }
  list->pair[2 * list->n]     = p;
  list->pair[2 * list->n + 1] = q;
  list->n++;
  PetscFunctionReturn(0);
}
