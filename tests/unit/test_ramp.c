/* The strain ramp against analytic answers (a chain, two parallel fibrils,
   the condensed stiffness of the grips at small strain, Euler buckling), and
   its robustness: loading then unloading returns to the start, a floating
   fibril (singular Hessian), stiff links (k_l = 1330 N/m). */
#include "fibrilnet.h"
#include <slepcsys.h>
#include "check.h"
#include "fixtures.h"
#include <petscblaslapack.h>

/* A chain in series: every segment takes the strain, F = k_f ε a; n parallel chains carry n F. */
static PetscErrorCode CheckChains(const char *label, PetscInt n_chains, PetscBool last_floats)
{
  const char *const options[] = {"-strain_max", "0.02", "-strain_step", "0.005", NULL};
  const PetscInt    S = 20, loaded = last_floats ? n_chains - 1 : n_chains;
  const PetscReal   k_f = PETSC_PI * 1e4 * 0.075 * 0.075 / (4 * 0.15), a = 0.15;
  FNNetwork         net;
  Record            rec = {0};
  PetscBool         completed;
  PetscReal         worst_stress = 0, worst_energy = 0;
  char              name[128];

  PetscFunctionBeginUser;
  PetscCall(SetOptions(options));
  PetscCall(BuildChains(n_chains, S, last_floats, 0, &net));
  PetscCall(RunRamp(net, &rec, &completed));
  for (PetscInt r = 1; r < rec.n; r++) {
    const PetscReal e = rec.row[r].strain, force = loaded * k_f * e * a, energy = loaded * S * 0.5 * k_f * PetscSqr(e * a);
    worst_stress = PetscMax(worst_stress, PetscAbsReal(rec.row[r].stress * net->box[0] * net->box[2] / force - 1));
    worst_energy = PetscMax(worst_energy, PetscAbsReal(rec.row[r].energy / energy - 1));
  }
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_completes", label));
  CheckReport((PetscBool)(completed && rec.n == 5 && !rec.nan_seen), name, "completed %d, %" PetscInt_FMT " rows", (int)completed, rec.n);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_stress_analytic", label));
  CheckReport((PetscBool)(rec.n > 1 && worst_stress < 1e-6), name, "largest relative stress error %g", (double)worst_stress);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_energy_analytic", label));
  CheckReport((PetscBool)(rec.n > 1 && worst_energy < 1e-6), name, "largest relative energy error %g", (double)worst_energy);
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* At small strain σ/ε equals the condensed stiffness of the moving grip,
   K_MM − K_MF K_FF⁻¹ K_FM, from the Hessian at rest (dense, by LAPACK). */
static PetscErrorCode CheckSmallStrainModulus(void)
{
  const char *const options[] = {"-strain_max", "1e-5", "-strain_step", "1e-5", NULL};
  FNNetwork         net       = NULL;
  FNEnergy          energy;
  Mat               H;
  Record            rec = {0};
  PetscBool         completed;
  PetscInt          n, *kind, n_free = 0;
  PetscReal        *A, *b, L0, predicted = 0, measured;
  PetscBLASInt      nf, one = 1, *pivots, info;

  PetscFunctionBeginUser;
  PetscCall(GenerateSmall(NULL, NULL, &net));
  PetscCall(FNNetworkGaugeLength(net, &L0));
  /* Full Hessian at rest (nothing prescribed). */
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(FNEnergyHessian(energy, net->x, &H));
  PetscCall(MatGetSize(H, &n, NULL));
  PetscCall(PetscMalloc4(n * n, &A, n, &b, n, &kind, n, &pivots));
  /* Free unknowns F get indices 0..n_free-1; b = −K_FM Δ for a unit grip displacement along y. */
  for (PetscInt i = 0; i < n; i++) kind[i] = net->grip[i / 3] == FN_GRIP_FREE ? n_free++ : -1;
  PetscCall(PetscArrayzero(A, n * n));
  PetscCall(PetscArrayzero(b, n));
  for (PetscInt r = 0; r < n; r++) {
    const PetscInt    *cols;
    const PetscScalar *vals;
    PetscInt           nc;
    PetscCall(MatGetRow(H, r, &nc, &cols, &vals));
    for (PetscInt k = 0; k < nc; k++) {
      const PetscInt  c          = cols[k];
      const PetscBool c_moving_y = (PetscBool)(net->grip[c / 3] == FN_GRIP_MOVING && c % 3 == 1);
      if (kind[r] >= 0 && kind[c] >= 0) A[kind[c] * n_free + kind[r]] = vals[k];
      if (kind[r] >= 0 && c_moving_y) b[kind[r]] -= vals[k];
      if (net->grip[r / 3] == FN_GRIP_MOVING && r % 3 == 1 && c_moving_y) predicted += vals[k]; /* K_MM */
    }
    PetscCall(MatRestoreRow(H, r, &nc, &cols, &vals));
  }
  nf = (PetscBLASInt)n_free;
  PetscCallBLAS("LAPACKgesv", LAPACKgesv_(&nf, &one, A, &nf, pivots, b, &nf, &info));
  PetscCheck(!info, PETSC_COMM_SELF, PETSC_ERR_LIB, "gesv failed: %d", (int)info);
  /* + K_MF δu_F, with δu_F = b now. */
  for (PetscInt r = 0; r < n; r++) {
    const PetscInt    *cols;
    const PetscScalar *vals;
    PetscInt           nc;
    if (!(net->grip[r / 3] == FN_GRIP_MOVING && r % 3 == 1)) continue;
    PetscCall(MatGetRow(H, r, &nc, &cols, &vals));
    for (PetscInt k = 0; k < nc; k++)
      if (kind[cols[k]] >= 0) predicted += vals[k] * b[kind[cols[k]]];
    PetscCall(MatRestoreRow(H, r, &nc, &cols, &vals));
  }
  predicted *= L0 / (net->box[0] * net->box[2]); /* dσ/dε, MPa */
  PetscCall(FNEnergyDestroy(&energy));
  PetscCall(PetscFree4(A, b, kind, pivots));

  PetscCall(SetOptions(options));
  PetscCall(RunRamp(net, &rec, &completed));
  measured = rec.n > 1 ? rec.row[1].stress / rec.row[1].strain : 0;
  CheckReport((PetscBool)(completed && predicted > 0 && PetscAbsReal(measured / predicted - 1) < 1e-3), "small_strain_modulus_equals_condensed_stiffness", "sigma/eps %g MPa from the ramp, %g from the condensed Hessian", (double)measured,
              (double)predicted);
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* Loading to 2 % and back returns every node to where it started. */
static PetscErrorCode CheckLoadUnload(const char *label, const char *option, const char *value)
{
  const char *const options[] = {"-strain_path", "0.02,0", "-strain_step", "0.005", NULL};
  FNNetwork         net       = NULL;
  Record            rec       = {0};
  PetscBool         completed;
  PetscReal         peak = 0, drift = 0;
  char              name[128];

  PetscFunctionBeginUser;
  PetscCall(GenerateSmall(option, value, &net));
  PetscCall(SetOptions(options));
  if (option) PetscCall(PetscOptionsSetValue(NULL, option, value));
  rec.n_nodes = net->n_nodes;
  PetscCall(PetscMalloc1(3 * net->n_nodes, &rec.x_last));
  PetscCall(RunRamp(net, &rec, &completed));
  for (PetscInt r = 0; r < rec.n; r++) peak = PetscMax(peak, PetscAbsReal(rec.row[r].stress));
  for (PetscInt i = 0; i < 3 * net->n_nodes; i++) drift = PetscMax(drift, PetscAbsReal(rec.x_last[i] - net->x[i]));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_completes_without_nan", label));
  CheckReport((PetscBool)(completed && !rec.nan_seen && rec.n == 9), name, "completed %d, %" PetscInt_FMT " rows, NaN %d", (int)completed, rec.n, (int)rec.nan_seen);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_unloading_returns_to_start", label));
  CheckReport((PetscBool)(rec.n == 9 && peak > 0 && drift < 1e-6 && PetscAbsReal(rec.row[rec.n - 1].stress) < 1e-6 * peak), name, "largest node drift %g um, final stress %g MPa (peak %g)", (double)drift, (double)rec.row[rec.n - 1].stress,
              (double)peak);
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_loading_matches_unloading", label));
  CheckReport((PetscBool)(rec.n == 9 && PetscAbsReal(rec.row[2].stress - rec.row[6].stress) < 1e-6 * peak), name, "stress at 1 %% strain %g loading, %g unloading", (double)rec.row[2].stress, (double)rec.row[6].stress);
  {
    /* Every state is a minimum: its lowest curvature, found by the check
       (not left at 0, as when unchecked), is not negative. */
    PetscReal lowest  = PETSC_MAX_REAL;
    PetscBool checked = PETSC_TRUE;
    for (PetscInt r = 1; r < rec.n; r++) {
      lowest  = PetscMin(lowest, rec.row[r].lowest_curvature);
      checked = (PetscBool)(checked && rec.row[r].lowest_curvature != 0);
    }
    PetscCall(PetscSNPrintf(name, sizeof(name), "%s_every_state_a_minimum", label));
    CheckReport((PetscBool)(rec.n == 9 && checked && lowest >= -1e-8 && rec.summary.saddles_kept == 0), name, "lowest curvature %g N/m over the ramp, every row checked %d, saddles kept %" PetscInt_FMT, (double)lowest, (int)checked,
                rec.summary.saddles_kept);
  }
  PetscCall(PetscFree(rec.x_last));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* A pinned chain with a small imperfection, compressed past its Euler load
   π²EI/L² (EI = K a for the discrete bending energy), buckles: the
   compressive force levels off at the Euler load and the bending energy rises. */
static PetscErrorCode CheckBuckling(void)
{
  const char *const options[] = {"-strain_max", "-0.01", "-strain_step", "0.0025", NULL};
  const PetscInt    S         = 20;
  const PetscReal   K = 3 * PETSC_PI * 1e4 * PetscPowReal(0.075, 4) / (64 * 0.15), L = S * 0.15, euler = PETSC_PI * PETSC_PI * K * 0.15 / (L * L);
  FNNetwork         net;
  Record            rec = {0};
  PetscBool         completed;
  PetscReal         force, bend;

  PetscFunctionBeginUser;
  PetscCall(SetOptions(options));
  PetscCall(BuildChains(1, S, PETSC_FALSE, 1e-3, &net));
  PetscCall(RunRamp(net, &rec, &completed));
  force = rec.n ? -rec.row[rec.n - 1].stress * net->box[0] * net->box[2] : 0;
  bend  = rec.n ? rec.row[rec.n - 1].term_energy[1] : 0;
  CheckReport((PetscBool)(completed && !rec.nan_seen), "buckling_chain_converges", "completed %d", (int)completed);
  CheckReport((PetscBool)(PetscAbsReal(force / euler - 1) < 0.05 && bend > 0), "buckling_chain_force_at_euler_load", "compressive force %g uN, Euler load %g uN, bending energy %g pJ", (double)force, (double)euler, (double)bend);
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* The same chain exactly straight: compressed past its Euler load the
   straight state is a saddle (the compression has no transverse component,
   so Newton alone never leaves it). The stability check finds its negative
   curvature and the ramp ends buckled, to one side or the other, at the
   Euler load; without the check it stays straight, far above it. */
static PetscErrorCode CheckBucklingFromStraight(PetscBool check)
{
  const char *const options[] = {"-strain_max", "-0.01", "-strain_step", "0.0025", "-ramp_stability", check ? "true" : "false", NULL};
  const PetscInt    S         = 20;
  const PetscReal   K = 3 * PETSC_PI * 1e4 * PetscPowReal(0.075, 4) / (64 * 0.15), L = S * 0.15, euler = PETSC_PI * PETSC_PI * K * 0.15 / (L * L);
  FNNetwork         net;
  Record            rec = {0};
  PetscBool         completed;
  PetscReal         force, deflection = 0, lowest = PETSC_MAX_REAL;

  PetscFunctionBeginUser;
  PetscCall(SetOptions(options));
  PetscCall(BuildChains(1, S, PETSC_FALSE, 0, &net));
  rec.n_nodes = net->n_nodes;
  PetscCall(PetscMalloc1(3 * net->n_nodes, &rec.x_last));
  PetscCall(RunRamp(net, &rec, &completed));
  force = rec.n ? -rec.row[rec.n - 1].stress * net->box[0] * net->box[2] : 0;
  for (PetscInt n = 0; n < net->n_nodes; n++) deflection = PetscMax(deflection, PetscSqrtReal(PetscSqr(rec.x_last[3 * n] - net->x[3 * n]) + PetscSqr(rec.x_last[3 * n + 2] - net->x[3 * n + 2])));
  for (PetscInt r = 1; r < rec.n; r++) lowest = PetscMin(lowest, rec.row[r].lowest_curvature);
  if (check) {
    CheckReport((PetscBool)(completed && !rec.nan_seen && rec.summary.saddles_left > 0), "straight_strut_leaves_its_saddle", "completed %d, saddles left %" PetscInt_FMT, (int)completed, rec.summary.saddles_left);
    CheckReport((PetscBool)(deflection > 0.05 && PetscAbsReal(force / euler - 1) < 0.05), "straight_strut_ends_buckled_at_euler_load", "largest transverse deflection %g um, compressive force %g uN, Euler load %g uN", (double)deflection,
                (double)force, (double)euler);
    CheckReport((PetscBool)(lowest >= -1e-8 && rec.summary.saddles_kept == 0), "straight_strut_states_are_minima", "lowest curvature %g N/m, saddles kept %" PetscInt_FMT, (double)lowest, rec.summary.saddles_kept);
  } else
    CheckReport((PetscBool)(completed && deflection < 1e-9 && force > 1.5 * euler), "straight_strut_without_check_stays_on_its_saddle", "largest transverse deflection %g um, compressive force %g uN (Euler load %g uN)", (double)deflection,
                (double)force, (double)euler);
  PetscCall(PetscFree(rec.x_last));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* The lagging rule by hand: a build counted as 40 CG iterations is kept
   while each solve costs no more than the average so far, the build
   included (40 + 10 over 1 solve, then 60 over 2, ...), and retired by the
   first solve above it; a failed solve retires it at once; with fixed_its
   the fixed rule applies instead. */
static void CheckLagRule(void)
{
  FNLag     lag = {.cost = 40};
  PetscBool kept_fresh, retired_slow, retired_failed, fixed_rule;

  FNLagBuilt(&lag);
  FNLagSolveDone(&lag, 10, PETSC_FALSE); /* average (40 + 10) / 1 = 50 */
  FNLagSolveDone(&lag, 12, PETSC_FALSE); /* (40 + 22) / 2 = 31 */
  FNLagSolveDone(&lag, 25, PETSC_FALSE); /* (40 + 47) / 3 = 29 */
  kept_fresh = (PetscBool)!lag.due;
  FNLagSolveDone(&lag, 30, PETSC_FALSE); /* (40 + 77) / 4 = 29.25 < 30 */
  retired_slow = lag.due;
  FNLagBuilt(&lag);
  FNLagSolveDone(&lag, 1, PETSC_TRUE);
  retired_failed = lag.due;
  lag.fixed_its  = 20;
  FNLagBuilt(&lag);
  FNLagSolveDone(&lag, 20, PETSC_FALSE);
  fixed_rule = (PetscBool)!lag.due;
  FNLagSolveDone(&lag, 21, PETSC_FALSE);
  fixed_rule = (PetscBool)(fixed_rule && lag.due && lag.solves_since == 2 && lag.its_since == 41);
  CheckReport((PetscBool)(kept_fresh && retired_slow && retired_failed && fixed_rule), "lag_rule_by_hand", "kept while fresh %d, retired when slow %d, after a failure %d, fixed rule %d", (int)kept_fresh, (int)retired_slow, (int)retired_failed,
              (int)fixed_rule);
}

int main(int argc, char **argv)
{
  PetscCall(SlepcInitialize(&argc, &argv, NULL, NULL));
  CheckLagRule();
  PetscCall(CheckChains("single_chain", 1, PETSC_FALSE));
  PetscCall(CheckChains("two_parallel_fibrils", 2, PETSC_FALSE));
  PetscCall(CheckChains("chain_beside_floating_fibril", 2, PETSC_TRUE));
  PetscCall(CheckSmallStrainModulus());
  PetscCall(CheckLoadUnload("network", NULL, NULL));
  PetscCall(CheckLoadUnload("stiff_links_1330", "-link_k", "1330"));
  PetscCall(CheckLoadUnload("bilinear_links", "-link_law", "bilinear"));
  PetscCall(CheckBuckling());
  PetscCall(CheckBucklingFromStraight(PETSC_TRUE));
  PetscCall(CheckBucklingFromStraight(PETSC_FALSE));
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(SlepcFinalize());
  return 0;
}
