/* test_interpolate.c: ava_profile_at (cubic Hermite on u and gdot) against
 * analytic u(z) at off-grid heights: exact for the Newtonian parabola,
 * error ~ dz^4 for the paper's exponential-R profile. */
#include "check.h"
#include "fixture.h"

/* Off-grid sample heights: an irrational stride so none hits a node. */
static double sample(int k, int nsamples, double h)
{
    return h * fmod((k + 0.5) * 0.6180339887498949, 1.0) *
           (1.0 - 1.0 / nsamples);
}

static void parabola(size_t points)
{
    ava_norem_params p = ava_newtonian_defaults();
    ava_problem pb = problem_make(30.0, 2.0, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    double G = PAPER_RHO * PAPER_G * 0.5, h = 2.0;
    p.viscosity = PAPER_M;
    pb.points = points;
    pb.slip = 0.5;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        double us = prof->surface_velocity;
        for (int k = 0; k < 200; k++) {
            double z = sample(k, 200, h), u = NAN;
            if (CHECK_STATUS(ava_profile_at(prof, z, &u, &err), AVA_OK, &err))
                /* a cubic reproduces a quadratic exactly */
                CHECK_ABS(u, 0.5 + G / PAPER_M * (h * z - 0.5 * z * z),
                          1e-10 * us);
        }
        /* at the nodes, the stored values themselves */
        for (size_t i = 0; i < points; i++) {
            double u = NAN;
            if (CHECK_STATUS(ava_profile_at(prof, prof->z[i], &u, &err),
                             AVA_OK, &err))
                CHECK_ABS(u, prof->u[i], 1e-14 * us);
        }
    }
    ava_profile_free(prof);
}

/* Max interpolation error on the exponential-R profile with `points`. */
static double exp_error(const vdls_row *row, size_t points)
{
    const double angle = 27.0;
    ava_norem_params p = vdls_rheology(row);
    ava_rke_exponential_params e = vdls_rke(row);
    ava_problem pb = problem_make(angle, row->height, &ava_norem_type, &p,
                                  &ava_rke_exponential_type, &e);
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    double R0 = ref_exp_base(row->mean_rke, row->depth, row->height);
    bb_ref ref = bb_ref_make(angle, PAPER_RHO, PAPER_G, row->friction, PAPER_M,
                             row->production_decay, R0, row->depth,
                             row->height, row->slip);
    double worst = NAN;
    pb.points = points;
    pb.slip = row->slip;
    pb.tolerance = 1e-12; /* keep the nodes far more exact than the cubic */
    if (!CHECK(prof != NULL))
        return NAN;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        worst = 0.0;
        for (int k = 0; k < 1000; k++) {
            double z = sample(k, 1000, row->height), u = NAN;
            if (!CHECK_STATUS(ava_profile_at(prof, z, &u, &err), AVA_OK, &err))
                break;
            worst = fmax(worst, fabs(u - bb_ref_u(&ref, z)));
        }
        worst /= prof->surface_velocity;
    }
    ava_profile_free(prof);
    return worst;
}

static void out_of_range(void)
{
    ava_norem_params p = ava_newtonian_defaults();
    ava_problem pb = problem_make(30.0, 2.0, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    double u = 0.0;
    static const double bad[] = {-0.1, 2.5};
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        for (int i = 0; i < 2; i++) {
            char v[32];
            snprintf(v, sizeof v, "%g", bad[i]);
            CHECK_STATUS(ava_profile_at(prof, bad[i], &u, &err), AVA_EINVAL,
                         &err);
            CHECK_MSG_CONTAINS(err.message, "z");
            CHECK_MSG_CONTAINS(err.message, v);
        }
        CHECK_STATUS(ava_profile_at(prof, NAN, &u, &err), AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "nan");
        /* the ends are inside */
        CHECK_STATUS(ava_profile_at(prof, 0.0, &u, &err), AVA_OK, &err);
        CHECK_STATUS(ava_profile_at(prof, 2.0, &u, &err), AVA_OK, &err);
    }
    ava_profile_free(prof);
}

int main(void)
{
    vdls_row rows[16];
    int n = vdls_load(rows, 16);
    static const size_t pts[] = {11, 21, 41, 81, 161, 321};
    double e[6];

    parabola(2);
    parabola(3);
    parabola(11);
    out_of_range();
    if (!CHECK_INT(n, 6))
        return check_summary("test_interpolate");
    /* avalanche 7226 in the bulk: z0 = 0.24 m, h = 2.4 m */
    printf("points  max |u_interp - u| / u(h)   ratio\n");
    for (int k = 0; k < 6; k++) {
        e[k] = exp_error(&rows[0], pts[k]);
        printf("%6zu  %12.4e  %10.2f\n", pts[k], e[k],
               k ? e[k - 1] / e[k] : 0.0);
    }
    /* halving dz divides a fourth-order error by 16; allow >= 10 while
     * the error is well above the nodes' own accuracy */
    for (int k = 1; k < 6; k++)
        if (e[k] > 1e-9)
            CHECK(e[k - 1] / e[k] >= 10.0);
    CHECK(e[0] < 1e-2);
    CHECK(e[5] < 1e-7);
    return check_summary("test_interpolate");
}
