/* Times the energy, the energy with its gradient, the Hessian pattern build,
   the Hessian values and those of its convex part on one network (-net FILE
   or generated from options), with the grip nodes prescribed as in a ramp. Ratios are against the plain
   energy evaluation in the same run, since the machine is shared and noisy.
   Usage: build/bench/assembly [-net FILE | generation options] [-repeat R] */
#include "fibrilnet.h"

static PetscReal Now(void)
{
  return (PetscReal)MPI_Wtime();
}

int main(int argc, char **argv)
{
  FNNetwork  net;
  FNEnergy   energy;
  PetscBool *prescribed;
  PetscReal *g, E, t0, t_energy, t_gradient, t_pattern, t_values, t_convex;
  PetscInt   repeat = 5, nnz;
  Mat        H, P;
  MatInfo    info;

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-repeat", &repeat, NULL));
  PetscCall(FNNetworkFromOptions(PETSC_COMM_WORLD, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(PetscMalloc2(3 * net->n_nodes, &g, net->n_nodes, &prescribed));
  for (PetscInt n = 0; n < net->n_nodes; n++) prescribed[n] = (PetscBool)(net->grip[n] != FN_GRIP_FREE);
  PetscCall(FNEnergySetPrescribed(energy, prescribed));
  PetscCall(FNEnergyEvaluate(energy, net->x, NULL, &E, NULL)); /* builds the repulsion list */

  t0 = Now();
  for (PetscInt r = 0; r < repeat; r++) PetscCall(FNEnergyEvaluate(energy, net->x, NULL, &E, NULL));
  t_energy = (Now() - t0) / repeat;
  t0       = Now();
  for (PetscInt r = 0; r < repeat; r++) PetscCall(FNEnergyEvaluate(energy, net->x, NULL, &E, g));
  t_gradient = (Now() - t0) / repeat;
  t0         = Now();
  PetscCall(FNEnergyHessian(energy, net->x, &H)); /* first call builds the pattern */
  t_pattern = Now() - t0;
  t0        = Now();
  for (PetscInt r = 0; r < repeat; r++) PetscCall(FNEnergyHessian(energy, net->x, &H));
  t_values = (Now() - t0) / repeat;
  t_pattern -= t_values;
  t0 = Now();
  for (PetscInt r = 0; r < repeat; r++) PetscCall(FNEnergyConvexHessian(energy, net->x, &P));
  t_convex = (Now() - t0) / repeat;
  PetscCall(MatGetInfo(H, MAT_LOCAL, &info));
  nnz = (PetscInt)info.nz_used;

  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "network: %" PetscInt_FMT " nodes, %" PetscInt_FMT " links, %" PetscInt_FMT " free unknowns, %" PetscInt_FMT " Hessian non-zeros\n", net->n_nodes, net->n_links, 3 * energy->n_free, nnz));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %12s %14s\n", "operation", "seconds", "x energy time"));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %12.4f %14.2f\n", "energy", (double)t_energy, 1.0));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %12.4f %14.2f\n", "energy + gradient", (double)t_gradient, (double)(t_gradient / t_energy)));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %12.4f %14.2f\n", "Hessian pattern (once)", (double)t_pattern, (double)(t_pattern / t_energy)));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %12.4f %14.2f\n", "Hessian values", (double)t_values, (double)(t_values / t_energy)));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %12.4f %14.2f\n", "its convex part's values", (double)t_convex, (double)(t_convex / t_energy)));
  PetscCall(PetscFree2(g, prescribed));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscCall(PetscFinalize());
  return 0;
}
