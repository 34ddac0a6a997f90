/* Fibril stretching: ½ k_f (|x_q − x_p| − a)² per segment. */
#include "fibrilnet.h"

typedef struct {
  FNPairTerm pair; /* first: the pair-term operations read it */
  PetscReal  k;
} Stretch;

static void Potential(const void *ctx, PetscInt e, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi)
{
  const Stretch  *s = (const Stretch *)ctx;
  const PetscReal u = r - s->pair.reference[e];

  *phi   = 0.5 * s->k * u * u;
  *dphi  = s->k * u;
  *d2phi = s->k;
}

static PetscErrorCode Setup(FNTerm term)
{
  const FNFibrilStiffness stiffness = term->net->material.stiffness;
  Stretch                *s;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&s));
  s->k               = stiffness.k_stretch;
  s->pair.potential  = Potential;
  s->pair.reference  = term->net->segment_rest;
  term->data         = s;
  term->npe          = 2;
  term->n_elements   = term->net->n_segments;
  term->element      = term->net->segment;
  term->broken       = term->net->segment_broken;
  term->broken_group = 1;
  PetscFunctionReturn(0);
}

static PetscErrorCode View(FNTerm term, PetscViewer viewer)
{
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "stretch: %" PetscInt_FMT " segments, k_f %g N/m\n", term->n_elements, (double)((Stretch *)term->data)->k));
  PetscFunctionReturn(0);
}

PetscErrorCode FNTermCreate_Stretch(FNTerm term)
{
  PetscFunctionBeginUser;
  term->ops = (FNTermOps){.setup = Setup, .energy = FNPairTermEnergy, .hessian = FNPairTermHessian, .element_state = FNPairTermElementState, .view = View};
  PetscFunctionReturn(0);
}
