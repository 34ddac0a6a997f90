/* LAMMPS export: a data file and three input scripts for the same model, so
   that LAMMPS (the paper's engine) can check fibrilnet's energy, minimise at a
   strain, or run the paper's damped dynamics.

   units lj is used as a plain relabelling of the model's units: length µm,
   energy pJ, force µN; with time in s the mass unit is then kg
   (pJ = kg µm²/s²), velocity µm/s, damping γ kg/s, stress µN/µm² = MPa.

   The mapping, term by term:
   - atoms are nodes (id = node + 1), molecule id = fibril + 1, atom type by
     grip: 1 free, 2 fixed grip, 3 moving grip;
   - stretch: bond_style harmonic, one bond type per distinct segment rest
     length; LAMMPS's E = K (r - r0)^2, so K = k_f / 2;
   - links: one harmonic bond type per link spring, each with its own rest
     length (Debian's LAMMPS has no harmonic/shift or bpm/spring), K = k_l / 2;
   - bend: angle_style cosine, E = K (1 + cos θ) with θ the angle at the middle
     node, equal to K (1 - cos φ) with φ the deflection angle;
   - repulsion: pair lj/cut between different fibrils only (neigh_modify
     exclude molecule/intra all), with special_bonds lj/coul 1 1 1 so that
     cross-linked nodes still repel; WCA: cutoff 2^(1/6) σ and pair_modify
     shift yes (the +ε); cut: cutoff σ, unshifted. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>
#include "fibrilnet.h"

/* The paper's dynamic protocol (doc/model.md). */
#define PAPER_MASS        1.0e-18 /* kg */
#define PAPER_TIME_STEP   6.0e-8  /* s */
#define PAPER_GAMMA       2.0e-14 /* kg/s */
#define PAPER_STRAIN_RATE 10.0    /* 1/s */
/* Neighbour skin (µm): LAMMPS's lj default (0.3) is far too large for a
   0.084 µm cutoff (measured here: about 0.1 µm works). */
#define NEIGHBOUR_SKIN 0.1
/* ω_max Δt the node mass is chosen for: half of velocity Verlet's stability
   limit of 2. */
#define OMEGA_TIME_STEP 1.0

typedef struct {
  FNNetwork             net;
  FNFibrilStiffness     stiffness;
  FNRepulsionParameters repulsion;
  FNLinkParameters      link;
  PetscReal             cutoff;     /* repulsion range, µm */
  PetscInt              n_classes;  /* distinct segment rest lengths */
  PetscReal            *class_rest; /* sorted */
  PetscInt             *segment_type;
  PetscReal             lo[3], hi[3];              /* data-file box around all nodes */
  PetscReal             comm_cutoff;               /* ghost cutoff for runs on several ranks */
  PetscReal             y_fixed, L0;               /* top of the fixed grip, gauge length */
  PetscReal             k_bonded, k_contact, mass; /* node stiffness bounds (N/m), chosen mass (kg) */
} Export;

static int CompareReal(const void *a, const void *b)
{
  const PetscReal x = *(const PetscReal *)a, y = *(const PetscReal *)b;
  return x < y ? -1 : x > y;
}

static PetscReal Distance(const PetscReal *x, PetscInt p, PetscInt q)
{
  PetscReal r2 = 0;
  for (PetscInt k = 0; k < 3; k++) r2 += PetscSqr(x[3 * q + k] - x[3 * p + k]);
  return PetscSqrtReal(r2);
}

/* Everything the files need, from the network and the options. */
static PetscErrorCode ExportSetUp(FNNetwork net, Export *ex)
{
  PetscReal *rest, *k_node, longest = 0, top_of_fixed = PETSC_MIN_REAL;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(ex, sizeof(*ex)));
  ex->net       = net;
  ex->stiffness = net->material.stiffness;
  ex->repulsion = net->material.repulsion;
  ex->link      = net->material.link;
  PetscCheck(ex->link.law == FN_LINK_LINEAR, PETSC_COMM_SELF, PETSC_ERR_SUP,
             "-link_law bilinear: the LAMMPS export supports only linear links; a bilinear spring (k1 = %.6g N/m, k2 = %.6g N/m above strain %.6g) is not a harmonic bond, and Debian's LAMMPS has no bond style for it", (double)ex->link.k1,
             (double)ex->link.k2, (double)ex->link.strain1);
  PetscCheck(ex->repulsion.form != FN_REPULSION_WCA_C2, PETSC_COMM_SELF, PETSC_ERR_SUP, "-repulsion wca_c2: the LAMMPS export supports wca and cut, which are LAMMPS's lj/cut (shifted or not); wca_c2 has no pair style there");
  ex->cutoff = FNRepulsionRange(&ex->repulsion);
  PetscCheck(net->n_nodes > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "The network has %" PetscInt_FMT " nodes: nothing to export", net->n_nodes);

  /* Grips: the loading scripts need both (FNNetworkGaugeLength checks). */
  PetscCall(FNNetworkGaugeLength(net, &ex->L0));
  for (PetscInt n = 0; n < net->n_nodes; n++)
    if (net->grip[n] == FN_GRIP_FIXED) top_of_fixed = PetscMax(top_of_fixed, net->x[3 * n + 1]);
  ex->y_fixed = top_of_fixed;

  /* Segment rest-length classes: one bond type per distinct value. */
  PetscCall(PetscMalloc1(PetscMax(net->n_segments, 1), &rest));
  PetscCall(PetscMalloc1(PetscMax(net->n_segments, 1), &ex->segment_type));
  for (PetscInt s = 0; s < net->n_segments; s++) rest[s] = net->segment_rest[s];
  qsort(rest, (size_t)net->n_segments, sizeof(PetscReal), CompareReal);
  for (PetscInt s = 0; s < net->n_segments; s++)
    if (s == 0 || rest[s] != rest[ex->n_classes - 1]) rest[ex->n_classes++] = rest[s];
  ex->class_rest = rest;
  for (PetscInt s = 0; s < net->n_segments; s++) {
    PetscInt lo = 0, hi = ex->n_classes - 1;
    while (lo < hi) {
      const PetscInt mid = (lo + hi) / 2;
      if (rest[mid] < net->segment_rest[s])
        lo = mid + 1;
      else
        hi = mid;
    }
    ex->segment_type[s] = lo;
  }

  /* A box around all nodes (they may lie outside the network's box once
     displaced); the scripts shrink-wrap it anyway. */
  for (PetscInt k = 0; k < 3; k++) {
    ex->lo[k] = PetscMin(0, net->box[k]);
    ex->hi[k] = PetscMax(0, net->box[k]);
  }
  for (PetscInt n = 0; n < net->n_nodes; n++)
    for (PetscInt k = 0; k < 3; k++) {
      ex->lo[k] = PetscMin(ex->lo[k], net->x[3 * n + k]);
      ex->hi[k] = PetscMax(ex->hi[k], net->x[3 * n + k]);
    }
  for (PetscInt k = 0; k < 3; k++) {
    const PetscReal pad = 0.05 * (ex->hi[k] - ex->lo[k]) + 1.0;
    ex->lo[k] -= pad;
    ex->hi[k] += pad;
  }

  /* Ghost cutoff: every bond and every angle (two segments) must reach its
     partners across processor boundaries, with room to stretch by half. */
  for (PetscInt s = 0; s < net->n_segments; s++) longest = PetscMax(longest, 2 * PetscMax(net->segment_rest[s], Distance(net->x, net->segment[2 * s], net->segment[2 * s + 1])));
  for (PetscInt l = 0; l < FN_LINK_SPRINGS * net->n_links; l++) longest = PetscMax(longest, PetscMax(net->link_rest[l], Distance(net->x, net->link_spring[2 * l], net->link_spring[2 * l + 1])));
  ex->comm_cutoff = PetscMax(1.5 * longest, ex->cutoff) + NEIGHBOUR_SKIN;

  /* Node mass for the dynamics: ω_max² ≤ max over nodes of the Gershgorin row
     sum of the stiffness matrix (Σ 2k over a node's springs, the straight-state
     bending Hessian) plus one repulsive contact compressed to r = σ,
     2 φ''(σ) = 2·456 ε/σ². M = k_max (Δt / (ω_max Δt))². */
  PetscCall(PetscCalloc1(net->n_nodes, &k_node));
  for (PetscInt s = 0; s < net->n_segments; s++)
    for (PetscInt side = 0; side < 2; side++) k_node[net->segment[2 * s + side]] += 2 * ex->stiffness.k_stretch;
  for (PetscInt l = 0; l < FN_LINK_SPRINGS * net->n_links; l++)
    for (PetscInt side = 0; side < 2; side++) k_node[net->link_spring[2 * l + side]] += 2 * ex->link.k1;
  for (PetscInt b = 0; b < net->n_bends; b++) {
    const PetscInt *t  = &net->bend[3 * b];
    const PetscReal c0 = 1 / Distance(net->x, t[0], t[1]), c2 = 1 / Distance(net->x, t[1], t[2]), sum = 2 * (c0 + c2);

    k_node[t[0]] += ex->stiffness.k_bend * c0 * sum;
    k_node[t[1]] += ex->stiffness.k_bend * (c0 + c2) * sum;
    k_node[t[2]] += ex->stiffness.k_bend * c2 * sum;
  }
  for (PetscInt n = 0; n < net->n_nodes; n++) ex->k_bonded = PetscMax(ex->k_bonded, k_node[n]);
  PetscCall(PetscFree(k_node));
  ex->k_contact = 2 * 456 * ex->repulsion.epsilon / PetscSqr(ex->repulsion.sigma);
  {
    /* rounded up to two significant digits */
    const PetscReal mass = (ex->k_bonded + ex->k_contact) * PetscSqr(PAPER_TIME_STEP / OMEGA_TIME_STEP);
    const PetscReal unit = PetscPowReal(10.0, PetscFloorReal(PetscLog10Real(mass)) - 1);

    ex->mass = PetscCeilReal(mass / unit) * unit;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ExportDestroy(Export *ex)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(ex->class_rest));
  PetscCall(PetscFree(ex->segment_type));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteData(FILE *fp, const void *ctx)
{
  const Export   *ex           = (const Export *)ctx;
  const FNNetwork net          = ex->net;
  const PetscInt  n_bonds      = net->n_segments + FN_LINK_SPRINGS * net->n_links;
  const PetscInt  n_bond_types = ex->n_classes + FN_LINK_SPRINGS * net->n_links;
  const char      axis[3]      = {'x', 'y', 'z'};
  PetscInt        id;

  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "LAMMPS data file from fibrilnet (units lj: um, pJ, uN, s, kg; bond types 1-%" PetscInt_FMT " segment rest lengths, then one per link spring)\n\n", ex->n_classes));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " atoms\n%" PetscInt_FMT " bonds\n%" PetscInt_FMT " angles\n\n", net->n_nodes, n_bonds, net->n_bends));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "3 atom types\n%" PetscInt_FMT " bond types\n1 angle types\n\n", n_bond_types));
  for (PetscInt k = 0; k < 3; k++) PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%.17g %.17g %clo %chi\n", (double)ex->lo[k], (double)ex->hi[k], axis[k], axis[k]));
  /* The masses matter only for in.dynamics, which sets them again. */
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "\nMasses\n\n"));
  for (PetscInt t = 1; t <= 3; t++) PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " %.17g\n", t, (double)ex->mass));
  if (n_bond_types > 0) {
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "\nBond Coeffs # harmonic\n\n"));
    for (PetscInt c = 0; c < ex->n_classes; c++) PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " %.17g %.17g\n", c + 1, (double)(0.5 * ex->stiffness.k_stretch), (double)ex->class_rest[c]));
    for (PetscInt l = 0; l < FN_LINK_SPRINGS * net->n_links; l++) PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " %.17g %.17g\n", ex->n_classes + l + 1, (double)(0.5 * ex->link.k1), (double)net->link_rest[l]));
  }
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "\nAngle Coeffs # cosine\n\n1 %.17g\n", (double)ex->stiffness.k_bend));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "\nAtoms # molecular\n\n"));
  for (PetscInt n = 0; n < net->n_nodes; n++) {
    PetscCheck(net->grip[n] >= FN_GRIP_FREE && net->grip[n] <= FN_GRIP_MOVING, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "Node %" PetscInt_FMT " has grip %" PetscInt_FMT ": expected 0, 1 or 2", n, net->grip[n]);
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT " %.17g %.17g %.17g\n", n + 1, net->fibril[n] + 1, net->grip[n] + 1, (double)net->x[3 * n], (double)net->x[3 * n + 1], (double)net->x[3 * n + 2]));
  }
  if (n_bonds > 0) {
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "\nBonds\n\n"));
    id = 1;
    for (PetscInt s = 0; s < net->n_segments; s++, id++)
      PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT "\n", id, ex->segment_type[s] + 1, net->segment[2 * s] + 1, net->segment[2 * s + 1] + 1));
    for (PetscInt l = 0; l < FN_LINK_SPRINGS * net->n_links; l++, id++)
      PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT "\n", id, ex->n_classes + l + 1, net->link_spring[2 * l] + 1, net->link_spring[2 * l + 1] + 1));
  }
  if (net->n_bends > 0) {
    PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "\nAngles\n\n"));
    for (PetscInt b = 0; b < net->n_bends; b++)
      PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "%" PetscInt_FMT " 1 %" PetscInt_FMT " %" PetscInt_FMT " %" PetscInt_FMT "\n", b + 1, net->bend[3 * b] + 1, net->bend[3 * b + 1] + 1, net->bend[3 * b + 2] + 1));
  }
  PetscFunctionReturn(0);
}

/* The model, shared by all three scripts: reads network.data and sets the
   force field and the neighbour lists. */
static PetscErrorCode WriteModel(FILE *fp, const Export *ex)
{
  const PetscBool wca = ex->repulsion.form == FN_REPULSION_WCA ? PETSC_TRUE : PETSC_FALSE;

  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "# units lj relabels the model's units: length um, energy pJ, force uN;\n"
                         "# hence time s, mass kg, velocity um/s, damping kg/s, stress uN/um^2 = MPa.\n"
                         "units           lj\n"
                         "atom_style      molecular\n"
                         "boundary        s s s\n"
                         "bond_style      harmonic\n"
                         "angle_style     cosine\n"
                         "# repulsion between nodes of different fibrils only; cross-linked nodes repel too\n"
                         "special_bonds   lj/coul 1 1 1\n"
                         "read_data       network.data\n"));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "# purely repulsive Lennard-Jones, %s form: epsilon %.17g pJ, sigma %.17g um\n", wca ? "WCA (cut at 2^(1/6) sigma, shifted by epsilon)" : "the paper's cut (at sigma, unshifted)",
                         (double)ex->repulsion.epsilon, (double)ex->repulsion.sigma));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "pair_style      lj/cut %.17g\n", (double)ex->cutoff));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "pair_coeff      * * %.17g %.17g\n", (double)ex->repulsion.epsilon, (double)ex->repulsion.sigma));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "pair_modify     shift %s\n", wca ? "yes" : "no"));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "# skin: the lj default (0.3) is far too large for this cutoff\n"
                         "neighbor        %.17g bin\n"
                         "neigh_modify    delay 0 every 1 check yes exclude molecule/intra all\n"
                         "# ghost atoms must reach every bond partner (link springs are long) on several ranks\n"
                         "comm_modify     cutoff %.17g\n"
                         "group           free type 1\n"
                         "group           fixed type 2\n"
                         "group           moving type 3\n",
                         (double)NEIGHBOUR_SKIN, (double)ex->comm_cutoff));
  PetscFunctionReturn(0);
}

/* Prints "lammps <name> <value> <unit>" with 17 significant digits. */
static PetscErrorCode WriteReport(FILE *fp, const char name[], const char value[], const char unit[])
{
  PetscFunctionBeginUser;
  PetscCall(
      PetscFPrintf(PETSC_COMM_SELF, fp, "variable        report_%s equal %s\nvariable        report_%s_f format report_%s %%.17g\nprint           \"lammps %s ${report_%s_f}%s%s\"\n", name, value, name, name, name, name, unit[0] ? " " : "", unit));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteEnergy(FILE *fp, const void *ctx)
{
  const Export *ex = (const Export *)ctx;

  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "# fibrilnet: the energy of the network as written, to compare with\n"
                         "# `fibrilnet energy`: ebond = stretch + link, eangle = bend, evdwl = repulsion.\n"
                         "# Prints lines \"lammps <name> <value> <unit>\".\n"));
  PetscCall(WriteModel(fp, ex));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "thermo_style    custom step pe ebond eangle evdwl fnorm\nthermo_modify   norm no format float %%.17g\nrun             0\n"));
  PetscCall(WriteReport(fp, "pe", "pe", "pJ"));
  PetscCall(WriteReport(fp, "ebond", "ebond", "pJ"));
  PetscCall(WriteReport(fp, "eangle", "eangle", "pJ"));
  PetscCall(WriteReport(fp, "evdwl", "evdwl", "pJ"));
  PetscCall(WriteReport(fp, "fnorm", "fnorm", "uN"));
  PetscFunctionReturn(0);
}

/* The affine map every script's loading starts from: y += ε clamp(y - y_f, 0, L0),
   which leaves the fixed grip in place and moves the moving grip by ε L0. */
static PetscErrorCode WriteMinimize(FILE *fp, const void *ctx)
{
  const Export   *ex  = (const Export *)ctx;
  const FNNetwork net = ex->net;

  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "# fibrilnet: quasi-static comparison at one strain. Every node is displaced\n"
                         "# affinely along y relative to the fixed grip (the grip nodes rigidly), both\n"
                         "# grips are held, and the energy is minimised over the free nodes.\n"
                         "# Variables (lmp -var NAME VALUE): strain, min_style (cg, fire, hftn, sd, ...),\n"
                         "# etol, ftol (uN), maxiter, maxeval, dmax (um, largest step of a line search).\n"
                         "# Prints lines \"lammps <name> <value> <unit>\"; stress = force the moving grip\n"
                         "# exerts along y / (Lx Lz).\n"));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "variable        strain index 0.01\n"
                         "variable        min_style index cg\n"
                         "variable        etol index 0.0\n"
                         "variable        ftol index 1e-8\n"
                         "variable        maxiter index 10000\n"
                         "variable        maxeval index 100000\n"
                         "variable        dmax index 0.01\n"));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "# top of the fixed grip (um), gauge length L0 (um), box section Lx Lz (um^2)\nvariable        y_fixed equal %.17g\nvariable        L0 equal %.17g\nvariable        section equal %.17g\n",
                         (double)ex->y_fixed, (double)ex->L0, (double)(net->box[0] * net->box[2])));
  PetscCall(WriteModel(fp, ex));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "variable        dy atom ${strain}*((y>v_y_fixed)*(y<v_y_fixed+v_L0)*(y-v_y_fixed)+(y>=v_y_fixed+v_L0)*v_L0)\n"
                         "displace_atoms  all move 0 v_dy 0 units box\n"
                         "# grips held; f_hold_moving[2] is the y-force on the moving grip before it is zeroed\n"
                         "fix             hold_fixed fixed setforce 0 0 0\n"
                         "fix             hold_moving moving setforce 0 0 0\n"
                         "variable        stress equal -f_hold_moving[2]/v_section\n"
                         "thermo_style    custom step pe ebond eangle evdwl fnorm v_stress\n"
                         "thermo_modify   norm no format float %%.17g\n"
                         "thermo          100\n"
                         "# fire and quickmin integrate: with lj units' default time step the network blows apart\n"
                         "timestep        %.17g\n"
                         "min_style       ${min_style}\n"
                         "min_modify      dmax ${dmax}\n"
                         "minimize        ${etol} ${ftol} ${maxiter} ${maxeval}\n",
                         (double)PAPER_TIME_STEP));
  PetscCall(WriteReport(fp, "strain", "v_strain", ""));
  PetscCall(WriteReport(fp, "pe", "pe", "pJ"));
  PetscCall(WriteReport(fp, "fnorm", "fnorm", "uN"));
  PetscCall(WriteReport(fp, "stress", "v_stress", "MPa"));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteDynamics(FILE *fp, const void *ctx)
{
  const Export   *ex           = (const Export *)ctx;
  const FNNetwork net          = ex->net;
  const PetscReal period_paper = 2 * PETSC_PI * PetscSqrtReal(PAPER_MASS / ex->stiffness.k_stretch);
  const PetscReal omega_dt     = PAPER_TIME_STEP * PetscSqrtReal((ex->k_bonded + ex->k_contact) / ex->mass);

  PetscFunctionBeginUser;
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "# fibrilnet: the paper's damped-dynamics protocol. Free nodes follow Newton's\n"
                         "# equations with a drag F = -gamma v (fix viscous); the fixed grip is held; the\n"
                         "# moving grip moves along y at constant velocity strain_rate * L0.\n"
                         "#\n"
                         "# Node mass: the paper's M = %g kg with time step %g s cannot be integrated:\n"
                         "# a segment's stretching period 2 pi sqrt(M/k_f) is %.3g s for k_f = %.4g N/m.\n"
                         "# This script keeps the paper's time step, strain rate and gamma, and raises the\n"
                         "# mass to M = k_max dt^2 / (omega_max dt)^2 with omega_max dt = %.3g, half of\n"
                         "# velocity Verlet's stability limit of 2. k_max = %.4g N/m bounds the stiffness seen by one\n"
                         "# node: the largest Gershgorin row sum over nodes of the stretch, link and\n"
                         "# bending stiffness (%.4g N/m) plus one repulsive contact compressed to r = sigma,\n"
                         "# 2 phi''(sigma) = %.4g N/m. That gives M = %.3g kg (omega_max dt = %.3g).\n"
                         "# A smaller mass keeps inertia smaller but risks blowing up at contacts.\n"
                         "# With this mass the damping time M/gamma (%.3g s) is far longer than the\n"
                         "# run, so waves started by the grip ring on; raise gamma (-var gamma) to damp\n"
                         "# them, at the cost of a drag stress of order gamma * strain_rate * Ly^2 * n / V.\n"
                         "#\n"
                         "# Variables (lmp -var NAME VALUE): mass (kg), dt (s), gamma (kg/s), strain_rate\n"
                         "# (1/s), strain_max, steps (default: to strain_max), every (thermo and curve\n"
                         "# output interval). Writes curve.csv (strain,stress in MPa; stress = force the\n"
                         "# moving grip exerts along y / (Lx Lz)), prints \"lammps <name> <value> <unit>\".\n",
                         (double)PAPER_MASS, (double)PAPER_TIME_STEP, (double)period_paper, (double)ex->stiffness.k_stretch, (double)OMEGA_TIME_STEP, (double)(ex->k_bonded + ex->k_contact), (double)ex->k_bonded, (double)ex->k_contact,
                         (double)ex->mass, (double)omega_dt, (double)(ex->mass / PAPER_GAMMA)));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "variable        mass index %.17g\n"
                         "variable        dt index %.17g\n"
                         "variable        gamma index %.17g\n"
                         "variable        strain_rate index %.17g\n"
                         "variable        strain_max index 0.1\n"
                         "variable        every index 1000\n",
                         (double)ex->mass, (double)PAPER_TIME_STEP, (double)PAPER_GAMMA, (double)PAPER_STRAIN_RATE));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "# gauge length L0 (um), box section Lx Lz (um^2)\nvariable        L0 equal %.17g\nvariable        section equal %.17g\n", (double)ex->L0, (double)(net->box[0] * net->box[2])));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp, "variable        steps_to_max equal round(v_strain_max/(v_strain_rate*v_dt))\nvariable        steps index ${steps_to_max}\n"));
  PetscCall(WriteModel(fp, ex));
  PetscCall(PetscFPrintf(PETSC_COMM_SELF, fp,
                         "mass            * ${mass}\n"
                         "timestep        ${dt}\n"
                         "variable        grip_velocity equal v_strain_rate*v_L0\n"
                         "velocity        all set 0 0 0\n"
                         "fix             integrate free nve\n"
                         "fix             drag free viscous ${gamma}\n"
                         "fix             pull moving move linear 0 ${grip_velocity} 0\n"
                         "compute         grip_force moving reduce sum fy\n"
                         "variable        strain equal v_strain_rate*time\n"
                         "variable        stress equal -c_grip_force/v_section\n"
                         "variable        strain_f format strain %%.17g\n"
                         "variable        stress_f format stress %%.17g\n"
                         "fix             curve all print ${every} \"${strain_f},${stress_f}\" file curve.csv screen no title \"strain,stress\"\n"
                         "thermo_style    custom step time v_strain v_stress pe ke fnorm\n"
                         "thermo_modify   norm no format float %%.17g\n"
                         "thermo          ${every}\n"
                         "run             ${steps}\n"));
  PetscCall(WriteReport(fp, "strain", "v_strain", ""));
  PetscCall(WriteReport(fp, "stress", "v_stress", "MPa"));
  PetscCall(WriteReport(fp, "pe", "pe", "pJ"));
  PetscCall(WriteReport(fp, "ke", "ke", "pJ"));
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkExportLammps(FNNetwork net, const char dir[])
{
  const char *const  name[]   = {"network.data", "in.energy", "in.minimize", "in.dynamics"};
  const FNFileWriter writer[] = {WriteData, WriteEnergy, WriteMinimize, WriteDynamics};
  const PetscInt     n_files  = 4;
  char               temporary[4][PETSC_MAX_PATH_LEN], path[PETSC_MAX_PATH_LEN];
  Export             ex;
  PetscErrorCode     ierr = 0;
  PetscInt           written;

  PetscFunctionBeginUser;
  PetscCall(ExportSetUp(net, &ex));
  PetscCall(FNMakeDirectory(dir));
  /* All files go to temporary names first and are renamed only once all are
     complete, so that a failure leaves neither a half-written file nor a
     data file beside scripts of another export. */
  for (PetscInt f = 0; f < n_files; f++) PetscCall(PetscSNPrintf(temporary[f], sizeof(temporary[f]), "%s/.%s.tmp.%d", dir, name[f], (int)getpid()));
  for (written = 0; written < n_files; written++) {
    ierr = FNFileWriteTemporary(temporary[written], writer[written], &ex);
    if (ierr) break;
  }
  if (ierr) {
    for (PetscInt f = 0; f < written; f++) (void)remove(temporary[f]);
    PetscCall(ierr);
  }
  for (PetscInt f = 0; f < n_files; f++) {
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", dir, name[f]));
    if (rename(temporary[f], path) != 0) {
      const int error = errno;
      for (PetscInt g = f; g < n_files; g++) (void)remove(temporary[g]);
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s: %s", temporary[f], path, strerror(error));
    }
  }
  PetscCall(ExportDestroy(&ex));
  PetscFunctionReturn(0);
}
