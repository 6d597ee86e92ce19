/* test_power_law.c: the generic exponent path (n != 1, 2 and n = 2 with R)
 * against analytic power-law profiles and the test's own root find. */
#include "check.h"
#include "fixture.h"

/* Without R, m gdot^n = C (h - z) gives gdot = (C (h - z)/m)^(1/n) and
 *   u = u0 + (C/m)^(1/n) (h^e - (h - z)^e)/e,  e = 1 + 1/n,
 *   U_m = u0 + (C/m)^(1/n) h^e/(e + 1). */
static void no_rke(double n, double angle, double h, double b, double m,
                   double u0)
{
    ava_norem_params p = ava_norem_defaults();
    ava_problem pb = problem_make(angle, h, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    double phi = deg2rad(angle);
    double C = PAPER_RHO * PAPER_G * (sin(phi) - b * cos(phi));
    double K = pow(C / m, 1.0 / n), e = 1.0 + 1.0 / n;
    double us = u0 + K * pow(h, e) / e;
    p.cohesion = 0.0;
    p.friction = b;
    p.friction_exponent = 1.0;
    p.viscosity = m;
    p.exponent = n;
    p.production_decay = 0.0;
    p.alpha = NAN;
    p.beta = NAN;
    pb.slip = u0;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        printf("power law n = %g: U_m %.10g m/s\n", n, prof->mean_velocity);
        CHECK_REL(prof->mean_velocity, u0 + K * pow(h, e) / (e + 1.0), 1e-8);
        CHECK_REL(prof->surface_velocity, us, 1e-8);
        for (size_t i = 0; i < prof->points; i++)
            CHECK_ABS(prof->u[i],
                      u0 + K * (pow(h, e) - pow(h - prof->z[i], e)) / e,
                      1e-8 * us);
    }
    ava_profile_free(prof);
}

/* With R (n > 1): S = b N + m g^n - 2 sqrt(m q R) g^((n-1)/2) = S, solved
 * here by plain bisection; f(g) starts at -D <= 0, falls, then rises
 * without bound, so it has exactly one positive root for D >= 0. */
typedef struct law {
    double n, m, q, b, R0, z0, h, G, Gn;
} law;

static double law_gdot(double z, void *ctx)
{
    const law *L = ctx;
    double R = L->R0 * exp(-z / L->z0);
    double D = (L->G - L->b * L->Gn) * (L->h - z);
    double s = sqrt(L->m * L->q * R);
    double lo = 0.0, hi = 1.0;
#define F(g) (L->m * pow((g), L->n) - 2.0 * s * pow((g), 0.5 * (L->n - 1.0)) - D)
    while (F(hi) <= 0.0)
        hi *= 2.0;
    for (int it = 0; it < 400 && hi - lo > 1e-16 * hi; it++) {
        double mid = 0.5 * (lo + hi);
        if (F(mid) > 0.0)
            hi = mid;
        else
            lo = mid;
    }
#undef F
    return 0.5 * (lo + hi);
}

/* (h - z) gdot: U_m - u0 = (1/h) int_0^h (h - z) gdot dz (by parts). */
static double law_weighted(double z, void *ctx)
{
    const law *L = ctx;
    return (L->h - z) * law_gdot(z, ctx);
}

static void with_rke(double n, double angle, double h, double b, double m,
                     double q, double R0, double z0, double u0)
{
    ava_norem_params p = ava_norem_defaults();
    ava_rke_exponential_params e = ava_rke_exponential_defaults();
    ava_problem pb = problem_make(angle, h, &ava_norem_type, &p,
                                  &ava_rke_exponential_type, &e);
    ava_profile *prof = ava_profile_alloc(21);
    ava_error err;
    double phi = deg2rad(angle);
    law L = {n, m, q, b, R0, z0, h, PAPER_RHO * PAPER_G * sin(phi),
             PAPER_RHO * PAPER_G * cos(phi)};
    double Um = u0 + gl5(law_weighted, &L, 0.0, h, 2000) / h;
    p.cohesion = 0.0;
    p.friction = b;
    p.friction_exponent = 1.0;
    p.viscosity = m;
    p.exponent = n;
    p.production_decay = q;
    p.alpha = NAN;
    p.beta = NAN;
    e.base = R0;
    e.mean = NAN;
    e.depth = z0;
    pb.slip = u0;
    pb.points = 21;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        printf("n = %g with R: U_m %.10g m/s, bisection + Gauss-Legendre "
               "%.10g m/s\n", n, prof->mean_velocity, Um);
        CHECK_REL(prof->mean_velocity, Um, 1e-8);
        for (size_t i = 0; i < prof->points; i++) {
            double z = prof->z[i];
            double u = u0 + (z > 0 ? gl5(law_gdot, &L, 0.0, z, 400) : 0.0);
            CHECK_REL(prof->shear_rate[i], law_gdot(z, &L), 1e-9);
            CHECK_ABS(prof->u[i], u, 1e-8 * prof->surface_velocity);
        }
    }
    ava_profile_free(prof);
}

int main(void)
{
    no_rke(0.5, 30.0, 1.0, 0.2, 400.0, 0.0);  /* shear thickening in S */
    no_rke(1.5, 30.0, 1.5, 0.2, 50.0, 0.0);
    no_rke(3.0, 35.0, 2.0, 0.3, 5.0, 1.0);
    with_rke(2.0, 30.0, 1.5, 0.2, 10.0, 0.8, 2000.0, 0.3, 0.0);
    with_rke(2.0, 27.0, 2.4, 0.2554, 10.0, 1.0737, 700.0, 0.24, 0.5);
    with_rke(1.5, 30.0, 1.5, 0.2, 50.0, 0.8, 2000.0, 0.3, 0.0);
    return check_summary("test_power_law");
}
