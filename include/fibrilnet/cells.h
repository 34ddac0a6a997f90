/* A uniform cell list over an axis-aligned region, for neighbour searches
   whose cost is linear in the number of points. Points outside the region fall
   into its edge cells, so the search stays correct for any positions. */
#pragma once
#include <petsc.h>

typedef struct {
  PetscReal lo[3], cell; /* region origin and cell edge */
  PetscInt  n[3];        /* cells per axis */
  PetscInt *head;        /* first point in each cell, -1 if empty */
  PetscInt *next;        /* next point in the same cell, -1 at the end */
  PetscInt  capacity;    /* points that next[] can hold */
} FNCells;

PetscErrorCode FNCellsCreate(const PetscReal lo[3], const PetscReal hi[3], PetscReal cell, PetscInt capacity, FNCells *cells);
PetscErrorCode FNCellsDestroy(FNCells *cells);
PetscInt       FNCellsIndex(const FNCells *cells, const PetscReal p[3]);
void           FNCellsCoordinates(const FNCells *cells, const PetscReal p[3], PetscInt c[3]);
void           FNCellsInsert(FNCells *cells, PetscInt point, const PetscReal p[3]);
/* Bounds of the 3x3x3 block of cells around point p, clipped to the grid. */
void FNCellsNeighbourRange(const FNCells *cells, const PetscReal p[3], PetscInt lo[3], PetscInt hi[3]);
/* Bounds of the 2x2x2 block of cells that holds every point within half a
   cell of p: fewer cells to visit when the search radius is at most cell/2. */
void FNCellsNearestBlock(const FNCells *cells, const PetscReal p[3], PetscInt lo[3], PetscInt hi[3]);

/* A growing list of index pairs, as neighbour searches produce them. */
typedef struct {
  PetscInt  n, capacity;
  PetscInt *pair; /* 2 per pair */
} FNPairList;

PetscErrorCode FNPairListAppend(FNPairList *list, PetscInt p, PetscInt q);
