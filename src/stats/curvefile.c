/* Reading stress-strain curves from CSV files: measured curves (one sample
   per file, or one long file with a sample column) and fibrilnet's own
   DIR/curve.csv. Every bad row is reported as FILE:LINE with what is wrong. */
#include "fibrilnet.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <sys/stat.h>

static PetscErrorCode CheckStringLength(const char name[], size_t size)
{
  const char *value;
  PetscBool   set;

  PetscFunctionBeginUser;
  PetscCall(PetscOptionsFindPair(NULL, NULL, name, &value, &set));
  PetscCheck(!set || !value || strlen(value) < size, PETSC_COMM_SELF, PETSC_ERR_ARG_SIZ, "%s: a name of %d characters, expected at most %d", name, (int)strlen(value), (int)size - 1);
  PetscFunctionReturn(0);
}

PetscErrorCode FNCurveFormatFromOptions(MPI_Comm comm, FNCurveFormat *format)
{
  const char *strain_units[] = {"fraction", "percent"};
  const char *stress_units[] = {"MPa", "kPa", "Pa", "GPa"};
  PetscInt    strain_unit, stress_unit;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(format, sizeof(*format)));
  /* PETSc cuts a string to the array it is given without a word: a column
     name as long as the array is refused instead. */
  PetscCall(CheckStringLength("-strain_column", sizeof(format->strain_column)));
  PetscCall(CheckStringLength("-stress_column", sizeof(format->stress_column)));
  PetscCall(CheckStringLength("-sample_column", sizeof(format->sample_column)));
  PetscOptionsBegin(comm, NULL, "Reading curve files (columns by header name or 1-based number)", NULL);
  PetscCall(PetscOptionsString("-strain_column", "Strain column (default: \"strain\" with a header, else column 1)", NULL, format->strain_column, format->strain_column, sizeof(format->strain_column), NULL));
  PetscCall(PetscOptionsString("-stress_column", "Stress column (default: \"stress\" with a header, else column 2)", NULL, format->stress_column, format->stress_column, sizeof(format->stress_column), NULL));
  PetscCall(PetscOptionsString("-sample_column", "Column naming the sample of each row, for one long file of many samples (default: one sample per file)", NULL, format->sample_column, format->sample_column, sizeof(format->sample_column), NULL));
  strain_unit = FN_STRAIN_FRACTION;
  PetscCall(PetscOptionsEList("-strain_unit", "Unit of the strain column", NULL, strain_units, 2, strain_units[strain_unit], &strain_unit, NULL));
  stress_unit = FN_STRESS_MPA;
  PetscCall(PetscOptionsEList("-stress_unit", "Unit of the stress column", NULL, stress_units, 4, stress_units[stress_unit], &stress_unit, NULL));
  PetscOptionsEnd();
  format->strain_unit = (FNStrainUnit)strain_unit;
  format->stress_unit = (FNStressUnit)stress_unit;
  PetscFunctionReturn(0);
}

typedef struct {
  const char *path;
  PetscInt    line_number;
  char        delimiter; /* ',', ';', '\t' or ' ' (runs of blanks) */
  char      **field;
  PetscInt    n_fields, capacity;
} Reader;

/* Splits line in place into r->field (trimmed, surrounding quotes removed). */
static PetscErrorCode Split(Reader *r, char *line)
{
  char *c = line;

  PetscFunctionBeginUser;
  r->n_fields = 0;
  for (;;) {
    char *start, *end;

    if (r->delimiter == ' ')
      while (*c == ' ' || *c == '\t') c++;
    if (r->delimiter == ' ' && !*c) break;
    start = c;
    if (r->delimiter == ' ')
      while (*c && *c != ' ' && *c != '\t') c++;
    else
      while (*c && *c != r->delimiter) c++;
    end = c;
    while (start < end && isspace((unsigned char)*start)) start++;
    while (end > start && isspace((unsigned char)end[-1])) end--;
    if (end - start >= 2 && *start == '"' && end[-1] == '"') {
      start++;
      end--;
    }
    if (r->n_fields == r->capacity) {
      char **grown;
      r->capacity = PetscMax(16, 2 * r->capacity);
      PetscCall(PetscMalloc1(r->capacity, &grown));
      if (r->n_fields) PetscCall(PetscArraycpy(grown, r->field, r->n_fields));
      PetscCall(PetscFree(r->field));
      r->field = grown;
    }
    r->field[r->n_fields++] = start;
    if (!*c) {
      *end = '\0';
      break;
    }
    c++;
    *end = '\0';
  }
  PetscFunctionReturn(0);
}

static PetscBool ParseNumber(const char *s, double *v)
{
  char *end;

  if (!*s) return PETSC_FALSE;
  errno = 0;
  *v    = strtod(s, &end);
  return (PetscBool)(end != s && *end == '\0');
}

/* A header name matches name case-insensitively, also with a trailing unit
   in () or [] left out ("Stress (MPa)" matches "stress"). */
static PetscBool NameMatches(const char *header, const char *name)
{
  size_t n = strlen(header), m = strlen(name);

  if (n == m && !strncasecmp(header, name, n)) return PETSC_TRUE;
  if (n > m && !strncasecmp(header, name, m)) {
    const char *rest = header + m;
    while (*rest == ' ' || *rest == '_') rest++;
    if ((*rest == '(' && header[n - 1] == ')') || (*rest == '[' && header[n - 1] == ']')) return PETSC_TRUE;
  }
  return PETSC_FALSE;
}

static PetscBool IsColumnNumber(const char *s)
{
  if (!*s) return PETSC_FALSE;
  for (const char *c = s; *c; c++)
    if (!isdigit((unsigned char)*c)) return PETSC_FALSE;
  return PETSC_TRUE;
}

/* The 0-based column of spec (name or 1-based number; empty: fallback name
   with a header, fallback_number without). */
static PetscErrorCode ResolveColumn(Reader *r, PetscBool header, const char option[], const char spec[], const char fallback_name[], PetscInt fallback_number, PetscInt *column)
{
  const char *name = spec[0] ? spec : fallback_name;

  PetscFunctionBeginUser;
  if (IsColumnNumber(spec)) {
    long number;

    errno  = 0;
    number = strtol(spec, NULL, 10); /* not atoi(): a number past INT_MAX would be undefined */
    PetscCheck(errno != ERANGE && number >= 1 && number < PETSC_MAX_INT, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "%s %s: columns are numbered from 1 to %d", option, spec, (int)PETSC_MAX_INT - 1);
    *column = (PetscInt)number - 1;
    PetscFunctionReturn(0);
  }
  if (!header) {
    PetscCheck(!spec[0] && fallback_number > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": the file has no header line, so %s \"%s\" cannot be found; give a column number", r->path, r->line_number, option, name);
    *column = fallback_number - 1;
    PetscFunctionReturn(0);
  }
  for (PetscInt i = 0; i < r->n_fields; i++)
    if (NameMatches(r->field[i], name)) {
      *column = i;
      PetscFunctionReturn(0);
    }
  {
    char   list[512] = "";
    size_t used      = 0;
    for (PetscInt i = 0; i < r->n_fields && used + 4 < sizeof(list); i++) used += (size_t)snprintf(list + used, sizeof(list) - used, "%s\"%s\"", i ? ", " : "", r->field[i]);
    SETERRQ(PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": no column \"%s\" in the header (%s: %s); name it with %s", r->path, r->line_number, name, r->n_fields == 1 ? "its field" : "its fields", list, option);
  }
}

typedef struct {
  char      *name;
  PetscInt   n, capacity;
  PetscReal *strain, *stress;
  PetscInt   last_line;
} Group;

static PetscErrorCode GroupAppend(Group *g, PetscReal strain, PetscReal stress, PetscInt line)
{
  PetscFunctionBeginUser;
  if (g->n == g->capacity) {
    PetscReal *e, *s;
    g->capacity = PetscMax(256, 2 * g->capacity);
    PetscCall(PetscMalloc2(g->capacity, &e, g->capacity, &s));
    if (g->n) {
      PetscCall(PetscArraycpy(e, g->strain, g->n));
      PetscCall(PetscArraycpy(s, g->stress, g->n));
    }
    PetscCall(PetscFree2(g->strain, g->stress));
    g->strain = e;
    g->stress = s;
  }
  g->strain[g->n] = strain;
  g->stress[g->n] = stress;
  g->n++;
  g->last_line = line;
  PetscFunctionReturn(0);
}

/* The label of a one-sample file: its name without the directory and the
   extension; for fibrilnet's DIR/curve.csv, the directory's name. */
static PetscErrorCode FileLabel(const char path[], PetscBool directory, char label[], size_t size)
{
  char        copy[PETSC_MAX_PATH_LEN];
  const char *base;
  char       *dot;
  size_t      n;

  PetscFunctionBeginUser;
  PetscCall(PetscStrncpy(copy, path, sizeof(copy)));
  n = strlen(copy);
  while (n > 1 && copy[n - 1] == '/') copy[--n] = '\0';
  if (!directory && n >= 10 && !strcmp(copy + n - 10, "/curve.csv")) {
    copy[n - 10] = '\0';
    directory    = PETSC_TRUE;
  }
  base = strrchr(copy, '/');
  base = base ? base + 1 : copy;
  PetscCall(PetscStrncpy(label, base, size));
  if (!directory && (dot = strrchr(label, '.')) && dot != label) *dot = '\0';
  if (!label[0]) PetscCall(PetscStrncpy(label, path, size));
  PetscFunctionReturn(0);
}

static const PetscReal stress_factor[] = {1, 1e-3, 1e-6, 1e3}; /* to MPa: MPa, kPa, Pa, GPa */

/* What reading one file holds, so that FNCurvesRead() frees it however the
   reading ends. */
typedef struct {
  Reader   r;
  FILE    *file;
  char    *line;
  size_t   line_cap;
  Group   *groups;
  PetscInt n_groups, groups_cap, data_rows;
} CurveFile;

static PetscErrorCode ReadRows(CurveFile *cf, const FNCurveFormat *format, const char path[], const char label[])
{
  Reader   *r = &cf->r;
  ssize_t   length;
  PetscBool header_seen = PETSC_FALSE, first = PETSC_TRUE, by_sample = (PetscBool)(format->sample_column[0] != '\0');
  PetscInt  strain_col = 0, stress_col = 1, sample_col = -1, needed = 2;
  PetscReal strain_factor = format->strain_unit == FN_STRAIN_PERCENT ? 0.01 : 1;

  PetscFunctionBeginUser;
  while ((length = getline(&cf->line, &cf->line_cap, cf->file)) >= 0) {
    char       *c = cf->line;
    double      strain, stress;
    const char *sample_name;
    PetscInt    g;
    PetscBool   strain_ok, stress_ok;
    Group      *group;

    r->line_number++;
    PetscCheck((size_t)length == strlen(cf->line), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": a NUL byte in the line: not a text file", path, r->line_number);
    cf->line[strcspn(cf->line, "\r\n")] = '\0';
    if (r->line_number == 1 && !strncmp(c, "\xEF\xBB\xBF", 3)) c += 3; /* UTF-8 byte-order mark */
    while (*c == ' ' || *c == '\t') c++;
    if (!*c || *c == '#') continue;
    if (first) {
      PetscBool numeric = PETSC_TRUE;
      double    v;

      r->delimiter = strchr(c, ',') ? ',' : strchr(c, ';') ? ';' : strchr(c, '\t') ? '\t' : ' ';
      PetscCall(Split(r, c));
      for (PetscInt i = 0; i < r->n_fields; i++)
        if (!ParseNumber(r->field[i], &v)) numeric = PETSC_FALSE;
      header_seen = (PetscBool)!numeric;
      first       = PETSC_FALSE;
      PetscCall(ResolveColumn(r, header_seen, "-strain_column", format->strain_column, "strain", 1, &strain_col));
      PetscCall(ResolveColumn(r, header_seen, "-stress_column", format->stress_column, "stress", 2, &stress_col));
      if (by_sample) PetscCall(ResolveColumn(r, header_seen, "-sample_column", format->sample_column, format->sample_column, 0, &sample_col));
      needed = PetscMax(strain_col, PetscMax(stress_col, sample_col)) + 1;
      if (header_seen) continue;
    } else
      PetscCall(Split(r, c));
    PetscCheck(r->n_fields >= needed, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": %" PetscInt_FMT " field%s, expected at least %" PetscInt_FMT " (the %s is column %" PetscInt_FMT ")", path, r->line_number, r->n_fields,
               r->n_fields == 1 ? "" : "s", needed,
               needed - 1 == stress_col   ? "stress"
               : needed - 1 == strain_col ? "strain"
                                          : "sample",
               needed);
    /* strtod() sets ERANGE on underflow too (a tiny number reads as nearly 0,
       as it should); overflow gives inf, which isfinite() refuses. */
    strain_ok = ParseNumber(r->field[strain_col], &strain);
    PetscCheck(strain_ok, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": expected a number for the strain (column %" PetscInt_FMT "), found \"%.30s\"", path, r->line_number, strain_col + 1, r->field[strain_col]);
    PetscCheck(isfinite(strain), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": the strain is %.30s, expected a finite number", path, r->line_number, r->field[strain_col]);
    stress_ok = ParseNumber(r->field[stress_col], &stress);
    PetscCheck(stress_ok, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": expected a number for the stress (column %" PetscInt_FMT "), found \"%.30s\"", path, r->line_number, stress_col + 1, r->field[stress_col]);
    PetscCheck(isfinite(stress), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": the stress is %.30s, expected a finite number", path, r->line_number, r->field[stress_col]);
    strain *= strain_factor;
    stress *= stress_factor[format->stress_unit];
    sample_name = by_sample ? r->field[sample_col] : label;
    PetscCheck(sample_name[0], PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": empty sample name (column %" PetscInt_FMT ")", path, r->line_number, sample_col + 1);
    for (g = 0; g < cf->n_groups; g++)
      if (!strcmp(cf->groups[g].name, sample_name)) break;
    if (g == cf->n_groups) {
      if (cf->n_groups == cf->groups_cap) {
        Group *grown;
        cf->groups_cap = PetscMax(8, 2 * cf->groups_cap);
        PetscCall(PetscCalloc1(cf->groups_cap, &grown));
        if (cf->n_groups) PetscCall(PetscArraycpy(grown, cf->groups, cf->n_groups));
        PetscCall(PetscFree(cf->groups));
        cf->groups = grown;
      }
      PetscCall(PetscStrallocpy(sample_name, &cf->groups[cf->n_groups].name));
      cf->n_groups++;
    }
    group = &cf->groups[g];
    PetscCheck(!group->n || strain >= group->strain[group->n - 1], PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "%s:%" PetscInt_FMT ": strain %g is below the previous row's %g (line %" PetscInt_FMT ")%s%.64s; analyze reads the loading branch, where strain never decreases", path, r->line_number, strain / strain_factor,
               group->n ? group->strain[group->n - 1] / strain_factor : 0.0, group->last_line, by_sample ? " of sample " : "", by_sample ? sample_name : "");
    PetscCall(GroupAppend(group, strain, stress, r->line_number));
    cf->data_rows++;
  }
  PetscCheck(!ferror(cf->file), PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "%s: cannot read: %s", path, strerror(errno));
  PetscCheck(cf->data_rows > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: no data rows (%" PetscInt_FMT " line%s, all comments, blank or a header)", path, r->line_number, r->line_number == 1 ? "" : "s");
  PetscFunctionReturn(0);
}

/* A file that is rejected leaves nothing behind: the file is closed, the rows
   read are freed and *n_curves, *curves are as they were. */
PetscErrorCode FNCurvesRead(const char path_given[], const FNCurveFormat *format, PetscInt *n_curves, FNCurve **curves)
{
  char           path[PETSC_MAX_PATH_LEN], label[PETSC_MAX_PATH_LEN];
  struct stat    st;
  CurveFile      cf;
  PetscBool      directory;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  PetscCall(PetscMemzero(&cf, sizeof(cf)));
  directory = (PetscBool)(stat(path_given, &st) == 0 && S_ISDIR(st.st_mode));
  if (directory)
    PetscCall(PetscSNPrintf(path, sizeof(path), "%s/curve.csv", path_given));
  else
    PetscCall(PetscStrncpy(path, path_given, sizeof(path)));
  PetscCall(FileLabel(path_given, directory, label, sizeof(label)));
  cf.file = fopen(path, "r");
  PetscCheck(cf.file, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open curve file %s: %s", path, strerror(errno));
  cf.r.path = path;
  ierr      = ReadRows(&cf, format, path, label);
  fclose(cf.file);
  free(cf.line);
  PetscCall(PetscFree(cf.r.field));
  if (!ierr) {
    FNCurve *grown;
    PetscCall(PetscMalloc1(*n_curves + cf.n_groups, &grown));
    if (*n_curves) PetscCall(PetscArraycpy(grown, *curves, *n_curves));
    PetscCall(PetscFree(*curves));
    *curves = grown;
  }
  for (PetscInt g = 0; g < cf.n_groups; g++) {
    if (!ierr) PetscCall(FNCurveCreate(cf.groups[g].name, path, cf.groups[g].n, cf.groups[g].strain, cf.groups[g].stress, &(*curves)[(*n_curves)++]));
    PetscCall(PetscFree(cf.groups[g].name));
    PetscCall(PetscFree2(cf.groups[g].strain, cf.groups[g].stress));
  }
  PetscCall(PetscFree(cf.groups));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}
