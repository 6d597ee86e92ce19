/* bench_common.h: what the C benchmark programs share: a CPU-time clock,
 * the parameter sets written by bench.py, and the closed form of
 * tests/c/fixture.h (bb_ref_*), which is the converged reference. */
#ifndef AVA_BENCH_COMMON_H
#define AVA_BENCH_COMMON_H

#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "fixture.h"   /* tests/c: paper constants, Table 1, bb_ref_* */

/* CPU seconds of this process.  Every benchmark loop is single-threaded,
 * so on an idle machine this is its wall time; on a shared one it leaves
 * out the time other processes held the core.  The Python references use
 * time.process_time() and the Lua script os.clock(), the same clock. */
static inline double bench_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* One parameter set of the sweep (SI units; R_m in J/m^3). */
typedef struct bench_set {
    double angle, height, friction, production_decay, mean_rke, depth;
} bench_set;

/* Reads the CSV written by bench.py (header line, then six numbers a line:
 * angle,height,friction,production_decay,mean_rke,depth).  Returns the
 * number of sets; *out is malloc'ed.  Exits on a malformed file: this is a
 * benchmark, not a library. */
static inline size_t bench_load_sets(const char *path, bench_set **out)
{
    FILE *f = fopen(path, "r");
    char line[512];
    size_t n = 0, cap = 1024;
    bench_set *s = malloc(cap * sizeof *s);
    if (!f || !s) {
        fprintf(stderr, "bench: cannot read %s\n", path);
        exit(2);
    }
    if (!fgets(line, sizeof line, f)) { fprintf(stderr, "bench: %s is empty\n", path); exit(2); }
    while (fgets(line, sizeof line, f)) {
        bench_set b;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf", &b.angle, &b.height, &b.friction,
                   &b.production_decay, &b.mean_rke, &b.depth) != 6) {
            fprintf(stderr, "bench: %s: malformed line %zu\n", path, n + 2);
            exit(2);
        }
        if (n == cap && !(s = realloc(s, (cap *= 2) * sizeof *s))) exit(2);
        s[n++] = b;
    }
    fclose(f);
    *out = s;
    return n;
}

/* The closed form of the set's mean velocity (fixture.h, u0 = 0). */
static inline double bench_ref_mean(const bench_set *b)
{
    bb_ref r = bb_ref_make(b->angle, PAPER_RHO, PAPER_G, b->friction, PAPER_M,
                           b->production_decay,
                           ref_exp_base(b->mean_rke, b->depth, b->height), b->depth,
                           b->height, 0.0);
    return bb_ref_mean(&r);
}

/* Writes n values, one a line with 17 significant digits. */
static inline void bench_write_values(const char *path, const double *v, size_t n)
{
    FILE *f = fopen(path, "w");
    if (!f) { fprintf(stderr, "bench: cannot write %s\n", path); exit(2); }
    for (size_t i = 0; i < n; i++) fprintf(f, "%.17g\n", v[i]);
    fclose(f);
}

/* Maximum and median of |got/want - 1| (median by a copy and a sort). */
static int bench_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
static inline void bench_rel_errors(const double *got, const double *want, size_t n,
                                    double *max, double *median)
{
    double *e = malloc(n * sizeof *e);
    *max = 0;
    for (size_t i = 0; i < n; i++) {
        e[i] = fabs(got[i] / want[i] - 1);
        if (!(e[i] <= *max)) *max = e[i];   /* NaN propagates */
    }
    qsort(e, n, sizeof *e, bench_cmp_double);
    *median = n ? e[n / 2] : NAN;
    free(e);
}

#endif
