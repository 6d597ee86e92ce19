/* avashear: the C half of ava.sweep's problem form (avashear/sweep.lua):
 * problems read on the Lua thread, solved in batches (on several threads,
 * in the background, by ava_batch_start when asked), their results written
 * into the rows in grid order. */
#define _POSIX_C_SOURCE 200809L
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

/* Makes the row of item j (from the grid point rows[j]) with its outcome
 * and puts it in place: 0 to go on, or 1 with the message that stops the
 * batch pushed.  st -1: rows[j] is the finished row. */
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

static int l_job_wait(lua_State *L)
{
    l_job *job = l_checkudata(L, 1, L_JOB);

    if (job->batch != NULL) {
        ava_batch_wait(job->batch);
        job->batch = NULL;
    }
    return 0;
}

/* core._batch_start(items, threads, keep): the problems of items (false
 * entries are skipped) solving on `threads` threads, as a job.  Lua
 * callbacks cannot run off the Lua thread: such a problem is refused. */
static int l_batch_start(lua_State *L)
{
    lua_Integer threads = luaL_checkinteger(L, 2);
    int keep = lua_toboolean(L, 3), m, n = 0, j, st, profs;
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
    if (lua_rawgetp(L, LUA_REGISTRYINDEX, l_work_key) != LUA_TUSERDATA
        || lua_rawlen(L, -1) < L_JOB_BYTES(m ? m : 1)) {
        lua_pop(L, 1);
        lua_newuserdatauv(L, L_JOB_BYTES(m ? m : 1), 0);
    } else {
        lua_pushnil(L);
        lua_rawsetp(L, LUA_REGISTRYINDEX, l_work_key);
    }
    mem = lua_touserdata(L, -1);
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
    lua_setiuservalue(L, 4, L_JOB_PROFILES);
    st = ava_batch_start(&job->batch, job->pbs, keep ? job->outs : NULL,
                         job->scalars, job->status, NULL, (size_t)n,
                         (int)threads);
    if (st == AVA_ENOMEM)
        return luaL_error(L, "ava.solve: not enough memory for %I points",
                          (lua_Integer)most);
    if (st != AVA_OK)
        return luaL_error(L, "ava.sweep: %s", ava_strerror(st));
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
    if (job->batch != NULL) {
        ava_batch_wait(job->batch);
        job->batch = NULL;
    }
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
    lua_getiuservalue(L, 1, L_JOB_WORK);
    lua_rawsetp(L, LUA_REGISTRYINDEX, l_work_key);
    lua_pushnil(L);
    lua_setiuservalue(L, 1, L_JOB_WORK);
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

const luaL_Reg l_sweep_funcs[] = {
    {"_problem", l_problem_new},
    {"_solve_rows", l_solve_rows},
    {"_batch_start", l_batch_start},
    {"_batch_rows", l_batch_rows},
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

    l_newmetatable(L, L_PROBLEM);
    lua_pop(L, 1);
    l_newmetatable(L, L_JOB);
    luaL_setfuncs(L, job_meta, 0);
    lua_pop(L, 1);
}
