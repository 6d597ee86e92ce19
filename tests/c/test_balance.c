/* test_balance.c: the local production-decay balance R = (alpha/beta) S gdot
 * (physics.md 3.5): branch counts per policy and the roots
 * sqrt(R) = A +- sqrt(A^2 + B) checked analytically. */
#include "check.h"
#include "fixture.h"

#define ALPHA 0.2
#define BETA 0.8                       /* [1/s] */
#define Q (BETA / (1.0 - ALPHA))       /* q = 1 [1/s] */
#define RATIO (ALPHA / BETA)           /* alpha/beta [s] */

/* Roots x = sqrt(R) at one height, physics.md 3.5:
 *   A = alpha S sqrt(m q)/(beta m),  B = alpha S D/(beta m). */
static int roots(double S, double D, double m, double x[2])
{
    double A = RATIO * S * sqrt(m * Q) / m, B = RATIO * S * D / m;
    double disc = A * A + B;
    if (disc < 0.0)
        return 0;
    x[0] = A - sqrt(disc);
    x[1] = A + sqrt(disc);
    return 1;
}

typedef struct setup {
    double angle, h, b, a, u0;
    ava_norem_params law;
    ava_rke_balance_params bal;
    ava_problem pb;
} setup;

static void setup_init(setup *s, double angle, double h, double b, double a,
                       double u0)
{
    s->angle = angle;
    s->h = h;
    s->b = b;
    s->a = a;
    s->u0 = u0;
    s->law = ava_buser_bartelt_defaults();
    s->law.cohesion = a;
    s->law.friction = b;
    s->law.friction_exponent = 1.0;
    s->law.viscosity = PAPER_M;
    s->law.exponent = 1.0;
    /* the same alpha, beta (so q) as the balance: one material */
    s->law.alpha = ALPHA;
    s->law.beta = BETA;
    s->law.production_decay = NAN;
    s->bal.alpha = ALPHA;
    s->bal.beta = BETA;
    s->pb = problem_make(angle, h, &ava_norem_type, &s->law,
                         &ava_rke_balance_type, &s->bal);
    s->pb.slip = u0;
}

/* D >= 0 everywhere: one branch under every policy; R = (alpha/beta) S gdot
 * pointwise; S and D are both proportional to h - z, so x = c (h - z) and
 * the profile is a parabola u = u0 + K (h z - z^2/2) with K = c^2/(r G). */
static void positive_d(int policy)
{
    setup s;
    ava_profile *prof;
    ava_error err;
    int count = -1;
    double phi, G, C, m = PAPER_M, x[2], c, K;
    setup_init(&s, 27.0, 2.0, 0.2, 0.0, 0.4);
    s.pb.policy = policy;
    phi = deg2rad(s.angle);
    G = PAPER_RHO * PAPER_G * sin(phi);
    C = PAPER_RHO * PAPER_G * (sin(phi) - s.b * cos(phi));
    roots(G, C, m, x); /* per unit h - z */
    c = x[1];
    K = c * c / (RATIO * G);
    /* the quadratic itself: K = (C + 2 sqrt(m q) c)/m */
    CHECK_REL(K, (C + 2.0 * sqrt(m * Q) * c) / m, 1e-13);
    CHECK(x[0] < 0.0); /* the other root is not a physical sqrt(R) */

    if (!CHECK_STATUS(ava_branch_count(&s.pb, &count, &err), AVA_OK, &err))
        return;
    CHECK_INT(count, 1);
    prof = ava_profile_alloc(s.pb.points);
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve_branch(&s.pb, 0, prof, &err), AVA_OK, &err)) {
        double Rscale = c * c * s.h * s.h;
        for (size_t i = 0; i < prof->points; i++) {
            double z = prof->z[i], w = s.h - z;
            double S = G * w, D = C * w;
            CHECK_ABS(prof->rke[i], RATIO * prof->stress[i] * prof->shear_rate[i],
                      1e-10 * Rscale);
            CHECK_ABS(prof->stress[i], S, 1e-12 * G * s.h);
            if (roots(S, D, m, x) && w > 0.0)
                CHECK_REL(prof->rke[i], x[1] * x[1], 1e-10);
            CHECK_ABS(prof->u[i], s.u0 + K * (s.h * z - 0.5 * z * z),
                      1e-10 * K * s.h * s.h);
            CHECK(prof->state[i] != AVA_STATE_OVERTHIN);
        }
        CHECK_REL(prof->mean_velocity, s.u0 + K * s.h * s.h / 3.0, 1e-10);
        CHECK_REL(prof->mean_rke, c * c * s.h * s.h / 3.0, 1e-10);
        /* steady, no diffusion: beta int R = alpha int S gdot */
        CHECK_REL(BETA * s.h * prof->mean_rke, ALPHA * prof->dissipation,
                  1e-10);
        CHECK_REL(prof->dissipation_random, ALPHA * prof->dissipation, 1e-10);
    }
    /* branch 1 does not exist */
    CHECK_STATUS(ava_solve_branch(&s.pb, 1, prof, &err), AVA_EINVAL, &err);
    ava_profile_free(prof);
}

/* b (1 - alpha) < tan(phi) < b: D < 0 at every height below the surface
 * but A^2 + B >= 0, so besides jammed (R = 0) two roots with m' > m exist
 * at every height; again x = c (h - z). */
static void negative_d(void)
{
    setup s;
    ava_profile *prof;
    ava_error err;
    int count = -1, st;
    double phi, G, C, m = PAPER_M, xc[2];
    int seen_jammed = 0, seen_low = 0, seen_high = 0;
    setup_init(&s, 28.0, 2.0, 0.6, 0.0, 0.25);
    phi = deg2rad(s.angle);
    G = PAPER_RHO * PAPER_G * sin(phi);
    C = PAPER_RHO * PAPER_G * (sin(phi) - s.b * cos(phi));
    CHECK(C < 0.0);
    CHECK(roots(G, C, m, xc)); /* per unit h - z */
    CHECK(xc[0] > 0.0);
    printf("D < 0 case: sqrt(R)/(h - z) = %.9g and %.9g [sqrt(Pa)/m]\n",
           xc[0], xc[1]);
    prof = ava_profile_alloc(s.pb.points);
    if (!CHECK(prof != NULL))
        return;

    /* ALLOW: every branch, none picked silently */
    s.pb.policy = AVA_POLICY_ALLOW;
    if (CHECK_STATUS(ava_branch_count(&s.pb, &count, &err), AVA_OK, &err) &&
        CHECK_INT(count, 3)) {
        for (int k = 0; k < count; k++) {
            double maxR = 0.0;
            if (!CHECK_STATUS(ava_solve_branch(&s.pb, k, prof, &err), AVA_OK,
                              &err))
                continue;
            CHECK_INT(prof->branch, k);
            for (size_t i = 0; i < prof->points; i++)
                maxR = fmax(maxR, prof->rke[i]);
            if (maxR == 0.0) { /* jammed */
                seen_jammed++;
                for (size_t i = 0; i < prof->points; i++)
                    CHECK_ABS(prof->u[i], s.u0, 0.0);
                CHECK_REL(prof->plug_thickness, s.h, 1e-12);
                continue;
            }
            /* which root: compare R(0) with both */
            {
                double R0 = prof->rke[0];
                int hi = fabs(R0 - pow(xc[1] * s.h, 2)) <
                         fabs(R0 - pow(xc[0] * s.h, 2));
                double c = xc[hi], K = c * c / (RATIO * G);
                if (hi)
                    seen_high++;
                else
                    seen_low++;
                printf("branch %d: %s root, U_m %.9g m/s\n", k,
                       hi ? "upper" : "lower", prof->mean_velocity);
                for (size_t i = 0; i < prof->points; i++) {
                    double z = prof->z[i], w = s.h - z, x[2];
                    if (w <= 0.0)
                        continue;
                    /* the roots from A, B at this very height */
                    CHECK(roots(G * w, C * w, m, x));
                    CHECK_REL(prof->rke[i], x[hi] * x[hi], 1e-10);
                    CHECK_ABS(prof->u[i], s.u0 + K * (s.h * z - 0.5 * z * z),
                              1e-10 * K * s.h * s.h);
                    CHECK_INT(prof->state[i], AVA_STATE_OVERTHIN);
                    /* m' > m, as physics.md 3.5 says for both roots */
                    CHECK(prof->mprime[i] > m);
                }
                CHECK_REL(prof->mean_velocity, s.u0 + K * s.h * s.h / 3.0,
                          1e-10);
                CHECK_REL(prof->overthin_thickness, s.h, 1e-6);
            }
        }
        CHECK_INT(seen_jammed, 1);
        CHECK_INT(seen_low, 1);
        CHECK_INT(seen_high, 1);
    }

    /* CLIP: only the jammed state, the layer slides rigidly at u0 */
    s.pb.policy = AVA_POLICY_CLIP;
    if (CHECK_STATUS(ava_branch_count(&s.pb, &count, &err), AVA_OK, &err))
        CHECK_INT(count, 1);
    if (CHECK_STATUS(ava_solve(&s.pb, prof, &err), AVA_OK, &err)) {
        for (size_t i = 0; i < prof->points; i++) {
            CHECK_ABS(prof->rke[i], 0.0, 0.0);
            CHECK_ABS(prof->shear_rate[i], 0.0, 0.0);
            CHECK_ABS(prof->u[i], s.u0, 0.0);
        }
        CHECK_REL(prof->plug_thickness, s.h, 1e-12);
        CHECK_ABS(prof->mean_velocity, s.u0, 1e-14);
    }

    /* ERROR: the m' > m roots are refused */
    s.pb.policy = AVA_POLICY_ERROR;
    st = ava_branch_count(&s.pb, &count, &err);
    printf("ERROR policy: ava_branch_count -> %s, count %d (%s)\n",
           ava_strerror(st), count, err.message);
    CHECK(st == AVA_OK || st == AVA_EMPRIME);
    CHECK_STATUS(ava_solve(&s.pb, prof, &err), AVA_EMPRIME, &err);
    CHECK(strlen(err.message) > 0);
    CHECK_INT(prof->points, 0);
    ava_profile_free(prof);
}

/* (h - z) gdot of the mixed case (cohesion, b = 0) on the sheared part. */
typedef struct mixed {
    double G, a, h, m;
} mixed;

static double mixed_gdot(double z, void *ctx)
{
    const mixed *M = ctx;
    double S = M->G * (M->h - z), D = S - M->a, x[2];
    if (D <= 0.0 || !roots(S, D, M->m, x))
        return 0.0;
    return (D + 2.0 * sqrt(M->m * Q) * x[1]) / M->m;
}

static double mixed_weighted(double z, void *ctx)
{
    const mixed *M = ctx;
    return (M->h - z) * mixed_gdot(z, ctx);
}

/* Cohesion: D >= 0 below zp = h - a/G, D < 0 above.  Under CLIP the layer
 * is jammed above zp (a plug of thickness a/G); below, the positive root.
 * Reference: the test's own Gauss-Legendre quadrature of gdot. */
static void mixed_clip(void)
{
    setup s;
    ava_profile *prof;
    ava_error err;
    mixed M;
    double zp, Um;
    int count = -1;
    setup_init(&s, 30.0, 2.0, 0.0, 800.0, 0.0);
    M.G = PAPER_RHO * PAPER_G * sin(deg2rad(30.0));
    M.a = 800.0;
    M.h = 2.0;
    M.m = PAPER_M;
    zp = M.h - M.a / M.G;
    Um = gl5(mixed_weighted, &M, 0.0, zp, 2000) / M.h;
    prof = ava_profile_alloc(s.pb.points);
    if (!CHECK(prof != NULL))
        return;
    s.pb.policy = AVA_POLICY_CLIP;
    if (CHECK_STATUS(ava_branch_count(&s.pb, &count, &err), AVA_OK, &err))
        CHECK_INT(count, 1);
    if (CHECK_STATUS(ava_solve(&s.pb, prof, &err), AVA_OK, &err)) {
        printf("cohesive balance (clip): U_m %.10g, reference %.10g m/s\n",
               prof->mean_velocity, Um);
        CHECK_REL(prof->mean_velocity, Um, 1e-9);
        CHECK_REL(prof->plug_thickness, M.a / M.G, 1e-9);
        for (size_t i = 0; i < prof->points; i++)
            CHECK_ABS(prof->shear_rate[i], mixed_gdot(prof->z[i], &M),
                      1e-10 * mixed_gdot(0.0, &M));
    }
    s.pb.policy = AVA_POLICY_ALLOW;
    if (ava_branch_count(&s.pb, &count, &err) == AVA_OK)
        printf("cohesive balance (allow): %d branches\n", count);
    else
        printf("cohesive balance (allow): %s\n", err.message);
    ava_profile_free(prof);
}

int main(void)
{
    positive_d(AVA_POLICY_CLIP);
    positive_d(AVA_POLICY_ALLOW);
    positive_d(AVA_POLICY_ERROR);
    negative_d();
    mixed_clip();
    return check_summary("test_balance");
}
