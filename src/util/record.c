/* Tagged binary records, the sections of a checkpoint (util.h). Each record
   is a header (tag, element size, count) and the elements: a reader checks
   every header against what it expects, so a truncated, foreign or damaged
   file is an error naming the section, never a silent misread. */
#include "fibrilnet.h"

#define TAG_LENGTH 16

typedef struct {
  char    tag[TAG_LENGTH];
  int64_t size, count;
} RecordHeader;

PetscErrorCode FNRecordWrite(FILE *f, const char tag[], size_t size, PetscInt count, const void *data)
{
  RecordHeader h;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&h, sizeof(h)));
  PetscCall(PetscStrncpy(h.tag, tag, sizeof(h.tag)));
  h.size  = (int64_t)size;
  h.count = count;
  /* Short writes show in ferror(), which FNFileWrite checks. */
  if (fwrite(&h, sizeof(h), 1, f) == 1 && count > 0) (void)fwrite(data, size, (size_t)count, f);
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadHeader(FILE *f, const char path[], const char tag[], size_t size, RecordHeader *h)
{
  PetscBool same;

  PetscFunctionBeginUser;
  PetscCheck(fread(h, sizeof(*h), 1, f) == 1, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: ends before its section \"%s\" (truncated?)", path, tag);
  h->tag[TAG_LENGTH - 1] = 0;
  for (char *c = h->tag; *c; c++)
    if (*c < ' ' || *c > '~') *c = '?'; /* a foreign file's bytes, printed below */
  PetscCall(PetscStrcmp(h->tag, tag, &same));
  PetscCheck(same, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: expected section \"%s\", found \"%s\" (not a checkpoint of this version?)", path, tag, h->tag);
  PetscCheck(h->size == (int64_t)size, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"%s\" has elements of %lld bytes, this build's have %zu (written by another build?)", path, tag, (long long)h->size, size);
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadData(FILE *f, const char path[], const RecordHeader *h, void *data)
{
  PetscFunctionBeginUser;
  if (h->count > 0) PetscCheck(fread(data, (size_t)h->size, (size_t)h->count, f) == (size_t)h->count, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: ends inside its section \"%s\" (truncated?)", path, h->tag);
  PetscFunctionReturn(0);
}

PetscErrorCode FNRecordRead(FILE *f, const char path[], const char tag[], size_t size, PetscInt count, void *data)
{
  RecordHeader h;

  PetscFunctionBeginUser;
  PetscCall(ReadHeader(f, path, tag, size, &h));
  PetscCheck(h.count == count, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"%s\" has %lld elements, expected %" PetscInt_FMT " (written for another network?)", path, tag, (long long)h.count, count);
  PetscCall(ReadData(f, path, &h, data));
  PetscFunctionReturn(0);
}

PetscErrorCode FNRecordReadAlloc(FILE *f, const char path[], const char tag[], size_t size, PetscInt max_count, PetscInt *count, void *data)
{
  RecordHeader   h;
  void         **out = (void **)data;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  *out = NULL;
  PetscCall(ReadHeader(f, path, tag, size, &h));
  PetscCheck(h.count >= 0 && h.count <= max_count, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: section \"%s\" has %lld elements, expected 0 to %" PetscInt_FMT, path, tag, (long long)h.count, max_count);
  *count = (PetscInt)h.count;
  if (h.count == 0) PetscFunctionReturn(0);
  PetscCall(PetscMalloc((size_t)h.count * size, out));
  ierr = ReadData(f, path, &h, *out);
  if (ierr) PetscCall(PetscFree(*out));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
