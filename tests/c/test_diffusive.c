/* test_diffusive.c: steady production-decay-diffusion of R,
 * k_R R'' + alpha S gdot - beta R = 0: the integrated balance
 * beta int R = alpha int S gdot + flux in - flux out, the boundary values,
 * and the local-balance limit of a tiny diffusivity. */
#include "check.h"
#include "fixture.h"

#define ALPHA 0.3
#define BETA 1.0 /* [1/s] */
#define H 2.0
#define ANGLE 27.0
#define B 0.2

typedef struct setup {
    ava_norem_params law;
    ava_rke_diffusive_params dif;
    ava_problem pb;
} setup;

static void setup_init(setup *s, double diffusivity)
{
    s->law = ava_buser_bartelt_defaults();
    s->law.cohesion = 0.0;
    s->law.friction = B; /* tan(27 deg) = 0.51 > b: D >= 0, m' <= m */
    s->law.friction_exponent = 1.0;
    s->law.viscosity = PAPER_M;
    s->law.exponent = 1.0;
    s->law.alpha = ALPHA;
    s->law.beta = BETA;
    s->law.production_decay = NAN;
    s->dif = ava_rke_diffusive_defaults();
    s->dif.alpha = ALPHA;
    s->dif.beta = BETA;
    s->dif.diffusivity = diffusivity;
    s->pb = problem_make(ANGLE, H, &ava_norem_type, &s->law,
                         &ava_rke_diffusive_type, &s->dif);
}

/* Integrating the ODE over [0, h]: k R'(h) - k R'(0) = beta int R -
 * alpha int S gdot; k R'(h) is minus the outflow at the top and -k R'(0)
 * the inflow at the base:  beta h R_m = alpha Phi + F_base - F_out. */
static void balance(const char *label, setup *s, double base_inflow)
{
    ava_profile *prof = ava_profile_alloc(s->pb.points);
    ava_error err;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&s->pb, prof, &err), AVA_OK, &err)) {
        double lhs = BETA * H * prof->mean_rke;
        double rhs = ALPHA * prof->dissipation + base_inflow -
                     prof->rke_top_outflow;
        printf("%-32s R_m %10.4f J/m^3, U_m %8.5f m/s, top outflow %10.5g "
               "W/m^2, beta h R_m %.8g vs %.8g\n", label, prof->mean_rke,
               prof->mean_velocity, prof->rke_top_outflow, lhs, rhs);
        CHECK_REL(lhs, rhs, 1e-6);
        if (s->dif.base.kind == AVA_BC_VALUE)
            CHECK_REL(prof->rke[0], s->dif.base.value, 1e-12);
        if (s->dif.top.kind == AVA_BC_VALUE)
            CHECK_ABS(prof->rke[prof->points - 1], s->dif.top.value,
                      1e-12 * fmax(1.0, s->dif.top.value));
        else
            CHECK_ABS(prof->rke_top_outflow, -s->dif.top.value,
                      1e-9 * fmax(1.0, fabs(s->dif.top.value)));
        for (size_t i = 0; i < prof->points; i++)
            CHECK(prof->rke[i] >= 0.0);
    }
    ava_profile_free(prof);
}

/* Tiny k_R: away from the boundary layers (thickness sqrt(k_R/beta)) R is
 * the local balance, here R = c^2 (h - z)^2 with
 * c = A + sqrt(A^2 + B) per unit h - z (physics.md 3.5). */
static void local_limit(void)
{
    setup s;
    ava_profile *prof;
    ava_error err;
    double phi = deg2rad(ANGLE), m = PAPER_M, q = BETA / (1.0 - ALPHA);
    double G = PAPER_RHO * PAPER_G * sin(phi);
    double C = PAPER_RHO * PAPER_G * (sin(phi) - B * cos(phi));
    double A = ALPHA / BETA * G * sqrt(m * q) / m;
    double Bq = ALPHA / BETA * G * C / m;
    double c = A + sqrt(A * A + Bq);
    setup_init(&s, 1e-7);
    prof = ava_profile_alloc(s.pb.points);
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&s.pb, prof, &err), AVA_OK, &err)) {
        double worst = 0.0;
        for (size_t i = 0; i < prof->points; i++) {
            double z = prof->z[i], w = H - z;
            if (z < 0.2 * H || z > 0.8 * H)
                continue;
            worst = fmax(worst, fabs(prof->rke[i] / (c * c * w * w) - 1.0));
            CHECK_REL(prof->rke[i], c * c * w * w, 1e-4);
        }
        printf("k_R = 1e-7: max relative deviation from the local balance in "
               "[0.2h, 0.8h]: %.3e\n", worst);
    }
    ava_profile_free(prof);
}

int main(void)
{
    setup s;

    setup_init(&s, 0.01); /* zero flux at both ends (the defaults) */
    CHECK_INT(s.dif.base.kind, AVA_BC_FLUX);
    CHECK_INT(s.dif.top.kind, AVA_BC_FLUX);
    balance("insulated", &s, 0.0);

    setup_init(&s, 0.01);
    s.dif.base.value = 500.0; /* flux of R into the layer at the base */
    balance("base inflow 500 W/m^2", &s, 500.0);

    setup_init(&s, 0.05);
    s.dif.top.kind = AVA_BC_VALUE;
    s.dif.top.value = 0.0; /* R escapes through the free surface */
    balance("R(h) = 0", &s, 0.0);

    setup_init(&s, 0.05);
    s.dif.top.value = 200.0; /* flux into the layer through the top */
    balance("top inflow 200 W/m^2", &s, 0.0);

    setup_init(&s, 0.02);
    s.dif.base.kind = AVA_BC_VALUE;
    s.dif.base.value = 3000.0; /* R prescribed at the base */
    s.dif.top.kind = AVA_BC_VALUE;
    s.dif.top.value = 0.0;
    s.pb.slip = 0.5;
    s.pb.points = 2001;
    {
        /* the base inflow -k_R R'(0) is not reported: the balance gives it,
         * and a one-sided second-order difference of the output R checks
         * it (dz = 1 mm against a boundary layer sqrt(k_R/beta) = 0.14 m) */
        ava_profile *prof = ava_profile_alloc(s.pb.points);
        ava_error err;
        if (CHECK(prof != NULL) &&
            CHECK_STATUS(ava_solve(&s.pb, prof, &err), AVA_OK, &err)) {
            double inflow = BETA * H * prof->mean_rke -
                            ALPHA * prof->dissipation + prof->rke_top_outflow;
            double dz = prof->z[1] - prof->z[0];
            double fd = -s.dif.diffusivity *
                        (-3.0 * prof->rke[0] + 4.0 * prof->rke[1] -
                         prof->rke[2]) / (2.0 * dz);
            printf("R(0) = 3000, R(h) = 0: base inflow %.6g W/m^2 from the "
                   "balance, %.6g W/m^2 from -k_R R'(0)\n", inflow, fd);
            CHECK_REL(prof->rke[0], 3000.0, 1e-12);
            CHECK_ABS(prof->rke[prof->points - 1], 0.0, 1e-9);
            CHECK_REL(inflow, fd, 1e-3);
            CHECK(prof->rke_top_outflow > 0.0);
        }
        ava_profile_free(prof);
    }

    local_limit();
    return check_summary("test_diffusive");
}
