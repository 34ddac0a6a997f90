/* Small shared utilities. */
#pragma once
#include <petsc.h>
#include <stdio.h>

/* Writes a file's content into an open stream; ctx is the writer's own. */
typedef PetscErrorCode (*FNFileWriter)(FILE *f, const void *ctx);

/* Writes path through writer into a temporary file renamed over path only
   when complete, so a failed run never leaves a half-written file and an
   existing file stays as it was. */
PetscErrorCode FNFileWrite(const char path[], FNFileWriter writer, const void *ctx);
/* The first half of FNFileWrite, for a group of files renamed together:
   writes path (a temporary name) and removes it again if anything fails. */
PetscErrorCode FNFileWriteTemporary(const char path[], FNFileWriter writer, const void *ctx);
/* mkdir -p: creates dir (an -out option's value) and any missing parents. */
PetscErrorCode FNMakeDirectory(const char dir[]);
/* The number of comma-separated values option name holds (0 when it is not
   given): the size of the array to read it into whole. */
PetscErrorCode FNOptionsListLength(const char name[], PetscInt *n);
/* An error naming the option and the limit when it holds more than max values. */
PetscErrorCode FNOptionsCheckListLength(const char name[], PetscInt max, const char what[]);
