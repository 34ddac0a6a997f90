/* Fracture: cross-links and fibril segments break when their strain passes
   a threshold. Breaking is a pass between converged solves, never part of an
   energy evaluation: it marks elements broken in the network (the energy
   terms then skip them) and records every break and avalanche. */
#pragma once
#include <petsc.h>
#include "fibrilnet/energy.h"

typedef enum { FN_BREAK_ALL, FN_BREAK_WEAKEST } FNBreakRule;
extern const char *const FNBreakRules[];
typedef enum { FN_DISORDER_NONE, FN_DISORDER_WEIBULL, FN_DISORDER_UNIFORM } FNDisorder;
extern const char *const FNDisorders[];
typedef enum { FN_LINK_STRAIN_SPRING, FN_LINK_STRAIN_MEAN } FNLinkStrainMeasure;
extern const char *const FNLinkStrainMeasures[];
typedef enum { FN_KIND_LINK, FN_KIND_SEGMENT } FNElementKind;

typedef struct _p_FNFracture *FNFracture;

/* Reads -break_* options; *fracture is NULL when breaking is off (neither
   -break_link_strain nor -break_fibril_strain given). Thresholds are drawn
   here, from -seed, so the same seed gives the same thresholds. */
PetscErrorCode FNFractureCreate(FNNetwork net, FNFracture *fracture);
PetscErrorCode FNFractureDestroy(FNFracture *fracture);
/* Replaces the thresholds of one kind (one per link or per segment), e.g.
   measured ones; that kind then breaks even if its option was not given. */
PetscErrorCode FNFractureSetThresholds(FNFracture fracture, FNElementKind kind, const PetscReal threshold[]);
/* The largest strain / threshold over the intact elements at x (a value
   >= 1 means something is due to break), and the element attaining it. */
PetscErrorCode FNFractureCriticalRatio(FNFracture fracture, const PetscReal *x, PetscReal *ratio, FNElementKind *kind, PetscInt *element);
/* strain / threshold of every link (its strain measure's) and segment at x,
   broken ones included: 0 where the element cannot break (its kind has no
   threshold, or it lies in the gauge section's margin). For snapshots. */
PetscErrorCode FNFractureElementRatios(FNFracture fracture, const PetscReal *x, PetscReal link_ratio[], PetscReal segment_ratio[]);
/* Break location. A path of states x(s), s in [0, 1] from the last
   equilibrium to a predicted one (linear in s, so the critical ratio
   along it is cheap to evaluate): state_at gives x at s. */
typedef PetscErrorCode (*FNFracturePath)(void *ctx, PetscReal s, const PetscReal **x);
/* Where the critical ratio first passes 1 + locate_rtol along the path, *s
   is found by bisection (no solves) where it is 1 + locate_rtol/2, at least
   smallest; *shortened says whether *s < 1. Most first breaks are then
   located by a single solve. */
PetscErrorCode FNFractureLocateOnPath(FNFracture fracture, FNFracturePath state_at, void *ctx, PetscReal smallest, PetscReal *s, PetscBool *shortened);
/* The strain step that brings the critical ratio from ratio, rising at
   slope per unit strain, to just above 1, within [smallest, largest]. */
PetscReal FNFractureAimBySlope(FNFracture fracture, PetscReal ratio, PetscReal slope, PetscReal smallest, PetscReal largest);
/* Breaks what is over threshold at x, the most overstretched first: all of
   it, at most max_count, or one under the weakest-first rule; records the
   network strain and stress; *n_broken how many. */
PetscErrorCode FNFractureBreak(FNFracture fracture, const PetscReal *x, PetscReal strain, PetscReal stress, PetscInt max_count, PetscInt *n_broken);
/* Mends the last n breaks (a batch whose re-solve failed, to be retried smaller). */
PetscErrorCode FNFractureUndo(FNFracture fracture, PetscInt n);
/* An avalanche: the breaks at one strain until nothing is over threshold. */
PetscErrorCode FNFractureRecordAvalanche(FNFracture fracture, PetscReal strain, PetscReal stress_before, PetscReal stress_after, PetscInt n_broken);
PetscErrorCode FNFractureGetCounts(FNFracture fracture, PetscInt *links, PetscInt *segments);
/* The run's options that steer the ramp: the break-location tolerance on the
   critical ratio (0: no location) and the failure threshold on the stress. */
PetscErrorCode FNFractureGetControl(FNFracture fracture, PetscReal *locate_rtol, PetscReal *failure_fraction);
/* DIR/breaks.csv (every break) and DIR/avalanches.csv. */
PetscErrorCode FNFractureWrite(FNFracture fracture, const char dir[]);
/* The run's fracture state (thresholds, breaks, avalanches) as checkpoint
   records (util.h), and back into a fracture of the same network with
   nothing broken yet: loading marks the saved breaks broken again. */
PetscErrorCode FNFractureSave(FNFracture fracture, FILE *file);
PetscErrorCode FNFractureLoad(FNFracture fracture, FILE *file, const char path[]);
