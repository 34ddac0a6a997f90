/* fibrilnet <command> [PETSc options] */
#include "fibrilnet.h"
#include <slepcsys.h>

static const char help[] = "fibrilnet: quasi-static tensile tests of cross-linked collagen fibril networks.\n"
                           "Usage: fibrilnet <command> [options]; commands: generate, energy, ramp, ensemble, analyze, export.\n"
                           "Units of every option and file: um (length), uN (force), pJ (energy), N/m (stiffness), MPa (stress).\n"
                           "Run 'fibrilnet <command> -help' for the options of a command.\n";

typedef struct {
  const char *name;
  PetscErrorCode (*run)(void);
  const char *summary;
} Command;

static const Command commands[] = {
    {"generate", FNCommandGenerate, "build a network and write it to a network file (-net_out)"},
    {"energy", FNCommandEnergy, "print each energy term, the total and the gradient norm of a network (-net)"},
    {"ramp", FNCommandRamp, "quasi-static strain ramp of a network (-net or generated), results in -out DIR"},
    {"export", FNCommandExport, "write a network as LAMMPS data and input scripts (-out DIR)"},
    {"ensemble", FNCommandEnsemble, "many samples (-samples M, seeds -seed + i) run to failure, with their statistics and plots in -out DIR"},
    {"analyze", FNCommandAnalyze, "statistics of stress-strain curves (-curves FILE,...): E*, sigma_c, Weibull, regression, plots in -out DIR"},
};

/* Outside the factorisation (solve/cholmod.c, -cholmod_factor_threads) BLAS
   runs on one thread, whatever OPENBLAS_NUM_THREADS or OMP_NUM_THREADS say:
   OpenBLAS splits dot products, norms and symv across its threads, which
   changes their rounding (a run's numbers would depend on the environment),
   and its threads busy-wait beside CHOLMOD's many small BLAS calls (measured
   here: most of the run in system time, several times slower). Weak: any
   BLAS links. */
extern void openblas_set_num_threads(int) __attribute__((weak));

/* Bad input is reported as one line on stderr; -fn_traceback gives PETSc's full trace. */
static PetscErrorCode OneLineErrorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p, const char *mess, void *ctx)
{
  (void)comm;
  (void)line;
  (void)fun;
  (void)file;
  (void)ctx;
  if (p == PETSC_ERROR_INITIAL) {
    char named[1024];
    FNOptionsNameInMessage(mess, named, sizeof(named)); /* PETSc's "Input string x has no numeric value": which option */
    fprintf(stderr, "fibrilnet: %s\n", named[0] ? named : "error");
  }
  return n;
}

/* An option typed on the command line but never read is most likely a typo:
   say so. (Options files serve several commands, so their leftovers are not.) */
static PetscErrorCode WarnUnusedOptions(int argc, char **argv)
{
  PetscInt n;
  char   **names, **values;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  for (PetscInt i = 0; i < n; i++)
    for (int a = 1; a < argc; a++)
      if (argv[a][0] == '-' && !strcasecmp(argv[a] + 1, names[i])) {
        fprintf(stderr, "fibrilnet: warning: option -%s was given but not used by this command (misspelled?)\n", names[i]);
        break;
      }
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  PetscFunctionReturn(0);
}

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
/* make SAN=1: a command that fails exits at once, and PETSc's error path
   (PetscCall returns at the first error) frees nothing on the way out, as in
   PETSc itself, so what a failed command held is not reported as leaked.
   Leaks are checked on every run that succeeds, an ensemble whose samples
   fail included (those must free what they built: it goes on). */
static int command_failed;
int        __lsan_is_turned_off(void)
{
  return command_failed;
}
#endif

static void Usage(FILE *f)
{
  fprintf(f, "%s\n", help);
  for (size_t c = 0; c < PETSC_STATIC_ARRAY_LENGTH(commands); c++) fprintf(f, "  %-9s %s\n", commands[c].name, commands[c].summary);
}

int main(int argc, char **argv)
{
  const Command *command = NULL;
  PetscErrorCode ierr;
  PetscBool      traceback = PETSC_FALSE;

  if (argc < 2 || argv[1][0] == '-') {
    Usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 1 : 0;
  }
  for (size_t c = 0; c < PETSC_STATIC_ARRAY_LENGTH(commands); c++)
    if (!strcmp(argv[1], commands[c].name)) command = &commands[c];
  if (!command) {
    fprintf(stderr, "fibrilnet: unknown command \"%s\"; expected one of", argv[1]);
    for (size_t c = 0; c < PETSC_STATIC_ARRAY_LENGTH(commands); c++) fprintf(stderr, "%s %s", c ? "," : "", commands[c].name);
    fprintf(stderr, "\n");
    return 1;
  }
  /* The command name is not a PETSc option: drop it from argv. */
  argv[1] = argv[0];
  argc--;
  argv++;
  if (openblas_set_num_threads) openblas_set_num_threads(1);
  /* SLEPc (the stability check's eigensolver) initialises PETSc too. */
  ierr = SlepcInitialize(&argc, &argv, NULL, help);
  if (ierr) return 1;
  ierr = PetscOptionsGetBool(NULL, NULL, "-fn_traceback", &traceback, NULL);
  if (!ierr && !traceback) ierr = PetscPushErrorHandler(OneLineErrorHandler, NULL);
  if (!ierr) ierr = command->run();
  if (!ierr) ierr = WarnUnusedOptions(argc, argv);
  if (ierr) {
#if defined(__SANITIZE_ADDRESS__)
    command_failed = 1;
#endif
    SlepcFinalize();
    return 1;
  }
  /* PETSc frees a pushed handler only when it is popped (-malloc_dump
     listed it as unfreed). */
  if (!traceback) ierr = PetscPopErrorHandler();
  if (!ierr) ierr = SlepcFinalize();
  return ierr ? 1 : 0;
}
