/* test_fit.c: least-squares fits of b and q (and friends) to synthetic
 * profiles made from Table 1's rows: exact recovery, coverage of the
 * standard errors under seeded noise, identifiability, bounds, failures. */
#include <stdint.h>
#include "check.h"
#include "fixture.h"

#define ANGLE 18.0      /* deg: the slope angle the synthetic data assume */
#define SENSORS 50      /* sensor heights z_i = h (i + 1/2)/50 */

/* splitmix64 and Box-Muller: a seeded normal generator of the test's own. */
static uint64_t rng_state;
static double uniform01(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}
static double normal01(void)
{
    double u = uniform01(), v = uniform01();
    return sqrt(-2 * log(u)) * cos(2 * TEST_PI * v);
}

typedef struct synth {
    ava_norem_params law;
    ava_rke_exponential_params rke;
    ava_problem pb;
    double z[SENSORS], u[SENSORS], sigma[SENSORS];
} synth;

/* Exact data from the closed form of fixture.h (independent of the solver). */
static void synth_make(synth *s, const vdls_row *r)
{
    s->law = vdls_rheology(r);
    s->rke = vdls_rke(r);
    s->pb = problem_make(ANGLE, r->height, &ava_norem_type, &s->law,
                         &ava_rke_exponential_type, &s->rke);
    s->pb.slip = r->slip;
    bb_ref ref = bb_ref_make(ANGLE, PAPER_RHO, PAPER_G, r->friction, PAPER_M, r->production_decay,
                             ref_exp_base(r->mean_rke, r->depth, r->height), r->depth, r->height, r->slip);
    for (int i = 0; i < SENSORS; i++) {
        s->z[i] = r->height * (i + 0.5) / SENSORS;
        s->u[i] = bb_ref_u(&ref, s->z[i]);
    }
}

static ava_fit_options free_b_q(double b0, double q0)
{
    ava_fit_options o = ava_fit_options_defaults();
    o.nfree = 2;
    o.free[0] = AVA_FIT_FRICTION;
    o.free[1] = AVA_FIT_PRODUCTION_DECAY;
    o.start[AVA_FIT_FRICTION] = b0;
    o.start[AVA_FIT_PRODUCTION_DECAY] = q0;
    return o;
}

static void test_exact_recovery(const vdls_row *rows, int n)
{
    for (int k = 0; k < n; k++) {
        synth s;
        ava_fit_result res;
        ava_error err;
        synth_make(&s, &rows[k]);
        ava_data d = { SENSORS, s.z, s.u, NULL };
        ava_fit_options o = free_b_q(0.8 * rows[k].friction + 0.02, 1.3 * rows[k].production_decay);
        int st = ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err);
        CHECK_STATUS(st, AVA_OK, &err);
        CHECK_REL(res.values[0], rows[k].friction, 1e-6);
        CHECK_REL(res.values[1], rows[k].production_decay, 1e-6);
        CHECK(res.r_squared > 1 - 1e-12);
        CHECK(res.identifiable);
        /* b and q are told apart, but on the front of 816 (z0/h = 0.43)
         * they trade off strongly and the warning says so. */
        CHECK((fabs(res.correlation[0][1]) > 0.99) == (res.warning[0] != '\0'));
        printf("row %d (%d): b = %.10f (true %.4f), q = %.10f (true %.4f), correlation %.4f, "
               "%zu iterations, %zu solves%s%s\n",
               k + 1, rows[k].avalanche, res.values[0], rows[k].friction, res.values[1],
               rows[k].production_decay, res.correlation[0][1], res.iterations, res.evaluations,
               res.warning[0] ? "; " : "", res.warning);
    }
}

/* With sigma known, +-2 standard errors cover the truth in 95.45% of
 * trials when the model is linear near the optimum.  Over 200 trials that
 * is 190.9 on average with a binomial spread of 2.9, so "at least 190" would
 * fail a perfect estimator about four times in ten; the check asks for the
 * binomial 1% quantile (185) on 200 trials, and for the coverage of 2000
 * trials to lie within 94.5%..96.4% (about 3 spreads of 0.47%). */
static void coverage_run(const vdls_row *r, int trials, int *inside_b, int *inside_q)
{
    synth s;
    int failed = 0;
    double noise = 0.01 * r->mean_velocity;   /* 1% of U_m [m/s] */
    synth_make(&s, r);
    double exact[SENSORS];
    memcpy(exact, s.u, sizeof exact);
    for (int i = 0; i < SENSORS; i++) s.sigma[i] = noise;
    rng_state = 20261214;
    *inside_b = *inside_q = 0;
    for (int t = 0; t < trials; t++) {
        ava_fit_result res;
        ava_error err;
        for (int i = 0; i < SENSORS; i++) s.u[i] = exact[i] + noise * normal01();
        ava_data d = { SENSORS, s.z, s.u, s.sigma };
        ava_fit_options o = free_b_q(r->friction, r->production_decay);
        if (ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err) != AVA_OK) { failed++; continue; }
        *inside_b += fabs(res.values[0] - r->friction) <= 2 * res.errors[0];
        *inside_q += fabs(res.values[1] - r->production_decay) <= 2 * res.errors[1];
    }
    printf("coverage over %d seeded trials (noise %.3g m/s): b %d, q %d inside 2 standard errors, %d failed fits\n",
           trials, noise, *inside_b, *inside_q, failed);
    CHECK_INT(failed, 0);
}

static void test_coverage(const vdls_row *r)
{
    int b, q;
    coverage_run(r, 200, &b, &q);
    CHECK(b >= 185);
    CHECK(q >= 185);
    coverage_run(r, 2000, &b, &q);
    CHECK(b >= 1890 && b <= 1928);
    CHECK(q >= 1890 && q <= 1928);
}

static void test_identifiability(const vdls_row *r)
{
    synth s;
    ava_fit_result res;
    ava_error err;
    synth_make(&s, r);
    ava_data d = { SENSORS, s.z, s.u, NULL };

    ava_fit_options o = free_b_q(0.2, 0.8);
    CHECK_STATUS(ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err), AVA_OK, &err);
    CHECK(res.identifiable);
    CHECK(res.warning[0] == '\0');

    /* R and q enter only as the product q R: rank-deficient. */
    o = ava_fit_options_defaults();
    o.nfree = 2;
    o.free[0] = AVA_FIT_RKE_LEVEL;
    o.free[1] = AVA_FIT_PRODUCTION_DECAY;
    o.start[AVA_FIT_RKE_LEVEL] = 0.7 * r->mean_rke;
    int st = ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err);
    CHECK(st == AVA_OK || st == AVA_ENOCONV);
    CHECK(!res.identifiable);
    CHECK_MSG_CONTAINS(res.warning, "rke_level");
    CHECK_MSG_CONTAINS(res.warning, "production_decay");
    /* ...yet the product is pinned down by the data. */
    CHECK_REL(res.values[0] * res.values[1], r->mean_rke * r->production_decay, 1e-6);
    printf("degenerate pair: %s\n", res.warning);
}

static void test_bounds(const vdls_row *r)
{
    synth s;
    ava_fit_result res;
    ava_error err;
    synth_make(&s, r);
    ava_data d = { SENSORS, s.z, s.u, NULL };
    ava_fit_options o = free_b_q(0.3, 1.0);
    /* The true b lies below the lower bound: the fit must stay inside. */
    o.lower[AVA_FIT_FRICTION] = r->friction + 0.01;
    o.upper[AVA_FIT_FRICTION] = 0.5;
    o.start[AVA_FIT_FRICTION] = r->friction + 0.05;
    int st = ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err);
    CHECK(st == AVA_OK || st == AVA_ENOCONV);
    CHECK(res.values[0] >= r->friction + 0.01 && res.values[0] <= 0.5);
    CHECK(res.r_squared < 1);

    /* Interior truth with bounds: recovered as without them. */
    o = free_b_q(0.3, 1.0);
    o.lower[AVA_FIT_FRICTION] = 0;
    o.upper[AVA_FIT_FRICTION] = 1;
    o.lower[AVA_FIT_PRODUCTION_DECAY] = 0;
    CHECK_STATUS(ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err), AVA_OK, &err);
    CHECK_REL(res.values[0], r->friction, 1e-6);
    CHECK_REL(res.values[1], r->production_decay, 1e-6);

    /* A start outside its bounds is refused. */
    o.start[AVA_FIT_FRICTION] = 2;
    CHECK_STATUS(ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err), AVA_EINVAL, &err);
    CHECK_MSG_CONTAINS(err.message, "friction");
}

static void test_failures(const vdls_row *r)
{
    synth s;
    ava_fit_result res;
    ava_error err;
    synth_make(&s, r);
    ava_data d = { SENSORS, s.z, s.u, NULL };
    ava_fit_options o = free_b_q(0.1, 3.0);
    o.max_iterations = 1;
    CHECK_STATUS(ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err), AVA_ENOCONV, &err);
    CHECK_MSG_CONTAINS(err.message, "did not converge");
    CHECK(!res.converged);

    o = free_b_q(0.2, 1.0);
    double z = s.z[2];
    s.z[2] = 10;
    CHECK_STATUS(ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err), AVA_EINVAL, &err);
    CHECK_MSG_CONTAINS(err.message, "z[3] = 10 m");
    s.z[2] = z;
    double sig[SENSORS];
    for (int i = 0; i < SENSORS; i++) sig[i] = 0.1;
    sig[4] = -1;
    d.sigma = sig;
    CHECK_STATUS(ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err), AVA_EINVAL, &err);
    CHECK_MSG_CONTAINS(err.message, "sigma[5]");
    d.sigma = NULL;
    d.n = 2;
    CHECK_STATUS(ava_fit(&s.pb, &d, &o, &res, NULL, NULL, &err), AVA_EINVAL, &err);
    CHECK_MSG_CONTAINS(err.message, "more points than parameters");
    d.n = SENSORS;

    ava_mu_i_params mu = ava_mu_i_defaults();
    ava_problem pb = problem_make(25, 2, &ava_mu_i_type, &mu, NULL, NULL);
    CHECK_STATUS(ava_fit(&pb, &d, &o, &res, NULL, NULL, &err), AVA_EINVAL, &err);
    CHECK_MSG_CONTAINS(err.message, "Norem");
    CHECK_INT(ava_fit_param_lookup("production_decay"), AVA_FIT_PRODUCTION_DECAY);
    CHECK_INT(ava_fit_param_lookup("nonsense"), -1);
}

/* ---- the Jacobian from sensitivities against differences of solves ----
 * The same fit twice, from the same start: with the Jacobian integrated in
 * the solve (the default) and with central differences of whole solves
 * (finite_differences).  Both iterate to the same least-squares point; its
 * covariance comes from J, so equal errors mean equal Jacobians there.
 * Data: the kit's own profile at the true parameters plus a fixed
 * pattern of noise, with sigma. */
typedef struct sens_case {
    const char *label;
    ava_problem pb;
    int nfree, free[3];
    double truth[3], start[3];
    int smooth;        /* 1: every Jacobian from the sensitivities */
} sens_case;

static int sin_law(void *ud, double g, double N, double R, double *S)
{
    (void)ud;
    *S = 40 + 0.25 * N + 120 * pow(g, 0.8) - 1.5 * sqrt(R);
    return 0;
}

static void sens_compare(sens_case *c)
{
    enum { NZ = 40 };
    double z[NZ], u[NZ], sigma[NZ], h = c->pb.slope.height;
    ava_profile *prof = ava_profile_alloc(NZ + 2);
    ava_error err;
    ava_fit_result a, b;
    ava_problem pb = c->pb;
    double heights[NZ + 2];
    /* the truth at the sensor heights (0 and h added as output heights) */
    heights[0] = 0;
    for (int i = 0; i < NZ; i++) heights[i + 1] = z[i] = h * (i + 0.5) / NZ;
    heights[NZ + 1] = h;
    pb.heights = heights;
    pb.points = NZ + 2;
    if (!CHECK(prof != NULL)) return;
    if (!CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) { ava_profile_free(prof); return; }
    double scale = 0.003 * (fabs(prof->surface_velocity) + 0.1);
    for (int i = 0; i < NZ; i++) {
        u[i] = prof->u[i + 1] + scale * sin(3.7 * i + 1);
        sigma[i] = scale;
    }
    ava_profile_free(prof);

    /* the fit starts from the truth moved, with the problem holding the start */
    ava_data d = { NZ, z, u, sigma };
    ava_fit_options o = ava_fit_options_defaults();
    o.nfree = c->nfree;
    for (int k = 0; k < c->nfree; k++) {
        o.free[k] = c->free[k];
        o.start[c->free[k]] = c->start[k];
    }
    int sa = ava_fit(&c->pb, &d, &o, &a, NULL, NULL, &err);
    CHECK_STATUS(sa, AVA_OK, &err);
    o.finite_differences = 1;
    int sb = ava_fit(&c->pb, &d, &o, &b, NULL, NULL, &err);
    CHECK_STATUS(sb, AVA_OK, &err);
    if (sa || sb) return;
    printf("%-30s solves %2zu / %2zu, Jacobians from sensitivities %zu of %zu (differences: 0 of %zu)\n",
           c->label, a.evaluations, b.evaluations, a.sensitivity_jacobians, a.jacobians, b.jacobians);
    for (int k = 0; k < c->nfree; k++) {
        printf("    %-16s %.12g +- %.6g   differences: %.12g +- %.6g   truth %.6g\n",
               ava_fit_param_name(c->free[k]), a.values[k], a.errors[k], b.values[k], b.errors[k],
               c->truth[k]);
        CHECK_ABS(a.values[k], b.values[k], 1e-6 * a.errors[k]);
        CHECK_REL(a.errors[k], b.errors[k], 1e-5);
        CHECK(fabs(a.values[k] - c->truth[k]) < 5 * a.errors[k]);
    }
    CHECK_INT((long)b.sensitivity_jacobians, 0);
    if (c->smooth) {
        CHECK_INT((long)a.sensitivity_jacobians, (long)a.jacobians);
        CHECK(a.evaluations < b.evaluations);
    } else {
        CHECK(a.sensitivity_jacobians < a.jacobians);
    }
}

static void test_sensitivities(const vdls_row *rows)
{
    static ava_norem_params law[8];
    static ava_rke_exponential_params ex[8];
    static ava_mu_i_params mu;
    static ava_custom_params cu;
    static const double tz[] = { 0, 0.3, 0.8, 1.5, 2.4 }, tv[] = { 2500, 900, 120, 0, 0 };
    static ava_rke_table_params ta = { 5, tz, tv };
    static ava_rke_balance_params bal = { 0.3, 0.7 };
    sens_case c;
    for (int i = 0; i < 8; i++) {
        law[i] = vdls_rheology(&rows[i % 6]);
        ex[i] = vdls_rke(&rows[i % 6]);
    }

    /* b, q: the paper's fit, fully sheared */
    memset(&c, 0, sizeof c);
    c.label = "b, q (row 1)";
    c.pb = problem_make(ANGLE, rows[0].height, &ava_norem_type, &law[0], &ava_rke_exponential_type, &ex[0]);
    c.nfree = 2; c.free[0] = AVA_FIT_FRICTION; c.free[1] = AVA_FIT_PRODUCTION_DECAY;
    c.truth[0] = rows[0].friction; c.truth[1] = rows[0].production_decay;
    c.start[0] = 0.8 * c.truth[0] + 0.02; c.start[1] = 1.3 * c.truth[1];
    c.smooth = 1;
    sens_compare(&c);

    /* slip, the R level (as R0) and its depth on the thin layer of 8448 */
    memset(&c, 0, sizeof c);
    c.label = "slip, R0, z0 (row 6)";
    ex[1] = vdls_rke(&rows[5]);
    ex[1].base = ava_rke_exponential_base(rows[5].mean_rke, rows[5].depth, rows[5].height);
    ex[1].mean = NAN;
    law[1] = vdls_rheology(&rows[5]);
    c.pb = problem_make(ANGLE, rows[5].height, &ava_norem_type, &law[1], &ava_rke_exponential_type, &ex[1]);
    c.pb.slip = 1;
    c.nfree = 3; c.free[0] = AVA_FIT_SLIP; c.free[1] = AVA_FIT_RKE_LEVEL; c.free[2] = AVA_FIT_RKE_DEPTH;
    c.truth[0] = 1; c.truth[1] = ex[1].base; c.truth[2] = ex[1].depth;
    c.start[0] = 0.5; c.start[1] = 0.6 * ex[1].base; c.start[2] = 1.4 * ex[1].depth;
    c.smooth = 1;
    sens_compare(&c);

    /* cohesion and b: a plug at the top, where R > 0 makes gdot jump from
     * 2 sqrt(m q R)/m to 0 (CLIP): the jump moves with both */
    memset(&c, 0, sizeof c);
    c.label = "a, b, plug with a jump";
    law[2] = vdls_rheology(&rows[3]);
    law[2].cohesion = 800;
    c.pb = problem_make(27, rows[3].height, &ava_norem_type, &law[2], &ava_rke_exponential_type, &ex[3]);
    c.nfree = 2; c.free[0] = AVA_FIT_COHESION; c.free[1] = AVA_FIT_FRICTION;
    c.truth[0] = 800; c.truth[1] = rows[3].friction;
    c.start[0] = 600; c.start[1] = rows[3].friction + 0.02;
    c.smooth = 1;
    sens_compare(&c);

    /* viscosity and the angle, a Bingham plug without R (no jump) */
    memset(&c, 0, sizeof c);
    c.label = "m, phi, Bingham plug";
    law[3] = ava_bingham_defaults();
    c.pb = problem_make(30, 2.0, &ava_norem_type, &law[3], NULL, NULL);
    c.nfree = 2; c.free[0] = AVA_FIT_VISCOSITY; c.free[1] = AVA_FIT_ANGLE;
    c.truth[0] = law[3].viscosity; c.truth[1] = 30;
    c.start[0] = 1.5 * law[3].viscosity; c.start[1] = 26;
    c.smooth = 1;
    sens_compare(&c);

    /* b, q with a tabulated R (kinks at its nodes, R = 0 in the top part) */
    memset(&c, 0, sizeof c);
    c.label = "b, q, table R";
    law[4] = vdls_rheology(&rows[0]);
    c.pb = problem_make(24, 2.4, &ava_norem_type, &law[4], &ava_rke_table_type, &ta);
    c.nfree = 2; c.free[0] = AVA_FIT_FRICTION; c.free[1] = AVA_FIT_PRODUCTION_DECAY;
    c.truth[0] = law[4].friction; c.truth[1] = law[4].production_decay;
    c.start[0] = 0.3; c.start[1] = 0.6;
    c.smooth = 1;
    sens_compare(&c);

    /* b with m' > m allowed (tan phi < b: thinned where R > 0) */
    memset(&c, 0, sizeof c);
    c.label = "b, q, allow m' > m";
    law[5] = vdls_rheology(&rows[1]);
    law[5].friction = 0.5;
    c.pb = problem_make(25, rows[1].height, &ava_norem_type, &law[5], &ava_rke_exponential_type, &ex[0]);
    c.pb.policy = AVA_POLICY_ALLOW;
    c.nfree = 2; c.free[0] = AVA_FIT_FRICTION; c.free[1] = AVA_FIT_PRODUCTION_DECAY;
    c.truth[0] = 0.5; c.truth[1] = law[5].production_decay;
    c.start[0] = 0.48; c.start[1] = 0.8 * law[5].production_decay;
    c.smooth = 1;
    sens_compare(&c);

    /* the angle of a law written as a callback, and of mu(I) */
    memset(&c, 0, sizeof c);
    c.label = "phi, slip, custom law";
    cu = ava_custom_defaults();
    cu.stress = sin_law;
    c.pb = problem_make(28, 2.0, &ava_custom_type, &cu, &ava_rke_exponential_type, &ex[0]);
    c.pb.slip = 0.3;
    c.nfree = 2; c.free[0] = AVA_FIT_ANGLE; c.free[1] = AVA_FIT_SLIP;
    c.truth[0] = 28; c.truth[1] = 0.3;
    c.start[0] = 30; c.start[1] = 0;
    c.smooth = 1;
    sens_compare(&c);

    memset(&c, 0, sizeof c);
    c.label = "phi, mu(I)";
    mu = ava_mu_i_defaults();
    c.pb = problem_make(24, 0.05, &ava_mu_i_type, &mu, NULL, NULL);
    c.nfree = 1; c.free[0] = AVA_FIT_ANGLE;
    c.truth[0] = 24; c.start[0] = 23;
    c.smooth = 1;
    sens_compare(&c);

    /* R from the local balance is solved with the flow: differences only */
    memset(&c, 0, sizeof c);
    c.label = "b, balance R (differences)";
    law[6] = vdls_rheology(&rows[0]);
    c.pb = problem_make(27, 2.4, &ava_norem_type, &law[6], &ava_rke_balance_type, &bal);
    c.nfree = 1; c.free[0] = AVA_FIT_FRICTION;
    c.truth[0] = law[6].friction; c.start[0] = 0.3;
    c.smooth = 0;
    sens_compare(&c);
}

int main(void)
{
    vdls_row rows[8];
    int n = vdls_load(rows, 8);
    CHECK_INT(n, 6);
    if (n < 6) return check_summary("fit");
    test_exact_recovery(rows, n);
    test_coverage(&rows[0]);
    test_identifiability(&rows[0]);
    test_bounds(&rows[0]);
    test_failures(&rows[0]);
    test_sensitivities(rows);
    return check_summary("fit");
}
