/* test_rke_exponential.c: R = R0 exp(-z/z0) and its mean (eq. 51)
 * R_m = R0 (z0/h)(1 - exp(-h/z0)); means of the other prescribed R(z). */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-12

/* The engine's closed form against eq. 51 written with expm1. */
static void base_formula(void)
{
    static const double ratio[] = {1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 10.0,
                                   97.05882352941177, 1000.0};
    for (size_t i = 0; i < sizeof ratio / sizeof ratio[0]; i++) {
        double h = 3.3, z0 = h / ratio[i], Rm = 150.0;
        double R0 = ava_rke_exponential_base(Rm, z0, h);
        CHECK_REL(R0, ref_exp_base(Rm, z0, h), RTOL);
        /* and back: the mean of that R0 */
        CHECK_REL(R0 * z0 / h * -expm1(-h / z0), Rm, RTOL);
    }
    CHECK_ABS(ava_rke_exponential_base(0.0, 0.1, 1.0), 0.0, 0.0);
}

/* The solver's mean R and R(z_i), for R given by its mean or its base. */
static void solver_mean(const vdls_row *row, int by_mean)
{
    ava_norem_params p = vdls_rheology(row);
    ava_rke_exponential_params e = vdls_rke(row);
    double R0 = ref_exp_base(row->mean_rke, row->depth, row->height);
    ava_problem pb = problem_make(27.0, row->height, &ava_norem_type, &p,
                                  &ava_rke_exponential_type, &e);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    if (!by_mean) {
        e.base = R0;
        e.mean = NAN;
    }
    pb.slip = row->slip;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        CHECK_REL(prof->mean_rke, row->mean_rke, RTOL);
        for (size_t i = 0; i < prof->points; i++)
            CHECK_REL(prof->rke[i], R0 * exp(-prof->z[i] / row->depth), RTOL);
    }
    ava_profile_free(prof);
}

static int quadratic_rke(void *ud, double z, double *R)
{
    *R = *(const double *)ud * z * z;
    return 0;
}

/* Means of the other prescribed assumptions, all exact in closed form. */
static void other_means(void)
{
    const double h = 2.0;
    ava_norem_params p = ava_buser_bartelt_defaults();
    ava_problem pb = problem_make(30.0, h, &ava_norem_type, &p, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    ava_rke_constant_params c = {500.0};
    ava_rke_linear_params l = {800.0, 100.0};
    static const double tz[] = {0.0, 0.3, 1.1, 2.5};
    static const double tv[] = {900.0, 400.0, 0.0, 50.0};
    ava_rke_table_params t = {4, tz, tv};
    double coef = 300.0; /* R = 300 z^2 */
    ava_rke_callback_params cb = {quadratic_rke, &coef, "300 z^2"};
    /* int_0^2 of the table: trapezoids up to 2.0, the last node at 2.5 */
    double r2 = 0.0 + (50.0 - 0.0) * (2.0 - 1.1) / (2.5 - 1.1);
    double tint = 0.5 * 0.3 * (900.0 + 400.0) + 0.5 * 0.8 * (400.0 + 0.0) +
                  0.5 * 0.9 * (0.0 + r2);

    p.friction = 0.2;
    p.viscosity = PAPER_M;
    p.production_decay = 0.9;
    p.alpha = NAN;
    p.beta = NAN;
    if (!CHECK(prof != NULL))
        return;

    pb.rke.type = &ava_rke_constant_type;
    pb.rke.params = &c;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err))
        CHECK_REL(prof->mean_rke, 500.0, RTOL);

    pb.rke.type = &ava_rke_linear_type;
    pb.rke.params = &l;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        CHECK_REL(prof->mean_rke, 450.0, RTOL);
        CHECK_REL(prof->rke[prof->points - 1], 100.0, RTOL);
    }

    pb.rke.type = &ava_rke_table_type;
    pb.rke.params = &t;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        CHECK_REL(prof->mean_rke, tint / h, RTOL);
        CHECK_REL(prof->rke[0], 900.0, RTOL);
        CHECK_REL(prof->rke[prof->points - 1], r2, RTOL);
    }

    pb.rke.type = &ava_rke_callback_type;
    pb.rke.params = &cb;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err))
        CHECK_REL(prof->mean_rke, coef * h * h / 3.0, RTOL);
    ava_profile_free(prof);
}

int main(void)
{
    vdls_row rows[16];
    int n = vdls_load(rows, 16);
    CHECK_INT(n, 6);
    base_formula();
    for (int i = 0; i < n; i++) {
        solver_mean(&rows[i], 1);
        solver_mean(&rows[i], 0);
    }
    other_means();
    return check_summary("test_rke_exponential");
}
