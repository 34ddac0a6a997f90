/* The statistics as a table (stdout) and as CSV files. Every number carries
   its unit: in a column of its own (summary.csv) or in the column name
   (_MPa, _fraction). NaN, a value that cannot be computed, is an empty field
   in the files and "n/a" in the table. */
#include "fibrilnet.h"
#include <math.h>

static const char *StatusName(FNFitStatus status)
{
  switch (status) {
  case FN_FIT_OK:
    return "ok";
  case FN_FIT_TOO_FEW_POINTS:
    return "too_few_points";
  case FN_FIT_FAILED:
    return "fit_failed";
  case FN_FIT_EXCLUDED:
    return "excluded";
  }
  return "unknown";
}

/* A CSV field: empty for NaN. */
static void Field(FILE *f, PetscReal v)
{
  if (!PetscIsInfOrNanReal(v)) fprintf(f, "%.10g", (double)v);
}

/* A CSV text field, quoted when it holds a comma, quote or newline. */
static void Text(FILE *f, const char *s)
{
  if (!s) return;
  if (!strpbrk(s, ",\"\n\r")) {
    fputs(s, f);
    return;
  }
  fputc('"', f);
  for (const char *c = s; *c; c++) {
    if (*c == '"') fputc('"', f);
    fputc(*c == '\n' || *c == '\r' ? ' ' : *c, f);
  }
  fputc('"', f);
}

/* A number for the table, "n/a" for NaN; cycles through a few buffers so one
   printf can hold several. */
static const char *Num(const char *format, PetscReal v)
{
  static char buffers[16][32];
  static int  next = 0;
  char       *b    = buffers[next++ % 16];

  if (PetscIsInfOrNanReal(v))
    snprintf(b, 32, "n/a");
  else
    snprintf(b, 32, format, (double)v);
  return b;
}

static void SummaryRow(FILE *f, const char *quantity, PetscReal value, PetscReal se, PetscReal lo, PetscReal hi, const char *unit, PetscInt n, const char *method)
{
  Text(f, quantity);
  fputc(',', f);
  Field(f, value);
  fputc(',', f);
  Field(f, se);
  fputc(',', f);
  Field(f, lo);
  fputc(',', f);
  Field(f, hi);
  fprintf(f, ",%s,%" PetscInt_FMT ",", unit, n);
  Text(f, method);
  fputc('\n', f);
}

static void MomentRows(FILE *f, const char *name, const FNMoments *m, const char *unit)
{
  char q[64];

  snprintf(q, sizeof(q), "%s_mean", name);
  SummaryRow(f, q, m->mean, m->se, NAN, NAN, unit, m->n, "mean over samples; standard_error = sd/sqrt(n)");
  snprintf(q, sizeof(q), "%s_sd", name);
  SummaryRow(f, q, m->sd, NAN, NAN, NAN, unit, m->n, "sample standard deviation (n - 1)");
  snprintf(q, sizeof(q), "%s_cv", name);
  SummaryRow(f, q, m->cv, NAN, NAN, NAN, "fraction", m->n, "coefficient of variation sd/mean");
  snprintf(q, sizeof(q), "%s_min", name);
  SummaryRow(f, q, m->min, NAN, NAN, NAN, unit, m->n, "");
  snprintf(q, sizeof(q), "%s_max", name);
  SummaryRow(f, q, m->max, NAN, NAN, NAN, unit, m->n, "");
}

static PetscErrorCode WriteSummary(FILE *f, const void *ctx)
{
  const FNStats_s    *st = (const FNStats_s *)ctx;
  const FNModulusFit *a  = &st->average_fit;
  const FNWeibull    *wb = &st->weibull;
  const FNRegression *r  = &st->regression;
  char                method[128];

  PetscFunctionBeginUser;
  fprintf(f, "quantity,value,standard_error,ci_low,ci_high,unit,n,method\n");
  SummaryRow(f, "samples", st->n_samples, NAN, NAN, NAN, "count", st->n_samples, "curves given");
  SummaryRow(f, "samples_used", st->n_used, NAN, NAN, NAN, "count", st->n_used, "curves not excluded");
  SummaryRow(f, "samples_with_E_star", st->n_E_star, NAN, NAN, NAN, "count", st->n_E_star, "samples whose E(eps) fit succeeded");
  SummaryRow(f, "strain_bin", st->options.strain_bin, NAN, NAN, NAN, "fraction", st->n_bins, "bin width of the average curve and E(eps); n = bins");
  MomentRows(f, "E_star", &st->E_star, "MPa");
  MomentRows(f, "sigma_c", &st->sigma_c, "MPa");
  MomentRows(f, "sigma_c_over_E_star", &st->ratio, "fraction");
  SummaryRow(f, "average_sigma_c", st->average_sigma_c, NAN, NAN, NAN, "MPa", st->n_used, "peak of the average curve (bin means)");
  SummaryRow(f, "average_peak_strain", st->average_peak_strain, NAN, NAN, NAN, "fraction", st->n_used, "centre of the bin of that peak");
  SummaryRow(f, "average_E_star", a->E_star, a->E_star_se, NAN, NAN, "MPa", a->n_bins, "fit of the average E(eps); standard_error from s^2 (J^T J)^-1; n = bins fitted");
  SummaryRow(f, "average_E0", a->E0, a->E0_se, NAN, NAN, "MPa", a->n_bins, "fit of the average E(eps)");
  SummaryRow(f, "average_eps0", a->eps0, a->eps0_se, NAN, NAN, "fraction", a->n_bins, "fit of the average E(eps)");
  SummaryRow(f, "average_fit_strain_min", a->strain_min, NAN, NAN, NAN, "fraction", a->n_bins, "lower end of the fit range");
  SummaryRow(f, "average_fit_strain_max", a->strain_max, NAN, NAN, NAN, "fraction", a->n_bins, "upper end of the fit range");
  if (wb->bootstrap >= 20)
    snprintf(method, sizeof(method), "maximum likelihood; ci: profile likelihood at %g, threshold calibrated by %" PetscInt_FMT " bootstrap replicates", (double)wb->confidence, wb->bootstrap);
  else
    snprintf(method, sizeof(method), "maximum likelihood; ci: profile likelihood at %g, threshold chi^2_1", (double)wb->confidence);
  SummaryRow(f, "weibull_shape", wb->shape, NAN, wb->shape_ci[0], wb->shape_ci[1], "dimensionless", wb->n, method);
  SummaryRow(f, "weibull_shape_unbiased", wb->shape_unbiased, NAN, NAN, NAN, "dimensionless", wb->n, "Ross (1994): shape (n - 2)/(n - 0.68)");
  SummaryRow(f, "weibull_scale", wb->scale, NAN, wb->scale_ci[0], wb->scale_ci[1], "MPa", wb->n, method);
  SummaryRow(f, "weibull_ci_threshold_shape", wb->ci_threshold[0], NAN, NAN, NAN, "dimensionless", wb->n, "likelihood-ratio threshold of the shape interval (chi^2_1: 3.84 at 0.95)");
  SummaryRow(f, "weibull_ci_threshold_scale", wb->ci_threshold[1], NAN, NAN, NAN, "dimensionless", wb->n, "likelihood-ratio threshold of the scale interval and the band");
  SummaryRow(f, "weibull_log_likelihood", wb->log_likelihood, NAN, NAN, NAN, "dimensionless", wb->n, "at the fit, densities in 1/MPa");
  SummaryRow(f, "anderson_darling_A2", wb->anderson_darling, NAN, NAN, NAN, "dimensionless", wb->n, "against the fitted Weibull");
  snprintf(method, sizeof(method), "parametric bootstrap, %" PetscInt_FMT " replicates refitted", wb->bootstrap);
  SummaryRow(f, "anderson_darling_p", wb->ad_p, NAN, NAN, NAN, "fraction", wb->n, method);
  SummaryRow(f, "kolmogorov_smirnov_D", wb->kolmogorov_smirnov, NAN, NAN, NAN, "fraction", wb->n, "against the fitted Weibull");
  SummaryRow(f, "kolmogorov_smirnov_p", wb->ks_p, NAN, NAN, NAN, "fraction", wb->n, method);
  SummaryRow(f, "regression_slope", r->slope, r->slope_se, NAN, NAN, "MPa/MPa", r->n, "least squares sigma_c = intercept + slope E*");
  SummaryRow(f, "regression_intercept", r->intercept, r->intercept_se, NAN, NAN, "MPa", r->n, "least squares sigma_c = intercept + slope E*");
  SummaryRow(f, "regression_residual_sd", r->residual_sd, NAN, NAN, NAN, "MPa", r->n, "sqrt(SSE/(n - 2))");
  SummaryRow(f, "pearson_r", r->r, NAN, NAN, NAN, "dimensionless", r->n, "correlation of sigma_c and E*");
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteSamples(FILE *f, const void *ctx)
{
  const FNStats_s *st = (const FNStats_s *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "sample,points,peak_strain_fraction,sigma_c_MPa,E_star_MPa,E_star_se_MPa,E0_MPa,E0_se_MPa,eps0_fraction,eps0_se_fraction,fit_rms_MPa,fit_strain_min_fraction,fit_strain_max_fraction,fit_bins,plateau_reached,status,note\n");
  for (PetscInt i = 0; i < st->n_samples; i++) {
    const FNSampleStats *s    = &st->samples[i];
    const FNModulusFit  *fit  = &s->fit;
    const PetscBool      have = (PetscBool)(fit->status == FN_FIT_OK);
    const PetscReal      v[]  = {s->peak_strain, s->sigma_c, fit->E_star, fit->E_star_se, fit->E0, fit->E0_se, fit->eps0, fit->eps0_se, fit->rms};

    Text(f, s->label);
    fprintf(f, ",%" PetscInt_FMT, s->n_points);
    for (size_t k = 0; k < PETSC_STATIC_ARRAY_LENGTH(v); k++) {
      fputc(',', f);
      Field(f, k < 2 || have ? v[k] : NAN);
    }
    fputc(',', f);
    Field(f, fit->n_bins > 0 ? fit->strain_min : NAN);
    fputc(',', f);
    Field(f, fit->n_bins > 0 ? fit->strain_max : NAN);
    fprintf(f, ",%" PetscInt_FMT ",%s,%s,", fit->n_bins, have ? (fit->plateau ? "yes" : "no") : "", StatusName(fit->status));
    Text(f, fit->message);
    fputc('\n', f);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteAverage(FILE *f, const void *ctx)
{
  const FNStats_s    *st  = (const FNStats_s *)ctx;
  const FNModulusFit *fit = &st->average_fit;
  const PetscReal     w   = st->options.strain_bin;

  PetscFunctionBeginUser;
  fprintf(f, "strain_low_fraction,strain_high_fraction,strain_fraction,curves,stress_mean_MPa,stress_se_MPa,E_mean_MPa,E_se_MPa,E_fit_MPa,in_fit\n");
  for (PetscInt k = 0; k < st->n_bins; k++) {
    PetscReal model = NAN, phi, dphi;

    if (fit->status == FN_FIT_OK) {
      FNModulusBinAverage(k * w, (k + 1) * w, fit->eps0, &phi, &dphi);
      model = fit->E0 * phi + fit->E_star * (1 - phi);
    }
    fprintf(f, "%.10g,%.10g,%.10g,%" PetscInt_FMT ",", (double)(k * w), (double)((k + 1) * w), (double)st->bin_strain[k], st->bin_count[k]);
    Field(f, st->stress_mean[k]);
    fputc(',', f);
    Field(f, st->stress_se[k]);
    fputc(',', f);
    Field(f, st->modulus_mean[k]);
    fputc(',', f);
    Field(f, st->modulus_se[k]);
    fputc(',', f);
    Field(f, model);
    fprintf(f, ",%d\n", fit->status == FN_FIT_OK && k >= fit->first_bin && k < fit->first_bin + fit->n_bins ? 1 : 0);
  }
  PetscFunctionReturn(0);
}

/* Per used sample and bin with data: sample_index is 1-based over the used samples (the plots' index). */
static PetscErrorCode WriteModulusSamples(FILE *f, const void *ctx)
{
  const FNStats_s *st    = (const FNStats_s *)ctx;
  PetscInt         index = 0;

  PetscFunctionBeginUser;
  fprintf(f, "sample_index,sample,strain_fraction,stress_mean_MPa,E_MPa,in_fit,before_peak\n");
  for (PetscInt i = 0; i < st->n_samples; i++) {
    const FNSampleStats *s = &st->samples[i];
    if (s->excluded) continue;
    index++;
    for (PetscInt k = 0; k < st->n_bins; k++) {
      if (PetscIsNanReal(s->bin_modulus[k])) continue;
      fprintf(f, "%" PetscInt_FMT ",", index);
      Text(f, s->label);
      fprintf(f, ",%.10g,%.10g,%.10g,%d,%d\n", (double)st->bin_strain[k], (double)s->bin_stress[k], (double)s->bin_modulus[k], s->fit.status == FN_FIT_OK && k >= s->fit.first_bin && k < s->fit.first_bin + s->fit.n_bins ? 1 : 0,
              (k + 1) * st->options.strain_bin <= s->peak_strain * (1 + 1e-9) + 1e-6 * st->options.strain_bin ? 1 : 0);
    }
  }
  PetscFunctionReturn(0);
}

typedef struct {
  const FNStats_s *st;
  const FNCurve   *curves;
} CurvesContext;

static PetscErrorCode WriteCurves(FILE *f, const void *ctx)
{
  const CurvesContext *c     = (const CurvesContext *)ctx;
  PetscInt             index = 0;

  PetscFunctionBeginUser;
  fprintf(f, "sample_index,sample,strain_fraction,stress_MPa\n");
  for (PetscInt i = 0; i < c->st->n_samples; i++) {
    const FNCurve *curve = &c->curves[i];
    if (curve->excluded) continue;
    index++;
    for (PetscInt p = 0; p < curve->n; p++) {
      fprintf(f, "%" PetscInt_FMT ",", index);
      Text(f, curve->label);
      fprintf(f, ",%.10g,%.10g\n", (double)curve->strain[p], (double)curve->stress[p]);
    }
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteECDFEStar(FILE *f, const void *ctx)
{
  const FNStats_s *st = (const FNStats_s *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "rank,E_star_MPa,cdf_fraction\n");
  for (PetscInt i = 0; i < st->n_E_star; i++) fprintf(f, "%" PetscInt_FMT ",%.10g,%.10g\n", i + 1, (double)st->E_star_sorted[i], (double)(i + 1) / st->n_E_star);
  PetscFunctionReturn(0);
}

static PetscReal WeibullCDF(const FNWeibull *w, PetscReal x)
{
  return w->fitted ? -expm1(-PetscPowReal(x / w->scale, w->shape)) : NAN;
}

static PetscErrorCode WriteECDFSigma(FILE *f, const void *ctx)
{
  const FNStats_s *st = (const FNStats_s *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "rank,sigma_c_MPa,cdf_fraction,weibull_cdf_fraction\n");
  for (PetscInt i = 0; i < st->n_sigma_c; i++) {
    fprintf(f, "%" PetscInt_FMT ",%.10g,%.10g,", i + 1, (double)st->sigma_c_sorted[i], (double)(i + 1) / st->n_sigma_c);
    Field(f, WeibullCDF(&st->weibull, st->sigma_c_sorted[i]));
    fputc('\n', f);
  }
  PetscFunctionReturn(0);
}

/* Weibull plot coordinates: Bernard's median ranks (i - 0.3)/(n + 0.4). */
static PetscErrorCode WriteWeibullPoints(FILE *f, const void *ctx)
{
  const FNStats_s *st = (const FNStats_s *)ctx;
  const PetscInt   n  = st->n_sigma_c;

  PetscFunctionBeginUser;
  fprintf(f, "rank,sigma_c_MPa,median_rank_fraction,ln_sigma_c,weibull_y\n");
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal F = (i + 1 - 0.3) / (n + 0.4), x = st->sigma_c_sorted[i];
    fprintf(f, "%" PetscInt_FMT ",%.10g,%.10g,", i + 1, (double)x, (double)F);
    Field(f, x > 0 ? log(x) : NAN);
    fprintf(f, ",%.10g\n", (double)log(-log1p(-F)));
  }
  PetscFunctionReturn(0);
}

#define BAND_POINTS 121

typedef struct {
  PetscReal        q[BAND_POINTS], F_lo[BAND_POINTS], F_hi[BAND_POINTS];
  const FNWeibull *w;
} Band;

static PetscErrorCode WriteWeibullFit(FILE *f, const void *ctx)
{
  const Band *b = (const Band *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "sigma_c_MPa,cdf_fraction,cdf_low_fraction,cdf_high_fraction,weibull_y,weibull_y_low,weibull_y_high\n");
  for (PetscInt j = 0; j < BAND_POINTS; j++) {
    const PetscReal F = WeibullCDF(b->w, b->q[j]);
    fprintf(f, "%.10g,", (double)b->q[j]);
    Field(f, F);
    fputc(',', f);
    Field(f, b->F_lo[j]);
    fputc(',', f);
    Field(f, b->F_hi[j]);
    fputc(',', f);
    Field(f, log(-log1p(-F)));
    fputc(',', f);
    Field(f, log(-log1p(-b->F_lo[j])));
    fputc(',', f);
    Field(f, log(-log1p(-b->F_hi[j])));
    fputc('\n', f);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNStatsWrite(MPI_Comm comm, FNStats st, const FNCurve curves[], const char dir[])
{
  PetscMPIInt   rank;
  char          path[PETSC_MAX_PATH_LEN];
  CurvesContext cc = {st, curves};
  Band          band;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank) PetscFunctionReturn(0);
  PetscCall(FNMakeDirectory(dir));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/summary.csv", dir));
  PetscCall(FNFileWrite(path, WriteSummary, st));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/samples.csv", dir));
  PetscCall(FNFileWrite(path, WriteSamples, st));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/average.csv", dir));
  PetscCall(FNFileWrite(path, WriteAverage, st));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/modulus_samples.csv", dir));
  PetscCall(FNFileWrite(path, WriteModulusSamples, st));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/curves.csv", dir));
  PetscCall(FNFileWrite(path, WriteCurves, &cc));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/ecdf_E_star.csv", dir));
  PetscCall(FNFileWrite(path, WriteECDFEStar, st));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/ecdf_sigma_c.csv", dir));
  PetscCall(FNFileWrite(path, WriteECDFSigma, st));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/weibull.csv", dir));
  PetscCall(FNFileWrite(path, WriteWeibullPoints, st));
  /* The fitted CDF and its band from 0.8 min to 1.15 max, log-spaced. */
  band.w = &st->weibull;
  for (PetscInt j = 0; j < BAND_POINTS; j++) band.q[j] = band.F_lo[j] = band.F_hi[j] = NAN;
  if (st->weibull.fitted) {
    const PetscReal lo = log(0.8 * st->sigma_c_sorted[0]), hi = log(1.15 * st->sigma_c_sorted[st->n_sigma_c - 1]);
    for (PetscInt j = 0; j < BAND_POINTS; j++) band.q[j] = exp(lo + (hi - lo) * j / (BAND_POINTS - 1));
    PetscCall(FNWeibullBand(st->n_sigma_c, st->sigma_c_sorted, &st->weibull, BAND_POINTS, band.q, band.F_lo, band.F_hi));
  }
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/weibull_fit.csv", dir));
  if (st->weibull.fitted)
    PetscCall(FNFileWrite(path, WriteWeibullFit, &band));
  else
    (void)remove(path);
  PetscCall(FNStatsWritePlots(st, dir));
  PetscFunctionReturn(0);
}

/* ------------------------------------------------------------------ table */

PetscErrorCode FNStatsView(FNStats st, PetscViewer viewer)
{
  const FNWeibull    *wb    = &st->weibull;
  const FNRegression *r     = &st->regression;
  int                 width = 8;
  PetscInt            notes = 0;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < st->n_samples; i++) width = PetscMax(width, PetscMin(32, (int)strlen(st->samples[i].label)));
  PetscCall(PetscViewerASCIIPrintf(viewer, "Statistics of %" PetscInt_FMT " curve%s (%" PetscInt_FMT " used); strain bins of %s; E(eps) = E0 + (E* - E0)(1 - exp(-eps/eps0)) fitted by least squares (TAO brgn)\n\n", st->n_samples,
                                   st->n_samples == 1 ? "" : "s", st->n_used, Num("%g", st->options.strain_bin)));
  PetscCall(PetscViewerASCIIPrintf(viewer, "%-*s %7s %11s %9s %9s %8s %9s %10s %13s  %s\n", width, "sample", "points", "peak strain", "sigma_c", "E*", "SE(E*)", "E0", "eps0", "fit range", "status"));
  PetscCall(PetscViewerASCIIPrintf(viewer, "%-*s %7s %11s %9s %9s %8s %9s %10s %13s\n", width, "", "", "(fraction)", "(MPa)", "(MPa)", "(MPa)", "(MPa)", "(fraction)", "(strain)"));
  for (PetscInt i = 0; i < st->n_samples; i++) {
    const FNModulusFit *fit       = &st->samples[i].fit;
    const PetscBool     have      = (PetscBool)(fit->status == FN_FIT_OK);
    const char         *label     = st->samples[i].label;
    char                range[32] = "n/a";

    if (fit->n_bins > 0) snprintf(range, sizeof(range), "%.3g-%.3g", (double)fit->strain_min, (double)fit->strain_max);
    PetscCall(PetscViewerASCIIPrintf(viewer, "%-*.*s %7" PetscInt_FMT " %11s %9s %9s %8s %9s %10s %13s  %s\n", width, width, label, st->samples[i].n_points, Num("%.4f", st->samples[i].peak_strain), Num("%.4g", st->samples[i].sigma_c),
                                     Num("%.4g", have ? fit->E_star : NAN), Num("%.2g", have ? fit->E_star_se : NAN), Num("%.4g", have ? fit->E0 : NAN), Num("%.4g", have ? fit->eps0 : NAN), range, StatusName(fit->status)));
  }
  {
    const FNModulusFit *fit       = &st->average_fit;
    const PetscBool     have      = (PetscBool)(fit->status == FN_FIT_OK);
    char                range[32] = "n/a";
    if (fit->n_bins > 0) snprintf(range, sizeof(range), "%.3g-%.3g", (double)fit->strain_min, (double)fit->strain_max);
    PetscCall(PetscViewerASCIIPrintf(viewer, "%-*s %7s %11s %9s %9s %8s %9s %10s %13s  %s\n", width, "average", "", Num("%.4f", st->average_peak_strain), Num("%.4g", st->average_sigma_c), Num("%.4g", have ? fit->E_star : NAN),
                                     Num("%.2g", have ? fit->E_star_se : NAN), Num("%.4g", have ? fit->E0 : NAN), Num("%.4g", have ? fit->eps0 : NAN), range, StatusName(fit->status)));
  }
  PetscCall(PetscViewerASCIIPrintf(viewer, "\n%-22s %4s %10s %10s %8s %10s %10s %10s\n", "over samples", "n", "mean", "sd", "CV", "SE(mean)", "min", "max"));
  {
    const FNMoments *m[3]    = {&st->E_star, &st->sigma_c, &st->ratio};
    const char      *name[3] = {"E* (MPa)", "sigma_c (MPa)", "sigma_c/E* (fraction)"};
    for (int j = 0; j < 3; j++)
      PetscCall(PetscViewerASCIIPrintf(viewer, "%-22s %4" PetscInt_FMT " %10s %10s %8s %10s %10s %10s\n", name[j], m[j]->n, Num("%.4g", m[j]->mean), Num("%.3g", m[j]->sd), Num("%.3f", m[j]->cv), Num("%.3g", m[j]->se), Num("%.4g", m[j]->min),
                                       Num("%.4g", m[j]->max)));
  }
  PetscCall(PetscViewerASCIIPrintf(viewer, "\nWeibull fit of sigma_c, P = 1 - exp(-(sigma_c/sigma_0)^k), maximum likelihood, n = %" PetscInt_FMT ":\n", wb->n));
  if (wb->fitted) {
    char how[96];
    if (wb->bootstrap >= 20)
      snprintf(how, sizeof(how), "profile likelihood, threshold %.3g from the bootstrap", (double)wb->ci_threshold[0]);
    else
      snprintf(how, sizeof(how), "profile likelihood, threshold chi^2_1 = %.3g", (double)wb->ci_threshold[0]);
    PetscCall(PetscViewerASCIIPrintf(viewer, "  shape k                 %-9s (%s%% CI %s to %s, %s)\n", Num("%.4g", wb->shape), Num("%g", 100 * wb->confidence), Num("%.4g", wb->shape_ci[0]), Num("%.4g", wb->shape_ci[1]), how));
    PetscCall(PetscViewerASCIIPrintf(viewer, "  shape k, bias-corrected %-9s (Ross: k (n - 2)/(n - 0.68))\n", Num("%.4g", wb->shape_unbiased)));
    if (wb->bootstrap >= 20)
      snprintf(how, sizeof(how), "profile likelihood, threshold %.3g from the bootstrap", (double)wb->ci_threshold[1]);
    else
      snprintf(how, sizeof(how), "profile likelihood, threshold chi^2_1 = %.3g", (double)wb->ci_threshold[1]);
    PetscCall(PetscViewerASCIIPrintf(viewer, "  scale sigma_0           %s MPa (%s%% CI %s to %s MPa, %s)\n", Num("%.4g", wb->scale), Num("%g", 100 * wb->confidence), Num("%.4g", wb->scale_ci[0]), Num("%.4g", wb->scale_ci[1]), how));
    PetscCall(PetscViewerASCIIPrintf(viewer, "  Anderson-Darling        A2 = %s, p = %s (parametric bootstrap, %" PetscInt_FMT " replicates)\n", Num("%.3g", wb->anderson_darling), Num("%.3g", wb->ad_p), wb->bootstrap));
    PetscCall(PetscViewerASCIIPrintf(viewer, "  Kolmogorov-Smirnov      D = %s (fraction), p = %s (parametric bootstrap)\n", Num("%.3g", wb->kolmogorov_smirnov), Num("%.3g", wb->ks_p)));
  } else
    PetscCall(PetscViewerASCIIPrintf(viewer, "  n/a: %s\n", wb->message));
  PetscCall(PetscViewerASCIIPrintf(viewer, "\nRegression sigma_c = a + b E* (least squares, n = %" PetscInt_FMT "):\n", r->n));
  if (r->fitted) {
    PetscCall(PetscViewerASCIIPrintf(viewer, "  slope b                 %s +- %s (MPa/MPa, a fraction)\n", Num("%.4g", r->slope), Num("%.2g", r->slope_se)));
    PetscCall(PetscViewerASCIIPrintf(viewer, "  intercept a             %s +- %s MPa\n", Num("%.4g", r->intercept), Num("%.2g", r->intercept_se)));
    PetscCall(PetscViewerASCIIPrintf(viewer, "  Pearson r               %s\n", Num("%.3f", r->r)));
  } else
    PetscCall(PetscViewerASCIIPrintf(viewer, "  n/a: %s\n", r->message));
  for (PetscInt i = -1; i < st->n_samples; i++) {
    const FNModulusFit *fit = i < 0 ? &st->average_fit : &st->samples[i].fit;
    if (!fit->message[0]) continue;
    if (!notes++) PetscCall(PetscViewerASCIIPrintf(viewer, "\nNotes:\n"));
    PetscCall(PetscViewerASCIIPrintf(viewer, "  %s: %s\n", i < 0 ? "average" : st->samples[i].label, fit->message));
  }
  PetscFunctionReturn(0);
}
