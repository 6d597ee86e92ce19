/* test_custom.c: a law given as a callback (generic bracketing inversion)
 * against the closed-form n = 1 Norem inversion and analytic profiles. */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-9

/* The paper's law written out by hand: S = a + b N + m gdot - 2 sqrt(m q R). */
static int norem_n1(void *ud, double gdot, double N, double R, double *S)
{
    const ava_norem_params *p = ud;
    *S = p->cohesion + p->friction * N + p->viscosity * gdot -
         2.0 * sqrt(p->viscosity * p->production_decay * R);
    return 0;
}

static int calls;
static int counting_newtonian(void *ud, double gdot, double N, double R,
                              double *S)
{
    (void)N;
    (void)R;
    calls++;
    *S = *(const double *)ud * gdot;
    return 0;
}

/* Same law, same R: the callback path must give the closed-form profile. */
static void versus_norem(const vdls_row *row, double angle, size_t points)
{
    ava_norem_params p = vdls_rheology(row);
    ava_rke_exponential_params e = vdls_rke(row);
    ava_custom_params c = ava_custom_defaults();
    ava_problem pb = problem_make(angle, row->height, &ava_norem_type, &p,
                                  &ava_rke_exponential_type, &e);
    ava_profile *a = ava_profile_alloc(points), *b = ava_profile_alloc(points);
    ava_error err;
    c.stress = norem_n1;
    c.userdata = &p;
    c.label = "hand-written Norem n = 1";
    pb.slip = row->slip;
    pb.points = points;
    if (!CHECK(a && b))
        goto done;
    if (!CHECK_STATUS(ava_solve(&pb, a, &err), AVA_OK, &err))
        goto done;
    pb.rheology.type = &ava_custom_type;
    pb.rheology.params = &c;
    if (!CHECK_STATUS(ava_solve(&pb, b, &err), AVA_OK, &err))
        goto done;
    printf("custom vs norem: avalanche %d z0 %.3f at %g deg: U_m %.10f / %.10f\n",
           row->avalanche, row->depth, angle, b->mean_velocity,
           a->mean_velocity);
    CHECK_REL(b->mean_velocity, a->mean_velocity, RTOL);
    CHECK_REL(b->surface_velocity, a->surface_velocity, RTOL);
    CHECK_REL(b->dissipation, a->dissipation, RTOL);
    for (size_t i = 0; i < points; i++) {
        CHECK_ABS(b->u[i], a->u[i], RTOL * a->surface_velocity);
        /* relative to the basal rate: gdot(h) ~ 1e-20 1/s for z0/h = 0.01 */
        CHECK_ABS(b->shear_rate[i], a->shear_rate[i],
                  RTOL * a->basal_shear_rate);
        CHECK_REL(b->rke[i], a->rke[i], 1e-14);
    }
done:
    ava_profile_free(a);
    ava_profile_free(b);
}

/* A callback Newtonian law against the parabola, and a callback Bingham
 * law (yield through stress(0) > 0) against its plug. */
static void analytic(void)
{
    double m = PAPER_M, h = 2.0;
    double G = PAPER_RHO * PAPER_G * sin(deg2rad(30.0));
    ava_custom_params c = ava_custom_defaults();
    ava_norem_params bing = ava_bingham_defaults();
    ava_problem pb = problem_make(30.0, h, &ava_custom_type, &c, NULL, NULL);
    ava_profile *prof = ava_profile_alloc(pb.points);
    ava_error err;
    c.stress = counting_newtonian;
    c.userdata = &m;
    c.shear_rate_scale = 1e-3; /* a poor first guess must not matter */
    if (!CHECK(prof != NULL))
        return;
    calls = 0;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        for (size_t i = 0; i < prof->points; i++) {
            double z = prof->z[i];
            CHECK_ABS(prof->u[i], G / m * (h * z - 0.5 * z * z),
                      RTOL * G * h * h / (2.0 * m));
        }
        CHECK_REL(prof->mean_velocity, G * h * h / (3.0 * m), RTOL);
        CHECK(calls > 0);
        printf("custom newtonian: %d callback calls, %zu inversions\n", calls,
               prof->evaluations);
    }

    bing.cohesion = 1000.0;
    bing.viscosity = m;
    bing.production_decay = 0.0;
    bing.alpha = NAN;
    bing.beta = NAN;
    c.stress = norem_n1;
    c.userdata = &bing;
    c.shear_rate_scale = 1.0;
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        double zp = h - 1000.0 / G;
        CHECK_REL(prof->plug_thickness, 1000.0 / G, RTOL);
        CHECK_REL(prof->mean_velocity,
                  G * zp * zp * (3.0 * h - zp) / (6.0 * m * h), RTOL);
    }
    ava_profile_free(prof);
}

int main(void)
{
    vdls_row rows[16];
    int n = vdls_load(rows, 16);
    CHECK_INT(n, 6);
    for (int i = 0; i < n; i++) {
        versus_norem(&rows[i], 18.0, 201);
        versus_norem(&rows[i], 27.0, 201);
    }
    versus_norem(&rows[5], 27.0, 2);
    versus_norem(&rows[5], 27.0, 1001);
    analytic();
    return check_summary("test_custom");
}
