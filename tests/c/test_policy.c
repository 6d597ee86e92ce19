/* test_policy.c: the three m' > m policies where D < 0 but the random
 * energy term D + 2 sqrt(m q R) > 0 (physics.md 2.2): CLIP -> rigid,
 * ALLOW -> flows and reports where, ERROR -> AVA_EMPRIME. */
#include "check.h"
#include "fixture.h"

#define M PAPER_M
#define QD 0.9 /* q [1/s] */

/* f(z) = D(z) + 2 sqrt(m q R(z)); m' > m exactly where D < 0 < f. */
typedef struct layer {
    double h, G, Gn, a, b;          /* S = G (h - z), N = Gn (h - z) */
    double R0, zc;                  /* table: R0 at 0, 0 at zc and above */
    double E0, z0;                  /* or exponential: E0 exp(-z/z0) */
} layer;

static double layer_R(const layer *L, double z)
{
    if (L->zc > 0.0)
        return z < L->zc ? L->R0 * (1.0 - z / L->zc) : 0.0;
    return L->E0 * exp(-z / L->z0);
}

static double layer_D(const layer *L, double z)
{
    return L->G * (L->h - z) - L->a - L->b * L->Gn * (L->h - z);
}

static double layer_f(const layer *L, double z)
{
    return layer_D(L, z) + 2.0 * sqrt(M * QD * layer_R(L, z));
}

/* gdot under ALLOW (flows wherever f > 0) or CLIP (only where D >= 0). */
static double gdot_allow(double z, void *ctx)
{
    return fmax(0.0, layer_f(ctx, z)) / M;
}

static double gdot_clip(double z, void *ctx)
{
    return layer_D(ctx, z) >= 0.0 ? gdot_allow(z, ctx) : 0.0;
}

/* The root of f in [lo, hi] (f changes sign there), by bisection. */
static double bisect(const layer *L, double lo, double hi)
{
    double flo = layer_f(L, lo);
    for (int i = 0; i < 200 && hi - lo > 1e-15 * L->h; i++) {
        double mid = 0.5 * (lo + hi), fm = layer_f(L, mid);
        if ((fm > 0.0) == (flo > 0.0)) {
            lo = mid;
            flo = fm;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

/* U_m - u0 = (1/h) int (h - z) gdot dz over [0, h] split at the kinks. */
typedef struct wctx {
    double (*gdot)(double, void *);
    layer *L;
} wctx;

static double weighted(double z, void *ctx)
{
    wctx *w = ctx;
    return (w->L->h - z) * w->gdot(z, w->L);
}

static double mean_ref(double (*gdot)(double, void *), layer *L,
                       const double *cuts, int ncuts, double u0)
{
    wctx w = {gdot, L};
    double sum = 0.0, a = 0.0;
    for (int i = 0; i <= ncuts; i++) {
        double b = i < ncuts ? cuts[i] : L->h;
        if (b > a)
            sum += gl5(weighted, &w, a, b, 1000);
        a = b;
    }
    return u0 + sum / L->h;
}

static ava_norem_params law_of(const layer *L)
{
    ava_norem_params p = ava_buser_bartelt_defaults();
    p.cohesion = L->a;
    p.friction = L->b;
    p.friction_exponent = 1.0;
    p.viscosity = M;
    p.exponent = 1.0;
    p.production_decay = QD;
    p.alpha = NAN;
    p.beta = NAN;
    return p;
}

/* Case 1: tan(phi) < b (D < 0 everywhere), R linear from R0 at z = 0 to 0
 * at zc, 0 above: the base flows only by m' > m, up to the root z1 of f. */
static void coulomb_case(void)
{
    const double angle = 28.0, u0 = 0.3;
    layer L = {0};
    double phi = deg2rad(angle), z1, Um;
    double tz[3], tv[3];
    ava_rke_table_params t = {3, tz, tv};
    ava_norem_params p;
    ava_problem pb;
    ava_profile *prof = ava_profile_alloc(201);
    ava_error err;

    L.h = 2.0;
    L.G = PAPER_RHO * PAPER_G * sin(phi);
    L.Gn = PAPER_RHO * PAPER_G * cos(phi);
    L.b = 0.6; /* tan(28 deg) = 0.532 */
    L.R0 = 2000.0;
    L.zc = 0.5;
    tz[0] = 0.0; tz[1] = L.zc; tz[2] = L.h;
    tv[0] = L.R0; tv[1] = 0.0; tv[2] = 0.0;
    p = law_of(&L);
    pb = problem_make(angle, L.h, &ava_norem_type, &p, &ava_rke_table_type, &t);
    pb.slip = u0;
    CHECK(layer_D(&L, 0.0) < 0.0 && layer_f(&L, 0.0) > 0.0);
    CHECK(layer_f(&L, L.zc) < 0.0);
    z1 = bisect(&L, 0.0, L.zc);
    Um = mean_ref(gdot_allow, &L, &z1, 1, u0);
    printf("coulomb case: f(z1) = 0 at z1 = %.12f m, U_m (allow) = %.10f m/s\n",
           z1, Um);
    if (!CHECK(prof != NULL))
        return;

    pb.policy = AVA_POLICY_CLIP;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        for (size_t i = 0; i < prof->points; i++) {
            CHECK_ABS(prof->shear_rate[i], 0.0, 0.0);
            CHECK_ABS(prof->u[i], u0, 0.0);
            CHECK_INT(prof->state[i], AVA_STATE_RIGID);
        }
        CHECK_REL(prof->plug_thickness, L.h, 1e-12);
        CHECK_ABS(prof->overthin_thickness, 0.0, 0.0);
        CHECK(isnan(prof->overthin_from) && isnan(prof->overthin_to));
    }

    pb.policy = AVA_POLICY_ALLOW;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        CHECK_REL(prof->mean_velocity, Um, 1e-9);
        CHECK_ABS(prof->overthin_from, 0.0, 1e-12);
        CHECK_REL(prof->overthin_to, z1, 1e-8);
        CHECK_REL(prof->overthin_thickness, z1, 1e-8);
        CHECK_REL(prof->plug_thickness, L.h - z1, 1e-8);
        for (size_t i = 0; i < prof->points; i++) {
            double z = prof->z[i];
            CHECK_ABS(prof->shear_rate[i], gdot_allow(z, &L),
                      1e-10 * gdot_allow(0.0, &L));
            if (z < z1) {
                CHECK_INT(prof->state[i], AVA_STATE_OVERTHIN);
                CHECK(prof->mprime[i] > M);
            } else if (z > z1) {
                CHECK_INT(prof->state[i], AVA_STATE_RIGID);
            }
        }
    }

    pb.policy = AVA_POLICY_ERROR;
    CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_EMPRIME, &err);
    printf("ERROR policy message: %s\n", err.message);
    CHECK(check_contains_ci_(err.message, "z =") ||
          check_contains_ci_(err.message, "height"));
    CHECK_MSG_CONTAINS(err.message, "m'");
    CHECK_INT(prof->points, 0);
    ava_profile_free(prof);
}

/* Case 2: cohesion, b = 0, exponential R: D >= 0 below zp = h - a/G and
 * D < 0 above; the random term keeps f > 0 up to z2 > zp.  CLIP: plug from
 * zp; ALLOW: overthin on (zp, z2), plug from z2. */
static void cohesion_case(void)
{
    const double angle = 30.0, u0 = 0.0;
    layer L = {0};
    ava_rke_exponential_params e = ava_rke_exponential_defaults();
    ava_norem_params p;
    ava_problem pb;
    ava_profile *prof = ava_profile_alloc(101);
    ava_error err;
    double zp, z2, cuts[2];

    L.h = 2.0;
    L.G = PAPER_RHO * PAPER_G * sin(deg2rad(angle));
    L.a = 1000.0;
    L.E0 = 500.0;
    L.z0 = 0.5;
    e.base = L.E0;
    e.mean = NAN;
    e.depth = L.z0;
    p = law_of(&L);
    pb = problem_make(angle, L.h, &ava_norem_type, &p,
                      &ava_rke_exponential_type, &e);
    pb.points = 101;
    pb.slip = u0;
    zp = L.h - L.a / L.G;
    CHECK(layer_f(&L, L.h) < 0.0);
    z2 = bisect(&L, zp, L.h);
    printf("cohesion case: D = 0 at zp = %.12f m, f = 0 at z2 = %.12f m\n", zp,
           z2);
    if (!CHECK(prof != NULL))
        return;

    pb.policy = AVA_POLICY_CLIP;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        CHECK_REL(prof->plug_thickness, L.h - zp, 1e-9);
        CHECK_REL(prof->mean_velocity, mean_ref(gdot_clip, &L, &zp, 1, u0),
                  1e-9);
        CHECK_ABS(prof->overthin_thickness, 0.0, 0.0);
        for (size_t i = 0; i < prof->points; i++)
            CHECK_ABS(prof->shear_rate[i], gdot_clip(prof->z[i], &L),
                      1e-10 * gdot_clip(0.0, &L));
    }

    pb.policy = AVA_POLICY_ALLOW;
    cuts[0] = zp;
    cuts[1] = z2;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        CHECK_REL(prof->plug_thickness, L.h - z2, 1e-8);
        CHECK_REL(prof->overthin_from, zp, 1e-8);
        CHECK_REL(prof->overthin_to, z2, 1e-8);
        CHECK_REL(prof->overthin_thickness, z2 - zp, 1e-7);
        CHECK_REL(prof->mean_velocity, mean_ref(gdot_allow, &L, cuts, 2, u0),
                  1e-9);
        for (size_t i = 0; i < prof->points; i++) {
            double z = prof->z[i];
            CHECK_ABS(prof->shear_rate[i], gdot_allow(z, &L),
                      1e-10 * gdot_allow(0.0, &L));
            if (z < zp)
                CHECK_INT(prof->state[i], AVA_STATE_SHEARED);
            else if (z > zp && z < z2)
                CHECK_INT(prof->state[i], AVA_STATE_OVERTHIN);
            else if (z > z2)
                CHECK_INT(prof->state[i], AVA_STATE_RIGID);
        }
    }

    pb.policy = AVA_POLICY_ERROR;
    CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_EMPRIME, &err);
    printf("ERROR policy message: %s\n", err.message);
    ava_profile_free(prof);
}

/* The prepared inverse (the per-solve constants of the law, used by the
 * profile solver) gives exactly what the plain hook gives, under every
 * policy, on both sides of the yield stress and with and without R. */
static void prepared_case(void)
{
    ava_norem_params laws[5];
    laws[0] = ava_buser_bartelt_defaults();
    laws[1] = ava_bingham_defaults();
    laws[2] = ava_buser_bartelt_defaults();
    laws[2].cohesion = 300.0;
    laws[2].alpha = 0.3;
    laws[2].beta = 0.6;
    laws[2].production_decay = NAN;
    laws[3] = ava_bagnold_defaults();     /* n = 2 with R: the root find */
    laws[3].production_decay = 0.8;
    laws[4] = ava_buser_bartelt_defaults();
    laws[4].friction_exponent = 1.2;      /* Y = a + b N^k with pow */
    const ava_rheology_type *t = &ava_norem_type;
    int mismatches = 0, cases = 0;
    if (!CHECK(t->prepare && t->shear_rate_prepared))
        return;
    for (int l = 0; l < 5; l++) {
        double cache[AVA_RHEOLOGY_CACHE];
        t->prepare(&laws[l], cache);
        for (int pol = AVA_POLICY_CLIP; pol <= AVA_POLICY_ERROR; pol++)
            for (int i = 0; i < 40; i++) {
                double N = 200.0 * i, S = (0.1 + 0.02 * i) * N + 50.0 * (i % 7) - 150.0;
                double R = (i % 3) ? 10.0 * i * i : 0.0;
                ava_local a, b;
                ava_error ea, eb;
                int sa = t->shear_rate(&laws[l], S, N, R, (ava_policy)pol, &a, &ea);
                int sb = t->shear_rate_prepared(&laws[l], cache, S, N, R, (ava_policy)pol, &b, &eb);
                cases++;
                if (sa != sb || (sa == AVA_OK && (a.shear_rate != b.shear_rate ||
                                                  a.mprime != b.mprime || a.state != b.state))) {
                    mismatches++;
                    printf("law %d policy %d S %g N %g R %g: status %d/%d gdot %.17g/%.17g\n", l, pol,
                           S, N, R, sa, sb, a.shear_rate, b.shear_rate);
                }
            }
    }
    printf("prepared vs plain inverse: %d of %d cases differ\n", mismatches, cases);
    CHECK_INT(mismatches, 0);
}

int main(void)
{
    coulomb_case();
    cohesion_case();
    prepared_case();
    return check_summary("test_policy");
}
