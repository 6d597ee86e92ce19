/* avashear: many steady profiles at once, on several threads.
 *
 * ava_solve_many solves independent problems (a parameter sweep) with
 * POSIX threads.  The engine keeps no mutable state outside its arguments,
 * so a problem's profile does not depend on the thread that solved it nor
 * on how many threads there were: the results are bit for bit those of
 * ava_solve called in a loop, in the same slots. */
#ifndef AVASHEAR_BATCH_H
#define AVASHEAR_BATCH_H

#include "avashear/profile.h"

/* Most threads ava_solve_many starts for one call. */
#define AVA_BATCH_MAX_THREADS 256

/* Solves problems[i] into out[i] for every i < count, exactly as
 * ava_solve(&problems[i], out[i], &errs[i]) does, and stores that call's
 * status in status[i].  errs may be NULL (no messages wanted).
 *
 * threads: 1 solves in the calling thread only; N > 1 uses N threads (the
 * calling thread and N - 1 new ones; at most count and
 * AVA_BATCH_MAX_THREADS); 0 means one per online processor
 * (ava_batch_threads(0)).  Thread t of T solves problems t, t + T,
 * t + 2T, ...: each thread owns its slots of out, status and errs, and
 * nothing else is written.  A thread that cannot be created costs only
 * speed: the calling thread solves its share afterwards.
 *
 * The out[i] must be distinct profiles of capacity >= problems[i].points.
 * Problems are only read; those that share a rheology, an R assumption or
 * an interrupt flag may run at the same time, so callbacks (ava_custom_type,
 * ava_rke_callback_type) must be safe to call from several threads at once.
 *
 * Interruption: a problem whose interrupt flag is non-zero when its turn
 * comes is not started (status AVA_EINTR, "solve: interrupted before it
 * started"); one that is running stops as ava_solve does.  The threads
 * block every signal, so a host's handlers (Ctrl-C, CPU limits) run in the
 * host's own thread, as without them.
 *
 * Returns AVA_OK when every problem has run (each status says how),
 * AVA_EINTR when some problem stopped or did not start because of its
 * interrupt flag, AVA_EINVAL for NULL arrays with count > 0 or threads < 0,
 * and AVA_ENOMEM if its bookkeeping (a few kB) cannot be allocated (for
 * these two nothing is solved and status is not written). */
int ava_solve_many(const ava_problem *problems, ava_profile *const *out,
                   int *status, ava_error *errs, size_t count, int threads);

/* ava_solve_many for sweeps that keep only the scalar results: each
 * thread solves its problems one after the other in one work profile of
 * its own (allocated here, of the largest capacity its problems need, and
 * freed before returning), and scalars[i] receives problem i's profile
 * without its arrays: every scalar (points, mean_velocity ... unresolved)
 * as ava_solve left it, bit for bit, the array pointers NULL and capacity
 * 0.  Same threads, interruption and statuses as ava_solve_many; returns
 * AVA_ENOMEM (status not written) if a work profile cannot be allocated. */
int ava_solve_many_scalars(const ava_problem *problems, ava_profile *scalars,
                           int *status, ava_error *errs, size_t count,
                           int threads);

/* The same, in the background: ava_batch_start starts `threads` threads of
 * its own (0: one per online processor) on the problems and returns at
 * once, so that the calling thread can prepare the next batch meanwhile;
 * ava_batch_wait waits for them, frees the batch and returns what
 * ava_solve_many (out given) or ava_solve_many_scalars (out NULL, scalars
 * given) would have.  Until then nothing passed may change or be freed,
 * and status, errs and the results may not be read.  A thread that
 * cannot be created leaves its share to ava_batch_wait, which solves it in
 * the calling thread.  Every started batch must be waited for.  Returns
 * AVA_OK (*batch set), AVA_EINVAL (bad arguments) or AVA_ENOMEM (*batch
 * NULL, nothing started). */
typedef struct ava_batch ava_batch;
int ava_batch_start(ava_batch **batch, const ava_problem *problems,
                    ava_profile *const *out, ava_profile *scalars, int *status,
                    ava_error *errs, size_t count, int threads);
int ava_batch_wait(ava_batch *batch);   /* NULL is allowed */
/* ava_batch_start for the scalars only, in work profiles the caller owns
 * (a host that counts its memory, e.g. a sandbox's allocator, gives them):
 * work[t] serves thread t, t < ava_batch_shares(count, threads), and must
 * have a capacity of at least ava_batch_share_points(problems, count,
 * threads, t).  Nothing is allocated but the batch's bookkeeping; the
 * work profiles may not be used or freed until ava_batch_wait returns.
 * AVA_EINVAL if a work profile is missing or too small. */
int ava_batch_start_work(ava_batch **batch, const ava_problem *problems,
                         ava_profile *scalars, ava_profile *const *work,
                         int *status, ava_error *errs, size_t count,
                         int threads);
/* The threads a batch of count problems runs on for `threads` (thread t
 * solves problems t, t + T, t + 2T, ...): ava_batch_threads(threads) but
 * at most count; -1 for threads < 0. */
int ava_batch_shares(size_t count, int threads);
/* The largest points (at least 2) among thread t's problems: the capacity
 * its work profile needs; 0 if t is not one of the threads. */
size_t ava_batch_share_points(const ava_problem *problems, size_t count,
                              int threads, int t);

/* The threads ava_solve_many would use for `threads` (before the limit by
 * count): threads itself if > 0, for 0 the online processors
 * (sysconf(_SC_NPROCESSORS_ONLN), at least 1), both capped at
 * AVA_BATCH_MAX_THREADS; -1 for threads < 0. */
int ava_batch_threads(int threads);

#endif
