/* test_coulomb_viscous.c: S = b N + m gdot without R: no flow for
 * tan(phi) <= b, a Newtonian parabola with C = rho g (sin - b cos) above. */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-10

static const ava_rke_constant_params zero_rke = {0.0};

/* The three ways of saying R = 0 must agree. */
static void set_no_rke(ava_problem *pb, int how)
{
    if (how == 0) {
        pb->rke.type = NULL;
        pb->rke.params = NULL;
    } else if (how == 1) {
        pb->rke.type = &ava_rke_none_type;
        pb->rke.params = NULL;
    } else {
        pb->rke.type = &ava_rke_constant_type;
        pb->rke.params = &zero_rke;
    }
}

static void run(double angle, double h, double b, double u0, int how)
{
    ava_norem_params p = ava_coulomb_viscous_defaults();
    ava_problem pb = problem_make(angle, h, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    double phi = deg2rad(angle);
    double C = PAPER_RHO * PAPER_G * (sin(phi) - b * cos(phi));

    printf("coulomb-viscous: angle %g deg (tan %.4f), b %g, u0 %g, rke %d\n",
           angle, tan(phi), b, u0, how);
    p.cohesion = 0.0;
    p.friction = b;
    p.friction_exponent = 1.0;
    p.viscosity = PAPER_M;
    p.exponent = 1.0;
    p.production_decay = 0.0;
    p.alpha = NAN;
    p.beta = NAN;
    pb.slip = u0;
    set_no_rke(&pb, how);
    if (!CHECK(prof != NULL))
        return;
    if (!CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        ava_profile_free(prof);
        return;
    }
    if (C <= 0.0) { /* friction holds the whole layer */
        for (size_t i = 0; i < prof->points; i++) {
            CHECK_ABS(prof->u[i], u0, 0.0);
            CHECK_ABS(prof->shear_rate[i], 0.0, 0.0);
            CHECK_INT(prof->state[i], AVA_STATE_RIGID);
        }
        /* a constant integrated by quadrature: rounding only */
        CHECK_ABS(prof->mean_velocity, u0, 1e-14 * fmax(1.0, u0));
        CHECK_ABS(prof->surface_velocity, u0, 1e-14 * fmax(1.0, u0));
        CHECK_REL(prof->plug_thickness, h, 1e-12);
        CHECK_ABS(prof->dissipation, 0.0, 0.0);
    } else {
        double V = C * h * h / (3.0 * PAPER_M);
        double us = u0 + 1.5 * V;
        for (size_t i = 0; i < prof->points; i++) {
            double z = prof->z[i];
            CHECK_ABS(prof->u[i], u0 + C / PAPER_M * (h * z - 0.5 * z * z),
                      RTOL * us);
            CHECK_ABS(prof->shear_rate[i], C * (h - z) / PAPER_M,
                      RTOL * C * h / PAPER_M);
        }
        CHECK_REL(prof->mean_velocity, u0 + V, RTOL);
        CHECK_REL(prof->surface_velocity, us, RTOL);
        CHECK_REL(prof->basal_shear_rate, C * h / PAPER_M, RTOL);
        CHECK_ABS(prof->plug_thickness, 0.0, 1e-12 * h);
    }
    ava_profile_free(prof);
}

int main(void)
{
    for (int how = 0; how < 3; how++) {
        run(15.0, 2.0, 0.3, 0.0, how);  /* tan 0.268 < b */
        run(15.0, 2.0, 0.3, 1.0, how);  /* sliding rigid block */
        run(25.0, 2.0, 0.3, 0.0, how);  /* tan 0.466 > b */
        run(25.0, 3.3, 0.3, 1.0, how);
    }
    /* tan(phi) = b exactly (b computed from the angle): still no flow up to
     * rounding; a tiny C may leave gdot ~ 1e-16, so only U_m is checked */
    {
        double b = tan(deg2rad(18.0));
        ava_norem_params p = ava_coulomb_viscous_defaults();
        ava_problem pb = problem_make(18.0, 2.0, &ava_norem_type, &p, NULL, NULL);
        ava_profile *prof = ava_profile_alloc(pb.points);
        ava_error err;
        p.friction = b;
        p.viscosity = PAPER_M;
        if (CHECK(prof != NULL) &&
            CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err))
            CHECK_ABS(prof->mean_velocity, 0.0, 1e-12);
        ava_profile_free(prof);
    }
    return check_summary("test_coulomb_viscous");
}
