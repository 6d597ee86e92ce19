/* test_column.c: the time-dependent column (avashear/column.h, physics.md
 * section 5) against independent references:
 *
 *   1. a Newtonian layer started from rest against the classical series
 *      solution, error ~ sqrt(tolerance) (backward Euler, error control);
 *   2. the long-time limit against ava_solve for the same (frozen) R, and
 *      the second-order spatial convergence of the difference;
 *   3. a Coulomb-viscous layer with tan(phi) < b stops and stays stopped;
 *      the rigid plug on a Coulomb-viscous base stops at the analytic time;
 *   4. R decays as exp(-beta t) without shear, backward Euler exactly per
 *      step, first order; the heat gains exactly what R loses;
 *   5. the eq. 19 residual converges to zero at first order in the step;
 *   6. diffusion alone conserves int R (zero flux) and, with R = 0 held at
 *      the top, loses exactly the counted outflow;
 *   7. an interrupted run returns AVA_EINTR and the samples done so far;
 *   8. every invalid parameter is refused with a message naming it.
 *
 * thinning_through_yield() at the end runs the paper's law from rest. */
#include <stdlib.h>

#include "check.h"
#include "fixture.h"

/* ---- helpers ------------------------------------------------------------ */

/* A column on the paper's constants (rho = 350, g = 9.81). */
static ava_column_params column_make(double angle, double h,
                                     const ava_norem_params *law,
                                     size_t cells, double duration,
                                     double output_every)
{
    ava_column_params p = ava_column_defaults();
    p.slope.angle = angle;
    p.slope.height = h;
    p.slope.density = PAPER_RHO;
    p.slope.gravity = PAPER_G;
    p.rheology.type = &ava_norem_type;
    p.rheology.params = law;
    p.cells = cells;
    p.duration = duration;
    p.output_every = output_every;
    return p;
}

/* Allocates and runs; NULL (after a failed check) if either fails. */
static ava_column_run *column_run(const ava_column_params *p)
{
    ava_error err;
    ava_column_run *r = ava_column_alloc(p, &err);
    int st;
    if (!CHECK(r != NULL)) {
        printf("  alloc: %s\n", err.message);
        return NULL;
    }
    st = ava_column_run_solve(p, r, &err);
    if (!CHECK_STATUS(st, AVA_OK, &err)) {
        ava_column_free(r);
        return NULL;
    }
    return r;
}

/* Index of the sample at time t (-1 if none). */
static long sample_at(const ava_column_run *r, double t)
{
    for (size_t k = 0; k < r->samples; k++)
        if (fabs(r->series[k].time - t) <= 1e-9 * fmax(1.0, t))
            return (long)k;
    return -1;
}

static double max_abs(const double *v, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

/* Everything that entered the energy books: E(0) plus the gross work and
 * boundary transfers; the scale the eq. 19 residual is measured against. */
static double turnover(const ava_column_sample *s0, const ava_column_sample *s)
{
    return s0->kinetic + s0->random + s0->heat + fabs(s->gravity_work) +
           fabs(s->basal_work) + fabs(s->rke_inflow) + fabs(s->heat_inflow);
}

/* ---- 1. Newtonian layer from rest: the series solution ------------------ */

/* u(z,t) = U_s(z) - sum_n (2 G/(nu h l_n^3)) sin(l_n z) exp(-nu l_n^2 t),
 * U_s = (G/nu)(h z - z^2/2), l_n = (2n-1) pi/(2h): the sine series of U_s
 * (coefficients (2/h) int U_s sin = 2 G/(nu h l^3)) decaying mode by mode. */
static double newtonian_series(double z, double t, double G, double nu,
                               double h)
{
    double u = G / nu * (h * z - 0.5 * z * z);
    for (int n = 1; n <= 100000; n++) {
        double l = (2 * n - 1) * TEST_PI / (2.0 * h);
        double e = exp(-nu * l * l * t);
        if (e < 1e-30)
            break;
        u -= 2.0 * G / (nu * h * l * l * l) * sin(l * z) * e;
    }
    return u;
}

static void newtonian_from_rest(void)
{
    const double h = 2.0, angle = 30.0, m = PAPER_M;
    const double G = PAPER_G * sin(deg2rad(angle)), nu = m / PAPER_RHO;
    const double Us_h = G / nu * 0.5 * h * h; /* U_s(h) */
    const double times[3] = {0.5, 2.0, 8.0};
    const double tols[3] = {1e-5, 1e-6, 1e-7};
    const size_t M = 200;
    double errs[3];
    ava_norem_params law = ava_newtonian_defaults();
    law.viscosity = m;

    printf("1. Newtonian from rest: 30 deg, h 2 m, m 200 Pa s, %zu cells; "
           "max-norm error / U_s(h) = %.4g m/s\n", M, Us_h);
    for (int k = 0; k < 3; k++) {
        ava_column_params p = column_make(angle, h, &law, M, 8.0, 0.5);
        ava_column_run *r;
        p.tolerance = tols[k];
        errs[k] = INFINITY;
        if (!(r = column_run(&p)))
            continue;
        CHECK_ABS(max_abs(r->u, r->nodes), 0.0, 0.0); /* u(0) = 0 */
        errs[k] = 0.0;
        printf("   tolerance %.0e (%zu steps, %zu rejected):", tols[k],
               r->steps, r->rejected);
        for (int i = 0; i < 3; i++) {
            long s = sample_at(r, times[i]);
            double e = 0.0;
            if (!CHECK(s >= 0))
                continue;
            for (size_t j = 0; j < r->nodes; j++) {
                double want = newtonian_series(r->z_nodes[j], times[i], G, nu, h);
                e = fmax(e, fabs(r->u[(size_t)s * r->nodes + j] - want));
            }
            printf("  t=%g: %.3e", times[i], e / Us_h);
            errs[k] = fmax(errs[k], e / Us_h);
        }
        printf("\n");
        ava_column_free(r);
    }
    printf("   max error %.3e, %.3e, %.3e; ratios per decade %.3f, %.3f "
           "(sqrt(10) = 3.162)\n", errs[0], errs[1], errs[2],
           errs[0] / errs[1], errs[1] / errs[2]);
    CHECK(errs[2] < 2e-4);
    CHECK(errs[0] / errs[1] > 2.0);
    CHECK(errs[1] / errs[2] > 2.0);
}

/* ---- 2. the long-time limit is the steady solver's profile -------------- */

/* ava_solve with R given as a table through the column's cell-centre values,
 * extended to z = 0 and z = h by LINEAR extrapolation of the two outermost
 * cells; returns U_m (NaN on failure). */
static double steady_with_table(double angle, double h,
                                const ava_norem_params *law, size_t M,
                                const double *zc, const double *R)
{
    double *tz = malloc((M + 2) * sizeof(double));
    double *tv = malloc((M + 2) * sizeof(double));
    ava_profile *prof = ava_profile_alloc(201);
    ava_rke_table_params table;
    ava_problem pb;
    ava_error err;
    double Um = NAN;
    if (!CHECK(tz && tv && prof))
        goto out;
    tz[0] = 0.0;
    tv[0] = 1.5 * R[0] - 0.5 * R[1];
    for (size_t j = 0; j < M; j++) {
        tz[j + 1] = zc[j];
        tv[j + 1] = R[j];
    }
    tz[M + 1] = h;
    tv[M + 1] = 1.5 * R[M - 1] - 0.5 * R[M - 2];
    table.n = M + 2;
    table.z = tz;
    table.value = tv;
    pb = problem_make(angle, h, &ava_norem_type, law, &ava_rke_table_type, &table);
    if (CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err))
        Um = prof->mean_velocity;
out:
    free(tz);
    free(tv);
    ava_profile_free(prof);
    return Um;
}

static void long_time_limit(void)
{
    vdls_row rows[8];
    const double angle = 18.0;
    const size_t cells[4] = {500, 1000, 2000, 4000};
    double diff[4], diff_exp[4];
    ava_profile *p0 = ava_profile_alloc(2001);
    ava_norem_params law;
    ava_rke_exponential_params ex;
    ava_problem pb0;
    ava_error err;
    double h, R0;

    if (!CHECK(vdls_load(rows, 8) >= 1) || !CHECK(p0 != NULL))
        return;
    law = vdls_rheology(&rows[0]); /* 7226 at 44.8 s: b 0.2554, q 1.0737 */
    ex = vdls_rke(&rows[0]);
    h = rows[0].height;
    R0 = ref_exp_base(rows[0].mean_rke, rows[0].depth, h);
    /* The steady profile for the exponential R itself: the initial state
     * is 1.2 times it (all cells sheared above their yield, so the run
     * once avoided the failure from rest, see thinning_through_yield()). */
    pb0 = problem_make(angle, h, &ava_norem_type, &law, &ava_rke_exponential_type, &ex);
    pb0.points = 2001;
    if (!CHECK_STATUS(ava_solve(&pb0, p0, &err), AVA_OK, &err)) {
        ava_profile_free(p0);
        return;
    }
    printf("2. long-time limit: row 7226 (h %.2f m, R_m %g J/m^3, z0 %g m), "
           "%g deg, R frozen (alpha = beta = 0), 150 s = %.0f viscous times\n",
           h, rows[0].mean_rke, rows[0].depth, angle,
           150.0 / (PAPER_RHO * h * h / PAPER_M));
    for (int k = 0; k < 4; k++) {
        size_t M = cells[k];
        ava_column_params p = column_make(angle, h, &law, M, 150.0, 15.0);
        double *Ri = malloc(M * sizeof(double)), *ui = malloc((M + 1) * sizeof(double));
        double *zc = malloc(M * sizeof(double)), *zn = malloc((M + 1) * sizeof(double));
        ava_column_run *r = NULL;
        diff[k] = diff_exp[k] = NAN;
        if (!CHECK(Ri && ui && zc && zn))
            goto next;
        ava_column_centres(&p, zc);
        ava_column_nodes(&p, zn);
        for (size_t j = 0; j < M; j++)
            Ri[j] = R0 * exp(-zc[j] / rows[0].depth);
        for (size_t j = 0; j <= M; j++) {
            CHECK_STATUS(ava_profile_at(p0, zn[j], &ui[j], &err), AVA_OK, &err);
            ui[j] *= 1.2;
        }
        p.initial_rke = Ri;
        p.initial_u = ui;
        /* Steps of at most 0.5 s: the Newton stopping test scales with
         * dt S/(rho dz), which at 15 s steps would leave ~1e-6. */
        p.max_step = 0.5;
        if (!(r = column_run(&p)))
            goto next;
        {
            size_t L = r->samples - 1;
            const double *Rf = r->rke + L * M;
            double U = r->series[L].mean_velocity, Us, dR = 0.0;
            CHECK_ABS(r->series[L].time, 150.0, 1e-9);
            /* steady: the last two samples agree */
            CHECK_REL(r->series[L - 1].mean_velocity, U, 1e-12);
            for (size_t j = 0; j < M; j++)
                dR = fmax(dR, fabs(Rf[j] - Ri[j]) / Ri[j]);
            CHECK(dR <= 1e-14); /* frozen */
            Us = steady_with_table(angle, h, &law, M, r->z_centres, Rf);
            diff[k] = (U - Us) / Us;
            diff_exp[k] = (U - p0->mean_velocity) / p0->mean_velocity;
            printf("   %4zu cells: U_m %.12f, ava_solve(table) %.12f, "
                   "relative difference %.3e (vs exponential R: %.3e)\n",
                   M, U, Us, diff[k], diff_exp[k]);
        }
    next:
        ava_column_free(r);
        free(Ri);
        free(ui);
        free(zc);
        free(zn);
    }
    printf("   difference ratios 500/1000 %.3f, 1000/2000 %.3f, 2000/4000 %.3f "
           "(second order: 4)\n", diff[0] / diff[1], diff[1] / diff[2],
           diff[2] / diff[3]);
    CHECK(fabs(diff[3]) < 1e-6);
    CHECK(fabs(diff[2]) < 2e-6);
    CHECK(diff[0] / diff[1] > 3.5 && diff[0] / diff[1] < 4.5);
    CHECK(diff[1] / diff[2] > 3.5 && diff[1] / diff[2] < 4.5);
    CHECK(diff_exp[1] / diff_exp[2] > 3.5 && diff_exp[1] / diff_exp[2] < 4.5);
    ava_profile_free(p0);
}

/* ---- 3. a Coulomb-viscous layer with tan(phi) < b stops ----------------- */

/* (a) no-slip base, from a sheared parabola: finite stop, then exactly at
 * rest at every later sample, and the stop time settles with tolerance. */
static void coulomb_stops(void)
{
    const double h = 1.5, angle = 15.0, tols[3] = {1e-4, 1e-5, 1e-6};
    const size_t M = 100;
    ava_norem_params law = ava_coulomb_viscous_defaults(); /* b = 0.32 */
    double *u0 = malloc((M + 1) * sizeof(double)), stop[3];

    printf("3a. Coulomb-viscous (b 0.32, tan 15 deg = %.3f), no-slip, from "
           "u = 6 (2z/h - z^2/h^2) m/s, %zu cells\n", tan(deg2rad(angle)), M);
    if (!CHECK(u0 != NULL))
        return;
    for (int k = 0; k < 3; k++) {
        ava_column_params p = column_make(angle, h, &law, M, 8.0, 0.25);
        ava_column_run *r;
        size_t after = 0;
        int zero = 1, monotone = 1, moving_before = 1;
        stop[k] = NAN;
        ava_column_nodes(&p, u0);
        for (size_t j = 0; j <= M; j++) {
            double x = u0[j] / h;
            u0[j] = 6.0 * (2.0 * x - x * x);
        }
        p.initial_u = u0;
        p.tolerance = tols[k];
        if (!(r = column_run(&p)))
            continue;
        stop[k] = r->stopped_at;
        CHECK(isfinite(r->stopped_at) && r->stopped_at > 0 &&
              r->stopped_at < p.duration);
        for (size_t s = 0; s < r->samples; s++) {
            const ava_column_sample *c = &r->series[s];
            double umax = max_abs(r->u + s * r->nodes, r->nodes);
            if (s > 0 && c->mean_velocity > r->series[s - 1].mean_velocity)
                monotone = 0;
            if (c->time >= r->stopped_at) {
                after++;
                zero = zero && umax == 0.0 &&
                       max_abs(r->shear_rate + s * M, M) == 0.0 &&
                       c->kinetic == 0.0 && c->mean_velocity == 0.0 &&
                       fabs(c->plug_thickness - h) <= 1e-12 * h &&
                       fabs(c->heat - r->series[r->samples - 1].heat) <=
                           1e-13 * c->heat; /* rounding of the heat solve */
            } else if (umax == 0.0) {
                moving_before = 0;
            }
        }
        printf("   tolerance %.0e: stopped at %.6f s (%zu steps, %zu rejected), "
               "%zu later samples all exactly at rest: %s, residual/turnover "
               "%.2e\n", tols[k], r->stopped_at, r->steps, r->rejected, after,
               zero ? "yes" : "NO",
               r->series[r->samples - 1].residual /
                   turnover(&r->series[0], &r->series[r->samples - 1]));
        CHECK(after >= 10);
        CHECK(zero);           /* no creep, no oscillation */
        CHECK(monotone);       /* U_m never rises on its way to rest */
        CHECK(moving_before);  /* stopped_at is the first time at rest */
        ava_column_free(r);
    }
    printf("   stop-time changes %.3e, %.3e s\n", stop[0] - stop[1],
           stop[1] - stop[2]);
    CHECK(fabs(stop[1] - stop[2]) < fabs(stop[0] - stop[1]));
    CHECK(fabs(stop[1] - stop[2]) < 1e-2 * stop[2]);
    free(u0);
}

/* (b) a rigid plug (internal b = 0.9) sliding on a Coulomb-viscous base:
 *   dU/dt = -A - lambda U,  A = g (mu_b cos - sin), lambda = k_b/(rho h),
 *   U(t) = (U0 + A/lambda) exp(-lambda t) - A/lambda,
 *   t_stop = ln(1 + lambda U0/A)/lambda,
 * and int_0^t_stop U dt = (U0 - A t_stop)/lambda for the gravity work. */
static void plug_stops(void)
{
    const double h = 1.0, angle = 15.0, U0 = 5.0, mub = 0.4, kb = 50.0;
    const double phi = deg2rad(angle);
    const double A = PAPER_G * (mub * cos(phi) - sin(phi));
    const double lambda = kb / (PAPER_RHO * h);
    const double tstop = log(1.0 + lambda * U0 / A) / lambda;
    const double Wg = PAPER_RHO * PAPER_G * sin(phi) * h * (U0 - A * tstop) / lambda;
    const double K0 = 0.5 * PAPER_RHO * h * U0 * U0;
    const double tols[4] = {1e-4, 1e-5, 1e-6, 1e-7};
    const size_t M = 20;
    double terr[4], uerr[4];
    ava_norem_params law = ava_coulomb_viscous_defaults();
    double u0[21];
    law.friction = 0.9;

    printf("3b. rigid plug on a Coulomb-viscous base (mu_b 0.4, k_b 50 Pa s/m), "
           "15 deg, h 1 m, U0 5 m/s: t_stop = %.9f s\n", tstop);
    for (size_t j = 0; j <= M; j++)
        u0[j] = U0;
    for (int k = 0; k < 4; k++) {
        ava_column_params p = column_make(angle, h, &law, M, 5.0, 0.25);
        ava_column_run *r;
        int rigid = 1, rest = 1;
        size_t L;
        p.basal_law = 1;
        p.basal_friction = mub;
        p.basal_viscosity = kb;
        p.initial_u = u0;
        p.tolerance = tols[k];
        terr[k] = uerr[k] = INFINITY;
        if (!(r = column_run(&p)))
            continue;
        L = r->samples - 1;
        uerr[k] = 0.0;
        for (size_t s = 0; s < r->samples; s++) {
            double t = r->series[s].time;
            double U = t < tstop ? (U0 + A / lambda) * exp(-lambda * t) - A / lambda : 0.0;
            const double *u = r->u + s * r->nodes;
            uerr[k] = fmax(uerr[k], fabs(r->series[s].mean_velocity - U) / U0);
            for (size_t j = 1; j <= M; j++)
                rigid = rigid && u[j] == u[0];
            if (t >= r->stopped_at)
                rest = rest && max_abs(u, r->nodes) == 0.0;
        }
        terr[k] = (r->stopped_at - tstop) / tstop;
        printf("   tolerance %.0e: stopped at %.9f s, relative error %.3e; "
               "max |U_m - U(t)|/U0 %.3e; W_g %.6g (want %.6g), W_b %.6g "
               "(want K0 + W_g = %.6g)\n", tols[k], r->stopped_at, terr[k],
               uerr[k], r->series[L].gravity_work, Wg, r->series[L].basal_work,
               K0 + Wg);
        CHECK(rigid); /* the plug moves as one */
        CHECK(rest);  /* and stays at rest once stopped */
        CHECK_ABS(r->series[L].heat, 0.0, 0.0);  /* no internal shear */
        CHECK_ABS(r->series[L].kinetic, 0.0, 0.0);
        if (k == 3) {
            CHECK_REL(r->series[L].gravity_work, Wg, 1e-3);
            CHECK_REL(r->series[L].basal_work, K0 + Wg, 1e-3);
        }
        ava_column_free(r);
    }
    printf("   stop-time error ratios per decade of tolerance %.3f, %.3f, %.3f "
           "(first order in dt ~ sqrt(tol): 3.162)\n", terr[0] / terr[1],
           terr[1] / terr[2], terr[2] / terr[3]);
    CHECK(fabs(terr[2]) < 1e-3);
    CHECK(fabs(terr[3]) < 3e-4);
    CHECK(uerr[2] < 4e-4);
    for (int k = 0; k < 3; k++) {
        double ratio = terr[k] / terr[k + 1];
        CHECK(ratio > 2.5 && ratio < 4.0);
    }
}

/* ---- 4. R decays as exp(-beta t) without shear -------------------------- */

static void rke_decay(void)
{
    const double h = 1.0, angle = 10.0, beta = 0.5, R0 = 1000.0, T = 4.0;
    const size_t M = 10;
    const double steps[4] = {1.0 / 8, 1.0 / 16, 1.0 / 32, 1.0 / 64};
    ava_norem_params law = ava_coulomb_viscous_defaults(); /* b 0.32 > tan 10 */
    double Ri[10], err[4];

    printf("4. R decay at rest: beta %g 1/s, R0 %g J/m^3, to t = %g s\n", beta, R0, T);
    for (size_t j = 0; j < M; j++)
        Ri[j] = R0;
    for (int k = 0; k < 4; k++) {
        ava_column_params p = column_make(angle, h, &law, M, T, 1.0);
        ava_column_run *r;
        const double dt = steps[k], rc = PAPER_RHO * p.heat_capacity;
        int rest = 1, uniform = 1, exact = 1, budget = 1;
        size_t L;
        p.beta = beta;
        p.initial_rke = Ri;
        p.max_step = dt;
        p.tolerance = 0.5;   /* loose: the steps are the max_step, not the R error control */
        err[k] = INFINITY;
        if (!(r = column_run(&p)))
            continue;
        L = r->samples - 1;
        for (size_t s = 0; s < r->samples; s++) {
            const ava_column_sample *c = &r->series[s];
            const double *R = r->rke + s * M;
            rest = rest && max_abs(r->u + s * r->nodes, r->nodes) == 0.0;
            for (size_t j = 1; j < M; j++)
                uniform = uniform && R[j] == R[0];
            if (s >= 1) {
                /* after the first output the steps are all dt: one factor
                 * 1/(1 + beta dt) per step */
                double n = (c->time - r->series[1].time) / dt;
                double want = r->rke[M] * pow(1.0 + beta * dt, -floor(n + 0.5));
                exact = exact && fabs(n - floor(n + 0.5)) < 1e-9 &&
                        fabs(R[0] - want) <= 1e-13 * want;
            }
            /* heat gains exactly what R loses, cell by cell */
            budget = budget &&
                     fabs(c->heat + c->random - R0 * h) <= 1e-12 * R0 * h &&
                     fabs(c->residual) <= 1e-12 * R0 * h &&
                     fabs(r->temperature[s * M] - (R0 - R[0]) / rc) <=
                         1e-12 * R0 / rc;
        }
        err[k] = (r->series[L].mean_rke - R0 * exp(-beta * T)) / (R0 * exp(-beta * T));
        printf("   max_step 1/%-3.0f: R(%g)/R0 %.10f, exp %.10f, relative error "
               "%.4e; heat %.6g J/m^2 = R lost %.6g\n", 1.0 / dt, T,
               r->series[L].mean_rke / R0, exp(-beta * T), err[k],
               r->series[L].heat, R0 * h - r->series[L].random);
        CHECK(rest);
        CHECK(uniform);
        CHECK(exact);
        CHECK(budget);
        CHECK_ABS(r->series[L].kinetic, 0.0, 0.0);
        CHECK_ABS(r->series[L].gravity_work, 0.0, 0.0);
        ava_column_free(r);
    }
    printf("   observed orders %.3f, %.3f, %.3f\n", log2(err[0] / err[1]),
           log2(err[1] / err[2]), log2(err[2] / err[3]));
    /* first order: beta^2 t dt / 2 = 0.5 dt here */
    CHECK(fabs(err[3]) < 0.5 * steps[3] * 1.1);
    for (int k = 0; k < 3; k++) {
        double order = log2(err[k] / err[k + 1]);
        CHECK(order > 0.9 && order < 1.1);
    }
}

/* ---- 5. the eq. 19 residual and its order ------------------------------- */

/* Runs with max_step = ms/1, ms/2, ms/4 and a tolerance loose enough that
 * the steps are the max_step; returns the observed orders. */
static void residual_order(const char *label, ava_column_params p, double ms,
                           double *order_out)
{
    double rel[3];
    for (int k = 0; k < 3; k++) {
        ava_column_run *r;
        size_t L;
        p.max_step = ms / (double)(1 << k);
        rel[k] = NAN;
        if (!(r = column_run(&p)))
            continue;
        L = r->samples - 1;
        rel[k] = r->series[L].residual / turnover(&r->series[0], &r->series[L]);
        printf("   %s, max_step %.4g s (%zu steps): residual %.6e J/m^2, "
               "turnover %.6e J/m^2, residual/turnover %.4e; U_m %.6g, "
               "R_m %.6g\n", label, p.max_step, r->steps,
               r->series[L].residual,
               turnover(&r->series[0], &r->series[L]), rel[k],
               r->series[L].mean_velocity, r->series[L].mean_rke);
        ava_column_free(r);
    }
    order_out[0] = log2(rel[0] / rel[1]);
    order_out[1] = log2(rel[1] / rel[2]);
    printf("   %s: observed orders %.3f, %.3f\n", label, order_out[0], order_out[1]);
    CHECK(order_out[0] > 0.8 && order_out[0] < 1.3);
    CHECK(order_out[1] > 0.8 && order_out[1] < 1.3);
    CHECK(fabs(rel[2]) < 1e-3);
}

static void energy_residual(void)
{
    vdls_row rows[8];
    double order[2];
    if (!CHECK(vdls_load(rows, 8) >= 1))
        return;
    printf("5. eq. 19 residual, alpha 0.3, beta 0.7, 4 s, 200 cells\n");

    /* (a) the Buser-Bartelt law of row 7226 on 18 deg from its steady
     * profile for a uniform R = 30 kJ/m^3, which production and decay then
     * lower (the flow slows down everywhere). */
    {
        const double angle = 18.0, Ru = 30000.0;
        const size_t M = 200;
        ava_norem_params law = vdls_rheology(&rows[0]);
        ava_rke_constant_params cst = {Ru};
        double h = rows[0].height;
        ava_problem pb = problem_make(angle, h, &ava_norem_type, &law,
                                      &ava_rke_constant_type, &cst);
        ava_profile *prof = ava_profile_alloc(1001);
        ava_column_params p = column_make(angle, h, &law, M, 4.0, 1.0);
        double Ri[200], ui[201], zn[201];
        ava_error err;
        pb.points = 1001;
        if (CHECK(prof != NULL) &&
            CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
            ava_column_nodes(&p, zn);
            for (size_t j = 0; j <= M; j++)
                CHECK_STATUS(ava_profile_at(prof, zn[j], &ui[j], &err), AVA_OK, &err);
            for (size_t j = 0; j < M; j++)
                Ri[j] = Ru;
            p.initial_u = ui;
            p.initial_rke = Ri;
            p.alpha = 0.3;
            p.beta = 0.7;
            p.tolerance = 0.5;
            residual_order("(a) Buser-Bartelt from a steady profile", p, 0.02, order);
        }
        ava_profile_free(prof);
    }

    /* (b) from rest with R = 0: production from the shear work, decay and
     * diffusion (k_R 0.01 m^2/s), with the friction of row 7226 but q = 0
     * (R does not thin the flow; the thinning law from rest is in thinning_through_yield()). */
    {
        const double angle = 18.0;
        ava_norem_params law = ava_coulomb_viscous_defaults();
        ava_column_params p;
        law.friction = rows[0].friction;
        p = column_make(angle, rows[0].height, &law, 200, 4.0, 1.0);
        p.alpha = 0.3;
        p.beta = 0.7;
        p.diffusivity = 0.01;
        p.tolerance = 0.5;
        residual_order("(b) from rest, R produced, q = 0", p, 0.02, order);
    }
}

/* ---- 6. diffusion alone ------------------------------------------------- */

static void diffusion_alone(void)
{
    /* 25 cells: the rounding drift of int R grows like eps k t/dz^2
     * (~1.5e-11 with 200 cells over these 60 s) */
    const double h = 1.0, angle = 10.0, k = 0.05;
    const size_t M = 25;
    ava_norem_params law = ava_coulomb_viscous_defaults();
    double Ri[50], zc[50];
    ava_column_params p = column_make(angle, h, &law, M, 60.0, 2.0);
    ava_column_run *r;

    printf("6. diffusion alone, k_R %g m^2/s, %zu cells\n", k, M);
    ava_column_centres(&p, zc);
    for (size_t j = 0; j < M; j++)
        Ri[j] = 1000.0 * (1.0 + 0.5 * cos(TEST_PI * zc[j] / h)) +
                3000.0 * exp(-zc[j] / 0.1);
    p.diffusivity = k;
    p.initial_rke = Ri;
    p.max_step = 0.2;

    /* zero flux at both ends */
    if ((r = column_run(&p))) {
        size_t L = r->samples - 1;
        double I0 = r->series[0].random, mean = I0 / h, drift = 0.0, dev = 0.0;
        for (size_t s = 0; s < r->samples; s++) {
            drift = fmax(drift, fabs(r->series[s].random - I0) / I0);
            CHECK_ABS(r->series[s].rke_inflow, 0.0, 0.0);
            CHECK_ABS(r->series[s].rke_top_outflow, 0.0, 0.0);
            CHECK_ABS(r->series[s].heat, 0.0, 0.0);
            CHECK_ABS(r->series[s].residual, 0.0, 1e-12 * I0);
        }
        for (size_t j = 0; j < M; j++)
            dev = fmax(dev, fabs(r->rke[L * M + j] - mean) / mean);
        printf("   zero flux: max |int R - int R(0)|/int R(0) %.3e; at t = %g s "
               "max |R - mean|/mean %.3e\n", drift, r->series[L].time, dev);
        CHECK(drift <= 1e-12);
        CHECK(dev < 1e-9);
        CHECK_REL(I0, 1000.0 * h + 3000.0 * 0.1 * -expm1(-h / 0.1), 2e-3);
        ava_column_free(r);
    }

    /* the first cosine mode decays at k pi^2/h^2 (to O(dt) + O(dz^2)) */
    {
        ava_column_params q = p;
        double Rc[50];
        q.duration = 2.0;
        q.output_every = 2.0;
        q.max_step = 0.005;
        for (size_t j = 0; j < M; j++)
            Rc[j] = 1000.0 + 500.0 * cos(TEST_PI * zc[j] / h);
        q.initial_rke = Rc;
        if ((r = column_run(&q))) {
            size_t L = r->samples - 1;
            double a = 0.0, want = 500.0 * exp(-k * TEST_PI * TEST_PI * 2.0 / (h * h));
            /* cos(pi (j + 1/2)/M) has sum of squares M/2 over the cells */
            for (size_t j = 0; j < M; j++)
                a += (r->rke[L * M + j] - 1000.0) * cos(TEST_PI * zc[j] / h);
            a *= 2.0 / (double)M;
            printf("   cosine mode at t = 2 s: amplitude %.6f, exp(-k pi^2 t/h^2) "
                   "gives %.6f (relative %.2e)\n", a, want, (a - want) / want);
            CHECK_REL(a, want, 5e-3);
            ava_column_free(r);
        }
    }

    /* R = 0 held at the top: the loss is the counted outflow */
    p.rke_top.kind = AVA_BC_VALUE;
    p.rke_top.value = 0.0;
    if ((r = column_run(&p))) {
        size_t L = r->samples - 1;
        double I0 = r->series[0].random, worst = 0.0;
        int nonneg = 1;
        for (size_t s = 1; s < r->samples; s++) {
            const ava_column_sample *c = &r->series[s];
            double loss = I0 - c->random;
            worst = fmax(worst, fabs(loss - c->rke_top_outflow) / c->rke_top_outflow);
            CHECK_REL(c->rke_inflow, -c->rke_top_outflow, 1e-15);
            CHECK_ABS(c->residual, 0.0, 1e-12 * I0);
        }
        for (size_t j = 0; j < M * r->samples; j++)
            nonneg = nonneg && r->rke[j] >= 0.0;
        printf("   R = 0 at the top: lost %.6g of %.6g J/m^2, counted outflow "
               "%.6g; worst |loss - outflow|/outflow %.3e\n",
               I0 - r->series[L].random, I0, r->series[L].rke_top_outflow, worst);
        CHECK(worst <= 1e-10);
        CHECK(r->series[L].rke_top_outflow > 0.5 * I0); /* not a trivial check */
        CHECK(nonneg);
        ava_column_free(r);
    }
}

/* ---- 7. interrupt ------------------------------------------------------- */

typedef struct progress_state {
    volatile int *flag;
    int calls, stop_after;
    double last_t, duration;
    int ordered;
} progress_state;

static int progress_cb(void *ud, double t, double duration)
{
    progress_state *ps = ud;
    if (ps->calls > 0 && t < ps->last_t)
        ps->ordered = 0;
    ps->last_t = t;
    ps->duration = duration;
    if (++ps->calls == ps->stop_after)
        *ps->flag = 1;
    return 0;
}

/* A progress callback that asks to stop by its return value. */
static int stop_at_third(void *ud, double t, double duration)
{
    int *calls = ud;
    (void)t; (void)duration;
    return ++*calls == 3;
}

static void stop_by_progress(const ava_column_params *base)
{
    ava_column_params p = *base;
    ava_error err;
    int calls = 0;
    p.progress = stop_at_third;
    p.progress_userdata = &calls;
    p.interrupt = NULL;
    ava_column_run *r = ava_column_alloc(&p, &err);
    if (!CHECK(r != NULL)) return;
    CHECK_STATUS(ava_column_run_solve(&p, r, &err), AVA_EINTR, &err);
    CHECK_MSG_CONTAINS(err.message, "progress");
    CHECK_INT(r->samples, 3);   /* the third sample was kept, then it stopped */
    printf("   stopped by the progress callback: %zu samples, the last at t = %g s\n", r->samples,
           r->series[r->samples - 1].time);
    ava_column_free(r);
}

/* A Newtonian law through the callback path, counting its calls; it
 * raises the interrupt flag at call number `raise_at`. */
typedef struct counting_law {
    double viscosity;
    long calls, raise_at, at_raise;
    volatile int *flag;
} counting_law;

static int counting_stress(void *ud, double gdot, double N, double R, double *S)
{
    counting_law *c = ud;
    (void)N; (void)R;
    if (++c->calls == c->raise_at) {
        *c->flag = 1;
        c->at_raise = c->calls;
    }
    *S = c->viscosity * gdot;
    return AVA_OK;
}

/* Raised inside a step (by the law itself, i.e. in the middle of a step):
 * the step in progress is dropped (the flag is polled before every Newton
 * iteration and every trial of the line searches), and the run ends with
 * the samples of the accepted steps, identical to the uninterrupted run's,
 * and one more at the last accepted step. */
static void interrupt_in_step(void)
{
    const size_t M = 12;
    volatile int flag = 0;
    counting_law law = {200.0, 0, 0, 0, &flag};
    ava_custom_params cp = ava_custom_defaults();
    ava_norem_params unused = ava_newtonian_defaults();
    ava_column_params p = column_make(30.0, 2.0, &unused, M, 2.0, 0.25);
    ava_column_run *full;
    ava_error err;
    long total, per_step, worst_after = 0;
    int same = 1, runs = 0;
    cp.stress = counting_stress;
    cp.userdata = &law;
    cp.label = "counting Newtonian";
    p.rheology.type = &ava_custom_type;
    p.rheology.params = &cp;
    if (!(full = column_run(&p)))
        return;
    total = law.calls;
    per_step = total / (long)(full->steps + full->rejected);
    if (!CHECK(full->steps > 8)) {
        ava_column_free(full);
        return;
    }
    p.interrupt = &flag;
    /* raise it at 4 points inside one step in the middle of the run */
    for (int k = 0; k < 4; k++) {
        ava_column_run *r = ava_column_alloc(&p, &err);
        if (!CHECK(r != NULL))
            break;
        flag = 0;
        law.calls = 0;
        law.raise_at = total / 3 + k * (per_step / 4 + 1);
        CHECK_STATUS(ava_column_run_solve(&p, r, &err), AVA_EINTR, &err);
        CHECK_MSG_CONTAINS(err.message, "interrupted at t =");
        CHECK(r->samples >= 2 && r->samples <= full->samples);
        /* every sample but the last (taken at the interruption) is one of the full run's */
        for (size_t s = 0; s + 1 < r->samples; s++) {
            long f = sample_at(full, r->series[s].time);
            same = same && f >= 0 && r->series[s].kinetic == full->series[f].kinetic &&
                   memcmp(r->u + s * r->nodes, full->u + (size_t)f * full->nodes,
                          r->nodes * sizeof(double)) == 0;
        }
        {   /* the last sample holds the last accepted step */
            const ava_column_sample *last = &r->series[r->samples - 1];
            CHECK(isfinite(last->kinetic) && last->time > 0 && last->time < p.duration);
            /* backward Euler only dissipates: the residual is not positive */
            CHECK(last->residual <= 1e-12 * last->gravity_work && last->gravity_work > 0);
        }
        if (law.calls - law.at_raise > worst_after)
            worst_after = law.calls - law.at_raise;
        runs++;
        ava_column_free(r);
    }
    CHECK(same);
    printf("   raised by the law inside a step, %d times: at most %ld law calls after the flag, "
           "a step takes %ld on average (%zu cells)\n", runs, worst_after, per_step, M);
    /* not a bound on the work: a step of this law is mostly the bisection
     * of each cell's yield stress, done before Newton's iterations */
    ava_column_free(full);
}

static void interrupt(void)
{
    const size_t M = 50;
    ava_norem_params law = ava_newtonian_defaults();
    ava_column_params p = column_make(30.0, 2.0, &law, M, 8.0, 0.5);
    ava_column_run *full, *r;
    volatile int flag = 0;
    ava_error err;
    int st;

    printf("7. interrupt\n");
    stop_by_progress(&p);
    if (!(full = column_run(&p)))
        return;

    /* set before the run: the initial state comes back */
    flag = 1;
    p.interrupt = &flag;
    r = ava_column_alloc(&p, &err);
    if (CHECK(r != NULL)) {
        st = ava_column_run_solve(&p, r, &err);
        CHECK_STATUS(st, AVA_EINTR, &err);
        CHECK_INT(r->status, AVA_EINTR);
        CHECK_MSG_CONTAINS(err.message, "interrupt");
        CHECK(r->samples >= 1);
        for (size_t s = 0; s < r->samples; s++) {
            CHECK_ABS(r->series[s].time, 0.0, 0.0);
            CHECK_ABS(max_abs(r->u + s * r->nodes, r->nodes), 0.0, 0.0);
        }
        printf("   preset: status %d, %zu samples at t = 0\n", st, r->samples);
        ava_column_free(r);
    }

    /* from the progress callback after the 4th sample (t = 1.5 s) */
    {
        progress_state ps = {&flag, 0, 4, 0.0, 0.0, 1};
        int same = 1;
        flag = 0;
        p.progress = progress_cb;
        p.progress_userdata = &ps;
        r = ava_column_alloc(&p, &err);
        if (CHECK(r != NULL)) {
            st = ava_column_run_solve(&p, r, &err);
            CHECK_STATUS(st, AVA_EINTR, &err);
            CHECK_INT(r->status, AVA_EINTR);
            CHECK(r->samples >= 4 && r->samples < full->samples);
            for (size_t s = 0; s < r->samples; s++) {
                long f = sample_at(full, r->series[s].time);
                if (!CHECK(f >= 0))
                    continue;
                same = same &&
                       r->series[s].mean_velocity == full->series[f].mean_velocity &&
                       r->series[s].kinetic == full->series[f].kinetic &&
                       r->series[s].gravity_work == full->series[f].gravity_work &&
                       memcmp(r->u + s * r->nodes, full->u + (size_t)f * full->nodes,
                              r->nodes * sizeof(double)) == 0;
            }
            printf("   from the callback at t = %g s: status %d, %zu samples, "
                   "the last at t = %g s; equal to the uninterrupted run: %s\n",
                   ps.last_t, st, r->samples, r->series[r->samples - 1].time,
                   same ? "yes" : "NO");
            CHECK(same);
            CHECK(ps.ordered);
            CHECK_ABS(ps.duration, p.duration, 0.0);
            CHECK(r->series[r->samples - 1].time > 0.0);
            ava_column_free(r);
        }
    }
    ava_column_free(full);
    interrupt_in_step();
}

/* ---- 8. bad input ------------------------------------------------------- */

typedef struct bad_case {
    const char *what, *name, *value;
} bad_case;

static void expect_einval(const ava_column_params *p, const char *name,
                          const char *value)
{
    ava_error err;
    ava_column_run *r;
    int st = ava_column_check(p, &err);
    CHECK_STATUS(st, AVA_EINVAL, &err);
    CHECK_INT(err.status, AVA_EINVAL);
    CHECK_MSG_CONTAINS(err.message, name);
    CHECK_MSG_CONTAINS(err.message, value);
    r = ava_column_alloc(p, &err);
    CHECK(r == NULL);
    CHECK_INT(err.status, AVA_EINVAL);
    ava_column_free(r);
}

static void bad_input(void)
{
    ava_norem_params law = ava_coulomb_viscous_defaults();
    ava_column_params good = column_make(10.0, 1.0, &law, 10, 1.0, 0.5), p;
    double Rbad[10], ubad[11];
    ava_error err;
    ava_column_run *r;

    printf("8. bad input\n");
    CHECK_STATUS(ava_column_check(&good, &err), AVA_OK, &err);
    CHECK_STATUS(ava_column_check(NULL, &err), AVA_EINVAL, &err);

    p = good; p.duration = 0.0;        expect_einval(&p, "duration", "= 0");
    p = good; p.duration = -2.0;       expect_einval(&p, "duration", "-2");
    p = good; p.duration = NAN;        expect_einval(&p, "duration", "nan");
    p = good; p.output_every = 0.0;    expect_einval(&p, "output_every", "= 0");
    p = good; p.alpha = 1.0;           expect_einval(&p, "alpha", "= 1");
    p = good; p.alpha = -0.1;          expect_einval(&p, "alpha", "-0.1");
    p = good; p.beta = -0.5;           expect_einval(&p, "beta", "-0.5");
    p = good; p.diffusivity = -1.0;    expect_einval(&p, "diffusivity", "-1");
    p = good; p.conductivity = NAN;    expect_einval(&p, "conductivity", "nan");
    p = good; p.heat_capacity = 0.0;   expect_einval(&p, "heat_capacity", "= 0");
    /* magnitudes whose products leave double precision (fuzz finding F6) */
    p = good; p.heat_capacity = 2.6e-312; expect_einval(&p, "heat_capacity", "[1e-12, 1e+12] J/(kg K)");
    p = good; p.diffusivity = 1e300;   expect_einval(&p, "diffusivity", "0 or [1e-12, 1e+12] m^2/s");
    p = good; p.conductivity = 1e-300; expect_einval(&p, "conductivity", "0 or [1e-12, 1e+12]");
    p = good; p.beta = 1e13;           expect_einval(&p, "beta", "1e+13 1/s");
    p = good; p.heat_top.value = 1e300; expect_einval(&p, "heat top", "[-1e+12, 1e+12] W/m^2");
    p = good; p.tolerance = 1.0;       expect_einval(&p, "tolerance", "= 1");
    p = good; p.tolerance = 0.0;       expect_einval(&p, "tolerance", "= 0");
    p = good; p.max_step = 0.0;        expect_einval(&p, "max_step", "= 0");
    p = good; p.cells = 2;             expect_einval(&p, "cells", "= 2");
    p = good; p.slope.angle = NAN;     expect_einval(&p, "angle", "nan");
    p = good; p.slope.height = -1.0;   expect_einval(&p, "height", "-1");
    p = good; p.basal_law = 5;         expect_einval(&p, "basal_law", "= 5");
    p = good; p.slip = INFINITY;       expect_einval(&p, "slip", "inf");
    p = good; p.slip = 1.7e308;        expect_einval(&p, "slip", "[-1e+12, 1e+12] m/s");   /* F7 */
    p = good; p.duration = 3.2e-319; p.output_every = 3.2e-319;   /* dz/dt overflows (F7) */
    expect_einval(&p, "duration", "[1e-12, 1e+12] s");
    p = good; p.max_step = 1e-300;     expect_einval(&p, "max_step", "[1e-12, 1e+12] s");
    p = good; p.basal_law = 1;         expect_einval(&p, "basal_viscosity", "nan");
    p = good; p.basal_law = 1; p.basal_viscosity = 10.0; p.basal_friction = -0.2;
    expect_einval(&p, "basal_friction", "-0.2");
    p = good; p.rke_top.kind = 3;      expect_einval(&p, "rke top", "kind = 3");
    p = good; p.heat_base.kind = AVA_BC_VALUE; p.heat_base.value = NAN;
    expect_einval(&p, "heat base", "nan");
    p = good; p.policy = 7;            expect_einval(&p, "policy", "= 7");
    p = good; p.output_every = 1e-8;   expect_einval(&p, "duration/output_every", "1e+08");
    for (size_t j = 0; j < 10; j++)
        Rbad[j] = 100.0;
    Rbad[3] = -5.0;
    p = good; p.initial_rke = Rbad;    expect_einval(&p, "initial R[4]", "-5");
    for (size_t j = 0; j <= 10; j++)
        ubad[j] = 1.0;
    ubad[7] = NAN;
    p = good; p.initial_u = ubad;      expect_einval(&p, "initial u[8]", "nan");
    ubad[7] = 1e200;                   /* rho u^2 would overflow (F7) */
    p = good; p.initial_u = ubad;      expect_einval(&p, "initial u[8]", "[-1e+12, 1e+12] m/s");
    p = good; p.rheology.params = NULL; p.rheology.type = NULL;
    CHECK_STATUS(ava_column_check(&p, &err), AVA_EINVAL, &err);

    /* a run allocated for other parameters */
    r = ava_column_alloc(&good, &err);
    if (CHECK(r != NULL)) {
        p = good;
        p.cells = 20;
        CHECK_STATUS(ava_column_run_solve(&p, r, &err), AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "allocated");
        p = good;
        p.alpha = 1.0;
        CHECK_STATUS(ava_column_run_solve(&p, r, &err), AVA_EINVAL, &err);
        CHECK_MSG_CONTAINS(err.message, "alpha");
        ava_column_free(r);
    }
}

/* ---- thinning through the yield stress ---------------------------------- */

/* With R > 0 and q > 0 the Norem family's inverse law under CLIP jumps at
 * S = Y = a + b N from gdot = 0 to 2 sqrt(q R/m): every cell of a layer
 * starting from rest must pass through that jump.  (These two cases made
 * the engine fail with AVA_ENOCONV before its yield ramp; the long-time
 * limit against ava_solve bounds the ramp's error.) */
static void thinning_through_yield(void)
{
    const double angle = 18.0, h = 2.4, Ru = 1000.0;
    const size_t M = 200;
    ava_norem_params law = ava_buser_bartelt_defaults();
    ava_rke_constant_params cst = {Ru};
    ava_problem pb = problem_make(angle, h, &ava_norem_type, &law,
                                  &ava_rke_constant_type, &cst);
    ava_profile *prof = ava_profile_alloc(201);
    ava_column_params p = column_make(angle, h, &law, M, 100.0, 10.0);
    double Ri[200];
    ava_error err;
    ava_column_run *r;
    int st;

    printf("known bug: Buser-Bartelt law, uniform R %g J/m^3, from rest\n", Ru);
    if (!CHECK(prof != NULL) ||
        !CHECK_STATUS(ava_solve(&pb, prof, &err), AVA_OK, &err)) {
        ava_profile_free(prof);
        return;
    }
    for (size_t j = 0; j < M; j++)
        Ri[j] = Ru;
    p.initial_rke = Ri;
    p.max_step = 0.5;
    r = ava_column_alloc(&p, &err);
    if (CHECK(r != NULL)) {
        st = ava_column_run_solve(&p, r, &err);
        printf("   status %d (%s), %zu samples; steady U_m %.6g\n", st,
               err.message, r->samples, prof->mean_velocity);
        if (CHECK_STATUS(st, AVA_OK, &err))
            CHECK_REL(r->series[r->samples - 1].mean_velocity,
                      prof->mean_velocity, 1e-4);
        ava_column_free(r);
    }

    printf("known bug: Buser-Bartelt law, from rest, R = 0, alpha 0.3, beta 0.7\n");
    p.initial_rke = NULL;
    p.alpha = 0.3;
    p.beta = 0.7;
    p.duration = 4.0;
    p.output_every = 1.0;
    r = ava_column_alloc(&p, &err);
    if (CHECK(r != NULL)) {
        st = ava_column_run_solve(&p, r, &err);
        printf("   status %d (%s), %zu samples\n", st, err.message, r->samples);
        CHECK_STATUS(st, AVA_OK, &err);
        ava_column_free(r);
    }
    ava_profile_free(prof);
}

int main(void)
{
    newtonian_from_rest();
    long_time_limit();
    coulomb_stops();
    plug_stops();
    rke_decay();
    energy_residual();
    diffusion_alone();
    interrupt();
    bad_input();
    thinning_through_yield();
    return check_summary("test_column");
}
