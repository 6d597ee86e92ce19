/* test_mu_i.c: mu(I) rheology on an incline: constant inertial number,
 * Bagnold-shaped profile, no flow below mu_s, no steady flow above mu_2. */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-8

static ava_mu_i_params params(void)
{
    ava_mu_i_params p = ava_mu_i_defaults();
    p.mu_s = 0.38;               /* tan(20.8 deg) */
    p.mu_2 = 0.64;               /* tan(32.6 deg) */
    p.i0 = 0.279;
    p.grain_diameter = 0.005;    /* [m] */
    p.particle_density = 917.0;  /* ice [kg/m^3] */
    return p;
}

/* S/N = tan(phi) at every height, so mu(I) = tan(phi) fixes
 *   I = I0 (tan - mu_s)/(mu_2 - tan),
 * and gdot = I sqrt(N/rho_p)/d = K sqrt(h - z), K = (I/d) sqrt(rho g cos/rho_p):
 *   u = u0 + (2/3) K (h^(3/2) - (h - z)^(3/2)),  U_m = u0 + (2/5) K h^(3/2). */
static void steady(double angle, double h, double u0, size_t points)
{
    ava_mu_i_params p = params();
    ava_problem pb = problem_make(angle, h, &ava_mu_i_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    double phi = deg2rad(angle), t = tan(phi);
    double I = p.i0 * (t - p.mu_s) / (p.mu_2 - t);
    double K = I / p.grain_diameter *
               sqrt(PAPER_RHO * PAPER_G * cos(phi) / p.particle_density);
    double h32 = pow(h, 1.5);
    double us = u0 + 2.0 / 3.0 * K * h32;

    printf("mu(I): angle %g deg, h %g m, u0 %g: I = %.6g, U_m = %.6g m/s\n",
           angle, h, u0, I, u0 + 0.4 * K * h32);
    pb.slip = u0;
    pb.points = points;
    if (!CHECK(prof != NULL))
        return;
    if (!CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        ava_profile_free(prof);
        return;
    }
    for (size_t i = 0; i < points; i++) {
        double z = prof->z[i];
        CHECK_ABS(prof->u[i], u0 + 2.0 / 3.0 * K * (h32 - pow(h - z, 1.5)),
                  RTOL * us);
        if (i + 1 < points) /* at z = h, N = S = 0 and I is undefined */
            CHECK_REL(prof->shear_rate[i], K * sqrt(h - z), RTOL);
    }
    CHECK_REL(prof->mean_velocity, u0 + 0.4 * K * h32, RTOL);
    CHECK_REL(prof->surface_velocity, us, RTOL);
    CHECK_REL(prof->basal_shear_rate, K * sqrt(h), RTOL);
    CHECK_ABS(prof->plug_thickness, 0.0, 1e-12 * h);
    ava_profile_free(prof);
}

/* tan(phi) <= mu_s: the whole layer is rigid and slides at u0. */
static void no_flow(double angle, double u0)
{
    ava_mu_i_params p = params();
    ava_problem pb = problem_make(angle, 2.0, &ava_mu_i_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    pb.slip = u0;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        for (size_t i = 0; i < pb.points; i++) {
            CHECK_ABS(prof->u[i], u0, 0.0);
            CHECK_ABS(prof->shear_rate[i], 0.0, 0.0);
        }
        /* a constant integrated by quadrature: rounding only */
        CHECK_ABS(prof->mean_velocity, u0, 1e-14 * fmax(1.0, u0));
        CHECK_REL(prof->plug_thickness, 2.0, 1e-12);
    }
    ava_profile_free(prof);
}

/* tan(phi) >= mu_2: friction cannot balance gravity, no steady state. */
static void accelerating(double angle)
{
    ava_mu_i_params p = params();
    ava_problem pb = problem_make(angle, 2.0, &ava_mu_i_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    if (!CHECK(prof != NULL))
        return;
    CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_ENOSTEADY, &err);
    CHECK(strlen(err.message) > 0);
    CHECK_INT(prof->points, 0);
    ava_profile_free(prof);
}

int main(void)
{
    steady(25.0, 2.0, 0.0, 201);
    steady(25.0, 2.0, 0.0, 2);
    steady(30.0, 0.8, 0.5, 1001);
    steady(21.0, 3.0, 0.0, 17);  /* just above mu_s: slow flow */
    no_flow(20.0, 0.0);
    no_flow(20.0, 1.5);
    no_flow(atan(0.38) * 180.0 / TEST_PI - 1e-9, 0.0); /* just below mu_s */
    accelerating(35.0);
    accelerating(atan(0.64) * 180.0 / TEST_PI + 1e-9);
    return check_summary("test_mu_i");
}
