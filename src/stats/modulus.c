/* The plateau modulus E*: a least-squares fit of
   E(eps) = E0 + (E* - E0)(1 - exp(-eps/eps0)) to a curve's E(eps) bins with
   PETSc TAO (TAOBRGN, a bounded Gauss-Newton method).

   Each bin's datum is FNCurveBins' slope, the mean of dsigma/deps over the
   bin with a parabolic weight, so the model is averaged over the bin the same
   way (FNModulusBinAverage, closed form): an exactly exponential E(eps) is
   recovered exactly whatever the bin width. The unknowns are scaled,
   (E0 / S, E* / S, ln eps0) with S = max |E|, so the three are of order one and
   eps0 stays positive; ln eps0 is bounded. E0 and E* enter linearly, so the
   start is the best eps0 of a log grid with E0, E* solved exactly there. */
#include "fibrilnet.h"
#include <math.h>
#include <petsctao.h>

void FNModulusBinAverage(PetscReal a, PetscReal b, PetscReal eps0, PetscReal *phi, PetscReal *dphi)
{
  const PetscReal h = 0.5 * (b - a), c = 0.5 * (a + b), s = h / eps0;

  /* phi = e^(-c/eps0) G(s), G(s) = 3 (s cosh s - sinh s)/s^3 the weighted
     mean of e^(-u/eps0) over u in [-h, h]; dphi = (c phi - h e^(-c/eps0) G'(s))/eps0^2.
     Below s = 0.5 the closed form loses digits (it cancels by about 1/s^2),
     so there G is summed as its series sum_{k>=1} 6k/(2k+1)! s^(2k-2), to
     k = 10 (truncation below 1e-20). */
  if (s < 0.5) {
    const PetscReal ec = exp(-c / eps0), s2 = s * s;
    PetscReal       G = 1, dG = 0, coefficient = 1, power = 1, dpower = s; /* 6k/(2k+1)!, s^(2k-2), s^(2k-3) */

    for (int k = 2; k <= 10; k++, dpower *= s2) {
      coefficient *= (PetscReal)k / (k - 1) / ((2 * k) * (2 * k + 1));
      power *= s2;
      G += coefficient * power;
      dG += coefficient * (2 * k - 2) * dpower;
    }
    *phi  = ec * G;
    *dphi = ec * (c * G - h * dG) / (eps0 * eps0);
  } else {
    /* In terms of A = e^(-a/eps0), B = e^(-b/eps0) <= 1: no overflow for small eps0. */
    const PetscReal A = exp(-a / eps0), B = exp(-b / eps0);
    const PetscReal p  = 3 / (s * s * s) * (0.5 * s * (A + B) - 0.5 * (A - B));
    const PetscReal dG = 1.5 * (A - B) / (s * s) - 3 * p / s;
    *phi               = p;
    *dphi              = (c * p - h * dG) / (eps0 * eps0);
  }
}

PetscReal FNModulusModel(PetscReal E0, PetscReal E_star, PetscReal eps0, PetscReal strain)
{
  return E0 + (E_star - E0) * -expm1(-strain / eps0);
}

typedef struct {
  PetscInt         m;
  const PetscReal *lo, *hi, *E;
  PetscReal        S; /* modulus scale */
} FitData;

static PetscErrorCode Residual(Tao tao, Vec P, Vec R, void *ctx)
{
  const FitData     *d = (const FitData *)ctx;
  const PetscScalar *p;
  PetscScalar       *r;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(P, &p));
  PetscCall(VecGetArray(R, &r));
  for (PetscInt j = 0; j < d->m; j++) {
    PetscReal phi, dphi;
    FNModulusBinAverage(d->lo[j], d->hi[j], exp(p[2]), &phi, &dphi);
    r[j] = p[0] * phi + p[1] * (1 - phi) - d->E[j] / d->S;
  }
  PetscCall(VecRestoreArray(R, &r));
  PetscCall(VecRestoreArrayRead(P, &p));
  PetscFunctionReturn(0);
}

static PetscErrorCode Jacobian(Tao tao, Vec P, Mat J, Mat Jpre, void *ctx)
{
  const FitData     *d = (const FitData *)ctx;
  const PetscScalar *p;
  const PetscInt     columns[3] = {0, 1, 2};

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(P, &p));
  for (PetscInt j = 0; j < d->m; j++) {
    const PetscReal eps0 = exp(p[2]);
    PetscReal       phi, dphi;
    PetscScalar     row[3];
    FNModulusBinAverage(d->lo[j], d->hi[j], eps0, &phi, &dphi);
    row[0] = phi;
    row[1] = 1 - phi;
    row[2] = (p[0] - p[1]) * dphi * eps0;
    PetscCall(MatSetValues(J, 1, &j, 3, columns, row, INSERT_VALUES));
  }
  PetscCall(VecRestoreArrayRead(P, &p));
  PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  if (Jpre != J) {
    PetscCall(MatAssemblyBegin(Jpre, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(Jpre, MAT_FINAL_ASSEMBLY));
  }
  PetscFunctionReturn(0);
}

/* Best (E0, E*) for a fixed eps0 (scaled): linear least squares in the basis
   (phi, 1 - phi); returns the sum of squares, +inf if singular. */
static PetscReal LinearPart(const FitData *d, PetscReal eps0, PetscReal *E0, PetscReal *E_star)
{
  PetscReal a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0, det, sse = 0;

  for (PetscInt j = 0; j < d->m; j++) {
    PetscReal       phi, dphi;
    const PetscReal e = d->E[j] / d->S;
    FNModulusBinAverage(d->lo[j], d->hi[j], eps0, &phi, &dphi);
    a11 += phi * phi;
    a12 += phi * (1 - phi);
    a22 += (1 - phi) * (1 - phi);
    b1 += phi * e;
    b2 += (1 - phi) * e;
  }
  det = a11 * a22 - a12 * a12;
  if (!(det > 1e-12 * (a11 * a22))) {
    /* phi is (nearly) constant over the bins: E0 and E* are not separable; fit a constant. */
    *E0 = *E_star = (b1 + b2) / (a11 + 2 * a12 + a22);
  } else {
    *E0     = (a22 * b1 - a12 * b2) / det;
    *E_star = (a11 * b2 - a12 * b1) / det;
  }
  for (PetscInt j = 0; j < d->m; j++) {
    PetscReal phi, dphi;
    FNModulusBinAverage(d->lo[j], d->hi[j], eps0, &phi, &dphi);
    sse += PetscSqr(*E0 * phi + *E_star * (1 - phi) - d->E[j] / d->S);
  }
  return sse;
}

/* Inverse of a symmetric positive semi-definite 3x3 matrix (row-major);
   false when singular relative to its diagonal (det / (A00 A11 A22), which is
   at most 1, below 1e-14: two columns of J nearly parallel). */
static PetscBool Invert3(const PetscReal A[9], PetscReal inv[9])
{
  PetscReal det, diagonal = A[0] * A[4] * A[8];

  inv[0] = A[4] * A[8] - A[5] * A[7];
  inv[1] = A[2] * A[7] - A[1] * A[8];
  inv[2] = A[1] * A[5] - A[2] * A[4];
  inv[3] = A[5] * A[6] - A[3] * A[8];
  inv[4] = A[0] * A[8] - A[2] * A[6];
  inv[5] = A[2] * A[3] - A[0] * A[5];
  inv[6] = A[3] * A[7] - A[4] * A[6];
  inv[7] = A[1] * A[6] - A[0] * A[7];
  inv[8] = A[0] * A[4] - A[1] * A[3];
  det    = A[0] * inv[0] + A[1] * inv[3] + A[2] * inv[6];
  if (!(diagonal > 0) || !(det > 1e-14 * diagonal)) return PETSC_FALSE;
  for (int i = 0; i < 9; i++) inv[i] /= det;
  return PETSC_TRUE;
}

PetscErrorCode FNModulusFitBins(PetscInt m, const PetscReal lo[], const PetscReal hi[], const PetscReal E[], FNModulusFit *fit)
{
  FitData            d;
  Tao                tao;
  Vec                P, R, XL, XU;
  Mat                J;
  PetscScalar       *p;
  const PetscScalar *pp;
  PetscReal          bound[2], best = PETSC_INFINITY, start[3] = {0, 0, 0}, sse = 0, JTJ[9] = {0}, cov[9];
  TaoConvergedReason reason;
  const PetscInt     grid = 81;

  PetscFunctionBeginUser;
  fit->status = FN_FIT_TOO_FEW_POINTS;
  fit->E0 = fit->E_star = fit->eps0 = fit->E0_se = fit->E_star_se = fit->eps0_se = fit->rms = NAN;
  fit->n_bins                                                                               = m;
  fit->strain_max                                                                           = m > 0 ? hi[m - 1] : NAN;
  fit->plateau                                                                              = PETSC_FALSE;
  fit->iterations                                                                           = 0;
  fit->message[0]                                                                           = '\0';
  if (m < FN_FIT_MIN_BINS) {
    (void)snprintf(fit->message, sizeof(fit->message), "E(eps) fit needs at least %d strain bins, has %" PetscInt_FMT, FN_FIT_MIN_BINS, m);
    PetscFunctionReturn(0);
  }
  d.m  = m;
  d.lo = lo;
  d.hi = hi;
  d.E  = E;
  d.S  = 0;
  for (PetscInt j = 0; j < m; j++) {
    PetscCheck(hi[j] > lo[j] && !PetscIsInfOrNanReal(E[j]), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "E(eps) fit: bin %" PetscInt_FMT " is [%g, %g] with E = %g", j, (double)lo[j], (double)hi[j], (double)E[j]);
    d.S = PetscMax(d.S, PetscAbsReal(E[j]));
  }
  if (!(d.S > 0)) d.S = 1;
  bound[0] = log((hi[0] - lo[0]) / 100);
  /* ε0 at most three times the fit range: where E(ε) hardly changes (a
     simulated network before damage) ε0 is undetermined, and a longer ε0
     lets E* run off to an extrapolation far beyond the data. */
  bound[1] = log(3 * hi[m - 1]);
  for (PetscInt g = 0; g < grid; g++) {
    const PetscReal t = bound[0] + (bound[1] - bound[0]) * g / (grid - 1);
    PetscReal       E0, E_star, value = LinearPart(&d, exp(t), &E0, &E_star);
    if (value < best) {
      best     = value;
      start[0] = E0;
      start[1] = E_star;
      start[2] = t;
    }
  }

  PetscCall(VecCreateSeq(PETSC_COMM_SELF, 3, &P));
  PetscCall(VecDuplicate(P, &XL));
  PetscCall(VecDuplicate(P, &XU));
  PetscCall(VecCreateSeq(PETSC_COMM_SELF, m, &R));
  PetscCall(MatCreateSeqDense(PETSC_COMM_SELF, m, 3, NULL, &J));
  PetscCall(VecGetArray(P, &p));
  for (int i = 0; i < 3; i++) p[i] = start[i];
  PetscCall(VecRestoreArray(P, &p));
  PetscCall(VecGetArray(XL, &p));
  p[0] = p[1] = PETSC_NINFINITY;
  p[2]        = bound[0];
  PetscCall(VecRestoreArray(XL, &p));
  PetscCall(VecGetArray(XU, &p));
  p[0] = p[1] = PETSC_INFINITY;
  p[2]        = bound[1];
  PetscCall(VecRestoreArray(XU, &p));

  PetscCall(TaoCreate(PETSC_COMM_SELF, &tao));
  PetscCall(TaoSetType(tao, TAOBRGN));
  PetscCall(TaoSetOptionsPrefix(tao, "stats_fit_"));
  PetscCall(TaoSetSolution(tao, P));
  PetscCall(TaoSetResidualRoutine(tao, R, Residual, &d));
  PetscCall(TaoSetJacobianResidualRoutine(tao, J, J, Jacobian, &d));
  PetscCall(TaoSetVariableBounds(tao, XL, XU));
  PetscCall(TaoSetTolerances(tao, 1e-13, 1e-13, 0));
  PetscCall(TaoSetMaximumIterations(tao, 500));
  PetscCall(TaoSetFromOptions(tao));
  PetscCall(TaoSolve(tao));
  PetscCall(TaoGetConvergedReason(tao, &reason));
  PetscCall(TaoGetIterationNumber(tao, &fit->iterations));

  PetscCall(VecGetArrayRead(P, &pp));
  fit->E0     = d.S * pp[0];
  fit->E_star = d.S * pp[1];
  fit->eps0   = exp(pp[2]);
  PetscCall(VecRestoreArrayRead(P, &pp));
  PetscCall(TaoDestroy(&tao));
  PetscCall(MatDestroy(&J));
  PetscCall(VecDestroy(&R));
  PetscCall(VecDestroy(&XU));
  PetscCall(VecDestroy(&XL));
  PetscCall(VecDestroy(&P));

  /* Residuals and the Gauss-Newton covariance s^2 (J^T J)^-1 in (E0, E*, eps0). */
  for (PetscInt j = 0; j < m; j++) {
    PetscReal phi, dphi, row[3];
    FNModulusBinAverage(lo[j], hi[j], fit->eps0, &phi, &dphi);
    sse += PetscSqr(fit->E0 * phi + fit->E_star * (1 - phi) - E[j]);
    row[0] = phi;
    row[1] = 1 - phi;
    row[2] = (fit->E0 - fit->E_star) * dphi;
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) JTJ[3 * a + b] += row[a] * row[b];
  }
  fit->rms = PetscSqrtReal(sse / m);
  if (Invert3(JTJ, cov)) {
    const PetscReal s2 = sse / (m - 3);
    if (cov[0] >= 0) fit->E0_se = PetscSqrtReal(s2 * cov[0]);
    if (cov[4] >= 0) fit->E_star_se = PetscSqrtReal(s2 * cov[4]);
    if (cov[8] >= 0) fit->eps0_se = PetscSqrtReal(s2 * cov[8]);
  }
  /* TAO's stopping tests are relative to the start; a fit that stops for
     another reason but at no worse a point than the grid's best is kept. */
  if (reason < 0 && !(sse / PetscSqr(d.S) <= best * (1 + 1e-10) + 1e-28)) {
    fit->status = FN_FIT_FAILED;
    (void)snprintf(fit->message, sizeof(fit->message), "E(eps) fit: TAO did not converge (%s after %" PetscInt_FMT " iterations)", TaoConvergedReasons[reason], fit->iterations);
    PetscFunctionReturn(0);
  }
  fit->status  = FN_FIT_OK;
  fit->plateau = (PetscBool)(fit->strain_max >= 3 * fit->eps0);
  if (fit->eps0 <= exp(bound[0]) * (1 + 1e-6))
    (void)snprintf(fit->message, sizeof(fit->message), "eps0 at its lower bound %g: E(eps) is flat over the fit range, E0 is not determined", exp(bound[0]));
  else if (!fit->plateau)
    (void)snprintf(fit->message, sizeof(fit->message), "eps0 = %.3g is more than a third of the fit range (to strain %.3g): the plateau is not reached, E* is an extrapolation", (double)fit->eps0, (double)fit->strain_max);
  PetscFunctionReturn(0);
}
