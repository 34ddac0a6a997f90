#include "fibrilnet.h"

PetscErrorCode FNNetworkCreate(FNNetwork *net)
{
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscNew(net));
  (*net)->comm = PETSC_COMM_SELF;
  ierr         = FNMaterialFromOptions(&(*net)->material);
  if (ierr) PetscCall(PetscFree(*net));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkAllocateNodes(FNNetwork net, PetscInt n_nodes)
{
  PetscFunctionBeginUser;
  net->n_nodes = n_nodes;
  PetscCall(PetscCalloc3(3 * n_nodes, &net->x, n_nodes, &net->fibril, n_nodes, &net->grip));
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkAllocateSegments(FNNetwork net, PetscInt n_segments)
{
  PetscFunctionBeginUser;
  net->n_segments = n_segments;
  PetscCall(PetscCalloc3(2 * n_segments, &net->segment, n_segments, &net->segment_rest, n_segments, &net->segment_broken));
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkAllocateLinks(FNNetwork net, PetscInt n_links)
{
  PetscFunctionBeginUser;
  net->n_links = n_links;
  PetscCall(PetscCalloc4(2 * n_links, &net->link_centre, 2 * FN_LINK_SPRINGS * n_links, &net->link_spring, FN_LINK_SPRINGS * n_links, &net->link_rest, n_links, &net->link_broken));
  PetscFunctionReturn(0);
}

/* Bending terms sit at nodes joined to exactly two segments of their fibril;
   the previous node is the one whose segment comes first in the list. */
PetscErrorCode FNNetworkFinalize(FNNetwork net)
{
  PetscInt *count, *neighbour;

  PetscFunctionBeginUser;
  PetscCall(PetscFree2(net->bend, net->bend_broken));
  PetscCall(PetscCalloc2(net->n_nodes, &count, 2 * net->n_nodes, &neighbour));
  for (PetscInt s = 0; s < net->n_segments; s++) {
    for (PetscInt side = 0; side < 2; side++) {
      const PetscInt node = net->segment[2 * s + side], other = net->segment[2 * s + 1 - side];
      if (count[node] < 2) neighbour[2 * node + count[node]] = other;
      count[node]++;
    }
  }
  net->n_bends = 0;
  for (PetscInt n = 0; n < net->n_nodes; n++)
    if (count[n] == 2) net->n_bends++;
  PetscCall(PetscCalloc2(3 * net->n_bends, &net->bend, net->n_bends, &net->bend_broken));
  for (PetscInt n = 0, b = 0; n < net->n_nodes; n++) {
    if (count[n] != 2) continue;
    net->bend[3 * b]     = neighbour[2 * n];
    net->bend[3 * b + 1] = n;
    net->bend[3 * b + 2] = neighbour[2 * n + 1];
    b++;
  }
  PetscCall(PetscFree2(count, neighbour));
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkDestroy(FNNetwork *net)
{
  PetscFunctionBeginUser;
  if (!*net) PetscFunctionReturn(0);
  PetscCall(PetscFree3((*net)->x, (*net)->fibril, (*net)->grip));
  PetscCall(PetscFree3((*net)->segment, (*net)->segment_rest, (*net)->segment_broken));
  PetscCall(PetscFree4((*net)->link_centre, (*net)->link_spring, (*net)->link_rest, (*net)->link_broken));
  PetscCall(PetscFree2((*net)->bend, (*net)->bend_broken));
  PetscCall(PetscFree(*net));
  PetscFunctionReturn(0);
}

PetscErrorCode FNSeparation(const PetscReal *x, PetscInt p, PetscInt q, PetscReal d[3], PetscReal *r)
{
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < 3; k++) d[k] = x[3 * q + k] - x[3 * p + k];
  *r = PetscSqrtReal(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  PetscCheck(*r > 0 && !PetscIsInfOrNanReal(*r), PETSC_COMM_SELF, PETSC_ERR_FP, "Nodes %" PetscInt_FMT " and %" PetscInt_FMT " are %g um apart: an element's nodes must be distinct finite points", p, q, (double)*r);
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkFingerprint(FNNetwork net, uint64_t *fingerprint)
{
  const PetscInt counts[5] = {net->n_nodes, net->n_fibrils, net->n_segments, net->n_links, net->n_bends};
  uint64_t       h         = FN_HASH_START;

  PetscFunctionBeginUser;
  h            = FNHashBytes(h, counts, sizeof(counts));
  h            = FNHashBytes(h, net->box, sizeof(net->box));
  h            = FNHashBytes(h, net->x, 3 * (size_t)net->n_nodes * sizeof(PetscReal));
  h            = FNHashBytes(h, net->fibril, (size_t)net->n_nodes * sizeof(PetscInt));
  h            = FNHashBytes(h, net->grip, (size_t)net->n_nodes * sizeof(PetscInt));
  h            = FNHashBytes(h, net->segment, 2 * (size_t)net->n_segments * sizeof(PetscInt));
  h            = FNHashBytes(h, net->segment_rest, (size_t)net->n_segments * sizeof(PetscReal));
  h            = FNHashBytes(h, net->link_spring, 2 * FN_LINK_SPRINGS * (size_t)net->n_links * sizeof(PetscInt));
  h            = FNHashBytes(h, net->link_rest, FN_LINK_SPRINGS * (size_t)net->n_links * sizeof(PetscReal));
  *fingerprint = h;
  PetscFunctionReturn(0);
}

void FNNetworkGripEdges(FNNetwork net, PetscReal *top_of_fixed, PetscReal *bottom_of_moving)
{
  *top_of_fixed     = PETSC_MIN_REAL;
  *bottom_of_moving = PETSC_MAX_REAL;
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    const PetscReal y = net->x[3 * n + 1];
    if (net->grip[n] == FN_GRIP_FIXED) *top_of_fixed = PetscMax(*top_of_fixed, y);
    if (net->grip[n] == FN_GRIP_MOVING) *bottom_of_moving = PetscMin(*bottom_of_moving, y);
  }
}

PetscErrorCode FNNetworkGaugeLength(FNNetwork net, PetscReal *L0)
{
  PetscReal top_of_fixed, bottom_of_moving;

  PetscFunctionBeginUser;
  FNNetworkGripEdges(net, &top_of_fixed, &bottom_of_moving);
  PetscCheck(top_of_fixed > PETSC_MIN_REAL && bottom_of_moving < PETSC_MAX_REAL, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE, "The network needs nodes in both grips (grip 1 and grip 2) to define a gauge length");
  PetscCheck(bottom_of_moving > top_of_fixed, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE, "The grips overlap: moving grip starts at y = %g, below the fixed grip's top y = %g", (double)bottom_of_moving, (double)top_of_fixed);
  *L0 = bottom_of_moving - top_of_fixed;
  PetscFunctionReturn(0);
}

static PetscInt Root(PetscInt *parent, PetscInt n)
{
  while (parent[n] != n) {
    parent[n] = parent[parent[n]];
    n         = parent[n];
  }
  return n;
}

static void Join(PetscInt *parent, PetscInt a, PetscInt b)
{
  a = Root(parent, a);
  b = Root(parent, b);
  if (a != b) parent[PetscMax(a, b)] = PetscMin(a, b);
}

/* The union-find forest of the intact network (segments and link springs),
   among the nodes marked in member[] (NULL: all); *parent is the caller's to
   free. */
static PetscErrorCode JoinIntact(FNNetwork net, const PetscBool member[], PetscInt **parent)
{
  PetscInt *p;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(net->n_nodes, 1), &p));
  for (PetscInt n = 0; n < net->n_nodes; n++) p[n] = n;
  for (PetscInt s = 0; s < net->n_segments; s++) {
    const PetscInt a = net->segment[2 * s], b = net->segment[2 * s + 1];
    if (!net->segment_broken[s] && (!member || (member[a] && member[b]))) Join(p, a, b);
  }
  for (PetscInt l = 0; l < FN_LINK_SPRINGS * net->n_links; l++) {
    const PetscInt a = net->link_spring[2 * l], b = net->link_spring[2 * l + 1];
    if (!net->link_broken[l / FN_LINK_SPRINGS] && (!member || (member[a] && member[b]))) Join(p, a, b);
  }
  *parent = p;
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkCountClusters(FNNetwork net, const PetscBool member[], PetscInt *clusters)
{
  PetscInt *parent;

  PetscFunctionBeginUser;
  PetscCall(JoinIntact(net, member, &parent));
  *clusters = 0;
  for (PetscInt n = 0; n < net->n_nodes; n++) *clusters += member[n] && Root(parent, n) == n;
  PetscCall(PetscFree(parent));
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkSpanningFraction(FNNetwork net, PetscReal *fraction)
{
  PetscInt *parent, first_grip[3] = {-1, -1, -1}, in_cluster = 0;

  PetscFunctionBeginUser;
  PetscCall(JoinIntact(net, NULL, &parent));
  /* Each grip moves as one rigid body, so its nodes belong together. */
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    const PetscInt g = net->grip[n];
    if (g == FN_GRIP_FREE) continue;
    if (first_grip[g] < 0)
      first_grip[g] = n;
    else
      Join(parent, first_grip[g], n);
  }
  *fraction = 0;
  if (first_grip[FN_GRIP_FIXED] >= 0 && first_grip[FN_GRIP_MOVING] >= 0) {
    const PetscInt root = Root(parent, first_grip[FN_GRIP_FIXED]);
    if (root == Root(parent, first_grip[FN_GRIP_MOVING])) {
      for (PetscInt n = 0; n < net->n_nodes; n++) in_cluster += Root(parent, n) == root;
      *fraction = (PetscReal)in_cluster / net->n_nodes;
    }
  }
  PetscCall(PetscFree(parent));
  PetscFunctionReturn(0);
}

/* Node density along each axis in 10 bins, relative to the box mean. */
static PetscErrorCode ReportDensityProfiles(FNNetwork net, PetscViewer viewer)
{
  const PetscInt bins         = 10;
  const char     axis_name[3] = {'x', 'y', 'z'};
  PetscInt       count[10];

  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "node density per tenth of the box, relative to the mean (1 = uniform):\n"));
  for (PetscInt k = 0; k < 3; k++) {
    PetscCall(PetscArrayzero(count, bins));
    for (PetscInt n = 0; n < net->n_nodes; n++) {
      /* Clamped before the conversion: a node far outside the box (a network
         file may hold one) would overflow the integer. */
      const PetscReal t = PetscFloorReal(net->x[3 * n + k] / net->box[k] * bins);
      count[t < 0 ? 0 : t >= bins ? bins - 1 : (PetscInt)t]++;
    }
    PetscCall(PetscViewerASCIIPrintf(viewer, "  %c:", axis_name[k]));
    for (PetscInt b = 0; b < bins; b++) PetscCall(PetscViewerASCIIPrintf(viewer, " %.2f", (double)(count[b] * bins) / (double)PetscMax(net->n_nodes, 1)));
    PetscCall(PetscViewerASCIIPrintf(viewer, "\n"));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkReport(FNNetwork net, PetscViewer viewer)
{
  const FNFibrilMaterial *material = &net->material.fibril;
  PetscReal               fraction, volume_fraction, L0 = 0;
  PetscInt                grip_count[3] = {0, 0, 0};

  PetscFunctionBeginUser;
  for (PetscInt n = 0; n < net->n_nodes; n++) grip_count[net->grip[n]]++;
  volume_fraction = 0;
  for (PetscInt s = 0; s < net->n_segments; s++) volume_fraction += net->segment_rest[s];
  volume_fraction *= PETSC_PI * material->fibril_diameter * material->fibril_diameter / 4 / (net->box[0] * net->box[1] * net->box[2]);
  PetscCall(FNNetworkSpanningFraction(net, &fraction));
  PetscCall(PetscViewerASCIIPrintf(viewer, "box %g x %g x %g um, fibrils %" PetscInt_FMT ", nodes %" PetscInt_FMT ", segments %" PetscInt_FMT ", bends %" PetscInt_FMT ", links %" PetscInt_FMT " (%" PetscInt_FMT " springs)\n", (double)net->box[0],
                                   (double)net->box[1], (double)net->box[2], net->n_fibrils, net->n_nodes, net->n_segments, net->n_bends, net->n_links, FN_LINK_SPRINGS * net->n_links));
  PetscCall(PetscViewerASCIIPrintf(viewer, "volume fraction %.4f (fibril diameter %g um)\n", (double)volume_fraction, (double)material->fibril_diameter));
  /* Grips that overlap are reported, not an error: only a ramp needs L0 (and refuses them). */
  if (grip_count[FN_GRIP_FIXED] && grip_count[FN_GRIP_MOVING]) {
    PetscReal top_of_fixed, bottom_of_moving;
    FNNetworkGripEdges(net, &top_of_fixed, &bottom_of_moving);
    if (bottom_of_moving > top_of_fixed) L0 = bottom_of_moving - top_of_fixed;
  }
  PetscCall(PetscViewerASCIIPrintf(viewer, "grips: %" PetscInt_FMT " fixed nodes, %" PetscInt_FMT " moving nodes, gauge length L0 %g um%s\n", grip_count[FN_GRIP_FIXED], grip_count[FN_GRIP_MOVING], (double)L0,
                                   grip_count[FN_GRIP_FIXED] && grip_count[FN_GRIP_MOVING] && L0 == 0 ? " (the grips overlap: a ramp would refuse this network)" : ""));
  PetscCall(PetscViewerASCIIPrintf(viewer, "nodes in the cluster joining the grips: %.4f\n", (double)fraction));
  PetscCall(ReportDensityProfiles(net, viewer));
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkFromOptions(MPI_Comm comm, FNNetwork *net)
{
  char      path[PETSC_MAX_PATH_LEN] = "";
  PetscBool given;

  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Network source", NULL);
  PetscCall(PetscOptionsString("-net", "Network file to read (otherwise a network is generated)", NULL, path, path, sizeof(path), &given));
  PetscOptionsEnd();
  if (given)
    PetscCall(FNNetworkRead(comm, path, net));
  else
    PetscCall(FNNetworkGenerate(comm, net));
  (*net)->comm = comm;
  PetscFunctionReturn(0);
}
