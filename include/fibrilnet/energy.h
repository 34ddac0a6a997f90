/* The network's total energy: the selected terms, assembled into a gradient
   over all nodes and a Hessian over the free (not prescribed) nodes, as a
   SeqAIJ matrix with 3x3 blocks whose pattern is built once per element set
   and filled without any search or malloc. */
#pragma once
#include <petsc.h>
#include "fibrilnet/terms.h"

#define FN_MAX_TERMS 8

typedef struct {
  FNNetwork net;
  PetscInt  n_terms;
  FNTerm    term[FN_MAX_TERMS];

  PetscInt *dof; /* per node: its free-node index, -1 when prescribed */
  PetscInt  n_free;

  /* Hessian pattern over free nodes (node-level CSR, columns sorted). */
  PetscBool pattern_valid;
  PetscInt *row_start, *column;
  PetscInt *stride; /* per node: 3 * its row length */
  PetscInt *base[FN_MAX_TERMS];
  Mat       H, H_convex;    /* the Hessian and its element-wise convex part */
  PetscInt  pattern_builds; /* how often the pattern was (re)built */
} FNEnergy_s;
typedef FNEnergy_s *FNEnergy;

/* Terms chosen by -terms (default: all registered), each reading its options. */
PetscErrorCode FNEnergyCreate(FNNetwork net, FNEnergy *energy);
PetscErrorCode FNEnergyDestroy(FNEnergy *energy);
/* Marks nodes prescribed (PETSC_TRUE) or free; all are free after create. */
PetscErrorCode FNEnergySetPrescribed(FNEnergy energy, const PetscBool *prescribed);
/* term_energy[] (may be NULL) gets each term's energy, *total their sum;
   gradient (3 per node, may be NULL) is overwritten. */
PetscErrorCode FNEnergyEvaluate(FNEnergy energy, const PetscReal *x, PetscReal term_energy[], PetscReal *total, PetscReal *gradient);
/* The Hessian over free nodes at x. The Mat belongs to energy and keeps its
   identity until the prescribed nodes change; when the elements change (the
   repulsion's pair list), its nonzero pattern, and so its nonzero state, does. */
PetscErrorCode FNEnergyHessian(FNEnergy energy, const PetscReal *x, Mat *H);
/* The same pattern filled with each element's positive semidefinite part:
   positive semidefinite, and definite where every free node is held. */
PetscErrorCode FNEnergyConvexHessian(FNEnergy energy, const PetscReal *x, Mat *P);
PetscErrorCode FNEnergyView(FNEnergy energy, PetscViewer viewer);
/* Index in energy->term[] of the term called name, -1 when -terms left it out. */
PetscInt FNEnergyTermIndex(FNEnergy energy, const char name[]);
