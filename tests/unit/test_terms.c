/* Per-term checks: gradient against central differences of the energy,
   Hessian against differences of the gradient, symmetry, zero energy and
   gradient at rest, invariance under rigid motions, continuity where the
   model demands it. */
#include "fibrilnet.h"
#include "check.h"

/* Three fibrils of seven nodes: A and B run side by side 0.08 um apart (inside
   the WCA range) and are cross-linked twice, C crosses them; all nodes are
   jittered so no configuration is special. */
static PetscErrorCode BuildSmallNetwork(PetscReal jitter, PetscReal link_strain, FNNetwork *net_out)
{
  const PetscInt L = 7, F = 3;
  FNNetwork      net;
  PetscRandom    rng;

  PetscFunctionBeginUser;
  PetscCall(FNNetworkCreate(&net));
  net->box[0] = net->box[1] = net->box[2] = 2;
  net->n_fibrils                          = F;
  PetscCall(FNNetworkAllocateNodes(net, F * L));
  PetscCall(PetscRandomCreate(PETSC_COMM_SELF, &rng));
  PetscCall(PetscRandomSetType(rng, PETSCRANDER48));
  PetscCall(PetscRandomSetSeed(rng, 7));
  PetscCall(PetscRandomSeed(rng));
  for (PetscInt f = 0; f < F; f++)
    for (PetscInt i = 0; i < L; i++) {
      const PetscInt n = f * L + i;
      PetscReal     *p = &net->x[3 * n];
      if (f < 2) {
        p[0] = 0.5 + 0.08 * f;
        p[1] = 0.5 + 0.15 * i;
        p[2] = 0.5;
      } else {
        p[0] = 0.2 + 0.15 * i;
        p[1] = 0.95;
        p[2] = 0.56;
      }
      for (PetscInt k = 0; k < 3; k++) {
        PetscReal u;
        PetscCall(PetscRandomGetValueReal(rng, &u));
        p[k] += jitter * (2 * u - 1);
      }
      net->fibril[n] = f;
      net->grip[n]   = i == 0 && f == 0 ? FN_GRIP_FIXED : (i == L - 1 && f == 0 ? FN_GRIP_MOVING : FN_GRIP_FREE);
    }
  PetscCall(FNNetworkAllocateSegments(net, F * (L - 1)));
  for (PetscInt f = 0, s = 0; f < F; f++)
    for (PetscInt i = 0; i + 1 < L; i++, s++) {
      net->segment[2 * s]     = f * L + i;
      net->segment[2 * s + 1] = f * L + i + 1;
      net->segment_rest[s]    = 0.15;
    }
  PetscCall(FNNetworkAllocateLinks(net, 2));
  for (PetscInt l = 0; l < 2; l++) {
    const PetscInt i = 2 + 2 * l, j = L + 2 + 2 * l;
    net->link_centre[2 * l]     = i;
    net->link_centre[2 * l + 1] = j;
    for (PetscInt s = 0; s < FN_LINK_SPRINGS; s++) {
      const PetscInt spring = FN_LINK_SPRINGS * l + s;
      PetscReal      d[3], r;
      net->link_spring[2 * spring]     = i + (s < 2 ? -1 : 1);
      net->link_spring[2 * spring + 1] = j + (s % 2 ? 1 : -1);
      PetscCall(FNSeparation(net->x, net->link_spring[2 * spring], net->link_spring[2 * spring + 1], d, &r));
      /* Rest lengths shorter than the current length put the springs at the given strain. */
      net->link_rest[spring] = r / (1 + link_strain * (1 + 0.5 * s));
    }
  }
  PetscCall(FNNetworkFinalize(net));
  PetscCall(PetscRandomDestroy(&rng));
  *net_out = net;
  PetscFunctionReturn(0);
}

static PetscErrorCode Total(FNEnergy energy, const PetscReal *x, PetscReal *E, PetscReal *g)
{
  PetscFunctionBeginUser;
  PetscCall(FNEnergyEvaluate(energy, x, NULL, E, g));
  PetscFunctionReturn(0);
}

/* Dense copy of a free-node matrix. */
static PetscErrorCode Dense(Mat H, PetscReal *dense)
{
  PetscInt n;

  PetscFunctionBeginUser;
  PetscCall(MatGetSize(H, &n, NULL));
  PetscCall(PetscArrayzero(dense, n * n));
  for (PetscInt r = 0; r < n; r++) {
    const PetscInt    *cols;
    const PetscScalar *vals;
    PetscInt           nc;
    PetscCall(MatGetRow(H, r, &nc, &cols, &vals));
    for (PetscInt k = 0; k < nc; k++) dense[r * n + cols[k]] = vals[k];
    PetscCall(MatRestoreRow(H, r, &nc, &cols, &vals));
  }
  PetscFunctionReturn(0);
}

/* Dense copy of the free-node Hessian. */
static PetscErrorCode DenseHessian(FNEnergy energy, const PetscReal *x, PetscReal *dense)
{
  Mat H;

  PetscFunctionBeginUser;
  PetscCall(FNEnergyHessian(energy, x, &H));
  PetscCall(Dense(H, dense));
  PetscFunctionReturn(0);
}

/* Gradient vs central differences of E; Hessian vs central differences of
   the gradient; Hessian symmetry; all over every coordinate. */
static PetscErrorCode CheckDerivatives(const char *label, FNNetwork net, FNEnergy energy)
{
  const PetscInt  n = 3 * net->n_nodes;
  const PetscReal h = 1e-6;
  PetscReal      *x, *g, *gp, *gm, *H, E, Ep, Em, gmax = 0, hmax = 0, gerr = 0, herr = 0, serr = 0;
  char            name[128];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc5(n, &x, n, &g, n, &gp, n, &gm, n * n, &H));
  PetscCall(PetscArraycpy(x, net->x, n));
  PetscCall(Total(energy, x, &E, g));
  PetscCall(DenseHessian(energy, x, H));
  for (PetscInt i = 0; i < n; i++) gmax = PetscMax(gmax, PetscAbsReal(g[i]));
  for (PetscInt i = 0; i < n * n; i++) hmax = PetscMax(hmax, PetscAbsReal(H[i]));
  for (PetscInt j = 0; j < n; j++) {
    const PetscReal saved = x[j];
    x[j]                  = saved + h;
    PetscCall(Total(energy, x, &Ep, gp));
    x[j] = saved - h;
    PetscCall(Total(energy, x, &Em, gm));
    x[j] = saved;
    gerr = PetscMax(gerr, PetscAbsReal((Ep - Em) / (2 * h) - g[j]));
    for (PetscInt i = 0; i < n; i++) herr = PetscMax(herr, PetscAbsReal((gp[i] - gm[i]) / (2 * h) - H[i * n + j]));
    for (PetscInt i = 0; i < n; i++) serr = PetscMax(serr, PetscAbsReal(H[i * n + j] - H[j * n + i]));
  }
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_gradient_vs_differences", label));
  CheckReport((PetscBool)(gmax > 0 && gerr <= 1e-6 * gmax), name, "max error %g, max |g| %g", (double)gerr, (double)gmax);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_hessian_vs_differences", label));
  CheckReport((PetscBool)(hmax > 0 && herr <= 1e-6 * hmax), name, "max error %g, max |H| %g", (double)herr, (double)hmax);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_hessian_symmetric", label));
  CheckReport((PetscBool)(serr <= 1e-13 * hmax), name, "max |H - H^T| %g, max |H| %g", (double)serr, (double)hmax);
  PetscCall(PetscFree5(x, g, gp, gm, H));
  PetscFunctionReturn(0);
}

/* Rotating and translating the configuration leaves E unchanged; translations
   are in the Hessian's null space everywhere, rotations where g = 0. */
static PetscErrorCode CheckRigidInvariance(const char *label, FNNetwork net, FNEnergy energy, PetscBool at_rest)
{
  const PetscInt  n     = 3 * net->n_nodes;
  const PetscReal angle = 0.7, axis[3] = {0.48, 0.6, 0.64}, shift[3] = {0.3, -0.2, 0.45};
  PetscReal       R[3][3], *x, *H, *mode, E0, E1, hmax = 0, worst_t = 0, worst_r = 0;
  char            name[128];

  PetscFunctionBeginUser;
  PetscCall(PetscMalloc3(n, &x, n * n, &H, n, &mode));
  /* Rodrigues' rotation about a unit axis. */
  for (PetscInt a = 0; a < 3; a++)
    for (PetscInt b = 0; b < 3; b++) {
      const PetscReal cross = (a == b) ? 0 : ((b == (a + 1) % 3) ? -axis[3 - a - b] : axis[3 - a - b]);
      R[a][b]               = (a == b ? PetscCosReal(angle) : 0) + (1 - PetscCosReal(angle)) * axis[a] * axis[b] + PetscSinReal(angle) * cross;
    }
  PetscCall(Total(energy, net->x, &E0, NULL));
  for (PetscInt node = 0; node < net->n_nodes; node++)
    for (PetscInt a = 0; a < 3; a++) {
      x[3 * node + a] = shift[a];
      for (PetscInt b = 0; b < 3; b++) x[3 * node + a] += R[a][b] * net->x[3 * node + b];
    }
  PetscCall(Total(energy, x, &E1, NULL));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_energy_rigid_invariant", label));
  CheckReport(CheckClose(E1, E0, 1e-12, PetscMax(PetscAbsReal(E0), 1e-12)), name, "E %.17g after a rigid motion, %.17g before", (double)E1, (double)E0);

  PetscCall(DenseHessian(energy, net->x, H));
  for (PetscInt i = 0; i < n * n; i++) hmax = PetscMax(hmax, PetscAbsReal(H[i]));
  for (PetscInt m = 0; m < 6; m++) {
    PetscReal norm = 0, worst = 0;
    for (PetscInt node = 0; node < net->n_nodes; node++)
      for (PetscInt a = 0; a < 3; a++) {
        const PetscReal *p = &net->x[3 * node];
        /* modes 0-2 translate along a; 3-5 rotate about a: e_k x p */
        mode[3 * node + a] = m < 3 ? (a == m) : (m == 3 ? (a == 1 ? -p[2] : a == 2 ? p[1] : 0) : m == 4 ? (a == 0 ? p[2] : a == 2 ? -p[0] : 0) : (a == 0 ? -p[1] : a == 1 ? p[0] : 0));
        norm += PetscSqr(mode[3 * node + a]);
      }
    norm = PetscSqrtReal(norm);
    for (PetscInt i = 0; i < n; i++) {
      PetscReal Hm = 0;
      for (PetscInt j = 0; j < n; j++) Hm += H[i * n + j] * mode[j] / norm;
      worst = PetscMax(worst, PetscAbsReal(Hm));
    }
    if (m < 3)
      worst_t = PetscMax(worst_t, worst);
    else
      worst_r = PetscMax(worst_r, worst);
  }
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_translations_in_hessian_null_space", label));
  CheckReport((PetscBool)(worst_t <= 1e-10 * PetscMax(hmax, 1)), name, "|H t| %g, max |H| %g", (double)worst_t, (double)hmax);
  if (at_rest) {
    PetscCall(PetscSNPrintf(name, sizeof(name), "%s_rotations_in_hessian_null_space", label));
    CheckReport((PetscBool)(worst_r <= 1e-8 * PetscMax(hmax, 1)), name, "|H r| %g, max |H| %g", (double)worst_r, (double)hmax);
  }
  PetscCall(PetscFree3(x, H, mode));
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckTerm(const char *label, const char *terms, const char *extra_option, const char *extra_value, PetscReal link_strain)
{
  FNNetwork net;
  FNEnergy  energy;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-terms", terms));
  if (extra_option) PetscCall(PetscOptionsSetValue(NULL, extra_option, extra_value));
  PetscCall(BuildSmallNetwork(0.02, link_strain, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(CheckDerivatives(label, net, energy));
  PetscCall(CheckRigidInvariance(label, net, energy, PETSC_FALSE));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* With the grip nodes prescribed, the Hessian is the free-free block of the full one. */
static PetscErrorCode CheckPrescribedBlock(void)
{
  FNNetwork  net;
  FNEnergy   energy;
  PetscBool *prescribed;
  PetscReal *full, *free_block, err = 0, hmax = 0;
  PetscInt  *dof, n, m = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(BuildSmallNetwork(0.02, 0.05, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  n = 3 * net->n_nodes;
  PetscCall(PetscMalloc4(n * n, &full, n * n, &free_block, net->n_nodes, &prescribed, net->n_nodes, &dof));
  PetscCall(DenseHessian(energy, net->x, full));
  for (PetscInt node = 0; node < net->n_nodes; node++) {
    prescribed[node] = (PetscBool)(net->grip[node] != FN_GRIP_FREE || node % 5 == 3);
    dof[node]        = prescribed[node] ? -1 : m++;
  }
  PetscCall(FNEnergySetPrescribed(energy, prescribed));
  PetscCall(DenseHessian(energy, net->x, free_block));
  for (PetscInt p = 0; p < net->n_nodes; p++)
    for (PetscInt q = 0; q < net->n_nodes; q++) {
      if (dof[p] < 0 || dof[q] < 0) continue;
      for (PetscInt a = 0; a < 3; a++)
        for (PetscInt b = 0; b < 3; b++) {
          const PetscReal want = full[(3 * p + a) * n + 3 * q + b];
          err                  = PetscMax(err, PetscAbsReal(free_block[(3 * dof[p] + a) * 3 * m + 3 * dof[q] + b] - want));
          hmax                 = PetscMax(hmax, PetscAbsReal(want));
        }
    }
  CheckReport((PetscBool)(hmax > 0 && err <= 1e-14 * hmax), "prescribed_nodes_hessian_is_free_block", "max difference %g, max |H| %g", (double)err, (double)hmax);
  PetscCall(PetscFree4(full, free_block, prescribed, dof));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* Restricted to a region (FNEnergySetRegion), the energy changes by what
   the whole network's does when only region nodes move, the gradient on
   region nodes is the whole one's, and the Hessian values of region rows
   (FNEnergyAddHessianValues) are the full Hessian's in the region columns. */
static PetscErrorCode CheckRegion(void)
{
  FNNetwork    net;
  FNEnergy     energy;
  PetscReal   *x, *g_full, *g_region, *dense, E0, E1, R0, R1, err_g = 0, gmax = 0, err_h = 0, hmax = 0;
  PetscInt     region[3] = {2, 7, 11}, n_values, n;
  PetscScalar *values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(BuildSmallNetwork(0.02, 0.05, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  n = 3 * net->n_nodes;
  PetscCall(PetscMalloc4(n, &x, n, &g_full, n, &g_region, n * n, &dense));
  PetscCall(PetscArraycpy(x, net->x, n));
  PetscCall(Total(energy, x, &E0, g_full));
  PetscCall(DenseHessian(energy, x, dense));
  PetscCall(FNEnergySetRegion(energy, 3, region));
  PetscCall(Total(energy, x, &R0, g_region));
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt k = 0; k < 3; k++) {
      err_g = PetscMax(err_g, PetscAbsReal(g_region[3 * region[i] + k] - g_full[3 * region[i] + k]));
      gmax  = PetscMax(gmax, PetscAbsReal(g_full[3 * region[i] + k]));
    }
  PetscCall(FNEnergyHessianPattern(energy, x, &n_values));
  PetscCall(PetscCalloc1(n_values, &values));
  PetscCall(FNEnergyAddHessianValues(energy, x, values));
  for (PetscInt i = 0; i < 3; i++) {
    const PetscInt f = region[i], first = energy->row_start[f], len = energy->row_start[f + 1] - first;
    for (PetscInt c = first; c < first + len; c++)
      for (PetscInt r = 0; r < 3; r++)
        for (PetscInt s = 0; s < 3; s++) {
          const PetscReal want = dense[(3 * f + r) * n + 3 * energy->column[c] + s];
          err_h                = PetscMax(err_h, PetscAbsReal(values[9 * first + r * 3 * len + 3 * (c - first) + s] - want));
          hmax                 = PetscMax(hmax, PetscAbsReal(want));
        }
  }
  for (PetscInt i = 0; i < 3; i++)
    for (PetscInt k = 0; k < 3; k++) x[3 * region[i] + k] += 0.003 * (k + 1) * (i % 2 ? -1 : 1);
  PetscCall(Total(energy, x, &R1, NULL));
  PetscCall(FNEnergySetRegion(energy, 0, NULL));
  PetscCall(Total(energy, x, &E1, NULL));
  CheckReport((PetscBool)(PetscAbsReal((R1 - R0) - (E1 - E0)) <= 1e-12 * PetscMax(1, PetscAbsReal(E1 - E0)) && E1 != E0), "region_energy_change_is_the_networks", "region %g, network %g", (double)(R1 - R0), (double)(E1 - E0));
  CheckReport((PetscBool)(gmax > 0 && err_g <= 1e-13 * gmax), "region_gradient_is_the_networks", "max difference %g, max |g| %g", (double)err_g, (double)gmax);
  CheckReport((PetscBool)(hmax > 0 && err_h <= 1e-13 * hmax), "region_hessian_rows_are_the_networks", "max difference %g, max |H| %g", (double)err_h, (double)hmax);
  PetscCall(PetscFree(values));
  PetscCall(PetscFree4(x, g_full, g_region, dense));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* The contact-aware step limit: node 0 of fibril 0 stepping 0.06 um straight
   at the node of fibril 1 0.08 um away stops where the pair is sigma apart;
   a step away from it, and every other node's, is left whole. */
static PetscErrorCode CheckStepLimit(void)
{
  FNNetwork    net;
  FNEnergy     energy;
  PetscScalar *step;
  PetscReal    E, d[3], r_before, r_after;
  PetscInt     n, limited, p = 3, q = 7 + 3, others_scaled = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-terms", "stretch,repulsion"));
  PetscCall(BuildSmallNetwork(0, 0.05, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  n = 3 * net->n_nodes;
  PetscCall(FNEnergyEvaluate(energy, net->x, NULL, &E, NULL)); /* the pair list */
  PetscCall(PetscCalloc1(n, &step));
  PetscCall(FNSeparation(net->x, p, q, d, &r_before));
  for (PetscInt k = 0; k < 3; k++) step[3 * p + k] = 0.06 * d[k] / r_before;
  step[3 * 20 + 1] = 0.04; /* a node far from any contact */
  PetscCall(FNEnergyLimitStep(energy, net->x, 1, step, &limited));
  for (PetscInt k = 0; k < 3; k++) net->x[3 * p + k] += step[3 * p + k];
  PetscCall(FNSeparation(net->x, p, q, d, &r_after));
  others_scaled = step[3 * 20 + 1] != 0.04;
  CheckReport((PetscBool)(limited == 1 && PetscAbsReal(r_after - 0.075) < 1e-12 && !others_scaled), "contact_step_stops_at_sigma", "pair %g um apart before, %g after (sigma 0.075), %" PetscInt_FMT " nodes limited", (double)r_before, (double)r_after,
              limited);
  PetscCall(PetscFree(step));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* A generated network is at rest: every term's energy and gradient vanish,
   and rigid rotations join translations in the Hessian's null space. */
static PetscErrorCode CheckRestState(void)
{
  FNNetwork net;
  FNEnergy  energy;
  PetscReal term_energy[FN_MAX_TERMS], total, *g, gmax = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-fibrils", "16"));
  PetscCall(PetscOptionsSetValue(NULL, "-box", "1.5,3,1.5"));
  PetscCall(PetscOptionsSetValue(NULL, "-nodes_per_fibril", "9"));
  PetscCall(PetscOptionsSetValue(NULL, "-link_prob", "1"));
  PetscCall(FNNetworkGenerate(PETSC_COMM_WORLD, &net));
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(PetscMalloc1(3 * net->n_nodes, &g));
  PetscCall(FNEnergyEvaluate(energy, net->x, term_energy, &total, g));
  for (PetscInt i = 0; i < 3 * net->n_nodes; i++) gmax = PetscMax(gmax, PetscAbsReal(g[i]));
  for (PetscInt t = 0; t < energy->n_terms; t++) {
    char name[64];
    PetscCall(PetscSNPrintf(name, sizeof(name), "rest_state_zero_energy_%s", energy->term[t]->name));
    CheckReport((PetscBool)(PetscAbsReal(term_energy[t]) <= 1e-20), name, "energy %g pJ at rest", (double)term_energy[t]);
  }
  CheckReport((PetscBool)(net->n_links > 0), "rest_state_has_links", "%" PetscInt_FMT " links", net->n_links);
  CheckReport((PetscBool)(gmax <= 1e-12), "rest_state_zero_gradient", "max |g| %g uN at rest", (double)gmax);
  PetscCall(CheckRigidInvariance("rest_state", net, energy, PETSC_TRUE));
  PetscCall(PetscFree(g));
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* The bilinear link's force is continuous at ε₁ and its stiffness jumps
   there; the WCA force and energy vanish continuously at 2^(1/6)σ, while the
   paper's cut form keeps the energy continuous and the force jumps by 24ε/σ. */
static PetscErrorCode CheckContinuity(void)
{
  FNLinkParameters      link;
  FNRepulsionParameters rep;
  FNMaterial            material;
  const PetscReal       b = 0.3, delta = 1e-9;
  PetscReal             phi_lo, f_lo, k_lo, phi_hi, f_hi, k_hi, r1, range;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscOptionsSetValue(NULL, "-link_law", "bilinear"));
  PetscCall(FNMaterialFromOptions(&material));
  link = material.link;
  r1   = b * (1 + link.strain1);
  FNLinkPotential(&link, b, r1 - delta, &phi_lo, &f_lo, &k_lo);
  FNLinkPotential(&link, b, r1 + delta, &phi_hi, &f_hi, &k_hi);
  CheckReport((PetscBool)(PetscAbsReal(f_hi - f_lo) <= 2 * delta * link.k2 && PetscAbsReal(phi_hi - phi_lo) <= 2 * delta * f_hi), "bilinear_link_force_continuous_at_strain1", "force %.17g below, %.17g above", (double)f_lo, (double)f_hi);
  CheckReport((PetscBool)(k_lo == link.k1 && k_hi == link.k2), "bilinear_link_stiffness_switches_at_strain1", "stiffness %g below, %g above", (double)k_lo, (double)k_hi);

  PetscCall(FNMaterialFromOptions(&material));
  rep   = material.repulsion;
  range = FNRepulsionRange(&rep);
  FNRepulsionPotential(&rep, range, &phi_lo, &f_lo, &k_lo);
  CheckReport((PetscBool)(PetscAbsReal(phi_lo) <= 1e-14 * rep.epsilon && PetscAbsReal(f_lo) <= 1e-12 * rep.epsilon / rep.sigma), "wca_force_and_energy_vanish_at_cutoff", "phi %g pJ, force %g uN at r = %g", (double)phi_lo, (double)f_lo,
              (double)range);
  PetscCall(PetscOptionsSetValue(NULL, "-repulsion", "cut"));
  PetscCall(FNMaterialFromOptions(&material));
  rep   = material.repulsion;
  range = FNRepulsionRange(&rep);
  FNRepulsionPotential(&rep, range, &phi_lo, &f_lo, &k_lo);
  CheckReport((PetscBool)(PetscAbsReal(phi_lo) <= 1e-14 * rep.epsilon && CheckClose(-f_lo, 24 * rep.epsilon / rep.sigma, 1e-12, 24 * rep.epsilon / rep.sigma)), "cut_repulsion_energy_continuous_force_jumps",
              "phi %g pJ, force %g uN at r = sigma (expected jump %g)", (double)phi_lo, (double)f_lo, (double)(24 * rep.epsilon / rep.sigma));
  /* WCA's curvature jumps by 72 eps / r_c^2 at its cut-off; wca_c2's does not,
     and it stays repulsive (positive energy, force pushing apart) inside. */
  PetscCall(PetscOptionsSetValue(NULL, "-repulsion", "wca"));
  PetscCall(FNMaterialFromOptions(&material));
  rep   = material.repulsion;
  range = FNRepulsionRange(&rep);
  FNRepulsionPotential(&rep, range, &phi_lo, &f_lo, &k_lo);
  CheckReport((PetscBool)CheckClose(k_lo, 72 * rep.epsilon / (range * range), 1e-12, 72 * rep.epsilon / (range * range)), "wca_curvature_jumps_at_cutoff", "curvature %g N/m at the cut-off, 72 eps/r_c^2 = %g", (double)k_lo,
              (double)(72 * rep.epsilon / (range * range)));
  PetscCall(PetscOptionsSetValue(NULL, "-repulsion", "wca_c2"));
  PetscCall(FNMaterialFromOptions(&material));
  rep = material.repulsion;
  FNRepulsionPotential(&rep, range, &phi_lo, &f_lo, &k_lo);
  {
    PetscBool repulsive = PETSC_TRUE;
    for (PetscReal r = 0.7 * rep.sigma; r < range; r += 0.001 * rep.sigma) {
      PetscReal phi, f, k;
      FNRepulsionPotential(&rep, r, &phi, &f, &k);
      repulsive = (PetscBool)(repulsive && phi > 0 && f < 0);
    }
    CheckReport((PetscBool)(PetscAbsReal(phi_lo) <= 1e-14 * rep.epsilon && PetscAbsReal(f_lo) <= 1e-12 * rep.epsilon / rep.sigma && PetscAbsReal(k_lo) <= 1e-9 * rep.epsilon / PetscSqr(rep.sigma) && repulsive),
                "wca_c2_energy_force_curvature_vanish_at_cutoff", "phi %g pJ, force %g uN, curvature %g N/m at r = %g; repulsive inside %d", (double)phi_lo, (double)f_lo, (double)k_lo, (double)range, (int)repulsive);
  }
  PetscFunctionReturn(0);
}

/* The bend's convex part on one bend (three free nodes, lengths 0.1 and
   0.2) at deflections from nearly straight to sharp, in and out of a
   plane: the projection of its exact 9x9 Hessian onto the semidefinite
   cone (its 6x6 route equals the direct one), and the exact Hessian where
   that is already semidefinite. */
static PetscErrorCode CheckBendConvexPart(void)
{
  const PetscReal deflection[] = {0.01, 0.3, 1.0, 2.0, 2.9, 3.1};
  PetscReal       worst = 0, worst_exact = 0;
  PetscInt        projected = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsSetValue(NULL, "-terms", "bend"));
  for (size_t c = 0; c < sizeof(deflection) / sizeof(deflection[0]); c++) {
    FNNetwork net;
    FNEnergy  energy;
    Mat       P;
    PetscReal H[81], convex[81], scale = 0, error = 0;
    PetscBool was_indefinite;

    PetscCall(FNNetworkCreate(&net));
    net->box[0] = net->box[1] = net->box[2] = 2;
    net->n_fibrils                          = 1;
    PetscCall(FNNetworkAllocateNodes(net, 3));
    for (PetscInt n = 0; n < 3; n++) {
      net->fibril[n] = 0;
      net->grip[n]   = FN_GRIP_FREE;
    }
    /* p at the origin, m 0.1 along x, q 0.2 further, turned by the
       deflection about an axis tilted out of the xy plane */
    net->x[0] = 0.5, net->x[1] = 0.5, net->x[2] = 0.5;
    net->x[3] = 0.6, net->x[4] = 0.5, net->x[5] = 0.5;
    net->x[6] = 0.6 + 0.2 * PetscCosReal(deflection[c]);
    net->x[7] = 0.5 + 0.2 * PetscSinReal(deflection[c]) * 0.8;
    net->x[8] = 0.5 + 0.2 * PetscSinReal(deflection[c]) * 0.6;
    PetscCall(FNNetworkAllocateSegments(net, 2));
    for (PetscInt s = 0; s < 2; s++) {
      net->segment[2 * s]     = s;
      net->segment[2 * s + 1] = s + 1;
      net->segment_rest[s]    = s ? 0.2 : 0.1;
    }
    PetscCall(FNNetworkAllocateLinks(net, 0));
    PetscCall(FNNetworkFinalize(net));
    PetscCall(FNEnergyCreate(net, &energy));
    PetscCall(DenseHessian(energy, net->x, H));
    PetscCall(FNEnergyConvexHessian(energy, net->x, &P));
    PetscCall(Dense(P, convex));
    PetscCall(FNProjectPositiveSemidefinite(9, H, &was_indefinite));
    for (PetscInt k = 0; k < 81; k++) {
      scale = PetscMax(scale, PetscAbsReal(H[k]));
      error = PetscMax(error, PetscAbsReal(convex[k] - H[k]));
    }
    error /= scale;
    if (was_indefinite) {
      projected++;
      worst = PetscMax(worst, error);
    } else
      worst_exact = PetscMax(worst_exact, error);
    PetscCall(FNEnergyDestroy(&energy));
    PetscCall(FNNetworkDestroy(&net));
  }
  PetscCall(PetscOptionsClearValue(NULL, "-terms"));
  CheckReport((PetscBool)(projected >= 2 && worst < 1e-10 && worst_exact < 1e-10), "bend_convex_part_is_the_projection",
              "%" PetscInt_FMT " of 6 deflections indefinite; largest difference from the 9x9 projection %.3g (indefinite), %.3g (semidefinite), relative", projected, (double)worst, (double)worst_exact);
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, NULL, NULL));
  PetscCall(CheckTerm("stretch", "stretch", NULL, NULL, 0.05));
  PetscCall(CheckTerm("bend", "bend", NULL, NULL, 0.05));
  PetscCall(CheckTerm("repulsion_wca", "repulsion", NULL, NULL, 0.05));
  PetscCall(CheckTerm("repulsion_cut", "repulsion", "-repulsion", "cut", 0.05));
  PetscCall(CheckTerm("repulsion_wca_c2", "repulsion", "-repulsion", "wca_c2", 0.05));
  PetscCall(CheckTerm("link_linear", "link", NULL, NULL, 0.05));
  PetscCall(CheckTerm("link_bilinear", "link", "-link_law", "bilinear", 0.08));
  PetscCall(CheckTerm("all_terms", "stretch,bend,repulsion,link", NULL, NULL, 0.05));
  PetscCall(CheckPrescribedBlock());
  PetscCall(CheckRegion());
  PetscCall(CheckStepLimit());
  PetscCall(CheckRestState());
  PetscCall(CheckContinuity());
  PetscCall(CheckBendConvexPart());
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(PetscFinalize());
  return 0;
}
