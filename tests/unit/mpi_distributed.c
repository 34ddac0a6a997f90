/* The preconditioner over ranks (solve/distributed.c) on 2 ranks: built
   from a convex part of which each rank has assembled only the rows of its
   own nodes (FNDistributedPCAssembleRows()), it is the one built from the
   whole matrix, applied to a vector to the last bit, for block Jacobi,
   GAMG and BDDC. tests/e2e/distributed_cli.sh runs it under mpirun -n 2
   (tests/run, which runs the test_* programs on one rank, does not). */
#include <slepcsys.h>
#include "fixtures.h"

static const char *const solvers[][2] = {
    {"bjacobi", NULL},
    {"gamg", "gamg"},
    {"bddc", "bddc"},
};

/* The state a ramp solves at: the free nodes moved off the generated
   positions by a smooth field, so that bends and links are deformed and
   some elements' Hessians are indefinite (the convex part projects them). */
static void Deform(FNNetwork net, PetscReal *x)
{
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    const PetscReal *p = &net->x[3 * n];
    for (PetscInt k = 0; k < 3; k++) x[3 * n + k] = p[k] + (net->grip[n] == FN_GRIP_FREE ? 0.02 * PetscSinReal(7 * p[(k + 1) % 3] + 3 * p[(k + 2) % 3] + k) : 0);
  }
}

/* The preconditioner of pc_type (NULL: the default) set up from P, applied to b. */
static PetscErrorCode Apply(FNEnergy energy, const PetscReal *x, const char *pc_type, Mat P, Vec b, Vec y)
{
  PC              pc;
  FNDistributedPC dist;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClearValue(NULL, "-pc_type"));
  if (pc_type) PetscCall(PetscOptionsSetValue(NULL, "-pc_type", pc_type));
  PetscCall(PCCreate(PETSC_COMM_SELF, &pc));
  PetscCall(FNDistributedPCCreate(energy, x, energy->net->comm, pc, &dist));
  PetscCall(PCSetOperators(pc, P, P));
  PetscCall(PCSetUp(pc));
  PetscCall(PCApply(pc, b, y));
  PetscCall(PCDestroy(&pc));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckRows(void)
{
  FNNetwork    net = NULL;
  FNEnergy     energy;
  PetscBool   *prescribed;
  PetscReal   *x;
  Mat          S, whole, rows;
  Vec          b, y_whole, y_rows;
  PetscScalar *a;
  PetscInt     n;
  PC           probe;

  PetscFunctionBeginUser;
  PetscCall(GenerateSmall(NULL, NULL, &net));
  net->comm = PETSC_COMM_WORLD; /* the ranks that solve it, as FNNetworkFromOptions() sets */
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(PetscMalloc2(net->n_nodes, &prescribed, 3 * net->n_nodes, &x));
  for (PetscInt i = 0; i < net->n_nodes; i++) prescribed[i] = (PetscBool)(net->grip[i] != FN_GRIP_FREE);
  PetscCall(FNEnergySetPrescribed(energy, prescribed));
  Deform(net, x);
  PetscCall(FNEnergyConvexHessian(energy, x, &S));
  PetscCall(MatDuplicate(S, MAT_COPY_VALUES, &whole));
  PetscCall(MatDuplicate(S, MAT_DO_NOT_COPY_VALUES, &rows));
  {
    FNDistributedPC dist;
    PetscCall(PCCreate(PETSC_COMM_SELF, &probe));
    PetscCall(FNDistributedPCCreate(energy, x, net->comm, probe, &dist));
    PetscCall(FNDistributedPCAssembleRows(dist, x, rows));
    PetscCall(PCDestroy(&probe));
  }
  PetscCall(MatCreateVecs(S, &b, &y_whole));
  PetscCall(VecDuplicate(y_whole, &y_rows));
  PetscCall(VecGetLocalSize(b, &n));
  PetscCall(VecGetArrayWrite(b, &a));
  for (PetscInt i = 0; i < n; i++) a[i] = PetscCosReal(0.37 * i) + 0.1;
  PetscCall(VecRestoreArrayWrite(b, &a));
  for (size_t s = 0; s < PETSC_STATIC_ARRAY_LENGTH(solvers); s++) {
    const PetscScalar *u, *v;
    PetscInt           differ  = 0;
    PetscReal          largest = 0;
    char               name[128];

    PetscCall(Apply(energy, x, solvers[s][1], whole, b, y_whole));
    PetscCall(Apply(energy, x, solvers[s][1], rows, b, y_rows));
    PetscCall(VecGetArrayRead(y_whole, &u));
    PetscCall(VecGetArrayRead(y_rows, &v));
    for (PetscInt i = 0; i < n; i++) {
      if (u[i] != v[i]) differ++;
      largest = PetscMax(largest, PetscAbsReal(u[i] - v[i]));
    }
    PetscCall(VecRestoreArrayRead(y_rows, &v));
    PetscCall(VecRestoreArrayRead(y_whole, &u));
    PetscCall(PetscSNPrintf(name, sizeof(name), "distributed_own_rows_give_the_whole_matrix_preconditioner_%s", solvers[s][0]));
    CheckReport((PetscBool)(differ == 0), name, "%" PetscInt_FMT " of %" PetscInt_FMT " entries differ (largest by %g)", differ, n, (double)largest);
  }
  PetscCall(VecDestroy(&b));
  PetscCall(VecDestroy(&y_whole));
  PetscCall(VecDestroy(&y_rows));
  PetscCall(MatDestroy(&whole));
  PetscCall(MatDestroy(&rows));
  PetscCall(PetscFree2(prescribed, x));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscMPIInt size, rank;

  PetscCall(SlepcInitialize(&argc, &argv, NULL, NULL));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  /* The first rank prints the checks. */
  if (rank) PetscCheck(freopen("/dev/null", "w", stdout), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Could not silence rank %d's output", (int)rank);
  if (size != 2)
    CheckReport(PETSC_FALSE, "distributed_own_rows", "run on %d ranks: expected mpirun -n 2", (int)size);
  else
    PetscCall(CheckRows());
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(SlepcFinalize());
  return check_failures ? 1 : 0;
}
