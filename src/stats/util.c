/* Numerical helpers of the statistics module: a bracketed root finder
   (Brent's method) and the standard normal quantile. */
#include "fibrilnet.h"
#include <math.h>

PetscErrorCode FNRootBracketed(FNScalarFunction f, void *ctx, PetscReal a, PetscReal b, PetscReal tol, PetscReal *root)
{
  PetscReal fa = f(a, ctx), fb = f(b, ctx), c, fc, d, e;

  PetscFunctionBeginUser;
  PetscCheck(!PetscIsNanReal(fa) && !PetscIsNanReal(fb), PETSC_COMM_SELF, PETSC_ERR_FP, "root find: the function is NaN at an end of [%g, %g]", (double)a, (double)b);
  PetscCheck((fa <= 0 && fb >= 0) || (fa >= 0 && fb <= 0), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "root find: [%g, %g] does not bracket a root (f = %g, %g)", (double)a, (double)b, (double)fa, (double)fb);
  if (fa == 0) {
    *root = a;
    PetscFunctionReturn(0);
  }
  c  = a;
  fc = fa;
  d = e = b - a;
  for (PetscInt it = 0; it < 200; it++) {
    PetscReal m, t, p, q, r, s;

    if ((fb > 0 && fc > 0) || (fb < 0 && fc < 0)) {
      c  = a;
      fc = fa;
      d = e = b - a;
    }
    if (PetscAbsReal(fc) < PetscAbsReal(fb)) {
      a  = b;
      b  = c;
      c  = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    t = 2 * PETSC_MACHINE_EPSILON * PetscAbsReal(b) + 0.5 * tol;
    m = 0.5 * (c - b);
    if (PetscAbsReal(m) <= t || fb == 0) break;
    if (PetscAbsReal(e) >= t && PetscAbsReal(fa) > PetscAbsReal(fb)) {
      /* Secant or inverse quadratic interpolation. */
      s = fb / fa;
      if (a == c) {
        p = 2 * m * s;
        q = 1 - s;
      } else {
        q = fa / fc;
        r = fb / fc;
        p = s * (2 * m * q * (q - r) - (b - a) * (r - 1));
        q = (q - 1) * (r - 1) * (s - 1);
      }
      if (p > 0)
        q = -q;
      else
        p = -p;
      if (2 * p < PetscMin(3 * m * q - PetscAbsReal(t * q), PetscAbsReal(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = m;
      }
    } else {
      d = m;
      e = m;
    }
    a  = b;
    fa = fb;
    b += PetscAbsReal(d) > t ? d : (m > 0 ? t : -t);
    fb = f(b, ctx);
    PetscCheck(!PetscIsNanReal(fb), PETSC_COMM_SELF, PETSC_ERR_FP, "root find: the function is NaN at %g", (double)b);
  }
  *root = b;
  PetscFunctionReturn(0);
}

/* Phi^-1(p) by bisection on erfc (the normal CDF to full precision), then
   two Newton steps: cheap enough for the few calls the statistics make. */
PetscReal FNNormalQuantile(PetscReal p)
{
  PetscReal lo = -40, hi = 40, z = 0;

  if (!(p > 0 && p < 1)) return NAN;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * PetscMax(1, PetscAbsReal(z)); it++) {
    z = 0.5 * (lo + hi);
    if (0.5 * erfc(-z / PETSC_SQRT2) < p)
      lo = z;
    else
      hi = z;
  }
  for (int it = 0; it < 2; it++) {
    const PetscReal density = exp(-0.5 * z * z) / PetscSqrtReal(2 * PETSC_PI);
    if (density > 0) z -= (0.5 * erfc(-z / PETSC_SQRT2) - p) / density;
  }
  return z;
}
