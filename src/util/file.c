#include "fibrilnet.h"
#include <errno.h>

PetscErrorCode FNFileWriteTemporary(const char path[], FNFileWriter writer, const void *ctx)
{
  FILE          *f;
  PetscErrorCode ierr;
  int            failed, error = 0;

  PetscFunctionBeginUser;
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
  PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s.tmp", path));
  PetscCall(FNFileWriteTemporary(tmp, writer, ctx));
  if (rename(tmp, path)) {
    const int error = errno;
    (void)remove(tmp);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s: %s", tmp, path, strerror(error));
  }
  PetscFunctionReturn(0);
}
