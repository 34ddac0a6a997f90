/* The loops shared by every term made of central pair interactions. */
#include "fibrilnet.h"
#include <petscblaslapack.h>

PetscErrorCode FNPairTermEnergy(FNTerm term, const PetscReal *x, PetscReal *energy, PetscReal *gradient)
{
  const FNPairTerm *pair = (const FNPairTerm *)term->data;
  PetscReal         sum  = 0;

  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < FNTermCount(term); k++) {
    const PetscInt e = FNTermElement(term, k), p = term->element[2 * e], q = term->element[2 * e + 1];
    PetscReal      d[3], r, phi, dphi, d2phi;

    if (FNTermElementBroken(term, e)) continue;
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
  for (PetscInt k = 0; k < FNTermCount(term); k++) {
    const PetscInt e = FNTermElement(term, k);
    PetscReal      d[3], r, phi, dphi, d2phi;

    if (FNTermElementBroken(term, e)) continue;
    PetscCall(FNSeparation(x, term->element[2 * e], term->element[2 * e + 1], d, &r));
    pair->potential(pair, e, r, &phi, &dphi, &d2phi);
    FNPairLocalHessian(d, r, dphi, d2phi, target->convex, local);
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

    if (FNTermElementBroken(term, e)) {
      if (energy) energy[e] = 0;
      if (strain) strain[e] = 0;
      continue;
    }
    PetscCall(FNSeparation(x, term->element[2 * e], term->element[2 * e + 1], d, &r));
    pair->potential(pair, e, r, &phi, &dphi, &d2phi);
    if (energy) energy[e] = phi;
    if (strain) strain[e] = (r - ref) / ref;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNProjectPositiveSemidefinite(PetscInt m, PetscReal *local, PetscBool *projected)
{
  PetscBLASInt n = (PetscBLASInt)m, lwork = 64 * (PetscBLASInt)m, info;
  PetscReal    eigenvalues[16], vectors[256], work[1024];

  PetscFunctionBeginUser;
  PetscCheck(m <= 16, PETSC_COMM_SELF, PETSC_ERR_SUP, "Elements of more than 16 unknowns are not supported (%" PetscInt_FMT ")", m);
  PetscCall(PetscArraycpy(vectors, local, m * m));
  PetscCallBLAS("LAPACKsyev", LAPACKsyev_("V", "U", &n, vectors, &n, eigenvalues, work, &lwork, &info));
  PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_LIB, "LAPACK syev failed (info %d)", (int)info);
  *projected = (PetscBool)(eigenvalues[0] < 0);
  if (!*projected) PetscFunctionReturn(0);
  /* local = Σ_k max(λ_k, 0) v_k v_kᵀ; the symmetric matrix's row-major and column-major layouts agree. */
  PetscCall(PetscArrayzero(local, m * m));
  for (PetscInt k = 0; k < m; k++) {
    if (eigenvalues[k] <= 0) continue;
    for (PetscInt i = 0; i < m; i++)
      for (PetscInt j = 0; j < m; j++) local[i * m + j] += eigenvalues[k] * vectors[k * m + i] * vectors[k * m + j];
  }
  PetscFunctionReturn(0);
}
