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
/* Whether this process writes files (FNFileWrite and FNFileWriteTemporary
   do nothing when not): of the ranks that run one network together, the
   first writes and the others, which compute the same, do not. */
void FNFileSetWriting(PetscBool writing);
/* mkdir -p: creates dir (an -out option's value) and any missing parents. */
PetscErrorCode FNMakeDirectory(const char dir[]);
/* The number of comma-separated values option name holds (0 when it is not
   given): the size of the array to read it into whole. */
PetscErrorCode FNOptionsListLength(const char name[], PetscInt *n);
/* An error naming the option and the limit when it holds more than max values. */
PetscErrorCode FNOptionsCheckListLength(const char name[], PetscInt max, const char what[]);
/* An error naming the option and the value when an entry of the list of reals
   option name holds is empty or not a number (PETSc's own message names only
   the value). Call it before PetscOptionsRealArray. */
PetscErrorCode FNOptionsCheckRealList(const char name[]);
/* message, with the option that holds the value it quotes put in front when it
   is one of PETSc's conversion errors ("Input string abc has no numeric value"). */
void FNOptionsNameInMessage(const char message[], char out[], size_t size);

/* FNV-1a, 64 bits, over n bytes, continuing from hash (FN_HASH_START to
   begin): fingerprints of what a checkpoint must match. */
#define FN_HASH_START 14695981039346656037ULL
static inline uint64_t FNHashBytes(uint64_t hash, const void *data, size_t n)
{
  const unsigned char *byte = (const unsigned char *)data;
  for (size_t i = 0; i < n; i++) hash = (hash ^ byte[i]) * 1099511628211ULL;
  return hash;
}

/* Structs written whole into checkpoints are defined between these two:
   padding is an error there, so a checkpoint holds no uninitialised bytes
   and two checkpoints of one state are byte-identical. */
#define FN_CHECKPOINT_STRUCTS_BEGIN _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic error \"-Wpadded\"")
#define FN_CHECKPOINT_STRUCTS_END   _Pragma("GCC diagnostic pop")

/* Tagged binary records (a checkpoint's sections): a tag of up to 15
   characters, the element size and count, then the elements as bytes. Files
   are read back only by the same build (sizes are checked, not converted). */
PetscErrorCode FNRecordWrite(FILE *f, const char tag[], size_t size, PetscInt count, const void *data);
/* The next record of file path must be tag with count elements of size,
   read into data; otherwise an error naming path, the tag and what was found. */
PetscErrorCode FNRecordRead(FILE *f, const char path[], const char tag[], size_t size, PetscInt count, void *data);
/* The same for a record of any count up to max_count, allocated here
   (PetscFree it; NULL when the count is 0). */
PetscErrorCode FNRecordReadAlloc(FILE *f, const char path[], const char tag[], size_t size, PetscInt max_count, PetscInt *count, void *data);

/* This build's source revision (git describe when it was built, "-dirty"
   with uncommitted changes; "unknown" outside a git checkout), and one line
   naming it with its compiler and numerical libraries. */
const char    *FNBuildRevision(void);
PetscErrorCode FNBuildDescribe(char text[], size_t size);
