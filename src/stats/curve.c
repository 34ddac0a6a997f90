/* A stress-strain curve and what is read off it directly: the peak and the
   least-squares line over each strain bin. */
#include "fibrilnet.h"
#include <math.h>

PetscErrorCode FNCurveCreate(const char label[], const char source[], PetscInt n, const PetscReal strain[], const PetscReal stress[], FNCurve *curve)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(curve, sizeof(*curve)));
  PetscCheck(n >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "curve %s: %" PetscInt_FMT " points", label, n);
  PetscCall(PetscStrallocpy(label, &curve->label));
  if (source) PetscCall(PetscStrallocpy(source, &curve->source));
  curve->n = n;
  PetscCall(PetscMalloc2(n, &curve->strain, n, &curve->stress));
  PetscCall(PetscArraycpy(curve->strain, strain, n));
  PetscCall(PetscArraycpy(curve->stress, stress, n));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCurveExclude(FNCurve *curve, const char reason[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(curve->excluded));
  PetscCall(PetscStrallocpy(reason && reason[0] ? reason : "excluded", &curve->excluded));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCurveDestroy(FNCurve *curve)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(curve->label));
  PetscCall(PetscFree(curve->source));
  PetscCall(PetscFree(curve->excluded));
  PetscCall(PetscFree2(curve->strain, curve->stress));
  PetscCall(PetscMemzero(curve, sizeof(*curve)));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCurvesDestroy(PetscInt n, FNCurve **curves)
{
  PetscFunctionBeginUser;
  if (!*curves) PetscFunctionReturn(0);
  for (PetscInt i = 0; i < n; i++) PetscCall(FNCurveDestroy(&(*curves)[i]));
  PetscCall(PetscFree(*curves));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCurvePeak(const FNCurve *curve, PetscReal *stress, PetscReal *strain)
{
  PetscInt peak = 0;

  PetscFunctionBeginUser;
  PetscCheck(curve->n >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "curve %s has no points", curve->label);
  for (PetscInt i = 1; i < curve->n; i++)
    if (curve->stress[i] > curve->stress[peak]) peak = i;
  *stress = curve->stress[peak];
  *strain = curve->strain[peak];
  PetscFunctionReturn(0);
}

/* Over [a, b], of the piecewise-linear interpolant (pieces of zero width, the
   vertical drops, contribute nothing): its integral and first moment about c. */
static void Integrals(const FNCurve *curve, PetscReal a, PetscReal b, PetscReal c, PetscReal *integral, PetscReal *moment)
{
  *integral = 0;
  *moment   = 0;
  for (PetscInt i = 0; i + 1 < curve->n; i++) {
    const PetscReal e0 = curve->strain[i], e1 = curve->strain[i + 1];
    PetscReal       p, q, sp, sq, sm, m;

    if (!(e1 > e0) || e1 <= a || e0 >= b) continue;
    p  = PetscMax(a, e0);
    q  = PetscMin(b, e1);
    sp = curve->stress[i] + (curve->stress[i + 1] - curve->stress[i]) * (p - e0) / (e1 - e0);
    sq = curve->stress[i] + (curve->stress[i + 1] - curve->stress[i]) * (q - e0) / (e1 - e0);
    m  = 0.5 * (p + q);
    sm = 0.5 * (sp + sq);
    *integral += 0.5 * (sp + sq) * (q - p);
    /* (eps - c) sigma is quadratic on the piece: Simpson's rule is exact. */
    *moment += (q - p) / 6 * ((p - c) * sp + 4 * (m - c) * sm + (q - c) * sq);
  }
}

PetscErrorCode FNCurveBins(const FNCurve *curve, PetscReal w, PetscInt n_bins, PetscReal mean[], PetscReal slope[], PetscReal lo[], PetscReal hi[])
{
  const PetscReal tol = 1e-6 * w;

  PetscFunctionBeginUser;
  PetscCheck(w > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "strain bin width %g: expected a positive width", (double)w);
  for (PetscInt k = 0; k < n_bins; k++) {
    const PetscReal a = k * w, b = (k + 1) * w;
    PetscReal       l, h, c, integral, moment;

    if (mean) mean[k] = NAN;
    if (slope) slope[k] = NAN;
    if (lo) lo[k] = NAN;
    if (hi) hi[k] = NAN;
    if (curve->n < 2) continue;
    /* The part of the bin the curve covers (an end bin may be cut: a lab
       curve starting a little above zero keeps its first bin). */
    l = PetscMax(a, curve->strain[0]);
    h = PetscMin(b, curve->strain[curve->n - 1]);
    if (l <= a + tol) l = a;
    if (h >= b - tol) h = b;
    if (!(h - l >= 0.5 * w - tol)) continue;
    c = 0.5 * (l + h);
    Integrals(curve, l, h, c, &integral, &moment);
    if (mean) mean[k] = integral / (h - l);
    if (slope) slope[k] = moment / (PetscPowReal(h - l, 3) / 12);
    if (lo) lo[k] = l;
    if (hi) hi[k] = h;
  }
  PetscFunctionReturn(0);
}
