/* Preconditioners for CG on a network's Hessian, for networks whose CHOLMOD
   factor does not fit: the preconditioner the options choose (-pc_type and
   its options; none: fibrilnet's CHOLMOD factor), built from the Hessian's
   convex part as in the ramp. One line: unknowns, the set-up time, CG
   iterations and time to 1e-1 (the Newton step's tolerance) and to 1e-6
   relative residual, the peak memory (of all ranks). Under mpirun -n N
   the ramp's preconditioner over N ranks (solve/distributed.c), -pc_type
   choosing the parallel one. The Hessian is the one at
   an affine stretch -strain (0.01) along y; the right-hand side is random
   (seed 1: every mode of the error present), or with -rhs gradient the
   negative gradient there (a ramp increment's first Newton solve).
   -rigid_body_modes gives the preconditioner the six rigid-body modes of the
   free nodes as the near-null space (GAMG, ML and hypre read it).
   -metis_parts K with -pc_type asm: K subdomains, METIS's partition of the
   graph of free nodes the Hessian couples (PETSc's own ASM blocks on one
   process are contiguous ranges of unknowns, which here are fibrils
   scattered over the box). With -two_level, additive two-level Schwarz:
   that ASM (options prefix -sub_0_) plus a coarse correction on the
   subdomains' rigid-body modes (6 K unknowns).
   Usage: build/bench/precond [-net FILE | generation options] [-strain e]
          [-rhs random|gradient] [-label NAME] [-rigid_body_modes]
          [KSP and PC options] */
#include "fibrilnet.h"
#include <sys/resource.h>
#include <metis.h>

/* One OpenBLAS thread, as in bin/fibrilnet: a second one busy-waits beside
   every solve. */
extern void openblas_set_num_threads(int) __attribute__((weak));

typedef struct {
  Mat W, E; /* the coarse space and the LU factor of W' P W */
  Vec t, s;
} Coarse;

static PetscErrorCode ApplyCoarse(PC pc, Vec r, Vec y)
{
  Coarse *coarse;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &coarse));
  PetscCall(MatMultTranspose(coarse->W, r, coarse->t));
  PetscCall(MatSolve(coarse->E, coarse->t, coarse->s));
  PetscCall(MatMult(coarse->W, coarse->s, y));
  PetscFunctionReturn(0);
}

/* K subdomains of the free nodes by METIS (k-way, on the node graph of P's
   3x3 blocks), given to PCASM as index sets of unknowns. */
static PetscErrorCode MetisSubdomains(PC pc, Mat P, const PetscScalar *coordinates, PetscInt K, PetscBool two_level)
{
  const PetscInt *ia, *ja;
  PetscInt        n, nodes;
  PetscBool       done;
  idx_t          *xadj, *adjncy, *part, nvtxs, ncon = 1, nparts = (idx_t)K, cut;
  IS             *is;

  PetscFunctionBeginUser;
  PetscCall(MatGetRowIJ(P, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  nodes = n / 3;
  PetscCall(PetscMalloc3(nodes + 1, &xadj, ia[n] / 3 + 1, &adjncy, nodes, &part));
  xadj[0] = 0;
  for (PetscInt i = 0; i < nodes; i++) {
    xadj[i + 1] = xadj[i];
    for (PetscInt k = ia[3 * i]; k < ia[3 * i + 1]; k += 3) /* one column per 3x3 block */
      if (ja[k] / 3 != i) adjncy[xadj[i + 1]++] = (idx_t)(ja[k] / 3);
  }
  nvtxs = (idx_t)nodes;
  PetscCheck(METIS_PartGraphKway(&nvtxs, &ncon, xadj, adjncy, NULL, NULL, NULL, &nparts, NULL, NULL, NULL, &cut, part) == METIS_OK, PETSC_COMM_SELF, PETSC_ERR_LIB, "METIS failed");
  PetscCall(PetscMalloc1(K, &is));
  for (PetscInt p = 0; p < K; p++) {
    PetscInt *dofs, m = 0;
    PetscCall(PetscMalloc1(3 * nodes, &dofs));
    for (PetscInt i = 0; i < nodes; i++)
      if (part[i] == p)
        for (PetscInt c = 0; c < 3; c++) dofs[m++] = 3 * i + c;
    PetscCall(ISCreateGeneral(PETSC_COMM_SELF, m, dofs, PETSC_OWN_POINTER, &is[p]));
  }
  if (two_level) {
    /* Additive two-level Schwarz: ASM over the subdomains plus the coarse
       correction W (W' P W)^-1 W', W per subdomain its 3 translations and 3
       rotations about its centroid. */
    Coarse    *coarse;
    PC         asm_pc, coarse_pc;
    PetscReal *centroid, *count;
    Mat        E;
    PetscCall(PetscNew(&coarse));
    PetscCall(PetscCalloc2(3 * K, &centroid, K, &count));
    for (PetscInt i = 0; i < nodes; i++) {
      count[part[i]] += 1;
      for (PetscInt c = 0; c < 3; c++) centroid[3 * part[i] + c] += coordinates[3 * i + c];
    }
    for (PetscInt p = 0; p < K; p++)
      for (PetscInt c = 0; c < 3; c++) centroid[3 * p + c] /= PetscMax(count[p], 1);
    PetscCall(MatCreateSeqAIJ(PETSC_COMM_SELF, n, 6 * K, 4, NULL, &coarse->W));
    for (PetscInt i = 0; i < nodes; i++) {
      const PetscInt p = part[i];
      PetscReal      r[3];
      for (PetscInt c = 0; c < 3; c++) r[c] = coordinates[3 * i + c] - centroid[3 * p + c];
      for (PetscInt c = 0; c < 3; c++) PetscCall(MatSetValue(coarse->W, 3 * i + c, 6 * p + c, 1.0, INSERT_VALUES));
      /* rotations about x, y, z: omega x r */
      PetscCall(MatSetValue(coarse->W, 3 * i + 1, 6 * p + 3, -r[2], INSERT_VALUES));
      PetscCall(MatSetValue(coarse->W, 3 * i + 2, 6 * p + 3, r[1], INSERT_VALUES));
      PetscCall(MatSetValue(coarse->W, 3 * i + 0, 6 * p + 4, r[2], INSERT_VALUES));
      PetscCall(MatSetValue(coarse->W, 3 * i + 2, 6 * p + 4, -r[0], INSERT_VALUES));
      PetscCall(MatSetValue(coarse->W, 3 * i + 0, 6 * p + 5, -r[1], INSERT_VALUES));
      PetscCall(MatSetValue(coarse->W, 3 * i + 1, 6 * p + 5, r[0], INSERT_VALUES));
    }
    PetscCall(MatAssemblyBegin(coarse->W, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(coarse->W, MAT_FINAL_ASSEMBLY));
    PetscCall(PetscFree2(centroid, count));
    PetscCall(MatPtAP(P, coarse->W, MAT_INITIAL_MATRIX, 2.0, &E));
    PetscCall(MatConvert(E, MATSEQDENSE, MAT_INITIAL_MATRIX, &coarse->E));
    PetscCall(MatDestroy(&E));
    PetscCall(MatLUFactor(coarse->E, NULL, NULL, NULL));
    PetscCall(MatCreateVecs(coarse->E, &coarse->t, &coarse->s));
    PetscCall(PCSetType(pc, PCCOMPOSITE));
    PetscCall(PCCompositeSetType(pc, PC_COMPOSITE_ADDITIVE));
    PetscCall(PCCompositeAddPCType(pc, PCASM));
    PetscCall(PCCompositeAddPCType(pc, PCSHELL));
    PetscCall(PCCompositeGetPC(pc, 0, &asm_pc));
    PetscCall(PCASMSetLocalSubdomains(asm_pc, K, is, NULL));
    PetscCall(PCCompositeGetPC(pc, 1, &coarse_pc));
    PetscCall(PCShellSetContext(coarse_pc, coarse));
    PetscCall(PCShellSetApply(coarse_pc, ApplyCoarse));
    PetscCall(PCSetFromOptions(pc));
  } else
    PetscCall(PCASMSetLocalSubdomains(pc, K, is, NULL));
  for (PetscInt p = 0; p < K; p++) PetscCall(ISDestroy(&is[p]));
  PetscCall(PetscFree(is));
  PetscCall(PetscFree3(xadj, adjncy, part));
  PetscCall(MatRestoreRowIJ(P, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscFunctionReturn(0);
}

static double PeakMemoryGB(void)
{
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return (double)usage.ru_maxrss / (1024.0 * 1024.0); /* kB on Linux */
}

int main(int argc, char **argv)
{
  FNNetwork   net;
  FNEnergy    energy;
  PetscBool  *prescribed, rigid = PETSC_FALSE, two_level = PETSC_FALSE;
  PetscReal   E, strain = 0.01, y0 = PETSC_MAX_REAL, *gradient;
  Mat         H, P;
  Vec         b, u, coordinates;
  KSP         ksp;
  PC          pc;
  FNCholmod   chol = NULL;
  PCType      type;
  PetscInt    n, its[2], metis_parts = 0;
  PetscMPIInt ranks;
  double      peak;
  double      t0, t_setup, t_solve[2];
  char        label[64] = "", rhs[16] = "random";

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  if (openblas_set_num_threads) openblas_set_num_threads(1);
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-strain", &strain, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-rigid_body_modes", &rigid, NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-label", label, sizeof(label), NULL));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-rhs", rhs, sizeof(rhs), NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-metis_parts", &metis_parts, NULL));
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-two_level", &two_level, NULL));
  PetscCheck(!strcmp(rhs, "random") || !strcmp(rhs, "gradient"), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-rhs %s: expected random or gradient", rhs);
  PetscCall(FNNetworkFromOptions(PETSC_COMM_WORLD, &net));
  for (PetscInt i = 0; i < net->n_nodes; i++) y0 = PetscMin(y0, net->x[3 * i + 1]);
  for (PetscInt i = 0; i < net->n_nodes; i++) net->x[3 * i + 1] = y0 + (1 + strain) * (net->x[3 * i + 1] - y0);
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(PetscMalloc2(net->n_nodes, &prescribed, 3 * net->n_nodes, &gradient));
  for (PetscInt i = 0; i < net->n_nodes; i++) prescribed[i] = (PetscBool)(net->grip[i] != FN_GRIP_FREE);
  PetscCall(FNEnergySetPrescribed(energy, prescribed));
  PetscCall(FNEnergyEvaluate(energy, net->x, NULL, &E, gradient));
  PetscCall(FNEnergyHessian(energy, net->x, &H));
  PetscCall(FNEnergyConvexHessian(energy, net->x, &P));
  PetscCall(MatCreateVecs(H, &u, &b));
  PetscCall(VecGetSize(b, &n));
  if (!strcmp(rhs, "random")) {
    PetscRandom rng;
    PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
    PetscCall(PetscRandomSetSeed(rng, 1));
    PetscCall(PetscRandomSeed(rng));
    PetscCall(VecSetRandom(b, rng));
    PetscCall(PetscRandomDestroy(&rng));
  } else {
    PetscScalar *a;
    PetscCall(VecGetArrayWrite(b, &a));
    FNEnergyGatherFree(energy, gradient, a);
    PetscCall(VecRestoreArrayWrite(b, &a));
    PetscCall(VecScale(b, -1));
  }
  if (rigid) {
    MatNullSpace modes;
    PetscScalar *a;
    PetscCall(VecDuplicate(u, &coordinates));
    PetscCall(VecSetBlockSize(coordinates, 3));
    PetscCall(VecGetArrayWrite(coordinates, &a));
    FNEnergyGatherFree(energy, net->x, a);
    PetscCall(VecRestoreArrayWrite(coordinates, &a));
    PetscCall(MatNullSpaceCreateRigidBody(coordinates, &modes));
    PetscCall(MatSetNearNullSpace(P, modes));
    PetscCall(MatNullSpaceDestroy(&modes));
    PetscCall(VecDestroy(&coordinates));
  }
  PetscCall(KSPCreate(PETSC_COMM_SELF, &ksp));
  PetscCall(KSPSetType(ksp, KSPCG));
  /* The true residual, comparable between preconditioners. */
  PetscCall(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED));
  PetscCall(KSPSetOperators(ksp, H, P));
  PetscCall(KSPGetPC(ksp, &pc));
  PetscCall(FNCholmodCreate(pc, &chol));
  PetscCall(KSPSetFromOptions(ksp));
  PetscCall(PCGetType(pc, &type));
  if (strcmp(type, PCSHELL)) chol = NULL; /* -pc_type replaced the CHOLMOD shell */
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &ranks));
  if (ranks > 1) {
    /* Under mpirun: the ramp's preconditioner over the ranks, -pc_type for
       the parallel one (default block Jacobi, a CHOLMOD factor per rank). */
    FNDistributedPC dist;
    PC              inner;
    chol = NULL;
    PetscCall(FNDistributedPCCreate(energy, net->x, PETSC_COMM_WORLD, pc, &dist));
    PetscCall(FNDistributedPCGetInner(dist, &inner));
    PetscCall(PCGetType(inner, &type));
  }
  if (metis_parts > 0) {
    PetscScalar *free_x;
    PetscCall(PetscMalloc1(n, &free_x));
    FNEnergyGatherFree(energy, net->x, free_x);
    PetscCall(MetisSubdomains(pc, P, free_x, metis_parts, two_level));
    PetscCall(PetscFree(free_x));
  }
  t0 = MPI_Wtime();
  PetscCall(KSPSetUp(ksp));
  PetscCall(PCSetUp(pc));
  t_setup = MPI_Wtime() - t0;
  for (int k = 0; k < 2; k++) {
    KSPConvergedReason reason;
    PetscCall(KSPSetTolerances(ksp, k ? 1e-6 : 1e-1, PETSC_DEFAULT, PETSC_DEFAULT, 2000));
    t0 = MPI_Wtime();
    PetscCall(KSPSolve(ksp, b, u));
    t_solve[k] = MPI_Wtime() - t0;
    PetscCall(KSPGetIterationNumber(ksp, &its[k]));
    PetscCall(KSPGetConvergedReason(ksp, &reason));
    if (reason == KSP_DIVERGED_PC_FAILED) {
      /* MUMPS says why: INFOG(1) < 0 an error, INFOG(17) the memory (MB)
         the factorisation would need in all. */
      MatSolverType solver = NULL;
      PetscInt      infog1 = 0, infog2 = 0, infog17 = 0;
      Mat           F;
      PetscBool     factored;
      PetscCall(PetscObjectTypeCompareAny((PetscObject)pc, &factored, PCCHOLESKY, PCLU, ""));
      if (factored) PetscCall(PCFactorGetMatSolverType(pc, &solver));
      PetscCheck(solver && !strcmp(solver, MATSOLVERMUMPS), PETSC_COMM_SELF, PETSC_ERR_LIB, "the preconditioner's set-up failed");
      PetscCall(PCFactorGetMatrix(pc, &F));
      PetscCall(MatMumpsGetInfog(F, 1, &infog1));
      PetscCall(MatMumpsGetInfog(F, 2, &infog2));
      PetscCall(MatMumpsGetInfog(F, 17, &infog17));
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "the preconditioner's set-up failed: MUMPS INFOG(1) %" PetscInt_FMT ", INFOG(2) %" PetscInt_FMT ", estimated memory %" PetscInt_FMT " MB", infog1, infog2, infog17);
    }
    if (reason < 0) its[k] = -its[k]; /* did not converge: negative */
  }
  peak = PeakMemoryGB();
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &peak, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-28s %9" PetscInt_FMT " %9.2f %7" PetscInt_FMT " %8.2f %7" PetscInt_FMT " %8.2f %8.2f\n", label[0] ? label : type, n, t_setup, its[0], t_solve[0], its[1], t_solve[1], peak));
  PetscCall(KSPDestroy(&ksp));
  PetscCall(VecDestroy(&u));
  PetscCall(VecDestroy(&b));
  PetscCall(PetscFree2(prescribed, gradient));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscCall(PetscFinalize());
  return 0;
}
