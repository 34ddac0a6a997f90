/* libFuzzer target: the network file reader (FNNetworkRead, `-net FILE`), then
   what every command does first with a network it has read (the report, the
   spanning fraction). A rejected file is normal; its message must be one line
   "FILE:LINE: ..." (or "FILE: ..."). */
#include "fuzz.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  FuzzInitialize();
  fuzz_prefix[0] = fuzz_path;
  return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  FNNetwork   net = NULL;
  PetscViewer viewer;
  PetscReal   fraction;

  FuzzWriteFile(data, size);
  if (FNNetworkRead(PETSC_COMM_SELF, fuzz_path, &net)) {
    if (net) abort(); /* a rejected file must leave nothing allocated */
    return 0;
  }
  if (PetscViewerASCIIOpen(PETSC_COMM_SELF, "/dev/null", &viewer)) abort();
  if (FNNetworkReport(net, viewer)) abort();
  if (FNNetworkSpanningFraction(net, &fraction) || !(fraction >= 0 && fraction <= 1)) abort();
  if (PetscViewerDestroy(&viewer) || FNNetworkDestroy(&net)) abort();
  return 0;
}
