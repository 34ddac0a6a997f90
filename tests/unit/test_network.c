/* Generation and the network file: counts, determinism, containment, no
   initial overlaps, the links against a brute-force count of candidate pairs
   and against the uniform-density expectation, a bit-exact file round trip. */
#include "fibrilnet.h"
#include "check.h"
#include <unistd.h>

static PetscErrorCode Generate(const char *fibrils, const char *box, const char *seed, const char *link_prob, FNNetwork *net)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-fibrils", fibrils));
  PetscCall(PetscOptionsSetValue(NULL, "-box", box));
  PetscCall(PetscOptionsSetValue(NULL, "-seed", seed));
  if (link_prob) PetscCall(PetscOptionsSetValue(NULL, "-link_prob", link_prob));
  PetscCall(FNNetworkGenerate(PETSC_COMM_WORLD, net));
  PetscFunctionReturn(0);
}

static PetscBool SameNetwork(FNNetwork a, FNNetwork b)
{
  if (a->n_nodes != b->n_nodes || a->n_segments != b->n_segments || a->n_links != b->n_links || a->n_fibrils != b->n_fibrils || a->n_bends != b->n_bends) return PETSC_FALSE;
  if (memcmp(a->box, b->box, sizeof(a->box))) return PETSC_FALSE;
  if (memcmp(a->x, b->x, 3 * sizeof(PetscReal) * a->n_nodes) || memcmp(a->fibril, b->fibril, sizeof(PetscInt) * a->n_nodes) || memcmp(a->grip, b->grip, sizeof(PetscInt) * a->n_nodes)) return PETSC_FALSE;
  if (memcmp(a->segment, b->segment, 2 * sizeof(PetscInt) * a->n_segments) || memcmp(a->segment_rest, b->segment_rest, sizeof(PetscReal) * a->n_segments)) return PETSC_FALSE;
  if (memcmp(a->link_centre, b->link_centre, 2 * sizeof(PetscInt) * a->n_links) || memcmp(a->link_spring, b->link_spring, 2 * FN_LINK_SPRINGS * sizeof(PetscInt) * a->n_links) ||
      memcmp(a->link_rest, b->link_rest, FN_LINK_SPRINGS * sizeof(PetscReal) * a->n_links))
    return PETSC_FALSE;
  return (PetscBool)!memcmp(a->bend, b->bend, 3 * sizeof(PetscInt) * a->n_bends);
}

static PetscReal Distance2(const PetscReal *x, PetscInt p, PetscInt q)
{
  return PetscSqr(x[3 * p] - x[3 * q]) + PetscSqr(x[3 * p + 1] - x[3 * q + 1]) + PetscSqr(x[3 * p + 2] - x[3 * q + 2]);
}

/* ∫ over |d| < b of Π_k (L_k − |d_k|): the number of ordered point pairs
   closer than b per unit density squared, for a uniform density in the box. */
static PetscReal PairVolume(const PetscReal L[3], PetscReal b)
{
  const PetscReal V = L[0] * L[1] * L[2], faces = L[0] * L[1] + L[1] * L[2] + L[0] * L[2], edges = L[0] + L[1] + L[2];
  return V * 4 * PETSC_PI / 3 * PetscPowReal(b, 3) - PETSC_PI / 2 * PetscPowReal(b, 4) * faces + 8.0 / 15 * PetscPowReal(b, 5) * edges - PetscPowReal(b, 6) / 6;
}

static PetscErrorCode CheckGeneration(void)
{
  const PetscInt  L = 51, N = 200;
  const PetscReal b = 0.3, min_distance = PetscPowReal(2.0, 1.0 / 6.0) * 0.075, grip = 0.75;
  FNNetwork       net, again, other;
  PetscReal       closest2 = PETSC_MAX_REAL, fraction;
  PetscInt        outside = 0, candidates = 0, wrong_grip = 0;

  PetscFunctionBeginUser;
  /* 200 fibrils in the paper's box, few enough for pairs to be counted by brute force. */
  PetscCall(Generate("200", "7.5,30,3.75", "11", "1", &net));
  CheckReport((PetscBool)(net->n_nodes == N * L && net->n_segments == N * (L - 1) && net->n_bends == N * (L - 2) && net->n_fibrils == N), "generate_counts", "%" PetscInt_FMT " nodes, %" PetscInt_FMT " segments, %" PetscInt_FMT " bends", net->n_nodes,
              net->n_segments, net->n_bends);
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    const PetscReal y = net->x[3 * n + 1];
    for (PetscInt k = 0; k < 3; k++) outside += net->x[3 * n + k] < 0 || net->x[3 * n + k] > net->box[k];
    wrong_grip += net->grip[n] != (y < grip ? FN_GRIP_FIXED : y > net->box[1] - grip ? FN_GRIP_MOVING : FN_GRIP_FREE);
  }
  CheckReport((PetscBool)(outside == 0), "generate_inside_box", "%" PetscInt_FMT " coordinates outside the box", outside);
  CheckReport((PetscBool)(wrong_grip == 0), "generate_grips_by_grip_width", "%" PetscInt_FMT " nodes with the wrong grip", wrong_grip);
  for (PetscInt p = 0; p < net->n_nodes; p++)
    for (PetscInt q = p + 1; q < net->n_nodes; q++) {
      PetscReal d2;
      if (net->fibril[p] == net->fibril[q]) continue;
      d2       = Distance2(net->x, p, q);
      closest2 = PetscMin(closest2, d2);
      /* Candidates: interior nodes (not the chain ends) closer than b. */
      if (p % L && p % L != L - 1 && q % L && q % L != L - 1 && d2 < b * b) candidates++;
    }
  CheckReport((PetscBool)(closest2 >= min_distance * min_distance), "generate_no_initial_overlap", "closest nodes of different fibrils %g um apart, minimum %g", (double)PetscSqrtReal(closest2), (double)min_distance);
  CheckReport((PetscBool)(net->n_links == candidates), "generate_links_p1_equal_brute_force_candidates", "%" PetscInt_FMT " links with p = 1, %" PetscInt_FMT " candidate pairs by brute force", net->n_links, candidates);
  {
    /* Interior-node density squared times the pair volume, halved for unordered pairs. */
    const PetscReal density  = (PetscReal)(N * (L - 2)) / (net->box[0] * net->box[1] * net->box[2]);
    const PetscReal expected = 0.5 * density * density * PairVolume(net->box, b);
    CheckReport((PetscBool)(PetscAbsReal(candidates / expected - 1) < 0.15), "generate_candidates_near_uniform_density_expectation", "%" PetscInt_FMT " candidate pairs, %g expected for a uniform density", candidates, (double)expected);
  }
  PetscCall(FNNetworkSpanningFraction(net, &fraction));
  CheckReport((PetscBool)(fraction > 0.5 && fraction <= 1), "generate_spanning_cluster", "fraction %g", (double)fraction);

  PetscCall(Generate("200", "7.5,30,3.75", "11", "1", &again));
  CheckReport(SameNetwork(net, again), "generate_same_seed_same_network", "two generations with seed 11 differ");
  PetscCall(FNNetworkDestroy(&again));
  PetscCall(Generate("200", "7.5,30,3.75", "12", "1", &other));
  CheckReport((PetscBool)!SameNetwork(net, other), "generate_other_seed_other_network", "seeds 11 and 12 gave the same network");
  PetscCall(FNNetworkDestroy(&other));

  /* With p = 0.5 the links are a binomial draw from the same candidates. */
  PetscCall(Generate("200", "7.5,30,3.75", "11", "0.5", &other));
  CheckReport((PetscBool)(PetscAbsReal(other->n_links - 0.5 * candidates) <= 4 * PetscSqrtReal(0.25 * candidates)), "generate_links_binomial_in_candidates", "%" PetscInt_FMT " links from %" PetscInt_FMT " candidates at p = 0.5", other->n_links,
              candidates);
  {
    PetscInt bad = 0;
    for (PetscInt l = 0; l < other->n_links; l++)
      for (PetscInt s = 0; s < FN_LINK_SPRINGS; s++) {
        const PetscInt k = FN_LINK_SPRINGS * l + s;
        bad += PetscSqrtReal(Distance2(other->x, other->link_spring[2 * k], other->link_spring[2 * k + 1])) != other->link_rest[k];
      }
    CheckReport((PetscBool)(bad == 0), "generate_link_rest_lengths_are_initial_lengths", "%" PetscInt_FMT " springs whose rest length is not their initial length", bad);
  }
  PetscCall(FNNetworkDestroy(&other));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckRoundTrip(void)
{
  FNNetwork net, back;
  char      path[] = "/tmp/fibrilnet-roundtrip-XXXXXX";
  int       fd;

  PetscFunctionBeginUser;
  fd = mkstemp(path);
  PetscCheck(fd >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "mkstemp failed");
  close(fd);
  PetscCall(Generate("30", "7.5,6,3.75", "5", NULL, &net));
  PetscCall(FNNetworkWrite(net, path));
  PetscCall(FNNetworkRead(PETSC_COMM_WORLD, path, &back));
  CheckReport(SameNetwork(net, back), "file_round_trip_bit_exact", "the network read back differs from the one written");
  CheckReport((PetscBool)(net->n_links > 0), "file_round_trip_has_links", "no links to round-trip");
  remove(path);
  PetscCall(FNNetworkDestroy(&back));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* A rejected file leaves nothing behind (found by make fuzz: the file stayed
   open and the network allocated, so a long ensemble of bad files ran out of
   file descriptors): 1500 rejections, more than the usual limit of 1024 open
   files, then a good file still reads. A count the file cannot hold is refused
   before anything is allocated for it; a NUL byte is named as such. */
static PetscErrorCode WriteText(const char path[], const char text[], size_t length)
{
  FILE *f;

  PetscFunctionBeginUser;
  f = fopen(path, "wb");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", path);
  PetscCheck(fwrite(text, 1, length, f) == length && !fclose(f), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "cannot write %s", path);
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadExpectingError(const char path[], const char expected[], PetscBool *ok)
{
  FNNetwork      net = (FNNetwork)(uintptr_t)1;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  check_message[0] = '\0';
  PetscCall(PetscPushErrorHandler(KeepMessage, NULL));
  ierr = FNNetworkRead(PETSC_COMM_SELF, path, &net);
  PetscCall(PetscPopErrorHandler());
  *ok = (PetscBool)(ierr && !net && strstr(check_message, expected));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckRejectedFiles(void)
{
  const char good[] = "# fibrilnet network 1\nbox 2 3 2\nfibrils 2\nnodes 4\n0.5 0.1 1 0 1\n0.5 2.9 1 0 2\n1.5 0.1 1e-400 1 1\n1.5 2.9 1 1 2\nsegments 2\n0 1 2.8\n2 3 2.8\nlinks 0\n";
  const char bad[]  = "# fibrilnet network 1\nbox 2 3 2\nfibrils 2\nnodes 4\n0.5 0.1 1 0 1\n0.5 2.9 1 0 2\n1.5 0.1 1 1 1\n1.5 2.9 1 1 2\nsegments 2\n0 1 2.8\n2 1 2.8\nlinks 0\n";
  const char huge[] = "# fibrilnet network 1\nbox 2 3 2\nfibrils 2\nnodes 100000000\n0.5 0.1 1 0 1\n";
  const char many[] = "# fibrilnet network 1\nbox 2 3 2\nfibrils 9\nnodes 1\n0.5 0.1 1 0 1\n";
  const char nul[]  = "# fibrilnet network 1\nbox 2 3\0 2\n";
  char       path[] = "/tmp/fibrilnet-rejected-XXXXXX";
  PetscBool  all_ok = PETSC_TRUE, ok;
  FNNetwork  net    = NULL;
  int        fd;

  PetscFunctionBeginUser;
  fd = mkstemp(path);
  PetscCheck(fd >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "mkstemp failed");
  close(fd);
  PetscCall(WriteText(path, bad, sizeof(bad) - 1));
  for (PetscInt i = 0; i < 1500 && all_ok; i++) PetscCall(ReadExpectingError(path, ":11: the segment joins nodes 2 and 1 of different fibrils", &all_ok));
  PetscCall(WriteText(path, good, sizeof(good) - 1));
  PetscCall(FNNetworkRead(PETSC_COMM_SELF, path, &net));
  CheckReport((PetscBool)(all_ok && net && net->n_nodes == 4 && net->x[8] == 0), "netfile_rejected_leaves_nothing", "after 1500 rejected reads: %s (a tiny coordinate reads as 0: %g)", all_ok ? "the good file was not read" : check_message,
              net ? (double)net->x[8] : -1.0);
  PetscCall(FNNetworkDestroy(&net));
  PetscCall(WriteText(path, huge, sizeof(huge) - 1));
  PetscCall(ReadExpectingError(path, ":4: nodes 100000000, but the 14 bytes left in the file hold at most 1 such lines", &ok));
  CheckReport(ok, "netfile_count_beyond_file", "got \"%s\"", check_message);
  PetscCall(WriteText(path, many, sizeof(many) - 1));
  PetscCall(ReadExpectingError(path, ":3: fibrils 9, more than the 1 nodes", &ok));
  CheckReport(ok, "netfile_more_fibrils_than_nodes", "got \"%s\"", check_message);
  PetscCall(WriteText(path, nul, sizeof(nul) - 1));
  PetscCall(ReadExpectingError(path, ":2: a NUL byte in the line", &ok));
  CheckReport(ok, "netfile_nul_byte", "got \"%s\"", check_message);
  remove(path);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(CheckGeneration());
  PetscCall(CheckRoundTrip());
  PetscCall(CheckRejectedFiles());
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscFinalize());
  return 0;
}
