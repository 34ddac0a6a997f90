/* libFuzzer target: the curve-file reader (FNCurvesRead, `analyze -curves`).
   The first byte of the input chooses the reading options (columns by name or
   number, a sample column, units), the rest is the file. A rejected file is
   normal; its message must be one line "FILE:LINE: ..." (or "FILE: ...", or,
   for a column option, the option's name). */
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  FuzzInitialize();
  fuzz_prefix[0] = fuzz_path;
  fuzz_prefix[1] = "-strain_column";
  fuzz_prefix[2] = "-stress_column";
  fuzz_prefix[3] = "-sample_column";
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  static const char *const strain_spec[] = {"", "strain", "1", "3"}, *const stress_spec[] = {"", "Stress", "2", "0"}, *const sample_spec[] = {"", "sample", "3", ""};
  FNCurveFormat format;
  FNCurve      *curves   = NULL;
  PetscInt      n_curves = 0;
  uint8_t       choice   = size ? data[0] : 0;

  memset(&format, 0, sizeof(format));
  snprintf(format.strain_column, sizeof(format.strain_column), "%s", strain_spec[choice & 3]);
  snprintf(format.stress_column, sizeof(format.stress_column), "%s", stress_spec[(choice >> 2) & 3]);
  snprintf(format.sample_column, sizeof(format.sample_column), "%s", sample_spec[(choice >> 4) & 3]);
  format.strain_unit = (choice >> 6) & 1 ? FN_STRAIN_PERCENT : FN_STRAIN_FRACTION;
  format.stress_unit = (choice >> 7) & 1 ? FN_STRESS_KPA : FN_STRESS_MPA;
  FuzzWriteFile(size ? data + 1 : data, size ? size - 1 : 0);
  if (FNCurvesRead(fuzz_path, &format, &n_curves, &curves)) {
    if (curves || n_curves) abort(); /* a rejected file must leave nothing allocated */
    return 0;
  }
  for (PetscInt i = 0; i < n_curves; i++) {
    if (curves[i].n < 1 || !curves[i].label || !curves[i].label[0]) abort();
    for (PetscInt p = 0; p < curves[i].n; p++) {
      if (!PetscIsNormalReal(curves[i].strain[p]) && curves[i].strain[p] != 0) abort();
      if (p && curves[i].strain[p] < curves[i].strain[p - 1]) abort();
      if (PetscIsInfOrNanReal(curves[i].stress[p])) abort();
    }
  }
  if (FNCurvesDestroy(n_curves, &curves)) abort();
  return 0;
}
