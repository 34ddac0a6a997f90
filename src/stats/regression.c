/* Ordinary least squares of y on x with the textbook standard errors. */
#include "fibrilnet.h"
#include <math.h>

PetscErrorCode FNLinearRegression(PetscInt n, const PetscReal x[], const PetscReal y[], FNRegression *reg)
{
  PetscReal mean_x = 0, mean_y = 0, sxx = 0, syy = 0, sxy = 0, sse = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(reg, sizeof(*reg)));
  reg->n     = n;
  reg->slope = reg->intercept = reg->slope_se = reg->intercept_se = reg->r = reg->residual_sd = NAN;
  if (n < 3) {
    (void)snprintf(reg->message, sizeof(reg->message), "needs at least 3 samples, has %" PetscInt_FMT, n);
    PetscFunctionReturn(0);
  }
  /* Two passes: centred sums keep their digits when |mean| >> spread. */
  for (PetscInt i = 0; i < n; i++) {
    mean_x += x[i] / n;
    mean_y += y[i] / n;
  }
  for (PetscInt i = 0; i < n; i++) {
    sxx += PetscSqr(x[i] - mean_x);
    syy += PetscSqr(y[i] - mean_y);
    sxy += (x[i] - mean_x) * (y[i] - mean_y);
  }
  if (!(sxx > 0)) {
    (void)snprintf(reg->message, sizeof(reg->message), "every x is the same (%g)", (double)x[0]);
    PetscFunctionReturn(0);
  }
  reg->fitted    = PETSC_TRUE;
  reg->slope     = sxy / sxx;
  reg->intercept = mean_y - reg->slope * mean_x;
  for (PetscInt i = 0; i < n; i++) sse += PetscSqr(y[i] - reg->intercept - reg->slope * x[i]);
  reg->residual_sd  = PetscSqrtReal(sse / (n - 2));
  reg->slope_se     = reg->residual_sd / PetscSqrtReal(sxx);
  reg->intercept_se = reg->residual_sd * PetscSqrtReal(1.0 / n + mean_x * mean_x / sxx);
  reg->r            = syy > 0 ? sxy / PetscSqrtReal(sxx * syy) : NAN;
  PetscFunctionReturn(0);
}
