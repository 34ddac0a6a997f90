/* fibrilnet generate: build a network, report it, write it (-net_out). */
#include "fibrilnet.h"

PetscErrorCode FNCommandGenerate(void)
{
  char      path[PETSC_MAX_PATH_LEN] = "network.txt";
  FNNetwork net;
  PetscBool help;

  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "fibrilnet generate", NULL);
  PetscCall(PetscOptionsString("-net_out", "Network file to write", NULL, path, path, sizeof(path), NULL));
  PetscOptionsEnd();
  PetscCall(FNNetworkGenerate(PETSC_COMM_WORLD, &net));
  PetscCall(FNNetworkReport(net, PETSC_VIEWER_STDOUT_WORLD));
  /* -help lists the options (generation reads them) and writes nothing. */
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (!help) {
    PetscCall(FNNetworkWrite(net, path));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "wrote %s\n", path));
  }
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}
