/* What this build is: the source revision (git describe at build time, from
   build/build_id.h), the compiler and the numerical libraries. A run is a
   function of its options for one build with one thread setting; DIR/
   options.txt and checkpoints record the build so a rerun can be matched
   to it. */
#include "fibrilnet.h"
#include "build_id.h"
#include <cholmod.h>
#include <slepcversion.h>

/* OpenBLAS's configuration line (its version and the kernel chosen for this
   CPU), where OpenBLAS is the BLAS (weak: any BLAS links). */
extern char *openblas_get_config(void) __attribute__((weak));

const char *FNBuildRevision(void)
{
  return FN_BUILD_REVISION;
}

PetscErrorCode FNBuildDescribe(char text[], size_t size)
{
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(text, size, "fibrilnet %s, %s; PETSc %d.%d.%d, SLEPc %d.%d.%d, CHOLMOD %d.%d.%d, BLAS %s", FN_BUILD_REVISION, "gcc " __VERSION__, PETSC_VERSION_MAJOR, PETSC_VERSION_MINOR, PETSC_VERSION_SUBMINOR, SLEPC_VERSION_MAJOR,
                          SLEPC_VERSION_MINOR, SLEPC_VERSION_SUBMINOR, CHOLMOD_MAIN_VERSION, CHOLMOD_SUB_VERSION, CHOLMOD_SUBSUB_VERSION, openblas_get_config ? openblas_get_config() : "(not OpenBLAS)"));
  PetscFunctionReturn(0);
}
