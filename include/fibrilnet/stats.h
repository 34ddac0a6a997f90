/* Statistics of a set of stress-strain curves (src/stats/), shared by
   `analyze` (measured or simulated curves read from files) and `ensemble`
   (curves in memory): the average curve over strain bins with standard errors,
   E(eps) as the mean slope per bin, the plateau modulus E* from a TAO
   least-squares fit of E(eps) = E0 + (E* - E0)(1 - exp(-eps/eps0)) per sample
   and for the average, the strength sigma_c (peak stress) per sample, the
   empirical CDFs of E* and sigma_c, a maximum-likelihood Weibull fit of sigma_c
   with profile-likelihood confidence intervals, Ross's bias correction of the
   shape and Anderson-Darling / Kolmogorov-Smirnov tests with parametric
   bootstrap p-values, and the least-squares regression of sigma_c on E*.
   Units everywhere: strain as a fraction, stress and moduli in MPa. A value
   that cannot be computed is NaN (written as an empty CSV field, "n/a" in
   tables). doc/statistics.md documents the
   choices. */
#pragma once
#include <petsc.h>

/* ---------------------------------------------------------------- curves */

/* One sample's stress-strain curve, the loading branch: strains
   non-decreasing (equal strains in a row are a vertical drop, e.g. an
   avalanche of breaks at one strain). */
typedef struct {
  char      *label;    /* sample name (unique within a set, for tables and plots) */
  char      *source;   /* file it was read from, or NULL */
  PetscInt   n;        /* points */
  PetscReal *strain;   /* n, fraction */
  PetscReal *stress;   /* n, MPa */
  char      *excluded; /* NULL, or why the sample is left out of every statistic
                          (e.g. its solve failed): it is still listed, with the reason */
} FNCurve;

/* Copies label, source (may be NULL) and the n points into curve. */
PetscErrorCode FNCurveCreate(const char label[], const char source[], PetscInt n, const PetscReal strain[], const PetscReal stress[], FNCurve *curve);
/* Marks a curve as left out of the statistics, with the reason (copied). */
PetscErrorCode FNCurveExclude(FNCurve *curve, const char reason[]);
/* Frees what the curve holds and zeroes it. */
PetscErrorCode FNCurveDestroy(FNCurve *curve);
/* Frees n curves and the array (PetscFree'd) holding them. */
PetscErrorCode FNCurvesDestroy(PetscInt n, FNCurve **curves);

/* The peak stress (sigma_c, MPa) and the strain at it (the first point of the
   maximum). */
PetscErrorCode FNCurvePeak(const FNCurve *curve, PetscReal *stress, PetscReal *strain);

/* The least-squares line over each strain bin [k w, (k+1) w], k < n_bins, of
   the curve's piecewise-linear interpolant, over the part [lo[k], hi[k]] of
   the bin the curve covers (the whole bin, or at least half of it at the
   curve's ends): mean[k] its mean stress (MPa), slope[k] its slope (MPa),
   which is the mean of dsigma/deps there with the weight
   6 (d^2/4 - (eps - c)^2) / d^3 (c the centre, d the width; see
   FNModulusBinAverage). NaN where the curve covers less than half the bin.
   Any output may be NULL. */
PetscErrorCode FNCurveBins(const FNCurve *curve, PetscReal w, PetscInt n_bins, PetscReal mean[], PetscReal slope[], PetscReal lo[], PetscReal hi[]);

/* ---------------------------------------------------------- reading files */

typedef enum { FN_STRAIN_FRACTION, FN_STRAIN_PERCENT } FNStrainUnit;
typedef enum { FN_STRESS_MPA, FN_STRESS_KPA, FN_STRESS_PA, FN_STRESS_GPA } FNStressUnit;

/* How curve files are read. Columns are named (matched case-insensitively,
   a trailing unit in () or [] in the header ignored) or 1-based numbers;
   empty strain/stress names mean "strain"/"stress" in a file with a header
   and columns 1/2 in one without. An empty sample column means one sample
   per file. */
typedef struct {
  char         strain_column[64], stress_column[64], sample_column[64];
  FNStrainUnit strain_unit;
  FNStressUnit stress_unit;
} FNCurveFormat;

/* Reads -strain_column, -stress_column, -sample_column, -strain_unit
   (fraction|percent), -stress_unit (MPa|kPa|Pa|GPa). */
PetscErrorCode FNCurveFormatFromOptions(MPI_Comm comm, FNCurveFormat *format);

/* Appends the curves of one file to (*curves, *n_curves), growing the array
   (start from NULL, 0). path may be a directory holding fibrilnet's own
   curve.csv (the sample is then named after the directory). The file is CSV
   (or ';', tab or blank separated, whichever the first line uses); '#' lines
   and blank lines are skipped, a header line is optional. Every bad row is an
   error naming FILE:LINE and what is wrong (not a number, missing column,
   NaN/Inf, strain decreasing within a sample); strains and stresses are
   converted to fractions and MPa. */
PetscErrorCode FNCurvesRead(const char path[], const FNCurveFormat *format, PetscInt *n_curves, FNCurve **curves);

/* ------------------------------------------------------------- E(eps) fit */

typedef enum {
  FN_FIT_OK,             /* fitted */
  FN_FIT_TOO_FEW_POINTS, /* not enough bins or data points in the fit range */
  FN_FIT_FAILED,         /* the least-squares solver did not converge */
  FN_FIT_EXCLUDED        /* the sample is left out (FNCurve.excluded) */
} FNFitStatus;

/* At least this many bins, and (for a single curve) data points, in the fit range. */
#define FN_FIT_MIN_BINS   4
#define FN_FIT_MIN_POINTS 5

typedef struct {
  FNFitStatus status;
  PetscReal   E0, E_star, eps0;          /* MPa, MPa, fraction */
  PetscReal   E0_se, E_star_se, eps0_se; /* standard errors s^2 (J^T J)^-1 at the fit; NaN with no residual degree of freedom */
  PetscReal   rms;                       /* rms residual (MPa) */
  PetscInt    first_bin, n_bins;         /* the bins fitted */
  PetscReal   strain_min, strain_max;    /* the fit range (fraction) */
  PetscBool   plateau;                   /* eps0 below the fitted range: the plateau E* is reached, not extrapolated */
  PetscInt    iterations;                /* TAO iterations */
  char        message[256];              /* why not fitted, or a caveat; "" when none */
} FNModulusFit;

/* The bin average of exp(-eps/eps0) over [a, b] with FNCurveBins' weight, and
   its derivative with respect to eps0: the model value of a bin is
   E0 phi + E* (1 - phi). */
void FNModulusBinAverage(PetscReal a, PetscReal b, PetscReal eps0, PetscReal *phi, PetscReal *dphi);
/* The model at one strain (MPa). */
PetscReal FNModulusModel(PetscReal E0, PetscReal E_star, PetscReal eps0, PetscReal strain);

/* Least-squares fit of the model (bin-averaged as above) to E[k] over bins
   [lo[k], hi[k]], k < m, with PETSc TAO (TAOBRGN, bound eps0 in
   [w/100, 100 hi[m-1]] through its logarithm; options prefix -stats_fit_, so
   -stats_fit_tao_monitor etc. work), started from the best eps0 of a log grid
   with E0, E* solved linearly. Fewer than FN_FIT_MIN_BINS bins give
   FN_FIT_TOO_FEW_POINTS with a message; a failed solve FN_FIT_FAILED with
   TAO's reason. */
PetscErrorCode FNModulusFitBins(PetscInt m, const PetscReal lo[], const PetscReal hi[], const PetscReal E[], FNModulusFit *fit);

/* ---------------------------------------------------------------- Weibull */

typedef struct {
  PetscBool fitted; /* false: message says why (n < 3, sigma <= 0, all equal) */
  PetscInt  n;
  PetscReal shape, scale;       /* maximum likelihood k, x0 (units of the data) */
  PetscReal shape_unbiased;     /* Ross's correction: k (n - 2)/(n - 0.68) */
  PetscReal confidence;         /* e.g. 0.95 */
  PetscReal shape_ci[2];        /* profile-likelihood interval of k */
  PetscReal scale_ci[2];        /* profile-likelihood interval of x0 */
  PetscReal ci_threshold[2];    /* the likelihood-ratio thresholds behind them (shape, scale):
                                   chi^2_1(confidence), or calibrated by the bootstrap */
  PetscReal log_likelihood;     /* at the fit, of the data as given */
  PetscReal anderson_darling;   /* A^2 against the fitted distribution */
  PetscReal ad_p;               /* its parametric-bootstrap p-value */
  PetscReal kolmogorov_smirnov; /* D against the fitted distribution */
  PetscReal ks_p;               /* its parametric-bootstrap p-value */
  PetscInt  bootstrap;          /* replicates behind the p-values and thresholds (0: none) */
  char      message[256];
} FNWeibull;

/* Maximum likelihood fit of P(x) = 1 - exp(-(x/x0)^k) to x[0..n-1] (the shape
   equation solved by a bracketed root find), with profile-likelihood
   intervals at the given confidence (likelihood-ratio threshold
   chi^2_1(confidence) = 3.84 at 0.95) and Ross's unbiased shape. The GOF
   fields are NaN. */
PetscErrorCode FNWeibullFit(PetscInt n, const PetscReal x[], PetscReal confidence, FNWeibull *w);
/* Parametric bootstrap of a fit: `bootstrap` samples of size n drawn from the
   fitted distribution (by rng) and refitted. Gives A^2 and D of the data
   against the fit with their p-values, p = (1 + #{A*^2 >= A^2}) /
   (bootstrap + 1) (the parameters are estimated, so the textbook tables do
   not apply), and recomputes the intervals with the likelihood-ratio
   thresholds calibrated on the replicates (their confidence-quantiles of the
   statistic at the true shape and at the true scale; both statistics are
   pivotal), which corrects the undercoverage of chi^2_1 at small n. */
PetscErrorCode FNWeibullBootstrap(PetscInt n, const PetscReal x[], PetscInt bootstrap, PetscRandom rng, FNWeibull *w);
/* Pointwise profile-likelihood band of the fitted CDF at the points q[0..m-1]:
   F_lo[j], F_hi[j] the extremes of F(q[j]) over the (k, x0) with likelihood
   ratio within the scale's threshold of the fit (x0 is the 63.2 % quantile,
   so the band there is the scale's interval). */
PetscErrorCode FNWeibullBand(PetscInt n, const PetscReal x[], const FNWeibull *w, PetscInt m, const PetscReal q[], PetscReal F_lo[], PetscReal F_hi[]);
/* The statistics of sorted u[0..n-1] = F(x_(i)): Anderson-Darling A^2 and
   Kolmogorov-Smirnov D. */
PetscReal FNAndersonDarling(PetscInt n, const PetscReal u[]);
PetscReal FNKolmogorovSmirnov(PetscInt n, const PetscReal u[]);

/* ------------------------------------------------------------- regression */

typedef struct {
  PetscBool fitted; /* false: message says why (n < 3, x constant) */
  PetscInt  n;
  PetscReal slope, intercept;       /* y = intercept + slope x */
  PetscReal slope_se, intercept_se; /* from the residual variance SSE/(n - 2) */
  PetscReal r;                      /* Pearson correlation; NaN when y is constant */
  PetscReal residual_sd;            /* sqrt(SSE/(n - 2)) */
  char      message[128];
} FNRegression;

/* Ordinary least squares of y on x. */
PetscErrorCode FNLinearRegression(PetscInt n, const PetscReal x[], const PetscReal y[], FNRegression *reg);

/* ------------------------------------------------------------- utilities */

typedef PetscReal (*FNScalarFunction)(PetscReal x, void *ctx);
/* A root of f in [a, b], where f(a) and f(b) differ in sign (or one is 0),
   by Brent's method to |interval| <= tol (absolute) or 200 iterations. */
PetscErrorCode FNRootBracketed(FNScalarFunction f, void *ctx, PetscReal a, PetscReal b, PetscReal tol, PetscReal *root);
/* The standard normal quantile Phi^-1(p), 0 < p < 1. */
PetscReal FNNormalQuantile(PetscReal p);

/* ---------------------------------------------------- the whole analysis */

typedef struct {
  PetscReal strain_bin;                  /* bin width (fraction), -stats_strain_bin 0.01 */
  PetscReal fit_strain_max;              /* -stats_fit_strain_max: end of the E(eps) fit range; 0 = automatic */
  PetscReal fit_modulus_fraction;        /* -stats_fit_modulus_fraction 0.75: automatic end, see doc/statistics.md */
  PetscReal confidence;                  /* -stats_confidence 0.95 */
  PetscInt  bootstrap;                   /* -stats_bootstrap 999: replicates for the GOF p-values and the interval thresholds */
  PetscInt  seed;                        /* -seed 1: the bootstrap's random draws */
  PetscBool plots;                       /* -stats_plots true: run gnuplot on the script */
  char      gnuplot[PETSC_MAX_PATH_LEN]; /* -stats_gnuplot gnuplot */
} FNStatsOptions;

PetscErrorCode FNStatsOptionsDefault(FNStatsOptions *options);
/* Defaults, then the -stats_* options and -seed. */
PetscErrorCode FNStatsOptionsFromOptions(MPI_Comm comm, FNStatsOptions *options);

/* Mean, standard deviation (n - 1), standard error of the mean, coefficient
   of variation (sd/mean, fraction), min, max; NaN where undefined. */
typedef struct {
  PetscInt  n;
  PetscReal mean, sd, se, cv, min, max;
} FNMoments;

typedef struct {
  const char  *label;    /* the curve's (not copied: the curves outlive the stats) */
  const char  *excluded; /* the curve's */
  PetscInt     n_points;
  PetscReal    sigma_c;     /* peak stress, MPa */
  PetscReal    peak_strain; /* fraction */
  FNModulusFit fit;
  PetscReal   *bin_stress; /* n_bins of the analysis, NaN where the curve does not reach */
  PetscReal   *bin_modulus;
} FNSampleStats;

typedef struct {
  FNStatsOptions options;
  PetscInt       n_samples, n_used; /* all, and those not excluded */
  FNSampleStats *samples;

  /* Average curve: bin k is [k w, (k+1) w], w = options.strain_bin. */
  PetscInt   n_bins;
  PetscReal *bin_strain;                             /* centres */
  PetscReal *stress_mean, *stress_se;                /* MPa over the samples covering the bin */
  PetscReal *modulus_mean, *modulus_se;              /* E(eps), MPa */
  PetscInt  *bin_count;                              /* samples covering the bin */
  PetscInt   bin_count_full;                         /* the largest bin_count (normally n_used): the
                                                        average's peak and E* fit use only the bins with
                                                        this many samples, so curves ending early make no steps */
  PetscReal    average_sigma_c, average_peak_strain; /* peak of the bin means (MPa) and its bin centre */
  FNModulusFit average_fit;

  /* Distributions over the samples used (E* of those fitted). */
  PetscInt     n_E_star, n_sigma_c;
  PetscReal   *E_star_sorted, *sigma_c_sorted;
  FNMoments    E_star, sigma_c, ratio; /* ratio: sigma_c/E* (fraction) */
  FNWeibull    weibull;                /* of sigma_c */
  FNRegression regression;             /* sigma_c on E* */
} FNStats_s;
typedef FNStats_s *FNStats;

/* The statistics of n curves. Each curve must have n >= 1 finite points with
   non-decreasing strain (checked). Curves whose fit is impossible are kept
   with their status and message and left out of the E* statistics only. */
PetscErrorCode FNStatsCompute(PetscInt n, const FNCurve curves[], const FNStatsOptions *options, FNStats *stats);
PetscErrorCode FNStatsDestroy(FNStats *stats);
/* The summary table (ASCII viewer, e.g. PETSC_VIEWER_STDOUT_WORLD): one row
   per sample and the average, the moments, Weibull, regression, then a note
   per sample whose fit is missing or has a caveat. */
PetscErrorCode FNStatsView(FNStats stats, PetscViewer viewer);
/* Writes into dir (created if missing; on rank 0 of comm only): summary.csv,
   samples.csv, average.csv, modulus_samples.csv, curves.csv, ecdf_E_star.csv,
   ecdf_sigma_c.csv, weibull.csv, weibull_fit.csv and plots.gp, every file
   through a temporary name; then, with options.plots, runs gnuplot on
   plots.gp for curves.png, modulus.png, cdf.png, weibull.png and
   sigma_c_vs_E_star.png (gnuplot missing or failing: one warning on stderr,
   the data and script stay). */
PetscErrorCode FNStatsWrite(MPI_Comm comm, FNStats stats, const FNCurve curves[], const char dir[]);
/* The plot part of FNStatsWrite (the data files must be there): writes
   dir/plots.gp and, with options.plots, runs gnuplot on it in dir. */
PetscErrorCode FNStatsWritePlots(FNStats stats, const char dir[]);
