/* The energy's internals shared by solve/energy.c (assembly) and
   solve/energystate.c (what a checkpoint keeps of it). */
#pragma once
#include "fibrilnet.h"

/* Node rows (CSR over free nodes, columns sorted, the diagonal included):
   every free node with itself, with each free node it shares an element
   with (every term's, or with bonded_only only the terms whose elements
   never change), with the nodes of old rows (old_start, old_column; may be
   NULL) and with the n_pairs node pairs (i, j) of pairs, both ways.
   Allocated with PetscMalloc2 (PetscFree2 them). */
PetscErrorCode FNEnergyBuildRows(FNEnergy e, PetscBool bonded_only, const PetscInt *old_start, const PetscInt *old_column, PetscInt n_pairs, const PetscInt *pairs, PetscInt **start, PetscInt **column);
/* The element offsets (redone whenever the elements change), and with them
   the node rows. */
PetscErrorCode FNEnergyFreeOffsets(FNEnergy e);
PetscErrorCode FNEnergyFreeRows(FNEnergy e);
/* Each element block's offset in the value arrays; *complete is false when
   the rows miss a block. */
PetscErrorCode FNEnergyComputeOffsets(FNEnergy e, PetscBool *complete);
/* The node rows as the Mats' pattern (their nonzero state changes). */
PetscErrorCode FNEnergyPatternIntoMats(FNEnergy e);
/* Frees the kept copy of the elements. */
PetscErrorCode FNEnergyFreeKept(FNEnergy e);
