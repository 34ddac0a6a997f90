#include "fibrilnet.h"

/* PETSc's array readers stop at the array they are given and drop the rest
   without a word; counting the entries first lets a list be read whole. */
PetscErrorCode FNOptionsListLength(const char name[], PetscInt *n)
{
  const char *value;
  PetscBool   set;

  PetscFunctionBeginUser;
  *n = 0;
  PetscCall(PetscOptionsFindPair(NULL, NULL, name, &value, &set));
  if (!set || !value || !value[0]) PetscFunctionReturn(0);
  *n = 1;
  for (const char *c = value; *c; c++)
    if (*c == ',') (*n)++;
  PetscFunctionReturn(0);
}

PetscErrorCode FNOptionsCheckListLength(const char name[], PetscInt max, const char what[])
{
  PetscInt n;

  PetscFunctionBeginUser;
  PetscCall(FNOptionsListLength(name, &n));
  PetscCheck(n <= max, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "%s: %" PetscInt_FMT " values given, expected at most %" PetscInt_FMT " (%s)", name, n, max, what);
  PetscFunctionReturn(0);
}
