/* avashear: the C half of ava.sweep's problem form (avashear/sweep.lua):
 * problems read on the Lua thread, solved in batches (on several threads,
 * in the background, by ava_batch_start when asked), their results written
 * into the rows in grid order. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "l_util.h"

static const char L_PROBLEM[] = "avashear.Problem";

/* An unsolved problem; its user values are its slope, rheology and R
 * objects (which its pb points into, and which the profile will keep). */
typedef struct l_pending {
    ava_problem pb;
} l_pending;

/* core._problem(t): the options t of ava.solve, checked and read as
 * ava.solve does (same messages), as an unsolved problem; and the option
 * that is a Lua callback ("rheology", "rke") or nil. */
static int l_problem_new(lua_State *L)
{
    l_problem lp;
    l_pending *o;
    const char *cb;
    int k;

    l_problem_read(L, 1, "solve", &lp);
    o = lua_newuserdatauv(L, sizeof *o, 3);
    o->pb = lp.pb;
    l_setmetatable(L, L_PROBLEM);
    for (k = 0; k < 3; k++)
        if (lp.obj[k]) {
            lua_pushvalue(L, lp.obj[k]);
            lua_setiuservalue(L, -2, k + 1);
        }
    if ((cb = l_problem_callback(&o->pb)) != NULL)
        lua_pushstring(L, cb);
    else
        lua_pushnil(L);
    return 2;
}

/* core._cores(): the online processors, what threads = 0 or "all" uses. */
static int l_cores(lua_State *L)
{
    lua_pushinteger(L, ava_batch_threads(0));
    return 1;
}

/* core._wallclock(): seconds of a monotonic clock, for timing parallel
 * sweeps (os.clock is the CPU time of every thread together). */
static int l_wallclock(lua_State *L)
{
    struct timespec t;

    clock_gettime(CLOCK_MONOTONIC, &t);
    lua_pushnumber(L, (lua_Number)t.tv_sec + 1e-9 * (lua_Number)t.tv_nsec);
    return 1;
}

/* ---- a batch -------------------------------------------------------------- */

#define L_MAXKEYS 64
#define L_MAXBATCH 1024         /* problems in one call of core._batch_start */
#define L_MAXBATCH_TEXT "1024"

/* The arguments of core._solve_rows, by stack slot. */
typedef struct l_batch {
    int items, rows, out, keys;
    lua_Integer first;        /* index in out of rows[1] */
    int keep, record;
    int codes[L_MAXKEYS], ncodes;
} l_batch;

/* Pushes the objects of the problem at item and fills lp's slots. */
static void l_batch_problem(lua_State *L, int item, l_problem *lp)
{
    const l_pending *o = l_checkudata(L, item, L_PROBLEM);
    int k;

    lp->pb = o->pb;
    lp->pb.interrupt = l_interrupt(L);
    lp->guard = 0;
    lp->errslot[0] = lp->errslot[1] = 0;
    for (k = 0; k < 3; k++)
        lp->obj[k] = lua_getiuservalue(L, item, k + 1) != LUA_TNIL
                     ? lua_gettop(L) : 0;
}

/* After branch 0 (status st): the other branches of a self-consistent R,
 * as ava.solve computes them; prof is branch 0's profile (0: not kept). */
static int l_batch_branches(lua_State *L, int st, int prof, l_problem *lp,
                            ava_error *err)
{
    int count = 1;

    if (st != AVA_OK || lp->pb.rke.type == NULL
        || lp->pb.rke.type->branches == NULL)
        return st;
    if ((st = ava_branch_count(&lp->pb, &count, err)) != AVA_OK)
        return st;
    if (count < 1)
        return ava_error_set(err, AVA_ENOSTEADY, "%s",
                             ava_strerror(AVA_ENOSTEADY));
    return l_profile_branches(L, prof, &lp->pb, lp->obj, count, err);
}

/* Completes the row on top of the stack (its parameters set) with item
 * j's outcome and puts it in place: 0 to go on, or 1 with the message
 * that stops the batch pushed.  st -1: the row is finished already. */
static int l_batch_place(lua_State *L, const l_batch *b, int j, int st,
                         const ava_error *err, const ava_profile *p, int prof,
                         const char *detail, const char **kind)
{
    if (st == AVA_OK) {
        l_profile_copy(L, p, -1, b->keys, b->codes, b->ncodes);
        if (prof) {
            lua_pushvalue(L, prof);
            lua_setfield(L, -2, "profile");
        }
    } else if (st != -1) {
        int how = l_failure_message(L, "ava.solve", "solve", err, detail);

        if (how == L_FAIL_INTERRUPT || (how == L_FAIL_RAISE && !b->record)) {
            lua_remove(L, -2);
            *kind = how == L_FAIL_INTERRUPT ? "interrupted" : "error";
            return 1;
        }
        lua_setfield(L, -2, "error");
    }
    lua_rawseti(L, b->out, b->first + j - 1);
    return 0;
}

/* l_batch_place for the row made from the grid point rows[j] (st -1:
 * rows[j] is the finished row). */
static int l_batch_row(lua_State *L, const l_batch *b, int j, int st,
                       const ava_error *err, const ava_profile *p, int prof,
                       const char *detail, const char **kind)
{
    lua_rawgeti(L, b->rows, j);
    if (st != -1) {
        if (!lua_istable(L, -1))
            luaL_error(L, "ava.sweep: the grid point of row %d is not a table", j);
        l_row_new(L, -1, b->ncodes + 1);
        lua_remove(L, -2);
    }
    return l_batch_place(L, b, j, st, err, p, prof, detail, kind);
}

/* Returns j, the message and its kind. */
static int l_batch_stop(lua_State *L, int j, const char *kind)
{
    lua_pushinteger(L, j);
    lua_insert(L, -2);
    lua_pushstring(L, kind);
    return 3;
}

/* Bytes of a scratch profile for `points` (the struct, then its arrays,
 * rounded to doubles). */
static size_t l_scratch_bytes(lua_State *L, size_t points)
{
    size_t capacity = points < 2 ? 2 : points;

    if (capacity > (SIZE_MAX / 2048 - sizeof(ava_profile)) / 64)
        luaL_error(L, "ava.solve: not enough memory for %I points",
                   (lua_Integer)points);
    return sizeof(ava_profile) + (l_profile_bytes(capacity) + 7) / 8 * 8;
}

/* The work profiles of the threads of a batch of the problems pbs[0 .. n)
 * on `threads` threads that keeps only the scalars, in one userdata
 * pushed (so that the collector and a sandbox's cap count them); returns
 * the array of their pointers, in it, for ava_batch_start_work. */
static ava_profile **l_work_profiles(lua_State *L, const ava_problem *pbs,
                                     size_t n, int threads)
{
    int T = ava_batch_shares(n, threads), t;
    size_t head = ((size_t)(T > 0 ? T : 1) * sizeof(ava_profile *) + 7) / 8 * 8;
    size_t bytes = head;
    ava_profile **work;
    char *mem;

    for (t = 0; t < T; t++)
        bytes += l_scratch_bytes(L, ava_batch_share_points(pbs, n, threads, t));
    mem = lua_newuserdatauv(L, bytes, 0);
    work = (ava_profile **)(void *)mem;
    for (t = 0, bytes = head; t < T; t++) {
        size_t capacity = ava_batch_share_points(pbs, n, threads, t);
        ava_profile *p = (ava_profile *)(void *)(mem + bytes);

        l_profile_place(p, p + 1, capacity);
        work[t] = p;
        bytes += l_scratch_bytes(L, capacity);
    }
    return work;
}

/* Starts solving pbs[0 .. n) on threads > 1 in the background: into the
 * profiles outs if keep, otherwise into the scalars, in work profiles
 * that replace the value on top of the stack (the job anchors it there).
 * Raises the error of a batch that cannot start (most: the largest
 * points, for the message). */
static void l_start(lua_State *L, ava_batch **batch, const ava_problem *pbs,
                    ava_profile *const *outs, ava_profile *scalars,
                    int *status, size_t n, int threads, int keep, size_t most)
{
    int st;

    if (keep)
        st = ava_batch_start(batch, pbs, outs, scalars, status, NULL, n,
                             threads);
    else {
        ava_profile **work = l_work_profiles(L, pbs, n, threads);

        lua_replace(L, -2);
        st = ava_batch_start_work(batch, pbs, scalars, work, status, NULL, n,
                                  threads);
    }
    if (st == AVA_ENOMEM)
        luaL_error(L, "ava.solve: not enough memory for %I points",
                   (lua_Integer)most);
    if (st != AVA_OK)
        luaL_error(L, "ava.sweep: %s", ava_strerror(st));
}

/* The scratch profile of the serial batches is kept between calls (in the
 * registry under this key's address) up to this size; a call takes it out
 * while it works, so that a batch inside a callback gets its own. */
static const char l_scratch_key[] = "avashear.scratch";
#define L_SCRATCH_KEEP (64u << 10)

/* A profile of the given capacity in scratch memory: the userdata at slot
 * scratch, replaced by a larger one when needed. */
static ava_profile *l_scratch(lua_State *L, int scratch, size_t capacity)
{
    ava_profile *p = lua_touserdata(L, scratch);

    if (p == NULL || p->capacity < capacity) {
        p = lua_newuserdatauv(L, l_scratch_bytes(L, capacity), 0);
        lua_replace(L, scratch);
        l_profile_place(p, p + 1, capacity);
    }
    return p;
}

/* Every problem on the Lua thread, one after the other; Lua callbacks are
 * bound as ava.solve binds them. */
static int l_batch_serial(lua_State *L, const l_batch *b, int m)
{
    int j, scratch;

    lua_rawgetp(L, LUA_REGISTRYINDEX, l_scratch_key);
    scratch = lua_gettop(L);
    lua_pushnil(L);
    lua_rawsetp(L, LUA_REGISTRYINDEX, l_scratch_key);
    for (j = 1; j <= m; j++) {
        int top = lua_gettop(L), item = top + 1, prof = 0, st, i;
        const char *detail = NULL, *kind;
        l_problem lp;
        ava_profile *p;
        ava_error err;

        if (lua_rawgeti(L, b->items, j) != LUA_TUSERDATA) {
            l_batch_row(L, b, j, -1, NULL, NULL, 0, NULL, &kind);
            lua_settop(L, top);
            continue;
        }
        l_checkudata(L, item, L_PROBLEM);
        l_batch_problem(L, item, &lp);
        l_problem_bind(L, &lp);
        if (b->keep) {
            p = l_profile_new(L, &lp.pb, lp.obj[0], lp.obj[1], lp.obj[2],
                              "ava.solve");
            prof = lua_gettop(L);
        } else
            p = l_scratch(L, scratch, lp.pb.points < 2 ? 2 : lp.pb.points);
        st = ava_solve(&lp.pb, p, &err);
        st = l_batch_branches(L, st, prof, &lp, &err);
        for (i = 0; i < 2 && detail == NULL; i++)
            if (lp.errslot[i] != 0)
                detail = lua_tostring(L, lp.errslot[i]);
        if (l_batch_row(L, b, j, st, &err, p, prof, detail, &kind)) {
            lua_replace(L, item);       /* keep the message, close the guard */
            lua_settop(L, item);
            return l_batch_stop(L, j, kind);
        }
        lua_settop(L, top);
    }
    if (lua_touserdata(L, scratch) != NULL
        && lua_rawlen(L, scratch) <= L_SCRATCH_KEEP) {
        lua_pushvalue(L, scratch);
        lua_rawsetp(L, LUA_REGISTRYINDEX, l_scratch_key);
    }
    return 0;
}

/* ---- batches on several threads ----------------------------------------
 * core._batch_start reads the problems and starts them in the background
 * (ava_batch_start), so that the Lua thread can build the next batch
 * meanwhile; core._batch_rows waits and writes the rows.  The job anchors
 * what the threads read and write (its user values: the problems, the
 * work arrays, the profiles) and waits for them when it is closed or
 * collected, so no thread outlives what it uses. */

static const char L_JOB[] = "avashear.Batch";

typedef struct l_job {
    ava_batch *batch;         /* NULL once waited for */
    int m, threads, keep;
    ava_problem *pbs;         /* these point into user value 2 */
    ava_profile **outs, *scalars;
    int *status, *slot;       /* slot[j]: item j's problem index, -1 none */
} l_job;

enum { L_JOB_ITEMS = 1, L_JOB_WORK, L_JOB_PROFILES };

/* Bytes of work arrays a job of m problems needs. */
#define L_JOB_BYTES(m) ((size_t)(m) * (sizeof(ava_problem) + sizeof(ava_profile) \
                                        + sizeof(ava_profile *) + 2 * sizeof(int)))

/* The work arrays of the last finished job are kept (in the registry under
 * this key's address) for the next one: a sweep would otherwise allocate
 * and free a few hundred kB per batch, which costs page faults and
 * collector steps on the Lua thread while the other threads wait. */
static const char l_work_key[] = "avashear.batchwork";

/* Pushes a userdata of at least `bytes` for a job's work arrays: the one
 * kept under key if large enough (taken out while in use), or a new one;
 * returns its memory. */
static char *l_work_take(lua_State *L, const char *key, size_t bytes)
{
    if (lua_rawgetp(L, LUA_REGISTRYINDEX, key) != LUA_TUSERDATA
        || lua_rawlen(L, -1) < bytes) {
        lua_pop(L, 1);
        lua_newuserdatauv(L, bytes, 0);
    } else {
        lua_pushnil(L);
        lua_rawsetp(L, LUA_REGISTRYINDEX, key);
    }
    return lua_touserdata(L, -1);
}

/* A finished job gives its work arrays (user value uv of the job at
 * slot job) back for the next one, and forgets them. */
static void l_work_give(lua_State *L, int job, int uv, const char *key)
{
    if (lua_getiuservalue(L, job, uv) == LUA_TUSERDATA && lua_rawlen(L, -1) > 0)
        lua_rawsetp(L, LUA_REGISTRYINDEX, key);
    else
        lua_pop(L, 1);
    lua_pushnil(L);
    lua_setiuservalue(L, job, uv);
}

/* Waits for a job's batch, once (its __gc and __close). */
static void l_wait(ava_batch **batch)
{
    if (*batch != NULL) {
        ava_batch_wait(*batch);
        *batch = NULL;
    }
}

static int l_job_wait(lua_State *L)
{
    l_wait(&((l_job *)l_checkudata(L, 1, L_JOB))->batch);
    return 0;
}

/* core._batch_start(items, threads, keep): the problems of items (false
 * entries are skipped) solving on `threads` threads, as a job.  Lua
 * callbacks cannot run off the Lua thread: such a problem is refused. */
static int l_batch_start(lua_State *L)
{
    lua_Integer threads = luaL_checkinteger(L, 2);
    int keep = lua_toboolean(L, 3), m, n = 0, j, profs;
    size_t most = 2;
    l_job *job;
    char *mem;

    luaL_checktype(L, 1, LUA_TTABLE);
    luaL_argcheck(L, threads >= 1 && threads <= AVA_BATCH_MAX_THREADS, 2,
                  "threads out of range");
    luaL_argcheck(L, lua_rawlen(L, 1) <= L_MAXBATCH, 1,
                  "more than " L_MAXBATCH_TEXT " problems");
    m = (int)lua_rawlen(L, 1);
    lua_settop(L, 3);
    job = lua_newuserdatauv(L, sizeof *job, 3);
    memset(job, 0, sizeof *job);
    l_setmetatable(L, L_JOB);
    job->m = m;
    job->threads = (int)threads;
    job->keep = keep;
    /* The job's own copy of the problems (slot 5): the threads read their
     * objects, which the caller's table could drop while they run. */
    lua_createtable(L, m, 0);
    lua_pushvalue(L, 5);
    lua_setiuservalue(L, 4, L_JOB_ITEMS);
    /* In the Lua heap (the collector and a sandbox's cap see them), in
     * order of alignment: problems, scalars, profile pointers, statuses,
     * slots; the last job's if it is large enough (taken out while in
     * use).  No messages: the threads solve without, and the few problems
     * that fail are solved again on the Lua thread for theirs. */
    mem = l_work_take(L, l_work_key, L_JOB_BYTES(m ? m : 1));
    lua_setiuservalue(L, 4, L_JOB_WORK);
    job->pbs = (ava_problem *)mem;
    job->scalars = (ava_profile *)(job->pbs + m);
    job->outs = (ava_profile **)(job->scalars + m);
    job->status = (int *)(job->outs + m);
    job->slot = job->status + m;
    lua_createtable(L, keep ? m : 0, 0);
    profs = lua_gettop(L);
    for (j = 1; j <= m; j++) {
        job->slot[j - 1] = -1;
        if (lua_rawgeti(L, 1, j) == LUA_TUSERDATA) {
            const l_pending *o = l_checkudata(L, -1, L_PROBLEM);
            const char *cb = l_problem_callback(&o->pb);

            if (cb != NULL)
                return luaL_error(L, "ava.sweep: threads = %d cannot run a "
                                  "problem whose %s is a Lua function",
                                  (int)threads, cb);
            lua_pushvalue(L, -1);
            lua_rawseti(L, 5, j);
            job->pbs[n] = o->pb;
            job->pbs[n].interrupt = l_interrupt(L);
            if (o->pb.points > most)
                most = o->pb.points;
            if (keep) {
                l_problem lp;
                int item = lua_gettop(L);

                l_batch_problem(L, item, &lp);
                job->outs[n] = l_profile_new(L, &lp.pb, lp.obj[0], lp.obj[1],
                                             lp.obj[2], "ava.solve");
                lua_rawseti(L, profs, j);
                lua_settop(L, item);
            } else
                job->outs[n] = &job->scalars[n];
            job->slot[j - 1] = n++;
        }
        lua_pop(L, 1);
    }
    l_start(L, &job->batch, job->pbs, job->outs, job->scalars, job->status,
            (size_t)n, (int)threads, keep, most);
    lua_setiuservalue(L, 4, L_JOB_PROFILES);
    lua_settop(L, 4);
    return 1;
}

/* core._batch_rows(job, rows, out, first, keys, record): waits for the job
 * and makes its rows as core._solve_rows does (rows[j]: the grid point of
 * item j, or the finished row of a false item); the same results. */
static int l_batch_rows(lua_State *L)
{
    l_job *job = l_checkudata(L, 1, L_JOB);
    l_batch b;
    int j, st;

    luaL_checktype(L, 2, LUA_TTABLE);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 5, LUA_TTABLE);
    b.items = 7;
    b.rows = 2;
    b.out = 3;
    b.first = luaL_checkinteger(L, 4);
    b.keys = 5;
    b.keep = job->keep;
    b.record = lua_toboolean(L, 6);
    b.ncodes = l_profile_codes(L, b.keys, b.codes, L_MAXKEYS);
    lua_settop(L, 6);
    lua_getiuservalue(L, 1, L_JOB_ITEMS);        /* slot 7 */
    lua_getiuservalue(L, 1, L_JOB_PROFILES);     /* slot 8 */
    l_wait(&job->batch);
    lua_pushnil(L);                             /* slot 9: a scratch profile */
    for (j = 1; j <= job->m; j++) {
        int top = lua_gettop(L), k = job->slot[j - 1], prof = 0;
        const char *kind;
        l_problem lp;
        ava_error err;

        if (k < 0) {
            l_batch_row(L, &b, j, -1, NULL, NULL, 0, NULL, &kind);
            continue;
        }
        st = job->status[k];
        ava_error_clear(&err);
        if (st != AVA_OK && st != AVA_EINTR) {
            /* the message: the same solve again, here (it is deterministic) */
            ava_profile *p = l_scratch(L, 9, job->pbs[k].points < 2 ? 2
                                                  : job->pbs[k].points);
            if (ava_solve(&job->pbs[k], p, &err) != st)
                ava_error_set(&err, st, "%s", ava_strerror(st));
        }
        if (st == AVA_OK && job->keep) {
            lua_rawgeti(L, 8, j);
            prof = lua_gettop(L);
        }
        if (st == AVA_OK && job->pbs[k].rke.type != NULL
            && job->pbs[k].rke.type->branches != NULL) {
            lua_rawgeti(L, b.items, j);
            l_batch_problem(L, lua_gettop(L), &lp);
            st = l_batch_branches(L, st, prof, &lp, &err);
        }
        if (st == AVA_EINTR)
            ava_error_set(&err, st, "interrupted");
        if (l_batch_row(L, &b, j, st, &err, job->outs[k], prof, NULL, &kind))
            return l_batch_stop(L, j, kind);
        lua_settop(L, top);
    }
    /* done: its work arrays serve the next job */
    job->m = 0;
    l_work_give(L, 1, L_JOB_WORK, l_work_key);
    return 0;
}

/* core._solve_rows(items, rows, out, first, keep, keys, record): items[j]
 * is an unsolved problem (core._problem), and rows[j] its grid point, or
 * items[j] is false and rows[j] a finished row.  Solves the problems on
 * the Lua thread (binding Lua callbacks) and for each j in order makes the
 * row: the grid
 * point's pairs, then the scalar results named in keys (and .profile if
 * keep) or .error (an honest failure, or with record any failure), and
 * sets out[first + j - 1] to it.  Returns nothing when
 * every row is in place; otherwise j, message, kind for the row that stops
 * the batch ("interrupted", or "error" for a failure ava.solve raises),
 * with the rows before it in place. */
static int l_solve_rows(lua_State *L)
{
    l_batch b;
    int m;

    luaL_checktype(L, 1, LUA_TTABLE);
    luaL_checktype(L, 2, LUA_TTABLE);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checktype(L, 6, LUA_TTABLE);
    b.items = 1;
    b.rows = 2;
    b.out = 3;
    b.first = luaL_checkinteger(L, 4);
    b.keep = lua_toboolean(L, 5);
    b.keys = 6;
    b.record = lua_toboolean(L, 7);
    b.ncodes = l_profile_codes(L, b.keys, b.codes, L_MAXKEYS);
    m = (int)lua_rawlen(L, b.items);
    lua_settop(L, 7);
    return l_batch_serial(L, &b, m);
}

/* ---- the base form: one problem, its options varied in C ----------------
 * core._plan reads the base problem once (as ava.solve does) and resolves
 * each varied name to a field of one of its structs; core._plan_start
 * builds the problems of a batch of rows from it in C (the objects too, if
 * profiles are kept) and, with threads > 1, starts solving them in the
 * background; core._plan_rows solves (threads = 1) or waits, and writes
 * the rows.  No Lua function is called per row, and a row is the only
 * table made per row. */

static const char L_PLAN[] = "avashear.SweepPlan";

#define L_MAXVARY 32

/* Where a varied field lives: the problem, its slope, or the parameters
 * of its law or R assumption (each point then has its own copy). */
enum { L_AT_SOLVE, L_AT_SLOPE, L_AT_RHEOLOGY, L_AT_RKE };
static const char *const l_at_names[] = {"solve", "slope", "rheology", "rke"};

typedef struct l_vary {
    int at;                   /* L_AT_* */
    const l_field *field;     /* in its constructor's list ... */
    const l_field *list;      /* ... which clears refers to */
    size_t offset;            /* of the field in the L_AT_ struct */
    size_t count;             /* values */
    size_t stride;            /* grid: row i (from 0) takes value
                                 (i / stride) % count; cases: value i */
    const double *values;     /* in user value L_PLAN_VALUES */
} l_vary;

typedef struct l_plan {
    ava_problem pb;           /* the base problem */
    size_t rows;              /* rows of the sweep */
    int nvary, zip;
    int copy_law, copy_rke;   /* a varied field is in those parameters */
    int new_slope;            /* ... in the slope */
    int branches;             /* R solved with the flow: per-row objects */
    l_vary vary[L_MAXVARY];
} l_plan;

/* Its user values: the base objects (anchored: pb points into them), the
 * names and value lists (for the rows: the values as given), the values
 * as doubles. */
enum { L_PLAN_SLOPE = 1, L_PLAN_RHEOLOGY, L_PLAN_RKE, L_PLAN_NAMES,
       L_PLAN_LISTS, L_PLAN_VALUES, L_PLAN_NUV = L_PLAN_VALUES };

/* The options of part `at` of the base problem that can vary: their list
 * (offsets into the part's struct, or into l_problem for the solve's) and
 * how many (0: none, or no such part). */
static int l_plan_options(lua_State *L, const l_problem *lp, int at,
                          const l_field **list)
{
    *list = NULL;
    if (at == L_AT_SOLVE)
        return l_solve_vary(list);
    if (at == L_AT_SLOPE)
        return l_slope_vary(list);
    if (at == L_AT_RHEOLOGY)
        return l_rheology_vary(lua_touserdata(L, lp->obj[1]), list);
    return lp->obj[2] ? l_rke_vary(lua_touserdata(L, lp->obj[2]), list) : 0;
}

/* Finds `name` ("friction", or "rheology.friction" to say where) among the
 * options of the base problem's parts; 1 and *v filled, or 0 (none) or -1
 * (more than one; *v holds the first, *other the second's part). */
static int l_plan_find(lua_State *L, const l_problem *lp, const char *name,
                       l_vary *v, int *other)
{
    const char *dot = strchr(name, '.'), *key = dot ? dot + 1 : name;
    int at, found = 0;

    for (at = L_AT_SOLVE; at <= L_AT_RKE; at++) {
        const l_field *list;
        int n, k;

        if (dot != NULL && (strlen(l_at_names[at]) != (size_t)(dot - name)
                            || strncmp(name, l_at_names[at], dot - name) != 0))
            continue;
        n = l_plan_options(L, lp, at, &list);
        for (k = 0; k < n; k++)
            if (strcmp(list[k].name, key) == 0) {
                if (found++) {
                    *other = at;
                    return -1;
                }
                v->at = at;
                v->field = &list[k];
                v->list = list;
                v->offset = list[k].offset
                            - (at == L_AT_SOLVE ? offsetof(l_problem, pb) : 0);
            }
    }
    return found;
}

/* The kind of the object of part `at` ("ava.buser_bartelt"), for messages. */
static const char *l_plan_kind(lua_State *L, const l_problem *lp, int at)
{
    const l_object *o = at == L_AT_SOLVE ? NULL
                        : lp->obj[at - 1] ? lua_touserdata(L, lp->obj[at - 1])
                        : NULL;

    return lua_pushfstring(L, "ava.%s", o ? o->kind : "solve");
}

/* Raises the error for a name that is none of the base's options, listing
 * those that are. */
static int l_plan_unknown(lua_State *L, const l_problem *lp, const char *name)
{
    luaL_Buffer b;
    int at;

    luaL_buffinit(L, &b);
    for (at = L_AT_SOLVE; at <= L_AT_RKE; at++) {
        const l_field *list;
        int n = l_plan_options(L, lp, at, &list), k;

        if (n == 0)
            continue;
        lua_pushfstring(L, "%s%s (%s): ", at ? "; " : "", l_at_names[at],
                        l_plan_kind(L, lp, at));
        lua_remove(L, -2);
        luaL_addvalue(&b);
        for (k = 0; k < n; k++) {
            lua_pushfstring(L, "%s%s", k ? ", " : "", list[k].name);
            luaL_addvalue(&b);
        }
    }
    luaL_pushresult(&b);
    return luaL_error(L, "ava.sweep: '%s' is not an option of the base "
                      "problem that can vary; these can: %s", name,
                      lua_tostring(L, -1));
}

/* core._plan(base, names, lists, zip): base, the options of ava.solve,
 * read as ava.solve reads them; names[k] the option varied over the list
 * of values lists[k] (grid: every combination, names[1] outermost; zip:
 * the lists side by side, all of one length).  Returns the plan, and the
 * option that is a Lua callback ("rheology", "rke") or nil. */
static int l_plan_new(lua_State *L)
{
    l_problem lp;
    l_plan *pl;
    int k, j, n, zip = lua_toboolean(L, 4);
    size_t total = 1, nvalues = 0;
    double *values;
    const char *cb;

    luaL_checktype(L, 1, LUA_TTABLE);
    luaL_checktype(L, 2, LUA_TTABLE);
    luaL_checktype(L, 3, LUA_TTABLE);
    lua_settop(L, 4);
    n = (int)lua_rawlen(L, 2);
    if (n < 1 || n > L_MAXVARY || (int)lua_rawlen(L, 3) != n)
        return luaL_error(L, "ava.sweep: 1 to %d varied options, got %d",
                          L_MAXVARY, n);
    l_problem_read(L, 1, "solve", &lp);              /* slots 5-7 */
    pl = lua_newuserdatauv(L, sizeof *pl, L_PLAN_NUV);    /* slot 8 */
    memset(pl, 0, sizeof *pl);
    l_setmetatable(L, L_PLAN);
    pl->pb = lp.pb;
    pl->nvary = n;
    pl->zip = zip;
    for (k = 0; k < 3; k++)
        if (lp.obj[k]) {
            lua_pushvalue(L, lp.obj[k]);
            lua_setiuservalue(L, 8, L_PLAN_SLOPE + k);
        }
    lua_pushvalue(L, 2);
    lua_setiuservalue(L, 8, L_PLAN_NAMES);
    lua_pushvalue(L, 3);
    lua_setiuservalue(L, 8, L_PLAN_LISTS);
    /* the names, each to its field */
    for (k = 0; k < n; k++) {
        l_vary *v = &pl->vary[k];
        const char *name;
        int other = 0, found;

        lua_rawgeti(L, 2, k + 1);
        name = lua_tostring(L, -1);
        if (name == NULL)
            return luaL_error(L, "ava.sweep: varied option %d is not a name", k + 1);
        found = l_plan_find(L, &lp, name, v, &other);
        if (found == 0)
            return l_plan_unknown(L, &lp, name);
        if (found < 0)
            return luaL_error(L, "ava.sweep: '%s' is an option of both the %s "
                              "(%s) and the %s (%s); say which: '%s.%s' or "
                              "'%s.%s'", name, l_at_names[v->at],
                              l_plan_kind(L, &lp, v->at), l_at_names[other],
                              l_plan_kind(L, &lp, other), l_at_names[v->at],
                              name, l_at_names[other], name);
        for (j = 0; j < k; j++) {
            const l_vary *u = &pl->vary[j];
            int a = (int)(v->field - v->list), c = (int)(u->field - u->list);

            if (u->at != v->at)
                continue;
            if (u->field == v->field)
                return luaL_error(L, "ava.sweep: '%s' varies %s.%s, which "
                                  "another name varies too", name,
                                  l_at_names[v->at], v->field->name);
            if (u->list == v->list && ((v->field->clears >> c) & 1u
                                       || (u->field->clears >> a) & 1u))
                return luaL_error(L, "ava.sweep: %s.%s and %s.%s exclude each "
                                  "other (%s takes one or the other); vary one",
                                  l_at_names[v->at], u->field->name,
                                  l_at_names[v->at], v->field->name,
                                  l_plan_kind(L, &lp, v->at));
        }
        pl->copy_law |= v->at == L_AT_RHEOLOGY;
        pl->copy_rke |= v->at == L_AT_RKE;
        pl->new_slope |= v->at == L_AT_SLOPE;
        lua_rawgeti(L, 3, k + 1);
        if (!lua_istable(L, -1) || (v->count = lua_rawlen(L, -1)) == 0)
            return luaL_error(L, "ava.sweep: the values of '%s' must be a "
                              "non-empty list", name);
        if (zip && k > 0 && v->count != pl->vary[0].count) {
            lua_rawgeti(L, 2, 1);
            return luaL_error(L, "ava.sweep: cases.%s has %I values and "
                              "cases.%s has %I; the lists of cases go side by "
                              "side and must be of one length", name,
                              (lua_Integer)v->count, lua_tostring(L, -1),
                              (lua_Integer)pl->vary[0].count);
        }
        lua_pop(L, 2);
        if (!zip && total > (size_t)LUA_MAXINTEGER / v->count)
            return luaL_error(L, "ava.sweep: the grid has more than %I points",
                              (lua_Integer)LUA_MAXINTEGER);
        total = zip ? v->count : total * v->count;
        nvalues += v->count;
    }
    pl->rows = total;
    for (k = n - 1, total = 1; k >= 0; k--) {     /* the last varies fastest */
        pl->vary[k].stride = total;
        total *= pl->vary[k].count;
    }
    /* the values, checked and read */
    values = lua_newuserdatauv(L, nvalues * sizeof *values, 0);
    lua_setiuservalue(L, 8, L_PLAN_VALUES);
    for (k = 0; k < n; k++) {
        l_vary *v = &pl->vary[k];
        size_t i;

        v->values = values;
        lua_rawgeti(L, 3, k + 1);
        for (i = 0; i < v->count; i++) {
            int isnum;
            lua_Number x;

            lua_rawgeti(L, -1, (lua_Integer)i + 1);
            x = lua_tonumberx(L, -1, &isnum);
            if (!isnum || lua_type(L, -1) != LUA_TNUMBER)
                return luaL_error(L, "ava.sweep: value %I of '%s' is %s; %s.%s "
                                  "takes numbers", (lua_Integer)i + 1,
                                  v->field->name, luaL_typename(L, -1),
                                  l_at_names[v->at], v->field->name);
            if (v->field->kind == 'z' && !(x >= 0 && x <= 9007199254740992.0
                                           && x == floor(x)))
                return luaL_error(L, "ava.sweep: value %I of '%s' is %s; %s.%s "
                                  "takes a count (an integer >= 0)",
                                  (lua_Integer)i + 1, v->field->name,
                                  lua_tostring(L, -1), l_at_names[v->at],
                                  v->field->name);
            values[i] = (double)x;
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
        values += v->count;
    }
    pl->branches = pl->pb.rke.type != NULL && pl->pb.rke.type->branches != NULL;
    lua_settop(L, 8);
    if ((cb = l_problem_callback(&pl->pb)) != NULL)
        lua_pushstring(L, cb);
    else
        lua_pushnil(L);
    return 2;
}

/* The problem of row i (from 0) in pb, with its own copies of the law's
 * and the R assumption's parameters in law and rke when they vary. */
static void l_plan_point(const l_plan *pl, size_t i, ava_problem *pb,
                         l_rheology_params *law, l_rke_params *rke)
{
    int k;

    *pb = pl->pb;
    if (pl->copy_law) {
        memcpy(law, pl->pb.rheology.params, sizeof *law);
        pb->rheology.params = law;
    }
    if (pl->copy_rke) {
        memcpy(rke, pl->pb.rke.params, sizeof *rke);
        pb->rke.params = rke;
    }
    for (k = 0; k < pl->nvary; k++) {
        const l_vary *v = &pl->vary[k];
        char *at = v->at == L_AT_SOLVE ? (char *)pb
                   : v->at == L_AT_SLOPE ? (char *)&pb->slope
                   : v->at == L_AT_RHEOLOGY ? (char *)law : (char *)rke;
        double x = v->values[pl->zip ? i : i / v->stride % v->count];
        unsigned bits = v->field->clears;
        int b;

        if (v->field->kind == 'z') {
            size_t z = (size_t)x;
            memcpy(at + v->offset, &z, sizeof z);
        } else
            memcpy(at + v->offset, &x, sizeof x);
        for (b = 0; bits != 0; b++, bits >>= 1)
            if (bits & 1u) {
                double nan = NAN;
                memcpy(at + v->list[b].offset, &nan, sizeof nan);
            }
    }
}

/* Pushes the slope, rheology and R objects of the problem pb (a point of
 * the plan at slot plan): the base's, or new ones for the varied parts;
 * fills obj with their slots (0: no R). */
static void l_plan_objects(lua_State *L, int plan, const l_plan *pl,
                           const ava_problem *pb, int obj[3])
{
    int k;

    for (k = 0; k < 3; k++) {
        int t = lua_getiuservalue(L, plan, L_PLAN_SLOPE + k);

        obj[k] = t == LUA_TNIL ? 0 : lua_gettop(L);
        if (k == 0 && pl->new_slope) {
            l_slope_push(L, &pb->slope);
            lua_replace(L, -2);
        } else if (k == 1 && pl->copy_law) {
            const l_rheology *base = lua_touserdata(L, -1);
            l_rheology *o = lua_newuserdatauv(L, sizeof *o, 1);

            *o = *base;
            memcpy(&o->u, pb->rheology.params, sizeof o->u);
            o->r.params = &o->u;
            l_setmetatable(L, L_RHEOLOGY);
            lua_replace(L, -2);
        } else if (k == 2 && pl->copy_rke && obj[2]) {
            const l_rke *base = lua_touserdata(L, -1);
            l_rke *o = lua_newuserdatauv(L, sizeof *o, 1);

            memcpy(o, base, sizeof *o);
            memcpy(&o->u, pb->rke.params, sizeof o->u);
            o->rke.params = &o->u;
            l_setmetatable(L, L_RKE);
            lua_replace(L, -2);
        }
    }
}

/* A batch of the plan: rows first .. first + m - 1 (from 0). */
typedef struct l_pjob {
    ava_batch *batch;         /* NULL once waited for */
    int m, threads, keep;
    size_t first;
    ava_problem *pbs;         /* these point into user value 2 */
    l_rheology_params *laws;
    l_rke_params *rkes;
    ava_profile *scalars, **outs;
    int *status;
} l_pjob;

static const char L_PJOB[] = "avashear.SweepPlanBatch";
enum { L_PJOB_PLAN = 1, L_PJOB_WORK, L_PJOB_PROFILES };

#define L_PJOB_BYTES(m) ((size_t)(m) * (sizeof(ava_problem) \
        + sizeof(l_rheology_params) + sizeof(l_rke_params) \
        + sizeof(ava_profile) + sizeof(ava_profile *) + sizeof(int)))

static const char l_pwork_key[] = "avashear.planwork";

static int l_pjob_wait(lua_State *L)
{
    l_wait(&((l_pjob *)l_checkudata(L, 1, L_PJOB))->batch);
    return 0;
}

/* core._plan_start(plan, first, last, threads, keep): the problems of rows
 * first .. last (from 1) as a job; with threads > 1 they start solving in
 * the background. */
static int l_plan_start(lua_State *L)
{
    const l_plan *pl = l_checkudata(L, 1, L_PLAN);
    lua_Integer first = luaL_checkinteger(L, 2), last = luaL_checkinteger(L, 3);
    lua_Integer threads = luaL_checkinteger(L, 4);
    int keep = lua_toboolean(L, 5), m, j;
    size_t most = 2;
    l_pjob *job;
    char *mem;
    volatile const int *flag;

    luaL_argcheck(L, first >= 1 && last >= first - 1
                  && (lua_Unsigned)last <= pl->rows
                  && last - first < L_MAXBATCH, 3, "rows out of range");
    luaL_argcheck(L, threads >= 1 && threads <= AVA_BATCH_MAX_THREADS, 4,
                  "threads out of range");
    if (threads > 1 && l_problem_callback(&pl->pb) != NULL)
        return luaL_error(L, "ava.sweep: threads = %d cannot run a problem "
                          "whose %s is a Lua function", (int)threads,
                          l_problem_callback(&pl->pb));
    m = (int)(last - first + 1);
    lua_settop(L, 5);
    job = lua_newuserdatauv(L, sizeof *job, 3);              /* slot 6 */
    memset(job, 0, sizeof *job);
    l_setmetatable(L, L_PJOB);
    job->m = m;
    job->threads = (int)threads;
    job->keep = keep;
    job->first = (size_t)first - 1;
    lua_pushvalue(L, 1);
    lua_setiuservalue(L, 6, L_PJOB_PLAN);
    if (threads == 1 && !keep) {
        /* nothing to keep and no threads: no work arrays, core._plan_rows
         * builds each problem just before it solves it, where its memory
         * is warm (job->pbs NULL) */
        lua_settop(L, 6);
        return 1;
    }
    /* The work arrays, in the Lua heap, the last finished job's if large
     * enough; in order of alignment. */
    mem = l_work_take(L, l_pwork_key, L_PJOB_BYTES(m ? m : 1));
    lua_setiuservalue(L, 6, L_PJOB_WORK);
    job->pbs = (ava_problem *)mem;
    job->laws = (l_rheology_params *)(job->pbs + m);
    job->rkes = (l_rke_params *)(job->laws + m);
    job->scalars = (ava_profile *)(job->rkes + m);
    job->outs = (ava_profile **)(job->scalars + m);
    job->status = (int *)(job->outs + m);
    lua_createtable(L, keep ? m : 0, 0);                     /* slot 7 */
    flag = l_interrupt(L);
    for (j = 0; j < m; j++) {
        ava_problem *pb = &job->pbs[j];

        l_plan_point(pl, job->first + (size_t)j, pb, &job->laws[j],
                     &job->rkes[j]);
        pb->interrupt = flag;
        job->status[j] = AVA_EINTR;           /* not solved (yet) */
        if (pb->points > most)
            most = pb->points;
        if (keep) {
            int obj[3], top = lua_gettop(L);

            l_plan_objects(L, 1, pl, pb, obj);
            job->outs[j] = l_profile_new(L, pb, obj[0], obj[1], obj[2],
                                         "ava.solve");
            lua_rawseti(L, 7, j + 1);
            lua_settop(L, top);
        } else
            job->outs[j] = &job->scalars[j];
    }
    if (threads > 1)
        l_start(L, &job->batch, job->pbs, job->outs, job->scalars,
                job->status, (size_t)m, (int)threads, keep, most);
    lua_setiuservalue(L, 6, L_PJOB_PROFILES);
    lua_settop(L, 6);
    return 1;
}

/* core._plan_rows(job, out, keys, record): solves the job's problems (on
 * this thread, binding Lua callbacks, if it has one thread; otherwise
 * waits for its threads) and sets out[row] for each of its rows in order:
 * the varied options' values, then the scalar results named in keys (and
 * .profile if kept) or .error.  Returns what core._solve_rows returns. */
static int l_plan_rows(lua_State *L)
{
    l_pjob *job = l_checkudata(L, 1, L_PJOB);
    const l_plan *pl;
    l_batch b;
    int j, k, scratch, names, lists, plan, profs, values;
    volatile const int *flag;

    luaL_checktype(L, 2, LUA_TTABLE);
    luaL_checktype(L, 3, LUA_TTABLE);
    luaL_checkstack(L, 40 + 2 * L_MAXVARY, "ava.sweep");
    memset(&b, 0, sizeof b);
    b.out = 2;
    b.keys = 3;
    b.record = lua_toboolean(L, 4);
    b.keep = job->keep;
    b.first = (lua_Integer)job->first + 1;
    b.ncodes = l_profile_codes(L, b.keys, b.codes, L_MAXKEYS);
    lua_settop(L, 4);
    lua_getiuservalue(L, 1, L_PJOB_PLAN);
    plan = lua_gettop(L);
    pl = lua_touserdata(L, plan);
    lua_getiuservalue(L, 1, L_PJOB_PROFILES);
    profs = lua_gettop(L);
    if (pl == NULL)                      /* placed already */
        return 0;
    lua_getiuservalue(L, plan, L_PLAN_NAMES);
    names = lua_gettop(L);
    lua_getiuservalue(L, plan, L_PLAN_LISTS);
    lists = lua_gettop(L);
    l_wait(&job->batch);
    lua_rawgetp(L, LUA_REGISTRYINDEX, l_scratch_key);
    scratch = lua_gettop(L);
    lua_pushnil(L);
    lua_rawsetp(L, LUA_REGISTRYINDEX, l_scratch_key);
    /* the names and value lists of the varied options, in slots */
    values = lua_gettop(L) + 1;
    for (k = 0; k < pl->nvary; k++) {
        lua_rawgeti(L, names, k + 1);
        lua_rawgeti(L, lists, k + 1);
    }
    flag = l_interrupt(L);
    for (j = 0; j < job->m; j++) {
        int top = lua_gettop(L), prof = 0, st, status;
        size_t i = job->first + (size_t)j;
        const char *detail = NULL, *kind;
        ava_problem here, *pb = job->pbs ? &job->pbs[j] : &here;
        ava_profile *p = job->pbs ? job->outs[j] : NULL;
        l_rheology_params law;
        l_rke_params rke;
        ava_error err;

        if (job->pbs == NULL) {
            l_plan_point(pl, i, &here, &law, &rke);
            here.interrupt = flag;
            status = -1;
        } else
            status = job->status[j];
        ava_error_clear(&err);
        if (job->keep) {
            lua_rawgeti(L, profs, j + 1);
            prof = lua_gettop(L);
        }
        if (job->threads == 1 || status != AVA_OK) {
            /* solved here: on one thread, or again for the message of a
             * failure (the solve is deterministic) */
            int was = job->threads == 1 ? -1 : status;
            l_problem lp;

            if (!job->keep || was != -1)
                p = l_scratch(L, scratch, pb->points < 2 ? 2 : pb->points);
            if (was != AVA_EINTR) {
                lp.pb = *pb;
                lp.guard = 0;
                lp.errslot[0] = lp.errslot[1] = 0;
                if (l_problem_callback(pb) != NULL) {
                    for (k = 0; k < 3; k++)
                        lp.obj[k] = lua_getiuservalue(L, plan, L_PLAN_SLOPE + k)
                                    != LUA_TNIL ? lua_gettop(L) : 0;
                    l_problem_bind(L, &lp);
                }
                st = ava_solve(&lp.pb, p, &err);
                for (k = 0; k < 2 && detail == NULL; k++)
                    if (lp.errslot[k] != 0)
                        detail = lua_tostring(L, lp.errslot[k]);
                if (was == -1)
                    status = st;
                else if (st != was)
                    ava_error_set(&err, was, "%s", ava_strerror(was));
            }
            if (was == AVA_EINTR)
                ava_error_set(&err, AVA_EINTR, "interrupted");
            if (job->keep && status == AVA_OK)
                p = job->outs[j];
        }
        st = status;
        if (st == AVA_OK && pl->branches) {
            l_problem lp;

            lp.pb = *pb;
            l_plan_objects(L, plan, pl, pb, lp.obj);
            st = l_batch_branches(L, st, prof, &lp, &err);
        }
        /* the row: the varied options' values as given, then the outcome */
        lua_createtable(L, 0, pl->nvary + b.ncodes + 1);
        for (k = 0; k < pl->nvary; k++) {
            const l_vary *v = &pl->vary[k];

            lua_pushvalue(L, values + 2 * k);
            lua_rawgeti(L, values + 2 * k + 1,
                        (lua_Integer)(pl->zip ? i : i / v->stride % v->count)
                        + 1);
            lua_rawset(L, -3);
        }
        if (l_batch_place(L, &b, j + 1, st, &err, p, prof, detail, &kind)) {
            /* keep the message in the first slot of this row (never a
             * guard: the objects come first), close the guards above */
            if (lua_gettop(L) > top + 1)
                lua_copy(L, -1, top + 1);
            lua_settop(L, top + 1);
            return l_batch_stop(L, j + 1, kind);
        }
        lua_settop(L, top);
    }
    if (lua_touserdata(L, scratch) != NULL
        && lua_rawlen(L, scratch) <= L_SCRATCH_KEEP) {
        lua_pushvalue(L, scratch);
        lua_rawsetp(L, LUA_REGISTRYINDEX, l_scratch_key);
    }
    /* done: its work arrays serve the next job, and placing it again
     * writes nothing */
    job->m = 0;
    l_work_give(L, 1, L_PJOB_WORK, l_pwork_key);
    lua_pushnil(L);
    lua_setiuservalue(L, 1, L_PJOB_PLAN);
    return 0;
}

const luaL_Reg l_sweep_funcs[] = {
    {"_problem", l_problem_new},
    {"_solve_rows", l_solve_rows},
    {"_batch_start", l_batch_start},
    {"_batch_rows", l_batch_rows},
    {"_plan", l_plan_new},
    {"_plan_start", l_plan_start},
    {"_plan_rows", l_plan_rows},
    {"_cores", l_cores},
    {"_wallclock", l_wallclock},
    {NULL, NULL}
};

void l_sweep_open(lua_State *L)
{
    static const luaL_Reg job_meta[] = {
        {"__gc", l_job_wait},
        {"__close", l_job_wait},
        {NULL, NULL}
    };
    static const luaL_Reg pjob_meta[] = {
        {"__gc", l_pjob_wait},
        {"__close", l_pjob_wait},
        {NULL, NULL}
    };

    l_newmetatable(L, L_PROBLEM);
    lua_pop(L, 1);
    l_newmetatable(L, L_JOB);
    luaL_setfuncs(L, job_meta, 0);
    lua_pop(L, 1);
    l_newmetatable(L, L_PLAN);
    lua_pop(L, 1);
    l_newmetatable(L, L_PJOB);
    luaL_setfuncs(L, pjob_meta, 0);
    lua_pop(L, 1);
}
