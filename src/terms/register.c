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

PetscErrorCode FNEngagementsAdd(FNEngagements *list, PetscInt p, PetscInt q, const PetscReal normal[3], PetscReal gap, PetscReal stiffness)
{
  PetscFunctionBeginUser;
  if (list->n == list->capacity) {
    list->capacity = PetscMax(2 * list->capacity, 16);
    PetscCall(PetscRealloc(2 * list->capacity * sizeof(PetscInt), &list->node));
    PetscCall(PetscRealloc(3 * list->capacity * sizeof(PetscReal), &list->normal));
    PetscCall(PetscRealloc(list->capacity * sizeof(PetscReal), &list->gap));
    PetscCall(PetscRealloc(list->capacity * sizeof(PetscReal), &list->stiffness));
  }
  list->node[2 * list->n]     = p;
  list->node[2 * list->n + 1] = q;
  for (PetscInt k = 0; k < 3; k++) list->normal[3 * list->n + k] = normal[k];
  list->gap[list->n]       = gap;
  list->stiffness[list->n] = stiffness;
  list->n++;
  PetscFunctionReturn(0);
}

PetscErrorCode FNEngagementsDestroy(FNEngagements *list)
{
  PetscFunctionBeginUser;
  PetscCall(PetscFree(list->node));
  PetscCall(PetscFree(list->normal));
  PetscCall(PetscFree(list->gap));
  PetscCall(PetscFree(list->stiffness));
  PetscCall(PetscMemzero(list, sizeof(*list)));
  PetscFunctionReturn(0);
}
