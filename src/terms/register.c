/* The registered energy terms. Adding a term: a file beside this one and a line here. */
#include "fibrilnet.h"

static const char *const term_names[]                = {"stretch", "bend", "repulsion", "link"};
static PetscErrorCode (*const term_create[])(FNTerm) = {FNTermCreate_Stretch, FNTermCreate_Bend, FNTermCreate_Repulsion, FNTermCreate_Link};
static const FNTermRole term_role[]                  = {FN_TERM_FIBRIL, FN_TERM_FIBRIL, FN_TERM_CONTACT, FN_TERM_LINK};

PetscErrorCode FNTermNames(PetscInt *n, const char *const **names)
{
  PetscFunctionBeginUser;
  *n     = PETSC_STATIC_ARRAY_LENGTH(term_names);
  *names = term_names;
  PetscFunctionReturn(0);
}

PetscErrorCode FNTermCreate(const char name[], FNNetwork net, FNTerm *term)
{
  PetscInt       i;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  for (i = 0; i < (PetscInt)PETSC_STATIC_ARRAY_LENGTH(term_names); i++)
    if (!strcmp(name, term_names[i])) break;
  PetscCheck(i < (PetscInt)PETSC_STATIC_ARRAY_LENGTH(term_names), PETSC_COMM_SELF, PETSC_ERR_ARG_UNKNOWN_TYPE, "-terms: unknown term \"%s\"; expected stretch, bend, repulsion or link", name);
  PetscCall(PetscNew(term));
  PetscCall(PetscStrncpy((*term)->name, name, sizeof((*term)->name)));
  (*term)->net  = net;
  (*term)->role = term_role[i];
  /* Refused parameters leave nothing behind: *term is NULL after an error. */
  ierr = term_create[i](*term);
  if (!ierr) ierr = (*term)->ops.setup(*term);
  if (ierr) PetscCall(FNTermDestroy(term));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode FNTermDestroy(FNTerm *term)
{
  PetscFunctionBeginUser;
  if (!*term) PetscFunctionReturn(0);
  if ((*term)->ops.destroy) PetscCall((*term)->ops.destroy(*term));
  if ((*term)->owns_elements) PetscCall(PetscFree((*term)->element));
  PetscCall(PetscFree((*term)->data));
  PetscCall(PetscFree(*term));
  PetscFunctionReturn(0);
}
