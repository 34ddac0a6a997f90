/* Network generation (doc/model.md): straight fibrils of L nodes placed one after
   another at random; a placement is accepted when the fibril lies wholly in
   the box and none of its nodes comes closer than the minimum node distance
   (the repulsion's range) to a node of an earlier fibril, so the network
   starts stress-free. Each attempt draws the fibril's centre uniformly in the
   box and its direction uniformly on the sphere: that is the uniform
   distribution of rods conditioned on fitting, with no extra crowding toward
   the middle. Cross-link candidates are the pairs of interior nodes of
   different fibrils closer than b, found with a cell list. */
#include "fibrilnet.h"

typedef struct {
  PetscInt  n_fibrils, nodes_per_fibril;
  PetscReal box[3];
  PetscReal link_distance, link_probability;
  PetscReal grip_width;
  PetscReal min_node_distance;
  PetscInt  max_attempts;
  PetscInt  seed;
} GenerateOptions;

/* The generation options; the nodes' spacing default comes from the repulsion. */
static PetscErrorCode GenerateOptionsRead(MPI_Comm comm, const FNRepulsionParameters *repulsion, GenerateOptions *o)
{
  PetscInt  n_box = 3;
  PetscBool box_given;

  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Network generation (lengths in um)", NULL);
  o->n_fibrils = 1500;
  PetscCall(PetscOptionsInt("-fibrils", "Number of fibrils N", NULL, o->n_fibrils, &o->n_fibrils, NULL));
  o->nodes_per_fibril = 51;
  PetscCall(PetscOptionsInt("-nodes_per_fibril", "Nodes per fibril L (L - 1 segments)", NULL, o->nodes_per_fibril, &o->nodes_per_fibril, NULL));
  o->box[0] = 7.5;
  o->box[1] = 30;
  o->box[2] = 3.75;
  PetscCall(FNOptionsCheckListLength("-box", 3, "Lx,Ly,Lz"));
  PetscCall(FNOptionsCheckRealList("-box"));
  PetscCall(PetscOptionsRealArray("-box", "Box Lx,Ly,Lz; loading along y (um)", NULL, o->box, &n_box, &box_given));
  PetscCheck(!box_given || n_box == 3, comm, PETSC_ERR_ARG_WRONG, "-box takes three lengths Lx,Ly,Lz, got %" PetscInt_FMT, n_box);
  o->link_distance = 0.3;
  PetscCall(PetscOptionsReal("-link_dist", "Cross-link candidate distance b (um)", NULL, o->link_distance, &o->link_distance, NULL));
  o->link_probability = FN_DEFAULT_LINK_PROBABILITY;
  PetscCall(PetscOptionsReal("-link_prob", "Probability p that a candidate pair is linked", NULL, o->link_probability, &o->link_probability, NULL));
  o->grip_width = 0.75;
  PetscCall(PetscOptionsReal("-grip_width", "Nodes this close to the y = 0 face are the fixed grip, to the y = Ly face the moving grip (um)", NULL, o->grip_width, &o->grip_width, NULL));
  o->min_node_distance = FNRepulsionRange(repulsion);
  PetscCall(PetscOptionsReal("-min_node_dist", "Smallest distance between nodes of different fibrils at the start; default the repulsion's range (um)", NULL, o->min_node_distance, &o->min_node_distance, NULL));
  o->max_attempts = 100000000;
  PetscCall(PetscOptionsInt("-place_attempts", "Placement attempts per fibril before giving up", NULL, o->max_attempts, &o->max_attempts, NULL));
  o->seed = 1;
  PetscCall(PetscOptionsInt("-seed", "Seed of every random choice", NULL, o->seed, &o->seed, NULL));
  PetscOptionsEnd();
  PetscCheck(o->n_fibrils >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-fibrils %" PetscInt_FMT ": expected at least 1", o->n_fibrils);
  PetscCheck(o->nodes_per_fibril >= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "-nodes_per_fibril %" PetscInt_FMT ": expected at least 2", o->nodes_per_fibril);
  for (PetscInt k = 0; k < 3; k++) PetscCheck(o->box[k] > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-box side %" PetscInt_FMT " is %g: expected a positive length", k + 1, (double)o->box[k]);
  PetscCheck(o->link_distance > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-link_dist %g: expected a positive distance", (double)o->link_distance);
  PetscCheck(o->link_probability >= 0 && o->link_probability <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-link_prob %g: expected a probability in [0, 1]", (double)o->link_probability);
  PetscCheck(o->grip_width > 0 && 2 * o->grip_width < o->box[1], comm, PETSC_ERR_ARG_OUTOFRANGE, "-grip_width %g: expected a positive width below half of Ly = %g", (double)o->grip_width, (double)o->box[1]);
  PetscCheck(o->min_node_distance >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "-min_node_dist %g: expected a distance >= 0", (double)o->min_node_distance);
  PetscCheck(o->max_attempts >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-place_attempts %" PetscInt_FMT ": expected at least 1", o->max_attempts);
  PetscFunctionReturn(0);
}

/* Where new nodes may go. A voxel map of the box answers most queries with one
   lookup: a voxel is blocked when all of it lies within d of a placed node,
   free when all of it lies at least d from every placed node, and near
   otherwise; only near voxels need the exact search of the cell list (cells
   at least 2d wide). Both are exact: the map only skips searches whose answer
   is certain. */
enum { VOXEL_FREE = 0, VOXEL_NEAR = 1, VOXEL_BLOCKED = 2 };

typedef struct {
  PetscReal        d;     /* minimum node distance */
  PetscReal        voxel; /* voxel edge */
  PetscInt         n[3];  /* voxels per axis */
  unsigned char   *state; /* 2 bits per voxel */
  FNCells          cells;
  const PetscReal *x; /* placed node positions */
} Exclusion;

static PetscErrorCode ExclusionCreate(const PetscReal box[3], PetscReal d, PetscReal segment_length, PetscInt capacity, const PetscReal *x, Exclusion *ex)
{
  const PetscReal origin[] = {0, 0, 0};
  PetscReal       volume   = box[0] * box[1] * box[2];
  size_t          count;

  PetscFunctionBeginUser;
  ex->d = d;
  ex->x = x;
  /* A third of d, coarser if the map would exceed 2^31 voxels (512 MB). */
  ex->voxel = PetscMax(d / 3, PetscCbrtReal(volume / 2.0e9));
  ex->voxel = PetscMax(ex->voxel, 1e-3 * segment_length);
  for (PetscInt k = 0; k < 3; k++) ex->n[k] = (PetscInt)PetscCeilReal(box[k] / ex->voxel) + 1;
  count = ((size_t)ex->n[0] / 8 + 1) * ((size_t)ex->n[1] / 8 + 1) * ((size_t)ex->n[2] / 4 + 1) * 256;
  PetscCall(PetscCalloc1(count / 4 + 1, &ex->state));
  PetscCall(FNCellsCreate(origin, box, PetscMax(2 * d, 0.1 * segment_length), capacity, &ex->cells));
  PetscFunctionReturn(0);
}

static PetscErrorCode ExclusionDestroy(Exclusion *ex)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(ex->state));
  PetscCall(FNCellsDestroy(&ex->cells));
  PetscFunctionReturn(0);
}

/* Voxels are stored in bricks of 8 x 8 x 4, one cache line each, so the
   nodes of one fibril, 0.15 um apart, mostly look up nearby memory. */
static inline size_t VoxelIndex(const Exclusion *ex, const PetscInt v[3])
{
  const size_t bx = (size_t)ex->n[0] / 8 + 1, by = (size_t)ex->n[1] / 8 + 1;
  const size_t brick = ((size_t)(v[2] >> 2) * by + (size_t)(v[1] >> 3)) * bx + (size_t)(v[0] >> 3);
  return brick * 256 + (size_t)(((v[2] & 3) * 8 + (v[1] & 7)) * 8 + (v[0] & 7));
}

static inline int VoxelState(const Exclusion *ex, size_t i)
{
  return (ex->state[i >> 2] >> (2 * (i & 3))) & 3;
}

static inline void VoxelRaise(Exclusion *ex, size_t i, int state)
{
  if (VoxelState(ex, i) < state) ex->state[i >> 2] = (unsigned char)((ex->state[i >> 2] & ~(3 << (2 * (i & 3)))) | (state << (2 * (i & 3))));
}

static void ExclusionInsert(Exclusion *ex, PetscInt node)
{
  const PetscReal *q     = &ex->x[3 * node];
  const PetscReal  half  = 0.5 * PetscSqrtReal(3.0) * ex->voxel; /* voxel centre to corner */
  const PetscReal  outer = ex->d + half, inner = ex->d - half;
  PetscInt         lo[3], hi[3], v[3];

  FNCellsInsert(&ex->cells, node, q);
  for (PetscInt k = 0; k < 3; k++) {
    lo[k] = PetscMax((PetscInt)PetscFloorReal((q[k] - outer) / ex->voxel), 0);
    hi[k] = PetscMin((PetscInt)PetscFloorReal((q[k] + outer) / ex->voxel), ex->n[k] - 1);
  }
  for (v[2] = lo[2]; v[2] <= hi[2]; v[2]++)
    for (v[1] = lo[1]; v[1] <= hi[1]; v[1]++)
      for (v[0] = lo[0]; v[0] <= hi[0]; v[0]++) {
        PetscReal r2 = 0;
        for (PetscInt k = 0; k < 3; k++) r2 += PetscSqr((v[k] + 0.5) * ex->voxel - q[k]);
        if (inner > 0 && r2 < inner * inner)
          VoxelRaise(ex, VoxelIndex(ex, v), VOXEL_BLOCKED);
        else if (r2 < outer * outer)
          VoxelRaise(ex, VoxelIndex(ex, v), VOXEL_NEAR);
      }
}

/* True when no placed node is within d of p. */
static PetscBool ExclusionAllows(const Exclusion *ex, const PetscReal p[3])
{
  PetscInt v[3], lo[3], hi[3];
  int      state;

  for (PetscInt k = 0; k < 3; k++) v[k] = PetscMin(PetscMax((PetscInt)PetscFloorReal(p[k] / ex->voxel), 0), ex->n[k] - 1);
  state = VoxelState(ex, VoxelIndex(ex, v));
  if (state != VOXEL_NEAR) return (PetscBool)(state == VOXEL_FREE);
  FNCellsNearestBlock(&ex->cells, p, lo, hi);
  for (PetscInt cz = lo[2]; cz <= hi[2]; cz++)
    for (PetscInt cy = lo[1]; cy <= hi[1]; cy++)
      for (PetscInt cx = lo[0]; cx <= hi[0]; cx++)
        for (PetscInt q = ex->cells.head[(cz * ex->cells.n[1] + cy) * ex->cells.n[0] + cx]; q >= 0; q = ex->cells.next[q]) {
          const PetscReal dx = ex->x[3 * q] - p[0], dy = ex->x[3 * q + 1] - p[1], dz = ex->x[3 * q + 2] - p[2];
          if (dx * dx + dy * dy + dz * dz < ex->d * ex->d) return PETSC_FALSE;
        }
  return PETSC_TRUE;
}

/* Node i of a straight fibril of L nodes with the given centre and direction. */
static inline void FibrilNode(const PetscReal centre[3], const PetscReal dir[3], PetscReal spacing, PetscInt L, PetscInt i, PetscReal p[3])
{
  for (PetscInt k = 0; k < 3; k++) p[k] = centre[k] + (i - 0.5 * (L - 1)) * spacing * dir[k];
}

/* Nodes are visited with a stride, since a crossing fibril conflicts with a
   few consecutive nodes: a doomed attempt then fails after fewer checks. */
static PetscBool FibrilFits(const Exclusion *ex, const PetscReal centre[3], const PetscReal dir[3], PetscReal spacing, PetscInt L)
{
  const PetscInt stride = 4, per_pass = (L + stride - 1) / stride;

  for (PetscInt k = 0; k < stride * per_pass; k++) {
    const PetscInt i = (k % stride) * per_pass + k / stride;
    PetscReal      p[3];

    if (i >= L) continue;
    FibrilNode(centre, dir, spacing, L, i, p);
    if (!ExclusionAllows(ex, p)) return PETSC_FALSE;
  }
  return PETSC_TRUE;
}

/* An attempt: direction and centre from five uniform numbers w; true when the fibril lies in the box and fits among the placed nodes. */
static PetscBool TryPlacement(const GenerateOptions *o, const Exclusion *ex, PetscReal spacing, const PetscReal w[5], PetscReal centre[3], PetscReal dir[3])
{
  const PetscInt  L    = o->nodes_per_fibril;
  const PetscReal half = 0.5 * (L - 1) * spacing;
  const PetscReal z = 2 * w[3] - 1, phi = 2 * PETSC_PI * w[4], s = PetscSqrtReal(PetscMax(0, 1 - z * z));

  dir[0] = s * PetscCosReal(phi);
  dir[1] = s * PetscSinReal(phi);
  dir[2] = z;
  for (PetscInt k = 0; k < 3; k++) {
    centre[k] = w[k] * o->box[k];
    if (PetscAbsReal(dir[k]) * half > PetscMin(centre[k], o->box[k] - centre[k])) return PETSC_FALSE;
  }
  return FibrilFits(ex, centre, dir, spacing, L);
}

/* Random numbers are drawn in batches, five per attempt in stream order. */
static PetscErrorCode PlaceFibrils(const GenerateOptions *o, PetscReal segment_length, PetscRandom rng, FNNetwork net)
{
  const PetscInt L = o->nodes_per_fibril, batch = 64;
  PetscReal     *u;
  Exclusion      ex;
  PetscInt64     attempts_total = 0;

  PetscFunctionBeginUser;
  PetscCall(ExclusionCreate(o->box, o->min_node_distance, segment_length, net->n_nodes, net->x, &ex));
  PetscCall(PetscMalloc1(5 * batch, &u));
  for (PetscInt f = 0; f < o->n_fibrils; f++) {
    PetscInt  attempts;
    PetscBool placed = PETSC_FALSE;
    PetscReal centre[3], dir[3];

    for (attempts = 0; !placed && attempts < o->max_attempts; attempts++) {
      if (attempts % batch == 0) PetscCall(PetscRandomGetValuesReal(rng, 5 * batch, u));
      placed = TryPlacement(o, &ex, segment_length, &u[5 * (attempts % batch)], centre, dir);
    }
    attempts_total += attempts;
    if (!placed) {
      /* A crowded box is an expected failure (an ensemble records the sample
         and goes on): free the exclusion map before reporting it. */
      PetscCall(PetscFree(u));
      PetscCall(ExclusionDestroy(&ex));
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
              "Could not place fibril %" PetscInt_FMT " of %" PetscInt_FMT " in the box with no node closer than %g um to another fibril's after %" PetscInt_FMT
              " attempts: the box is too crowded; lower -fibrils or -min_node_dist, or raise -place_attempts",
              f + 1, o->n_fibrils, (double)o->min_node_distance, attempts);
    }
    for (PetscInt i = 0; i < L; i++) {
      const PetscInt node = f * L + i;
      FibrilNode(centre, dir, segment_length, L, i, &net->x[3 * node]);
      net->fibril[node] = f;
      ExclusionInsert(&ex, node);
    }
  }
  PetscCall(PetscInfo(NULL, "Placed %" PetscInt_FMT " fibrils in %" PetscInt64_FMT " attempts (voxel %g um)\n", o->n_fibrils, attempts_total, (double)ex.voxel));
  PetscCall(PetscFree(u));
  PetscCall(ExclusionDestroy(&ex));
  PetscFunctionReturn(0);
}

static int ComparePairs(const void *a, const void *b)
{
  const PetscInt *x = (const PetscInt *)a, *y = (const PetscInt *)b;
  if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
  return x[1] < y[1] ? -1 : x[1] > y[1];
}

/* Candidate pairs (i < j), sorted, so the random draws that pick links follow
   an order fixed by the geometry alone. */
static PetscErrorCode FindLinkCandidates(const GenerateOptions *o, FNNetwork net, PetscInt *n_candidates, PetscInt **candidates)
{
  const PetscInt  L        = o->nodes_per_fibril;
  const PetscReal origin[] = {0, 0, 0}, b2 = o->link_distance * o->link_distance;
  FNPairList      list = {0, 0, NULL};
  FNCells         cells;

  PetscFunctionBeginUser;
  PetscCall(FNCellsCreate(origin, o->box, o->link_distance, net->n_nodes, &cells));
  for (PetscInt node = net->n_nodes - 1; node >= 0; node--) {
    const PetscInt k = node % L;
    if (k > 0 && k < L - 1) FNCellsInsert(&cells, node, &net->x[3 * node]);
  }
  for (PetscInt i = 0; i < net->n_nodes; i++) {
    const PetscInt k = i % L;
    PetscInt       lo[3], hi[3];
    if (k == 0 || k == L - 1) continue;
    FNCellsNeighbourRange(&cells, &net->x[3 * i], lo, hi);
    for (PetscInt cz = lo[2]; cz <= hi[2]; cz++)
      for (PetscInt cy = lo[1]; cy <= hi[1]; cy++)
        for (PetscInt cx = lo[0]; cx <= hi[0]; cx++)
          for (PetscInt j = cells.head[(cz * cells.n[1] + cy) * cells.n[0] + cx]; j >= 0; j = cells.next[j]) {
            PetscReal r2 = 0;
            if (j <= i || net->fibril[j] == net->fibril[i]) continue;
            for (PetscInt c = 0; c < 3; c++) r2 += PetscSqr(net->x[3 * j + c] - net->x[3 * i + c]);
            if (r2 < b2) PetscCall(FNPairListAppend(&list, i, j));
          }
  }
  PetscCall(FNCellsDestroy(&cells));
  qsort(list.pair, (size_t)list.n, 2 * sizeof(PetscInt), ComparePairs);
  *n_candidates = list.n;
  *candidates   = list.pair;
  PetscFunctionReturn(0);
}

static PetscErrorCode AddLinks(const GenerateOptions *o, PetscRandom rng, FNNetwork net)
{
  PetscInt   n_candidates = 0, *candidates = NULL, n_links = 0;
  PetscBool *chosen;

  PetscFunctionBeginUser;
  PetscCall(FindLinkCandidates(o, net, &n_candidates, &candidates));
  PetscCall(PetscMalloc1(PetscMax(n_candidates, 1), &chosen));
  for (PetscInt c = 0; c < n_candidates; c++) {
    PetscReal u;
    PetscCall(PetscRandomGetValueReal(rng, &u));
    chosen[c] = (PetscBool)(u < o->link_probability);
    n_links += chosen[c];
  }
  PetscCall(FNNetworkAllocateLinks(net, n_links));
  for (PetscInt c = 0, l = 0; c < n_candidates; c++) {
    const PetscInt i = candidates[2 * c], j = candidates[2 * c + 1];
    if (!chosen[c]) continue;
    net->link_centre[2 * l]     = i;
    net->link_centre[2 * l + 1] = j;
    for (PetscInt s = 0; s < FN_LINK_SPRINGS; s++) {
      const PetscInt p = i + (s < 2 ? -1 : 1), q = j + (s % 2 ? 1 : -1), spring = FN_LINK_SPRINGS * l + s;
      PetscReal      d[3], r;
      net->link_spring[2 * spring]     = p;
      net->link_spring[2 * spring + 1] = q;
      PetscCall(FNSeparation(net->x, p, q, d, &r));
      net->link_rest[spring] = r;
    }
    l++;
  }
  PetscCall(PetscInfo(NULL, "%" PetscInt_FMT " link candidates, %" PetscInt_FMT " linked\n", n_candidates, n_links));
  PetscCall(PetscFree(chosen));
  PetscCall(PetscFree(candidates));
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkGenerate(MPI_Comm comm, FNNetwork *net_out)
{
  GenerateOptions         o;
  const FNFibrilMaterial *material;
  PetscRandom             rng;
  FNNetwork               net;
  PetscInt                L;
  PetscLogStage           stage;
  PetscErrorCode          ierr;

  PetscFunctionBeginUser;
  PetscCall(FNNetworkCreate(&net)); /* reads the material */
  material = &net->material.fibril;
  ierr     = GenerateOptionsRead(comm, &net->material.repulsion, &o);
  if (ierr) PetscCall(FNNetworkDestroy(&net));
  PetscCall(ierr);
  PetscCall(PetscLogStageGetId("Generate", &stage));
  if (stage < 0) PetscCall(PetscLogStageRegister("Generate", &stage));
  PetscCall(PetscLogStagePush(stage));
  L = o.nodes_per_fibril;
  /* rander48 draws drand48's sequence from a state of its own: every random
     stream of a run (here, the thresholds, the ensemble's variations, the
     bootstrap) is its user's alone, whatever else runs in the process. */
  PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
  PetscCall(PetscRandomSetType(rng, PETSCRANDER48));
  PetscCall(PetscRandomSetSeed(rng, (unsigned long)o.seed));
  PetscCall(PetscRandomSeed(rng));

  PetscCall(PetscArraycpy(net->box, o.box, 3));
  net->n_fibrils = o.n_fibrils;
  PetscCall(FNNetworkAllocateNodes(net, o.n_fibrils * L));
  ierr = PlaceFibrils(&o, material->segment_length, rng, net);
  if (ierr) {
    /* Freed for the same reason as in PlaceFibrils; the stage is popped so
       that the next sample's push does not nest inside it. */
    PetscCall(FNNetworkDestroy(&net));
    PetscCall(PetscRandomDestroy(&rng));
    PetscCall(PetscLogStagePop());
    PetscFunctionReturn(ierr);
  }
  PetscCall(FNNetworkAllocateSegments(net, o.n_fibrils * (L - 1)));
  for (PetscInt f = 0, s = 0; f < o.n_fibrils; f++)
    for (PetscInt i = 0; i + 1 < L; i++, s++) {
      net->segment[2 * s]     = f * L + i;
      net->segment[2 * s + 1] = f * L + i + 1;
      net->segment_rest[s]    = material->segment_length;
    }
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    const PetscReal y = net->x[3 * n + 1];
    net->grip[n]      = y < o.grip_width ? FN_GRIP_FIXED : (y > o.box[1] - o.grip_width ? FN_GRIP_MOVING : FN_GRIP_FREE);
  }
  PetscCall(AddLinks(&o, rng, net));
  PetscCall(FNNetworkFinalize(net));
  PetscCall(PetscRandomDestroy(&rng));
  PetscCall(PetscLogStagePop());
  *net_out = net;
  PetscFunctionReturn(0);
}
