/* The plain-text network file (format in doc/files.md). Reading checks every
   record and names the file line at fault; writing goes through a temporary
   file and a rename, so an existing file is never left half-written. */
#include "fibrilnet.h"
#include <ctype.h>
#include <errno.h>
#include <sys/stat.h>

#define FN_NETFILE_HEADER "# fibrilnet network 1"

/* What the reader holds is in here, so that FNNetworkRead() frees it however
   the reading ends. */
typedef struct {
  FILE       *file;
  const char *path;
  off_t       size; /* of the file, bytes */
  PetscInt    line_number;
  char       *line; /* getline()'s buffer */
  size_t      capacity;
  char       *cursor;
  PetscInt   *key, *segments_at_node;
} Reader;

/* Next line that is not a comment or blank; *found is false at end of file. */
static PetscErrorCode NextLine(Reader *r, PetscBool *found)
{
  ssize_t length;

  PetscFunctionBeginUser;
  *found = PETSC_FALSE;
  while ((length = getline(&r->line, &r->capacity, r->file)) >= 0) {
    char *c = r->line;
    r->line_number++;
    PetscCheck((size_t)length == strlen(r->line), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": a NUL byte in the line: not a text file", r->path, r->line_number);
    r->line[strcspn(r->line, "\r\n")] = '\0';
    while (*c == ' ' || *c == '\t') c++;
    if (*c == '\0' || *c == '#') continue;
    r->cursor = c;
    *found    = PETSC_TRUE;
    break;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ExpectLine(Reader *r, const char what[])
{
  PetscBool found;

  PetscFunctionBeginUser;
  PetscCall(NextLine(r, &found));
  PetscCheck(found, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": file ends where %s was expected", r->path, r->line_number, what);
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadReal(Reader *r, const char what[], PetscReal *value)
{
  char  *end;
  double v;

  PetscFunctionBeginUser;
  errno = 0;
  v     = strtod(r->cursor, &end);
  PetscCheck(end != r->cursor && (*end == '\0' || isspace((unsigned char)*end)), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": expected a number for %s, found \"%.20s\"", r->path, r->line_number, what, r->cursor);
  /* strtod() sets ERANGE on underflow too: a tiny number reads as (nearly) 0, as it should; overflow gives inf. */
  PetscCheck(!PetscIsInfOrNanReal((PetscReal)v), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": %s is %g, expected a finite number", r->path, r->line_number, what, v);
  r->cursor = end;
  *value    = (PetscReal)v;
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadInt(Reader *r, const char what[], PetscInt low, PetscInt high, PetscInt *value)
{
  char *end;
  long  v;

  PetscFunctionBeginUser;
  errno = 0;
  v     = strtol(r->cursor, &end, 10);
  PetscCheck(end != r->cursor && (*end == '\0' || isspace((unsigned char)*end)) && errno != ERANGE, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": expected an integer for %s, found \"%.20s\"", r->path, r->line_number, what,
             r->cursor);
  PetscCheck(v >= low && v <= high, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": %s is %ld, expected %" PetscInt_FMT " to %" PetscInt_FMT, r->path, r->line_number, what, v, low, high);
  r->cursor = end;
  *value    = (PetscInt)v;
  PetscFunctionReturn(0);
}

static PetscErrorCode ExpectEndOfLine(Reader *r)
{
  PetscFunctionBeginUser;
  while (isspace((unsigned char)*r->cursor)) r->cursor++;
  PetscCheck(*r->cursor == '\0', PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": unexpected text \"%.20s\" at the end of the line", r->path, r->line_number, r->cursor);
  PetscFunctionReturn(0);
}

/* "keyword <count>" of records of fields numbers each (0: records that are not
   lines). A record takes at least 2 * fields bytes (a character and a separator
   per field), so a count the rest of the file cannot hold is an error here,
   before anything is allocated for it. */
static PetscErrorCode ReadCount(Reader *r, const char keyword[], PetscInt fields, PetscInt *count)
{
  const size_t n = strlen(keyword);

  PetscFunctionBeginUser;
  PetscCall(ExpectLine(r, keyword));
  PetscCheck(!strncmp(r->cursor, keyword, n) && isspace((unsigned char)r->cursor[n]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": expected \"%s <count>\", found \"%.20s\"", r->path, r->line_number, keyword, r->cursor);
  r->cursor += n;
  PetscCall(ReadInt(r, keyword, 0, PETSC_MAX_INT / 16, count));
  PetscCall(ExpectEndOfLine(r));
  if (fields > 0) {
    const off_t     here = ftello(r->file), left = here >= 0 && r->size > here ? r->size - here : 0;
    const long long most = ((long long)left + 1) / (2 * fields);
    PetscCheck(*count <= most, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": %s %" PetscInt_FMT ", but the %lld bytes left in the file hold at most %lld such lines", r->path, r->line_number, keyword, *count, (long long)left,
               most);
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadPositiveLength(Reader *r, const char what[], PetscReal *value)
{
  PetscFunctionBeginUser;
  PetscCall(ReadReal(r, what, value));
  PetscCheck(*value > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": %s is %g, expected a positive length", r->path, r->line_number, what, (double)*value);
  PetscFunctionReturn(0);
}

/* Two nodes of one element must not coincide: the element's direction would be undefined. */
static PetscErrorCode CheckDistinct(Reader *r, FNNetwork net, PetscInt p, PetscInt q, const char what[])
{
  PetscReal d2 = 0;

  PetscFunctionBeginUser;
  PetscCheck(p != q, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": %s joins node %" PetscInt_FMT " to itself", r->path, r->line_number, what, p);
  for (PetscInt k = 0; k < 3; k++) d2 += PetscSqr(net->x[3 * p + k] - net->x[3 * q + k]);
  PetscCheck(d2 > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": %s joins nodes %" PetscInt_FMT " and %" PetscInt_FMT " at the same position (zero length)", r->path, r->line_number, what, p, q);
  PetscFunctionReturn(0);
}

static int ComparePairs(const void *a, const void *b)
{
  const PetscInt *x = (const PetscInt *)a, *y = (const PetscInt *)b;
  for (int k = 0; k < 2; k++)
    if (x[k] != y[k]) return x[k] < y[k] ? -1 : 1;
  return 0;
}

/* sorted[3*e] = (smaller node, larger node, line) for each element; duplicates are an error. */
static PetscErrorCode CheckNoDuplicates(const char path[], PetscInt n, PetscInt *sorted, const char what[])
{
  PetscFunctionBeginUser;
  qsort(sorted, (size_t)n, 3 * sizeof(PetscInt), ComparePairs);
  for (PetscInt e = 1; e < n; e++)
    PetscCheck(ComparePairs(&sorted[3 * e], &sorted[3 * (e - 1)]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": duplicate %s between nodes %" PetscInt_FMT " and %" PetscInt_FMT " (also on line %" PetscInt_FMT ")", path,
               PetscMax(sorted[3 * e + 2], sorted[3 * e - 1]), what, sorted[3 * e], sorted[3 * e + 1], PetscMin(sorted[3 * e + 2], sorted[3 * e - 1]));
  PetscFunctionReturn(0);
}

static PetscErrorCode ReadNetwork(Reader *r, FNNetwork net)
{
  PetscInt n_nodes, n_segments, n_links, fibrils_line, *key, *segments_at_node;

  PetscFunctionBeginUser;
  PetscCall(ExpectLine(r, "box"));
  PetscCheck(!strncmp(r->cursor, "box", 3) && isspace((unsigned char)r->cursor[3]), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": expected \"box <Lx> <Ly> <Lz>\", found \"%.20s\"", r->path, r->line_number, r->cursor);
  r->cursor += 3;
  for (PetscInt k = 0; k < 3; k++) PetscCall(ReadPositiveLength(r, "a box side", &net->box[k]));
  PetscCall(ExpectEndOfLine(r));
  PetscCall(ReadCount(r, "fibrils", 0, &net->n_fibrils));
  fibrils_line = r->line_number;

  PetscCall(ReadCount(r, "nodes", 5, &n_nodes));
  /* Every fibril has nodes: more fibrils than nodes is a wrong count (and
     whatever is kept per fibril would be sized by it). */
  PetscCheck(net->n_fibrils <= n_nodes, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": fibrils %" PetscInt_FMT ", more than the %" PetscInt_FMT " nodes", r->path, fibrils_line, net->n_fibrils, n_nodes);
  PetscCall(FNNetworkAllocateNodes(net, n_nodes));
  for (PetscInt n = 0; n < n_nodes; n++) {
    PetscCall(ExpectLine(r, "a node line"));
    for (PetscInt k = 0; k < 3; k++) PetscCall(ReadReal(r, "a node coordinate", &net->x[3 * n + k]));
    PetscCall(ReadInt(r, "the fibril index", 0, net->n_fibrils - 1, &net->fibril[n]));
    PetscCall(ReadInt(r, "the grip (0 free, 1 fixed, 2 moving)", 0, 2, &net->grip[n]));
    PetscCall(ExpectEndOfLine(r));
  }

  PetscCall(ReadCount(r, "segments", 3, &n_segments));
  PetscCall(FNNetworkAllocateSegments(net, n_segments));
  PetscCall(PetscCalloc1(3 * PetscMax(n_segments, 1), &r->key));
  PetscCall(PetscCalloc1(PetscMax(n_nodes, 1), &r->segments_at_node));
  key              = r->key;
  segments_at_node = r->segments_at_node;
  for (PetscInt s = 0; s < n_segments; s++) {
    PetscInt *seg = &net->segment[2 * s];
    PetscCall(ExpectLine(r, "a segment line"));
    PetscCall(ReadInt(r, "a segment node", 0, n_nodes - 1, &seg[0]));
    PetscCall(ReadInt(r, "a segment node", 0, n_nodes - 1, &seg[1]));
    PetscCall(ReadPositiveLength(r, "the segment rest length", &net->segment_rest[s]));
    PetscCall(ExpectEndOfLine(r));
    PetscCall(CheckDistinct(r, net, seg[0], seg[1], "the segment"));
    PetscCheck(net->fibril[seg[0]] == net->fibril[seg[1]], PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
               "%s:%" PetscInt_FMT ": the segment joins nodes %" PetscInt_FMT " and %" PetscInt_FMT " of different fibrils (%" PetscInt_FMT ", %" PetscInt_FMT ")", r->path, r->line_number, seg[0], seg[1], net->fibril[seg[0]], net->fibril[seg[1]]);
    for (PetscInt side = 0; side < 2; side++)
      PetscCheck(++segments_at_node[seg[side]] <= 2, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": node %" PetscInt_FMT " is in a third segment; fibrils must be chains", r->path, r->line_number, seg[side]);
    key[3 * s]     = PetscMin(seg[0], seg[1]);
    key[3 * s + 1] = PetscMax(seg[0], seg[1]);
    key[3 * s + 2] = r->line_number;
  }
  PetscCall(CheckNoDuplicates(r->path, n_segments, key, "segment"));
  PetscCall(PetscFree(r->key));
  PetscCall(PetscFree(r->segments_at_node));

  PetscCall(ReadCount(r, "links", 2 + 3 * FN_LINK_SPRINGS, &n_links));
  PetscCall(FNNetworkAllocateLinks(net, n_links));
  PetscCall(PetscMalloc1(3 * PetscMax(n_links, 1), &r->key));
  key = r->key;
  for (PetscInt l = 0; l < n_links; l++) {
    PetscInt *centre = &net->link_centre[2 * l];
    PetscCall(ExpectLine(r, "a link line"));
    PetscCall(ReadInt(r, "a link centre node", 0, n_nodes - 1, &centre[0]));
    PetscCall(ReadInt(r, "a link centre node", 0, n_nodes - 1, &centre[1]));
    PetscCheck(net->fibril[centre[0]] != net->fibril[centre[1]], PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": self-link: centre nodes %" PetscInt_FMT " and %" PetscInt_FMT " are on the same fibril %" PetscInt_FMT, r->path,
               r->line_number, centre[0], centre[1], net->fibril[centre[0]]);
    for (PetscInt k = 0; k < FN_LINK_SPRINGS; k++) {
      PetscInt *spring = &net->link_spring[2 * (FN_LINK_SPRINGS * l + k)];
      PetscCall(ReadInt(r, "a link spring node", 0, n_nodes - 1, &spring[0]));
      PetscCall(ReadInt(r, "a link spring node", 0, n_nodes - 1, &spring[1]));
      PetscCall(ReadPositiveLength(r, "a link spring rest length", &net->link_rest[FN_LINK_SPRINGS * l + k]));
      PetscCall(CheckDistinct(r, net, spring[0], spring[1], "a link spring"));
    }
    PetscCall(ExpectEndOfLine(r));
    key[3 * l]     = PetscMin(centre[0], centre[1]);
    key[3 * l + 1] = PetscMax(centre[0], centre[1]);
    key[3 * l + 2] = r->line_number;
  }
  PetscCall(CheckNoDuplicates(r->path, n_links, key, "link"));
  PetscCall(PetscFree(r->key));
  {
    PetscBool more;
    PetscCall(NextLine(r, &more));
    PetscCheck(!more, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s:%" PetscInt_FMT ": unexpected text after the %" PetscInt_FMT " links: \"%.20s\"", r->path, r->line_number, n_links, r->cursor);
  }
  PetscCall(FNNetworkFinalize(net));
  PetscFunctionReturn(0);
}

/* A file that is rejected leaves nothing behind: the file is closed, what was
   read is freed and *net is NULL (an ensemble goes on after a failed sample). */
PetscErrorCode FNNetworkRead(MPI_Comm comm, const char path[], FNNetwork *net)
{
  Reader         r = {NULL, path, 0, 0, NULL, 0, NULL, NULL, NULL};
  struct stat    st;
  PetscErrorCode ierr;

  PetscFunctionBeginUser;
  (void)comm;
  *net   = NULL;
  r.file = fopen(path, "r");
  PetscCheck(r.file, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open network file %s: %s", path, strerror(errno));
  r.size = fstat(fileno(r.file), &st) == 0 && S_ISREG(st.st_mode) ? st.st_size : (off_t)1 << 62; /* a pipe: no bound */
  ierr   = FNNetworkCreate(net);
  if (!ierr) ierr = ReadNetwork(&r, *net);
  fclose(r.file);
  free(r.line);
  PetscCall(PetscFree(r.key));
  PetscCall(PetscFree(r.segments_at_node));
  if (ierr) PetscCall(FNNetworkDestroy(net));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteNetwork(FILE *f, const void *ctx)
{
  const FNNetwork net = (const FNNetwork)ctx;

  PetscFunctionBeginUser;
  fprintf(f, FN_NETFILE_HEADER "\n# units: um; grip 0 free, 1 fixed, 2 moving\n");
  fprintf(f, "box %.17g %.17g %.17g\n", (double)net->box[0], (double)net->box[1], (double)net->box[2]);
  fprintf(f, "fibrils %" PetscInt_FMT "\n", net->n_fibrils);
  fprintf(f, "nodes %" PetscInt_FMT "\n", net->n_nodes);
  for (PetscInt n = 0; n < net->n_nodes; n++) fprintf(f, "%.17g %.17g %.17g %" PetscInt_FMT " %" PetscInt_FMT "\n", (double)net->x[3 * n], (double)net->x[3 * n + 1], (double)net->x[3 * n + 2], net->fibril[n], net->grip[n]);
  /* Broken elements are left out: the file is the network as it now is (a
     node that lost a segment no longer carries the bending terms there). */
  PetscInt intact_segments = 0, intact_links = 0;
  for (PetscInt s = 0; s < net->n_segments; s++) intact_segments += !net->segment_broken[s];
  for (PetscInt l = 0; l < net->n_links; l++) intact_links += !net->link_broken[l];
  fprintf(f, "segments %" PetscInt_FMT "\n", intact_segments);
  for (PetscInt s = 0; s < net->n_segments; s++)
    if (!net->segment_broken[s]) fprintf(f, "%" PetscInt_FMT " %" PetscInt_FMT " %.17g\n", net->segment[2 * s], net->segment[2 * s + 1], (double)net->segment_rest[s]);
  fprintf(f, "links %" PetscInt_FMT "\n", intact_links);
  for (PetscInt l = 0; l < net->n_links; l++) {
    if (net->link_broken[l]) continue;
    fprintf(f, "%" PetscInt_FMT " %" PetscInt_FMT, net->link_centre[2 * l], net->link_centre[2 * l + 1]);
    for (PetscInt k = 0; k < FN_LINK_SPRINGS; k++) {
      const PetscInt s = FN_LINK_SPRINGS * l + k;
      fprintf(f, " %" PetscInt_FMT " %" PetscInt_FMT " %.17g", net->link_spring[2 * s], net->link_spring[2 * s + 1], (double)net->link_rest[s]);
    }
    fprintf(f, "\n");
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FNNetworkWrite(FNNetwork net, const char path[])
{
  PetscFunctionBeginUser;
  PetscCall(FNFileWrite(path, WriteNetwork, net));
  PetscFunctionReturn(0);
}
