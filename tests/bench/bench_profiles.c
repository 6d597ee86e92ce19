/* bench_profiles: steady Buser-Bartelt profiles with exponential R over the
 * parameter sets of bench.py, timed three ways, and the cost of ava_solve
 * against the number of output points.
 *
 *   bench_profiles api     sets=FILE out=FILE [tol=T] [points=P] [dump_u=FILE dump_k=K]
 *       the C API: ava_solve in a loop, one profile allocated once
 *   bench_profiles minimal sets=FILE out=FILE rule=trap|lobatto|lobatto2 [points=P]
 *       the practical limit: the closed-form integrand evaluated the way
 *       any solver must (one exp for R(z), one sqrt for the thinning
 *       2 sqrt(m q R) per point), integrated on the output points by the
 *       cumulative trapezoid (rule=trap) or by one 5-point Gauss-Lobatto
 *       panel per output interval (rule=lobatto, 4 evaluations per
 *       interval) or per pair of intervals whose shared output node is the
 *       panel's midpoint (rule=lobatto2, 2 evaluations per point: the
 *       kit's own floor since it pairs intervals, when nothing is bisected)
 *   bench_profiles scaling [tol=T] [min_time=S]
 *       ava_solve on one thin-layer problem at 10^2 .. 10^6 points, each
 *       timed over enough solves to last min_time/5
 *
 * Each mode prints one JSON object a line on stdout; U_m of every set goes
 * to `out` (one a line) so that bench.py measures every method's error
 * against the closed form in one place.  The loop is warmed up on the
 * first sets before it is timed. */
#include "bench_common.h"

typedef struct args {
    const char *sets, *out, *rule, *dump_u;
    double tol, min_time;
    size_t points, dump_k;
} args;

static args parse(int argc, char **argv)
{
    args a = { NULL, NULL, "trap", NULL, NAN, 0.5, 201, 0 };
    for (int i = 2; i < argc; i++) {
        char *v = strchr(argv[i], '=');
        if (!v) { fprintf(stderr, "bench_profiles: expected key=value, got %s\n", argv[i]); exit(2); }
        *v++ = 0;
        if (!strcmp(argv[i], "sets")) a.sets = v;
        else if (!strcmp(argv[i], "out")) a.out = v;
        else if (!strcmp(argv[i], "rule")) a.rule = v;
        else if (!strcmp(argv[i], "dump_u")) a.dump_u = v;
        else if (!strcmp(argv[i], "tol")) a.tol = atof(v);
        else if (!strcmp(argv[i], "min_time")) a.min_time = atof(v);
        else if (!strcmp(argv[i], "points")) a.points = (size_t)atol(v);
        else if (!strcmp(argv[i], "dump_k")) a.dump_k = (size_t)atol(v);
        else { fprintf(stderr, "bench_profiles: unknown option %s\n", argv[i]); exit(2); }
    }
    return a;
}

/* ---- (a) the C API ----------------------------------------------------- */

typedef struct kit {
    ava_norem_params law;
    ava_rke_exponential_params rke;
    ava_problem pb;
} kit;

static void kit_init(kit *k, size_t points, double tol)
{
    k->law = ava_buser_bartelt_defaults();          /* n = 1, a = 0, m = 200 Pa s */
    k->rke = ava_rke_exponential_defaults();
    k->pb = ava_problem_defaults();                  /* 201 points, default tolerance */
    k->pb.slope.density = PAPER_RHO;
    k->pb.slope.gravity = PAPER_G;
    k->pb.rheology = (ava_rheology){ &ava_norem_type, &k->law };
    k->pb.rke = (ava_rke){ &ava_rke_exponential_type, &k->rke };
    k->pb.points = points;
    if (!isnan(tol)) k->pb.tolerance = tol;
}

static void kit_set(kit *k, const bench_set *s)
{
    k->law.friction = s->friction;
    k->law.production_decay = s->production_decay;
    k->rke.mean = s->mean_rke;
    k->rke.depth = s->depth;
    k->pb.slope.angle = s->angle;
    k->pb.slope.height = s->height;
}

static int mode_api(const args *a)
{
    bench_set *sets;
    size_t n = bench_load_sets(a->sets, &sets), evals = 0, panels = 0, unresolved = 0;
    double *um = malloc(n * sizeof *um);
    kit k;
    ava_error err;
    kit_init(&k, a->points, a->tol);
    ava_profile *p = ava_profile_alloc(a->points);
    FILE *du = a->dump_u ? fopen(a->dump_u, "w") : NULL;

    /* Warm-up, and the profiles bench.py checks the Python references on. */
    for (size_t i = 0; i < n && i < 500; i++) {
        kit_set(&k, &sets[i]);
        if (ava_solve(&k.pb, p, &err)) { fprintf(stderr, "set %zu: %s\n", i + 1, err.message); return 1; }
        if (du && i < a->dump_k) {
            for (size_t j = 0; j < p->points; j++) fprintf(du, "%.17g%c", p->u[j], j + 1 < p->points ? ' ' : '\n');
        }
    }
    if (du) fclose(du);

    double t0 = bench_now();
    for (size_t i = 0; i < n; i++) {
        kit_set(&k, &sets[i]);
        if (ava_solve(&k.pb, p, &err)) { fprintf(stderr, "set %zu: %s\n", i + 1, err.message); return 1; }
        um[i] = p->mean_velocity;
        evals += p->evaluations;
        panels += p->panels;
        unresolved += p->unresolved;
    }
    double t = bench_now() - t0;
    bench_write_values(a->out, um, n);
    printf("{\"mode\": \"api\", \"sets\": %zu, \"points\": %zu, \"tolerance\": %g, \"seconds\": %.9g, "
           "\"evaluations_per_point\": %.6g, \"panels_per_interval\": %.6g, \"unresolved\": %zu}\n",
           n, a->points, k.pb.tolerance, t, (double)evals / ((double)n * (double)a->points),
           (double)panels / ((double)n * (double)(a->points - 1)), unresolved);
    ava_profile_free(p);
    free(um);
    free(sets);
    return 0;
}

/* ---- (e) the practical limit ------------------------------------------- */

/* gdot at height z, written as the kit's inversion for n = 1 is: D = S - bN,
 * R = R0 exp(-z/z0) (the one exp), tau_R = 2 sqrt(m q R) (the one sqrt),
 * gdot = max(D + tau_R, 0)/m.  Nothing is precomputed across heights that
 * a general R(z) would not allow. */
typedef struct lim {
    double rgs, rgc, b, m, mq, R0, inv_z0, h;
} lim;

static inline double lim_gdot(const lim *L, double z)
{
    double d = L->h - z;
    double D = (L->rgs - L->b * L->rgc) * d;
    double R = L->R0 * exp(-z * L->inv_z0);
    double g = (D + 2 * sqrt(L->mq * R)) / L->m;
    return g > 0 ? g : 0;
}

static void lim_set(lim *L, const bench_set *s)
{
    double phi = deg2rad(s->angle);
    L->rgs = PAPER_RHO * PAPER_G * sin(phi);
    L->rgc = PAPER_RHO * PAPER_G * cos(phi);
    L->b = s->friction;
    L->m = PAPER_M;
    L->mq = PAPER_M * s->production_decay;
    L->R0 = ref_exp_base(s->mean_rke, s->depth, s->height);
    L->inv_z0 = 1 / s->depth;
    L->h = s->height;
}

/* Cumulative trapezoid on the output points; U_m by the trapezoid of u. */
static double lim_trap(const lim *L, size_t np, double *u, double *g)
{
    double dz = L->h / (double)(np - 1), sum = 0;
    for (size_t j = 0; j < np; j++) g[j] = lim_gdot(L, dz * (double)j);
    u[0] = 0;
    for (size_t j = 1; j < np; j++) {
        u[j] = u[j - 1] + 0.5 * dz * (g[j - 1] + g[j]);
        sum += u[j - 1] + u[j];
    }
    return 0.5 * dz * sum / L->h;
}

/* One 5-point Gauss-Lobatto panel per output interval (order 8); U_m by
 * parts, int_a^b u = w u(a) + int_a^b (b - z) gdot, as the kit does. */
static double lim_lobatto(const lim *L, size_t np, double *u, double *g)
{
    static const double X = 0.65465367070797714380;
    static const double W[5] = { 0.1, 49.0 / 90, 32.0 / 45, 49.0 / 90, 0.1 };
    double dz = L->h / (double)(np - 1), hw = 0.5 * dz, Ui = 0;
    for (size_t j = 0; j < np; j++) g[j] = lim_gdot(L, dz * (double)j);
    u[0] = 0;
    for (size_t j = 0; j + 1 < np; j++) {
        double a = dz * (double)j, mid = a + hw;
        double g1 = lim_gdot(L, mid - hw * X), g2 = lim_gdot(L, mid), g3 = lim_gdot(L, mid + hw * X);
        double G = W[0] * g[j] + W[1] * g1 + W[2] * g2 + W[3] * g3 + W[4] * g[j + 1];
        double B = W[0] * dz * g[j] + W[1] * hw * (1 + X) * g1 + W[2] * hw * g2 +
                   W[3] * hw * (1 - X) * g3;   /* (b - z) at the nodes; 0 at b */
        Ui += dz * u[j] + hw * B;
        u[j + 1] = u[j] + hw * G;
    }
    return Ui / L->h;
}

/* The same rule on panels of two output intervals whose shared output node
 * is the Lobatto midpoint: 2 evaluations per point, the kit's floor since
 * it pairs intervals; u at the midpoint from the quartic through the five
 * nodes.  An odd last interval gets a panel of its own. */
static double lim_lobatto2(const lim *L, size_t np, double *u, double *g)
{
    static const double X = 0.65465367070797714380;
    static const double W[5] = { 0.1, 49.0 / 90, 32.0 / 45, 49.0 / 90, 0.1 };
    static const double A2[5] = { 8.125e-02, 6.06368366646085510e-01, 16.0 / 45,
                                  -6.19239222016411128e-02, 1.875e-02 };
    double dz = L->h / (double)(np - 1), Ui = 0;
    size_t j = 0;
    for (size_t k = 0; k < np; k++) g[k] = lim_gdot(L, dz * (double)k);
    u[0] = 0;
    for (; j + 2 < np; j += 2) {
        double hw = dz, mid = dz * (double)(j + 1);
        double g1 = lim_gdot(L, mid - hw * X), g3 = lim_gdot(L, mid + hw * X);
        double G = W[0] * g[j] + W[1] * g1 + W[2] * g[j + 1] + W[3] * g3 + W[4] * g[j + 2];
        double B = W[0] * 2 * hw * g[j] + W[1] * hw * (1 + X) * g1 + W[2] * hw * g[j + 1] +
                   W[3] * hw * (1 - X) * g3;
        Ui += 2 * dz * u[j] + hw * B;
        u[j + 1] = u[j] + hw * (A2[0] * g[j] + A2[1] * g1 + A2[2] * g[j + 1] + A2[3] * g3 + A2[4] * g[j + 2]);
        u[j + 2] = u[j] + hw * G;
    }
    if (j + 1 < np) {   /* odd number of intervals: one single panel */
        double hw = 0.5 * dz, mid = dz * (double)j + hw;
        double g1 = lim_gdot(L, mid - hw * X), g2 = lim_gdot(L, mid), g3 = lim_gdot(L, mid + hw * X);
        double G = W[0] * g[j] + W[1] * g1 + W[2] * g2 + W[3] * g3 + W[4] * g[j + 1];
        double B = W[0] * dz * g[j] + W[1] * hw * (1 + X) * g1 + W[2] * hw * g2 + W[3] * hw * (1 - X) * g3;
        Ui += dz * u[j] + hw * B;
        u[j + 1] = u[j] + hw * G;
    }
    return Ui / L->h;
}

static int mode_minimal(const args *a)
{
    bench_set *sets;
    size_t n = bench_load_sets(a->sets, &sets), np = a->points;
    double *um = calloc(n + 1, sizeof *um), *u = malloc(np * sizeof *u), *g = malloc(np * sizeof *g);
    int rule = !strcmp(a->rule, "trap") ? 0 : !strcmp(a->rule, "lobatto") ? 1 : !strcmp(a->rule, "lobatto2") ? 2 : -1;
    double sink = 0;
    lim L;
    if (rule < 0) { fprintf(stderr, "rule must be trap, lobatto or lobatto2\n"); return 2; }
    double (*fn)(const lim *, size_t, double *, double *) =
        rule == 0 ? lim_trap : rule == 1 ? lim_lobatto : lim_lobatto2;

    for (size_t i = 0; i < n && i < 500; i++) {
        lim_set(&L, &sets[i]);
        sink += fn(&L, np, u, g);
    }
    double t0 = bench_now();
    for (size_t i = 0; i < n; i++) {
        lim_set(&L, &sets[i]);
        um[i] = fn(&L, np, u, g);
        sink += u[np / 2];   /* the profile is used, not only U_m */
    }
    double t = bench_now() - t0;
    bench_write_values(a->out, um, n);
    printf("{\"mode\": \"minimal\", \"rule\": \"%s\", \"sets\": %zu, \"points\": %zu, \"seconds\": %.9g, "
           "\"evaluations_per_point\": %g, \"sink\": %.3g}\n",
           a->rule, n, np, t,
           rule == 0 ? 1.0 : rule == 1 ? (4.0 * (double)(np - 1) + 1) / (double)np
                                       : (double)(np + 2 * ((np - 1) / 2) + 3 * ((np - 1) % 2)) / (double)np,
           sink);
    free(um); free(u); free(g); free(sets);
    return 0;
}

/* ---- 4. scaling with the number of points ------------------------------ */

static int mode_scaling(const args *a)
{
    /* Table 1's thinnest layer (8448: z0 = 0.034 m in h = 3.3 m) at 27 deg,
     * u0 = 0: the hardest of the sweep's shapes. */
    bench_set s = { 27, 3.3, 0.3148, 0.8424, 150, 0.034 };
    double ref = bench_ref_mean(&s);
    static const size_t counts[] = { 100, 1000, 10000, 100000, 1000000 };
    kit k;
    ava_error err;
    for (size_t c = 0; c < sizeof counts / sizeof counts[0]; c++) {
        size_t np = counts[c];
        ava_profile *p = ava_profile_alloc(np);
        kit_init(&k, np, a->tol);
        kit_set(&k, &s);
        if (ava_solve(&k.pb, p, &err)) { fprintf(stderr, "%s\n", err.message); return 1; }
        /* One timed batch of enough solves to last min_time / 5. */
        int reps = 1;
        double t0 = bench_now();
        ava_solve(&k.pb, p, &err);
        double one = bench_now() - t0;
        if (one > 0) reps = (int)fmax(1, a->min_time / 5 / one);
        t0 = bench_now();
        for (int r = 0; r < reps; r++) ava_solve(&k.pb, p, &err);
        double t = (bench_now() - t0) / reps;
        printf("{\"mode\": \"scaling\", \"points\": %zu, \"tolerance\": %g, \"seconds\": %.9g, "
               "\"repeats\": %d, \"evaluations_per_point\": %.6g, \"panels_per_interval\": %.6g, "
               "\"unresolved\": %zu, \"error\": %.3g}\n",
               np, k.pb.tolerance, t, reps,
               (double)p->evaluations / (double)np, (double)p->panels / (double)(np - 1), p->unresolved,
               fabs(p->mean_velocity / ref - 1));
        fflush(stdout);
        ava_profile_free(p);
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_profiles api|minimal|scaling key=value...\n");
        return 2;
    }
    args a = parse(argc, argv);
    if (!strcmp(argv[1], "scaling")) return mode_scaling(&a);
    if (!a.sets || !a.out) { fprintf(stderr, "bench_profiles: sets= and out= are needed\n"); return 2; }
    if (!strcmp(argv[1], "api")) return mode_api(&a);
    if (!strcmp(argv[1], "minimal")) return mode_minimal(&a);
    fprintf(stderr, "bench_profiles: unknown mode %s\n", argv[1]);
    return 2;
}
