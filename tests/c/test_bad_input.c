/* test_bad_input.c: every invalid parameter gives a status and a message
 * naming the parameter and the value (and, for the slope, the unit). */
#include "check.h"
#include "fixture.h"

/* A valid problem (the paper's law, exponential R) that each case breaks in
 * one place; all parameter structs live here so the pointers stay valid. */
typedef struct world {
    ava_norem_params norem;
    ava_mu_i_params mu_i;
    ava_custom_params custom;
    ava_rke_exponential_params ex;
    ava_rke_constant_params constant;
    ava_rke_linear_params linear;
    ava_rke_table_params table;
    double tz[4], tv[4];
    ava_rke_callback_params callback;
    ava_rke_balance_params balance;
    ava_rke_diffusive_params diffusive;
    ava_problem pb;
} world;

static int good_stress(void *ud, double gdot, double N, double R, double *S)
{
    (void)ud;
    *S = 0.2 * N + PAPER_M * gdot - 2.0 * sqrt(PAPER_M * 0.9 * R);
    return 0;
}

static int failing_stress(void *ud, double gdot, double N, double R, double *S)
{
    (void)ud;
    (void)N;
    (void)R;
    *S = gdot;
    return gdot > 0.01 ? 42 : 0; /* fails once the root find explores */
}

static int good_rke(void *ud, double z, double *R)
{
    (void)ud;
    *R = 1000.0 * exp(-z / 0.3);
    return 0;
}

static int failing_rke(void *ud, double z, double *R)
{
    (void)ud;
    *R = 100.0;
    return z > 1.0 ? -1 : 0;
}

static int negative_rke(void *ud, double z, double *R)
{
    (void)ud;
    *R = -100.0 * (1.0 + z);
    return 0;
}

static void world_init(world *w)
{
    memset(w, 0, sizeof *w);
    w->norem = ava_buser_bartelt_defaults();
    w->norem.friction = 0.2;
    w->norem.viscosity = PAPER_M;
    w->norem.production_decay = 0.9;
    w->norem.alpha = NAN;
    w->norem.beta = NAN;
    w->mu_i = ava_mu_i_defaults();
    w->custom = ava_custom_defaults();
    w->custom.stress = good_stress;
    w->ex = ava_rke_exponential_defaults();
    w->ex.base = NAN;
    w->ex.mean = 700.0;
    w->ex.depth = 0.24;
    w->constant.value = 100.0;
    w->linear.base = 500.0;
    w->linear.top = 0.0;
    w->tz[0] = 0.0; w->tz[1] = 0.5; w->tz[2] = 1.0; w->tz[3] = 2.4;
    w->tv[0] = 900.0; w->tv[1] = 300.0; w->tv[2] = 0.0; w->tv[3] = 0.0;
    w->table.n = 4;
    w->table.z = w->tz;
    w->table.value = w->tv;
    w->callback.fn = good_rke;
    w->balance.alpha = 0.2;
    w->balance.beta = 0.8;
    w->diffusive = ava_rke_diffusive_defaults();
    w->diffusive.alpha = 0.2;
    w->diffusive.beta = 0.8;
    w->diffusive.diffusivity = 0.01;
    w->pb = problem_make(27.0, 2.4, &ava_norem_type, &w->norem,
                         &ava_rke_exponential_type, &w->ex);
}

static void use_rke(world *w, const ava_rke_type *t, const void *p)
{
    w->pb.rke.type = t;
    w->pb.rke.params = p;
}

/* The problem must fail with `want`; the message must contain every needle
 * (case-insensitive), and the error record must agree with the return. */
static void expect(const char *label, const world *w, int want,
                   const char *n1, const char *n2, const char *n3)
{
    size_t cap = w->pb.points >= 2 && w->pb.points < 100000 ? w->pb.points : 2;
    ava_profile *prof = ava_profile_alloc(cap);
    ava_error err;
    int st;
    if (!CHECK(prof != NULL))
        return;
    prof->points = 7; /* must be reset to 0 on failure */
    memset(&err, 0, sizeof err);
    st = ava_solve(&w->pb, prof, &err);
    printf("%-40s -> %-26s \"%s\"\n", label, ava_strerror(st), err.message);
    CHECK_STATUS(st, want, &err);
    CHECK_INT(err.status, st);
    CHECK_INT(prof->points, 0);
    if (n1)
        CHECK_MSG_CONTAINS(err.message, n1);
    if (n2)
        CHECK_MSG_CONTAINS(err.message, n2);
    if (n3)
        CHECK_MSG_CONTAINS(err.message, n3);
    /* a NULL error record is allowed and gives the same status */
    CHECK_STATUS(ava_solve(&w->pb, prof, NULL), want, NULL);
    /* and the up-front check agrees on invalid parameters */
    if (want == AVA_EINVAL)
        CHECK_STATUS(ava_problem_check(&w->pb, &err), AVA_EINVAL, &err);
    ava_profile_free(prof);
}

static void fmtv(char *buf, size_t n, double v)
{
    if (isnan(v))
        snprintf(buf, n, "nan");
    else if (isinf(v))
        snprintf(buf, n, v > 0 ? "inf" : "-inf");
    else
        snprintf(buf, n, "%g", v);
}

/* One double field set to each of the bad values in turn. */
static void bad_field(const char *name, const char *unit, double *field,
                      world *w, const double *values, int nvalues)
{
    for (int i = 0; i < nvalues; i++) {
        double keep = *field;
        char v[32], label[96];
        fmtv(v, sizeof v, values[i]);
        snprintf(label, sizeof label, "%s = %s", name, v);
        *field = values[i];
        expect(label, w, AVA_EINVAL, name, v, unit);
        *field = keep;
    }
}

#define BAD(name, unit, field, ...)                                        \
    do {                                                                   \
        static const double vals_[] = {__VA_ARGS__};                       \
        world w_;                                                          \
        world_init(&w_);                                                   \
        bad_field(name, unit, &w_.field, &w_, vals_,                       \
                  (int)(sizeof vals_ / sizeof vals_[0]));                  \
    } while (0)

/* Same, after switching the problem to another rheology or R assumption. */
#define BAD_WITH(setup, name, unit, field, ...)                            \
    do {                                                                   \
        static const double vals_[] = {__VA_ARGS__};                       \
        world w_;                                                          \
        world_init(&w_);                                                   \
        setup;                                                             \
        bad_field(name, unit, &w_.field, &w_, vals_,                       \
                  (int)(sizeof vals_ / sizeof vals_[0]));                  \
    } while (0)

#define USE_MU_I (w_.pb.rheology.type = &ava_mu_i_type, \
                  w_.pb.rheology.params = &w_.mu_i, w_.pb.rke.type = NULL)
#define USE_CUSTOM (w_.pb.rheology.type = &ava_custom_type, \
                    w_.pb.rheology.params = &w_.custom)
#define USE_RKE(t, p) use_rke(&w_, &(t), &w_.p)

static void slope_and_problem(void)
{
    BAD("angle", "deg", pb.slope.angle, 0.0, 90.0, 95.0, -1.0, NAN, INFINITY,
        -INFINITY);
    BAD("height", "m", pb.slope.height, -1.0, 0.0, NAN, INFINITY);
    BAD("density", "kg/m^3", pb.slope.density, 0.0, -350.0, NAN, INFINITY);
    BAD("gravity", "m/s^2", pb.slope.gravity, 0.0, -9.81, NAN, INFINITY);
    BAD("slip", "m/s", pb.slip, NAN, INFINITY, -INFINITY);
    BAD("tolerance", NULL, pb.tolerance, NAN, -1.0, INFINITY);

    { /* too few points */
        world w;
        world_init(&w);
        w.pb.points = 1;
        expect("points = 1", &w, AVA_EINVAL, "points", "1", NULL);
        w.pb.points = 0;
        expect("points = 0", &w, AVA_EINVAL, "points", "0", NULL);
    }
    { /* more points than the profile holds */
        world w;
        ava_profile *prof = ava_profile_alloc(10);
        ava_error err;
        world_init(&w);
        w.pb.points = 11;
        if (CHECK(prof != NULL)) {
            CHECK_STATUS(ava_solve(&w.pb, prof, &err), AVA_EINVAL, &err);
            printf("%-40s -> \"%s\"\n", "points = 11 > capacity 10",
                   err.message);
            CHECK_MSG_CONTAINS(err.message, "points");
            CHECK_MSG_CONTAINS(err.message, "11");
            CHECK_MSG_CONTAINS(err.message, "10");
        }
        ava_profile_free(prof);
    }
    { /* policy out of the enum, missing rheology */
        world w;
        world_init(&w);
        w.pb.policy = 3;
        expect("policy = 3", &w, AVA_EINVAL, "policy", "3", NULL);
        w.pb.policy = -1;
        expect("policy = -1", &w, AVA_EINVAL, "policy", "-1", NULL);
        world_init(&w);
        w.pb.rheology.type = NULL;
        expect("rheology type NULL", &w, AVA_EINVAL, "rheology", NULL, NULL);
        world_init(&w);
        w.pb.rheology.params = NULL;
        expect("rheology params NULL", &w, AVA_EINVAL, "param", NULL, NULL);
    }
}

static void norem(void)
{
    BAD("cohesion", "Pa", norem.cohesion, -1.0, NAN, INFINITY);
    BAD("friction", NULL, norem.friction, -0.1, NAN, INFINITY);
    BAD("friction_exponent", NULL, norem.friction_exponent, 0.0, -1.0, NAN,
        INFINITY);
    BAD("viscosity", "Pa s", norem.viscosity, 0.0, -200.0, NAN, INFINITY);
    BAD("exponent", NULL, norem.exponent, 0.0, -1.0, NAN, INFINITY);
    BAD("production_decay", "1/s", norem.production_decay, -1.0, INFINITY);
    /* magnitudes whose powers and products leave double precision (F8) */
    BAD("exponent", "[0.05, 20]", norem.exponent, 8.2e107, 0.01, 21.0);
    BAD("friction_exponent", "[0.05, 20]", norem.friction_exponent, 4.5e-120, 25.0);
    BAD("viscosity", "[1e-12, 1e+12] Pa s", norem.viscosity, 1.9e-157, 1e13);
    BAD("production_decay", "0 or [1e-12, 1e+12] 1/s", norem.production_decay, 1.4e-76, 1e13);
    BAD("cohesion", "0 or [1e-12, 1e+12] Pa", norem.cohesion, 1e300, 1e-300);
    BAD("friction", "0 or [1e-12, 1e+12]", norem.friction, 1e300);
    /* alpha in [0, 1), beta >= 0, given instead of q */
    BAD_WITH((w_.norem.production_decay = NAN, w_.norem.beta = 0.8), "alpha",
             NULL, norem.alpha, 1.0, 1.5, -0.1, INFINITY);
    BAD_WITH((w_.norem.production_decay = NAN, w_.norem.alpha = 0.2), "beta",
             "1/s", norem.beta, -1.0, INFINITY);
    {
        world w;
        world_init(&w);
        w.norem.production_decay = NAN; /* neither q nor alpha, beta */
        expect("q, alpha, beta all NaN", &w, AVA_EINVAL, "production_decay",
               NULL, NULL);
        world_init(&w);
        w.norem.production_decay = NAN;
        w.norem.alpha = 0.2; /* alpha without beta */
        expect("alpha without beta", &w, AVA_EINVAL, "beta", NULL, NULL);
        world_init(&w);
        w.norem.alpha = 0.2; /* q = 0.8/(1-0.2) = 1, not 0.9 */
        w.norem.beta = 0.8;
        expect("q inconsistent with alpha, beta", &w, AVA_EINVAL,
               "production_decay", NULL, NULL);
    }
}

static void mu_i(void)
{
    BAD_WITH(USE_MU_I, "mu_s", NULL, mu_i.mu_s, -0.1, NAN, INFINITY);
    BAD_WITH(USE_MU_I, "mu_2", NULL, mu_i.mu_2, NAN, INFINITY);
    BAD_WITH((USE_MU_I, w_.mu_i.mu_s = 0.38), "mu_2", NULL, mu_i.mu_2, 0.3,
             0.38);
    BAD_WITH(USE_MU_I, "i0", NULL, mu_i.i0, 0.0, -1.0, NAN, INFINITY);
    BAD_WITH(USE_MU_I, "grain_diameter", "m", mu_i.grain_diameter, 0.0, -1.0,
             NAN, INFINITY);
    BAD_WITH(USE_MU_I, "particle_density", "kg/m^3", mu_i.particle_density,
             0.0, -917.0, NAN, INFINITY);
}

static void custom(void)
{
    world w;
    BAD_WITH(USE_CUSTOM, "shear_rate_scale", "1/s", custom.shear_rate_scale,
             0.0, -1.0, NAN, INFINITY);
    world_init(&w);
    w.pb.rheology.type = &ava_custom_type;
    w.pb.rheology.params = &w.custom;
    w.custom.stress = NULL;
    expect("custom stress NULL", &w, AVA_EINVAL, "stress", NULL, NULL);
    w.custom.stress = failing_stress;
    expect("custom stress fails", &w, AVA_ECALLBACK, NULL, NULL, NULL);
}

static void rke_prescribed(void)
{
    world w;
    BAD("depth", "m", ex.depth, 0.0, -1.0, NAN, INFINITY);
    BAD("mean", NULL, ex.mean, -5.0, INFINITY);
    BAD_WITH((w_.ex.mean = NAN), "base", NULL, ex.base, -5.0, INFINITY);
    /* beyond [0, 1e12] J/m^3 the thinning term overflows (fuzz finding F12) */
    BAD("mean", "[0, 1e+12] J/m^3", ex.mean, 1.7976931348623157e308, 1e13);
    BAD_WITH((w_.ex.mean = NAN), "base", "[0, 1e+12] J/m^3", ex.base, 1.7976931348623157e308);
    BAD("depth", "[1e-12, 1e+12] m", ex.depth, 1e-300, 1e300);
    world_init(&w);
    w.ex.base = 100.0; /* both given */
    expect("exponential: base and mean", &w, AVA_EINVAL, "base", "mean", NULL);
    w.ex.base = NAN;
    w.ex.mean = NAN; /* neither */
    expect("exponential: neither", &w, AVA_EINVAL, "base", "mean", NULL);

    BAD_WITH(USE_RKE(ava_rke_constant_type, constant), "value", NULL,
             constant.value, -1.0, NAN, INFINITY);
    BAD_WITH(USE_RKE(ava_rke_linear_type, linear), "base", NULL, linear.base,
             -1.0, NAN, INFINITY);
    BAD_WITH(USE_RKE(ava_rke_linear_type, linear), "top", NULL, linear.top,
             -1.0, NAN, INFINITY);

    /* tables */
    world_init(&w);
    use_rke(&w, &ava_rke_table_type, &w.table);
    w.tz[2] = 0.5; /* repeats 0.5 */
    expect("table z not increasing (repeat)", &w, AVA_EINVAL, "z", "0.5",
           NULL);
    w.tz[2] = 0.4; /* goes back */
    expect("table z decreasing", &w, AVA_EINVAL, "z", "0.4", NULL);
    w.tz[2] = NAN;
    expect("table z NaN", &w, AVA_EINVAL, "z", "nan", NULL);
    world_init(&w);
    use_rke(&w, &ava_rke_table_type, &w.table);
    w.tz[0] = 0.1; /* starts above the base */
    expect("table starts at 0.1 m", &w, AVA_EINVAL, "0.1", NULL, NULL);
    world_init(&w);
    use_rke(&w, &ava_rke_table_type, &w.table);
    w.tz[3] = 2.0; /* ends below h = 2.4 */
    expect("table ends at 2 m < h", &w, AVA_EINVAL, "2.4", NULL, NULL);
    world_init(&w);
    use_rke(&w, &ava_rke_table_type, &w.table);
    w.tv[1] = -5.0;
    expect("table value -5", &w, AVA_EINVAL, "value", "-5", NULL);
    w.tv[1] = INFINITY;
    expect("table value inf", &w, AVA_EINVAL, "value", "inf", NULL);
    w.tv[1] = NAN;
    expect("table value nan", &w, AVA_EINVAL, "value", "nan", NULL);
    world_init(&w);
    use_rke(&w, &ava_rke_table_type, &w.table);
    w.table.n = 1;
    expect("table n = 1", &w, AVA_EINVAL, "n", "1", NULL);
    w.table.n = 4;
    w.table.z = NULL;
    expect("table z NULL", &w, AVA_EINVAL, "z", NULL, NULL);

    /* callbacks */
    world_init(&w);
    use_rke(&w, &ava_rke_callback_type, &w.callback);
    w.callback.fn = NULL;
    expect("R callback NULL", &w, AVA_EINVAL, "fn", NULL, NULL);
    w.callback.fn = failing_rke;
    expect("R callback fails", &w, AVA_ECALLBACK, NULL, NULL, NULL);
    {
        /* a negative R from a callback must not become a NaN profile */
        ava_profile *prof = ava_profile_alloc(w.pb.points);
        ava_error err;
        int st;
        w.callback.fn = negative_rke;
        st = ava_solve(&w.pb, prof, &err);
        printf("%-40s -> %-26s \"%s\"\n", "R callback negative",
               ava_strerror(st), err.message);
        CHECK(st != AVA_OK);
        ava_profile_free(prof);
    }
}

static void rke_self_consistent(void)
{
    world w;
    BAD_WITH(USE_RKE(ava_rke_balance_type, balance), "alpha", NULL,
             balance.alpha, 0.0, 1.0, -0.1, NAN, INFINITY);
    BAD_WITH(USE_RKE(ava_rke_balance_type, balance), "beta", "1/s",
             balance.beta, 0.0, -1.0, NAN, INFINITY);
    BAD_WITH(USE_RKE(ava_rke_diffusive_type, diffusive), "alpha", NULL,
             diffusive.alpha, 0.0, 1.0, NAN);
    BAD_WITH(USE_RKE(ava_rke_diffusive_type, diffusive), "beta", "1/s",
             diffusive.beta, 0.0, -1.0, NAN, INFINITY);
    BAD_WITH(USE_RKE(ava_rke_diffusive_type, diffusive), "diffusivity",
             "m^2/s", diffusive.diffusivity, 0.0, -1.0, NAN, INFINITY);
    BAD_WITH(USE_RKE(ava_rke_diffusive_type, diffusive), "base", NULL,
             diffusive.base.value, NAN, INFINITY);
    BAD_WITH(USE_RKE(ava_rke_diffusive_type, diffusive), "top", NULL,
             diffusive.top.value, NAN, -INFINITY);
    world_init(&w);
    use_rke(&w, &ava_rke_diffusive_type, &w.diffusive);
    w.diffusive.cells = 7;
    expect("diffusive cells = 7", &w, AVA_EINVAL, "cells", "7", NULL);
    w.diffusive.cells = 2000;
    w.diffusive.top.kind = 5;
    expect("diffusive top kind = 5", &w, AVA_EINVAL, "top", "5", NULL);
    w.diffusive.top.kind = AVA_BC_VALUE;
    w.diffusive.top.value = -10.0; /* a negative R on the boundary */
    expect("diffusive top R = -10", &w, AVA_EINVAL, "top", "-10", NULL);

    /* the branch entry points check the problem too */
    {
        int count = -1;
        ava_error err;
        ava_profile *prof = ava_profile_alloc(w.pb.points);
        world_init(&w);
        use_rke(&w, &ava_rke_balance_type, &w.balance);
        w.pb.slope.angle = 95.0;
        CHECK_STATUS(ava_branch_count(&w.pb, &count, &err), AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "angle");
        world_init(&w);
        use_rke(&w, &ava_rke_balance_type, &w.balance);
        CHECK_STATUS(ava_solve_branch(&w.pb, -1, prof, &err), AVA_EINVAL,
                     &err);
        CHECK_MSG_CONTAINS(err.message, "branch");
        CHECK_STATUS(ava_solve_branch(&w.pb, 7, prof, &err), AVA_EINVAL,
                     &err);
        CHECK_MSG_CONTAINS(err.message, "7");
        ava_profile_free(prof);
    }
}

static void misc(void)
{
    world w;
    ava_profile *prof = ava_profile_alloc(201);
    ava_error err;
    double angle = 0.0;
    world_init(&w);
    /* calibration target must be a number */
    if (CHECK(prof != NULL)) {
        CHECK_STATUS(ava_calibrate_angle(&w.pb, NAN, 0.0, &angle, prof, &err),
                     AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "nan");
        w.pb.slope.height = -1.0;
        CHECK_STATUS(ava_calibrate_angle(&w.pb, 3.0, 0.0, &angle, prof, &err),
                     AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "height");
    }
    /* an interrupt flag already set stops the solve */
    {
        static volatile const int stop = 1;
        world_init(&w);
        w.pb.interrupt = &stop;
        if (prof) {
            CHECK_STATUS(ava_solve(&w.pb, prof, &err), AVA_EINTR, &err);
            CHECK_INT(prof->points, 0);
            /* and a failed profile cannot be interpolated */
            CHECK_STATUS(ava_profile_at(prof, 0.5, &angle, &err), AVA_EINVAL,
                         &err);
        }
    }
    /* caller-given output heights must run strictly from 0 to h */
    {
        double z[4] = {0.0, 1.0, 1.0, 2.4};
        world_init(&w);
        w.pb.points = 4;
        w.pb.heights = z;
        expect("heights repeat 1 m", &w, AVA_EINVAL, "heights", "1", NULL);
        z[2] = 1.5;
        z[0] = 0.2;
        expect("heights start at 0.2 m", &w, AVA_EINVAL, "heights", "0.2",
               NULL);
        z[0] = 0.0;
        z[3] = 2.0;
        expect("heights end at 2 m < h", &w, AVA_EINVAL, "heights", "2.4",
               NULL);
        z[3] = NAN;
        expect("heights end at nan", &w, AVA_EINVAL, "heights", "nan", NULL);
    }
    ava_profile_free(prof);
    /* allocation limits and NULL-safe free */
    CHECK(ava_profile_alloc(0) == NULL);
    CHECK(ava_profile_alloc(1) == NULL);
    ava_profile_free(NULL);
    /* every code has a text, unknown ones too */
    for (int s = -1; s <= 9; s++)
        CHECK(ava_strerror(s) != NULL && strlen(ava_strerror(s)) > 0);
    CHECK_MSG_CONTAINS(ava_strerror(AVA_EMPRIME), "m'");
    /* the direct checks */
    {
        ava_slope s = ava_slope_defaults();
        ava_rke r = {&ava_rke_exponential_type, &w.ex};
        ava_rheology rh = {&ava_norem_type, &w.norem};
        s.angle = 30.0;
        s.height = 2.0;
        CHECK_STATUS(ava_slope_check(&s, &err), AVA_OK, &err);
        s.height = NAN;
        CHECK_STATUS(ava_slope_check(&s, &err), AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "height");
        world_init(&w);
        w.norem.viscosity = -3.0;
        CHECK_STATUS(ava_rheology_check(&rh, &err), AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "viscosity");
        w.ex.depth = -0.5;
        CHECK_STATUS(ava_rke_check(&r, &err), AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "-0.5");
    }
}

int main(void)
{
    slope_and_problem();
    norem();
    mu_i();
    custom();
    rke_prescribed();
    rke_self_consistent();
    misc();
    return check_summary("test_bad_input");
}
