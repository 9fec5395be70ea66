/* qtrace: run the qhull inside libmujoco 4.0.1 (x86_64 Linux wheel) on a point file, as mjCMesh::MakeGraph
 * runs it ("qhull Qt"), with extra qhull options such as trace levels ("T1".."T4"), and print qhull's trace
 * to stderr. A development aid for the Rust port in crates/impedance-core/src/geometry/hull (never built by
 * cargo, never part of the engine): it shows qhull's own decisions (qh_addpoint order, horizons, merges,
 * triangulation) for the exact points our hull builder receives.
 *
 * libmujoco links qhull statically and does not export it, but its symbol table keeps the local symbols: the
 * functions are found at the library's load address plus their `nm` offsets. qhT is on MakeGraph's stack;
 * the few fields set here are at the offsets MakeGraph's machine code uses (libmujoco.so.4.0.1, x86_64):
 *   qh->errexit (jmp_buf) 0x788, qh->NOerrexit 0xaa0, qh->num_facets 0xa08, qh->num_vertices 0xa0c,
 *   qh->qhmem.ferr 0xd18.
 * Another MuJoCo build needs these offsets re-read (objdump -d of _ZN7mjCMesh9MakeGraphEPKd).
 *
 * Usage: qtrace LIBMUJOCO OFFSETS POINTS [QHULL OPTIONS]
 *   OFFSETS: `nm LIBMUJOCO | grep ' qh_'` output; POINTS: the point count, then 3 hex f64 bit patterns a
 *   point (the format of the ignored test geometry::hull::tests::qhull_input_dump). Tracing ('T') makes
 *   qh_setfacetplane track qh.max_outside as statistics do, which MuJoCo's run does not.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*start_t)(void *, FILE *, FILE *, FILE *);
typedef void (*flags_t)(void *, char *);
typedef void (*initb_t)(void *, double *, int, int, unsigned);
typedef void (*step_t)(void *);

int main(int argc, char **argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: qtrace LIBMUJOCO OFFSETS POINTS [QHULL OPTIONS]\n");
    return 1;
  }
  void *lib = dlopen(argv[1], RTLD_NOW);
  if (!lib) {
    fprintf(stderr, "dlopen: %s\n", dlerror());
    return 1;
  }
  Dl_info info;
  if (!dladdr(dlsym(lib, "mj_version"), &info)) {
    fprintf(stderr, "no mj_version in %s\n", argv[1]);
    return 1;
  }
  char *base = (char *)info.dli_fbase;
  void *start = 0, *flags = 0, *initb = 0, *qhull = 0, *triangulate = 0, *vertexneighbors = 0;
  FILE *of = fopen(argv[2], "r");
  if (!of) return 1;
  char name[256];
  unsigned long long off;
  while (fscanf(of, "%llx %*s %255s", &off, name) == 2) {
    void *at = base + off;
    if (!strcmp(name, "qh_initqhull_start")) start = at;
    if (!strcmp(name, "qh_initflags")) flags = at;
    if (!strcmp(name, "qh_init_B")) initb = at;
    if (!strcmp(name, "qh_qhull")) qhull = at;
    if (!strcmp(name, "qh_triangulate")) triangulate = at;
    if (!strcmp(name, "qh_vertexneighbors")) vertexneighbors = at;
  }
  fclose(of);
  if (!start || !flags || !initb || !qhull || !triangulate || !vertexneighbors) {
    fprintf(stderr, "qhull functions not found in %s\n", argv[2]);
    return 1;
  }
  FILE *pf = fopen(argv[3], "r");
  int n;
  if (!pf || fscanf(pf, "%d", &n) != 1 || n < 4) return 1;
  double *v = malloc(3 * (size_t)n * sizeof(double));
  for (int i = 0; i < 3 * n; i++) {
    unsigned long long b;
    if (fscanf(pf, "%llx", &b) != 1) return 1;
    memcpy(v + i, &b, 8);
  }
  fclose(pf);
  char *qh = calloc(1, 1 << 22); /* more than sizeof(qhT) */
  *(FILE **)(qh + 0xd18) = stderr; /* qh_meminit (inlined into MakeGraph) */
  ((start_t)start)(qh, stdin, stdout, stderr);
  if (setjmp(*(jmp_buf *)(qh + 0x788))) {
    fprintf(stderr, "qtrace: qhull error exit\n");
    return 2;
  }
  *(int *)(qh + 0xaa0) = 0;
  char opt[1024];
  snprintf(opt, sizeof opt, "qhull Qt %s", argc > 4 ? argv[4] : "");
  ((flags_t)flags)(qh, opt);
  ((initb_t)initb)(qh, v, n, 3, 0);
  ((step_t)qhull)(qh);
  fprintf(stderr, "qtrace: qh_triangulate\n");
  ((step_t)triangulate)(qh);
  ((step_t)vertexneighbors)(qh);
  printf("qtrace: %d facets, %d vertices\n", *(int *)(qh + 0xa08), *(int *)(qh + 0xa0c));
  return 0;
}
