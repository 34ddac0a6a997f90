/* fibrilnet analyze: the statistics of a set of stress-strain curves, measured
   (CSV files, one sample per file or one long file with a sample column) or
   simulated (ramp's DIR/curve.csv). Prints the summary table and writes the
   CSV files, the gnuplot script and the PNG figures into -out DIR. */
#include "fibrilnet.h"

/* Labels must tell samples apart in the table and the plots: where two
   coincide, each becomes "source:label" (or the source alone for
   one-sample files). */
static PetscErrorCode UniqueLabels(PetscInt n, FNCurve curves[])
{
  PetscBool *repeated;

  PetscFunctionBeginUser;
  PetscCall(PetscCalloc1(PetscMax(n, 1), &repeated));
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = i + 1; j < n; j++)
      if (!strcmp(curves[i].label, curves[j].label)) repeated[i] = repeated[j] = PETSC_TRUE;
  for (PetscInt i = 0; i < n; i++) {
    char label[2 * PETSC_MAX_PATH_LEN];
    if (!repeated[i] || !curves[i].source) continue;
    PetscCall(PetscSNPrintf(label, sizeof(label), "%s:%s", curves[i].source, curves[i].label));
    PetscCall(PetscFree(curves[i].label));
    PetscCall(PetscStrallocpy(label, &curves[i].label));
  }
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt j = i + 1; j < n; j++) PetscCheck(strcmp(curves[i].label, curves[j].label), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-curves: sample \"%s\" appears twice (is a file listed twice?)", curves[i].label);
  PetscCall(PetscFree(repeated));
  PetscFunctionReturn(0);
}

PetscErrorCode FNCommandAnalyze(void)
{
  char         **files;
  char           dir[PETSC_MAX_PATH_LEN] = "analysis";
  PetscInt       n_files, n_curves = 0;
  PetscBool      given, help;
  FNCurveFormat  format;
  FNStatsOptions options;
  FNCurve       *curves = NULL;
  FNStats        stats;
  PetscReal      strain_max = 0, stress_max = 0;

  PetscFunctionBeginUser;
  PetscCall(FNOptionsListLength("-curves", &n_files));
  n_files = PetscMax(n_files, 1);
  PetscCall(PetscCalloc1(n_files, &files));
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "fibrilnet analyze: statistics of stress-strain curves (strain as a fraction, stress and moduli in MPa)", NULL);
  PetscCall(PetscOptionsStringArray("-curves", "Curve files (CSV; or directories holding fibrilnet's curve.csv), comma-separated", NULL, files, &n_files, &given));
  PetscCall(PetscOptionsString("-out", "Directory for the tables, the gnuplot script and the figures", NULL, dir, dir, sizeof(dir), NULL));
  PetscOptionsEnd();
  if (!given) n_files = 0;
  PetscCall(FNCurveFormatFromOptions(PETSC_COMM_WORLD, &format));
  PetscCall(FNStatsOptionsFromOptions(PETSC_COMM_WORLD, &options));
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (help) {
    for (PetscInt i = 0; i < n_files; i++) PetscCall(PetscFree(files[i]));
    PetscCall(PetscFree(files));
    PetscFunctionReturn(0);
  }
  PetscCheck(n_files > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "-curves FILE[,FILE...]: no curve files given");
  for (PetscInt i = 0; i < n_files; i++) {
    PetscCall(FNCurvesRead(files[i], &format, &n_curves, &curves));
    PetscCall(PetscFree(files[i]));
  }
  PetscCall(PetscFree(files));
  PetscCall(UniqueLabels(n_curves, curves));
  for (PetscInt i = 0; i < n_curves; i++)
    for (PetscInt p = 0; p < curves[i].n; p++) {
      strain_max = PetscMax(strain_max, PetscAbsReal(curves[i].strain[p]));
      stress_max = PetscMax(stress_max, PetscAbsReal(curves[i].stress[p]));
    }
  /* Units are the commonest mistake with a lab's files: say when they look wrong. */
  if (strain_max > 2) PetscCall(PetscFPrintf(PETSC_COMM_WORLD, stderr, "fibrilnet: warning: strains reach %g (as a fraction); if the files give strain in %%, add -strain_unit percent\n", (double)strain_max));
  if (stress_max > 1e5) PetscCall(PetscFPrintf(PETSC_COMM_WORLD, stderr, "fibrilnet: warning: stresses reach %g MPa; if the files give stress in Pa or kPa, add -stress_unit Pa (or kPa)\n", (double)stress_max));
  PetscCall(FNStatsCompute(n_curves, curves, &options, &stats));
  for (PetscInt i = 0; i < stats->n_samples; i++) {
    const FNSampleStats *s = &stats->samples[i];
    if (s->fit.status == FN_FIT_TOO_FEW_POINTS || s->fit.status == FN_FIT_FAILED)
      PetscCall(PetscFPrintf(PETSC_COMM_WORLD, stderr, "fibrilnet: warning: sample %s (%s): %s; it is kept for sigma_c and left out of E*\n", s->label, curves[i].source ? curves[i].source : "memory", s->fit.message));
  }
  PetscCall(FNStatsView(stats, PETSC_VIEWER_STDOUT_WORLD));
  PetscCall(FNStatsWrite(PETSC_COMM_WORLD, stats, curves, dir));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "\nWritten to %s/: summary.csv, samples.csv, average.csv, modulus_samples.csv, curves.csv, ecdf_E_star.csv, ecdf_sigma_c.csv, weibull.csv, weibull_fit.csv, plots.gp%s\n", dir,
                        options.plots ? " and the PNG figures" : ""));
  PetscCall(FNStatsDestroy(&stats));
  PetscCall(FNCurvesDestroy(n_curves, &curves));
  PetscFunctionReturn(0);
}
