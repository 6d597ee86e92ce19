/* test_convergence.c: the profile quadrature against the closed form
 * (avalanche 8448: z0 = 0.034 m in h = 3.3 m): error versus tolerance, work,
 * and the observed order of the bare 5-point Gauss-Lobatto rule. */
#include "check.h"
#include "fixture.h"

#define NTOL 9

typedef struct run {
    int ok;
    double err;                 /* relative error of U_m */
    size_t evals, panels, unresolved;
} run;

static ava_norem_params law;
static ava_rke_exponential_params rke;
static ava_problem pb;
static double Uref;

static run solve(size_t points, double tol)
{
    ava_profile *prof = ava_profile_alloc(points);
    ava_error err;
    run r = {0, NAN, 0, 0, 0};
    pb.points = points;
    pb.tolerance = tol;
    if (!CHECK(prof != NULL))
        return r;
    r.ok = CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err);
    if (r.ok) {
        r.err = fabs(prof->mean_velocity - Uref) / Uref;
        r.evals = prof->evaluations;
        r.panels = prof->panels;
        r.unresolved = prof->unresolved;
    }
    ava_profile_free(prof);
    return r;
}

/* Error against tolerance 1e-4 .. 1e-12 on a fixed output grid. */
static void tolerance_sweep(size_t points)
{
    run r[NTOL];
    printf("\n%zu output points\n%10s %12s %8s %8s %10s\n", points,
           "tolerance", "rel. error", "evals", "panels", "unresolved");
    for (int k = 0; k < NTOL; k++) {
        double tol = pow(10.0, -4.0 - k);
        r[k] = solve(points, tol);
        if (!r[k].ok)
            continue;
        printf("%10.0e %12.3e %8zu %8zu %10zu\n", tol, r[k].err, r[k].evals,
               r[k].panels, r[k].unresolved);
        /* the error honours the requested tolerance */
        CHECK(r[k].err <= 10.0 * tol + 1e-14);
        CHECK_INT(r[k].unresolved, 0);
        /* more accuracy costs more (or the same) work */
        if (k > 0 && r[k - 1].ok)
            CHECK(r[k].evals >= r[k - 1].evals);
    }
    /* 1e-10 against 1e-6: at least 100 times smaller unless both are at
     * the rounding floor */
    if (r[2].ok && r[6].ok)
        CHECK(r[6].err <= fmax(r[2].err / 100.0, 1e-13));
    if (r[0].ok && r[NTOL - 1].ok)
        CHECK(r[NTOL - 1].evals > r[0].evals);
}

/* With the loosest tolerance no panel is refined: each panel spans two
 * output intervals (the output node between them is its Lobatto midpoint),
 * plus one single interval when their number is odd.  The error on a
 * uniform grid of N points then shows the rule itself: 5-point Lobatto is
 * exact to degree 7, hence error ~ dz^8. */
static void rule_order(void)
{
    static const size_t N[] = {6, 11, 21, 41, 81, 161};
    run r[6];
    printf("\nbare rule (tolerance 0.1): error against output spacing\n"
           "%6s %12s %8s %8s %8s\n", "points", "rel. error", "evals",
           "panels", "order");
    for (int k = 0; k < 6; k++) {
        double p = NAN;
        r[k] = solve(N[k], 0.1);
        if (!r[k].ok)
            continue;
        if (k > 0 && r[k - 1].ok)
            p = log(r[k - 1].err / r[k].err) / log(2.0);
        printf("%6zu %12.3e %8zu %8zu %8.2f\n", N[k], r[k].err, r[k].evals,
               r[k].panels, p);
        /* no refinement: one panel per pair of output intervals */
        CHECK_INT(r[k].panels, (N[k] - 1) / 2 + (N[k] - 1) % 2);
        /* the asymptotic range (panels of 2 dz), above the rounding floor */
        if (N[k] > 41 && r[k].err > 1e-13)
            CHECK(p > 7.5 && p < 8.5);
    }
}

int main(void)
{
    vdls_row rows[16];
    int n = vdls_load(rows, 16), i8448 = -1;
    const double angle = 18.0;
    double R0;
    bb_ref ref;

    for (int i = 0; i < n; i++)
        if (rows[i].depth == 0.034)
            i8448 = i;
    if (!CHECK(i8448 >= 0))
        return check_summary("test_convergence");
    law = vdls_rheology(&rows[i8448]);
    rke = vdls_rke(&rows[i8448]);
    pb = problem_make(angle, rows[i8448].height, &ava_norem_type, &law,
                      &ava_rke_exponential_type, &rke);
    pb.slip = rows[i8448].slip;
    R0 = ref_exp_base(rows[i8448].mean_rke, rows[i8448].depth,
                      rows[i8448].height);
    ref = bb_ref_make(angle, PAPER_RHO, PAPER_G, rows[i8448].friction, PAPER_M,
                      rows[i8448].production_decay, R0, rows[i8448].depth,
                      rows[i8448].height, rows[i8448].slip);
    Uref = bb_ref_mean(&ref);
    printf("avalanche 8448 at %g deg, h = %g m, z0 = %g m, u0 = %g m/s: "
           "closed-form U_m = %.15f m/s\n", angle, rows[i8448].height,
           rows[i8448].depth, rows[i8448].slip, Uref);

    tolerance_sweep(2);    /* adaptivity alone resolves z0 */
    tolerance_sweep(11);
    tolerance_sweep(201);  /* the default grid already resolves z0 */
    rule_order();
    return check_summary("test_convergence");
}
