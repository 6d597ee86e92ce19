/* test_calibrate.c: the slope angle that gives a mean velocity: round
 * trips, the Newtonian closed form, and clear failures when no angle does. */
#include "check.h"
#include "fixture.h"

/* Solve at `angle`, calibrate back from the resulting U_m. */
static void round_trip(const char *label, ava_problem pb, double angle)
{
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    double found = NAN, Um;
    if (!CHECK(prof != NULL))
        return;
    pb.slope.angle = angle;
    if (!CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        ava_profile_free(prof);
        return;
    }
    Um = prof->mean_velocity;
    pb.slope.angle = 45.0; /* the start value must not matter */
    if (CHECK_STATUS(ava_calibrate_angle(&pb, Um, 0.0, &found, prof, &err),
                     AVA_OK, &err)) {
        printf("%-28s U_m %.9f m/s -> angle %.12f deg\n", label, Um, found);
        CHECK_ABS(found, angle, 1e-8);
        /* the work profile holds the final solution */
        CHECK_REL(prof->mean_velocity, Um, 1e-8);
    }
    ava_profile_free(prof);
}

/* Targets no angle in (0, 90) reaches: AVA_ENOROOT and a message. */
static void unreachable(const char *label, ava_problem pb, double target)
{
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    double found = 12345.0;
    if (!CHECK(prof != NULL))
        return;
    CHECK_STATUS(ava_calibrate_angle(&pb, target, 0.0, &found, prof, &err),
                 AVA_ENOROOT, &err);
    printf("%-28s target %g m/s: %s\n", label, target, err.message);
    CHECK_MSG_CONTAINS(err.message, "velocity");
    ava_profile_free(prof);
}

int main(void)
{
    vdls_row rows[16];
    int n = vdls_load(rows, 16);
    const double h = 2.0;

    { /* Newtonian: U_m = rho g sin(phi) h^2/(3 m) + u0, so
       * phi = asin(3 m (U - u0)/(rho g h^2)); U_max = rho g h^2/(3 m) */
        ava_norem_params p = ava_newtonian_defaults();
        ava_problem pb = problem_make(30.0, h, &ava_norem_type, &p, NULL, NULL);
        ava_profile *prof = ava_profile_alloc(pb.points);
        ava_error err;
        double Umax = PAPER_RHO * PAPER_G * h * h / (3.0 * PAPER_M);
        double found = NAN;
        p.viscosity = PAPER_M;
        pb.slip = 1.0;
        round_trip("newtonian, slip", pb, 23.0);
        if (CHECK(prof != NULL) &&
            CHECK_STATUS(ava_calibrate_angle(&pb, 1.0 + 0.3 * Umax, 1e-12,
                                             &found, prof, &err),
                         AVA_OK, &err))
            CHECK_ABS(found, asin(0.3) * 180.0 / TEST_PI, 1e-9);
        ava_profile_free(prof);
        unreachable("newtonian, above U_max", pb, 1.0 + 1.01 * Umax);
        unreachable("newtonian, below u0", pb, 0.5);
        unreachable("newtonian, far above", pb, 1e5);
    }
    if (CHECK_INT(n, 6)) { /* the paper's law, every row */
        for (int i = 0; i < n; i++) {
            ava_norem_params p = vdls_rheology(&rows[i]);
            ava_rke_exponential_params e = vdls_rke(&rows[i]);
            ava_problem pb = problem_make(23.0, rows[i].height,
                                          &ava_norem_type, &p,
                                          &ava_rke_exponential_type, &e);
            char label[64];
            pb.slip = rows[i].slip;
            snprintf(label, sizeof label, "vdls %d z0 %.3f", rows[i].avalanche,
                     rows[i].depth);
            round_trip(label, pb, 23.0);
            if (rows[i].slip > 0.0)
                unreachable(label, pb, 0.5 * rows[i].slip);
        }
    }
    { /* Coulomb-viscous: U_m = u0 for all tan(phi) <= b, a flat stretch */
        ava_norem_params p = ava_coulomb_viscous_defaults();
        ava_problem pb = problem_make(30.0, h, &ava_norem_type, &p, NULL, NULL);
        p.friction = 0.3;
        p.viscosity = PAPER_M;
        p.production_decay = 0.0;
        round_trip("coulomb-viscous", pb, 23.0);
        unreachable("coulomb-viscous, negative", pb, -1.0);
    }
    { /* mu(I): U_m grows without bound as tan(phi) -> mu_2 and no steady
       * state exists beyond; the bracket must stay inside */
        ava_mu_i_params p = ava_mu_i_defaults();
        ava_problem pb = problem_make(25.0, h, &ava_mu_i_type, &p, NULL, NULL);
        p.mu_s = 0.38;
        p.mu_2 = 0.64;
        round_trip("mu(I)", pb, 25.0);
    }
    return check_summary("test_calibrate");
}
