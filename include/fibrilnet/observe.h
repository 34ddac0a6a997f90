/* What a run records besides the stress-strain curve: the paper's observables
   at chosen strains and VTK snapshots. Each reads a configuration x (3 per
   node, µm) and the energy's terms' per-element state; none changes either. */
#pragma once
#include <petsc.h>
#include "fibrilnet/energy.h"
#include "fibrilnet/fracture.h"

/* The observables at one strain, in three CSV files in dir (created if
   missing), <s> the strain as %.4f (e.g. dir/angles_0.0500.csv):
   - angles_<s>.csv: histogram of the angle θ between each fibril segment and
     the loading axis y, folded into 0–90°, in bins of -observe_angle_bin
     degrees (default 5; the last bin ends at 90); a "# key=value" comment line,
     then columns theta_low_deg,theta_high_deg,count,fraction.
   - fibril_energy_<s>.csv, link_energy_<s>.csv: histograms of the elastic
     energy per fibril (stretch of its segments + bending at its interior
     nodes) and per cross-link (its four springs), pJ, in -observe_energy_bins
     (default 30) linear bins from 0 to the maximum (0–1 pJ when every energy
     is 0); a comment line "# strain= fibrils=|links= total_pJ= mean_pJ=
     max_pJ= fibril_energy_fraction=" (the mean is the decay scale of an
     exponential distribution), then columns
     energy_low_pJ,energy_high_pJ,count,density (density = count/(n·width),
     1/pJ, 0 for an empty set).
   Terms left out by -terms count as zero energy. Nothing else is written. */
PetscErrorCode FNObserve(FNEnergy energy, const PetscReal *x, PetscReal strain, const char dir[]);

/* Fraction of the elastic energy carried by fibrils (stretch + bend over
   stretch + bend + link, repulsion left out; absent terms count as 0);
   0 when there is no elastic energy. */
PetscErrorCode FNFibrilEnergyFraction(FNEnergy energy, const PetscReal *x, PetscReal *fraction);

/* The network at x as VTK polydata (ParaView opens it): legacy ASCII VTK,
   or VTK XML PolyData when path ends in .vtp. Nodes are POINTS with point
   data fibril, grip (int) and bend_energy (pJ, bending energy at the node);
   LINES are the segments, then the link springs (link order,
   FN_LINK_SPRINGS each), broken ones included, with cell data kind (int: 0
   segment, 1 link spring), broken (int: 1 removed by fracture), strain
   ((r - rest)/rest), strain_over_threshold (the element's strain over its
   breaking threshold, a link's on each of its springs; 0 where it cannot
   break or fracture is NULL) and energy (pJ; 0 when broken) per line. */
PetscErrorCode FNWriteVTK(FNEnergy energy, FNFracture fracture, const PetscReal *x, const char path[]);
/* A ParaView time series (.pvd): the n files (paths relative to the .pvd's
   directory) with times[] (the strains) as their time steps. */
PetscErrorCode FNWriteVTKSeries(const char path[], PetscInt n, const char *const files[], const PetscReal times[]);
