/* Shared by the libFuzzer targets: PETSc initialised once, the input written
   to a temporary file for readers that take a path, and an error handler that
   keeps rejected inputs quiet but checks what the user would see: the first
   message of every error is one line that starts with the file name (or, for
   options, the option's name). A message that does not is a finding: abort(),
   so libFuzzer saves the input. */
#pragma once
#include "fibrilnet.h"
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

/* The message prefixes allowed for the input at hand (set by the target). */
static const char *fuzz_prefix[4];
static char        fuzz_path[PETSC_MAX_PATH_LEN];
static PetscBool   fuzz_option_inside; /* also accept a message that names an option after its start */

static PetscErrorCode FuzzErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  PetscBool ok = PETSC_FALSE;
  char      named[1024];

  if (p != PETSC_ERROR_INITIAL) return n;
  FNOptionsNameInMessage(mess, named, sizeof(named)); /* as bin/fibrilnet shows it */
  mess = named;
  if (getenv("FUZZ_VERBOSE")) fprintf(stderr, "rejected: %s\n", mess ? mess : "(no message)");
  for (int i = 0; i < 4 && fuzz_prefix[i]; i++)
    if (mess && !strncmp(mess, fuzz_prefix[i], strlen(fuzz_prefix[i]))) ok = PETSC_TRUE;
  /* PETSc's own messages about an option name it inside ("Unknown option x for -strain_unit") */
  if (fuzz_option_inside && mess && strstr(mess, " -")) ok = PETSC_TRUE;
  if (!ok || strchr(mess, '\n')) {
    fprintf(stderr, "finding: error message does not name the file or option, or is not one line:\n  %s\n  (%s at %s:%d)\n", mess ? mess : "(no message)", fun, file, line);
    abort();
  }
  return n;
}

static void FuzzRemoveFile(void)
{
  remove(fuzz_path);
}

static void FuzzInitialize(void)
{
  static char *args[] = {(char *)"fuzz", NULL};
  int          argc   = 1;
  char       **argv   = args;
  const char  *dir    = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";

  setenv("OMPI_MCA_plm", "isolated", 0); /* no mpirun: a singleton that starts no daemon */
  setenv("OMPI_MCA_btl", "self", 0);
  if (PetscInitialize(&argc, &argv, NULL, NULL)) abort();
  if (PetscPushErrorHandler(FuzzErrorHandler, NULL)) abort();
  snprintf(fuzz_path, sizeof(fuzz_path), "%s/fibrilnet-fuzz-%d.txt", dir, (int)getpid());
  atexit(FuzzRemoveFile);
}

static void FuzzWriteFile(const uint8_t *data, size_t size)
{
  FILE *f = fopen(fuzz_path, "wb");

  if (!f || fwrite(data, 1, size, f) != size || fclose(f)) {
    perror(fuzz_path);
    abort();
  }
}
