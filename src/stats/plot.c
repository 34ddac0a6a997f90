/* PNG figures of the statistics: a gnuplot script written next to the data
   (plots.gp, so the figures can be restyled and redrawn by hand) and run with
   the directory as the working directory. gnuplot missing or failing is a
   warning, once per run: the data and the script stay. */
#include "fibrilnet.h"
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

#define MAX_TITLED 12 /* samples drawn in colour with their names; more are drawn grey */

static const char *palette[MAX_TITLED] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939"};

/* A gnuplot single-quoted string: ' doubled. */
static void Quoted(FILE *f, const char *s)
{
  fputc('\'', f);
  for (const char *c = s; *c; c++) {
    if (*c == '\'') fputc('\'', f);
    fputc(*c, f);
  }
  fputc('\'', f);
}

/* A constant for the script; NaN for a missing value. */
static void Constant(FILE *f, const char *name, PetscReal v)
{
  if (PetscIsInfOrNanReal(v))
    fprintf(f, "%s = NaN\n", name);
  else
    fprintf(f, "%s = %.10g\n", name, (double)v);
}

typedef struct {
  const FNStats_s *st;
  PetscBool        curves, modulus, cdf, weibull, regression; /* which figures have data */
} Script;

static PetscErrorCode WriteScript(FILE *f, const void *ctx)
{
  const Script       *sc   = (const Script *)ctx;
  const FNStats_s    *st   = sc->st;
  const FNModulusFit *fit  = &st->average_fit;
  const FNWeibull    *wb   = &st->weibull;
  const FNRegression *r    = &st->regression;
  const PetscReal     w    = st->options.strain_bin;
  const PetscBool     many = (PetscBool)(st->n_used > MAX_TITLED);
  PetscReal           E_lo = 0, E_hi = 0, x_lo = NAN, x_hi = NAN;
  PetscInt            index;

  PetscFunctionBeginUser;
  /* E(eps) axis: what the fits saw (each sample's fit range, the average up
     to its peak), so a vertical drop's huge negative slope does not squash it. */
  for (PetscInt k = 0; k < st->n_bins; k++) {
    if (!st->bin_count[k] || st->bin_strain[k] > st->average_peak_strain) continue;
    E_lo = PetscMin(E_lo, st->modulus_mean[k]);
    E_hi = PetscMax(E_hi, st->modulus_mean[k] + (PetscIsNanReal(st->modulus_se[k]) ? 0 : st->modulus_se[k]));
  }
  for (PetscInt i = 0; i < st->n_samples; i++) {
    const FNSampleStats *s = &st->samples[i];
    if (s->excluded) continue;
    for (PetscInt k = s->fit.first_bin; k < s->fit.first_bin + s->fit.n_bins && k < st->n_bins; k++) {
      if (PetscIsNanReal(s->bin_modulus[k])) continue;
      E_lo = PetscMin(E_lo, s->bin_modulus[k]);
      E_hi = PetscMax(E_hi, s->bin_modulus[k]);
    }
  }
  if (!(E_hi > E_lo)) E_hi = E_lo + 1;
  for (PetscInt i = 0; i < st->n_samples; i++) {
    const FNSampleStats *s = &st->samples[i];
    if (s->excluded || s->fit.status != FN_FIT_OK) continue;
    x_lo = PetscIsNanReal(x_lo) ? s->fit.E_star : PetscMin(x_lo, s->fit.E_star);
    x_hi = PetscIsNanReal(x_hi) ? s->fit.E_star : PetscMax(x_hi, s->fit.E_star);
  }

  fprintf(f, "# fibrilnet: figures of the curve statistics. Redraw with: cd <this directory> && gnuplot plots.gp\n");
  fprintf(f, "# Data: curves.csv, average.csv, modulus_samples.csv, samples.csv, ecdf_E_star.csv, ecdf_sigma_c.csv, weibull.csv, weibull_fit.csv\n");
  fprintf(f, "set encoding utf8\nset datafile separator comma\nset samples 400\n");
  fprintf(f, "set terminal pngcairo size 1100,760 enhanced font 'DejaVu Sans,16' linewidth 1.5\n");
  fprintf(f, "set grid lc rgb '#dddddd' lw 1\nset key box opaque samplen 2 spacing 1.2\nset border lw 1\n\n");
  fprintf(f, "n_samples = %" PetscInt_FMT "\nn_full = %" PetscInt_FMT "\n", st->n_used, st->bin_count_full);
  Constant(f, "E0", fit->status == FN_FIT_OK ? fit->E0 : NAN);
  Constant(f, "Es", fit->status == FN_FIT_OK ? fit->E_star : NAN);
  Constant(f, "eps0", fit->status == FN_FIT_OK ? fit->eps0 : NAN);
  Constant(f, "fit_lo", fit->strain_min);
  Constant(f, "fit_hi", fit->strain_max);
  Constant(f, "k", wb->shape);
  Constant(f, "x0", wb->scale);
  Constant(f, "a", r->intercept);
  Constant(f, "b", r->slope);
  Constant(f, "b_se", r->slope_se);
  Constant(f, "r", r->r);
  Constant(f, "Es_lo", x_lo);
  Constant(f, "Es_hi", x_hi);
  fprintf(f, "confidence = %g\n", (double)(100 * st->options.confidence));
  fprintf(f, "modulus(x) = E0 + (Es - E0)*(1 - exp(-x/eps0))\n\n");

  if (sc->curves) {
    fprintf(f, "# The curves, the average over strain bins with its standard error, and each sample's peak (sigma_c).\n");
    fprintf(f, "set output 'curves.png'\n");
    fprintf(f, "set title sprintf('Stress-strain curves of %%d samples and their average', n_samples)\n");
    /* Named samples: the key outside on the right, on a wider canvas; grey ones: inside, top left (empty for a rising curve). */
    if (!many) fprintf(f, "set terminal pngcairo size 1400,760 enhanced font 'DejaVu Sans,16' linewidth 1.5\n");
    fprintf(f, "set xlabel 'strain ε (fraction)'\nset ylabel 'stress σ (MPa)'\nset key %s\nset xrange [0:*]\n", many ? "inside top left" : "outside right top");
    fprintf(f, "plot ");
    if (many)
      fprintf(f, "for [i=1:n_samples] 'curves.csv' using 3:($1 == i ? $4 : NaN) with lines lw 0.8 lc rgb '#aaaaaa' notitle, NaN with lines lw 0.8 lc rgb '#aaaaaa' title 'samples', \\\n     ");
    else {
      index = 0;
      for (PetscInt i = 0; i < st->n_samples; i++) {
        if (st->samples[i].excluded) continue;
        index++;
        fprintf(f, "'curves.csv' using 3:($1 == %" PetscInt_FMT " ? $4 : NaN) with lines lw 1.2 lc rgb '%s' title ", index, palette[(index - 1) % MAX_TITLED]);
        Quoted(f, st->samples[i].label);
        fprintf(f, " noenhanced, \\\n     ");
      }
    }
    fprintf(f, "'average.csv' using 3:($5 - $6):($5 + $6) with filledcurves fc rgb '#000000' fs transparent solid 0.2 noborder title 'average ± SE', \\\n");
    fprintf(f, "     '' using 3:5 with lines lw 1.5 dt 2 lc rgb '#000000' title 'average of fewer samples', \\\n");
    fprintf(f, "     '' using 3:($4 == n_full ? $5 : NaN) with lines lw 3.5 lc rgb '#000000' title sprintf('average of %%d', n_full), \\\n");
    fprintf(f, "     'samples.csv' using 3:(strcol(16) eq 'excluded' ? NaN : $4) with points pt 7 ps 1.1 lc rgb '#000000' title 'peak σ_c'\n");
    fprintf(f, "set terminal pngcairo size 1100,760 enhanced font 'DejaVu Sans,16' linewidth 1.5\n\n");
  }
  if (sc->modulus) {
    fprintf(f, "# E(eps) per bin (each sample grey, the average with its standard error) and the fit of the average over its range.\n");
    fprintf(f, "set output 'modulus.png'\n");
    fprintf(f, "set title 'Modulus E(ε): mean slope per strain bin of %g'\n", (double)w);
    fprintf(f, "set xlabel 'strain ε (fraction)'\nset ylabel 'E = dσ/dε (MPa)'\nset key inside top right\nset xrange [0:*]\n");
    /* Head room above the data for the key. */
    fprintf(f, "set yrange [%.6g:%.6g]\n", (double)(E_lo - 0.05 * (E_hi - E_lo)), (double)(E_hi + 0.4 * (E_hi - E_lo)));
    fprintf(f, "plot for [i=1:n_samples] 'modulus_samples.csv' using 3:($1 == i && $7 == 1 ? $5 : NaN) with linespoints lw 0.8 pt 7 ps 0.5 lc rgb '#b0b0b0' notitle, \\\n");
    fprintf(f, "     NaN with linespoints lw 0.8 pt 7 ps 0.5 lc rgb '#b0b0b0' title 'samples (before their peak)', \\\n");
    fprintf(f, "     'average.csv' using 3:7:(valid(8) ? $8 : 0) with yerrorbars pt 7 ps 1.2 lw 1.5 lc rgb '#000000' title 'average ± SE'");
    if (fit->status == FN_FIT_OK) fprintf(f, ", \\\n     (x >= fit_lo && x <= fit_hi) ? modulus(x) : NaN with lines lw 3 lc rgb '#d62728' title sprintf('fit of the average: E* = %%.4g MPa, E_0 = %%.3g MPa, ε_0 = %%.3g', Es, E0, eps0)");
    fprintf(f, "\nset yrange [*:*]\n\n");
  }
  if (sc->cdf) {
    fprintf(f, "# Empirical CDFs of E* and sigma_c; the Weibull fit of sigma_c with its pointwise profile-likelihood band.\n");
    fprintf(f, "set terminal pngcairo size 1600,700 enhanced font 'DejaVu Sans,16' linewidth 1.5\n");
    fprintf(f, "set output 'cdf.png'\n");
    fprintf(f, "set multiplot layout 1,2 title 'Empirical cumulative distributions (%" PetscInt_FMT " samples)'\n", st->n_used);
    fprintf(f, "set yrange [0:1.05]\nset ylabel 'cumulative probability (fraction)'\nset key inside bottom right\nset xrange [*:*]\n");
    fprintf(f, "set title 'plateau modulus E*'\nset xlabel 'E* (MPa)'\n");
    if (st->n_E_star > 0)
      fprintf(f, "plot 'ecdf_E_star.csv' using 2:3 with steps lw 2.5 lc rgb '#1f77b4' title 'empirical', '' using 2:3 with points pt 7 ps 1.2 lc rgb '#1f77b4' notitle\n");
    else
      fprintf(f, "set label 1 'no E* (no E(ε) fit succeeded)' at graph 0.5, graph 0.5 center\nplot [0:1] NaN notitle\nunset label 1\n");
    if (wb->fitted)
      fprintf(f, "set title sprintf('strength σ_c; Weibull k = %%.3g, σ_0 = %%.3g MPa', k, x0)\n");
    else
      fprintf(f, "set title 'strength σ_c'\n");
    fprintf(f, "set xlabel 'σ_c (MPa)'\n");
    fprintf(f, "plot ");
    if (wb->fitted) {
      fprintf(f, "'weibull_fit.csv' using 1:3:4 with filledcurves fc rgb '#d62728' fs transparent solid 0.2 noborder title sprintf('%%g %%%% band', confidence), \\\n");
      fprintf(f, "     '' using 1:2 with lines lw 2.5 lc rgb '#d62728' title 'Weibull fit', \\\n     ");
    }
    fprintf(f, "'ecdf_sigma_c.csv' using 2:3 with steps lw 2.5 lc rgb '#000000' title 'empirical', '' using 2:3 with points pt 7 ps 1.2 lc rgb '#000000' notitle\n");
    fprintf(f, "unset multiplot\nset yrange [*:*]\n");
    fprintf(f, "set terminal pngcairo size 1100,760 enhanced font 'DejaVu Sans,16' linewidth 1.5\n\n");
  }
  if (sc->weibull) {
    fprintf(f, "# Weibull plot: ln(-ln(1 - F)) against sigma_c on a log axis, points at Bernard's median ranks (i - 0.3)/(n + 0.4).\n");
    fprintf(f, "set output 'weibull.png'\n");
    fprintf(f, "set title sprintf('Weibull plot of σ_c: k = %%.3g (bias-corrected %%.3g), σ_0 = %%.3g MPa', k, %.6g, x0)\n", (double)wb->shape_unbiased);
    {
      /* x: the band's range; y: F from 0.01 to 0.99 at least, and every point. */
      const PetscReal  q_lo = 0.8 * st->sigma_c_sorted[0], q_hi = 1.15 * st->sigma_c_sorted[st->n_sigma_c - 1];
      const PetscReal  y_first = log(-log1p(-(1 - 0.3) / (st->n_sigma_c + 0.4))), y_last = log(-log1p(-(st->n_sigma_c - 0.3) / (st->n_sigma_c + 0.4)));
      const PetscReal  coarse[4] = {1, 2, 3, 5}, fine[11] = {1, 1.5, 2, 2.5, 3, 4, 5, 6, 7, 8, 9};
      const PetscReal *mantissa   = coarse;
      int              n_mantissa = 4, ticks = 0;

      /* Ticks at 1, 2, 3, 5 x 10^j, or finer where that leaves fewer than four. */
      for (int pass = 0; pass < 2; pass++) {
        int count = 0;
        for (int e = (int)PetscFloorReal(log10(q_lo)); e <= (int)PetscCeilReal(log10(q_hi)); e++)
          for (int m = 0; m < n_mantissa; m++) {
            const PetscReal tick = mantissa[m] * PetscPowReal(10, e);
            if (tick >= q_lo && tick <= q_hi) count++;
          }
        if (count >= 4) break;
        mantissa   = fine;
        n_mantissa = 11;
      }
      fprintf(f, "set logscale x\nset xrange [%.6g:%.6g]\nset xtics (", (double)q_lo, (double)q_hi);
      for (int e = (int)PetscFloorReal(log10(q_lo)); e <= (int)PetscCeilReal(log10(q_hi)); e++)
        for (int m = 0; m < n_mantissa; m++) {
          const PetscReal tick = mantissa[m] * PetscPowReal(10, e);
          if (tick >= q_lo && tick <= q_hi) fprintf(f, "%s%.6g", ticks++ ? ", " : "", (double)tick);
        }
      if (!ticks) fprintf(f, "%.6g", (double)st->sigma_c_sorted[0]);
      fprintf(f, ")\nset yrange [%.4g:%.4g]\n", (double)PetscMin(-4.7, y_first - 1), (double)PetscMax(1.6, y_last + 0.5));
    }
    fprintf(f, "set xlabel 'σ_c (MPa, log scale)'\nset ylabel 'ln(−ln(1 − F))'\nset key inside top left\n");
    fprintf(f, "set ytics nomirror\nset link y2\nset y2label 'cumulative probability F (fraction)'\n");
    fprintf(f, "set y2tics ('0.01' log(-log(0.99)), '0.05' log(-log(0.95)), '0.1' log(-log(0.9)), '0.25' log(-log(0.75)), '0.5' log(-log(0.5)), '0.75' log(-log(0.25)), '0.9' log(-log(0.1)), '0.99' log(-log(0.01)))\n");
    fprintf(f, "plot 'weibull_fit.csv' using 1:6:7 with filledcurves fc rgb '#d62728' fs transparent solid 0.2 noborder title sprintf('%%g %%%% profile-likelihood band', confidence), \\\n");
    fprintf(f, "     '' using 1:5 with lines lw 2.5 lc rgb '#d62728' title 'maximum-likelihood fit', \\\n");
    fprintf(f, "     'weibull.csv' using 2:5 with points pt 7 ps 1.5 lc rgb '#000000' title 'samples (median ranks)'\n");
    fprintf(f, "unset logscale x\nunset link y2\nunset y2tics\nunset y2label\nset ytics mirror\nset xtics autofreq\nset xrange [*:*]\nset yrange [*:*]\n\n");
  }
  if (sc->regression) {
    fprintf(f, "# sigma_c against E* (error bars: the standard error of each E* fit) with the least-squares line.\n");
    fprintf(f, "set output 'sigma_c_vs_E_star.png'\n");
    fprintf(f, "set title sprintf('Strength against plateau modulus (%%d samples)', %" PetscInt_FMT ")\n", r->n);
    fprintf(f, "set xlabel 'E* (MPa)'\nset ylabel 'σ_c (MPa)'\nset key inside top left\nset xrange [*:*]\n");
    fprintf(f, "plot 'samples.csv' using 5:(strcol(16) eq 'ok' ? $4 : NaN):(valid(6) ? $6 : 0) with xerrorbars pt 7 ps 1.5 lc rgb '#1f77b4' title 'samples', \\\n");
    fprintf(f, "     (x >= Es_lo && x <= Es_hi) ? a + b*x : NaN with lines lw 2.5 lc rgb '#d62728' title sprintf('σ_c = %%.3g MPa + (%%.3g ± %%.2g) E*,  r = %%.3f', a, b, b_se, r)\n");
  }
  PetscFunctionReturn(0);
}

/* Whether a program name (no '/': searched on PATH) can be run. */
static PetscBool Runnable(const char *program)
{
  const char *path = getenv("PATH");
  char        candidate[PETSC_MAX_PATH_LEN];

  if (!program[0]) return PETSC_FALSE;
  if (strchr(program, '/')) return (PetscBool)(access(program, X_OK) == 0);
  while (path && *path) {
    const char  *end       = strchr(path, ':');
    const size_t length    = end ? (size_t)(end - path) : strlen(path);
    const size_t n_program = strlen(program);
    if (length + n_program + 3 <= sizeof(candidate)) {
      if (length)
        memcpy(candidate, path, length);
      else
        candidate[0] = '.';
      candidate[length ? length : 1] = '/';
      memcpy(candidate + (length ? length : 1) + 1, program, n_program + 1);
      if (access(candidate, X_OK) == 0) return PETSC_TRUE;
    }
    path = end ? end + 1 : NULL;
  }
  return PETSC_FALSE;
}

/* s in single quotes for sh. */
static void ShellQuoted(char *out, size_t size, const char *s)
{
  size_t n = 0;

  if (n + 1 < size) out[n++] = '\'';
  for (const char *c = s; *c && n + 5 < size; c++) {
    if (*c == '\'') {
      memcpy(out + n, "'\\''", 4);
      n += 4;
    } else
      out[n++] = *c;
  }
  if (n + 1 < size) out[n++] = '\'';
  out[n] = '\0';
}

static PetscBool warned = PETSC_FALSE;

PetscErrorCode FNStatsWritePlots(FNStats st, const char dir[])
{
  Script      sc;
  char        path[PETSC_MAX_PATH_LEN], command[4 * PETSC_MAX_PATH_LEN], qdir[2 * PETSC_MAX_PATH_LEN], qprogram[2 * PETSC_MAX_PATH_LEN];
  const char *png[5];
  PetscBool   made[5];
  int         status;

  PetscFunctionBeginUser;
  sc.st         = st;
  sc.curves     = (PetscBool)(st->n_used > 0);
  sc.modulus    = (PetscBool)(st->n_bins > 0 && st->n_used > 0);
  sc.cdf        = (PetscBool)(st->n_sigma_c > 0);
  sc.weibull    = st->weibull.fitted;
  sc.regression = st->regression.fitted;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/plots.gp", dir));
  PetscCall(FNFileWrite(path, WriteScript, &sc));
  png[0]  = "curves.png";
  png[1]  = "modulus.png";
  png[2]  = "cdf.png";
  png[3]  = "weibull.png";
  png[4]  = "sigma_c_vs_E_star.png";
  made[0] = sc.curves;
  made[1] = sc.modulus;
  made[2] = sc.cdf;
  made[3] = sc.weibull;
  made[4] = sc.regression;
  /* A figure of an earlier run that this run has no data for must not stay. */
  for (int i = 0; i < 5; i++) {
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", dir, png[i]));
    if (!made[i] || st->options.plots) (void)remove(path);
  }
  if (!st->options.plots) PetscFunctionReturn(0);
  if (!Runnable(st->options.gnuplot)) {
    if (!warned) fprintf(stderr, "fibrilnet: warning: gnuplot (-stats_gnuplot %s) not found: no PNG figures; the data and %s/plots.gp are written, run gnuplot on it where it is installed\n", st->options.gnuplot, dir);
    warned = PETSC_TRUE;
    PetscFunctionReturn(0);
  }
  ShellQuoted(qdir, sizeof(qdir), dir);
  ShellQuoted(qprogram, sizeof(qprogram), st->options.gnuplot);
  PetscCall(PetscSNPrintf(command, sizeof(command), "cd %s && %s plots.gp > plots.log 2>&1", qdir, qprogram));
  fflush(stdout);
  fflush(stderr);
  status = system(command);
  if (status != 0) {
    if (!warned) fprintf(stderr, "fibrilnet: warning: gnuplot failed on %s/plots.gp (status %d), see %s/plots.log; the data files are written\n", dir, status, dir);
    warned = PETSC_TRUE;
  } else {
    struct stat sb;
    /* gnuplot's warnings (e.g. a data file with no valid points) mean a figure lacks something. */
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/plots.log", dir));
    if (stat(path, &sb) == 0 && sb.st_size > 0) {
      if (!warned) fprintf(stderr, "fibrilnet: warning: gnuplot warned while drawing %s/plots.gp, see %s/plots.log\n", dir, dir);
      warned = PETSC_TRUE;
    } else
      (void)remove(path);
  }
  PetscFunctionReturn(0);
}
