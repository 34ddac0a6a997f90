/* The Newton solve's preconditioner spread over the ranks that share one
   network (its communicator has more than one): every rank holds the whole
   network and runs the same serial Newton iteration on it, and the
   preconditioner of the Hessian's convex part, which is most of a solve's
   cost, is one PETSc parallel preconditioner (by default block Jacobi over
   the ranks with a CHOLMOD factor of each rank's block; any -pc_type) of a
   MATMPIAIJ copy of it. The free nodes are split
   by METIS on the graph of the network's segments and links, a function of
   the network and the rank count only; each rank assembles only its nodes'
   rows of the convex part into the serial matrix, whose other rows no one
   reads (FNDistributedPCAssembleRows(): from the elements that touch its
   nodes, in the serial order, so that the rows are the whole matrix's to
   the last bit), copies them into the distributed one, applies the parallel
   preconditioner to its share of the right-hand side, which every rank
   holds whole, and receives the whole result back (VecScatterCreateToAll),
   so every rank goes on with the same numbers. The exact Hessian, for
   Newton's CG, the line search and the stability check, is spread the same
   way (FNDistributedPCHessian()): each rank assembles its rows at every
   Newton iteration; Newton's CG and the line search see a serial operator
   that multiplies by the distributed matrix, the check's eigensolver works
   on the ranks' shares of it.
   With -pc_type bddc the preconditioner's matrix is instead a MATIS, the
   sum of each rank's own matrix of its own elements (those whose first free
   node is its own) over the nodes they touch: BDDC's Neumann problems are
   those subassembled matrices, and its coarse space is built on the
   interface between the ranks' elements with the free nodes' rigid-body
   modes as near-null space. */
#include "fibrilnet.h"
#include <metis.h>

struct _p_FNDistributedPC {
  MPI_Comm  comm;
  FNEnergy  energy;
  PetscInt  n_free;
  PetscInt *position;       /* per free node: its place in the distributed order */
  PetscInt *owned;          /* this rank's free nodes, ascending */
  PetscInt  n_owned, first; /* how many, and the distributed place of the first */
  PetscReal shift_min;      /* the copy is P + shift_min * mean diagonal * I */
  /* Per term the elements that touch the owned nodes. */
  PetscInt        *touching[FN_MAX_TERMS], n_touching[FN_MAX_TERMS];
  Mat              serial;       /* the serial matrix the layout below was made for */
  PetscObjectState serial_state; /* and its nonzero state then */
  PetscInt        *column;       /* per value of the owned serial rows: its distributed column */
  PetscInt        *slot;         /* and its place in P's arrays (Slots()), NULL until P's first copy */
  Mat              P;            /* MATMPIAIJ, or MATIS with BDDC */
  /* The exact Hessian's owned rows over the ranks (H), laid out for the
     serial matrix H_serial's nonzero state H_state (H_column as column
     above), and the serial operator of its products. */
  Mat              H, H_serial, product;
  PetscObjectState H_state;
  PetscInt        *H_column, *H_slot;
  /* BDDC's subassembly (subassembled): the positions the caller assembles
     the convex part at, which the ranks' own elements are assembled at too;
     per term the elements this rank owns; the free nodes they touch with the
     owned ones (ascending), their unknowns as an IS; the owned elements'
     convex part in the serial pattern and its local rows and columns. */
  PetscBool        subassembled;
  const PetscReal *positions;
  PetscInt        *element[FN_MAX_TERMS], n_element[FN_MAX_TERMS];
  PetscInt        *local, n_local;
  IS               local_dofs;
  Mat              owned_values, local_matrix;
  PC               inner;
  Vec              b, x, x_all;
  VecScatter       to_all;
};

static PetscLogEvent event_rows = -1, event_copy;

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

/* A distributed matrix laid out for the serial one's pattern (the owned
   rows' columns in the distributed order, *column, preallocated exactly),
   in blocks of 3 (a node's unknowns), as the serial matrix has them: GAMG
   aggregates nodes, not single unknowns, and takes the three translations
   as its near-null space. */
static PetscErrorCode Layout(FNDistributedPC d, Mat S, PetscInt **column, PetscInt **slot, Mat *M)
{
  const PetscInt *ia, *ja;
  PetscInt        n, *d_nnz, *o_nnz, values = 0, N = 3 * d->n_free;
  PetscBool       done;

  PetscFunctionBeginUser;
  PetscCall(MatGetRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCheck(done && n == N, PETSC_COMM_SELF, PETSC_ERR_PLIB, "The Hessian's rows are not readable");
  for (PetscInt l = 0; l < d->n_owned; l++) values += ia[3 * d->owned[l] + 3] - ia[3 * d->owned[l]];
  PetscCall(PetscFree(*column));
  PetscCall(PetscFree(*slot));
  PetscCall(PetscMalloc1(values, column));
  PetscCall(PetscCalloc2(3 * d->n_owned, &d_nnz, 3 * d->n_owned, &o_nnz));
  for (PetscInt l = 0, v = 0; l < d->n_owned; l++)
    for (PetscInt k = 0; k < 3; k++) {
      const PetscInt row = 3 * d->owned[l] + k;
      for (PetscInt e = ia[row]; e < ia[row + 1]; e++) {
        const PetscInt node = ja[e] / 3;
        (*column)[v++]      = 3 * d->position[node] + ja[e] % 3;
        if (Owns(d, node))
          d_nnz[3 * l + k]++;
        else
          o_nnz[3 * l + k]++;
      }
    }
  PetscCall(MatRestoreRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCall(MatDestroy(M));
  PetscCall(MatCreate(d->comm, M));
  PetscCall(MatSetSizes(*M, 3 * d->n_owned, 3 * d->n_owned, N, N));
  PetscCall(MatSetBlockSize(*M, 3));
  PetscCall(MatSetType(*M, MATMPIAIJ));
  PetscCall(MatMPIAIJSetPreallocation(*M, 0, d_nnz, 0, o_nnz));
  PetscCall(MatSetOption(*M, MAT_NO_OFF_PROC_ENTRIES, PETSC_TRUE));
  PetscCall(MatSetOption(*M, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(PetscFree2(d_nnz, o_nnz));
  PetscFunctionReturn(0);
}

/* Per term the elements that touch this rank's nodes, or with first_only
   those whose first free node is its own (each element on one rank);
   broken ones left out. */
static PetscErrorCode SelectElements(FNDistributedPC d, PetscBool first_only, PetscInt *element[], PetscInt n_element[])
{
  const FNEnergy e = d->energy;

  PetscFunctionBeginUser;
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm   term = e->term[t];
    const PetscInt npe  = term->npe;
    PetscCall(PetscFree(element[t]));
    PetscCall(PetscMalloc1(PetscMax(term->n_elements, 1), &element[t]));
    n_element[t] = 0;
    for (PetscInt el = 0; el < term->n_elements; el++) {
      PetscBool mine = PETSC_FALSE;
      if (FNTermElementBroken(term, el)) continue;
      for (PetscInt a = 0; a < npe; a++) {
        const PetscInt f = e->dof[term->element[el * npe + a]];
        if (f < 0) continue;
        mine = Owns(d, f);
        if (mine || first_only) break;
      }
      if (mine) element[t][n_element[t]++] = el;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNDistributedPCAssembleRows(FNDistributedPC d, const PetscReal *x, Mat S)
{
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(event_rows, 0, 0, 0, 0));
  PetscCall(SelectElements(d, PETSC_FALSE, d->touching, d->n_touching));
  PetscCall(FNEnergyHessianOfElements(d->energy, x, PETSC_TRUE, d->touching, d->n_touching, S));
  PetscCall(PetscLogEventEnd(event_rows, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode FNDistributedPCToShare(FNDistributedPC d, Vec serial, Vec share)
{
  const PetscScalar *in;
  PetscScalar       *out;

  PetscFunctionBeginUser;
  PetscCall(VecGetArrayRead(serial, &in));
  PetscCall(VecGetArrayWrite(share, &out));
  for (PetscInt l = 0; l < d->n_owned; l++)
    for (PetscInt k = 0; k < 3; k++) out[3 * l + k] = in[3 * d->owned[l] + k];
  PetscCall(VecRestoreArrayWrite(share, &out));
  PetscCall(VecRestoreArrayRead(serial, &in));
  PetscFunctionReturn(0);
}

PetscErrorCode FNDistributedPCFromAll(FNDistributedPC d, Vec share, Vec serial)
{
  const PetscScalar *all;
  PetscScalar       *out;

  PetscFunctionBeginUser;
  PetscCall(VecScatterBegin(d->to_all, share, d->x_all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(d->to_all, share, d->x_all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecGetArrayRead(d->x_all, &all));
  PetscCall(VecGetArrayWrite(serial, &out));
  for (PetscInt i = 0; i < d->n_free; i++)
    for (PetscInt k = 0; k < 3; k++) out[3 * i + k] = all[3 * d->position[i] + k];
  PetscCall(VecRestoreArrayWrite(serial, &out));
  PetscCall(VecRestoreArrayRead(d->x_all, &all));
  PetscFunctionReturn(0);
}

/* The copy's shift: -cholmod_shift_min times the mean diagonal of the
   whole matrix, its entries gathered from the ranks' rows of S and summed
   in the serial order, so that the shift is the same on every rank and
   the serial matrix's to the last bit. */
static PetscErrorCode Shift(FNDistributedPC d, Mat S, PetscReal *shift)
{
  Vec diagonal;

  PetscFunctionBeginUser;
  PetscCall(MatCreateVecs(S, &diagonal, NULL));
  PetscCall(MatGetDiagonal(S, diagonal));
  PetscCall(FNDistributedPCToShare(d, diagonal, d->x));
  PetscCall(FNDistributedPCFromAll(d, d->x, diagonal));
  PetscCall(VecSum(diagonal, shift));
  PetscCall(VecDestroy(&diagonal));
  *shift *= d->shift_min / PetscMax(3 * d->n_free, 1);
  PetscFunctionReturn(0);
}

/* Where each value of the owned serial rows lives in M, once M holds their
   pattern (after a first copy): an offset into its diagonal block's values
   (>= 0) or -1 - the offset into its off-diagonal block's. */
static PetscErrorCode Slots(FNDistributedPC d, Mat S, const PetscInt *column, Mat M, PetscInt **slot)
{
  const PetscInt *ia, *ja, *ia_d, *ja_d, *ia_o, *ja_o, *garray;
  PetscInt        n, n_d, n_o, n_garray, values = 0, first_column, last_column;
  PetscBool       done, done_d, done_o;
  Mat             Md, Mo;

  PetscFunctionBeginUser;
  PetscCall(MatGetRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCall(MatMPIAIJGetSeqAIJ(M, &Md, &Mo, &garray));
  PetscCall(MatGetSize(Mo, NULL, &n_garray));
  PetscCall(MatGetOwnershipRangeColumn(M, &first_column, &last_column));
  PetscCall(MatGetRowIJ(Md, 0, PETSC_FALSE, PETSC_FALSE, &n_d, &ia_d, &ja_d, &done_d));
  PetscCall(MatGetRowIJ(Mo, 0, PETSC_FALSE, PETSC_FALSE, &n_o, &ia_o, &ja_o, &done_o));
  PetscCheck(done && done_d && done_o, PETSC_COMM_SELF, PETSC_ERR_PLIB, "The Hessian's rows are not readable");
  for (PetscInt l = 0; l < d->n_owned; l++) values += ia[3 * d->owned[l] + 3] - ia[3 * d->owned[l]];
  PetscCall(PetscMalloc1(values, slot));
  /* Both blocks' rows are sorted by their local columns (the off-diagonal
     block's index garray, itself ascending). */
  for (PetscInt l = 0, v = 0; l < d->n_owned; l++)
    for (PetscInt k = 0; k < 3; k++) {
      const PetscInt row = 3 * d->owned[l] + k, r = 3 * l + k;
      for (PetscInt e = ia[row]; e < ia[row + 1]; e++, v++) {
        const PetscInt  c  = column[v];
        PetscInt        at = -1, local = -1;
        const PetscBool diag = (PetscBool)(c >= first_column && c < last_column);
        if (diag)
          PetscCall(PetscFindInt(c - first_column, ia_d[r + 1] - ia_d[r], ja_d + ia_d[r], &at));
        else {
          PetscCall(PetscFindInt(c, n_garray, garray, &local));
          if (local >= 0) PetscCall(PetscFindInt(local, ia_o[r + 1] - ia_o[r], ja_o + ia_o[r], &at));
        }
        PetscCheck(at >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Column %" PetscInt_FMT " missing from the distributed matrix's row", c);
        (*slot)[v] = diag ? ia_d[r] + at : -1 - (ia_o[r] + at);
      }
    }
  PetscCall(MatRestoreRowIJ(Mo, 0, PETSC_FALSE, PETSC_FALSE, &n_o, &ia_o, &ja_o, &done_o));
  PetscCall(MatRestoreRowIJ(Md, 0, PETSC_FALSE, PETSC_FALSE, &n_d, &ia_d, &ja_d, &done_d));
  PetscCall(MatRestoreRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscFunctionReturn(0);
}

/* The owned rows of S into M, laid out for S's pattern (column): the first
   time by MatSetValues(), which gives M that pattern, then straight into
   its arrays at the places Slots() found (a third of the Hessian's copy
   went to MatSetValues() row by row). */
static PetscErrorCode Copy(FNDistributedPC d, Mat S, const PetscInt *column, PetscInt **slot, Mat M)
{
  const PetscInt    *ia, *ja;
  const PetscScalar *a;
  PetscInt           n;
  PetscBool          done;

  PetscFunctionBeginUser;
  PetscCall(MatGetRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscCall(MatSeqAIJGetArrayRead(S, &a));
  if (!*slot) {
    for (PetscInt l = 0, v = 0; l < d->n_owned; l++)
      for (PetscInt k = 0; k < 3; k++) {
        const PetscInt row = 3 * d->owned[l] + k, global = 3 * (d->first + l) + k, length = ia[row + 1] - ia[row];
        PetscCall(MatSetValues(M, 1, &global, length, column + v, a + ia[row], INSERT_VALUES));
        v += length;
      }
    PetscCall(MatAssemblyBegin(M, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(M, MAT_FINAL_ASSEMBLY));
    PetscCall(Slots(d, S, column, M, slot));
  } else {
    Mat          Md, Mo;
    PetscScalar *a_d, *a_o;
    PetscCall(MatMPIAIJGetSeqAIJ(M, &Md, &Mo, NULL));
    PetscCall(MatSeqAIJGetArrayWrite(Md, &a_d));
    PetscCall(MatSeqAIJGetArrayWrite(Mo, &a_o));
    for (PetscInt l = 0, v = 0; l < d->n_owned; l++)
      for (PetscInt k = 0; k < 3; k++) {
        const PetscInt row = 3 * d->owned[l] + k;
        for (PetscInt e = ia[row]; e < ia[row + 1]; e++, v++) {
          const PetscInt at = (*slot)[v];
          if (at >= 0)
            a_d[at] = a[e];
          else
            a_o[-1 - at] = a[e];
        }
      }
    PetscCall(MatSeqAIJRestoreArrayWrite(Mo, &a_o));
    PetscCall(MatSeqAIJRestoreArrayWrite(Md, &a_d));
    /* No entries to move: marks the new values (a preconditioner of M is
       set up again). */
    PetscCall(MatAssemblyBegin(M, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(M, MAT_FINAL_ASSEMBLY));
  }
  PetscCall(MatSeqAIJRestoreArrayRead(S, &a));
  PetscCall(MatRestoreRowIJ(S, 0, PETSC_FALSE, PETSC_FALSE, &n, &ia, &ja, &done));
  PetscFunctionReturn(0);
}

/* The parallel preconditioner as the options choose it: unless -pc_type
   says otherwise, block Jacobi over the ranks with a CHOLMOD factor of each
   rank's block, the same numbers on every run with the same ranks, which
   MUMPS's parallel factor (dynamically scheduled) does not give. */
static PetscErrorCode CreateInner(FNDistributedPC d)
{
  PetscBool given;

  PetscFunctionBeginUser;
  PetscCall(PCDestroy(&d->inner));
  PetscCall(PCCreate(d->comm, &d->inner));
  PetscCall(PetscOptionsHasName(NULL, NULL, "-pc_type", &given));
  if (!given) {
    PetscCall(PCSetType(d->inner, PCBJACOBI));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-sub_pc_type", &given));
    if (!given) PetscCall(PetscOptionsSetValue(NULL, "-sub_pc_type", "cholesky"));
    PetscCall(PetscOptionsHasName(NULL, NULL, "-sub_pc_factor_mat_solver_type", &given));
    if (!given) PetscCall(PetscOptionsSetValue(NULL, "-sub_pc_factor_mat_solver_type", "cholmod"));
  }
  PetscCall(PCSetFromOptions(d->inner));
  PetscCall(PetscObjectTypeCompare((PetscObject)d->inner, PCBDDC, &d->subassembled));
  PetscFunctionReturn(0);
}

/* This rank's elements (those whose first free node it owns) and the free
   nodes they touch with its own; *changed when those nodes differ from the
   last set-up's. */
static PetscErrorCode OwnElements(FNDistributedPC d, PetscBool *changed)
{
  const FNEnergy e = d->energy;
  PetscBool     *touched;
  PetscInt       n = 0;

  PetscFunctionBeginUser;
  PetscCall(SelectElements(d, PETSC_TRUE, d->element, d->n_element));
  PetscCall(PetscCalloc1(d->n_free, &touched));
  for (PetscInt l = 0; l < d->n_owned; l++) touched[d->owned[l]] = PETSC_TRUE;
  for (PetscInt t = 0; t < e->n_terms; t++) {
    const FNTerm   term = e->term[t];
    const PetscInt npe  = term->npe;
    for (PetscInt k = 0; k < d->n_element[t]; k++)
      for (PetscInt a = 0; a < npe; a++) {
        const PetscInt f = e->dof[term->element[d->element[t][k] * npe + a]];
        if (f >= 0) touched[f] = PETSC_TRUE;
      }
  }
  for (PetscInt i = 0; i < d->n_free; i++) n += touched[i];
  *changed = (PetscBool)(n != d->n_local);
  for (PetscInt i = 0, l = 0; i < d->n_free && !*changed; i++)
    if (touched[i] && d->local[l++] != i) *changed = PETSC_TRUE;
  if (*changed) {
    PetscCall(PetscFree(d->local));
    PetscCall(PetscMalloc1(PetscMax(n, 1), &d->local));
    d->n_local = 0;
    for (PetscInt i = 0; i < d->n_free; i++)
      if (touched[i]) d->local[d->n_local++] = i;
  }
  PetscCall(PetscFree(touched));
  PetscFunctionReturn(0);
}

/* BDDC's matrix: a MATIS over the local nodes (laid out again, with a new
   BDDC, when they change), whose local matrix is this rank's elements'
   convex part, shifted as the copy is (MatShift() on a MATIS splits the
   shift over the ranks that share a node), with the free nodes' rigid-body
   modes as its near-null space. */
static PetscErrorCode Subassemble(FNDistributedPC d, Mat S, PetscBool pattern_changed, PetscReal shift)
{
  const PetscInt N             = 3 * d->n_free;
  PetscBool      local_changed = PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(OwnElements(d, &local_changed));
  /* Laid out again on every rank when it is on any: the layout is collective. */
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &local_changed, 1, MPIU_BOOL, MPI_LOR, d->comm));
  if (pattern_changed || !d->owned_values) {
    PetscCall(MatDestroy(&d->owned_values));
    PetscCall(MatDestroy(&d->local_matrix));
    PetscCall(MatDuplicate(S, MAT_DO_NOT_COPY_VALUES, &d->owned_values));
  }
  if (local_changed || !d->P) {
    ISLocalToGlobalMapping map;
    PetscInt              *dofs, *blocks;

    PetscCall(PetscMalloc2(3 * d->n_local, &dofs, d->n_local, &blocks));
    for (PetscInt l = 0; l < d->n_local; l++) {
      blocks[l] = d->position[d->local[l]];
      for (PetscInt k = 0; k < 3; k++) dofs[3 * l + k] = 3 * d->local[l] + k;
    }
    PetscCall(ISDestroy(&d->local_dofs));
    PetscCall(ISCreateGeneral(PETSC_COMM_SELF, 3 * d->n_local, dofs, PETSC_COPY_VALUES, &d->local_dofs));
    PetscCall(ISSetBlockSize(d->local_dofs, 3));
    PetscCall(ISLocalToGlobalMappingCreate(d->comm, 3, d->n_local, blocks, PETSC_COPY_VALUES, &map));
    PetscCall(PetscFree2(dofs, blocks));
    PetscCall(MatDestroy(&d->P));
    PetscCall(MatDestroy(&d->local_matrix));
    PetscCall(MatCreateIS(d->comm, 3, 3 * d->n_owned, 3 * d->n_owned, N, N, map, map, &d->P));
    PetscCall(ISLocalToGlobalMappingDestroy(&map));
    PetscCall(CreateInner(d));
    PetscCall(PCSetOperators(d->inner, d->P, d->P));
  }
  PetscCall(FNEnergyHessianOfElements(d->energy, d->positions, PETSC_TRUE, d->element, d->n_element, d->owned_values));
  PetscCall(MatCreateSubMatrix(d->owned_values, d->local_dofs, d->local_dofs, d->local_matrix ? MAT_REUSE_MATRIX : MAT_INITIAL_MATRIX, &d->local_matrix));
  PetscCall(MatISSetLocalMat(d->P, d->local_matrix));
  PetscCall(MatAssemblyBegin(d->P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(d->P, MAT_FINAL_ASSEMBLY));
  PetscCall(MatShift(d->P, shift));
  PetscCall(MatSetOption(d->P, MAT_SPD, PETSC_TRUE));
  {
    MatNullSpace modes;
    Vec          coordinates;
    PetscScalar *free_x, *c;

    PetscCall(MatCreateVecs(d->P, &coordinates, NULL));
    PetscCall(VecSetBlockSize(coordinates, 3));
    PetscCall(PetscMalloc1(N, &free_x));
    FNEnergyGatherFree(d->energy, d->positions, free_x);
    PetscCall(VecGetArrayWrite(coordinates, &c));
    for (PetscInt l = 0; l < d->n_owned; l++)
      for (PetscInt k = 0; k < 3; k++) c[3 * l + k] = free_x[3 * d->owned[l] + k];
    PetscCall(VecRestoreArrayWrite(coordinates, &c));
    PetscCall(PetscFree(free_x));
    PetscCall(MatNullSpaceCreateRigidBody(coordinates, &modes));
    PetscCall(MatSetNearNullSpace(d->P, modes));
    PetscCall(MatNullSpaceDestroy(&modes));
    PetscCall(VecDestroy(&coordinates));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode SetUp(PC pc)
{
  FNDistributedPC  d;
  Mat              S;
  PetscObjectState state;
  PetscBool        pattern_changed;
  PetscReal        shift = 0;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &d));
  PetscCall(PCGetOperators(pc, NULL, &S));
  PetscCall(PetscLogEventBegin(event_copy, 0, 0, 0, 0));
  PetscCall(MatGetNonzeroState(S, &state));
  pattern_changed = (PetscBool)(S != d->serial || state != d->serial_state);
  PetscCall(Shift(d, S, &shift));
  if (d->subassembled)
    PetscCall(Subassemble(d, S, pattern_changed, shift));
  else {
    if (pattern_changed || !d->P) {
      PetscCall(Layout(d, S, &d->column, &d->slot, &d->P));
      PetscCall(MatSetOption(d->P, MAT_SPD, PETSC_TRUE)); /* P + a positive shift: definite */
      PetscCall(PCSetOperators(d->inner, d->P, d->P));
    }
    PetscCall(Copy(d, S, d->column, &d->slot, d->P));
    PetscCall(MatShift(d->P, shift));
  }
  PetscCall(PetscLogEventEnd(event_copy, 0, 0, 0, 0));
  /* What the layouts above were made for. */
  d->serial       = S;
  d->serial_state = state;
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
  FNDistributedPC d;

  PetscFunctionBeginUser;
  PetscCall(PCShellGetContext(pc, &d));
  PetscCall(FNDistributedPCToShare(d, b, d->b));
  PetscCall(PCApply(d->inner, d->b, d->x));
  PetscCall(FNDistributedPCFromAll(d, d->x, x));
  PetscFunctionReturn(0);
}

/* The serial operator of the exact Hessian over the ranks: its products,
   diagonal, norm and shift are the distributed matrix's. */
static PetscErrorCode HessianMult(Mat A, Vec v, Vec y)
{
  FNDistributedPC d;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &d));
  PetscCall(FNDistributedPCToShare(d, v, d->b));
  PetscCall(MatMult(d->H, d->b, d->x));
  PetscCall(FNDistributedPCFromAll(d, d->x, y));
  PetscFunctionReturn(0);
}

static PetscErrorCode HessianDiagonal(Mat A, Vec y)
{
  FNDistributedPC d;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &d));
  PetscCall(MatGetDiagonal(d->H, d->x));
  PetscCall(FNDistributedPCFromAll(d, d->x, y));
  PetscFunctionReturn(0);
}

static PetscErrorCode HessianNorm(Mat A, NormType type, PetscReal *norm)
{
  FNDistributedPC d;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &d));
  PetscCall(MatNorm(d->H, type, norm));
  PetscFunctionReturn(0);
}

static PetscErrorCode HessianShift(Mat A, PetscScalar a)
{
  FNDistributedPC d;

  PetscFunctionBeginUser;
  PetscCall(MatShellGetContext(A, &d));
  PetscCall(MatShift(d->H, a));
  PetscFunctionReturn(0);
}

PetscErrorCode FNDistributedPCHessian(FNDistributedPC d, const PetscReal *x, Mat *H)
{
  const FNEnergy   e = d->energy;
  const PetscInt   N = 3 * d->n_free;
  PetscInt         n_values;
  PetscObjectState state;

  PetscFunctionBeginUser;
  PetscCall(FNEnergyHessianPattern(e, x, &n_values)); /* the elements at x, and their pattern */
  PetscCall(PetscLogEventBegin(event_rows, 0, 0, 0, 0));
  PetscCall(SelectElements(d, PETSC_FALSE, d->touching, d->n_touching));
  PetscCall(FNEnergyHessianOfElements(e, x, PETSC_FALSE, d->touching, d->n_touching, e->H));
  PetscCall(PetscLogEventEnd(event_rows, 0, 0, 0, 0));
  PetscCall(PetscLogEventBegin(event_copy, 0, 0, 0, 0));
  PetscCall(MatGetNonzeroState(e->H, &state));
  if (!d->H || e->H != d->H_serial || state != d->H_state) {
    PetscCall(Layout(d, e->H, &d->H_column, &d->H_slot, &d->H));
    PetscCall(MatSetOption(d->H, MAT_SYMMETRIC, PETSC_TRUE));
    d->H_serial = e->H;
    d->H_state  = state;
  }
  PetscCall(Copy(d, e->H, d->H_column, &d->H_slot, d->H));
  PetscCall(PetscLogEventEnd(event_copy, 0, 0, 0, 0));
  if (!d->product) {
    PetscCall(MatCreateShell(PETSC_COMM_SELF, N, N, N, N, d, &d->product));
    /* The shift goes to the distributed matrix, not into PETSc's bookkeeping. */
    PetscCall(MatShellSetManageScalingShifts(d->product));
    PetscCall(MatShellSetOperation(d->product, MATOP_MULT, (void (*)(void))HessianMult));
    PetscCall(MatShellSetOperation(d->product, MATOP_GET_DIAGONAL, (void (*)(void))HessianDiagonal));
    PetscCall(MatShellSetOperation(d->product, MATOP_SHIFT, (void (*)(void))HessianShift));
    PetscCall(MatShellSetOperation(d->product, MATOP_NORM, (void (*)(void))HessianNorm));
  }
  *H = d->product;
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
  PetscCall(PetscFree(d->slot));
  PetscCall(MatDestroy(&d->H));
  PetscCall(MatDestroy(&d->product));
  PetscCall(PetscFree(d->H_column));
  PetscCall(PetscFree(d->H_slot));
  for (PetscInt t = 0; t < FN_MAX_TERMS; t++) {
    PetscCall(PetscFree(d->element[t]));
    PetscCall(PetscFree(d->touching[t]));
  }
  PetscCall(PetscFree(d->local));
  PetscCall(ISDestroy(&d->local_dofs));
  PetscCall(MatDestroy(&d->owned_values));
  PetscCall(MatDestroy(&d->local_matrix));
  PetscCall(PetscFree(d));
  PetscFunctionReturn(0);
}

PetscErrorCode FNDistributedPCCreate(FNEnergy energy, const PetscReal *x, MPI_Comm comm, PC pc, FNDistributedPC *dist)
{
  FNDistributedPC d;

  PetscFunctionBeginUser;
  if (event_rows < 0) {
    PetscClassId id;
    PetscCall(PetscClassIdRegister("fibrilnet distributed", &id));
    PetscCall(PetscLogEventRegister("FNDistRows", id, &event_rows));
    PetscCall(PetscLogEventRegister("FNDistCopy", id, &event_copy));
  }
  PetscCall(PetscNew(&d));
  d->comm      = comm;
  d->energy    = energy;
  d->positions = x;
  d->n_free    = energy->n_free;
  d->shift_min = 1e-4;
  PetscCall(PetscOptionsGetReal(NULL, NULL, "-cholmod_shift_min", &d->shift_min, NULL));
  PetscCall(Partition(d));
  /* The parallel preconditioner's right-hand side and result, in the
     distributed order, and the result gathered whole on every rank. */
  PetscCall(VecCreate(comm, &d->x));
  PetscCall(VecSetSizes(d->x, 3 * d->n_owned, 3 * d->n_free));
  PetscCall(VecSetBlockSize(d->x, 3));
  PetscCall(VecSetType(d->x, VECMPI));
  PetscCall(VecDuplicate(d->x, &d->b));
  PetscCall(VecScatterCreateToAll(d->x, &d->to_all, &d->x_all));
  PetscCall(CreateInner(d));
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

PetscErrorCode FNDistributedPCGetHessian(FNDistributedPC dist, Mat *H)
{
  PetscFunctionBeginUser;
  PetscCheck(dist->H, PETSC_COMM_SELF, PETSC_ERR_ORDER, "The Hessian over the ranks has not been assembled yet");
  *H = dist->H;
  PetscFunctionReturn(0);
}
