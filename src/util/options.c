#include "fibrilnet.h"
#include <ctype.h>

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

PetscErrorCode FNOptionsCheckRealList(const char name[])
{
  const char *value;
  char       *copy, *entry, *next;
  PetscBool   set;
  PetscInt    i = 0;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsFindPair(NULL, NULL, name, &value, &set));
  if (!set || !value || !value[0]) PetscFunctionReturn(0);
  PetscCall(PetscStrallocpy(value, &copy));
  for (entry = copy; entry; entry = next, i++) {
    PetscReal      v;
    PetscErrorCode ierr;

    next = strchr(entry, ',');
    if (next) *next++ = '\0';
    if (!entry[0]) {
      PetscCall(PetscFree(copy));
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: value %" PetscInt_FMT " of the list is empty", name, i + 1);
    }
    /* PETSc's own conversion (it knows its words, e.g. PETSC_DEFAULT), but quiet:
       its message would not say which option holds the value. */
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = PetscOptionsStringToReal(entry, &v);
    PetscCall(PetscPopErrorHandler());
    if (ierr) {
      char shown[32];
      PetscCall(PetscStrncpy(shown, entry, sizeof(shown)));
      PetscCall(PetscFree(copy));
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "%s: value %" PetscInt_FMT " of the list, \"%s\", is not a number", name, i + 1, shown);
    }
  }
  PetscCall(PetscFree(copy));
  PetscFunctionReturn(0);
}

/* PETSc's conversions name the value and not the option ("Input string abc has
   no numeric value"): the options database is searched for the option holding
   that value (alone or as an entry of a list). Plain C, for an error handler. */
void FNOptionsNameInMessage(const char message[], char out[], size_t size)
{
  const char  prefix[] = "Input string ";
  const char *end;
  char        bad[256], *all = NULL, *token, *save = NULL, *name = NULL;

  snprintf(out, size, "%s", message ? message : "");
  if (!message || strncmp(message, prefix, sizeof(prefix) - 1) || !(end = strstr(message, " has no ")) || end - message - (sizeof(prefix) - 1) >= sizeof(bad)) return;
  snprintf(bad, sizeof(bad), "%.*s", (int)(end - message - (sizeof(prefix) - 1)), message + sizeof(prefix) - 1);
  if (PetscOptionsGetAll(NULL, &all) || !all) return;
  for (token = strtok_r(all, " ", &save); token; token = strtok_r(NULL, " ", &save)) {
    if (token[0] == '-' && token[1] && !isdigit((unsigned char)token[1]) && token[1] != '.') {
      name = token;
      continue;
    }
    if (!name) continue;
    for (char *entry = token, *next; entry; entry = next) {
      next = strchr(entry, ',');
      if (next) *next++ = '\0';
      if (!strcmp(entry, bad) || !strcmp(token, bad)) {
        snprintf(out, size, "%s: %s", name, message);
        PetscFree(all);
        return;
      }
    }
  }
  PetscFree(all);
}
