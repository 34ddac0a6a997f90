/* What a CHOLMOD factorisation of the Hessian's convex part costs, by fill-
   reducing ordering and by BLAS threads: for each ordering the factor's
   entries, its flop count, the analysis time and the numeric factorisation
   time, then the chosen ordering's factorisation with 1 and with 2 OpenBLAS
   threads. Times are also given as ratios to the first row's factorisation in
   the same run (the machine is shared and noisy).
   Usage: build/bench/factor [-net FILE | generation options] [-threads 2] */
#include "fibrilnet.h"
#include <cholmod.h>

extern void openblas_set_num_threads(int) __attribute__((weak));

static PetscErrorCode Factor(Mat A, int method, int nmethods, int threads, double *lnz, double *fl, double *t_analyse, double *t_factor, double *t_solve, const char **name)
{
  cholmod_common     c;
  cholmod_sparse     S;
  cholmod_factor    *L;
  const PetscInt    *ia, *ja;
  const PetscScalar *v;
  PetscInt           n;
  PetscBool          done;
  double             t0, beta[2] = {0, 0};
  static const char *names[] = {"natural", "given", "AMD", "METIS", "NESDIS", "COLAMD", "", "", "postordered"};

  PetscFunctionBeginUser;
  PetscCall(MatGetRowIJ(A, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCall(MatSeqAIJGetArrayRead(A, &v));
  PetscCall(PetscMemzero(&S, sizeof(S)));
  S.nrow = S.ncol = (size_t)n;
  S.nzmax         = (size_t)ia[n];
  S.p             = (void *)ia;
  S.i             = (void *)ja;
  S.x             = (void *)v;
  S.stype         = 1;
  S.itype         = CHOLMOD_INT;
  S.xtype         = CHOLMOD_REAL;
  S.dtype         = CHOLMOD_DOUBLE;
  S.sorted = S.packed = 1;
  cholmod_start(&c);
  c.print = 0;
  if (nmethods > 0) {
    c.nmethods           = nmethods;
    c.method[0].ordering = method;
    if (nmethods > 1) {
      c.method[0].ordering = CHOLMOD_AMD;
      c.method[1].ordering = CHOLMOD_METIS;
      c.method[2].ordering = CHOLMOD_NESDIS;
    }
  }
  if (openblas_set_num_threads) openblas_set_num_threads(threads);
  t0 = MPI_Wtime();
  L  = cholmod_analyze(&S, &c);
  PetscCheck(L, PETSC_COMM_SELF, PETSC_ERR_LIB, "analysis failed");
  *t_analyse = MPI_Wtime() - t0;
  beta[0]    = 1e-8; /* the convex part of a floppy piece can be singular */
  t0         = MPI_Wtime();
  cholmod_factorize_p(&S, beta, NULL, 0, L, &c);
  *t_factor = MPI_Wtime() - t0;
  {
    cholmod_dense *b = cholmod_ones((size_t)n, 1, CHOLMOD_REAL, &c), *x;
    t0               = MPI_Wtime();
    for (int k = 0; k < 5; k++) {
      x = cholmod_solve(CHOLMOD_A, L, b, &c);
      cholmod_free_dense(&x, &c);
    }
    *t_solve = (MPI_Wtime() - t0) / 5;
    cholmod_free_dense(&b, &c);
  }
  if (openblas_set_num_threads) openblas_set_num_threads(1);
  *lnz  = c.lnz;
  *fl   = c.fl;
  *name = nmethods > 1 ? "AMD, METIS, NESDIS: best" : nmethods == 1 ? names[method] : "default (nmethods 0)";
  if (nmethods == 0 || nmethods > 1) {
    static char chosen[64];
    PetscCall(PetscSNPrintf(chosen, sizeof(chosen), "%s -> %s", *name, names[c.method[c.selected].ordering]));
    *name = chosen;
  }
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
  PetscCall(MatSeqAIJRestoreArrayRead(A, &v));
  PetscCall(MatRestoreRowIJ(A, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  FNNetwork  net;
  FNEnergy   energy;
  PetscBool *prescribed;
  PetscReal  E;
  PetscInt   threads = 2;
  Mat        P;
  double     base      = 0;
  const int  rows[][2] = {{CHOLMOD_METIS, 1}, {CHOLMOD_AMD, 1}, {CHOLMOD_METIS, 1}, {CHOLMOD_NESDIS, 1}, {0, 0}, {0, 3}};

  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-threads", &threads, NULL));
  PetscCall(FNNetworkFromOptions(PETSC_COMM_WORLD, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(PetscMalloc1(net->n_nodes, &prescribed));
  for (PetscInt n = 0; n < net->n_nodes; n++) prescribed[n] = (PetscBool)(net->grip[n] != FN_GRIP_FREE);
  PetscCall(FNEnergySetPrescribed(energy, prescribed));
  PetscCall(FNEnergyEvaluate(energy, net->x, NULL, &E, NULL));
  PetscCall(FNEnergyConvexHessian(energy, net->x, &P));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-34s %7s %12s %10s %10s %10s %8s %8s\n", "ordering", "threads", "nnz(L)", "Gflop", "analyse/s", "factor/s", "ratio", "solve/s"));
  for (size_t r = 0; r < sizeof(rows) / sizeof(rows[0]); r++) {
    double      lnz, fl, ta, tf, ts;
    const char *name;
    PetscCall(Factor(P, rows[r][0], rows[r][1], 1, &lnz, &fl, &ta, &tf, &ts, &name));
    if (r == 0) base = tf;
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-34s %7d %12.4g %10.1f %10.2f %10.2f %8.2f %8.3f\n", name, 1, lnz, fl / 1e9, ta, tf, tf / base, ts));
  }
  {
    double      lnz, fl, ta, tf, ts;
    const char *name;
    PetscCall(Factor(P, CHOLMOD_NESDIS, 1, (int)threads, &lnz, &fl, &ta, &tf, &ts, &name));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%-34s %7d %12.4g %10.1f %10.2f %10.2f %8.2f %8.3f\n", name, (int)threads, lnz, fl / 1e9, ta, tf, tf / base, ts));
  }
  {
    /* CG on the Hessian with the lagged-factor preconditioner, its solves in
       double (CHOLMOD's) and in single precision: iterations to 1e-1 and 1e-8. */
    PetscPrintf(PETSC_COMM_WORLD, "%-34s %10s %10s %10s\n", "preconditioner solves", "its_1e-1", "its_1e-8", "seconds");
    for (int single = 0; single < 2; single++) {
      KSP         ksp;
      PC          pc;
      FNCholmod   chol;
      Mat         H;
      Vec         b, x;
      PetscRandom rng;
      PetscInt    its[2];
      double      t0;
      PetscCall(PetscOptionsSetValue(NULL, "-cholmod_single_solve", single ? "true" : "false"));
      PetscCall(FNEnergyHessian(energy, net->x, &H));
      PetscCall(FNEnergyConvexHessian(energy, net->x, &P));
      PetscCall(KSPCreate(PETSC_COMM_SELF, &ksp));
      PetscCall(KSPSetType(ksp, KSPCG));
      PetscCall(KSPSetOperators(ksp, H, P));
      PetscCall(KSPGetPC(ksp, &pc));
      PetscCall(FNCholmodCreate(pc, &chol));
      PetscCall(MatCreateVecs(H, &x, &b));
      PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
      PetscCall(VecSetRandom(b, rng));
      PetscCall(PetscRandomDestroy(&rng));
      PetscCall(KSPSetUp(ksp));
      t0 = MPI_Wtime();
      for (int k = 0; k < 2; k++) {
        PetscCall(KSPSetTolerances(ksp, k ? 1e-8 : 1e-1, PETSC_DEFAULT, PETSC_DEFAULT, 1000));
        PetscCall(KSPSolve(ksp, b, x));
        PetscCall(KSPGetIterationNumber(ksp, &its[k]));
      }
      PetscPrintf(PETSC_COMM_WORLD, "%-34s %10d %10d %10.2f\n", single ? "single precision" : "double (CHOLMOD)", (int)its[0], (int)its[1], MPI_Wtime() - t0);
      PetscCall(VecDestroy(&x));
      PetscCall(VecDestroy(&b));
      PetscCall(KSPDestroy(&ksp));
    }
  }
  PetscCall(PetscFree(prescribed));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscCall(PetscFinalize());
  return 0;
}
