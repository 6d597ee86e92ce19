/* test_energy.c: the energy invariant of every steady profile,
 * int S gdot dz = int rho g sin(phi) u dz - S(0) u0 (integration by parts of
 * dS/dz = -rho g sin(phi)), for many rheologies and R assumptions. */
#include "check.h"
#include "fixture.h"

#define RTOL 1e-8

/* Checks the invariant and the work terms against their definitions:
 * gravity work = rho g sin(phi) h U_m, basal work = S(0) u0. */
static void check_invariant(const char *label, const ava_problem *pb)
{
    ava_profile *prof = ava_profile_alloc(pb->points);
    ava_error err;
    double G = pb->slope.density * pb->slope.gravity *
               sin(deg2rad(pb->slope.angle));
    double h = pb->slope.height;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(pb, prof, &err), AVA_OK, &err)) {
        printf("%-34s U_m %10.6f m/s  dissipation %12.6g W/m^2\n", label,
               prof->mean_velocity, prof->dissipation);
        CHECK_REL(prof->gravity_work, G * h * prof->mean_velocity, 1e-12);
        CHECK_ABS(prof->basal_work, G * h * pb->slip,
                  1e-13 * G * h * fabs(pb->slip));
        CHECK_REL(prof->dissipation, prof->gravity_work - prof->basal_work,
                  RTOL);
        CHECK(prof->dissipation >= 0.0);
    } else {
        printf("%s failed\n", label);
    }
    ava_profile_free(prof);
}

/* With alpha given, eqs. 33-34 sum to (1 - alpha) S gdot and eq. 35 is
 * beta R: the split must add up to the totals. */
static void check_split(const ava_problem *pb, double alpha, double beta)
{
    ava_profile *prof = ava_profile_alloc(pb->points);
    ava_error err;
    if (!CHECK(prof != NULL))
        return;
    if (CHECK_STATUS(ava_solve(pb, prof, &err), AVA_OK, &err)) {
        CHECK_REL(prof->dissipation_viscous + prof->dissipation_yield,
                  (1.0 - alpha) * prof->dissipation, RTOL);
        CHECK_REL(prof->dissipation_random,
                  beta * pb->slope.height * prof->mean_rke, RTOL);
    }
    ava_profile_free(prof);
}

/* The split of the whole layer from the profile's integrals (the law's
 * split_linear hook) against the split summed over the quadrature nodes
 * (its split hook, which the solver uses where split_linear is missing):
 * the same integrals, up to rounding. */
static void check_split_layer(const char *label, const ava_problem *pb)
{
    ava_rheology_type nodes = *pb->rheology.type;
    ava_problem pn = *pb;
    ava_profile *a = ava_profile_alloc(pb->points), *b = ava_profile_alloc(pb->points);
    ava_error err;
    nodes.split_linear = NULL;
    pn.rheology.type = &nodes;
    if (CHECK(a && b && pb->rheology.type->split_linear) &&
        CHECK_STATUS(ava_solve(pb, a, &err), AVA_OK, &err) &&
        CHECK_STATUS(ava_solve(&pn, b, &err), AVA_OK, &err)) {
        double scale = fabs(b->dissipation_viscous) + fabs(b->dissipation_yield) +
                       fabs(b->dissipation_random);
        printf("%-34s split viscous %.10g yield %.10g random %.10g W/m^2\n", label,
               a->dissipation_viscous, a->dissipation_yield, a->dissipation_random);
        CHECK_ABS(a->dissipation_viscous, b->dissipation_viscous, 1e-13 * scale);
        CHECK_ABS(a->dissipation_yield, b->dissipation_yield, 1e-13 * scale);
        CHECK_ABS(a->dissipation_random, b->dissipation_random, 1e-13 * scale);
        CHECK(a->dissipation == b->dissipation && a->mean_velocity == b->mean_velocity);
    }
    ava_profile_free(a);
    ava_profile_free(b);
}

static int norem_callback(void *ud, double gdot, double N, double R,
                          double *S)
{
    const ava_norem_params *p = ud;
    /* n = 1: S = b N + m gdot - 2 sqrt(m q R) */
    *S = p->friction * N + p->viscosity * gdot -
         2.0 * sqrt(p->viscosity * p->production_decay * R);
    return 0;
}

int main(void)
{
    vdls_row rows[16];
    int n = vdls_load(rows, 16);
    ava_problem pb;
    char label[64];

    { /* Newtonian, with and without slip */
        ava_norem_params p = ava_newtonian_defaults();
        p.viscosity = PAPER_M;
        pb = problem_make(30.0, 2.0, &ava_norem_type, &p, NULL, NULL);
        check_invariant("newtonian", &pb);
        pb.slip = 1.5;
        check_invariant("newtonian, slip", &pb);
    }
    { /* Bingham with a plug and slip */
        ava_norem_params p = ava_bingham_defaults();
        p.cohesion = 1000.0;
        p.viscosity = PAPER_M;
        pb = problem_make(30.0, 2.0, &ava_norem_type, &p, NULL, NULL);
        pb.slip = 0.7;
        check_invariant("bingham, slip", &pb);
    }
    { /* Bagnold with friction */
        ava_norem_params p = ava_bagnold_defaults();
        p.friction = 0.2;
        p.viscosity = 10.0;
        pb = problem_make(30.0, 1.5, &ava_norem_type, &p, NULL, NULL);
        check_invariant("bagnold", &pb);
    }
    { /* mu(I) */
        ava_mu_i_params p = ava_mu_i_defaults();
        p.mu_s = 0.38;
        p.mu_2 = 0.64;
        pb = problem_make(25.0, 2.0, &ava_mu_i_type, &p, NULL, NULL);
        pb.slip = 0.2;
        check_invariant("mu(I), slip", &pb);
    }
    /* the paper's law with exponential R for every table row */
    for (int i = 0; i < n; i++) {
        ava_norem_params p = vdls_rheology(&rows[i]);
        ava_rke_exponential_params e = vdls_rke(&rows[i]);
        for (int a = 0; a < 2; a++) {
            pb = problem_make(a ? 27.0 : 18.0, rows[i].height, &ava_norem_type,
                              &p, &ava_rke_exponential_type, &e);
            pb.slip = rows[i].slip;
            snprintf(label, sizeof label, "vdls %d z0 %.3f, %g deg",
                     rows[i].avalanche, rows[i].depth, pb.slope.angle);
            check_invariant(label, &pb);
        }
    }
    { /* the split, with alpha and beta given instead of q */
        ava_norem_params p = vdls_rheology(&rows[0]);
        ava_rke_exponential_params e = vdls_rke(&rows[0]);
        double alpha = 0.3, beta = rows[0].production_decay * (1.0 - alpha);
        p.alpha = alpha;
        p.beta = beta;
        p.production_decay = NAN;
        pb = problem_make(27.0, rows[0].height, &ava_norem_type, &p,
                          &ava_rke_exponential_type, &e);
        check_invariant("vdls 0 with alpha, beta", &pb);
        check_split(&pb, alpha, beta);
        pb.slip = 2.0;
        check_split(&pb, alpha, beta);
    }
    { /* n = 2 with constant R (the kit's extension) and slip */
        ava_norem_params p = ava_bagnold_defaults();
        ava_rke_constant_params c = {400.0};
        p.friction = 0.3;
        p.viscosity = 10.0;
        p.production_decay = 0.8;
        p.alpha = NAN;
        p.beta = NAN;
        pb = problem_make(30.0, 1.5, &ava_norem_type, &p,
                          &ava_rke_constant_type, &c);
        pb.slip = 0.5;
        check_invariant("bagnold + constant R, slip", &pb);
    }
    { /* a table R with kinks, and a plug above where R = 0 and tan < b */
        static const double tz[] = {0.0, 0.1, 0.4, 2.0};
        static const double tv[] = {3000.0, 1500.0, 0.0, 0.0};
        ava_rke_table_params t = {4, tz, tv};
        ava_norem_params p = ava_buser_bartelt_defaults();
        p.friction = 0.6;    /* tan(30 deg) = 0.577 < b: D < 0 */
        p.viscosity = PAPER_M;
        p.production_decay = 0.9;
        p.alpha = NAN;
        p.beta = NAN;
        pb = problem_make(30.0, 2.0, &ava_norem_type, &p, &ava_rke_table_type,
                          &t);
        pb.policy = AVA_POLICY_ALLOW;
        check_invariant("table R, allow m' > m", &pb);
        pb.policy = AVA_POLICY_CLIP;
        check_invariant("table R, clip", &pb);
        p.friction = 0.3;
        pb.slip = 1.0;
        check_invariant("table R, D > 0, slip", &pb);
    }
    { /* a custom law through the generic inversion */
        ava_norem_params law = vdls_rheology(&rows[3]);
        ava_custom_params c = ava_custom_defaults();
        ava_rke_exponential_params e = vdls_rke(&rows[3]);
        c.stress = norem_callback;
        c.userdata = &law;
        pb = problem_make(27.0, rows[3].height, &ava_custom_type, &c,
                          &ava_rke_exponential_type, &e);
        pb.slip = 0.4;
        check_invariant("custom norem callback, slip", &pb);
    }
    { /* self-consistent R: local balance and diffusion */
        ava_norem_params p = ava_buser_bartelt_defaults();
        ava_rke_balance_params bal = {0.2, 0.8};
        ava_rke_diffusive_params dif = ava_rke_diffusive_defaults();
        p.friction = 0.3;
        p.viscosity = PAPER_M;
        p.alpha = NAN;
        p.beta = NAN;
        p.production_decay = 0.8 / (1.0 - 0.2);
        pb = problem_make(27.0, 2.0, &ava_norem_type, &p, &ava_rke_balance_type,
                          &bal);
        pb.slip = 0.3;
        check_invariant("balance R, slip", &pb);
        dif.alpha = 0.2;
        dif.beta = 0.8;
        dif.diffusivity = 0.05;
        pb.rke.type = &ava_rke_diffusive_type;
        pb.rke.params = &dif;
        check_invariant("diffusive R, slip", &pb);
    }
    { /* the layer split against the node sum: every Norem preset, alpha
       * and beta, a plug, m' > m under ALLOW, slip; and mu(I) */
        ava_norem_params laws[4];
        static const double tz[] = {0.0, 0.1, 0.4, 2.0};
        static const double tv[] = {3000.0, 1500.0, 0.0, 0.0};
        ava_rke_table_params t = {4, tz, tv};
        ava_rke_exponential_params e = vdls_rke(&rows[1]);
        ava_mu_i_params mu = ava_mu_i_defaults();
        laws[0] = ava_bingham_defaults();
        laws[1] = ava_coulomb_viscous_defaults();
        laws[2] = vdls_rheology(&rows[1]);
        laws[2].cohesion = 150.0;
        laws[2].alpha = 0.25;
        laws[2].beta = 0.75 * rows[1].production_decay;
        laws[2].production_decay = NAN;
        laws[3] = ava_buser_bartelt_defaults();
        laws[3].friction = 0.6;     /* tan(30 deg) < b: m' > m where R > 0 */
        for (int i = 0; i < 4; i++) {
            pb = problem_make(i == 1 ? 20.0 : 30.0, 2.0, &ava_norem_type, &laws[i],
                              i == 2 ? &ava_rke_exponential_type : &ava_rke_table_type,
                              i == 2 ? (const void *)&e : (const void *)&t);
            pb.slip = 0.3 * i;
            pb.policy = i == 3 ? AVA_POLICY_ALLOW : AVA_POLICY_CLIP;
            snprintf(label, sizeof label, "layer split, law %d", i);
            check_split_layer(label, &pb);
        }
        pb = problem_make(25.0, 2.0, &ava_mu_i_type, &mu, NULL, NULL);
        check_split_layer("layer split, mu(I)", &pb);
    }
    return check_summary("test_energy");
}
