/* avashear engine: many steady profiles on several threads (ava_solve_many). */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "internal.h"
#include "avashear/batch.h"

/* One thread's share: the slots first, first + step, ... below count.  The
 * arrays are the caller's; a share writes only its own slots and, when
 * only the scalars are kept, its own work profile. */
typedef struct share {
    const ava_problem *problems;
    ava_profile *const *out;  /* the profiles, or NULL: */
    ava_profile *scalars;     /* the scalars only, solved in work */
    ava_profile *work;
    int *status;
    ava_error *errs;
    size_t count, first, step;
} share;

struct ava_batch {
    size_t threads;
    int own_work;             /* the work profiles are the batch's own */
    share w[AVA_BATCH_MAX_THREADS];
    pthread_t tid[AVA_BATCH_MAX_THREADS];
    int started[AVA_BATCH_MAX_THREADS];
};

static void solve_share(const share *w)
{
    for (size_t i = w->first; i < w->count; i += w->step) {
        const ava_problem *pb = &w->problems[i];
        ava_error *e = w->errs ? &w->errs[i] : NULL;

        if (pb->interrupt && *pb->interrupt) {
            w->status[i] = ava_error_set(e, AVA_EINTR, "solve: interrupted before it started");
            if (!w->out) memset(&w->scalars[i], 0, sizeof w->scalars[i]);   /* NULL arrays, capacity 0 */
        } else if (w->out) {
            w->status[i] = ava_solve(pb, w->out[i], e);
        } else {
            ava_profile *s = &w->scalars[i];
            w->status[i] = ava_solve(pb, w->work, e);
            *s = *w->work;
            s->capacity = 0;
            s->z = s->u = s->shear_rate = s->rke = s->stress = NULL;
            s->normal_stress = s->mprime = NULL;
            s->state = NULL;
        }
    }
}

static void *worker(void *arg)
{
    solve_share(arg);
    return NULL;
}

int ava_batch_threads(int threads)
{
    long n = threads;

    if (threads < 0) return -1;
    if (threads == 0) {
        n = sysconf(_SC_NPROCESSORS_ONLN);
        if (n < 1) n = 1;
    }
    return n > AVA_BATCH_MAX_THREADS ? AVA_BATCH_MAX_THREADS : (int)n;
}

int ava_batch_shares(size_t count, int threads)
{
    int T = ava_batch_threads(threads);

    if (T < 0) return -1;
    return (size_t)T > count ? (int)count : T;
}

size_t ava_batch_share_points(const ava_problem *problems, size_t count,
                              int threads, int t)
{
    int T = ava_batch_shares(count, threads);
    size_t capacity = 2;

    if (!problems || t < 0 || t >= T) return 0;
    for (size_t i = (size_t)t; i < count; i += (size_t)T)
        if (problems[i].points > capacity) capacity = problems[i].points;
    return capacity;
}

/* Frees the batch's own work profiles and the batch. */
static void batch_free(ava_batch *b)
{
    if (b->own_work)
        for (size_t t = 0; t < b->threads; t++) ava_profile_free(b->w[t].work);
    free(b);
}

/* Divides the problems into shares; with out NULL, one work profile per
 * share of the largest capacity its problems need: work[t] if work is
 * given, otherwise allocated here. */
static int batch_new(ava_batch **batch, const ava_problem *problems,
                     ava_profile *const *out, ava_profile *scalars,
                     ava_profile *const *work, int *status, ava_error *errs,
                     size_t count, int threads)
{
    ava_batch *b;

    *batch = NULL;
    if (threads < 0 || (count > 0 && (!problems || !status || (!out && !scalars))))
        return AVA_EINVAL;
    if (!(b = calloc(1, sizeof *b))) return AVA_ENOMEM;
    b->threads = (size_t)ava_batch_shares(count, threads);
    b->own_work = !out && !work;
    for (size_t t = 0; t < b->threads; t++) {
        b->w[t] = (share){ problems, out, out ? NULL : scalars, NULL, status, errs,
                           count, t, b->threads };
        if (!out) {
            size_t capacity = ava_batch_share_points(problems, count, threads, (int)t);
            if (work) {
                if (!work[t] || work[t]->capacity < capacity) {
                    free(b);
                    return AVA_EINVAL;
                }
                b->w[t].work = work[t];
            } else if (!(b->w[t].work = ava_profile_alloc(capacity))) {
                batch_free(b);
                return AVA_ENOMEM;
            }
        }
    }
    *batch = b;
    return AVA_OK;
}

/* Starts the threads of shares first.. (a share whose thread cannot be
 * created is left to ava_batch_wait).  The workers block every signal
 * (they inherit the mask they are created with), so that a host's
 * handlers (Ctrl-C, CPU limits) run in its own thread, as without them. */
static void batch_launch(ava_batch *b, size_t first)
{
    sigset_t all, old;
    int masked;
    /* 1 MiB of stack each (the solver's frames need a few tens of kB): the
     * default 8 MiB would count against a sandbox's data limit. */
    pthread_attr_t attr;
    int have_attr = pthread_attr_init(&attr) == 0;
    if (have_attr && pthread_attr_setstacksize(&attr, (size_t)1 << 20) != 0) {
        pthread_attr_destroy(&attr);
        have_attr = 0;
    }

    sigfillset(&all);
    masked = pthread_sigmask(SIG_SETMASK, &all, &old) == 0;
    for (size_t t = first; t < b->threads; t++)
        b->started[t] = pthread_create(&b->tid[t], have_attr ? &attr : NULL, worker, &b->w[t]) == 0;
    if (masked) pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (have_attr) pthread_attr_destroy(&attr);
}

int ava_batch_start(ava_batch **batch, const ava_problem *problems,
                    ava_profile *const *out, ava_profile *scalars, int *status,
                    ava_error *errs, size_t count, int threads)
{
    int st = batch_new(batch, problems, out, scalars, NULL, status, errs, count, threads);

    if (st == AVA_OK) batch_launch(*batch, 0);
    return st;
}

int ava_batch_start_work(ava_batch **batch, const ava_problem *problems,
                         ava_profile *scalars, ava_profile *const *work,
                         int *status, ava_error *errs, size_t count, int threads)
{
    int st;

    if (count > 0 && (!scalars || !work)) {
        *batch = NULL;
        return AVA_EINVAL;
    }
    st = batch_new(batch, problems, NULL, scalars, work, status, errs, count, threads);
    if (st == AVA_OK) batch_launch(*batch, 0);
    return st;
}

int ava_batch_wait(ava_batch *b)
{
    int st = AVA_OK;

    if (!b) return AVA_OK;
    for (size_t t = 0; t < b->threads; t++) {
        if (b->started[t]) pthread_join(b->tid[t], NULL);
        else solve_share(&b->w[t]);       /* no thread: the caller does it */
    }
    for (size_t i = 0; b->threads > 0 && i < b->w[0].count; i++)
        if (b->w[0].status[i] == AVA_EINTR) st = AVA_EINTR;
    batch_free(b);
    return st;
}

/* Synchronous: the calling thread takes share 0 itself. */
static int batch_run(const ava_problem *problems, ava_profile *const *out,
                     ava_profile *scalars, int *status, ava_error *errs,
                     size_t count, int threads)
{
    ava_batch *b;
    int st = batch_new(&b, problems, out, scalars, NULL, status, errs, count, threads);

    if (st != AVA_OK) return st;
    batch_launch(b, 1);
    b->started[0] = 0;                    /* share 0: here, in ava_batch_wait */
    return ava_batch_wait(b);
}

int ava_solve_many(const ava_problem *problems, ava_profile *const *out,
                   int *status, ava_error *errs, size_t count, int threads)
{
    if (count > 0 && !out) return AVA_EINVAL;
    return batch_run(problems, out, NULL, status, errs, count, threads);
}

int ava_solve_many_scalars(const ava_problem *problems, ava_profile *scalars,
                           int *status, ava_error *errs, size_t count,
                           int threads)
{
    if (count > 0 && !scalars) return AVA_EINVAL;
    return batch_run(problems, NULL, scalars, status, errs, count, threads);
}
