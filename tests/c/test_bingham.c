/* test_bingham.c: Bingham layer (cohesion a, b = 0, n = 1): plug of
 * thickness a/(rho g sin(phi)) riding on a sheared parabola. */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-9

/* With G = rho g sin(phi) and the plug base zp = h - a/G (zp > 0):
 *   gdot = G (zp - z)/m and u = u0 + (G/m)(zp z - z^2/2)   for z < zp,
 *   u = up = u0 + G zp^2/(2 m)                              for z >= zp,
 *   U_m = (1/h)[int_0^zp u + (h - zp) up] = u0 + G zp^2 (3h - zp)/(6 m h). */
static void run(double angle, double h, double a, double u0, size_t points)
{
    ava_norem_params p = ava_bingham_defaults();
    ava_problem pb = problem_make(angle, h, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    double m = PAPER_M;
    double G = PAPER_RHO * PAPER_G * sin(deg2rad(angle));
    double hp = a / G < h ? a / G : h;   /* plug thickness [m] */
    double zp = h - hp;                  /* plug base [m] */
    double up = u0 + G * zp * zp / (2.0 * m);
    double Um = u0 + G * zp * zp * (3.0 * h - zp) / (6.0 * m * h);
    int st;

    printf("bingham: angle %g deg, h %g m, a %g Pa, u0 %g m/s: plug %g m\n",
           angle, h, a, u0, hp);
    p.cohesion = a;
    p.friction = 0.0;
    p.viscosity = m;
    p.exponent = 1.0;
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
    for (size_t i = 0; i < points; i++) {
        double z = prof->z[i];
        double u = z < zp ? u0 + G / m * (zp * z - 0.5 * z * z) : up;
        double gd = z < zp ? G * (zp - z) / m : 0.0;
        CHECK_ABS(prof->u[i], u, RTOL * up);
        CHECK_ABS(prof->shear_rate[i], gd, RTOL * (G * h / m));
        if (z > zp)
            CHECK_INT(prof->state[i], AVA_STATE_RIGID);
    }
    CHECK_REL(prof->plug_thickness, hp, RTOL);
    CHECK_REL(prof->surface_velocity, up, RTOL);
    CHECK_REL(prof->mean_velocity, Um, RTOL);
    CHECK_REL(prof->basal_shear_rate, G * zp / m, RTOL);
    if (zp > 0.0) {
        /* int S gdot = (G^2/m)(hp zp^2/2 + zp^3/3), split into the yield
         * part a (up - u0) and the viscous part G^2 zp^3/(3 m) (alpha = 0) */
        CHECK_REL(prof->dissipation,
                  G * G / m * (hp * zp * zp / 2.0 + zp * zp * zp / 3.0), RTOL);
        CHECK_REL(prof->dissipation_yield, a * (up - u0), RTOL);
        CHECK_REL(prof->dissipation_viscous, G * G * zp * zp * zp / (3.0 * m),
                  RTOL);
    } else {
        CHECK_ABS(prof->dissipation, 0.0, 0.0);
        CHECK_ABS(prof->mean_velocity, u0, 0.0);
    }
    ava_profile_free(prof);
}

int main(void)
{
    run(30.0, 2.0, 1000.0, 0.0, 201);  /* plug 0.58 m */
    run(30.0, 2.0, 1000.0, 0.0, 2);    /* accuracy independent of points */
    run(30.0, 2.0, 1000.0, 0.5, 37);   /* with slip, kink between points */
    run(15.0, 1.2, 150.0, 0.0, 1001);  /* thin plug */
    run(20.0, 1.0, 5000.0, 0.3, 51);   /* a > S(0): rigid throughout */
    return check_summary("test_bingham");
}
