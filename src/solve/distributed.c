/* The Newton solve's preconditioner spread over the ranks that share one
   network (its communicator has more than one): every rank holds the whole
   network and runs the same serial Newton iteration on it, and the
   preconditioner of the Hessian's convex part, which is most of a solve's
   cost, is one PETSc parallel preconditioner (by default block Jacobi over
   the ranks with a CHOLMOD factor of each rank's block; any -pc_type) of a
   MATMPIAIJ copy of it. The free nodes are split
   by METIS on the graph of the network's segments and links, a function of
   the network and the rank count only; each rank copies its nodes' rows
   from the serial matrix into the distributed one, applies the parallel
   preconditioner to its share of the right-hand side, which every rank
   holds whole, and receives the whole result back (VecScatterCreateToAll),
   so every rank goes on with the same numbers. */
#include "fibrilnet.h"
#include <metis.h>

struct _p_FNDistributedPC {
  MPI_Comm         comm;
  FNEnergy         energy;
  PetscInt         n_free;
  PetscInt        *position;       /* per free node: its place in the distributed order */
  PetscInt        *owned;          /* this rank's free nodes, ascending */
  PetscInt         n_owned, first; /* how many, and the distributed place of the first */
  PetscReal        shift_min;      /* the copy is P + shift_min * mean diagonal * I */
  Mat              serial;         /* the serial matrix the layout below was made for */
  PetscObjectState serial_state;   /* and its nonzero state then */
  PetscInt        *column;         /* per value of the owned serial rows: its distributed column */
  Mat              P;              /* MATMPIAIJ */
  PC               inner;
  Vec              b, x, x_all;
  VecScatter       to_all;
};

static PetscLogEvent event_copy = -1;

/* METIS's k-way partition of the free nodes, joined by segments and link
   springs (broken or not: the split is fixed for the run), into the ranks'
   shares; nodes numbered rank by rank, in node order within a rank. */
static PetscErrorCode Partition(FNDistributedPC d)
{
  const FNNetwork net = d->energy->net;
  const PetscInt *dof = d->energy->dof;
  PetscMPIInt     size, rank;
  PetscInt       *degree, *count, pairs;
  idx_t          *xadj, *adjncy, *part, nvtxs = (idx_t)d->n_free, ncon = 1, nparts, cut;

  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(d->comm, &size));
  PetscCallMPI(MPI_Comm_rank(d->comm, &rank));
  nparts = (idx_t)size;
  pairs  = net->n_segments + FN_LINK_SPRINGS * net->n_links;
  PetscCall(PetscCalloc2(d->n_free + 1, &degree, size + 1, &count));
  PetscCall(PetscMalloc3(d->n_free + 1, &xadj, 2 * pairs + 1, &adjncy, d->n_free + 1, &part));
  for (int pass = 0; pass < 2; pass++) {
    for (PetscInt e = 0; e < pairs; e++) {
      const PetscInt *ends = e < net->n_segments ? net->segment + 2 * e : net->link_spring + 2 * (e - net->n_segments);
      const PetscInt  p = dof[ends[0]], q = dof[ends[1]];
      if (p < 0 || q < 0 || p == q) continue;
      if (pass == 0) {
        degree[p]++;
        degree[q]++;
      } else {
        adjncy[degree[p]++] = (idx_t)q;
        adjncy[degree[q]++] = (idx_t)p;
      }
    }
    if (pass == 0) {
      xadj[0] = 0;
      for (PetscInt i = 0; i < d->n_free; i++) xadj[i + 1] = xadj[i] + (idx_t)degree[i];
      for (PetscInt i = 0; i < d->n_free; i++) degree[i] = (PetscInt)xadj[i];
    }
  }
  if (size > 1 && d->n_free > size) {
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1; /* the same split on every rank and run */
    PetscCheck(METIS_PartGraphKway(&nvtxs, &ncon, xadj, adjncy, NULL, NULL, NULL, &nparts, NULL, NULL, options, &cut, part) == METIS_OK, PETSC_COMM_SELF, PETSC_ERR_LIB, "METIS could not split the network's %" PetscInt_FMT " free nodes into %d parts",
               d->n_free, (int)size);
  } else
    for (PetscInt i = 0; i < d->n_free; i++) part[i] = (idx_t)(i * size / PetscMax(d->n_free, 1));
  for (PetscInt i = 0; i < d->n_free; i++) count[part[i] + 1]++;
  for (PetscMPIInt r = 0; r < size; r++) count[r + 1] += count[r];
  d->first   = count[rank];
  d->n_owned = count[rank + 1] - count[rank];
  PetscCall(PetscMalloc2(d->n_free, &d->position, d->n_owned, &d->owned));
  for (PetscInt i = 0, mine = 0; i < d->n_free; i++) {
    d->position[i] = count[part[i]]++;
    if (part[i] == (idx_t)rank) d->owned[mine++] = i;
  }
  PetscCall(PetscFree2(degree, count));
  PetscCall(PetscFree3(xadj, adjncy, part));
  PetscFunctionReturn(0);
}

static inline PetscBool Owns(FNDistributedPC d, PetscInt node)
{
  return (PetscBool)(d->position[node] >= d->first && d->position[node] < d->first + d->n_owned);
}

/* The distributed matrix laid out for the serial one's pattern (the owned
   rows' columns in the distributed order, preallocated exactly), the
   parallel preconditioner's operator from now on. */
static PetscErrorCode Layout(FNDistributedPC d, Mat S)
{
  const PetscInt *ia, *ja;
  PetscInt        n, *d_nnz, *o_nnz, values = 0, N = 3 * d->n_free;
  PetscBool       done;

  PetscFunctionBeginUser;
  PetscCall(MatGetRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCheck(done && n == N, PETSC_COMM_SELF, PETSC_ERR_PLIB, "The convex part's rows are not readable");
  for (PetscInt l = 0; l < d->n_owned; l++) values += ia[3 * d->owned[l] + 3] - ia[3 * d->owned[l]];
  PetscCall(PetscFree(d->column));
  PetscCall(PetscMalloc1(values, &d->column));
  PetscCall(PetscCalloc2(3 * d->n_owned, &d_nnz, 3 * d->n_owned, &o_nnz));
  for (PetscInt l = 0, v = 0; l < d->n_owned; l++)
    for (PetscInt k = 0; k < 3; k++) {
      const PetscInt row = 3 * d->owned[l] + k;
      for (PetscInt e = ia[row]; e < ia[row + 1]; e++) {
        const PetscInt node = ja[e] / 3;
        d->column[v++]      = 3 * d->position[node] + ja[e] % 3;
        if (Owns(d, node))
          d_nnz[3 * l + k]++;
        else
          o_nnz[3 * l + k]++;
      }
    }
  PetscCall(MatRestoreRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCall(MatDestroy(&d->P));
  PetscCall(MatCreateAIJ(d->comm, 3 * d->n_owned, 3 * d->n_owned, N, N, 0, d_nnz, 0, o_nnz, &d->P));
  PetscCall(MatSetOption(d->P, MAT_NO_OFF_PROC_ENTRIES, PETSC_TRUE));
  PetscCall(MatSetOption(d->P, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(PetscFree2(d_nnz, o_nnz));
  PetscCall(MatSetOption(d->P, MAT_SPD, PETSC_TRUE)); /* P + a positive shift: definite */
  PetscCall(PCSetOperators(d->inner, d->P, d->P));
  d->serial = S;
  PetscCall(MatGetNonzeroState(S, &d->serial_state));
  PetscFunctionReturn(0);
}

/* The owned rows of S + shift into the distributed matrix. */
static PetscErrorCode Copy(FNDistributedPC d, Mat S)
{
  const PetscInt    *ia, *ja;
  const PetscScalar *a;
  PetscInt           n;
  PetscReal          shift;
  PetscBool          done;
  Vec                diagonal;

  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(event_copy, 0, 0, 0, 0));
  /* The mean diagonal of the whole matrix, which every rank holds: the same
     shift on every rank without a reduction. */
  PetscCall(MatCreateVecs(S, &diagonal, NULL));
  PetscCall(MatGetDiagonal(S, diagonal));
  PetscCall(VecSum(diagonal, &shift));
  PetscCall(VecDestroy(&diagonal));
  shift *= d->shift_min / PetscMax(3 * d->n_free, 1);
  PetscCall(MatGetRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCall(MatSeqAIJGetArrayRead(S, &a));
  for (PetscInt l = 0, v = 0; l < d->n_owned; l++)
    for (PetscInt k = 0; k < 3; k++) {
      const PetscInt row = 3 * d->owned[l] + k, global = 3 * (d->first + l) + k, length = ia[row + 1] - ia[row];
      PetscCall(MatSetValues(d->P, 1, &global, length, d->column + v, a + ia[row], INSERT_VALUES));
      v += length;
    }
  PetscCall(MatSeqAIJRestoreArrayRead(S, &a));
  PetscCall(MatRestoreRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCall(MatAssemblyBegin(d->P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(d->P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatShift(d->P, shift));
  PetscCall(PetscLogEventEnd(event_copy, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

static PetscErrorCode SetUp(PC pc)
{
  FNDistributedPC  d;
  Mat              S;
  PetscObjectState state;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &d));
  PetscCall(PCGetOperators(pc, NULL, &S));
  PetscCall(MatGetNonzeroState(S, &state));
  if (S != d->serial || state != d->serial_state || !d->P) PetscCall(Layout(d, S));
  PetscCall(Copy(d, S));
  if (!d->b) {
    PetscCall(MatCreateVecs(d->P, &d->x, &d->b));
    PetscCall(VecScatterCreateToAll(d->x, &d->to_all, &d->x_all));
  }
  PetscCall(PCSetUp(d->inner));
  {
    PCFailedReason reason;
    PetscCall(PCGetFailedReason(d->inner, &reason));
    if (reason) PetscCall(PCSetFailedReason(pc, reason));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode Apply(PC pc, Vec b, Vec x)
{
  FNDistributedPC    d;
  const PetscScalar *in, *all;
  PetscScalar       *share, *out;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &d));
  PetscCall(VecGetArrayRead(b, &in));
  PetscCall(VecGetArrayWrite(d->b, &share));
  for (PetscInt l = 0; l < d->n_owned; l++)
    for (PetscInt k = 0; k < 3; k++) share[3 * l + k] = in[3 * d->owned[l] + k];
  PetscCall(VecRestoreArrayWrite(d->b, &share));
  PetscCall(VecRestoreArrayRead(b, &in));
  PetscCall(PCApply(d->inner, d->b, d->x));
  PetscCall(VecScatterBegin(d->to_all, d->x, d->x_all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(d->to_all, d->x, d->x_all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecGetArrayRead(d->x_all, &all));
  PetscCall(VecGetArrayWrite(x, &out));
  for (PetscInt i = 0; i < d->n_free; i++)
    for (PetscInt k = 0; k < 3; k++) out[3 * i + k] = all[3 * d->position[i] + k];
  PetscCall(VecRestoreArrayWrite(x, &out));
  PetscCall(VecRestoreArrayRead(d->x_all, &all));
  PetscFunctionReturn(0);
}

static PetscErrorCode Destroy(PC pc)
{
  FNDistributedPC d;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &d));
  PetscCall(PCDestroy(&d->inner));
  PetscCall(MatDestroy(&d->P));
  PetscCall(VecDestroy(&d->b));
  PetscCall(VecDestroy(&d->x));
  PetscCall(VecDestroy(&d->x_all));
  PetscCall(VecScatterDestroy(&d->to_all));
  PetscCall(PetscFree2(d->position, d->owned));
  PetscCall(PetscFree(d->column));
  PetscCall(PetscFree(d));
  PetscFunctionReturn(0);
}

PetscErrorCode FNDistributedPCCreate(FNEnergy energy, MPI_Comm comm, PC pc, FNDistributedPC *dist)
{
  FNDistributedPC d;
  PetscBool       given;

  PetscFunctionBeginUser;
  if (event_copy < 0) {
    PetscClassId id;
    PetscCall(PetscClassIdRegister("fibrilnet distributed", &id));
    PetscCall(PetscLogEventRegister("FNDistCopy", id, &event_copy));
  }
  PetscCall(PetscNew(&d));
  d->comm      = comm;
  d->energy    = energy;
  d->n_free    = energy->n_free;
  d->shift_min = 1e-4;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-cholmod_shift_min", &d->shift_min, NULL));
  PetscCall(Partition(d));
  PetscCall(PCCreate(comm, &d->inner));
  /* Unless -pc_type says otherwise, block Jacobi over the ranks with a
     CHOLMOD factor of each rank's block: the same numbers on every run with
     the same ranks, which MUMPS's parallel factor (dynamically scheduled)
     does not give. */
  PetscCall(PetscOptionsHasName(NULL, NULL, "-pc_type", &given));
  if (!given) {
    PetscCall(PCSetType(d->inner, PCBJACOBI));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-sub_pc_type", &given));
    if (!given) PetscCall(PetscOptionsSetValue(NULL, "-sub_pc_type", "cholesky"));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-sub_pc_factor_mat_solver_type", &given));
    if (!given) PetscCall(PetscOptionsSetValue(NULL, "-sub_pc_factor_mat_solver_type", "cholmod"));
  }
  PetscCall(PCSetFromOptions(d->inner));
  PetscCall(PCSetType(pc, PCNONE)); /* frees what the serial PC held */
  PetscCall(PCSetType(pc, PCSHELL));
  PetscCall(PCShellSetName(pc, "the convex part's preconditioner over the network's ranks"));
  PetscCall(PCShellSetContext(pc, d));
  PetscCall(PCShellSetSetUp(pc, SetUp));
  PetscCall(PCShellSetApply(pc, Apply));
  PetscCall(PCShellSetDestroy(pc, Destroy));
  *dist = d;
  PetscFunctionReturn(0);
}

PetscErrorCode FNDistributedPCGetInner(FNDistributedPC dist, PC *inner)
{
  PetscFunctionBeginUser;
  *inner = dist->inner;
  PetscFunctionReturn(0);
}
