/* test_batch.c: ava_solve_many, ava_solve_many_scalars and the background
 * ava_batch_start/ava_batch_wait (and ava_batch_start_work, in the caller's
 * work profiles) against ava_solve in a loop, bit for bit,
 * on 1, 2, 4, 7 and "all" threads:
 * profiles (or their scalars), statuses and messages in their slots,
 * failures included; argument checks and the interrupt flag. */
#include <stdlib.h>

#include "check.h"
#include "fixture.h"

#define NMAX 160

/* Parameters that the problems point to: one per problem, so that no two
 * problems share anything but read-only type objects. */
typedef struct inputs {
    ava_norem_params norem[NMAX];
    ava_mu_i_params mu_i[NMAX];
    ava_custom_params custom[NMAX];
    ava_rke_exponential_params exponential[NMAX];
    ava_rke_constant_params constant[NMAX];
    ava_rke_balance_params balance[NMAX];
    ava_rke_diffusive_params diffusive[NMAX];
    ava_rke_table_params table[NMAX];
} inputs;

static const double table_z[] = {0, 0.5, 1.2, 2.0, 4.0};
static const double table_R[] = {900, 600, 300, 100, 0};

/* A thread-safe C callback: Coulomb-viscous S = b N + m gdot. */
static int cv_stress(void *ud, double gdot, double N, double R, double *S)
{
    (void)ud;
    (void)R;
    *S = 0.25 * N + 200 * gdot;
    return 0;
}

/* Problem i of a mix: Table 1 rows at 18 and 27 deg, other point counts,
 * every kind of R, a C callback, and failures of several kinds. */
static ava_problem make(inputs *in, int i, const vdls_row *rows, int nrows)
{
    const vdls_row *r = &rows[i % nrows];
    ava_problem pb;

    in->norem[i] = vdls_rheology(r);
    in->exponential[i] = vdls_rke(r);
    pb = problem_make(i % 2 ? 27.0 : 18.0, r->height, &ava_norem_type,
                      &in->norem[i], &ava_rke_exponential_type,
                      &in->exponential[i]);
    switch (i % 16) {
    case 3:                             /* other point counts */
        pb.points = 11;
        break;
    case 4:
        pb.points = 1001;
        break;
    case 5:                             /* EINVAL: the slope */
        pb.slope.angle = 95;
        break;
    case 6:                             /* EINVAL: the points */
        pb.points = 1;
        break;
    case 7:                             /* EMPRIME under policy error */
        in->norem[i] = ava_coulomb_viscous_defaults();
        in->norem[i].friction = 0.5;
        in->norem[i].production_decay = 1;
        in->constant[i].value = 500;
        pb.rke = (ava_rke){&ava_rke_constant_type, &in->constant[i]};
        pb.policy = AVA_POLICY_ERROR;
        pb.slope.angle = 18;            /* tan(phi) < b: only R makes it flow */
        break;
    case 8:                             /* ENOSTEADY: mu(I) too steep */
        in->mu_i[i] = ava_mu_i_defaults();
        pb.rheology = (ava_rheology){&ava_mu_i_type, &in->mu_i[i]};
        pb.rke = (ava_rke){NULL, NULL};
        pb.slope.angle = 60;
        break;
    case 9:                             /* the balance, branch 0 under allow */
        in->norem[i].alpha = 0.2;
        in->norem[i].beta = 0.8;
        in->norem[i].production_decay = NAN;
        in->balance[i] = (ava_rke_balance_params){0.2, 0.8};
        pb.rke = (ava_rke){&ava_rke_balance_type, &in->balance[i]};
        pb.policy = AVA_POLICY_ALLOW;
        break;
    case 10:                            /* diffusive R: allocates */
        in->diffusive[i] = ava_rke_diffusive_defaults();
        in->diffusive[i].alpha = 0.2;
        in->diffusive[i].beta = 0.8;
        in->diffusive[i].diffusivity = 0.01;
        in->diffusive[i].cells = 200;
        pb.rke = (ava_rke){&ava_rke_diffusive_type, &in->diffusive[i]};
        break;
    case 11:                            /* a table: breakpoints */
        in->table[i] = (ava_rke_table_params){5, table_z, table_R};
        pb.rke = (ava_rke){&ava_rke_table_type, &in->table[i]};
        break;
    case 12:                            /* a C callback law */
        in->custom[i] = ava_custom_defaults();
        in->custom[i].stress = cv_stress;
        pb.rheology = (ava_rheology){&ava_custom_type, &in->custom[i]};
        pb.rke = (ava_rke){NULL, NULL};
        break;
    case 13:                            /* slip, policy allow */
        pb.slip = 0.7;
        pb.policy = AVA_POLICY_ALLOW;
        break;
    default:
        break;
    }
    return pb;
}

/* Doubles compared bit for bit (NaN equal to the same NaN). */
static int same_doubles(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

/* The scalars of a and b, bit for bit. */
static int same_scalars(const ava_profile *a, const ava_profile *b)
{
    const double sa[] = {a->mean_velocity, a->surface_velocity, a->mean_rke,
        a->basal_shear_rate, a->plug_thickness, a->dissipation,
        a->dissipation_viscous, a->dissipation_yield, a->dissipation_random,
        a->gravity_work, a->basal_work, a->surface_factor, a->shear_factor,
        a->momentum_factor, a->overthin_thickness, a->overthin_from,
        a->overthin_to, a->rke_top_outflow};
    const double sb[] = {b->mean_velocity, b->surface_velocity, b->mean_rke,
        b->basal_shear_rate, b->plug_thickness, b->dissipation,
        b->dissipation_viscous, b->dissipation_yield, b->dissipation_random,
        b->gravity_work, b->basal_work, b->surface_factor, b->shear_factor,
        b->momentum_factor, b->overthin_thickness, b->overthin_from,
        b->overthin_to, b->rke_top_outflow};

    return a->points == b->points && same_doubles(sa, sb, sizeof sa / sizeof sa[0])
           && a->branch == b->branch && a->evaluations == b->evaluations
           && a->panels == b->panels && a->unresolved == b->unresolved;
}

static int same_profile(const ava_profile *a, const ava_profile *b)
{
    size_t n = a->points;

    return same_scalars(a, b)
           && same_doubles(a->z, b->z, n) && same_doubles(a->u, b->u, n)
           && same_doubles(a->shear_rate, b->shear_rate, n)
           && same_doubles(a->rke, b->rke, n)
           && same_doubles(a->stress, b->stress, n)
           && same_doubles(a->normal_stress, b->normal_stress, n)
           && same_doubles(a->mprime, b->mprime, n)
           && memcmp(a->state, b->state, n) == 0;
}

static ava_profile *profiles[2][NMAX];
static ava_profile scalars[NMAX];
static ava_problem problems[NMAX];
static int status[2][NMAX];
static ava_error errs[2][NMAX];
static inputs in;

/* Slots whose status or scalars differ from the serial run's (statuses in
 * status[1], scalars in scalars). */
static int scalar_mismatches(int n)
{
    int i, bad = 0;

    for (i = 0; i < n; i++)
        if (status[1][i] != status[0][i]
            || (status[0][i] == AVA_OK && !same_scalars(profiles[0][i], &scalars[i])))
            bad++;
    return bad;
}

int main(void)
{
    vdls_row rows[16];
    int nrows = vdls_load(rows, 16), i, k, kinds[9] = {0};
    const int thread_counts[] = {1, 2, 4, 7, 0};
    const int n = NMAX;
    volatile int stop = 1;

    if (!CHECK(nrows == 6))
        return check_summary("test_batch");
    for (i = 0; i < n; i++) {
        problems[i] = make(&in, i, rows, nrows);
        profiles[0][i] = ava_profile_alloc(1001);
        profiles[1][i] = ava_profile_alloc(1001);
    }

    /* The reference: ava_solve in a loop. */
    for (i = 0; i < n; i++) {
        status[0][i] = ava_solve(&problems[i], profiles[0][i], &errs[0][i]);
        kinds[status[0][i]]++;
    }
    /* the mix holds successes and the failures it was made for */
    CHECK(kinds[AVA_OK] > n / 2);
    CHECK(kinds[AVA_EINVAL] >= 2 * (n / 16));
    CHECK(kinds[AVA_EMPRIME] >= 1);
    CHECK(kinds[AVA_ENOSTEADY] >= 1);

    for (k = 0; k < (int)(sizeof thread_counts / sizeof thread_counts[0]); k++) {
        int threads = thread_counts[k], bad = 0;

        memset(status[1], 0xff, sizeof status[1]);
        memset(errs[1], 'x', sizeof errs[1]);
        CHECK_STATUS(ava_solve_many(problems, profiles[1], status[1], errs[1],
                                    (size_t)n, threads), AVA_OK, NULL);
        for (i = 0; i < n; i++) {
            int ok = status[1][i] == status[0][i]
                     && errs[1][i].status == errs[0][i].status
                     && strcmp(errs[1][i].message, errs[0][i].message) == 0
                     && (status[0][i] != AVA_OK
                         || same_profile(profiles[0][i], profiles[1][i]));
            if (!ok && bad++ < 5)
                printf("threads = %d, problem %d: status %d (%s) against %d (%s)\n",
                       threads, i, status[1][i], errs[1][i].message,
                       status[0][i], errs[0][i].message);
        }
        CHECK_INT(bad, 0);

        /* only the scalars, each thread in its own work profile */
        memset(scalars, 0x5a, sizeof scalars);
        memset(status[1], 0xff, sizeof status[1]);
        CHECK_STATUS(ava_solve_many_scalars(problems, scalars, status[1],
                                            errs[1], (size_t)n, threads),
                     AVA_OK, NULL);
        for (i = 0; i < n; i++) {
            int ok = status[1][i] == status[0][i]
                     && strcmp(errs[1][i].message, errs[0][i].message) == 0
                     && (status[0][i] != AVA_OK
                         || (same_scalars(profiles[0][i], &scalars[i])
                             && scalars[i].u == NULL && scalars[i].capacity == 0));
            if (!ok && bad++ < 5)
                printf("scalars, threads = %d, problem %d: status %d (%s) against %d (%s)\n",
                       threads, i, status[1][i], errs[1][i].message,
                       status[0][i], errs[0][i].message);
        }
        CHECK_INT(bad, 0);
    }

    /* in the background: the calling thread is free meanwhile */
    {
        ava_batch *b = NULL, *c = NULL;
        ava_profile *mine = ava_profile_alloc(201);
        ava_error e;
        int bad = 0;

        memset(status[1], 0xff, sizeof status[1]);
        CHECK_STATUS(ava_batch_start(&b, problems, profiles[1], NULL, status[1],
                                     errs[1], (size_t)n, 2), AVA_OK, NULL);
        CHECK(b != NULL);
        /* the caller solves something of its own meanwhile */
        CHECK_STATUS(ava_solve(&problems[0], mine, &e), status[0][0], &e);
        CHECK_STATUS(ava_batch_wait(b), AVA_OK, NULL);
        for (i = 0; i < n; i++)
            if (status[1][i] != status[0][i]
                || strcmp(errs[1][i].message, errs[0][i].message) != 0
                || (status[0][i] == AVA_OK
                    && !same_profile(profiles[0][i], profiles[1][i])))
                bad++;
        CHECK_INT(bad, 0);
        CHECK(status[0][0] != AVA_OK || same_profile(profiles[0][0], mine));
        CHECK_STATUS(ava_batch_start(&c, problems, NULL, scalars, status[1],
                                     NULL, (size_t)n, 0), AVA_OK, NULL);
        CHECK_STATUS(ava_batch_wait(c), AVA_OK, NULL);
        CHECK_INT(scalar_mismatches(n), 0);
        CHECK_STATUS(ava_batch_start(&c, problems, NULL, NULL, status[1], NULL,
                                     4, 2), AVA_EINVAL, NULL);
        CHECK(c == NULL);
        CHECK_STATUS(ava_batch_wait(NULL), AVA_OK, NULL);
        ava_profile_free(mine);
    }

    /* the caller's work profiles: the same scalars; one too small refused */
    {
        ava_batch *c = NULL;
        ava_profile *work[3] = {NULL, NULL, NULL};
        int t, T = ava_batch_shares((size_t)n, 3);
        size_t most = 0;

        CHECK_INT(T, 3);
        CHECK_INT(ava_batch_shares(2, 3), 2);
        CHECK_INT(ava_batch_shares(5, -1), -1);
        for (t = 0; t < T; t++) {
            size_t cap = ava_batch_share_points(problems, (size_t)n, 3, t);
            size_t k, want = 2;
            for (k = (size_t)t; k < (size_t)n; k += 3)
                if (problems[k].points > want) want = problems[k].points;
            CHECK(cap == want);
            most = cap > most ? cap : most;
            work[t] = ava_profile_alloc(cap);
        }
        CHECK(ava_batch_share_points(problems, (size_t)n, 3, 3) == 0);
        memset(status[1], 0xff, sizeof status[1]);
        CHECK_STATUS(ava_batch_start_work(&c, problems, scalars, work, status[1],
                                          NULL, (size_t)n, 3), AVA_OK, NULL);
        CHECK_STATUS(ava_batch_wait(c), AVA_OK, NULL);
        CHECK_INT(scalar_mismatches(n), 0);
        /* the largest work profile one point too small */
        for (t = 0; t < T; t++)
            if (ava_batch_share_points(problems, (size_t)n, 3, t) == most) break;
        ava_profile_free(work[t]);
        work[t] = ava_profile_alloc(most - 1);
        CHECK_STATUS(ava_batch_start_work(&c, problems, scalars, work, status[1],
                                          NULL, (size_t)n, 3), AVA_EINVAL, NULL);
        CHECK(c == NULL);
        CHECK_STATUS(ava_batch_start_work(&c, problems, scalars, NULL, status[1],
                                          NULL, (size_t)n, 3), AVA_EINVAL, NULL);
        for (t = 0; t < T; t++) ava_profile_free(work[t]);
    }

    /* errs may be NULL; fewer problems than threads */
    CHECK_STATUS(ava_solve_many(problems, profiles[1], status[1], NULL, 3, 8),
                 AVA_OK, NULL);
    for (i = 0; i < 3; i++) {
        CHECK_INT(status[1][i], status[0][i]);
        CHECK(status[0][i] != AVA_OK || same_profile(profiles[0][i], profiles[1][i]));
    }

    /* argument checks: nothing is written */
    status[1][0] = 12345;
    CHECK_STATUS(ava_solve_many(problems, profiles[1], status[1], errs[1], 4, -1),
                 AVA_EINVAL, NULL);
    CHECK_STATUS(ava_solve_many(NULL, profiles[1], status[1], errs[1], 4, 2),
                 AVA_EINVAL, NULL);
    CHECK_STATUS(ava_solve_many(problems, NULL, status[1], errs[1], 4, 2),
                 AVA_EINVAL, NULL);
    CHECK_STATUS(ava_solve_many(problems, profiles[1], NULL, errs[1], 4, 2),
                 AVA_EINVAL, NULL);
    CHECK_INT(status[1][0], 12345);
    CHECK_STATUS(ava_solve_many(NULL, NULL, NULL, NULL, 0, 2), AVA_OK, NULL);
    CHECK_STATUS(ava_solve_many_scalars(problems, NULL, status[1], NULL, 4, 2),
                 AVA_EINVAL, NULL);
    CHECK_STATUS(ava_solve_many_scalars(problems, scalars, status[1], NULL, 4, -3),
                 AVA_EINVAL, NULL);
    CHECK_INT(ava_batch_threads(-1), -1);
    CHECK_INT(ava_batch_threads(3), 3);
    CHECK(ava_batch_threads(0) >= 1);
    CHECK_INT(ava_batch_threads(100000), AVA_BATCH_MAX_THREADS);

    /* a raised interrupt flag: nothing starts, every slot says so */
    for (i = 0; i < n; i++)
        problems[i].interrupt = &stop;
    CHECK_STATUS(ava_solve_many(problems, profiles[1], status[1], errs[1],
                                (size_t)n, 2), AVA_EINTR, NULL);
    for (i = 0; i < n; i++) {
        if (!CHECK_INT(status[1][i], AVA_EINTR))
            break;
        if (!CHECK_MSG_CONTAINS(errs[1][i].message, "interrupted"))
            break;
    }
    CHECK_STATUS(ava_solve_many_scalars(problems, scalars, status[1], errs[1],
                                        (size_t)n, 4), AVA_EINTR, NULL);
    CHECK_INT(status[1][n - 1], AVA_EINTR);

    for (i = 0; i < n; i++) {
        ava_profile_free(profiles[0][i]);
        ava_profile_free(profiles[1][i]);
    }
    return check_summary("test_batch");
}
