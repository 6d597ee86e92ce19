/* test_newtonian.c: a Newtonian layer against the parabola
 * u(z) = u0 + (rho g sin(phi)/m)(h z - z^2/2) and its exact diagnostics. */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-10

static void run(double angle, double h, double m, double u0, size_t points)
{
    ava_norem_params p = ava_newtonian_defaults();
    ava_problem pb = problem_make(angle, h, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    double phi = deg2rad(angle);
    double G = PAPER_RHO * PAPER_G * sin(phi); /* S gradient [Pa/m] */
    double Gn = PAPER_RHO * PAPER_G * cos(phi);
    double V = G * h * h / (3.0 * m);          /* mean of u - u0 [m/s] */
    double Um = u0 + V;
    double us = u0 + 1.5 * V;                  /* u(h) */
    int st;

    printf("newtonian: angle %g deg, h %g m, m %g Pa s, u0 %g m/s, %zu points\n",
           angle, h, m, u0, points);
    /* alpha = beta = 0 makes the whole dissipation viscous (eq. 33). */
    p.viscosity = m;
    p.alpha = 0.0;
    p.beta = 0.0;
    p.production_decay = 0.0;
    pb.slip = u0;
    pb.points = points;
    if (!CHECK(prof != NULL))
        return;
    st = ava_solve(&pb, prof, &err);
    if (!CHECK_STATUS(st, AVA_OK, &err)) {
        ava_profile_free(prof);
        return;
    }
    CHECK_INT(prof->points, points);
    for (size_t i = 0; i < points; i++) {
        double z = h * (double)i / (double)(points - 1);
        double u = u0 + G / m * (h * z - 0.5 * z * z);
        CHECK_ABS(prof->z[i], z, 1e-14 * h);
        /* pointwise values relative to their scale (u(0) may be 0) */
        CHECK_ABS(prof->u[i], u, RTOL * us);
        CHECK_ABS(prof->shear_rate[i], G * (h - z) / m, RTOL * G * h / m);
        CHECK_ABS(prof->stress[i], G * (h - z), 1e-12 * G * h);
        CHECK_ABS(prof->normal_stress[i], Gn * (h - z), 1e-12 * Gn * h);
        CHECK_ABS(prof->rke[i], 0.0, 0.0);
        CHECK_ABS(prof->mprime[i], 0.0, 0.0);
        if (i + 1 < points)
            CHECK_INT(prof->state[i], AVA_STATE_SHEARED);
    }
    CHECK_REL(prof->mean_velocity, Um, RTOL);
    CHECK_REL(prof->surface_velocity, us, RTOL);
    CHECK_REL(prof->basal_shear_rate, G * h / m, RTOL);
    CHECK_ABS(prof->plug_thickness, 0.0, 1e-12 * h);
    CHECK_ABS(prof->mean_rke, 0.0, 0.0);
    /* int S gdot = int G^2 (h - z)^2 / m = G^2 h^3 / (3 m) */
    CHECK_REL(prof->dissipation, G * G * h * h * h / (3.0 * m), RTOL);
    CHECK_REL(prof->dissipation_viscous, prof->dissipation, RTOL);
    CHECK_ABS(prof->dissipation_yield, 0.0, 1e-14 * prof->dissipation);
    CHECK_ABS(prof->dissipation_random, 0.0, 1e-14 * prof->dissipation);
    CHECK_REL(prof->gravity_work, G * h * Um, RTOL);
    CHECK_ABS(prof->basal_work, G * h * u0, 1e-12 * G * h * Um);
    CHECK_REL(prof->surface_factor, us / Um, RTOL);
    CHECK_REL(prof->shear_factor, (G * h / m) * h / Um, RTOL);
    /* int (u0 + v)^2 / h = u0^2 + 2 u0 V + (6/5) V^2 for the parabola v */
    CHECK_REL(prof->momentum_factor,
              (u0 * u0 + 2.0 * u0 * V + 1.2 * V * V) / (Um * Um), RTOL);
    if (u0 == 0.0) {
        /* the shape factors depth-averaged codes hard-code */
        CHECK_REL(prof->surface_factor, 1.5, RTOL);
        CHECK_REL(prof->shear_factor, 3.0, RTOL);
        CHECK_REL(prof->momentum_factor, 1.2, RTOL);
    }
    CHECK_ABS(prof->overthin_thickness, 0.0, 0.0);
    ava_profile_free(prof);
}

/* Output at caller-given, non-uniform heights: same parabola there. */
static void given_heights(void)
{
    static const double z[] = {0.0, 0.001, 0.05, 0.7, 1.3, 1.99, 2.0};
    const size_t n = sizeof z / sizeof z[0];
    const double h = 2.0, m = PAPER_M;
    double G = PAPER_RHO * PAPER_G * sin(deg2rad(30.0));
    ava_norem_params p = ava_newtonian_defaults();
    ava_problem pb = problem_make(30.0, h, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(n);
    ava_error err;
    p.viscosity = m;
    pb.points = n;
    pb.heights = z;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        for (size_t i = 0; i < n; i++) {
            CHECK_ABS(prof->z[i], z[i], 0.0);
            CHECK_ABS(prof->u[i], G / m * (h * z[i] - 0.5 * z[i] * z[i]),
                      RTOL * G * h * h / m);
        }
        CHECK_REL(prof->mean_velocity, G * h * h / (3.0 * m), RTOL);
    }
    ava_profile_free(prof);
}

int main(void)
{
    given_heights();
    run(30.0, 2.0, PAPER_M, 0.0, 201);
    run(30.0, 2.0, PAPER_M, 0.0, 2);
    run(10.0, 3.3, PAPER_M, 1.0, 1001);
    run(45.0, 0.5, 20.0, 0.0, 11);
    return check_summary("test_newtonian");
}
