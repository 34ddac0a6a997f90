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
  PetscBool offsets_stale[FN_MAX_TERMS]; /* base[t] not computed for term t's current elements */
  Mat       H, H_convex;                 /* the Hessian and its element-wise convex part */
  PetscInt  pattern_builds;              /* how often the pattern was (re)built */

  /* The elements as FNEnergyKeep() found them (those the solver's factor was
     computed from): node rows, the elements of each term whose elements
     change (the contact list), the broken flags. */
  struct {
    PetscInt  *row_start, *column, capacity; /* capacity: of column */
    PetscInt  *element[FN_MAX_TERMS], n_elements[FN_MAX_TERMS], element_capacity[FN_MAX_TERMS];
    PetscBool *segment_broken, *link_broken, *bend_broken;
  } kept;

  /* A region (FNEnergySetRegion()): per node whether it is in it, and per
     term the elements that touch it. */
  PetscBool *in_region;
  PetscInt  *subset[FN_MAX_TERMS];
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
/* The fraction of the elastic energy carried by fibrils, from each term's
   energy (term_energy[] as FNEnergyEvaluate gives it): the fibril terms'
   over the fibril and link terms' (contacts left out); 0 when there is no
   elastic energy. */
PetscReal FNEnergyFibrilFraction(FNEnergy energy, const PetscReal term_energy[]);
/* The Hessian over free nodes at x. The Mat belongs to energy and keeps its
   identity until the prescribed nodes change; when the elements change (the
   repulsion's pair list), its nonzero pattern, and so its nonzero state, does. */
PetscErrorCode FNEnergyHessian(FNEnergy energy, const PetscReal *x, Mat *H);
/* The same pattern filled with each element's positive semidefinite part:
   positive semidefinite, and definite where every free node is held. */
PetscErrorCode FNEnergyConvexHessian(FNEnergy energy, const PetscReal *x, Mat *P);
/* The same over the elements and pattern as they are, the contact list not
   refreshed at x (between FNEnergySwapKept() calls: the kept elements). */
PetscErrorCode FNEnergyConvexHessianAsIs(FNEnergy energy, const PetscReal *x, Mat *P);
/* The Hessian (convex false) or its convex part of some elements only: per
   term t the n_subset[t] elements subset[t], at x and as the elements are
   (not refreshed), into M, the energy's own matrix or a SeqAIJ with its
   pattern (MatDuplicate()); the pattern must be current
   (FNEnergyHessianPattern()). The ranks that share a network each
   assemble their own elements this way (solve/distributed.c). */
PetscErrorCode FNEnergyHessianOfElements(FNEnergy energy, const PetscReal *x, PetscBool convex, PetscInt *const subset[], const PetscInt n_subset[], Mat M);
/* Keeps a copy of the elements as they are now (node rows, the terms'
   state, the broken flags): the solver keeps those its factor was computed
   from, to compute it again on resuming. */
PetscErrorCode FNEnergyKeep(FNEnergy energy);
/* Exchanges the elements and the kept copy; called twice, back as before.
   The Mats take the rows installed (their pattern changes only where the
   rows differ). */
PetscErrorCode FNEnergySwapKept(FNEnergy energy);
/* The energy's state beyond the network as checkpoint records (util.h):
   the Hessian's pattern (grown since the start, so a function of the run's
   history), the terms' own (the contact list) and the kept copy (where it
   differs); read back into an energy created from the same network and
   options, after what is broken. */
PetscErrorCode FNEnergySave(FNEnergy energy, FILE *f);
PetscErrorCode FNEnergyLoad(FNEnergy energy, FILE *f, const char path[]);
/* Restricts every evaluation (energy, gradient, Hessian) to the elements
   that touch the n given free nodes (free-node indices), until called with
   n = 0. Energy differences under moves of those nodes alone are then the
   total's, at the cost of the region. */
PetscErrorCode FNEnergySetRegion(FNEnergy energy, PetscInt n, const PetscInt free_nodes[]);
/* The free nodes' unknowns u (3 per free node) into the full positions x
   (3 per node; the prescribed nodes' entries are left alone), and back. */
void FNEnergyScatterFree(FNEnergy energy, const PetscScalar *u, PetscReal *x);
void FNEnergyGatherFree(FNEnergy energy, const PetscReal *x, PetscScalar *u);
/* Scales down, node by node, a step over the free nodes (3 per free node;
   the move is sign * step) where a term's limit_step says it runs into
   what the quadratic model does not see (contacts out of range at x);
   *limited counts the nodes scaled. */
PetscErrorCode FNEnergyLimitStep(FNEnergy energy, const PetscReal *x, PetscReal sign, PetscScalar *step, PetscInt *limited);
/* The Hessian pattern at x, built if the elements changed, and its number of
   values (the node rows, row_start and column, are then current). */
PetscErrorCode FNEnergyHessianPattern(FNEnergy energy, const PetscReal *x, PetscInt *n_values);
/* Adds the exact Hessian of the evaluated elements into values[], laid out
   as that pattern: free node i's three rows hold 3 values per node of its
   row, 9 (row_start[i+1] - row_start[i]) values from 9 row_start[i] on.
   Nothing is zeroed; the pattern must be current at x. */
PetscErrorCode FNEnergyAddHessianValues(FNEnergy energy, const PetscReal *x, PetscScalar values[]);
PetscErrorCode FNEnergyView(FNEnergy energy, PetscViewer viewer);
/* The contacts a step over the free nodes (3 per free node; the move is
   sign * step) from x would engage that the Newton model at x misses
   (FNTermOps.engaging), into list (emptied first); node indices are
   network nodes. */
PetscErrorCode FNEnergyEngaging(FNEnergy energy, const PetscReal *x, PetscReal sign, const PetscScalar *step, FNEngagements *list);
/* Index in energy->term[] of the term called name, -1 when -terms left it out. */
PetscInt FNEnergyTermIndex(FNEnergy energy, const char name[]);
