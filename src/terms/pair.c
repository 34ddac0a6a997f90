/* The loops shared by every term made of central pair interactions. */
#include "fibrilnet.h"

PetscErrorCode FNPairTermEnergy(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *gradient)
{
  const FNPairTerm *pair = (const FNPairTerm *)term->data;
  PetscReal         sum  = 0;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < term->n_elements; e++) {
    const PetscInt p = term->element[2 * e], q = term->element[2 * e + 1];
    PetscReal      d[3], r, phi, dphi, d2phi;

    PetscCall(FNSeparation(x, p, q, d, &r));
    pair->potential(pair, e, r, &phi, &dphi, &d2phi);
    sum += phi;
    if (gradient) FNPairAddGradient(d, r, dphi, gradient, p, q);
  }
  *energy += sum;
  PetscFunctionReturn(0);
}

PetscErrorCode FNPairTermHessian(FNTerm term, const PetscReal *x, const FNHessianTarget *target)
{
  const FNPairTerm *pair = (const FNPairTerm *)term->data;
  PetscReal         local[36];

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < term->n_elements; e++) {
    PetscReal d[3], r, phi, dphi, d2phi;

    PetscCall(FNSeparation(x, term->element[2 * e], term->element[2 * e + 1], d, &r));
    pair->potential(pair, e, r, &phi, &dphi, &d2phi);
    FNPairLocalHessian(d, r, dphi, d2phi, local);
    FNHessianAddElement(target, e, local);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNPairTermElementState(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *strain)
{
  const FNPairTerm *pair = (const FNPairTerm *)term->data;

  PetscFunctionBeginUser;
  for (PetscInt e = 0; e < term->n_elements; e++) {
    const PetscReal ref = pair->reference ? pair->reference[e] : pair->reference_all;
    PetscReal       d[3], r, phi, dphi, d2phi;

    PetscCall(FNSeparation(x, term->element[2 * e], term->element[2 * e + 1], d, &r));
    pair->potential(pair, e, r, &phi, &dphi, &d2phi);
    if (energy) energy[e] = phi;
    if (strain) strain[e] = (r - ref) / ref;
  }
  PetscFunctionReturn(0);
}
