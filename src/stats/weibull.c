/* Weibull fit P(x) = 1 - exp(-(x/x0)^k) by maximum likelihood.

   The data are scaled by their maximum (y = x/x_max <= 1, l = ln y <= 0) so
   that every y^k stays in (0, 1] whatever k is. With S0(k) = sum y^k and
   S1(k) = sum y^k ln y, the scale follows from the shape, x0^k = S0/n, and the
   shape solves

     f(k) = 1/k + mean(l) - S1/S0 = 0,

   f decreasing from +inf (k -> 0) to mean(l) < 0 (k -> inf), so the root is
   unique and bracketed by doubling. The log-likelihood in (k, u = ln x0) is

     L(k, u) = n ln k - n k u + (k - 1) sum l - sum exp(k (l - u)),

   concave in u for fixed k; its profile over u is
   Lp(k) = n ln k - n ln(S0/n) + (k - 1) sum l - n, and over k for fixed u the
   maximiser solves n/k + sum z - sum exp(k z) z = 0 (z = l - u), again
   decreasing in k. The confidence intervals are the profile-likelihood ones,
   2 (L_max - Lp) <= chi^2_1(confidence), each end a bracketed root find. */
#include "fibrilnet.h"
#include <math.h>

typedef struct {
  PetscInt         n;
  const PetscReal *l; /* ln(x/x_max), n */
  PetscReal        sum_l;
  PetscReal        L_max, threshold; /* profile deficit target: 2 (L_max - L) = threshold */
  PetscReal        u, k;             /* the fixed scale (inner solve) or shape (band) */
} Sample;

static void Sums(const Sample *s, PetscReal k, PetscReal *S0, PetscReal *S1)
{
  *S0 = 0;
  *S1 = 0;
  for (PetscInt i = 0; i < s->n; i++) {
    const PetscReal e = exp(k * s->l[i]);
    *S0 += e;
    *S1 += e * s->l[i];
  }
}

static PetscReal ShapeEquation(PetscReal t, void *ctx)
{
  const Sample   *s = (const Sample *)ctx;
  const PetscReal k = exp(t);
  PetscReal       S0, S1;

  Sums(s, k, &S0, &S1);
  return 1 / k + s->sum_l / s->n - S1 / S0;
}

/* Log-likelihood of the scaled data at (k, u = ln x0). */
static PetscReal LogLikelihood(const Sample *s, PetscReal k, PetscReal u)
{
  PetscReal sum = 0;

  for (PetscInt i = 0; i < s->n; i++) sum += exp(k * (s->l[i] - u));
  return s->n * log(k) - s->n * k * u + (k - 1) * s->sum_l - sum;
}

/* The MLE of u for a given k. */
static PetscReal ScaleOfShape(const Sample *s, PetscReal k)
{
  PetscReal S0, S1;

  Sums(s, k, &S0, &S1);
  return log(S0 / s->n) / k;
}

static PetscReal ShapeProfile(const Sample *s, PetscReal k)
{
  return LogLikelihood(s, k, ScaleOfShape(s, k));
}

/* Root of a decreasing function of t = ln k, bracketed by stepping out from t0. */
static PetscErrorCode DecreasingRoot(FNScalarFunction f, void *ctx, PetscReal t0, PetscBool *found, PetscReal *t)
{
  PetscReal a = t0, b = t0, step = 0.5;

  PetscFunctionBeginUser;
  *found = PETSC_FALSE;
  /* |t - t0| <= 64: k within a factor e^64 of exp(t0). */
  for (PetscInt j = 0; j < 8 && !(f(a, ctx) > 0); j++, step *= 2) a = t0 - step;
  step = 0.5;
  for (PetscInt j = 0; j < 8 && !(f(b, ctx) < 0); j++, step *= 2) b = t0 + step;
  if (!(f(a, ctx) > 0) || !(f(b, ctx) < 0)) PetscFunctionReturn(0);
  PetscCall(FNRootBracketed(f, ctx, a, b, 1e-13, t));
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* d L / d k at fixed u, as a function of t = ln k (decreasing). */
static PetscReal ShapeScore(PetscReal t, void *ctx)
{
  const Sample   *s     = (const Sample *)ctx;
  const PetscReal k     = exp(t);
  PetscReal       sum_z = 0, sum_ez = 0;

  for (PetscInt i = 0; i < s->n; i++) {
    const PetscReal z = s->l[i] - s->u;
    sum_z += z;
    sum_ez += exp(k * z) * z;
  }
  return s->n / k + sum_z - sum_ez;
}

/* Profile over k of the likelihood at fixed u. */
static PetscErrorCode ScaleProfile(Sample *s, PetscReal u, PetscReal t0, PetscReal *L)
{
  PetscBool found;
  PetscReal t;

  PetscFunctionBeginUser;
  s->u = u;
  PetscCall(DecreasingRoot(ShapeScore, s, t0, &found, &t));
  *L = found ? LogLikelihood(s, exp(t), u) : -PETSC_INFINITY;
  PetscFunctionReturn(0);
}

static PetscReal ShapeDeficit(PetscReal t, void *ctx)
{
  const Sample *s = (const Sample *)ctx;
  return 2 * (s->L_max - ShapeProfile(s, exp(t))) - s->threshold;
}

typedef struct {
  Sample   *s;
  PetscReal t_hat;
} ScaleContext;

static PetscReal ScaleDeficit(PetscReal u, void *ctx)
{
  ScaleContext *c = (ScaleContext *)ctx;
  PetscReal     L = 0;

  if (ScaleProfile(c->s, u, c->t_hat, &L)) return NAN;
  return 2 * (c->s->L_max - L) - c->s->threshold;
}

/* Deficit in u at the fixed shape s->k. */
static PetscReal FixedShapeDeficit(PetscReal u, void *ctx)
{
  const Sample *s = (const Sample *)ctx;
  return 2 * (s->L_max - LogLikelihood(s, s->k, u)) - s->threshold;
}

/* The two roots of an increasing-away-from-x0 deficit g (g(x0) < 0), stepping
   out by `step` doubled until g > 0 on each side. */
static PetscErrorCode TwoSidedRoots(FNScalarFunction g, void *ctx, PetscReal x0, PetscReal step, PetscReal root[2])
{
  PetscFunctionBeginUser;
  for (int side = 0; side < 2; side++) {
    const PetscReal sign  = side ? 1 : -1;
    PetscReal       inner = x0, outer = x0, h = step;
    PetscBool       bracketed = PETSC_FALSE;

    for (; h <= 128; h *= 2) {
      const PetscReal value = g(x0 + sign * h, ctx);
      if (value > 0) {
        outer     = x0 + sign * h;
        bracketed = PETSC_TRUE;
        break;
      }
      inner = x0 + sign * h;
    }
    if (bracketed)
      PetscCall(FNRootBracketed(g, ctx, inner, outer, 1e-12 * PetscMax(1, PetscAbsReal(x0)), &root[side]));
    else
      root[side] = sign * PETSC_INFINITY;
  }
  PetscFunctionReturn(0);
}

static PetscReal ChiSquare1Quantile(PetscReal confidence)
{
  return PetscSqr(FNNormalQuantile(0.5 * (1 + confidence)));
}

/* Scaled sample of x: l = ln(x/x_max); checks the data. */
static PetscErrorCode ScaledSample(PetscInt n, const PetscReal x[], PetscReal **l, PetscReal *x_max, char message[], size_t length, PetscBool *ok)
{
  PetscReal x_min;

  PetscFunctionBeginUser;
  *ok = PETSC_FALSE;
  *l  = NULL;
  if (n < 3) {
    (void)snprintf(message, length, "needs at least 3 values, has %" PetscInt_FMT, n);
    PetscFunctionReturn(0);
  }
  x_min = *x_max = x[0];
  for (PetscInt i = 0; i < n; i++) {
    if (!(x[i] > 0) || PetscIsInfReal(x[i])) {
      (void)snprintf(message, length, "needs positive finite values, has %g", (double)x[i]);
      PetscFunctionReturn(0);
    }
    x_min  = PetscMin(x_min, x[i]);
    *x_max = PetscMax(*x_max, x[i]);
  }
  if (!(x_min < *x_max)) {
    (void)snprintf(message, length, "every value is the same (%g): the shape is unbounded", (double)x_min);
    PetscFunctionReturn(0);
  }
  PetscCall(PetscMalloc1(n, l));
  for (PetscInt i = 0; i < n; i++) (*l)[i] = log(x[i] / *x_max);
  *ok = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* Shape and scale (scaled data) of the MLE. */
static PetscErrorCode FitShape(Sample *s, PetscBool *found, PetscReal *k, PetscReal *u)
{
  PetscReal t;

  PetscFunctionBeginUser;
  s->sum_l = 0;
  for (PetscInt i = 0; i < s->n; i++) s->sum_l += s->l[i];
  PetscCall(DecreasingRoot(ShapeEquation, s, 0, found, &t));
  if (*found) {
    *k = exp(t);
    *u = ScaleOfShape(s, *k);
  }
  PetscFunctionReturn(0);
}

/* The profile-likelihood intervals of the fit at the thresholds w->ci_threshold. */
static PetscErrorCode Intervals(PetscInt n, const PetscReal x[], FNWeibull *w)
{
  PetscReal   *l, x_max, k = w->shape, u, roots[2];
  PetscBool    ok;
  Sample       s;
  ScaleContext c;
  char         message[256];

  PetscFunctionBeginUser;
  PetscCall(ScaledSample(n, x, &l, &x_max, message, sizeof(message), &ok));
  PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Weibull intervals of data that were fitted: %s", message);
  s.n     = n;
  s.l     = l;
  s.sum_l = 0;
  for (PetscInt i = 0; i < n; i++) s.sum_l += l[i];
  u       = log(w->scale / x_max);
  s.L_max = LogLikelihood(&s, k, u);
  /* Shape: in t = ln k; scale: in u, steps of a quarter of its asymptotic
     standard error (about 1.05/(k sqrt(n))). */
  s.threshold = w->ci_threshold[0];
  PetscCall(TwoSidedRoots(ShapeDeficit, &s, log(k), 0.25 / PetscSqrtReal((PetscReal)n), roots));
  w->shape_ci[0] = exp(roots[0]);
  w->shape_ci[1] = exp(roots[1]);
  s.threshold    = w->ci_threshold[1];
  c.s            = &s;
  c.t_hat        = log(k);
  PetscCall(TwoSidedRoots(ScaleDeficit, &c, u, 0.25 / (k * PetscSqrtReal((PetscReal)n)), roots));
  w->scale_ci[0] = x_max * exp(roots[0]);
  w->scale_ci[1] = x_max * exp(roots[1]);
  PetscCall(PetscFree(l));
  PetscFunctionReturn(0);
}

PetscErrorCode FNWeibullFit(PetscInt n, const PetscReal x[], PetscReal confidence, FNWeibull *w)
{
  PetscReal *l, x_max, k, u;
  PetscBool  ok, found;
  Sample     s;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(w, sizeof(*w)));
  w->n          = n;
  w->confidence = confidence;
  w->shape = w->scale = w->shape_unbiased = w->log_likelihood = NAN;
  w->shape_ci[0] = w->shape_ci[1] = w->scale_ci[0] = w->scale_ci[1] = NAN;
  w->anderson_darling = w->ad_p = w->kolmogorov_smirnov = w->ks_p = NAN;
  PetscCheck(confidence > 0 && confidence < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Weibull fit: confidence %g, expected a level in (0, 1)", (double)confidence);
  w->ci_threshold[0] = w->ci_threshold[1] = ChiSquare1Quantile(confidence);
  PetscCall(ScaledSample(n, x, &l, &x_max, w->message, sizeof(w->message), &ok));
  if (!ok) PetscFunctionReturn(0);
  s.n = n;
  s.l = l;
  PetscCall(FitShape(&s, &found, &k, &u));
  if (!found)
    (void)snprintf(w->message, sizeof(w->message), "the shape equation has no root for k in [1e-27, 1e27]");
  else {
    w->fitted         = PETSC_TRUE;
    w->shape          = k;
    w->scale          = x_max * exp(u);
    w->shape_unbiased = k * (n - 2) / (n - 0.68);
    w->log_likelihood = LogLikelihood(&s, k, u) - n * log(x_max);
  }
  PetscCall(PetscFree(l));
  if (w->fitted) PetscCall(Intervals(n, x, w));
  PetscFunctionReturn(0);
}

/* A^2 from t_i = (x_(i)/x0)^k, sorted: ln F = ln(1 - e^-t), ln(1 - F) = -t. */
static PetscReal AndersonDarlingOfT(PetscInt n, const PetscReal t[])
{
  PetscReal sum = 0;

  for (PetscInt i = 0; i < n; i++) sum += (2 * i + 1) * (log(-expm1(-t[i])) - t[n - 1 - i]);
  return -n - sum / n;
}

static PetscReal KolmogorovSmirnovOfT(PetscInt n, const PetscReal t[])
{
  PetscReal D = 0;

  for (PetscInt i = 0; i < n; i++) {
    const PetscReal F = -expm1(-t[i]);
    D                 = PetscMax(D, PetscMax((PetscReal)(i + 1) / n - F, F - (PetscReal)i / n));
  }
  return D;
}

PetscReal FNAndersonDarling(PetscInt n, const PetscReal u[])
{
  PetscReal sum = 0;

  for (PetscInt i = 0; i < n; i++) sum += (2 * i + 1) * (log(u[i]) + log1p(-u[n - 1 - i]));
  return -n - sum / n;
}

PetscReal FNKolmogorovSmirnov(PetscInt n, const PetscReal u[])
{
  PetscReal D = 0;

  for (PetscInt i = 0; i < n; i++) D = PetscMax(D, PetscMax((PetscReal)(i + 1) / n - u[i], u[i] - (PetscReal)i / n));
  return D;
}

/* The MLE of a scaled sample l (sorted in place) and t_i = exp(k (l_i - u));
   found false if no fit. */
static PetscErrorCode FitSorted(Sample *s, PetscReal l[], PetscReal t[], PetscBool *found, PetscReal *k, PetscReal *u)
{
  PetscFunctionBeginUser;
  PetscCall(PetscSortReal(s->n, l));
  s->l = l;
  PetscCall(FitShape(s, found, k, u));
  if (*found)
    for (PetscInt i = 0; i < s->n; i++) t[i] = exp(*k * (l[i] - *u));
  PetscFunctionReturn(0);
}

/* The q-quantile of v[0..n-1] (sorted in place): the ceil(q (n + 1))-th smallest. */
static PetscReal Quantile(PetscInt n, PetscReal v[], PetscReal q)
{
  PetscInt i = (PetscInt)PetscCeilReal(q * (n + 1)) - 1;

  if (PetscSortReal(n, v)) return NAN;
  return v[PetscMax(0, PetscMin(n - 1, i))];
}

PetscErrorCode FNWeibullBootstrap(PetscInt n, const PetscReal x[], PetscInt bootstrap, PetscRandom rng, FNWeibull *w)
{
  PetscReal *l, *t, *v, *W_shape, *W_scale, A2, D, x_max, k, u;
  PetscInt   exceed_A2 = 0, exceed_D = 0, used = 0;
  PetscBool  found;
  Sample     s;

  PetscFunctionBeginUser;
  if (!w->fitted) PetscFunctionReturn(0);
  PetscCheck(bootstrap >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Weibull bootstrap: %" PetscInt_FMT " replicates, expected >= 0", bootstrap);
  PetscCall(PetscMalloc5(n, &l, n, &t, n, &v, PetscMax(bootstrap, 1), &W_shape, PetscMax(bootstrap, 1), &W_scale));
  x_max = x[0];
  for (PetscInt i = 0; i < n; i++) x_max = PetscMax(x_max, x[i]);
  for (PetscInt i = 0; i < n; i++) l[i] = log(x[i] / x_max);
  s.n = n;
  PetscCall(FitSorted(&s, l, t, &found, &k, &u));
  PetscCheck(found, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Weibull bootstrap: the data were fitted but cannot be refitted");
  w->anderson_darling = A2 = AndersonDarlingOfT(n, t);
  w->kolmogorov_smirnov = D = KolmogorovSmirnovOfT(n, t);
  /* Replicates of Weibull(k_hat, 1). The Weibull is a location-scale family
     in ln x, so k/k_hat, A^2, D and the likelihood-ratio statistics at the
     true shape and at the true scale all have distributions that depend on n
     alone: the replicates give their null distributions exactly (up to
     Monte-Carlo error) whatever the true parameters. */
  for (PetscInt b = 0; b < bootstrap; b++) {
    PetscReal l_max = 0, k_b, u_b, L_b, L_scale, u_true;
    PetscCall(PetscRandomGetValuesReal(rng, n, v));
    for (PetscInt i = 0; i < n; i++) {
      /* v in [0, 1): y = (-ln(1 - v))^(1/k); v = 0 would give y = 0, redrawn. */
      while (!(v[i] > 0)) PetscCall(PetscRandomGetValueReal(rng, &v[i]));
      l[i]  = log(-log1p(-v[i])) / w->shape;
      l_max = i ? PetscMax(l_max, l[i]) : l[i];
    }
    for (PetscInt i = 0; i < n; i++) l[i] -= l_max;
    PetscCall(FitSorted(&s, l, t, &found, &k_b, &u_b));
    if (!found) continue;
    if (AndersonDarlingOfT(n, t) >= A2) exceed_A2++;
    if (KolmogorovSmirnovOfT(n, t) >= D) exceed_D++;
    /* Scaled by their maximum, the replicate's true scale is u = -l_max. */
    L_b    = LogLikelihood(&s, k_b, u_b);
    u_true = -l_max;
    PetscCall(ScaleProfile(&s, u_true, log(k_b), &L_scale));
    W_shape[used] = 2 * (L_b - ShapeProfile(&s, w->shape));
    W_scale[used] = 2 * (L_b - L_scale);
    used++;
  }
  w->bootstrap = used;
  w->ad_p      = used ? (1.0 + exceed_A2) / (used + 1.0) : NAN;
  w->ks_p      = used ? (1.0 + exceed_D) / (used + 1.0) : NAN;
  /* The intervals again, at the likelihood-ratio thresholds the replicates
     calibrate (at least 20 replicates; fewer keep chi^2_1). */
  if (used >= 20) {
    w->ci_threshold[0] = Quantile(used, W_shape, w->confidence);
    w->ci_threshold[1] = Quantile(used, W_scale, w->confidence);
    PetscCall(Intervals(n, x, w));
  }
  PetscCall(PetscFree5(l, t, v, W_shape, W_scale));
  PetscFunctionReturn(0);
}

PetscErrorCode FNWeibullBand(PetscInt n, const PetscReal x[], const FNWeibull *w, PetscInt m, const PetscReal q[], PetscReal F_lo[], PetscReal F_hi[])
{
  const PetscInt grid = 201;
  PetscReal     *l, x_max, *y_lo, *y_hi, k0, k1, u;
  PetscBool      ok;
  Sample         s;
  char           message[256];

  PetscFunctionBeginUser;
  for (PetscInt j = 0; j < m; j++) F_lo[j] = F_hi[j] = NAN;
  if (!w->fitted || !(w->shape_ci[0] > 0) || PetscIsInfReal(w->shape_ci[1])) PetscFunctionReturn(0);
  PetscCall(ScaledSample(n, x, &l, &x_max, message, sizeof(message), &ok));
  if (!ok) PetscFunctionReturn(0);
  s.n     = n;
  s.l     = l;
  s.sum_l = 0;
  for (PetscInt i = 0; i < n; i++) s.sum_l += l[i];
  u           = log(w->scale / x_max);
  s.L_max     = LogLikelihood(&s, w->shape, u);
  s.threshold = w->ci_threshold[1];
  PetscCall(PetscMalloc2(m, &y_lo, m, &y_hi));
  for (PetscInt j = 0; j < m; j++) y_lo[j] = y_hi[j] = w->shape * (log(q[j] / x_max) - u);
  /* The likelihood region's boundary, traced along k over the shape interval:
     for each k the two u with deficit = threshold (u of the profile at the
     ends). F(q) is monotone in y = k (ln q - u), so its extremes over the
     region lie on the boundary. */
  k0 = log(w->shape_ci[0]);
  k1 = log(w->shape_ci[1]);
  for (PetscInt g = 0; g < grid; g++) {
    const PetscReal k       = exp(k0 + (k1 - k0) * g / (grid - 1));
    const PetscReal u_hat   = ScaleOfShape(&s, k);
    PetscReal       ends[2] = {u_hat, u_hat};

    s.k = k;
    if (FixedShapeDeficit(u_hat, &s) < 0) PetscCall(TwoSidedRoots(FixedShapeDeficit, &s, u_hat, 0.25 / (k * PetscSqrtReal((PetscReal)n)), ends));
    for (int e = 0; e < 2; e++) {
      if (PetscIsInfReal(ends[e])) continue;
      for (PetscInt j = 0; j < m; j++) {
        const PetscReal y = k * (log(q[j] / x_max) - ends[e]);
        y_lo[j]           = PetscMin(y_lo[j], y);
        y_hi[j]           = PetscMax(y_hi[j], y);
      }
    }
  }
  for (PetscInt j = 0; j < m; j++) {
    F_lo[j] = -expm1(-exp(y_lo[j]));
    F_hi[j] = -expm1(-exp(y_hi[j]));
  }
  PetscCall(PetscFree2(y_lo, y_hi));
  PetscCall(PetscFree(l));
  PetscFunctionReturn(0);
}
