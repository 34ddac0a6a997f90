/* One function per command, src/cli/<command>.c. */
#pragma once
#include <petsc.h>

PetscErrorCode FNCommandGenerate(void);
PetscErrorCode FNCommandEnergy(void);
PetscErrorCode FNCommandExport(void);
PetscErrorCode FNCommandRamp(void);
PetscErrorCode FNCommandAnalyze(void);
PetscErrorCode FNCommandEnsemble(void);
