#include "fibrilnet.h"
#include <errno.h>
#include <sys/stat.h>
#include <sys/types.h>

static PetscBool writing = PETSC_TRUE;

void FNFileSetWriting(PetscBool on)
{
  writing = on;
}

PetscErrorCode FNFileWriteTemporary(const char path[], FNFileWriter writer, const void *ctx)
{
  FILE          *f;
  PetscErrorCode ierr;
  int            failed, error = 0;

  PetscFunctionBeginUser;
  if (!writing) PetscFunctionReturn(0);
  f = fopen(path, "w");
  PetscCheck(f, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open %s for writing: %s", path, strerror(errno));
  /* The writer's error is passed on only after the file is closed and removed. */
  ierr   = writer(f, ctx);
  failed = ferror(f);
  if (failed) error = errno;
  if (fclose(f) != 0 && !failed) {
    failed = 1;
    error  = errno;
  }
  if (ierr || failed) (void)remove(path);
  PetscCall(ierr);
  PetscCheck(!failed, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot write %s: %s", path, strerror(error));
  PetscFunctionReturn(0);
}

PetscErrorCode FNFileWrite(const char path[], FNFileWriter writer, const void *ctx)
{
  char tmp[PETSC_MAX_PATH_LEN];

  PetscFunctionBeginUser;
  if (!writing) PetscFunctionReturn(0);
  PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s.tmp", path));
  PetscCall(FNFileWriteTemporary(tmp, writer, ctx));
  if (rename(tmp, path)) {
    const int error = errno;
    (void)remove(tmp);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s: %s", tmp, path, strerror(error));
  }
  PetscFunctionReturn(0);
}

/* mkdir -p: creates dir and any missing parents. */
PetscErrorCode FNMakeDirectory(const char dir[])
{
  char        path[PETSC_MAX_PATH_LEN];
  size_t      length;
  struct stat st;

  PetscFunctionBeginUser;
  PetscCall(PetscStrlen(dir, &length));
  PetscCheck(length > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-out: empty directory name");
  PetscCheck(length < sizeof(path), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-out %s: path too long", dir);
  PetscCall(PetscStrncpy(path, dir, sizeof(path)));
  for (size_t i = 1; i <= length; i++) {
    if (path[i] != '/' && path[i] != '\0') continue;
    path[i] = '\0';
    if (mkdir(path, 0777) != 0) PetscCheck(errno == EEXIST, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-out %s: cannot create directory %s: %s", dir, path, strerror(errno));
    if (i < length) path[i] = '/';
  }
  PetscCheck(stat(dir, &st) == 0 && S_ISDIR(st.st_mode), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-out %s: not a directory", dir);
  PetscFunctionReturn(0);
}
