/* Cross-links: four springs per link, ½ k_l (|x_q − x_p| − b)² each (or the
   bilinear stiffening law), each with its own rest length. */
#include "fibrilnet.h"

typedef struct {
  FNPairTerm       pair; /* first: the pair-term operations read it */
  FNLinkParameters parameters;
} Link;

static void Potential(const void *ctx, PetscInt e, PetscReal r, PetscReal *phi, PetscReal *dphi, PetscReal *d2phi)
{
  const Link *link = (const Link *)ctx;

  FNLinkPotential(&link->parameters, link->pair.reference[e], r, phi, dphi, d2phi);
}

static PetscErrorCode Setup(FNTerm term)
{
  Link *link;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(&link));
  link->parameters     = term->net->material.link;
  link->pair.potential = Potential;
  link->pair.reference = term->net->link_rest;
  term->data           = link;
  term->npe            = 2;
  term->n_elements     = FN_LINK_SPRINGS * term->net->n_links;
  term->element        = term->net->link_spring;
  term->broken         = term->net->link_broken;
  term->broken_group   = FN_LINK_SPRINGS;
  PetscFunctionReturn(0);
}

static PetscErrorCode View(FNTerm term, PetscViewer viewer)
{
  const FNLinkParameters *p = &((Link *)term->data)->parameters;

  PetscFunctionBeginUser;
  if (p->law == FN_LINK_LINEAR)
    PetscCall(PetscViewerASCIIPrintf(viewer, "link: %" PetscInt_FMT " springs, linear, k_l %g N/m\n", term->n_elements, (double)p->k1));
  else
    PetscCall(PetscViewerASCIIPrintf(viewer, "link: %" PetscInt_FMT " springs, bilinear, k_l1 %g N/m below strain %g, k_l2 %g N/m above\n", term->n_elements, (double)p->k1, (double)p->strain1, (double)p->k2));
  PetscFunctionReturn(0);
}

PetscErrorCode FNTermCreate_Link(FNTerm term)
{
  PetscFunctionBeginUser;
  term->ops = (FNTermOps){.setup = Setup, .energy = FNPairTermEnergy, .hessian = FNPairTermHessian, .element_state = FNPairTermElementState, .view = View};
  PetscFunctionReturn(0);
}
