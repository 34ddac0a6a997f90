/* The statistics module against answers known in closed form or by
   construction: the normal quantile and the root finder; the regression on a
   hand-computed case and an exact line; Anderson-Darling and KS statistics of
   a fixed sample; the Weibull MLE on a large synthetic sample, the coverage of
   its 95 % profile-likelihood intervals over 200 repeated draws, Ross's
   correction removing the small-sample bias of the shape, the bootstrap
   p-values (calibrated under the null, small for a bimodal sample) and the
   band; the bin average of the exponential (series against closed form, its
   derivative against differences); the bins of piecewise-linear curves (a
   kink and a vertical drop inside a bin); the E(eps) fit recovering known
   parameters from exact bins, from a densely sampled curve and from noisy
   bins; too few bins and a plateau not reached reported; the whole analysis
   of synthetic curves with known E* and sigma_c, a short curve and an
   excluded one, run twice with identical results, and its files. */
#include "fibrilnet.h"
#include <unistd.h>
#include "check.h"
#include <math.h>
#include <sys/stat.h>

static PetscReal CosMinusX(PetscReal x, void *ctx)
{
  return cos(x) - x;
}

static PetscErrorCode CheckUtilities(void)
{
  PetscReal root;

  PetscFunctionBeginUser;
  CheckReport(CheckClose(FNNormalQuantile(0.975), 1.959963984540054, 1e-12, 1) && CheckClose(FNNormalQuantile(0.5), 0, 1e-14, 1) && CheckClose(FNNormalQuantile(0.025), -1.959963984540054, 1e-12, 1), "normal_quantile", "Phi^-1(0.975) = %.17g",
              (double)FNNormalQuantile(0.975));
  PetscCall(FNRootBracketed(CosMinusX, NULL, 0, 1, 1e-15, &root));
  CheckReport(CheckClose(root, 0.7390851332151607, 1e-14, 1), "root_bracketed", "root of cos x = x: %.17g", (double)root);
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckRegression(void)
{
  const PetscReal x[5] = {1, 2, 3, 4, 5}, y[5] = {2.1, 3.9, 6.2, 7.8, 10.1};
  PetscReal       line[5];
  FNRegression    r;

  PetscFunctionBeginUser;
  /* By hand: mean x 3, Sxx 10, Sxy 19.9, so b = 1.99, a = 6.02 - 3 b = 0.05;
     residuals 0.06, -0.13, 0.18, -0.21, 0.10, SSE 0.107, s^2 = SSE/3;
     SE(b) = sqrt(s^2/Sxx), SE(a) = sqrt(s^2 (1/5 + 9/10)); Syy = 39.708. */
  PetscCall(FNLinearRegression(5, x, y, &r));
  CheckReport((PetscBool)(r.fitted && CheckClose(r.slope, 1.99, 1e-13, 1) && CheckClose(r.intercept, 0.05, 1e-12, 1) && CheckClose(r.slope_se, PetscSqrtReal(0.107 / 3 / 10), 1e-10, 1) &&
                          CheckClose(r.intercept_se, PetscSqrtReal(0.107 / 3 * 1.1), 1e-10, 1) && CheckClose(r.r, 19.9 / PetscSqrtReal(10 * 39.708), 1e-12, 1) && CheckClose(r.residual_sd, PetscSqrtReal(0.107 / 3), 1e-10, 1)),
              "regression_closed_form", "slope %.17g +- %.17g, intercept %.17g +- %.17g, r %.17g", (double)r.slope, (double)r.slope_se, (double)r.intercept, (double)r.intercept_se, (double)r.r);
  for (int i = 0; i < 5; i++) line[i] = 2 + 3 * x[i];
  PetscCall(FNLinearRegression(5, x, line, &r));
  CheckReport((PetscBool)(r.fitted && CheckClose(r.slope, 3, 1e-14, 1) && CheckClose(r.intercept, 2, 1e-13, 1) && r.slope_se < 1e-13 && CheckClose(r.r, 1, 1e-14, 1)), "regression_exact_line", "slope %.17g intercept %.17g se %g r %.17g",
              (double)r.slope, (double)r.intercept, (double)r.slope_se, (double)r.r);
  PetscCall(FNLinearRegression(2, x, y, &r));
  CheckReport((PetscBool)(!r.fitted && PetscIsNanReal(r.slope) && strstr(r.message, "at least 3")), "regression_too_few_samples", "fitted %d, message \"%s\"", (int)r.fitted, r.message);
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckGoodnessStatistics(void)
{
  const PetscReal u[5] = {0.1, 0.3, 0.5, 0.7, 0.9};
  /* A^2 = -n - (1/n) sum (2i - 1)[ln u_i + ln(1 - u_(n+1-i))]; for this symmetric
     sample = -5 + (2/5)(ln 0.1 + 3 ln 0.3 + 5 ln 0.5 + 7 ln 0.7 + 9 ln 0.9). */
  const PetscReal A2 = -5 - 0.4 * (log(0.1) + 3 * log(0.3) + 5 * log(0.5) + 7 * log(0.7) + 9 * log(0.9));

  PetscFunctionBeginUser;
  CheckReport(CheckClose(FNAndersonDarling(5, u), A2, 1e-13, 1) && CheckClose(A2, 0.13008346290525719, 1e-12, 1), "anderson_darling_closed_form", "A2 %.17g, want %.17g", (double)FNAndersonDarling(5, u), (double)A2);
  CheckReport(CheckClose(FNKolmogorovSmirnov(5, u), 0.1, 1e-14, 1), "kolmogorov_smirnov_closed_form", "D %.17g, want 0.1", (double)FNKolmogorovSmirnov(5, u));
  PetscFunctionReturn(0);
}

/* n draws of Weibull(k, scale) by inversion. */
static PetscErrorCode DrawWeibull(PetscRandom rng, PetscInt n, PetscReal k, PetscReal scale, PetscReal x[])
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++) {
    PetscReal v = 0;
    while (!(v > 0)) PetscCall(PetscRandomGetValueReal(rng, &v));
    x[i] = scale * PetscPowReal(-log(v), 1 / k);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckWeibull(PetscRandom rng)
{
  const PetscInt n_big = 5000, repeats = 200, n_small = 15, n_bias = 10, bias_repeats = 2000;
  PetscReal     *x, F[3], q[3], lo[3], hi[3];
  PetscInt       shape_hits = 0, scale_hits = 0, chi2_shape_hits = 0, chi2_scale_hits = 0, ordered = 0, small_p = 0;
  PetscReal      mean_mle = 0, mean_ross = 0, threshold_mean = 0;
  FNWeibull      w;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(n_big, &x));
  PetscCall(DrawWeibull(rng, n_big, 4, 30, x));
  PetscCall(FNWeibullFit(n_big, x, 0.95, &w));
  /* Asymptotic standard errors: k 0.78 k/sqrt(n) (1.1 %), scale 1.05/(k sqrt(n)) (0.37 %). */
  CheckReport((PetscBool)(w.fitted && CheckClose(w.shape, 4, 0.05, 4) && CheckClose(w.scale, 30, 0.015, 30) && w.shape_ci[0] < w.shape && w.shape < w.shape_ci[1] && w.scale_ci[0] < w.scale && w.scale < w.scale_ci[1]),
              "weibull_mle_recovers_shape_scale", "n %" PetscInt_FMT ": k %g [%g, %g] (want 4), scale %g [%g, %g] (want 30)", n_big, (double)w.shape, (double)w.shape_ci[0], (double)w.shape_ci[1], (double)w.scale, (double)w.scale_ci[0],
              (double)w.scale_ci[1]);
  CheckReport((PetscBool)(w.shape_ci[1] - w.shape_ci[0] < 0.25 && w.shape_ci[1] - w.shape_ci[0] > 0.12), "weibull_ci_width_plausible", "k interval [%g, %g] at n %" PetscInt_FMT " (expected width ~ 2 1.96 0.78 k/sqrt(n) = 0.17)",
              (double)w.shape_ci[0], (double)w.shape_ci[1], n_big);
  {
    /* The band holds the fitted CDF. */
    for (int j = 0; j < 3; j++) {
      q[j] = 30 * (0.5 + 0.5 * j);
      F[j] = -expm1(-PetscPowReal(q[j] / w.scale, w.shape));
    }
    PetscCall(FNWeibullBand(n_big, x, &w, 3, q, lo, hi));
    CheckReport((PetscBool)(lo[0] < F[0] && F[0] < hi[0] && lo[1] < F[1] && F[1] < hi[1] && lo[2] < F[2] && F[2] < hi[2] && hi[1] - lo[1] < 0.05), "weibull_band_holds_fit", "F(30) %g in [%g, %g]", (double)F[1], (double)lo[1], (double)hi[1]);
  }

  /* Coverage over repeated draws: the intervals as the analysis reports them
     (thresholds calibrated by 199 bootstrap replicates), and with the plain
     chi^2_1 threshold, which undercovers a little at small n. */
  for (PetscInt rep = 0; rep < repeats; rep++) {
    PetscCall(DrawWeibull(rng, n_small, 3, 20, x));
    PetscCall(FNWeibullFit(n_small, x, 0.95, &w));
    if (!w.fitted) continue;
    if (w.shape_ci[0] <= 3 && 3 <= w.shape_ci[1]) chi2_shape_hits++;
    if (w.scale_ci[0] <= 20 && 20 <= w.scale_ci[1]) chi2_scale_hits++;
    PetscCall(FNWeibullBootstrap(n_small, x, 199, rng, &w));
    if (w.shape_ci[0] <= 3 && 3 <= w.shape_ci[1]) shape_hits++;
    if (w.scale_ci[0] <= 20 && 20 <= w.scale_ci[1]) scale_hits++;
    if (w.shape_ci[0] < w.shape && w.shape < w.shape_ci[1] && w.scale_ci[0] < w.scale && w.scale < w.scale_ci[1]) ordered++;
    threshold_mean += w.ci_threshold[0] / repeats;
  }
  CheckReport((PetscBool)(shape_hits >= 0.90 * repeats && shape_hits <= 0.99 * repeats), "weibull_shape_ci_coverage", "95 %% intervals of k covered the truth in %" PetscInt_FMT " of %" PetscInt_FMT " draws of n = %" PetscInt_FMT, shape_hits, repeats,
              n_small);
  CheckReport((PetscBool)(scale_hits >= 0.90 * repeats && scale_hits <= 0.99 * repeats), "weibull_scale_ci_coverage", "95 %% intervals of the scale covered the truth in %" PetscInt_FMT " of %" PetscInt_FMT " draws of n = %" PetscInt_FMT, scale_hits,
              repeats, n_small);
  CheckReport((PetscBool)(chi2_shape_hits >= 0.85 * repeats && chi2_shape_hits <= 0.99 * repeats && chi2_scale_hits >= 0.85 * repeats && chi2_scale_hits <= 0.99 * repeats), "weibull_chi2_ci_coverage",
              "chi^2_1 intervals: k %" PetscInt_FMT ", scale %" PetscInt_FMT " of %" PetscInt_FMT, chi2_shape_hits, chi2_scale_hits, repeats);
  CheckReport((PetscBool)(ordered == repeats && threshold_mean > 3.9 && threshold_mean < 5.5), "weibull_ci_around_estimate",
              "%" PetscInt_FMT " of %" PetscInt_FMT " fits had the estimate inside its intervals; mean calibrated threshold %g (chi^2_1: 3.84)", ordered, repeats, (double)threshold_mean);

  /* The MLE of k is biased upwards at small n (about (n - 0.68)/(n - 2), 16 %
     at n = 10); Ross's factor takes it out. */
  for (PetscInt rep = 0; rep < bias_repeats; rep++) {
    PetscCall(DrawWeibull(rng, n_bias, 5, 1, x));
    PetscCall(FNWeibullFit(n_bias, x, 0.95, &w));
    mean_mle += w.shape / bias_repeats;
    mean_ross += w.shape_unbiased / bias_repeats;
  }
  CheckReport((PetscBool)(mean_mle > 5 * 1.08 && CheckClose(mean_ross, 5, 0.03, 5)), "weibull_ross_removes_bias", "n = %" PetscInt_FMT ", k = 5 over %" PetscInt_FMT " draws: mean MLE %g, mean corrected %g", n_bias, bias_repeats, (double)mean_mle,
              (double)mean_ross);

  /* Goodness of fit: p-values of Weibull samples are not concentrated below
     0.1; a bimodal sample is rejected. */
  for (PetscInt rep = 0; rep < 40; rep++) {
    PetscCall(DrawWeibull(rng, 20, 4, 30, x));
    PetscCall(FNWeibullFit(20, x, 0.95, &w));
    PetscCall(FNWeibullBootstrap(20, x, 99, rng, &w));
    if (w.ad_p <= 0.1) small_p++;
  }
  CheckReport((PetscBool)(small_p <= 10), "weibull_gof_calibrated_under_null", "%" PetscInt_FMT " of 40 Weibull samples had an Anderson-Darling p <= 0.1 (expected about 4)", small_p);
  for (PetscInt i = 0; i < 30; i++) x[i] = (i % 2 ? 40 : 10) * (1 + 0.01 * i / 30.0);
  PetscCall(FNWeibullFit(30, x, 0.95, &w));
  PetscCall(FNWeibullBootstrap(30, x, 199, rng, &w));
  CheckReport((PetscBool)(w.bootstrap == 199 && w.ad_p < 0.02 && w.ks_p < 0.05 && w.anderson_darling > 1), "weibull_gof_rejects_bimodal", "A2 %g p %g, D %g p %g (%" PetscInt_FMT " replicates)", (double)w.anderson_darling, (double)w.ad_p,
              (double)w.kolmogorov_smirnov, (double)w.ks_p, w.bootstrap);

  for (int i = 0; i < 5; i++) x[i] = 7;
  PetscCall(FNWeibullFit(5, x, 0.95, &w));
  CheckReport((PetscBool)(!w.fitted && strstr(w.message, "same")), "weibull_all_equal_reported", "fitted %d, \"%s\"", (int)w.fitted, w.message);
  x[0] = -1;
  PetscCall(FNWeibullFit(5, x, 0.95, &w));
  CheckReport((PetscBool)(!w.fitted && strstr(w.message, "positive")), "weibull_nonpositive_reported", "fitted %d, \"%s\"", (int)w.fitted, w.message);
  PetscCall(FNWeibullFit(2, x + 1, 0.95, &w));
  CheckReport((PetscBool)(!w.fitted && strstr(w.message, "at least 3")), "weibull_too_few_reported", "fitted %d, \"%s\"", (int)w.fitted, w.message);
  PetscCall(PetscFree(x));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckBinAverage(void)
{
  PetscReal jump = 0, derivative = 0;

  PetscFunctionBeginUser;
  /* The series (h/eps0 < 0.5) and the closed form meet continuously. */
  for (int side = 0; side < 2; side++) {
    const PetscReal eps0 = 0.005 / (0.5 * (side ? 1 + 1e-12 : 1 - 1e-12));
    PetscReal       phi, dphi;
    FNModulusBinAverage(0.02, 0.03, eps0, &phi, &dphi);
    if (!side) {
      jump       = phi;
      derivative = dphi;
    } else {
      jump       = PetscAbsReal(jump - phi) / phi;
      derivative = PetscAbsReal(derivative - dphi) / PetscAbsReal(dphi);
    }
  }
  CheckReport((PetscBool)(jump < 1e-10 && derivative < 1e-10), "bin_average_series_meets_closed_form", "relative jumps %g (phi), %g (dphi)", (double)jump, (double)derivative);
  {
    /* dphi against central differences, and phi against a fine midpoint rule
       of the weighted mean, over several eps0. */
    PetscReal worst_d = 0, worst_q = 0;
    for (int j = 0; j < 6; j++) {
      const PetscReal eps0 = 0.001 * PetscPowReal(3, j), a = 0.01, b = 0.02, h = 1e-6 * eps0;
      PetscReal       phi, dphi, p1, p2, d, quad = 0;
      const PetscInt  m = 20000;
      FNModulusBinAverage(a, b, eps0, &phi, &dphi);
      FNModulusBinAverage(a, b, eps0 + h, &p1, &d);
      FNModulusBinAverage(a, b, eps0 - h, &p2, &d);
      worst_d = PetscMax(worst_d, PetscAbsReal((p1 - p2) / (2 * h) - dphi) / PetscMax(PetscAbsReal(dphi), 1e-300));
      for (PetscInt i = 0; i < m; i++) {
        const PetscReal e = a + (b - a) * (i + 0.5) / m, u = e - 0.5 * (a + b), hw = 0.5 * (b - a);
        quad += 0.75 / (hw * hw * hw) * (hw * hw - u * u) * exp(-e / eps0) * (b - a) / m;
      }
      worst_q = PetscMax(worst_q, PetscAbsReal(quad - phi) / PetscMax(phi, 1e-300));
    }
    CheckReport((PetscBool)(worst_d < 1e-6 && worst_q < 1e-6), "bin_average_against_quadrature", "worst relative errors: derivative %g, value %g", (double)worst_d, (double)worst_q);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckCurveBins(void)
{
  /* slope 100 to strain 0.015, then 300: bins of 0.01 */
  const PetscReal e1[4] = {0, 0.015, 0.04, 0.05}, s1[4] = {0, 1.5, 9, 12};
  /* a vertical drop at 0.015 from 15 to 5, flat afterwards */
  const PetscReal e2[4] = {0, 0.015, 0.015, 0.03}, s2[4] = {0, 15, 5, 5};
  PetscReal       mean[6], slope[6];
  FNCurve         c;

  PetscFunctionBeginUser;
  PetscCall(FNCurveCreate("kink", NULL, 4, e1, s1, &c));
  PetscCall(FNCurveBins(&c, 0.01, 6, mean, slope, NULL, NULL));
  /* Bin [0.01, 0.02]: the weight (h^2 - u^2) puts half on each side of the kink. */
  CheckReport((PetscBool)(CheckClose(slope[0], 100, 1e-12, 100) && CheckClose(slope[1], 200, 1e-12, 100) && CheckClose(slope[2], 300, 1e-12, 100) && CheckClose(mean[0], 0.5, 1e-12, 1) && CheckClose(mean[2], 4.5, 1e-12, 1) &&
                          PetscIsNanReal(slope[5]) && PetscIsNanReal(mean[5])),
              "curve_bins_piecewise_linear", "slopes %g %g %g, means %g %g, beyond the end %g", (double)slope[0], (double)slope[1], (double)slope[2], (double)mean[0], (double)mean[2], (double)slope[5]);
  PetscCall(FNCurveDestroy(&c));
  PetscCall(FNCurveCreate("drop", NULL, 4, e2, s2, &c));
  PetscCall(FNCurveBins(&c, 0.01, 3, mean, slope, NULL, NULL));
  /* Bin [0.01, 0.02], u = eps - 0.015, h = 0.005: sigma = 15 + 1000 u on the
     first half, 5 on the second; mean (12.5 + 5)/2, LS slope the moment
     int_{-h}^0 u (15 + 1000 u) du + int_0^h 5 u du over (2h)^3/12. */
  {
    const PetscReal h = 0.005, want = (-15 * h * h / 2 + 1000 * h * h * h / 3 + 5 * h * h / 2) / (8 * h * h * h / 12);
    PetscReal       peak, at;
    PetscCall(FNCurvePeak(&c, &peak, &at));
    CheckReport((PetscBool)(CheckClose(mean[1], 8.75, 1e-12, 1) && CheckClose(slope[1], want, 1e-10, PetscAbsReal(want)) && CheckClose(slope[0], 1000, 1e-12, 1000) && peak == 15 && at == 0.015), "curve_bins_vertical_drop",
                "mean %g (want 8.75), slope %g (want %g), peak %g at %g", (double)mean[1], (double)slope[1], (double)want, (double)peak, (double)at);
  }
  PetscCall(FNCurveDestroy(&c));
  PetscFunctionReturn(0);
}

/* A curve whose E(eps) is exactly E0 + (E* - E0)(1 - exp(-eps/eps0)) up to
   eps_f, sampled every de, then a vertical drop to 30 % and a softening tail. */
static PetscErrorCode SyntheticCurve(const char *label, PetscReal E0, PetscReal E_star, PetscReal eps0, PetscReal eps_f, PetscReal de, FNCurve *c, PetscReal *sigma_c)
{
  const PetscInt n_rise = (PetscInt)round(eps_f / de), n = n_rise + 1 + 11;
  PetscReal     *e, *s;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc2(n, &e, n, &s));
  for (PetscInt i = 0; i <= n_rise; i++) {
    e[i] = i * de;
    s[i] = E_star * e[i] - (E_star - E0) * eps0 * -expm1(-e[i] / eps0);
  }
  *sigma_c = s[n_rise];
  for (PetscInt j = 0; j < 11; j++) {
    e[n_rise + 1 + j] = eps_f + j * 0.002;
    s[n_rise + 1 + j] = 0.3 * *sigma_c * (1 - j / 20.0);
  }
  PetscCall(FNCurveCreate(label, NULL, n, e, s, c));
  PetscCall(PetscFree2(e, s));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckModulusFit(PetscRandom rng)
{
  PetscReal    lo[20], hi[20], E[20], sigma_c;
  FNModulusFit fit;
  FNCurve      c;

  PetscFunctionBeginUser;
  for (PetscInt j = 0; j < 15; j++) {
    PetscReal phi, dphi;
    lo[j] = 0.01 * j;
    hi[j] = 0.01 * (j + 1);
    FNModulusBinAverage(lo[j], hi[j], 0.02, &phi, &dphi);
    E[j] = 50 * phi + 300 * (1 - phi);
  }
  PetscCall(FNModulusFitBins(15, lo, hi, E, &fit));
  CheckReport((PetscBool)(fit.status == FN_FIT_OK && CheckClose(fit.E_star, 300, 1e-8, 300) && CheckClose(fit.E0, 50, 1e-7, 50) && CheckClose(fit.eps0, 0.02, 1e-8, 0.02) && fit.plateau && !fit.message[0]), "modulus_fit_exact_bins",
              "E* %.12g E0 %.12g eps0 %.12g (status %d, %" PetscInt_FMT " its, \"%s\")", (double)fit.E_star, (double)fit.E0, (double)fit.eps0, (int)fit.status, fit.iterations, fit.message);

  /* From a curve sampled every 1e-4 through FNCurveBins: the piecewise-linear
     interpolation is the only error. */
  PetscCall(SyntheticCurve("dense", 40, 250, 0.03, 0.15, 1e-4, &c, &sigma_c));
  {
    PetscReal slope[15];
    PetscCall(FNCurveBins(&c, 0.01, 15, NULL, slope, NULL, NULL));
    PetscCall(FNModulusFitBins(15, lo, hi, slope, &fit));
  }
  CheckReport((PetscBool)(fit.status == FN_FIT_OK && CheckClose(fit.E_star, 250, 1e-5, 250) && CheckClose(fit.E0, 40, 1e-3, 40) && CheckClose(fit.eps0, 0.03, 1e-4, 0.03)), "modulus_fit_from_curve", "E* %.10g E0 %.10g eps0 %.10g", (double)fit.E_star,
              (double)fit.E0, (double)fit.eps0);
  PetscCall(FNCurveDestroy(&c));

  /* Noisy bins (Gaussian, sd 3 MPa): E* within 4 standard errors. */
  for (PetscInt j = 0; j < 15; j++) {
    PetscReal phi, dphi, u1 = 0, u2;
    while (!(u1 > 0)) PetscCall(PetscRandomGetValueReal(rng, &u1));
    PetscCall(PetscRandomGetValueReal(rng, &u2));
    FNModulusBinAverage(lo[j], hi[j], 0.02, &phi, &dphi);
    E[j] = 50 * phi + 300 * (1 - phi) + 3 * PetscSqrtReal(-2 * log(u1)) * cos(2 * PETSC_PI * u2);
  }
  PetscCall(FNModulusFitBins(15, lo, hi, E, &fit));
  CheckReport((PetscBool)(fit.status == FN_FIT_OK && fit.E_star_se > 0.1 && fit.E_star_se < 10 && PetscAbsReal(fit.E_star - 300) < 4 * fit.E_star_se && fit.rms > 1 && fit.rms < 6), "modulus_fit_noisy_bins", "E* %g +- %g, rms %g", (double)fit.E_star,
              (double)fit.E_star_se, (double)fit.rms);

  PetscCall(FNModulusFitBins(3, lo, hi, E, &fit));
  CheckReport((PetscBool)(fit.status == FN_FIT_TOO_FEW_POINTS && PetscIsNanReal(fit.E_star) && strstr(fit.message, "at least 4")), "modulus_fit_too_few_bins", "status %d, \"%s\"", (int)fit.status, fit.message);

  for (PetscInt j = 0; j < 10; j++) {
    PetscReal phi, dphi;
    FNModulusBinAverage(lo[j], hi[j], 0.2, &phi, &dphi);
    E[j] = 50 * phi + 300 * (1 - phi);
  }
  PetscCall(FNModulusFitBins(10, lo, hi, E, &fit));
  CheckReport((PetscBool)(fit.status == FN_FIT_OK && !fit.plateau && strstr(fit.message, "extrapolation") && CheckClose(fit.E_star, 300, 1e-5, 300)), "modulus_fit_plateau_not_reached", "E* %g eps0 %g plateau %d, \"%s\"", (double)fit.E_star,
              (double)fit.eps0, (int)fit.plateau, fit.message);
  PetscFunctionReturn(0);
}

#define N_SYNTHETIC 6

static PetscErrorCode CheckAnalysis(void)
{
  const PetscReal E_star[N_SYNTHETIC] = {300, 250, 350, 280, 320, 270}, E0[N_SYNTHETIC] = {50, 40, 60, 45, 55, 50}, eps0[N_SYNTHETIC] = {0.02, 0.03, 0.025, 0.02, 0.015, 0.02}, eps_f[N_SYNTHETIC] = {0.15, 0.12, 0.14, 0.16, 0.13, 0.11};
  PetscReal       sigma_c[N_SYNTHETIC];
  FNCurve         curves[N_SYNTHETIC + 2];
  FNStatsOptions  options;
  FNStats         st, again;
  FNRegression    want;
  PetscReal       worst_E = 0, worst_s = 0;
  PetscBool       same = PETSC_TRUE;
  char            label[16], dir[PETSC_MAX_PATH_LEN] = "/tmp/fibrilnet_stats_XXXXXX";

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < N_SYNTHETIC; i++) {
    PetscCall(PetscSNPrintf(label, sizeof(label), "s%" PetscInt_FMT, i + 1));
    PetscCall(SyntheticCurve(label, E0[i], E_star[i], eps0[i], eps_f[i], 0.001, &curves[i], &sigma_c[i]));
  }
  {
    /* Three points: sigma_c only. */
    const PetscReal e[3] = {0, 0.05, 0.1}, s[3] = {0, 10, 20};
    PetscCall(FNCurveCreate("short", NULL, 3, e, s, &curves[N_SYNTHETIC]));
    PetscReal failed_sigma_c;
    PetscCall(SyntheticCurve("failed", 10, 100, 0.02, 0.1, 0.001, &curves[N_SYNTHETIC + 1], &failed_sigma_c));
    PetscCall(FNCurveExclude(&curves[N_SYNTHETIC + 1], "solver failed"));
  }
  PetscCall(FNStatsOptionsDefault(&options));
  options.bootstrap = 199;
  PetscCall(FNStatsCompute(N_SYNTHETIC + 2, curves, &options, &st));
  for (PetscInt i = 0; i < N_SYNTHETIC; i++) {
    worst_E = PetscMax(worst_E, PetscAbsReal(st->samples[i].fit.E_star / E_star[i] - 1));
    worst_s = PetscMax(worst_s, PetscAbsReal(st->samples[i].sigma_c / sigma_c[i] - 1));
  }
  CheckReport((PetscBool)(worst_E < 1e-5 && worst_s == 0), "analysis_recovers_E_star_sigma_c", "worst relative error: E* %g, sigma_c %g", (double)worst_E, (double)worst_s);
  CheckReport((PetscBool)(st->n_samples == N_SYNTHETIC + 2 && st->n_used == N_SYNTHETIC + 1 && st->n_sigma_c == N_SYNTHETIC + 1 && st->n_E_star == N_SYNTHETIC && st->samples[N_SYNTHETIC].fit.status == FN_FIT_TOO_FEW_POINTS &&
                          strstr(st->samples[N_SYNTHETIC].fit.message, "data points") && st->samples[N_SYNTHETIC + 1].fit.status == FN_FIT_EXCLUDED && strstr(st->samples[N_SYNTHETIC + 1].fit.message, "solver failed")),
              "analysis_reports_short_and_excluded", "samples %" PetscInt_FMT " used %" PetscInt_FMT " sigma_c %" PetscInt_FMT " E* %" PetscInt_FMT "; short: %d \"%s\"; excluded: %d \"%s\"", st->n_samples, st->n_used, st->n_sigma_c, st->n_E_star,
              (int)st->samples[N_SYNTHETIC].fit.status, st->samples[N_SYNTHETIC].fit.message, (int)st->samples[N_SYNTHETIC + 1].fit.status, st->samples[N_SYNTHETIC + 1].fit.message);
  PetscCall(FNLinearRegression(N_SYNTHETIC, E_star, sigma_c, &want));
  CheckReport((PetscBool)(CheckClose(st->regression.slope, want.slope, 1e-4, want.slope) && CheckClose(st->regression.r, want.r, 1e-4, 1) && st->regression.n == N_SYNTHETIC), "analysis_regression_of_known_values",
              "slope %g (want %g), r %g (want %g)", (double)st->regression.slope, (double)want.slope, (double)st->regression.r, (double)want.r);
  /* The short curve (slope 200 throughout) is in the average curve though its own fit is not possible. */
  CheckReport((PetscBool)(st->average_fit.status == FN_FIT_OK && CheckClose(st->average_fit.E_star, (6 * 295 + 200) / 7.0, 0.03, 295) && st->weibull.fitted && st->weibull.n == N_SYNTHETIC + 1 && st->weibull.bootstrap == 199 &&
                          CheckClose(st->E_star.mean, 295, 1e-5, 295)),
              "analysis_average_and_weibull", "average E* %g (status %d), mean E* %g, Weibull fitted %d n %" PetscInt_FMT, (double)st->average_fit.E_star, (int)st->average_fit.status, (double)st->E_star.mean, (int)st->weibull.fitted, st->weibull.n);
  PetscCall(FNStatsCompute(N_SYNTHETIC + 2, curves, &options, &again));
  for (PetscInt i = 0; i < st->n_samples; i++)
    if (memcmp(&st->samples[i].fit, &again->samples[i].fit, sizeof(FNModulusFit)) || st->samples[i].sigma_c != again->samples[i].sigma_c) same = PETSC_FALSE;
  if (memcmp(&st->weibull, &again->weibull, sizeof(FNWeibull)) || memcmp(&st->regression, &again->regression, sizeof(FNRegression)) || memcmp(&st->average_fit, &again->average_fit, sizeof(FNModulusFit))) same = PETSC_FALSE;
  CheckReport(same, "analysis_deterministic", "two runs on the same curves differ");

  /* The files (plots off: the e2e test runs gnuplot). */
  st->options.plots = PETSC_FALSE;
  PetscCall(PetscMkdtemp(dir));
  PetscCall(FNStatsWrite(PETSC_COMM_WORLD, st, curves, dir));
  {
    const char *names[] = {"summary.csv", "samples.csv", "average.csv", "modulus_samples.csv", "curves.csv", "ecdf_E_star.csv", "ecdf_sigma_c.csv", "weibull.csv", "weibull_fit.csv", "plots.gp"};
    PetscBool   all     = PETSC_TRUE;
    char        path[PETSC_MAX_PATH_LEN], missing[256] = "";
    struct stat sb;
    for (size_t k = 0; k < PETSC_STATIC_ARRAY_LENGTH(names); k++) {
      PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", dir, names[k]));
      if (stat(path, &sb) || sb.st_size == 0) {
        all = PETSC_FALSE;
        PetscCall(PetscStrlcat(missing, names[k], sizeof(missing)));
        PetscCall(PetscStrlcat(missing, " ", sizeof(missing)));
      }
    }
    CheckReport(all, "analysis_writes_files", "missing or empty: %s", missing);
  }
  PetscCall(PetscRMTree(dir));
  PetscCall(FNStatsDestroy(&again));
  PetscCall(FNStatsDestroy(&st));
  for (PetscInt i = 0; i < N_SYNTHETIC + 2; i++) PetscCall(FNCurveDestroy(&curves[i]));
  PetscFunctionReturn(0);
}

/* A rejected curve file leaves nothing behind and the curves read before as
   they were (found by make fuzz: the file stayed open and the rows allocated):
   1500 rejections, more than the usual 1024 open files, then a good file still
   reads; a tiny number reads as (nearly) 0 instead of "not finite"; a column
   number past INT_MAX is an error naming the option (it was undefined
   behaviour in atoi()); a NUL byte is named as such. */
static PetscErrorCode WriteCurveText(const char path[], const char text[], size_t length)
{
  FILE *f;

  PetscFunctionBeginUser;
  f = fopen(path, "wb");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  PetscCheck(fwrite(text, 1, length, f) == length && !fclose(f), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s", path);
  PetscFunctionReturn(0);
}

static PetscErrorCode CurvesExpectingError(const char path[], const FNCurveFormat *format, PetscInt *n, FNCurve **curves, const char expected[], PetscBool *ok)
{
  const PetscInt n_before = *n;
  FNCurve *const before   = *curves;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  check_message[0] = '\0';
  PetscCall(PetscPushErrorHandler(KeepMessage, NULL));
  ierr = FNCurvesRead(path, format, n, curves);
  PetscCall(PetscPopErrorHandler());
  *ok = (PetscBool)(ierr && *n == n_before && *curves == before && strstr(check_message, expected));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckRejectedCurveFiles(void)
{
  const char    good[] = "strain,stress\n0,0\n1e-400,1e-320\n0.01,2\n";
  const char    bad[]  = "strain,stress\n0,0\n0.01,2\n0.02,2x\n";
  const char    nul[]  = "strain,stress\n0,0\n0.01,2\0\n";
  char          path[] = "/tmp/fibrilnet-curves-XXXXXX";
  FNCurveFormat format;
  FNCurve      *curves = NULL;
  PetscInt      n      = 0;
  PetscBool     all_ok = PETSC_TRUE, ok;
  int           fd;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&format, sizeof(format)));
  fd = mkstemp(path);
  PetscCheck(fd >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "mkstemp failed");
  close(fd);
  PetscCall(WriteCurveText(path, good, sizeof(good) - 1));
  PetscCall(FNCurvesRead(path, &format, &n, &curves));
  CheckReport((PetscBool)(n == 1 && curves[0].n == 3 && curves[0].strain[1] == 0 && curves[0].stress[1] >= 0 && curves[0].stress[1] < 1e-300), "curves_tiny_numbers_read", "n %d, points %d", (int)n, n ? (int)curves[0].n : 0);
  PetscCall(WriteCurveText(path, bad, sizeof(bad) - 1));
  for (PetscInt i = 0; i < 1500 && all_ok; i++) PetscCall(CurvesExpectingError(path, &format, &n, &curves, ":4: expected a number for the stress (column 2), found \"2x\"", &all_ok));
  PetscCall(WriteCurveText(path, good, sizeof(good) - 1));
  if (all_ok) PetscCall(FNCurvesRead(path, &format, &n, &curves));
  CheckReport((PetscBool)(all_ok && n == 2), "curves_rejected_leave_nothing", "after 1500 rejected reads: %s; %d curves", all_ok ? "the good file was not read" : check_message, (int)n);
  PetscCall(PetscStrncpy(format.strain_column, "99999999999", sizeof(format.strain_column)));
  PetscCall(CurvesExpectingError(path, &format, &n, &curves, "-strain_column 99999999999: columns are numbered from 1 to", &ok));
  CheckReport(ok, "curves_column_number_overflow", "got \"%s\"", check_message);
  format.strain_column[0] = '\0';
  PetscCall(WriteCurveText(path, nul, sizeof(nul) - 1));
  PetscCall(CurvesExpectingError(path, &format, &n, &curves, ":3: a NUL byte in the line", &ok));
  CheckReport(ok, "curves_nul_byte", "got \"%s\"", check_message);
  PetscCall(FNCurvesDestroy(n, &curves));
  remove(path);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscRandom rng;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
  PetscCall(PetscRandomSetType(rng, PETSCRANDER48));
  PetscCall(PetscRandomSetSeed(rng, 20240517));
  PetscCall(PetscRandomSeed(rng));
  PetscCall(CheckUtilities());
  PetscCall(CheckRegression());
  PetscCall(CheckGoodnessStatistics());
  PetscCall(CheckWeibull(rng));
  PetscCall(CheckBinAverage());
  PetscCall(CheckCurveBins());
  PetscCall(CheckModulusFit(rng));
  PetscCall(CheckAnalysis());
  PetscCall(CheckRejectedCurveFiles());
  PetscCall(PetscRandomDestroy(&rng));
  PetscCall(PetscFinalize());
  return 0;
}
