/* When to rebuild a preconditioner of the Hessian's convex part (the CHOLMOD
   factor, or a PETSc preconditioner such as GAMG): the average cost of a
   linear solve since the newest build, the build included, falls while the
   preconditioner is fresh and rises once CG needs more iterations than that
   average; then a new one pays. Rebuilding at that point minimises the
   average cost per solve when iteration counts grow with the
   preconditioner's age. A floppy network, whose convex part preconditions
   poorly even when fresh, is not rebuilt in vain, since the rule compares
   with what the preconditioner has been doing. The cost of a build is a
   model counted in CG iterations, never timed: a decision that read the
   clock would make the run's path depend on the machine's load. */
#include "fibrilnet.h"

void FNLagSolveDone(FNLag *lag, PetscInt its, PetscBool failed)
{
  lag->solves_since++;
  lag->its_since += its;
  if (failed)
    lag->due = PETSC_TRUE;
  else if (lag->fixed_its > 0)
    lag->due = (PetscBool)(lag->due || its > lag->fixed_its);
  else if (its > (lag->cost + lag->its_since) / lag->solves_since)
    lag->due = PETSC_TRUE;
}

void FNLagBuilt(FNLag *lag)
{
  lag->due          = PETSC_FALSE;
  lag->solves_since = 0;
  lag->its_since    = 0;
}
