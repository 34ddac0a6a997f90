/* Fracture against analytic answers (a chain breaks at its threshold, two
   parallel fibrils break in order with the analytic stress drops, equal
   thresholds fail in one avalanche), its robustness (a floating fibril, zero
   and huge thresholds) and its reproducibility on a generated network. */
#include "fibrilnet.h"
#include <slepcsys.h>
#include "check.h"
#include "fixtures.h"

static const PetscInt S = 20; /* segments per chain */

/* Stress of n intact chains at strain e: n k_f e a / (Lx Lz). */
static PetscReal ChainStress(FNNetwork net, PetscInt n, PetscReal e)
{
  const PetscReal a = 0.15, k_f = PETSC_PI * 1e4 * 0.075 * 0.075 / (4 * a);
  return n * k_f * e * a / (net->box[0] * net->box[2]);
}

/* Segment thresholds per chain: chain c's segments get thresholds[c]. */
static PetscErrorCode SetChainThresholds(FNRamp ramp, void *ctx)
{
  const PetscReal *per_chain = (const PetscReal *)ctx;
  FNFracture       fracture;
  PetscReal        t[3 * 20];

  PetscFunctionBeginUser;
  PetscCall(FNRampGetFracture(ramp, &fracture));
  for (PetscInt s = 0; s < 3 * S; s++) t[s] = per_chain[s / S];
  PetscCall(FNFractureSetThresholds(fracture, FN_KIND_SEGMENT, t));
  PetscFunctionReturn(0);
}

/* The row before the first break and the row after it. */
static void FirstBreak(const Record *rec, PetscInt *before, PetscInt *after)
{
  *before = *after = -1;
  for (PetscInt r = 1; r < rec->n; r++)
    if (rec->row[r].broken_segments + rec->row[r].broken_links > 0) {
      *after  = r;
      *before = r - 1;
      return;
    }
}

/* One chain, weakest-first: a single segment breaks, at the threshold strain
   (located to 1e-3 here, tighter than the default, to check the location). */
static PetscErrorCode CheckSingleChain(void)
{
  const char *const options[] = {"-strain_max", "0.05", "-strain_step", "0.004", "-break_fibril_strain", "0.01", "-break_rule", "weakest", "-break_locate_rtol", "1e-3", NULL};
  FNNetwork         net;
  Record            rec = {0};
  PetscBool         completed;
  PetscInt          before, after;

  PetscFunctionBeginUser;
  PetscCall(SetOptions(options));
  PetscCall(BuildChains(1, S, PETSC_FALSE, 0, &net));
  PetscCall(RunRamp(net, &rec, &completed));
  FirstBreak(&rec, &before, &after);
  CheckReport((PetscBool)(completed && rec.summary.failed && !rec.nan_seen && rec.summary.broken_segments == 1), "single_chain_fails_with_one_break", "completed %d, failed %d, %" PetscInt_FMT " segments broken: %s", (int)completed,
              (int)rec.summary.failed, rec.summary.broken_segments, rec.message);
  CheckReport((PetscBool)(rec.summary.peak_strain >= 0.01 && rec.summary.peak_strain <= 0.01 * (1 + 1e-3)), "single_chain_breaks_at_threshold_strain", "peak at strain %.8g, threshold 0.01", (double)rec.summary.peak_strain);
  CheckReport(CheckClose(rec.summary.peak_stress, ChainStress(net, 1, rec.summary.peak_strain), 1e-6, rec.summary.peak_stress), "single_chain_strength_analytic", "sigma_c %g MPa, k_f e a / A = %g", (double)rec.summary.peak_stress,
              (double)ChainStress(net, 1, rec.summary.peak_strain));
  /* The state after the break ends the run far below the failure stress, so
     it is solved only to -break_resolve_rtol (|g| <= 1e-2 g0, g0 at least
     a nominal increment's): zero to about that fraction of the peak. */
  CheckReport((PetscBool)(after > 0 && PetscAbsReal(rec.row[after].stress) < 2e-2 * rec.summary.peak_stress && rec.row[after].strain == rec.row[before].strain), "single_chain_stress_drops_to_zero", "stress after the break %g MPa (peak %g)",
              after > 0 ? (double)rec.row[after].stress : -1.0, (double)rec.summary.peak_stress);
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* Two chains with thresholds 1 % and 2 %: the weaker breaks first, the
   stress drops by one chain's load, then the other breaks. */
static PetscErrorCode CheckTwoChains(void)
{
  const char *const options[]     = {"-strain_max", "0.05", "-strain_step", "0.004", "-break_fibril_strain", "1", "-break_locate_rtol", "1e-3", NULL};
  PetscReal         thresholds[3] = {0.01, 0.02, 0};
  FNNetwork         net;
  Record            rec = {0};
  PetscBool         completed;
  PetscInt          before, after, second = -1;

  PetscFunctionBeginUser;
  PetscCall(SetOptions(options));
  PetscCall(BuildChains(2, S, PETSC_FALSE, 0, &net));
  PetscCall(RunRampPrepared(net, &rec, &completed, SetChainThresholds, thresholds));
  FirstBreak(&rec, &before, &after);
  for (PetscInt r = 1; r < rec.n; r++)
    if (rec.row[r].broken_segments > rec.row[r - 1].broken_segments && rec.row[r - 1].broken_segments > 0) second = r;
  CheckReport((PetscBool)(completed && rec.summary.failed && !rec.nan_seen && rec.summary.broken_segments == 2 * S && rec.summary.avalanches == 2), "two_chains_fail_in_two_avalanches",
              "completed %d, failed %d, %" PetscInt_FMT " segments in %" PetscInt_FMT " avalanches: %s", (int)completed, (int)rec.summary.failed, rec.summary.broken_segments, rec.summary.avalanches, rec.message);
  CheckReport((PetscBool)(after > 0 && rec.row[after].broken_segments == S && rec.row[before].strain >= 0.01 && rec.row[before].strain <= 0.01 * (1 + 1e-3)), "two_chains_weaker_breaks_first_at_its_threshold",
              "first break at strain %g with %" PetscInt_FMT " segments", after > 0 ? (double)rec.row[before].strain : -1.0, after > 0 ? rec.row[after].broken_segments : -1);
  CheckReport((PetscBool)(after > 0 && CheckClose(rec.row[before].stress - rec.row[after].stress, ChainStress(net, 1, rec.row[before].strain), 1e-6, rec.row[before].stress) &&
                          CheckClose(rec.row[before].stress, ChainStress(net, 2, rec.row[before].strain), 1e-6, rec.row[before].stress)),
              "two_chains_stress_drop_analytic", "stress %g -> %g MPa, one chain carries %g", after > 0 ? (double)rec.row[before].stress : -1.0, after > 0 ? (double)rec.row[after].stress : -1.0,
              after > 0 ? (double)ChainStress(net, 1, rec.row[before].strain) : -1.0);
  CheckReport((PetscBool)(second > 0 && rec.row[second - 1].strain >= 0.02 && rec.row[second - 1].strain <= 0.02 * (1 + 1e-3) && PetscAbsReal(rec.row[second].stress) < 2e-2 * rec.summary.peak_stress),
              "two_chains_stronger_breaks_second_at_its_threshold", "second break at strain %g, stress after %g", second > 0 ? (double)rec.row[second - 1].strain : -1.0, second > 0 ? (double)rec.row[second].stress : -1.0);
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* Three chains of equal thresholds: all go in one avalanche at the threshold. */
static PetscErrorCode CheckOneAvalanche(void)
{
  const char *const options[] = {"-strain_max", "0.05", "-strain_step", "0.004", "-break_fibril_strain", "0.01", "-break_locate_rtol", "1e-3", NULL};
  FNNetwork         net;
  Record            rec = {0};
  PetscBool         completed;

  PetscFunctionBeginUser;
  PetscCall(SetOptions(options));
  PetscCall(BuildChains(3, S, PETSC_FALSE, 0, &net));
  PetscCall(RunRamp(net, &rec, &completed));
  CheckReport((PetscBool)(completed && rec.summary.failed && rec.summary.avalanches == 1 && rec.summary.broken_segments == 3 * S && PetscAbsReal(rec.row[rec.n - 1].stress) < 1e-9), "equal_thresholds_fail_in_one_avalanche",
              "failed %d, %" PetscInt_FMT " avalanches, %" PetscInt_FMT " segments, final stress %g", (int)rec.summary.failed, rec.summary.avalanches, rec.summary.broken_segments, (double)rec.row[rec.n - 1].stress);
  CheckReport(CheckClose(rec.summary.peak_stress, ChainStress(net, 3, rec.summary.peak_strain), 1e-6, rec.summary.peak_stress) && rec.summary.peak_strain >= 0.01 && rec.summary.peak_strain <= 0.01 * (1 + 1e-3), "equal_thresholds_strength_analytic",
              "sigma_c %g MPa at strain %g, analytic %g", (double)rec.summary.peak_stress, (double)rec.summary.peak_strain, (double)ChainStress(net, 3, rec.summary.peak_strain));
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* Edge cases that must end cleanly, with a clear status and no NaN. */
static PetscErrorCode CheckEdgeCase(const char *label, const char *threshold, PetscBool floating, PetscBool expect_failure)
{
  const char *const options[] = {"-strain_max", "0.03", "-strain_step", "0.005", "-break_fibril_strain", threshold, NULL};
  FNNetwork         net;
  Record            rec = {0};
  PetscBool         completed;
  char              name[128];

  PetscFunctionBeginUser;
  PetscCall(SetOptions(options));
  PetscCall(BuildChains(floating ? 2 : 1, S, floating, 0, &net));
  PetscCall(RunRamp(net, &rec, &completed));
  PetscCall(PetscSNPrintf(name, sizeof(name), "%s_ends_cleanly", label));
  CheckReport((PetscBool)(completed && !rec.nan_seen && rec.summary.failed == expect_failure && !PetscIsInfOrNanReal(rec.summary.peak_stress) && !PetscIsInfOrNanReal(rec.summary.work)), name, "completed %d, failed %d (expected %d), NaN %d: %s",
              (int)completed, (int)rec.summary.failed, (int)expect_failure, (int)rec.nan_seen, rec.message);
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

/* A generated network with Weibull link thresholds: links break, the same
   seed gives the same breaks, and the located strength does not depend on
   the increment. */
static PetscErrorCode CheckNetwork(void)
{
  const char *const options[] = {"-strain_max", "0.4", "-break_link_strain", "0.04", "-break_disorder", "weibull", "-break_weibull_shape", "3", "-seed", "5", "-failure_stress_fraction", "0.5", NULL};
  const char       *steps[]   = {"0.02", "0.02", "0.005"};
  FNNetwork         net       = NULL;
  Record            rec[3]    = {{0}};
  PetscBool         completed[3], same = PETSC_TRUE;

  PetscFunctionBeginUser;
  PetscCall(GenerateSmall(NULL, NULL, &net));
  for (PetscInt k = 0; k < 3; k++) {
    PetscCall(SetOptions(options));
    PetscCall(PetscOptionsSetValue(NULL, "-strain_step", steps[k]));
    PetscCall(PetscArrayzero(net->link_broken, net->n_links));
    PetscCall(PetscArrayzero(net->segment_broken, net->n_segments));
    PetscCall(PetscArrayzero(net->bend_broken, net->n_bends));
    PetscCall(RunRamp(net, &rec[k], &completed[k]));
  }
  same = (PetscBool)(rec[0].n == rec[1].n);
  for (PetscInt r = 0; same && r < rec[0].n; r++) same = (PetscBool)(rec[0].row[r].strain == rec[1].row[r].strain && rec[0].row[r].stress == rec[1].row[r].stress && rec[0].row[r].broken_links == rec[1].row[r].broken_links);
  CheckReport((PetscBool)(completed[0] && rec[0].summary.failed && rec[0].summary.broken_links > 0 && !rec[0].nan_seen), "network_links_break_to_failure", "completed %d, failed %d, %" PetscInt_FMT " links broken: %s", (int)completed[0],
              (int)rec[0].summary.failed, rec[0].summary.broken_links, rec[0].message);
  CheckReport(same, "network_same_seed_same_breaks", "two runs gave %" PetscInt_FMT " and %" PetscInt_FMT " rows", rec[0].n, rec[1].n);
  CheckReport((PetscBool)(completed[2] && CheckClose(rec[2].summary.peak_stress, rec[0].summary.peak_stress, 5e-3, rec[0].summary.peak_stress)), "network_strength_independent_of_increment", "sigma_c %g MPa with increments 0.02, %g with 0.005",
              (double)rec[0].summary.peak_stress, (double)rec[2].summary.peak_stress);
  PetscCall(FNNetworkDestroy(&net));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PetscCall(SlepcInitialize(&argc, &argv, NULL, NULL));
  PetscCall(CheckSingleChain());
  PetscCall(CheckTwoChains());
  PetscCall(CheckOneAvalanche());
  PetscCall(CheckEdgeCase("zero_threshold", "0", PETSC_FALSE, PETSC_TRUE));
  PetscCall(CheckEdgeCase("huge_threshold_never_breaks", "100", PETSC_FALSE, PETSC_FALSE));
  PetscCall(CheckEdgeCase("chain_beside_detached_fibril", "0.01", PETSC_TRUE, PETSC_TRUE));
  PetscCall(CheckNetwork());
  PetscCall(PetscOptionsClear(NULL));
  PetscCall(SlepcFinalize());
  return 0;
}
