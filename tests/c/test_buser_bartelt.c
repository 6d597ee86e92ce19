/* test_buser_bartelt.c: the paper's law (n = 1, exponential R) for every
 * row of Table 1 at 18 and 27 degrees against the closed-form U_m, at any
 * number of output points; prints the 12 mean velocities. */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-6

static const double angles[2] = {18.0, 27.0};
static const size_t point_counts[] = {201, 2, 11, 1001};

/* Solves one row; returns U_m (NaN on failure) and checks u(z_i) too. */
static double solve_row(const vdls_row *row, double angle, size_t points)
{
    ava_norem_params p = vdls_rheology(row);
    ava_rke_exponential_params e = vdls_rke(row);
    ava_problem pb = problem_make(angle, row->height, &ava_norem_type, &p,
                                  &ava_rke_exponential_type, &e);
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    double R0 = ref_exp_base(row->mean_rke, row->depth, row->height);
    bb_ref ref = bb_ref_make(angle, PAPER_RHO, PAPER_G, row->friction,
                             PAPER_M, row->production_decay, R0, row->depth,
                             row->height, row->slip);
    double Um = NAN;
    pb.slip = row->slip;
    pb.points = points;
    if (!CHECK(prof != NULL))
        return NAN;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        double us = bb_ref_u(&ref, row->height);
        Um = prof->mean_velocity;
        CHECK_REL(Um, bb_ref_mean(&ref), RTOL);
        CHECK_REL(prof->surface_velocity, us, RTOL);
        CHECK_REL(prof->basal_shear_rate, bb_ref_gdot(&ref, 0.0), RTOL);
        for (size_t i = 0; i < points; i++) {
            CHECK_ABS(prof->u[i], bb_ref_u(&ref, prof->z[i]), RTOL * us);
            CHECK_REL(prof->shear_rate[i], bb_ref_gdot(&ref, prof->z[i]),
                      RTOL);
            /* D >= 0 here, so m' = m tau_R/(D + tau_R) <= m: no overthin */
            CHECK(prof->state[i] == AVA_STATE_SHEARED);
        }
        CHECK_ABS(prof->plug_thickness, 0.0, 0.0);
        CHECK_ABS(prof->overthin_thickness, 0.0, 0.0);
    }
    ava_profile_free(prof);
    return Um;
}

int main(void)
{
    vdls_row rows[16];
    int n = vdls_load(rows, 16);
    double table[16][2], ref[16][2];

    CHECK_INT(n, 6);
    for (int i = 0; i < n; i++) {
        for (int a = 0; a < 2; a++) {
            double R0 = ref_exp_base(rows[i].mean_rke, rows[i].depth,
                                     rows[i].height);
            bb_ref r = bb_ref_make(angles[a], PAPER_RHO, PAPER_G,
                                   rows[i].friction, PAPER_M,
                                   rows[i].production_decay, R0,
                                   rows[i].depth, rows[i].height,
                                   rows[i].slip);
            /* the closed form needs D >= 0, i.e. tan(phi) >= b */
            CHECK(tan(deg2rad(angles[a])) > rows[i].friction);
            ref[i][a] = bb_ref_mean(&r);
            table[i][a] = NAN;
            for (size_t k = 0; k < sizeof point_counts / sizeof *point_counts;
                 k++) {
                double Um = solve_row(&rows[i], angles[a], point_counts[k]);
                if (k == 0)
                    table[i][a] = Um;
            }
        }
    }

    printf("\nMean velocity U_m [m/s] of the Table 1 rows (m = %g Pa s, "
           "rho = %g kg/m^3, g = %g m/s^2, exponential R)\n",
           PAPER_M, PAPER_RHO, PAPER_G);
    printf("%-5s %8s %5s %6s %7s %7s %7s %4s | %12s %12s | %12s %12s\n",
           "aval", "measured", "h", "z0", "R_m", "b", "q", "u0", "18 deg",
           "closed form", "27 deg", "closed form");
    for (int i = 0; i < n; i++)
        printf("%-5d %8.2f %5.2f %6.3f %7.0f %7.4f %7.4f %4.1f | %12.6f "
               "%12.6f | %12.6f %12.6f\n",
               rows[i].avalanche, rows[i].mean_velocity, rows[i].height,
               rows[i].depth, rows[i].mean_rke, rows[i].friction,
               rows[i].production_decay, rows[i].slip, table[i][0],
               ref[i][0], table[i][1], ref[i][1]);
    return check_summary("test_buser_bartelt");
}
