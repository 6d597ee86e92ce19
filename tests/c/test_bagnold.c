/* test_bagnold.c: Bagnold/Norem law n = 2 without R against
 * u = u0 + (2/3) sqrt(C/m) (h^(3/2) - (h - z)^(3/2)), C = rho g (sin - b cos). */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-8

/* m gdot^2 = C (h - z) gives gdot = K sqrt(h - z), K = sqrt(C/m); then
 *   U_m = u0 + (2/5) K h^(3/2),  u(h) = u0 + (2/3) K h^(3/2),
 *   int S gdot = G K (2/5) h^(5/2) with G = rho g sin(phi),
 * and for u0 = 0 the factors u(h)/U_m = 5/3, gdot(0) h/U_m = 5/2 and
 * int u^2/(h U_m^2) = (1 - 4/5 + 1/4)/(3/5)^2 = 5/4.  gdot'(z) is singular
 * at the surface, which the quadrature must cope with. */
static void run(double angle, double h, double b, double m, double u0,
                size_t points)
{
    ava_norem_params p = ava_bagnold_defaults();
    ava_problem pb = problem_make(angle, h, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    double phi = deg2rad(angle);
    double G = PAPER_RHO * PAPER_G * sin(phi);
    double C = PAPER_RHO * PAPER_G * (sin(phi) - b * cos(phi));
    double K = sqrt(C / m);
    double h32 = pow(h, 1.5);
    double Um = u0 + 0.4 * K * h32, us = u0 + K * h32 * 2.0 / 3.0;
    int st;

    printf("bagnold: angle %g deg, h %g m, b %g, m %g Pa s^2, u0 %g m/s\n",
           angle, h, b, m, u0);
    p.cohesion = 0.0;
    p.friction = b;
    p.friction_exponent = 1.0;
    p.viscosity = m;
    p.exponent = 2.0;
    p.production_decay = 0.0;
    p.alpha = NAN;
    p.beta = NAN;
    pb.slip = u0;
    pb.points = points;
    if (!CHECK(prof != NULL))
        return;
    st = ava_solve(&pb, prof, &err);
    if (!CHECK_STATUS(st, AVA_OK, &err)) {
        ava_profile_free(prof);
        return;
    }
    for (size_t i = 0; i < points; i++) {
        double z = prof->z[i];
        double u = u0 + 2.0 / 3.0 * K * (h32 - pow(h - z, 1.5));
        CHECK_ABS(prof->u[i], u, RTOL * us);
        CHECK_ABS(prof->shear_rate[i], K * sqrt(h - z), RTOL * K * sqrt(h));
    }
    CHECK_REL(prof->mean_velocity, Um, RTOL);
    CHECK_REL(prof->surface_velocity, us, RTOL);
    CHECK_REL(prof->basal_shear_rate, K * sqrt(h), RTOL);
    CHECK_REL(prof->dissipation, G * K * 0.4 * pow(h, 2.5), RTOL);
    CHECK_ABS(prof->plug_thickness, 0.0, 1e-12 * h);
    if (u0 == 0.0) {
        CHECK_REL(prof->surface_factor, 5.0 / 3.0, RTOL);
        CHECK_REL(prof->shear_factor, 2.5, RTOL);
        CHECK_REL(prof->momentum_factor, 1.25, RTOL);
    }
    ava_profile_free(prof);
}

/* tan(phi) <= b without R: no flow at all. */
static void no_flow(void)
{
    ava_norem_params p = ava_bagnold_defaults();
    ava_problem pb = problem_make(20.0, 1.0, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    p.friction = 0.5; /* tan(20 deg) = 0.364 */
    p.production_decay = 0.0;
    p.alpha = NAN;
    p.beta = NAN;
    pb.slip = 0.25;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        CHECK_ABS(prof->mean_velocity, 0.25, 1e-15);
        CHECK_ABS(prof->surface_velocity, 0.25, 1e-15);
        CHECK_REL(prof->plug_thickness, 1.0, 1e-12);
    }
    ava_profile_free(prof);
}

int main(void)
{
    run(30.0, 1.5, 0.0, 10.0, 0.0, 201);
    run(30.0, 1.5, 0.2, 10.0, 0.0, 2);
    run(38.0, 3.0, 0.5, 4.0, 0.0, 1001);
    run(25.0, 2.0, 0.1, 10.0, 1.0, 11);
    no_flow();
    return check_summary("test_bagnold");
}
