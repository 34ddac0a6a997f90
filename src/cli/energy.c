/* fibrilnet energy: each term's energy, the total and the gradient norms of a
   network as it stands (its positions may be displaced from the rest state). */
#include "fibrilnet.h"

typedef struct {
  PetscInt         n_nodes;
  const PetscReal *g;
} Gradient;

static PetscErrorCode WriteGradient(FILE *f, const void *ctx)
{
  const Gradient *gradient = (const Gradient *)ctx;

  PetscFunctionBeginUser;
  fprintf(f, "# energy gradient per node (uN): gx gy gz\n");
  for (PetscInt n = 0; n < gradient->n_nodes; n++) fprintf(f, "%.17g %.17g %.17g\n", (double)gradient->g[3 * n], (double)gradient->g[3 * n + 1], (double)gradient->g[3 * n + 2]);
  PetscFunctionReturn(0);
}

PetscErrorCode FNCommandEnergy(void)
{
  char               gradient_path[PETSC_MAX_PATH_LEN] = "";
  PetscBool          write_gradient;
  const char *const *names;
  PetscInt           n_names;
  PetscReal          term_energy[FN_MAX_TERMS], total, norm_all = 0, norm_free = 0, *g;
  FNNetwork          net;
  FNEnergy           energy;

  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "fibrilnet energy", NULL);
  PetscCall(PetscOptionsString("-gradient_out", "File to write the energy gradient to, one node per line (uN)", NULL, gradient_path, gradient_path, sizeof(gradient_path), &write_gradient));
  PetscOptionsEnd();
  PetscCall(FNNetworkFromOptions(PETSC_COMM_WORLD, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(PetscMalloc1(3 * net->n_nodes, &g));
  PetscCall(FNEnergyEvaluate(energy, net->x, term_energy, &total, g));
  for (PetscInt n = 0; n < net->n_nodes; n++)
    for (PetscInt k = 0; k < 3; k++) {
      norm_all += PetscSqr(g[3 * n + k]);
      if (net->grip[n] == FN_GRIP_FREE) norm_free += PetscSqr(g[3 * n + k]);
    }
  PetscCall(FNNetworkReport(net, PETSC_VIEWER_STDOUT_WORLD));
  PetscCall(FNEnergyView(energy, PETSC_VIEWER_STDOUT_WORLD));
  /* Every registered term gets a line, 0 when left out by -terms, so scripts see a fixed set. */
  PetscCall(FNTermNames(&n_names, &names));
  for (PetscInt i = 0; i < n_names; i++) {
    const PetscInt  t     = FNEnergyTermIndex(energy, names[i]);
    const PetscReal value = t >= 0 ? term_energy[t] : 0;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "energy %s %.17g pJ\n", names[i], (double)value));
  }
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "energy total %.17g pJ\n", (double)total));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "gradient_norm all %.17g uN\n", (double)PetscSqrtReal(norm_all)));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "gradient_norm free %.17g uN\n", (double)PetscSqrtReal(norm_free)));
  if (write_gradient) {
    const Gradient gradient = {net->n_nodes, g};
    PetscCall(FNFileWrite(gradient_path, WriteGradient, &gradient));
  }
  PetscCall(PetscFree(g));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}
