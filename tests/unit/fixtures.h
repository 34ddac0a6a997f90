/* Networks and a ramp runner shared by the solver's unit tests: straight
   chains along y between the grips, small generated networks, and a monitor
   that keeps every row (not every test uses every one: PETSC_UNUSED). */
#pragma once
#include "fibrilnet.h"
#include "check.h"

#define MAX_ROWS 256

typedef struct {
  PetscInt      n;
  FNRampRow     row[MAX_ROWS];
  PetscReal    *x_last; /* positions at the last row */
  PetscInt      n_nodes;
  PetscBool     nan_seen;
  FNRampSummary summary; /* at the end of the run */
  char          message[256];
} Record;

static PETSC_UNUSED PetscErrorCode Keep(FNRamp ramp, const FNRampRow *row, const PetscReal *x, void *ctx)
{
  Record *rec = (Record *)ctx;

  PetscFunctionBeginUser;
  if (rec->n < MAX_ROWS) rec->row[rec->n++] = *row;
  if (PetscIsInfOrNanReal(row->stress) || PetscIsInfOrNanReal(row->energy)) rec->nan_seen = PETSC_TRUE;
  if (rec->x_last) PetscCall(PetscArraycpy(rec->x_last, x, 3 * rec->n_nodes));
  PetscFunctionReturn(0);
}

/* Runs the ramp with the options currently set; rec gets every row; prepare
   (may be NULL) sees the ramp before it runs. */
typedef PetscErrorCode (*RampPrepare)(FNRamp ramp, void *ctx);
static PETSC_UNUSED PetscErrorCode RunRampPrepared(FNNetwork net, Record *rec, PetscBool *completed, RampPrepare prepare, void *ctx)
{
  FNEnergy    energy;
  FNRamp      ramp;
  const char *message;

  PetscFunctionBeginUser;
  PetscCall(FNEnergyCreate(net, &energy));
  PetscCall(FNRampCreate(energy, &ramp));
  if (prepare) PetscCall(prepare(ramp, ctx));
  rec->n = 0;
  PetscCall(FNRampRun(ramp, Keep, rec, completed, &message));
  PetscCall(FNRampGetSummary(ramp, &rec->summary));
  PetscCall(PetscStrncpy(rec->message, message, sizeof(rec->message)));
  if (!*completed) printf("# ramp stopped: %s\n", message);
  PetscCall(FNRampDestroy(&ramp));
  PetscCall(FNEnergyDestroy(&energy));
  PetscFunctionReturn(0);
}

static PETSC_UNUSED PetscErrorCode RunRamp(FNNetwork net, Record *rec, PetscBool *completed)
{
  return RunRampPrepared(net, rec, completed, NULL, NULL);
}

/* Adds a straight fibril of S segments along y from (x0, 1, z0), gripped at
   its two ends when gripped is set; returns the new node count. */
static PETSC_UNUSED void AddChain(FNNetwork net, PetscInt fibril, PetscInt first, PetscInt S, PetscReal x0, PetscReal z0, PetscBool gripped, PetscReal imperfection, PetscInt *segment)
{
  for (PetscInt i = 0; i <= S; i++) {
    const PetscInt n  = first + i;
    net->x[3 * n]     = x0 + imperfection * PetscSinReal(PETSC_PI * i / S);
    net->x[3 * n + 1] = 1 + 0.15 * i;
    net->x[3 * n + 2] = z0;
    net->fibril[n]    = fibril;
    net->grip[n]      = !gripped ? FN_GRIP_FREE : i == 0 ? FN_GRIP_FIXED : i == S ? FN_GRIP_MOVING : FN_GRIP_FREE;
    if (i < S) {
      net->segment[2 * *segment]     = n;
      net->segment[2 * *segment + 1] = n + 1;
      net->segment_rest[*segment]    = 0.15;
      (*segment)++;
    }
  }
}

/* n_chains parallel chains 0.5 um apart (the last one floating when asked). */
static PETSC_UNUSED PetscErrorCode BuildChains(PetscInt n_chains, PetscInt S, PetscBool last_floats, PetscReal imperfection, FNNetwork *net_out)
{
  FNNetwork net;
  PetscInt  segment = 0;

  PetscFunctionBeginUser;
  PetscCall(FNNetworkCreate(&net));
  net->box[0]    = 2;
  net->box[1]    = 2 + 0.15 * S;
  net->box[2]    = 2;
  net->n_fibrils = n_chains;
  PetscCall(FNNetworkAllocateNodes(net, n_chains * (S + 1)));
  PetscCall(FNNetworkAllocateSegments(net, n_chains * S));
  PetscCall(FNNetworkAllocateLinks(net, 0));
  for (PetscInt c = 0; c < n_chains; c++) AddChain(net, c, c * (S + 1), S, 0.5 + 0.5 * c, 1, (PetscBool) !(last_floats && c == n_chains - 1), imperfection, &segment);
  PetscCall(FNNetworkFinalize(net));
  *net_out = net;
  PetscFunctionReturn(0);
}

static PETSC_UNUSED PetscErrorCode SetOptions(const char *const pairs[])
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(NULL));
  for (PetscInt i = 0; pairs[i]; i += 2) PetscCall(PetscOptionsSetValue(NULL, pairs[i], pairs[i + 1]));
  PetscFunctionReturn(0);
}

/* A generated network at about the paper's volume fraction (0.06) but of short
   fibrils (11 nodes) in a small box, dense enough that all of it joins the grips. */
static PETSC_UNUSED PetscErrorCode GenerateSmall(const char *extra_option, const char *extra_value, FNNetwork *net)
{
  PetscReal fraction = 0;

  PetscFunctionBeginUser;
  for (PetscInt seed = 1; seed < 20 && fraction < 1; seed++) {
    char s[16];
    PetscCall(PetscSNPrintf(s, sizeof(s), "%" PetscInt_FMT, seed));
    PetscCall(PetscOptionsClear(NULL));
    PetscCall(PetscOptionsSetValue(NULL, "-fibrils", "70"));
    PetscCall(PetscOptionsSetValue(NULL, "-nodes_per_fibril", "11"));
    PetscCall(PetscOptionsSetValue(NULL, "-box", "1.6,3,1.6"));
    PetscCall(PetscOptionsSetValue(NULL, "-grip_width", "0.3"));
    PetscCall(PetscOptionsSetValue(NULL, "-seed", s));
    if (extra_option) PetscCall(PetscOptionsSetValue(NULL, extra_option, extra_value));
    if (*net) PetscCall(FNNetworkDestroy(net));
    PetscCall(FNNetworkGenerate(PETSC_COMM_WORLD, net));
    PetscCall(FNNetworkSpanningFraction(*net, &fraction));
  }
  PetscCheck(fraction == 1, PETSC_COMM_SELF, PETSC_ERR_PLIB, "No seed gave a fully connected test network");
  PetscFunctionReturn(0);
}
