/* Energy terms: one file each in src/terms/, all filling the same table of
   operations; src/terms/register.c lists them. A term sees all node positions
   x (3 per node, µm) and adds into the gradient (µN) and Hessian (µN/µm).
   Energies are in pJ. The energy is a pure function of positions. */
#pragma once
#include <petsc.h>
#include "fibrilnet/network.h"

typedef struct _p_FNTerm *FNTerm;

/* Contacts a step would engage (FNTermOps.engaging): per contact its two
   nodes, the unit vector n from the first to the second at x, the gap
   a = r_engage - r(x) (< 0: apart at x) and the stiffness k just inside the
   engagement distance; once engaged, the contact's model energy is
   1/2 k (a - n.(s_q - s_p))^2 for a step s. */
typedef struct {
  PetscInt   n, capacity;
  PetscInt  *node;   /* 2 per contact */
  PetscReal *normal; /* 3 per contact */
  PetscReal *gap, *stiffness;
} FNEngagements;
PetscErrorCode FNEngagementsAdd(FNEngagements *list, PetscInt p, PetscInt q, const PetscReal normal[3], PetscReal gap, PetscReal stiffness);
PetscErrorCode FNEngagementsDestroy(FNEngagements *list);

/* Where a term writes Hessian values: for element e and its node pair (a,b),
   base[(e*npe + a)*npe + b] is the index in values[] of the block's (0,0)
   entry, or -1 when either node is prescribed; a block's rows are stride[node a]
   apart (scalar CSR with 3x3 blocks, see src/solve/energy.c). With convex
   set, each element adds only the positive semidefinite part of its Hessian
   (negative eigenvalues dropped): the sum is then positive semidefinite, a
   preconditioner whose factorisation does not fail where buckling fibrils or
   compressed contacts make the exact Hessian indefinite. */
typedef struct {
  PetscInt        npe;
  const PetscInt *element;
  const PetscInt *base;
  const PetscInt *stride;
  PetscReal      *values;
  PetscBool       convex;
} FNHessianTarget;

typedef struct {
  /* Reads the term's options and sets its elements. */
  PetscErrorCode (*setup)(FNTerm term);
  /* For terms whose elements depend on positions (repulsion): refresh them;
   *changed says whether the element list, and so the Hessian pattern, changed. */
  PetscErrorCode (*update)(FNTerm term, const PetscReal *x, PetscBool *changed);
  /* Adds the energy to *energy and, when gradient is not NULL, its gradient. */
  PetscErrorCode (*energy)(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *gradient);
  /* Adds the exact Hessian of every element into the target. */
  PetscErrorCode (*hessian)(FNTerm term, const PetscReal *x, const FNHessianTarget *target);
  /* Per element: energy (pJ) and strain (dimensionless; deflection angle in
     radians for bending, overlap (σ-r)/σ for repulsion). */
  PetscErrorCode (*element_state)(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *strain);
  PetscErrorCode (*view)(FNTerm term, PetscViewer viewer);
  /* Frees what data holds (may be NULL); data itself is freed by FNTermDestroy(). */
  PetscErrorCode (*destroy)(FNTerm term);
  /* Optional, for terms whose quadratic model misses what a step runs into
     (contacts not yet in range have no curvature): lowers scale[node] (in
     [0, 1], per node) so that step (3 per node, all nodes) times the scales
     keeps the term's elements out of their steep part. */
  PetscErrorCode (*limit_step)(FNTerm term, const PetscReal *x, const PetscReal *step, PetscReal *scale);
  /* Optional, for terms whose elements are a function of more than the
     network (the repulsion's contact list, of the positions it was built
     at): that state (n_state reals) copied out, and the elements built
     again from such a copy. Such a term keeps its elements in increasing
     order of their node tuples. */
  PetscErrorCode (*get_state)(FNTerm term, PetscReal *state);
  PetscErrorCode (*set_state)(FNTerm term, const PetscReal *state);
  /* Optional, for terms whose elements the quadratic model at x misses
     until they engage (contacts out of range): those a move by step (3 per
     node, all nodes) from x would engage, added to list. */
  PetscErrorCode (*engaging)(FNTerm term, const PetscReal *x, const PetscReal *step, FNEngagements *list);
} FNTermOps;

/* What a term's energy belongs to: the fibrils (stretching, bending), the
   cross-links, or the contacts between fibrils (repulsion). */
typedef enum { FN_TERM_FIBRIL, FN_TERM_LINK, FN_TERM_CONTACT } FNTermRole;

struct _p_FNTerm {
  char       name[32];
  FNTermRole role;
  FNTermOps  ops;
  FNNetwork  net;
  PetscInt   npe;     /* nodes per element */
  PetscInt   n_state; /* reals of state (ops.get_state), 0 for none */
  PetscInt   n_elements;
  PetscInt  *element; /* npe node indices per element */
  PetscBool  owns_elements;
  /* Elements e with broken[e / broken_group] set (fracture) are left out:
     no energy, no force, zero Hessian blocks (the pattern stays). NULL for
     terms that cannot break. */
  const PetscBool *broken;
  PetscInt         broken_group;
  /* When not NULL, energy, gradient and Hessian cover only these n_subset
     elements (a local relaxation's region, see FNEnergySetRegion()). */
  const PetscInt *subset;
  PetscInt        n_subset;
  void           *data;
};

/* The elements an evaluation covers: the k-th of FNTermCount(). */
static inline PetscInt FNTermCount(FNTerm term)
{
  return term->subset ? term->n_subset : term->n_elements;
}
static inline PetscInt FNTermElement(FNTerm term, PetscInt k)
{
  return term->subset ? term->subset[k] : k;
}

/* Registered terms, in the order they are evaluated and reported. */
PetscErrorCode FNTermNames(PetscInt *n, const char *const **names);
PetscErrorCode FNTermCreate(const char name[], FNNetwork net, FNTerm *term);
PetscErrorCode FNTermDestroy(FNTerm *term);

PetscErrorCode FNTermCreate_Stretch(FNTerm term);
PetscErrorCode FNTermCreate_Bend(FNTerm term);
PetscErrorCode FNTermCreate_Repulsion(FNTerm term);
PetscErrorCode FNTermCreate_Link(FNTerm term);

/* Kernels shared by all central pair interactions φ(|x_q - x_p|). */
static inline void FNPairAddGradient(const PetscReal d[3], PetscReal r, PetscReal dphi, PetscReal *g, PetscInt p, PetscInt q)
{
  for (PetscInt k = 0; k < 3; k++) {
    const PetscReal f = dphi * d[k] / r;
    g[3 * p + k] -= f;
    g[3 * q + k] += f;
  }
}

/* Local 6x6 Hessian [K -K; -K K], K = φ'' n n^T + (φ'/r)(I - n n^T); its
   eigenvalues are twice those of K, φ'' and φ'/r, so its positive
   semidefinite part (convex) clamps both at zero. */
static inline void FNPairLocalHessian(const PetscReal d[3], PetscReal r, PetscReal dphi, PetscReal d2phi, PetscBool convex, PetscReal local[36])
{
  const PetscReal t = convex ? PetscMax(dphi / r, 0) : dphi / r;

  if (convex) d2phi = PetscMax(d2phi, 0);
  for (PetscInt a = 0; a < 3; a++) {
    for (PetscInt b = 0; b < 3; b++) {
      const PetscReal nn         = d[a] * d[b] / (r * r);
      const PetscReal K          = d2phi * nn + t * ((a == b ? 1.0 : 0.0) - nn);
      local[a * 6 + b]           = K;
      local[(a + 3) * 6 + b + 3] = K;
      local[a * 6 + b + 3]       = -K;
      local[(a + 3) * 6 + b]     = -K;
    }
  }
}

/* Whether fracture removed element e of the term. */
static inline PetscBool FNTermElementBroken(FNTerm term, PetscInt e)
{
  return term->broken && term->broken[e / term->broken_group] ? PETSC_TRUE : PETSC_FALSE;
}

/* Adds element e's local (3 npe)^2 Hessian, row-major, into the target. */
static inline void FNHessianAddElement(const FNHessianTarget *t, PetscInt e, const PetscReal *local)
{
  const PetscInt n = t->npe, m = 3 * n;
  for (PetscInt a = 0; a < n; a++) {
    const PetscInt s = t->stride[t->element[e * n + a]];
    for (PetscInt b = 0; b < n; b++) {
      const PetscInt base = t->base[(e * n + a) * n + b];
      if (base < 0) continue;
      for (PetscInt i = 0; i < 3; i++)
        for (PetscInt j = 0; j < 3; j++) t->values[base + i * s + j] += local[(3 * a + i) * m + 3 * b + j];
    }
  }
}

/* Replaces the symmetric m x m row-major matrix by its positive semidefinite
   part (negative eigenvalues set to zero); *projected: whether it had a
   negative one (otherwise local is left as it was). */
PetscErrorCode FNProjectPositiveSemidefinite(PetscInt m, PetscReal *local, PetscBool *projected);

/* Terms made of central pair interactions (stretch, link, repulsion) share one
   implementation: their data starts with an FNPairTerm giving φ(r) per element
   and a reference length per element for the reported strain (r - ref)/ref;
   these three functions then serve as the term's operations. */
typedef void (*FNPairPotential)(const void *ctx, PetscInt e, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi);
typedef struct {
  FNPairPotential  potential;
  const PetscReal *reference; /* per element, or NULL for reference_all */
  PetscReal        reference_all;
} FNPairTerm;
PetscErrorCode FNPairTermEnergy(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *gradient);
PetscErrorCode FNPairTermHessian(FNTerm term, const PetscReal *x, const FNHessianTarget *target);
PetscErrorCode FNPairTermElementState(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *strain);
