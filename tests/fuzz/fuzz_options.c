/* libFuzzer target: options from outside (the command line, -options_file),
   above all the lists: the input is inserted as an options string and read as
   the commands read it. Checked: a list is read whole (the length counted by
   FNOptionsListLength holds every value PETSc's array reader finds), a list
   longer than its limit is an error naming it, -terms and the term parameters
   (FNEnergyCreate), the curve-file options. A rejected value is normal; its
   message must be one line that starts with the option's name. */
#include "fuzz.h"

static FNNetwork net; /* two fibrils of three nodes, one link */

static const char network_text[] = "# fibrilnet network 1\nbox 2 3 2\nfibrils 2\nnodes 6\n"
                                   "0.5 0.1 1 0 1\n0.5 1.5 1 0 0\n0.5 2.9 1 0 2\n1.5 0.1 1 1 1\n1.5 1.5 1 1 0\n1.5 2.9 1 1 2\n"
                                   "segments 4\n0 1 1.4\n1 2 1.4\n3 4 1.4\n4 5 1.4\n"
                                   "links 1\n1 4 0 3 1 0 5 1.7 2 3 1.7 2 5 1\n";

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
  (void)argc;
  (void)argv;
  FuzzInitialize();
  FuzzWriteFile((const uint8_t *)network_text, sizeof(network_text) - 1);
  fuzz_prefix[0] = fuzz_path;
  if (FNNetworkRead(PETSC_COMM_SELF, fuzz_path, &net)) abort();
  fuzz_prefix[0]     = "-";
  fuzz_option_inside = PETSC_TRUE;
  return 0;
}

/* Reads a list of reals as ramp (-strain_path), `ramp` (-observe_strains,
   -snapshot_strains) and generate (-box) do; a value PETSc would find beyond
   the counted length is a list not read whole. */
static void RealList(const char name[], PetscInt max)
{
  PetscInt    n, n_all;
  PetscReal  *values, *all;
  PetscBool   set;
  const char *value;

  if (max && FNOptionsCheckListLength(name, max, "limit")) return;
  if (FNOptionsListLength(name, &n)) abort();
  if (FNOptionsCheckRealList(name)) return;
  if (PetscMalloc1(PetscMax(n, 1), &values)) abort();
  if (PetscOptionsGetRealArray(NULL, NULL, name, values, &n, &set)) abort();
  if (PetscOptionsFindPair(NULL, NULL, name, &value, &set)) abort();
  n_all = value ? (PetscInt)strlen(value) + 1 : 1;
  if (PetscMalloc1(n_all, &all)) abort();
  if (PetscOptionsGetRealArray(NULL, NULL, name, all, &n_all, &set)) abort();
  if (n_all != n) {
    fprintf(stderr, "finding: %s read as %d values, PETSc finds %d\n", name, (int)n, (int)n_all);
    abort();
  }
  for (PetscInt i = 0; i < n; i++)
    if (values[i] != all[i] && !(values[i] != values[i] && all[i] != all[i])) abort();
  PetscFree(values);
  PetscFree(all);
}

/* Reads a list of strings as analyze (-curves) and the energy (-terms) do. */
static void StringList(const char name[], PetscInt max)
{
  PetscInt  n, n_all;
  char    **values, **all;
  PetscBool set;

  if (max && FNOptionsCheckListLength(name, max, "limit")) return;
  if (FNOptionsListLength(name, &n)) abort();
  n = PetscMax(n, 1);
  if (PetscCalloc1(n, &values)) abort();
  if (PetscOptionsGetStringArray(NULL, NULL, name, values, &n, &set)) abort();
  n_all = 4096;
  if (PetscCalloc1(n_all, &all)) abort();
  if (PetscOptionsGetStringArray(NULL, NULL, name, all, &n_all, &set)) abort();
  if (set && n_all != n) {
    fprintf(stderr, "finding: %s read as %d values, PETSc finds %d\n", name, (int)n, (int)n_all);
    abort();
  }
  for (PetscInt i = 0; i < n_all; i++) PetscFree(all[i]);
  for (PetscInt i = 0; i < n && set; i++) PetscFree(values[i]);
  PetscFree(values);
  PetscFree(all);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char         *text;
  FNEnergy      energy = NULL;
  FNCurveFormat format;

  if (size > 4096) return 0;
  text = (char *)malloc(size + 1);
  memcpy(text, data, size);
  text[size] = '\0';
  /* Options that act on the process or read other files are not input to these readers. */
  if (strstr(text, "options_file") || strstr(text, "yaml") || strstr(text, "prefix_p") || strstr(text, "help") || strchr(text, '\n')) {
    free(text);
    return 0;
  }
  if (PetscOptionsClear(NULL)) abort();
  if (PetscOptionsInsertString(NULL, text)) { /* PETSc's own parser refused it */
    free(text);
    return 0;
  }
  free(text);
  RealList("-strain_path", 0);
  RealList("-observe_strains", 0);
  RealList("-snapshot_strains", 0);
  RealList("-box", 3);
  StringList("-curves", 0);
  StringList("-terms", 4);
  if (!FNCurveFormatFromOptions(PETSC_COMM_SELF, &format)) {
    /* column names are NUL-terminated within their arrays */
    if (!memchr(format.strain_column, 0, sizeof(format.strain_column)) || !memchr(format.sample_column, 0, sizeof(format.sample_column))) abort();
  }
  if (!FNEnergyCreate(net, &energy))
    if (FNEnergyDestroy(&energy)) abort();
  if (PetscOptionsClear(NULL)) abort();
  return 0;
}
