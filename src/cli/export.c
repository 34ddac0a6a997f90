/* fibrilnet export: writes a network (read with -net or generated) as a LAMMPS
   data file plus input scripts (energy check, quasi-static minimisation,
   the paper's damped dynamics) into -out DIR. */
#include "fibrilnet.h"

PetscErrorCode FNCommandExport(void)
{
  FNNetwork   net;
  char        out[PETSC_MAX_PATH_LEN] = "lammps";
  PetscMPIInt rank;
  PetscBool   help;

  PetscFunctionBeginUser;
  PetscCall(FNNetworkFromOptions(PETSC_COMM_WORLD, &net));
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "LAMMPS export", NULL);
  PetscCall(PetscOptionsString("-out", "Directory for network.data, in.energy, in.minimize, in.dynamics (created if missing)", NULL, out, out, sizeof(out), NULL));
  PetscOptionsEnd();
  /* -help lists the options and writes nothing. */
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  if (help) {
    PetscCall(FNNetworkDestroy(&net));
    PetscFunctionReturn(0);
  }
  /* Every rank holds the whole network; one writes it. */
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  if (rank == 0) PetscCall(FNNetworkExportLammps(net, out));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "wrote %s/network.data (%" PetscInt_FMT " atoms, %" PetscInt_FMT " bonds, %" PetscInt_FMT " angles), %s/in.energy, %s/in.minimize, %s/in.dynamics\n", out, net->n_nodes,
                        net->n_segments + FN_LINK_SPRINGS * net->n_links, net->n_bends, out, out, out));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}
