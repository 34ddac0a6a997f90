/* The whole analysis of a set of curves: per-sample sigma_c and E*, the
   average curve and its E*, distributions, Weibull, regression. */
#include "fibrilnet.h"
#include <math.h>

static const FNStatsOptions defaults = {
    .strain_bin           = 0.01,
    .fit_strain_max       = 0,
    .fit_modulus_fraction = 0.75,
    .confidence           = 0.95,
    .bootstrap            = 999,
    .seed                 = 1,
    .plots                = PETSC_TRUE,
    .gnuplot              = "gnuplot",
};

PetscErrorCode FNStatsOptionsDefault(FNStatsOptions *options)
{
  PetscFunctionBeginUser;
  *options = defaults;
  PetscFunctionReturn(0);
}

PetscErrorCode FNStatsOptionsFromOptions(MPI_Comm comm, FNStatsOptions *o)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Statistics of stress-strain curves (strain as a fraction, stress and moduli in MPa)", NULL);
  o->strain_bin = defaults.strain_bin;
  PetscCall(PetscOptionsReal("-stats_strain_bin", "Width of the strain bins of the average curve and E(eps) (fraction)", NULL, o->strain_bin, &o->strain_bin, NULL));
  o->fit_strain_max = defaults.fit_strain_max;
  PetscCall(PetscOptionsReal("-stats_fit_strain_max", "Upper end of the E(eps) fit range (fraction); 0: up to the peak, less the softening before it", NULL, o->fit_strain_max, &o->fit_strain_max, NULL));
  o->fit_modulus_fraction = defaults.fit_modulus_fraction;
  PetscCall(PetscOptionsReal("-stats_fit_modulus_fraction", "Automatic fit range: ends before the first bin after the largest E(eps) whose E is below this fraction of it", NULL, o->fit_modulus_fraction, &o->fit_modulus_fraction, NULL));
  o->confidence = defaults.confidence;
  PetscCall(PetscOptionsReal("-stats_confidence", "Level of the Weibull confidence intervals and band (fraction)", NULL, o->confidence, &o->confidence, NULL));
  o->bootstrap = defaults.bootstrap;
  PetscCall(PetscOptionsInt("-stats_bootstrap", "Parametric bootstrap replicates for the Weibull goodness-of-fit p-values and interval thresholds (0: none, chi^2_1 thresholds)", NULL, o->bootstrap, &o->bootstrap, NULL));
  o->seed = defaults.seed;
  PetscCall(PetscOptionsInt("-seed", "Seed of every random choice (here: the bootstrap draws)", NULL, o->seed, &o->seed, NULL));
  o->plots = defaults.plots;
  PetscCall(PetscOptionsBool("-stats_plots", "Run gnuplot on the plot script it writes (PNG figures)", NULL, o->plots, &o->plots, NULL));
  PetscCall(PetscStrncpy(o->gnuplot, defaults.gnuplot, sizeof(o->gnuplot)));
  PetscCall(PetscOptionsString("-stats_gnuplot", "The gnuplot program", NULL, o->gnuplot, o->gnuplot, sizeof(o->gnuplot), NULL));
  PetscOptionsEnd();
  PetscCheck(o->strain_bin > 0 && o->strain_bin < 10, comm, PETSC_ERR_ARG_OUTOFRANGE, "-stats_strain_bin %g: expected a positive strain (fraction) below 10", (double)o->strain_bin);
  PetscCheck(o->fit_strain_max >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-stats_fit_strain_max %g: expected a strain >= 0 (0: automatic)", (double)o->fit_strain_max);
  PetscCheck(o->fit_modulus_fraction >= 0 && o->fit_modulus_fraction < 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-stats_fit_modulus_fraction %g: expected a fraction in [0, 1)", (double)o->fit_modulus_fraction);
  PetscCheck(o->confidence > 0 && o->confidence < 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-stats_confidence %g: expected a level in (0, 1), e.g. 0.95", (double)o->confidence);
  PetscCheck(o->bootstrap >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-stats_bootstrap %" PetscInt_FMT ": expected a count >= 0", o->bootstrap);
  PetscFunctionReturn(0);
}

static PetscErrorCode Moments(PetscInt n, const PetscReal x[], FNMoments *m)
{
  PetscFunctionBeginUser;
  m->n    = n;
  m->mean = m->sd = m->se = m->cv = m->min = m->max = NAN;
  if (n < 1) PetscFunctionReturn(0);
  m->mean = 0;
  m->min = m->max = x[0];
  for (PetscInt i = 0; i < n; i++) {
    m->mean += x[i] / n;
    m->min = PetscMin(m->min, x[i]);
    m->max = PetscMax(m->max, x[i]);
  }
  if (n >= 2) {
    PetscReal ss = 0;
    for (PetscInt i = 0; i < n; i++) ss += PetscSqr(x[i] - m->mean);
    m->sd = PetscSqrtReal(ss / (n - 1));
    m->se = m->sd / PetscSqrtReal((PetscReal)n);
    if (m->mean != 0) m->cv = m->sd / PetscAbsReal(m->mean);
  }
  PetscFunctionReturn(0);
}

/* The bins to fit: the contiguous run of bins with data from the first, up to
   bin last_allowed (before the peak); then either up to -stats_fit_strain_max
   or, automatically, up to the bin before the first one after the largest
   E(eps) whose E has fallen below fit_modulus_fraction of that largest. */
static void FitRange(const FNStatsOptions *o, PetscInt n_bins, const PetscReal slope[], PetscInt last_allowed, PetscInt *first, PetscInt *count)
{
  const PetscReal w = o->strain_bin;
  PetscInt        f = 0, e;

  *first = 0;
  *count = 0;
  while (f < n_bins && PetscIsNanReal(slope[f])) f++;
  if (f >= n_bins || f > last_allowed) return;
  e = f;
  while (e + 1 < n_bins && e + 1 <= last_allowed && !PetscIsNanReal(slope[e + 1])) e++;
  if (o->fit_strain_max > 0) {
    while (e >= f && (e + 1) * w > o->fit_strain_max + 1e-6 * w) e--;
  } else {
    PetscInt k_max = f;
    for (PetscInt k = f; k <= e; k++)
      if (slope[k] > slope[k_max]) k_max = k;
    for (PetscInt k = k_max + 1; k <= e; k++)
      if (slope[k] < o->fit_modulus_fraction * slope[k_max]) {
        e = k - 1;
        break;
      }
  }
  *first = f;
  *count = PetscMax(0, e - f + 1);
}

/* Fits bins first..first+count-1 of slope; their edges are bin_lo/bin_hi
   (a sample's covered parts) or, when NULL, the nominal bins. */
static PetscErrorCode FitBins(const FNStatsOptions *o, PetscInt first, PetscInt count, const PetscReal slope[], const PetscReal bin_lo[], const PetscReal bin_hi[], FNModulusFit *fit)
{
  PetscReal *lo, *hi;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(PetscMax(count, 1), &lo, PetscMax(count, 1), &hi));
  for (PetscInt j = 0; j < count; j++) {
    lo[j] = bin_lo ? bin_lo[first + j] : (first + j) * o->strain_bin;
    hi[j] = bin_hi ? bin_hi[first + j] : (first + j + 1) * o->strain_bin;
  }
  PetscCall(FNModulusFitBins(count, lo, hi, slope + first, fit));
  fit->first_bin  = first;
  fit->strain_min = count > 0 ? lo[0] : NAN;
  PetscCall(PetscFree2(lo, hi));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckCurve(const FNCurve *c)
{
  PetscFunctionBeginUser;
  /* A left-out sample may have no points (an ensemble sample that failed before its first equilibrium). */
  PetscCheck(c->n >= 1 || c->excluded, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "sample %s: the curve has no points", c->label);
  for (PetscInt i = 0; i < c->n; i++) {
    PetscCheck(!PetscIsInfOrNanReal(c->strain[i]) && !PetscIsInfOrNanReal(c->stress[i]), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "sample %s: point %" PetscInt_FMT " is (%g, %g), expected finite numbers", c->label, i, (double)c->strain[i],
               (double)c->stress[i]);
    PetscCheck(i == 0 || c->strain[i] >= c->strain[i - 1], PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "sample %s: strain decreases at point %" PetscInt_FMT " (%g after %g); expected the loading branch", c->label, i, (double)c->strain[i],
               (double)c->strain[i - 1]);
  }
  PetscFunctionReturn(0);
}

/* sigma_c, the bins and the E(eps) fit of one used sample. */
static PetscErrorCode SampleFit(const FNStatsOptions *o, PetscInt n_bins, const FNCurve *c, FNSampleStats *s)
{
  const PetscReal w = o->strain_bin, tol = 1e-6 * w;
  PetscInt        last_allowed = -1, first, count, points = 0;
  PetscReal      *lo, *hi, range_lo, range_hi;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(PetscMax(n_bins, 1), &lo, PetscMax(n_bins, 1), &hi));
  PetscCall(FNCurveBins(c, w, n_bins, s->bin_stress, s->bin_modulus, lo, hi));
  /* Before the peak: the bins whose covered part ends by the peak strain. */
  for (PetscInt k = 0; k < n_bins; k++)
    if (!PetscIsNanReal(hi[k]) && hi[k] <= s->peak_strain + tol) last_allowed = k;
  FitRange(o, n_bins, s->bin_modulus, last_allowed, &first, &count);
  range_lo = count > 0 ? lo[first] : first * w;
  range_hi = count > 0 ? hi[first + count - 1] : (first + count) * w;
  /* Data points in the fit range, counted once per distinct strain. */
  for (PetscInt i = 0; i < c->n; i++)
    if (c->strain[i] >= range_lo - tol && c->strain[i] <= range_hi + tol && (i == 0 || c->strain[i] > c->strain[i - 1])) points++;
  if (count < FN_FIT_MIN_BINS) {
    PetscCall(FitBins(o, first, 0, s->bin_modulus, NULL, NULL, &s->fit));
    (void)snprintf(s->fit.message, sizeof(s->fit.message),
                   "E(eps) fit not possible: %" PetscInt_FMT " strain bin%s of %g in the fit range (the peak is at strain %g, the curve has %" PetscInt_FMT " points), the fit needs %d; try a smaller -stats_strain_bin", count, count == 1 ? "" : "s",
                   (double)w, (double)s->peak_strain, c->n, FN_FIT_MIN_BINS);
  } else if (points < FN_FIT_MIN_POINTS) {
    PetscCall(FitBins(o, first, 0, s->bin_modulus, NULL, NULL, &s->fit));
    (void)snprintf(s->fit.message, sizeof(s->fit.message), "E(eps) fit not possible: %" PetscInt_FMT " data points in the fit range (strain %g to %g), the fit needs %d", points, (double)range_lo, (double)range_hi, FN_FIT_MIN_POINTS);
  } else
    PetscCall(FitBins(o, first, count, s->bin_modulus, lo, hi, &s->fit));
  PetscCall(PetscFree2(lo, hi));
  PetscFunctionReturn(0);
}

PetscErrorCode FNStatsCompute(PetscInt n, const FNCurve curves[], const FNStatsOptions *options, FNStats *stats_out)
{
  FNStats     st;
  PetscReal   w, strain_end = 0, *x, *y, *common;
  PetscInt    m, k_peak = -1, first, count, full = 0;
  PetscRandom rng;

  PetscFunctionBeginUser;
  PetscCheck(options->strain_bin > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "statistics: strain bin %g, expected a positive width", (double)options->strain_bin);
  PetscCall(PetscNew(&st));
  st->options   = *options;
  st->n_samples = n;
  w             = options->strain_bin;
  for (PetscInt i = 0; i < n; i++) {
    PetscCall(CheckCurve(&curves[i]));
    if (curves[i].excluded) continue;
    st->n_used++;
    strain_end = PetscMax(strain_end, curves[i].strain[curves[i].n - 1]);
  }
  st->n_bins = (PetscInt)PetscFloorReal(strain_end / w + 1e-6);
  m          = st->n_bins;
  PetscCall(PetscMalloc6(m, &st->bin_strain, m, &st->stress_mean, m, &st->stress_se, m, &st->modulus_mean, m, &st->modulus_se, m, &st->bin_count));
  PetscCall(PetscCalloc1(PetscMax(n, 1), &st->samples));
  for (PetscInt i = 0; i < n; i++) {
    FNSampleStats *s = &st->samples[i];

    s->label    = curves[i].label;
    s->excluded = curves[i].excluded;
    s->n_points = curves[i].n;
    s->sigma_c = s->peak_strain = NAN; /* an empty field in the tables */
    if (curves[i].n > 0) PetscCall(FNCurvePeak(&curves[i], &s->sigma_c, &s->peak_strain));
    PetscCall(PetscMalloc2(PetscMax(m, 1), &s->bin_stress, PetscMax(m, 1), &s->bin_modulus));
    for (PetscInt k = 0; k < m; k++) s->bin_stress[k] = s->bin_modulus[k] = NAN;
    if (s->excluded) {
      PetscCall(FitBins(options, 0, 0, s->bin_modulus, NULL, NULL, &s->fit));
      s->fit.status = FN_FIT_EXCLUDED;
      (void)snprintf(s->fit.message, sizeof(s->fit.message), "left out: %s", s->excluded);
    } else
      PetscCall(SampleFit(options, m, &curves[i], s));
  }

  /* The average curve and E(eps): over the used samples covering each bin. */
  for (PetscInt k = 0; k < m; k++) {
    PetscReal sum_s = 0, sum_e = 0, ss_s = 0, ss_e = 0;
    PetscInt  c = 0;

    st->bin_strain[k] = (k + 0.5) * w;
    for (PetscInt i = 0; i < n; i++) {
      const FNSampleStats *s = &st->samples[i];
      if (s->excluded || PetscIsNanReal(s->bin_stress[k])) continue;
      sum_s += s->bin_stress[k];
      sum_e += s->bin_modulus[k];
      c++;
    }
    st->bin_count[k]    = c;
    st->stress_mean[k]  = c ? sum_s / c : NAN;
    st->modulus_mean[k] = c ? sum_e / c : NAN;
    for (PetscInt i = 0; i < n; i++) {
      const FNSampleStats *s = &st->samples[i];
      if (s->excluded || PetscIsNanReal(s->bin_stress[k])) continue;
      ss_s += PetscSqr(s->bin_stress[k] - st->stress_mean[k]);
      ss_e += PetscSqr(s->bin_modulus[k] - st->modulus_mean[k]);
    }
    st->stress_se[k]  = c >= 2 ? PetscSqrtReal(ss_s / (c - 1) / c) : NAN;
    st->modulus_se[k] = c >= 2 ? PetscSqrtReal(ss_e / (c - 1) / c) : NAN;
    full              = PetscMax(full, c);
  }
  /* The average's peak and E* use the bins that every sample covering any
     bin covers (normally all of them: the common strain range), so that a
     sample whose curve ends early does not make a step in the average. */
  st->bin_count_full = full;
  PetscCall(PetscMalloc1(PetscMax(m, 1), &common));
  for (PetscInt k = 0; k < m; k++) {
    common[k] = full > 0 && st->bin_count[k] == full ? st->modulus_mean[k] : NAN;
    if (!PetscIsNanReal(common[k]) && (k_peak < 0 || st->stress_mean[k] > st->stress_mean[k_peak])) k_peak = k;
  }
  st->average_sigma_c     = k_peak >= 0 ? st->stress_mean[k_peak] : NAN;
  st->average_peak_strain = k_peak >= 0 ? st->bin_strain[k_peak] : NAN;
  FitRange(options, m, common, k_peak, &first, &count);
  PetscCall(FitBins(options, first, count, common, NULL, NULL, &st->average_fit));
  PetscCall(PetscFree(common));
  if (count < FN_FIT_MIN_BINS)
    (void)snprintf(st->average_fit.message, sizeof(st->average_fit.message), "E(eps) fit not possible: %" PetscInt_FMT " strain bin%s of %g in the fit range of the average curve, the fit needs %d", count, count == 1 ? "" : "s", (double)w,
                   FN_FIT_MIN_BINS);

  /* Distributions, Weibull, regression. */
  PetscCall(PetscMalloc2(PetscMax(n, 1), &st->E_star_sorted, PetscMax(n, 1), &st->sigma_c_sorted));
  PetscCall(PetscMalloc2(PetscMax(n, 1), &x, PetscMax(n, 1), &y));
  for (PetscInt i = 0; i < n; i++) {
    const FNSampleStats *s = &st->samples[i];
    if (s->excluded) continue;
    st->sigma_c_sorted[st->n_sigma_c++] = s->sigma_c;
    if (s->fit.status != FN_FIT_OK) continue;
    x[st->n_E_star]                   = s->fit.E_star;
    y[st->n_E_star]                   = s->sigma_c;
    st->E_star_sorted[st->n_E_star++] = s->fit.E_star;
  }
  PetscCall(Moments(st->n_E_star, st->E_star_sorted, &st->E_star));
  PetscCall(Moments(st->n_sigma_c, st->sigma_c_sorted, &st->sigma_c));
  PetscCall(FNLinearRegression(st->n_E_star, x, y, &st->regression));
  for (PetscInt i = 0; i < st->n_E_star; i++) y[i] /= x[i];
  PetscCall(Moments(st->n_E_star, y, &st->ratio));
  PetscCall(PetscSortReal(st->n_E_star, st->E_star_sorted));
  PetscCall(PetscSortReal(st->n_sigma_c, st->sigma_c_sorted));
  PetscCall(FNWeibullFit(st->n_sigma_c, st->sigma_c_sorted, options->confidence, &st->weibull));
  PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
  PetscCall(PetscRandomSetType(rng, PETSCRANDER48));
  PetscCall(PetscRandomSetSeed(rng, (unsigned long)options->seed));
  PetscCall(PetscRandomSeed(rng));
  PetscCall(FNWeibullBootstrap(st->n_sigma_c, st->sigma_c_sorted, options->bootstrap, rng, &st->weibull));
  PetscCall(PetscRandomDestroy(&rng));
  PetscCall(PetscFree2(x, y));
  *stats_out = st;
  PetscFunctionReturn(0);
}

PetscErrorCode FNStatsDestroy(FNStats *stats)
{
  FNStats st = *stats;

  PetscFunctionBeginUser;
  if (!st) PetscFunctionReturn(0);
  for (PetscInt i = 0; i < st->n_samples; i++) PetscCall(PetscFree2(st->samples[i].bin_stress, st->samples[i].bin_modulus));
  PetscCall(PetscFree(st->samples));
  PetscCall(PetscFree6(st->bin_strain, st->stress_mean, st->stress_se, st->modulus_mean, st->modulus_se, st->bin_count));
  PetscCall(PetscFree2(st->E_star_sorted, st->sigma_c_sorted));
  PetscCall(PetscFree(st));
  *stats = NULL;
  PetscFunctionReturn(0);
}
