/* Breaking of cross-links and fibril segments between converged solves.
   Each element has a strain threshold, uniform or drawn from a distribution;
   a link's strain is its most stretched spring's (or the mean of its four),
   a segment's is its own. A broken link goes as a whole; a broken segment
   takes the bending terms at its two end nodes with it. Only tension breaks. */
#include "fibrilnet.h"
#include "fibrilnet/fracture.h"

const char *const        FNBreakRules[]         = {"all", "weakest", "FNBreakRule", "FN_BREAK_", NULL};
const char *const        FNDisorders[]          = {"none", "weibull", "uniform", "FNDisorder", "FN_DISORDER_", NULL};
const char *const        FNLinkStrainMeasures[] = {"spring", "mean", "FNLinkStrainMeasure", "FN_LINK_STRAIN_", NULL};
static const char *const kind_name[]            = {"link", "segment"};

/* Breaks and avalanches go whole into checkpoints: no padding. */
FN_CHECKPOINT_STRUCTS_BEGIN
typedef struct {
  FNElementKind kind;
  PetscInt      element, avalanche;
  PetscInt      zero; /* keeps the struct free of padding */
  PetscReal     element_strain, threshold, strain, stress;
} Break;

typedef struct {
  PetscReal strain, stress_before, stress_after;
  PetscInt  n_broken;
  PetscInt  zero; /* keeps the struct free of padding */
} Avalanche;
FN_CHECKPOINT_STRUCTS_END

struct _p_FNFracture {
  FNNetwork           net;
  FNBreakRule         rule;
  FNLinkStrainMeasure link_measure;
  PetscReal           locate_rtol, failure_fraction;
  PetscReal          *link_threshold, *segment_threshold; /* NULL: that kind never breaks */
  PetscInt           *bend_at_node;                       /* bend whose middle is the node, or -1 */
  PetscInt           *broken_at_node;                     /* broken segments ending at the node */
  Break              *breaks;
  PetscInt            n_breaks, max_breaks;
  Avalanche          *avalanches;
  PetscInt            n_avalanches, max_avalanches;
  PetscInt            broken_links, broken_segments;
};

/* The midpoint of a link's centre nodes or of a segment's ends in the
   network as built (net->x; the ramp moves its own copy). */
static void ElementMidpoint(FNNetwork net, FNElementKind kind, PetscInt e, PetscReal mid[3])
{
  const PetscInt *ends = kind == FN_KIND_LINK ? &net->link_centre[2 * e] : &net->segment[2 * e];

  for (PetscInt k = 0; k < 3; k++) mid[k] = 0.5 * (net->x[3 * ends[0] + k] + net->x[3 * ends[1] + k]);
}

/* A gauge section: the elements within margin of either grip's inner edge
   (by their midpoints) cannot break, as a dog-bone specimen's wide ends
   keep a tensile test's failure away from its clamps. */
static void KeepNearGrips(FNNetwork net, FNElementKind kind, PetscReal margin, PetscInt n, PetscReal threshold[])
{
  PetscReal top_of_fixed, bottom_of_moving;

  FNNetworkGripEdges(net, &top_of_fixed, &bottom_of_moving);
  for (PetscInt e = 0; e < n; e++) {
    PetscReal mid[3];
    ElementMidpoint(net, kind, e, mid);
    if (mid[1] < top_of_fixed + margin || mid[1] > bottom_of_moving - margin) threshold[e] = PETSC_INFINITY;
  }
}

/* n thresholds around scale: all equal, Weibull (scale λ = scale, shape k)
   or uniform in scale (1 ± w). */
static PetscErrorCode DrawThresholds(PetscRandom rng, FNDisorder disorder, PetscReal scale, PetscReal shape, PetscReal width, PetscInt n, PetscReal **threshold)
{
  PetscFunctionBeginUser;
  PetscCall(PetscMalloc1(PetscMax(n, 1), threshold));
  for (PetscInt i = 0; i < n; i++) {
    PetscReal u = 0.5;
    if (disorder != FN_DISORDER_NONE) PetscCall(PetscRandomGetValueReal(rng, &u));
    switch (disorder) {
    case FN_DISORDER_NONE:
      (*threshold)[i] = scale;
      break;
    case FN_DISORDER_WEIBULL:
      (*threshold)[i] = scale * PetscPowReal(-PetscLogReal(1 - u), 1 / shape); /* u in [0, 1): 1 - u > 0 */
      break;
    case FN_DISORDER_UNIFORM:
      (*threshold)[i] = scale * (1 + width * (2 * u - 1));
      break;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureCreate(FNNetwork net, FNFracture *fracture_out)
{
  FNFracture  f;
  PetscReal   link_strain = -1, fibril_strain = -1, shape = 4, width = 0.5, grip_margin = 0;
  PetscBool   link_given, fibril_given, locate = PETSC_TRUE, on = PETSC_TRUE;
  FNDisorder  disorder = FN_DISORDER_NONE;
  PetscInt    seed     = 1;
  PetscRandom rng;

  PetscFunctionBeginUser;
  *fracture_out = NULL;
  PetscCall(PetscNew(&f));
  f->net          = net;
  f->rule         = FN_BREAK_ALL;
  f->link_measure = FN_LINK_STRAIN_SPRING;
  /* A located break lands above its threshold by up to the tolerance, which
     biases sigma_c up by about 0.4 % at 1e-2 (400 fibrils): a twenty-fourth
     of the standard deviation between samples (CV 9.8 %), for 18 % less
     time to the peak than 1e-3 (README, Fracture: what a run to failure
     costs). */
  f->locate_rtol      = 1e-2;
  f->failure_fraction = 0.1;
  PetscOptionsBegin(PETSC_COMM_WORLD, NULL, "Fracture (breaking is off unless a threshold is given)", NULL);
  PetscCall(PetscOptionsBool("-fracture", "Break elements over their thresholds (false: ignore the -break_* thresholds, e.g. those of an options file)", NULL, on, &on, NULL));
  PetscCall(PetscOptionsReal("-break_link_strain", "Strain at which a cross-link breaks (the scale of the distribution with disorder)", NULL, link_strain, &link_strain, &link_given));
  PetscCall(PetscOptionsReal("-break_fibril_strain", "Strain at which a fibril segment breaks (the scale of the distribution with disorder)", NULL, fibril_strain, &fibril_strain, &fibril_given));
  PetscCall(PetscOptionsEnum("-break_link_measure", "A link's strain: its most stretched spring's, or the mean of its four springs'", NULL, FNLinkStrainMeasures, (PetscEnum)f->link_measure, (PetscEnum *)&f->link_measure, NULL));
  PetscCall(PetscOptionsEnum("-break_rule", "Break everything over threshold at once, or the most overstretched element first with a re-solve after each", NULL, FNBreakRules, (PetscEnum)f->rule, (PetscEnum *)&f->rule, NULL));
  PetscCall(PetscOptionsEnum("-break_disorder", "Thresholds per element: all equal, Weibull (scale = the threshold option), or uniform", NULL, FNDisorders, (PetscEnum)disorder, (PetscEnum *)&disorder, NULL));
  PetscCall(PetscOptionsReal("-break_weibull_shape", "Shape k of the Weibull thresholds", NULL, shape, &shape, NULL));
  PetscCall(PetscOptionsReal("-break_uniform_width", "Uniform thresholds lie in threshold * (1 +- width)", NULL, width, &width, NULL));
  PetscCall(PetscOptionsReal("-break_grip_margin", "Elements within this distance (um) of either grip's inner edge do not break (a gauge section; 0: every element may break)", NULL, grip_margin, &grip_margin, NULL));
  PetscCall(PetscOptionsBool("-break_locate", "Shorten an increment that overshoots a first break so it lands on the threshold", NULL, locate, &locate, NULL));
  PetscCall(PetscOptionsReal("-break_locate_rtol", "A located break lands with the critical strain / threshold in [1, 1 + rtol]", NULL, f->locate_rtol, &f->locate_rtol, NULL));
  PetscCall(PetscOptionsReal("-failure_stress_fraction", "The sample has failed when the stress falls below this fraction of its peak", NULL, f->failure_fraction, &f->failure_fraction, NULL));
  PetscCall(PetscOptionsInt("-seed", "Seed of every random choice", NULL, seed, &seed, NULL));
  PetscOptionsEnd();
  if (!on || (!link_given && !fibril_given)) {
    PetscCall(PetscFree(f));
    PetscFunctionReturn(0);
  }
  PetscCheck(!link_given || (link_strain >= 0 && !PetscIsInfOrNanReal(link_strain)), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-break_link_strain %g: expected a strain >= 0", (double)link_strain);
  PetscCheck(!fibril_given || (fibril_strain >= 0 && !PetscIsInfOrNanReal(fibril_strain)), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-break_fibril_strain %g: expected a strain >= 0", (double)fibril_strain);
  PetscCheck(shape > 0 && !PetscIsInfOrNanReal(shape), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-break_weibull_shape %g: expected a positive shape", (double)shape);
  PetscCheck(width >= 0 && width <= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-break_uniform_width %g: expected a width in [0, 1]", (double)width);
  PetscCheck(grip_margin >= 0 && !PetscIsInfOrNanReal(grip_margin), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-break_grip_margin %g: expected a distance >= 0 (um)", (double)grip_margin);
  PetscCheck(f->locate_rtol > 0 && f->locate_rtol < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-break_locate_rtol %g: expected a number in (0, 1)", (double)f->locate_rtol);
  PetscCheck(f->failure_fraction >= 0 && f->failure_fraction < 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-failure_stress_fraction %g: expected a fraction in [0, 1)", (double)f->failure_fraction);
  if (!locate) f->locate_rtol = 0;

  /* Thresholds come from their own stream, so they do not depend on how
     many draws generation made: links first, then segments. */
  PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
  PetscCall(PetscRandomSetType(rng, PETSCRANDER48));
  PetscCall(PetscRandomSetSeed(rng, (unsigned long)seed + 1000003UL));
  PetscCall(PetscRandomSeed(rng));
  if (link_given) PetscCall(DrawThresholds(rng, disorder, link_strain, shape, width, net->n_links, &f->link_threshold));
  if (fibril_given) PetscCall(DrawThresholds(rng, disorder, fibril_strain, shape, width, net->n_segments, &f->segment_threshold));
  PetscCall(PetscRandomDestroy(&rng));
  if (grip_margin > 0 && link_given) KeepNearGrips(net, FN_KIND_LINK, grip_margin, net->n_links, f->link_threshold);
  if (grip_margin > 0 && fibril_given) KeepNearGrips(net, FN_KIND_SEGMENT, grip_margin, net->n_segments, f->segment_threshold);

  PetscCall(PetscMalloc1(PetscMax(net->n_nodes, 1), &f->bend_at_node));
  PetscCall(PetscCalloc1(PetscMax(net->n_nodes, 1), &f->broken_at_node));
  for (PetscInt n = 0; n < net->n_nodes; n++) f->bend_at_node[n] = -1;
  for (PetscInt b = 0; b < net->n_bends; b++) f->bend_at_node[net->bend[3 * b + 1]] = b;
  *fracture_out = f;
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureDestroy(FNFracture *f)
{
  PetscFunctionBeginUser;
  if (!*f) PetscFunctionReturn(0);
  PetscCall(PetscFree((*f)->link_threshold));
  PetscCall(PetscFree((*f)->segment_threshold));
  PetscCall(PetscFree((*f)->bend_at_node));
  PetscCall(PetscFree((*f)->broken_at_node));
  PetscCall(PetscFree((*f)->breaks));
  PetscCall(PetscFree((*f)->avalanches));
  PetscCall(PetscFree(*f));
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureSetThresholds(FNFracture f, FNElementKind kind, const PetscReal threshold[])
{
  const PetscInt n     = kind == FN_KIND_LINK ? f->net->n_links : f->net->n_segments;
  PetscReal    **table = kind == FN_KIND_LINK ? &f->link_threshold : &f->segment_threshold;

  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < n; i++)
    PetscCheck(threshold[i] >= 0 && !PetscIsInfOrNanReal(threshold[i]), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Threshold %g of %s %" PetscInt_FMT ": expected a strain >= 0", (double)threshold[i], kind_name[kind], i);
  if (!*table) PetscCall(PetscMalloc1(PetscMax(n, 1), table));
  PetscCall(PetscArraycpy(*table, threshold, n));
  PetscFunctionReturn(0);
}

static PetscReal Distance(const PetscReal *x, PetscInt p, PetscInt q)
{
  return PetscSqrtReal(PetscSqr(x[3 * q] - x[3 * p]) + PetscSqr(x[3 * q + 1] - x[3 * p + 1]) + PetscSqr(x[3 * q + 2] - x[3 * p + 2]));
}

static PetscReal LinkStrain(FNFracture f, const PetscReal *x, PetscInt l)
{
  const FNNetwork net  = f->net;
  PetscReal       most = PETSC_MIN_REAL, sum = 0;

  for (PetscInt s = 0; s < FN_LINK_SPRINGS; s++) {
    const PetscInt  k      = FN_LINK_SPRINGS * l + s;
    const PetscReal strain = Distance(x, net->link_spring[2 * k], net->link_spring[2 * k + 1]) / net->link_rest[k] - 1;
    most                   = PetscMax(most, strain);
    sum += strain;
  }
  return f->link_measure == FN_LINK_STRAIN_SPRING ? most : sum / FN_LINK_SPRINGS;
}

static PetscReal SegmentStrain(FNFracture f, const PetscReal *x, PetscInt s)
{
  const FNNetwork net = f->net;
  return Distance(x, net->segment[2 * s], net->segment[2 * s + 1]) / net->segment_rest[s] - 1;
}

/* strain / threshold; a zero threshold breaks under any tension. */
static PetscReal Ratio(PetscReal strain, PetscReal threshold)
{
  if (threshold > 0) return strain / threshold;
  return strain > 0 ? PETSC_MAX_REAL : 0;
}

PetscErrorCode FNFractureCriticalRatio(FNFracture f, const PetscReal *x, PetscReal *ratio, FNElementKind *kind, PetscInt *element)
{
  const FNNetwork net  = f->net;
  PetscReal       most = PETSC_MIN_REAL;
  FNElementKind   k    = FN_KIND_LINK;
  PetscInt        e    = -1;

  PetscFunctionBeginUser;
  if (f->link_threshold)
    for (PetscInt l = 0; l < net->n_links; l++) {
      PetscReal r;
      if (net->link_broken[l]) continue;
      r = Ratio(LinkStrain(f, x, l), f->link_threshold[l]);
      if (r > most) {
        most = r;
        k    = FN_KIND_LINK;
        e    = l;
      }
    }
  if (f->segment_threshold)
    for (PetscInt s = 0; s < net->n_segments; s++) {
      PetscReal r;
      if (net->segment_broken[s]) continue;
      r = Ratio(SegmentStrain(f, x, s), f->segment_threshold[s]);
      if (r > most) {
        most = r;
        k    = FN_KIND_SEGMENT;
        e    = s;
      }
    }
  *ratio = e >= 0 ? most : 0; /* nothing intact is left to break */
  if (kind) *kind = k;
  if (element) *element = e;
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureLocateOnPath(FNFracture f, FNFracturePath state_at, void *ctx, PetscReal smallest, PetscReal *s, PetscBool *shortened)
{
  const PetscReal  aim = 1 + 0.5 * f->locate_rtol;
  const PetscReal *x;
  PetscReal        r, low = 0, high = 1;

  PetscFunctionBeginUser;
  *s         = 1;
  *shortened = PETSC_FALSE;
  if (f->locate_rtol <= 0) PetscFunctionReturn(0);
  PetscCall(state_at(ctx, 1, &x));
  PetscCall(FNFractureCriticalRatio(f, x, &r, NULL, NULL));
  if (r <= 1 + f->locate_rtol || smallest >= 1) PetscFunctionReturn(0);
  for (PetscInt k = 0; k < 40 && high - low > 1e-4 * high; k++) {
    const PetscReal mid = 0.5 * (low + high);
    PetscCall(state_at(ctx, mid, &x));
    PetscCall(FNFractureCriticalRatio(f, x, &r, NULL, NULL));
    if (r > aim)
      high = mid;
    else
      low = mid;
  }
  *s         = PetscMax(high, smallest);
  *shortened = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscReal FNFractureAimBySlope(FNFracture f, PetscReal ratio, PetscReal slope, PetscReal smallest, PetscReal largest)
{
  const PetscReal aim = slope > 0 ? (1 + 0.5 * f->locate_rtol - ratio) / slope : largest;
  return PetscMin(PetscMax(aim, smallest), largest);
}

/* Marks element e of kind broken in the network. */
static void MarkBroken(FNFracture f, FNElementKind kind, PetscInt e)
{
  const FNNetwork net = f->net;

  if (kind == FN_KIND_LINK) {
    net->link_broken[e] = PETSC_TRUE;
    f->broken_links++;
    return;
  }
  net->segment_broken[e] = PETSC_TRUE;
  f->broken_segments++;
  /* The bending terms at both ends used the segment. */
  for (PetscInt side = 0; side < 2; side++) {
    const PetscInt node = net->segment[2 * e + side], b = f->bend_at_node[node];
    f->broken_at_node[node]++;
    if (b >= 0) net->bend_broken[b] = PETSC_TRUE;
  }
}

static PetscErrorCode Record(FNFracture f, FNElementKind kind, PetscInt e, PetscReal element_strain, PetscReal threshold, PetscReal strain, PetscReal stress)
{
  PetscFunctionBeginUser;
  if (f->n_breaks == f->max_breaks) {
    Break *grown;
    f->max_breaks = PetscMax(2 * f->max_breaks, 256);
    PetscCall(PetscMalloc1(f->max_breaks, &grown));
    PetscCall(PetscArraycpy(grown, f->breaks, f->n_breaks));
    PetscCall(PetscFree(f->breaks));
    f->breaks = grown;
  }
  f->breaks[f->n_breaks++] = (Break){.kind = kind, .element = e, .avalanche = f->n_avalanches, .element_strain = element_strain, .threshold = threshold, .strain = strain, .stress = stress};
  MarkBroken(f, kind, e);
  PetscFunctionReturn(0);
}

/* Elements over threshold at x, most overstretched first (ties by kind and
   index, so the order is deterministic): kinds[] and elements[] get them,
   *n how many; arrays of capacity n_links + n_segments, allocated here. */
static PetscErrorCode OverThreshold(FNFracture f, const PetscReal *x, PetscInt *n, FNElementKind **kinds, PetscInt **elements)
{
  const FNNetwork net = f->net;
  PetscReal      *key;
  PetscInt       *order, *code, m = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(net->n_links + net->n_segments + 1, &key, net->n_links + net->n_segments + 1, &order, net->n_links + net->n_segments + 1, &code));
  if (f->link_threshold)
    for (PetscInt l = 0; l < net->n_links; l++) {
      PetscReal r;
      if (net->link_broken[l]) continue;
      r = Ratio(LinkStrain(f, x, l), f->link_threshold[l]);
      if (r < 1) continue;
      key[m]   = -r;
      code[m]  = l;
      order[m] = m;
      m++;
    }
  if (f->segment_threshold)
    for (PetscInt e = 0; e < net->n_segments; e++) {
      PetscReal r;
      if (net->segment_broken[e]) continue;
      r = Ratio(SegmentStrain(f, x, e), f->segment_threshold[e]);
      if (r < 1) continue;
      key[m]   = -r;
      code[m]  = net->n_links + e;
      order[m] = m;
      m++;
    }
  PetscCall(PetscSortRealWithArrayInt(m, key, order));
  /* Equal ratios: by code (links, then segments, by index). */
  for (PetscInt i = 0; i < m;) {
    PetscInt j = i + 1;
    while (j < m && key[j] == key[i]) j++;
    for (PetscInt a = i + 1; a < j; a++)
      for (PetscInt b = a; b > i && code[order[b]] < code[order[b - 1]]; b--) {
        const PetscInt t = order[b];
        order[b]         = order[b - 1];
        order[b - 1]     = t;
      }
    i = j;
  }
  PetscCall(PetscMalloc2(PetscMax(m, 1), kinds, PetscMax(m, 1), elements));
  for (PetscInt i = 0; i < m; i++) {
    const PetscInt c = code[order[i]];
    (*kinds)[i]      = c < net->n_links ? FN_KIND_LINK : FN_KIND_SEGMENT;
    (*elements)[i]   = c < net->n_links ? c : c - net->n_links;
  }
  *n = m;
  PetscCall(PetscFree3(key, order, code));
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureBreak(FNFracture f, const PetscReal *x, PetscReal strain, PetscReal stress, PetscInt max_count, PetscInt *n_broken)
{
  FNElementKind *kinds    = NULL;
  PetscInt      *elements = NULL, n = 0;

  PetscFunctionBeginUser;
  /* Every element is judged at the same state x, then removed. */
  PetscCall(OverThreshold(f, x, &n, &kinds, &elements));
  if (f->rule == FN_BREAK_WEAKEST) max_count = 1;
  *n_broken = PetscMin(n, PetscMax(max_count, 1));
  for (PetscInt i = 0; i < *n_broken; i++) {
    const PetscInt e = elements[i];
    if (kinds[i] == FN_KIND_LINK)
      PetscCall(Record(f, FN_KIND_LINK, e, LinkStrain(f, x, e), f->link_threshold[e], strain, stress));
    else
      PetscCall(Record(f, FN_KIND_SEGMENT, e, SegmentStrain(f, x, e), f->segment_threshold[e], strain, stress));
  }
  PetscCall(PetscFree2(kinds, elements));
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureUndo(FNFracture f, PetscInt n)
{
  const FNNetwork net = f->net;

  PetscFunctionBeginUser;
  PetscCheck(n >= 0 && n <= f->n_breaks, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Cannot undo %" PetscInt_FMT " of %" PetscInt_FMT " breaks", n, f->n_breaks);
  for (PetscInt i = 0; i < n; i++) {
    const Break *b = &f->breaks[--f->n_breaks];
    if (b->kind == FN_KIND_LINK) {
      net->link_broken[b->element] = PETSC_FALSE;
      f->broken_links--;
      continue;
    }
    net->segment_broken[b->element] = PETSC_FALSE;
    f->broken_segments--;
    for (PetscInt side = 0; side < 2; side++) {
      const PetscInt node = net->segment[2 * b->element + side], bend = f->bend_at_node[node];
      if (--f->broken_at_node[node] == 0 && bend >= 0) net->bend_broken[bend] = PETSC_FALSE;
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureRecordAvalanche(FNFracture f, PetscReal strain, PetscReal stress_before, PetscReal stress_after, PetscInt n_broken)
{
  PetscFunctionBeginUser;
  if (f->n_avalanches == f->max_avalanches) {
    Avalanche *grown;
    f->max_avalanches = PetscMax(2 * f->max_avalanches, 64);
    PetscCall(PetscMalloc1(f->max_avalanches, &grown));
    PetscCall(PetscArraycpy(grown, f->avalanches, f->n_avalanches));
    PetscCall(PetscFree(f->avalanches));
    f->avalanches = grown;
  }
  f->avalanches[f->n_avalanches++] = (Avalanche){.strain = strain, .stress_before = stress_before, .stress_after = stress_after, .n_broken = n_broken};
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureGetCounts(FNFracture f, PetscInt *links, PetscInt *segments)
{
  PetscFunctionBeginUser;
  if (links) *links = f->broken_links;
  if (segments) *segments = f->broken_segments;
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureGetControl(FNFracture f, PetscReal *locate_rtol, PetscReal *failure_fraction)
{
  PetscFunctionBeginUser;
  if (locate_rtol) *locate_rtol = f->locate_rtol;
  if (failure_fraction) *failure_fraction = f->failure_fraction;
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteBreaks(FILE *file, const void *ctx)
{
  const struct _p_FNFracture *f = (const struct _p_FNFracture *)ctx;

  PetscFunctionBeginUser;
  const FNNetwork net = f->net;

  fprintf(file, "avalanche,kind,element,element_strain,threshold,strain,stress,x,y,z\n");
  for (PetscInt i = 0; i < f->n_breaks; i++) {
    const Break *b = &f->breaks[i];
    PetscReal    mid[3]; /* where it broke, to be set against the grips */
    ElementMidpoint(net, b->kind, b->element, mid);
    fprintf(file, "%" PetscInt_FMT ",%s,%" PetscInt_FMT ",%.8g,%.8g,%.10g,%.10g,%.6g,%.6g,%.6g\n", b->avalanche, kind_name[b->kind], b->element, (double)b->element_strain, (double)b->threshold, (double)b->strain, (double)b->stress, (double)mid[0],
            (double)mid[1], (double)mid[2]);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteAvalanches(FILE *file, const void *ctx)
{
  const struct _p_FNFracture *f = (const struct _p_FNFracture *)ctx;

  PetscFunctionBeginUser;
  fprintf(file, "avalanche,strain,broken,stress_before,stress_after\n");
  for (PetscInt i = 0; i < f->n_avalanches; i++) {
    const Avalanche *a = &f->avalanches[i];
    fprintf(file, "%" PetscInt_FMT ",%.10g,%" PetscInt_FMT ",%.10g,%.10g\n", i, (double)a->strain, a->n_broken, (double)a->stress_before, (double)a->stress_after);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureWrite(FNFracture f, const char dir[])
{
  char path[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/breaks.csv", dir));
  PetscCall(FNFileWrite(path, WriteBreaks, f));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/avalanches.csv", dir));
  PetscCall(FNFileWrite(path, WriteAvalanches, f));
  PetscFunctionReturn(0);
}

/* The thresholds are drawn again from the options on resuming: the
   checkpoint holds their fingerprint, per kind (0: that kind never breaks). */
static void ThresholdPrints(FNFracture f, uint64_t prints[2])
{
  prints[0] = f->link_threshold ? FNHashBytes(FN_HASH_START, f->link_threshold, (size_t)f->net->n_links * sizeof(PetscReal)) : 0;
  prints[1] = f->segment_threshold ? FNHashBytes(FN_HASH_START, f->segment_threshold, (size_t)f->net->n_segments * sizeof(PetscReal)) : 0;
}

PetscErrorCode FNFractureSave(FNFracture f, FILE *file)
{
  uint64_t prints[2];

  PetscFunctionBeginUser;
  ThresholdPrints(f, prints);
  PetscCall(FNRecordWrite(file, "thresholds", sizeof(uint64_t), 2, prints));
  PetscCall(FNRecordWrite(file, "breaks", sizeof(Break), f->n_breaks, f->breaks));
  PetscCall(FNRecordWrite(file, "avalanches", sizeof(Avalanche), f->n_avalanches, f->avalanches));
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureLoad(FNFracture f, FILE *file, const char path[])
{
  const FNNetwork net = f->net;
  uint64_t        saved[2], drawn[2];
  PetscInt        n_breaks, n_avalanches;
  Break          *breaks;
  Avalanche      *avalanches;

  PetscFunctionBeginUser;
  PetscCheck(f->n_breaks == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE, "A fracture is loaded only before anything broke");
  PetscCall(FNRecordRead(file, path, "thresholds", sizeof(uint64_t), 2, saved));
  ThresholdPrints(f, drawn);
  PetscCheck((saved[0] != 0) == (drawn[0] != 0) && (saved[1] != 0) == (drawn[1] != 0), PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP, "%s: the checkpoint breaks %s%s%s, these options break %s%s%s (resume with the run's -break_* options)", path,
             saved[0] ? "links" : "", saved[0] && saved[1] ? " and " : "", saved[1] ? "segments" : "", drawn[0] ? "links" : "", drawn[0] && drawn[1] ? " and " : "", drawn[1] ? "segments" : "");
  PetscCheck(saved[0] == drawn[0] && saved[1] == drawn[1], PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP, "%s: the run's %s thresholds are not those these options draw: resume with the run's -break_* options and -seed", path,
             saved[0] != drawn[0] ? "link" : "segment");
  PetscCall(FNRecordReadAlloc(file, path, "breaks", sizeof(Break), net->n_links + net->n_segments, &n_breaks, &breaks));
  PetscCall(FNRecordReadAlloc(file, path, "avalanches", sizeof(Avalanche), n_breaks, &n_avalanches, &avalanches));
  /* Every break names an intact element of this network and an avalanche
     at most one past the recorded ones (the one under way). */
  for (PetscInt i = 0; i < n_breaks; i++) {
    const Break   *b = &breaks[i];
    const PetscInt n = b->kind == FN_KIND_LINK ? net->n_links : net->n_segments;
    PetscCheck((b->kind == FN_KIND_LINK || b->kind == FN_KIND_SEGMENT) && b->element >= 0 && b->element < n && b->avalanche >= 0 && b->avalanche <= n_avalanches, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "%s: break %" PetscInt_FMT " names no element of this network", path, i);
    PetscCheck(!(b->kind == FN_KIND_LINK ? net->link_broken : net->segment_broken)[b->element], PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: break %" PetscInt_FMT " breaks %s %" PetscInt_FMT " a second time", path, i, kind_name[b->kind],
               b->element);
    MarkBroken(f, b->kind, b->element);
  }
  PetscCall(PetscFree(f->breaks));
  PetscCall(PetscFree(f->avalanches));
  f->breaks   = breaks;
  f->n_breaks = f->max_breaks = n_breaks;
  f->avalanches               = avalanches;
  f->n_avalanches = f->max_avalanches = n_avalanches;
  PetscFunctionReturn(0);
}

PetscErrorCode FNFractureElementRatios(FNFracture f, const PetscReal *x, PetscReal link_ratio[], PetscReal segment_ratio[])
{
  const FNNetwork net = f->net;

  PetscFunctionBeginUser;
  for (PetscInt l = 0; l < net->n_links; l++) link_ratio[l] = f->link_threshold ? Ratio(LinkStrain(f, x, l), f->link_threshold[l]) : 0;
  for (PetscInt s = 0; s < net->n_segments; s++) segment_ratio[s] = f->segment_threshold ? Ratio(SegmentStrain(f, x, s), f->segment_threshold[s]) : 0;
  PetscFunctionReturn(0);
}
