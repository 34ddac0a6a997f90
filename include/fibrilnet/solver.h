/* The quasi-static ramp: an equilibrium solve (fibrilnet/equilibrium.h) at
   each strain increment, with step control along the strain path, break
   location and avalanches. */
#pragma once
#include <petsc.h>
#include "fibrilnet/energy.h"
#include "fibrilnet/equilibrium.h"
#include "fibrilnet/fracture.h"
#include "fibrilnet/util.h"

/* One row of the stress-strain curve: an equilibrium state. Rows and the
   summary go whole into checkpoints: no padding. */
FN_CHECKPOINT_STRUCTS_BEGIN
typedef struct {
  PetscReal strain, stress;                   /* -, MPa */
  PetscReal term_energy[FN_MAX_TERMS];        /* pJ, in the energy's term order */
  PetscReal energy;                           /* pJ */
  PetscReal fibril_fraction;                  /* of the elastic energy, in fibrils */
  PetscReal gradient_norm, relative_gradient; /* µN; |g| / g0 of the increment */
  PetscReal seconds;                          /* since the ramp started */
  PetscReal progress;                         /* fraction of the strain path done */
  PetscReal lowest_curvature;                 /* N/m: the Hessian's lowest eigenvalue found (0: not checked) */
  /* Snaps inside the solve that reached this state (instabilities crossed,
     the network jumping to another minimum): the energy released (pJ: the
     grips' work over the step less the change of stored energy, so 0 but
     for round-off without a snap), and the nodes that moved more than
     -snap_distance from where the solve started them, and the connected
     clusters they form (each a snap; 0: none). */
  PetscReal released_energy;
  PetscInt  newton_its, linear_its, factorizations;
  PetscInt  broken_links, broken_segments; /* so far, when breaking is on */
  PetscInt  snaps, moved_nodes;
  PetscInt  zero; /* keeps the struct free of padding */
} FNRampRow;

/* What a run to failure reports (the peak and work over every row so far). */
typedef struct {
  PetscReal peak_stress, peak_strain; /* σ_c (MPa) and the strain at it */
  PetscReal work;                     /* ∫σ dε, MJ/m³ (= MPa) */
  PetscInt  broken_links, broken_segments, avalanches;
  PetscBool failed; /* the run ended because the sample failed */
  /* equilibria accepted where Newton stalled within -ramp_stall_rtol, and the
     largest |g|/g0 among them */
  PetscInt  stalls_accepted;
  PetscInt  snaps; /* snaps over all rows, and the energy they released (pJ) */
  PetscReal released_energy;
  PetscReal worst_stall;
  /* saddles left along their negative curvature, equilibria kept although
     their lowest curvature stayed negative, and the lowest curvature of all */
  PetscInt  saddles_left, saddles_kept;
  PetscReal lowest_curvature;
} FNRampSummary;
FN_CHECKPOINT_STRUCTS_END

typedef struct _p_FNRamp *FNRamp;
/* Reads the ramp's options (-strain_max, -strain_step, -ramp_rtol, ...) and
   the solver's (-snes_*, -ksp_*, -pc_*), prescribes the grips. */
PetscErrorCode FNRampCreate(FNEnergy energy, FNRamp *ramp);
/* Runs the ramp; each accepted equilibrium is handed to the callback (which
   may write it); *completed is false when the solver gave up before the end
   of the strain path, with *message saying why. */
typedef PetscErrorCode (*FNRampMonitor)(FNRamp ramp, const FNRampRow *row, const PetscReal *x, void *ctx);
PetscErrorCode FNRampRun(FNRamp ramp, FNRampMonitor monitor, void *ctx, PetscBool *completed, const char **message);
/* Long runs: a resume point is where the run can be saved and resumed
   from, after an accepted increment and its avalanche with the predictor
   for the next ready. The callback may save it (FNRampSave) and may set
   *stop, which ends the run there (*completed false, "interrupted"). */
typedef PetscErrorCode (*FNRampResumePoint)(FNRamp ramp, void *ctx, PetscBool *stop);
PetscErrorCode FNRampSetResumePoint(FNRamp ramp, FNRampResumePoint resume_point, void *ctx);
/* The state at a resume point as checkpoint records (util.h): the walk
   along the path, the unknowns, the predictor, the summary, the fracture,
   the energy's (pattern, contact list) and the solver's (the factor's
   positions, counters and shift; the stability check's last vector). Saving changes
   nothing in the run; it holds no clock. The curve rows so far are the
   caller's to save. */
PetscErrorCode FNRampSave(FNRamp ramp, FILE *f);
/* Into a ramp created from the same network and options, before FNRampRun,
   which then continues from that state as the saved run did (the first row
   it hands on is the one after it); seconds: the run's time so far. */
PetscErrorCode FNRampLoad(FNRamp ramp, FILE *f, const char path[], PetscReal seconds);
/* Strains the ramp must land on exactly (observables, snapshots). */
PetscErrorCode FNRampSetStops(FNRamp ramp, PetscInt n, const PetscReal strains[]);
PetscErrorCode FNRampDestroy(FNRamp *ramp);
PetscErrorCode FNRampGetSummary(FNRamp ramp, FNRampSummary *summary);
/* The run's fracture (NULL when breaking is off), and the current positions. */
PetscErrorCode FNRampGetFracture(FNRamp ramp, FNFracture *fracture);
PetscErrorCode FNRampGetPositions(FNRamp ramp, const PetscReal **x);
