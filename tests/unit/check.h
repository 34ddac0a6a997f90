/* A minimal check harness for the unit tests: one line per check, "ok NAME"
   or "not ok NAME: why", read and counted by tests/run. */
#pragma once
#include <petsc.h>
#include <stdarg.h>

static PetscInt check_failures = 0;

static inline void CheckReport(PetscBool passed, const char *name, const char *format, ...)
{
  if (passed) {
    printf("ok %s\n", name);
  } else {
    va_list args;
    printf("not ok %s: ", name);
    va_start(args, format);
    vprintf(format, args);
    va_end(args);
    printf("\n");
    check_failures++;
  }
  fflush(stdout);
}

/* |got - want| <= tol * max(scale, tiny); NaN never passes. */
static inline PetscBool CheckClose(PetscReal got, PetscReal want, PetscReal tol, PetscReal scale)
{
  return (PetscBool)(PetscAbsReal(got - want) <= tol * PetscMax(scale, PETSC_SMALL * PETSC_SMALL));
}

/* An error handler that keeps the first message of an error (for checks of
   what a rejected input says) and prints nothing. */
static char check_message[1024] __attribute__((unused));

static inline PetscErrorCode KeepMessage(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  (void)comm;
  (void)line;
  (void)fun;
  (void)file;
  (void)ctx;
  if (p == PETSC_ERROR_INITIAL) snprintf(check_message, sizeof(check_message), "%s", mess ? mess : "");
  return n;
}
