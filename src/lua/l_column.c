/* avashear: ava.column (the time-dependent column) and the Lua type avashear.Column. */
#define _POSIX_C_SOURCE 200809L

#include <limits.h>
#include <stdarg.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "l_util.h"

static const char *const l_column_policies[] = {"clip", "allow", "error", NULL};

/* A run; the user value is a table holding `problem` (the resolved
 * options, which rebuild the run with ava.column) and the arrays built on
 * first access. */
typedef struct l_run {
    ava_column_run *run;      /* NULL until allocated and once closed */
    const char *status;       /* "done", "interrupted" or "failed" */
    double height;            /* h [m] */
    double duration;          /* [s] asked for */
} l_run;

/* ====================================================================== */
/* progress                                                               */
/* ====================================================================== */

/* The engine reports after every sample.  On a terminal (stderr a TTY) a
 * one-line indicator is drawn, at most ten times a second and only once a
 * run has taken a third of a second, so that short runs stay silent; a Lua
 * function given as `progress` is called instead: returning false stops
 * the run (kept, status "interrupted"), and an error in it stops the run
 * and is raised after it. */
typedef struct l_progress {
    lua_State *L;
    int fn;                   /* stack slot of the Lua function, or 0 */
    int err;                  /* stack slot of its error */
    int failed;
    int tty;                  /* draw the indicator */
    int drawn;                /* the indicator is on the line */
    int stoppable;            /* the host hands an interrupt flag */
    double start, last;       /* wall clock [s] */
} l_progress;

static double l_clock(void)
{
    struct timespec ts;

    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0)
        return 0;
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int l_traceback(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);

    if (msg == NULL)
        msg = lua_pushfstring(L, "(error object is a %s value)",
                              luaL_typename(L, 1));
    luaL_traceback(L, L, msg, 1);
    return 1;
}

/* luaL_error with C's printf (%g for numbers, as the engine's messages). */
static int l_column_error(lua_State *L, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static int l_column_error(lua_State *L, const char *fmt, ...)
{
    char msg[768];
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return luaL_error(L, "%s", msg);
}

static int l_progress_report(void *ud, double t, double duration)
{
    l_progress *pg = ud;

    if (pg->fn != 0) {
        lua_State *L = pg->L;
        int base, stop = 0;

        if (pg->failed || !lua_checkstack(L, 5))
            return 1;
        base = lua_gettop(L);
        lua_pushcfunction(L, l_traceback);
        lua_pushvalue(L, pg->fn);
        lua_pushnumber(L, (lua_Number)t);
        lua_pushnumber(L, (lua_Number)duration);
        if (lua_pcall(L, 2, 1, base + 1) != LUA_OK) {
            lua_replace(L, pg->err);
            pg->failed = 1;
            stop = 1;                   /* raised after the run */
        } else {
            stop = lua_isboolean(L, -1) && !lua_toboolean(L, -1);   /* false: stop */
        }
        lua_settop(L, base);
        return stop;
    }
    if (pg->tty) {
        double now = l_clock();

        if (now - pg->start < 0.33 || now - pg->last < 0.1 || t >= duration)
            return 0;
        pg->last = now;
        fprintf(stderr, "\rava.column: t = %.4g of %.4g s (%.0f%%) in %.1f s%s"
                "\033[K", t, duration, 100 * t / duration, now - pg->start,
                pg->stoppable ? "; Ctrl-C keeps the run so far" : "");
        fflush(stderr);
        pg->drawn = 1;
    }
    return 0;
}

static void l_progress_clear(l_progress *pg)
{
    if (pg->drawn) {
        fputs("\r\033[K", stderr);
        fflush(stderr);
        pg->drawn = 0;
    }
}

/* ====================================================================== */
/* reading the options                                                    */
/* ====================================================================== */

/* The checker has run: a wrong type here means the spec and the C side
 * disagree. */
static void *l_column_object(lua_State *L, int t, const char *key,
                             const char *tname)
{
    void *p;

    lua_getfield(L, t, key);
    if ((p = l_testudata(L, -1, tname)) == NULL)
        luaL_error(L, "avashear: %s expected for field '%s', got %s", tname,
                   key, luaL_typename(L, -1));
    return p;
}

static void l_column_bc(lua_State *L, int t, const char *key, ava_bc *bc)
{
    int b;

    if (lua_getfield(L, t, key) == LUA_TTABLE) {
        b = lua_gettop(L);
        if (l_optnumber(L, b, "value", &bc->value))
            bc->kind = AVA_BC_VALUE;
        else if (l_optnumber(L, b, "flux", &bc->value))
            bc->kind = AVA_BC_FLUX;
    }
    lua_pop(L, 1);
}

/* alpha and beta.  With a Norem-family law that thins by R, the law's
 * q = beta/(1 - alpha) and the column's production and decay must agree:
 * given both, they are checked; given one, the other follows from q;
 * given neither, the law's own alpha and beta are used if it was made
 * with them.  A law without R thinning (q = 0, or another family) leaves
 * R passive: alpha and beta default to 0. */
static void l_column_production(lua_State *L, const l_rheology *r,
                                ava_column_params *p)
{
    int a = l_optnumber(L, 1, "alpha", &p->alpha);
    int b = l_optnumber(L, 1, "beta", &p->beta);
    const ava_norem_params *np;
    double q;

    if (r->r.type != &ava_norem_type)
        return;
    np = r->r.params;
    q = ava_norem_production_decay(np);
    if (!(q > 0))
        return;
    if (!a && !b) {
        if (isnan(np->alpha) || isnan(np->beta))
            l_column_error(L, "ava.column: give alpha or beta: the rheology's "
                       "production_decay q = %g 1/s fixes only beta/(1 - "
                       "alpha)", q);
        p->alpha = np->alpha;
        p->beta = np->beta;
    } else if (a && !b) {
        if (!(p->alpha >= 0 && p->alpha < 1))
            l_column_error(L, "ava.column: alpha = %g is outside [0, 1)",
                       p->alpha);
        p->beta = q * (1 - p->alpha);
    } else if (b && !a) {
        if (!(p->beta >= 0 && p->beta <= q))
            l_column_error(L, "ava.column: beta = %g 1/s is outside [0, q] = "
                       "[0, %g] 1/s (alpha = 1 - beta/q in [0, 1), q the "
                       "rheology's production_decay)", p->beta,
                       q);
        p->alpha = 1 - p->beta / q;
    } else if (!(p->alpha >= 0 && p->alpha < 1) ||
               !(fabs(p->beta / (1 - p->alpha) - q) <= 1e-9 * q)) {
        l_column_error(L, "ava.column: beta/(1 - alpha) = %g 1/s (alpha = %g, "
                   "beta = %g 1/s) differs from the rheology's "
                   "production_decay q = %g 1/s; the law's R thinning must "
                   "use the column's production and decay (give one of "
                   "alpha, beta and the other follows)",
                   (lua_Number)(p->beta / (1 - p->alpha)),
                   (lua_Number)p->alpha, (lua_Number)p->beta, (lua_Number)q);
    }
}

/* Calls the function at fn with z and returns its number; misuse raises. */
static double l_column_call(lua_State *L, int fn, double z, const char *what,
                            const char *unit)
{
    double v;

    lua_pushvalue(L, fn);
    lua_pushnumber(L, (lua_Number)z);
    lua_call(L, 1, 1);
    if (lua_type(L, -1) != LUA_TNUMBER)
        l_column_error(L, "ava.column: %s(z = %g m) returned %s, expected a "
                   "number (%s)", what, z, luaL_typename(L, -1),
                   unit);
    v = (double)lua_tonumber(L, -1);
    lua_pop(L, 1);
    return v;
}

/* The height of the profile at idx [m] (its last z). */
static double l_profile_height(lua_State *L, int idx)
{
    double h;

    lua_getfield(L, idx, "z");
    lua_rawgeti(L, -1, (lua_Integer)luaL_len(L, -1));
    h = (double)lua_tonumber(L, -1);
    lua_pop(L, 2);
    return h;
}

/* initial.u at the nodes: a profile (p:at(z)), a function or a number. */
static void l_column_initial_u(lua_State *L, int v, const ava_column_params *p,
                               const double *z, double *u)
{
    size_t j, n = p->cells + 1;
    double h = p->slope.height;

    if (lua_type(L, v) == LUA_TNUMBER) {
        for (j = 0; j < n; j++)
            u[j] = (double)lua_tonumber(L, v);
        return;
    }
    if (lua_type(L, v) == LUA_TFUNCTION) {
        for (j = 0; j < n; j++)
            u[j] = l_column_call(L, v, z[j], "initial.u", "m/s");
        return;
    }
    if (fabs(l_profile_height(L, v) - h) > 1e-9 * h)
        l_column_error(L, "ava.column: initial.u is a profile of height %g m, but "
                   "the slope's height is %g m", l_profile_height(L, v),
                   h);
    lua_getfield(L, v, "at");
    for (j = 0; j < n; j++) {
        lua_pushvalue(L, -1);
        lua_pushvalue(L, v);
        lua_pushnumber(L, (lua_Number)z[j]);
        lua_call(L, 2, 1);
        u[j] = (double)lua_tonumber(L, -1);
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
}

/* An engine failure while preparing initial.rke: misuse raises, an honest
 * failure (no steady profile) too, since there is no run to return. */
static int l_column_rke_fail(lua_State *L, const ava_error *err)
{
    const char *msg = err->message[0] ? err->message : ava_strerror(err->status);

    if (err->status == AVA_EINTR) {
        lua_pushliteral(L, "interrupted");
        return lua_error(L);
    }
    return luaL_error(L, "ava.column: initial.rke: %s", msg);
}

/* R of an assumption at the cell centres: prescribed ones are evaluated,
 * self-consistent ones (balance, diffusive) solved for the steady profile
 * with the column's slope, rheology and policy at the centres. */
static void l_column_rke_object(lua_State *L, int v, const ava_column_params *p,
                                const double *zc, double *R)
{
    const l_rke *o = l_checkudata(L, v, L_RKE);
    const ava_rke_type *T = o->rke.type;
    size_t j, M = p->cells;
    ava_error err;

    if (T == &ava_rke_callback_type) {
        lua_getfield(L, v, "fn");
        for (j = 0; j < M; j++)
            R[j] = l_column_call(L, lua_gettop(L), zc[j], "initial.rke", "J/m^3");
        lua_pop(L, 1);
    } else if (T->prepare != NULL && T->value != NULL) {
        double cache[AVA_RKE_CACHE] = {0};

        if (T->prepare(o->rke.params, p->slope.height, cache, &err) != AVA_OK)
            l_column_rke_fail(L, &err);
        for (j = 0; j < M; j++)
            if (T->value(o->rke.params, cache, zc[j], &R[j]) != AVA_OK)
                l_column_error(L, "ava.column: initial.rke failed at z = %g m",
                           zc[j]);
    } else {
        ava_problem pb = ava_problem_defaults();
        ava_profile *prof;
        double *heights = lua_newuserdatauv(L, (M + 2) * sizeof(double), 0);
        int st;

        heights[0] = 0;
        memcpy(heights + 1, zc, M * sizeof(double));
        heights[M + 1] = p->slope.height;
        pb.slope = p->slope;
        pb.rheology = p->rheology;
        pb.rke = o->rke;
        pb.points = M + 2;
        pb.heights = heights;
        pb.policy = p->policy;
        pb.interrupt = p->interrupt;
        if ((prof = ava_profile_alloc(M + 2)) == NULL)
            luaL_error(L, "ava.column: not enough memory for initial.rke");
        st = ava_solve(&pb, prof, &err);
        if (st == AVA_OK)
            memcpy(R, prof->rke + 1, M * sizeof(double));
        ava_profile_free(prof);
        lua_pop(L, 1);
        if (st != AVA_OK)
            l_column_rke_fail(L, &err);
    }
}

/* initial.rke at the centres: an R assumption, a function or a number;
 * absent, the R of a profile given as initial.u (its problem.rke), else
 * none.  Returns 0 when R starts at 0 everywhere by default. */
static int l_column_initial_rke(lua_State *L, int init, const ava_column_params *p,
                                const double *zc, double *R)
{
    size_t j, M = p->cells;
    int v;

    lua_getfield(L, init, "rke");
    v = lua_gettop(L);
    if (lua_isnil(L, v)) {
        lua_getfield(L, init, "u");
        if (l_testudata(L, -1, L_PROFILE) != NULL) {
            lua_getfield(L, -1, "problem");
            lua_getfield(L, -1, "rke");
            lua_replace(L, v);
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
    }
    if (lua_isnil(L, v)) {
        lua_pop(L, 1);
        return 0;
    }
    if (lua_type(L, v) == LUA_TNUMBER)
        for (j = 0; j < M; j++)
            R[j] = (double)lua_tonumber(L, v);
    else if (lua_type(L, v) == LUA_TFUNCTION)
        for (j = 0; j < M; j++)
            R[j] = l_column_call(L, v, zc[j], "initial.rke", "J/m^3");
    else
        l_column_rke_object(L, v, p, zc, R);
    lua_pop(L, 1);
    return 1;
}

/* The engine's names of parameters, in the words of the options. */
static const char *const l_column_names[][2] = {
    {"basal_friction", "basal.friction"}, {"basal_viscosity", "basal.viscosity"},
    {"rke base", "rke_base"}, {"rke top", "rke_top"},
    {"heat base", "heat_base"}, {"heat top", "heat_top"},
    {"initial u", "initial.u"}, {"initial R", "initial.rke"},
};

/* l_failure for the engine's messages, with the option names the user
 * wrote; misuse raises, an honest failure pushes nil and the message. */
static int l_column_failure(lua_State *L, ava_error *err, const char *detail)
{
    const char *prefix = "column: ";
    size_t i, n = strlen(prefix);

    if (strncmp(err->message, prefix, n) == 0)
        for (i = 0; i < sizeof l_column_names / sizeof l_column_names[0]; i++) {
            size_t k = strlen(l_column_names[i][0]);

            if (strncmp(err->message + n, l_column_names[i][0], k) == 0) {
                char msg[AVA_MESSAGE_SIZE];

                snprintf(msg, sizeof msg, "%s%s%s", prefix, l_column_names[i][1],
                         err->message + n + k);
                memcpy(err->message, msg, sizeof msg);
                break;
            }
        }
    return l_failure(L, "ava.column", "column", err, detail);
}

/* ====================================================================== */
/* ava.column                                                             */
/* ====================================================================== */

static l_run *l_checkcolumn(lua_State *L, int idx)
{
    l_run *o = l_checkudata(L, idx, L_COLUMN);

    if (o->run == NULL)
        luaL_error(L, "avashear.Column: the run is closed");
    return o;
}

/* ava.column{...} (options in avashear/options.lua): the run, or on an
 * honest numerical failure nil, a message and the partial run.  A second
 * argument, a table, receives the results as holder[1..n], holder.n:
 * avashear/column.lua uses it to keep a run that the host's Ctrl-C hook
 * would otherwise lose on the way back. */
int l_column(lua_State *L)
{
    ava_column_params p = ava_column_defaults();
    ava_error err;
    l_progress pg;
    const l_slope *s;
    l_rheology *r;
    l_run *o;
    int holder, guard, inputs, init, errslot = 0, st, nres;
    double *zn, *zc, *u0 = NULL, *R0 = NULL;

    l_checkopts(L, 1, "column");
    lua_settop(L, 2);
    luaL_checkstack(L, 40, "ava.column");
    holder = lua_istable(L, 2) ? 2 : 0;
    guard = l_guard_push(L);
    lua_createtable(L, 0, 24);
    inputs = lua_gettop(L);
    lua_pushnil(L);                     /* the options as given ... */
    while (lua_next(L, 1)) {
        lua_pushvalue(L, -2);
        lua_insert(L, -2);
        lua_rawset(L, inputs);
    }

    s = l_column_object(L, 1, "slope", L_SLOPE);
    p.slope = s->s;
    lua_pop(L, 1);
    r = l_column_object(L, 1, "rheology", L_RHEOLOGY);
    p.rheology = r->r;
    if (r->r.type == &ava_custom_type) {
        l_callback_bind(L, guard, -1, "stress", &r->cb);
        errslot = r->cb.err;
    }
    l_column_production(L, r, &p);
    l_optnumber(L, 1, "diffusivity", &p.diffusivity);
    l_optnumber(L, 1, "conductivity", &p.conductivity);
    l_optnumber(L, 1, "heat_capacity", &p.heat_capacity);
    l_optcount(L, 1, "cells", &p.cells);
    l_optnumber(L, 1, "duration", &p.duration);
    p.output_every = p.duration / 100;
    l_optnumber(L, 1, "output_every", &p.output_every);
    l_optnumber(L, 1, "tolerance", &p.tolerance);
    l_optnumber(L, 1, "max_step", &p.max_step);
    l_optcount(L, 1, "max_steps", &p.max_steps);
    l_optnumber(L, 1, "slip", &p.slip);
    if (lua_getfield(L, 1, "basal") == LUA_TTABLE) {
        if (lua_getfield(L, 1, "slip") != LUA_TNIL)
            return luaL_error(L, "ava.column: give slip (u(0) fixed) or basal "
                              "(a friction law at the base), not both");
        lua_pop(L, 1);
        p.basal_law = 1;
        l_optnumber(L, lua_gettop(L), "friction", &p.basal_friction);
        l_optnumber(L, lua_gettop(L), "viscosity", &p.basal_viscosity);
    }
    lua_pop(L, 1);
    l_column_bc(L, 1, "rke_base", &p.rke_base);
    l_column_bc(L, 1, "rke_top", &p.rke_top);
    l_column_bc(L, 1, "heat_base", &p.heat_base);
    l_column_bc(L, 1, "heat_top", &p.heat_top);
    if (lua_getfield(L, 1, "policy") == LUA_TSTRING)
        p.policy = luaL_checkoption(L, -1, NULL, l_column_policies);
    lua_pop(L, 1);
    p.interrupt = l_interrupt(L);
    if (ava_column_check(&p, &err) != AVA_OK)
        return l_column_failure(L, &err, NULL);

    /* What reproduces the run: the resolved numbers beside the inputs. */
    lua_pushnumber(L, (lua_Number)p.alpha);
    lua_setfield(L, inputs, "alpha");
    lua_pushnumber(L, (lua_Number)p.beta);
    lua_setfield(L, inputs, "beta");
    lua_pushinteger(L, (lua_Integer)p.cells);
    lua_setfield(L, inputs, "cells");
    lua_pushnumber(L, (lua_Number)p.output_every);
    lua_setfield(L, inputs, "output_every");
    lua_pushnumber(L, (lua_Number)p.tolerance);
    lua_setfield(L, inputs, "tolerance");
    lua_pushstring(L, l_column_policies[p.policy]);
    lua_setfield(L, inputs, "policy");

    /* Initial state. */
    zn = lua_newuserdatauv(L, (2 * p.cells + 1) * sizeof(double), 0);
    zc = zn + p.cells + 1;
    ava_column_nodes(&p, zn);
    ava_column_centres(&p, zc);
    if (lua_getfield(L, 1, "initial") == LUA_TTABLE) {
        init = lua_gettop(L);
        if (lua_getfield(L, init, "u") != LUA_TNIL) {
            u0 = lua_newuserdatauv(L, (p.cells + 1) * sizeof(double), 0);
            lua_insert(L, -2);
            l_column_initial_u(L, lua_gettop(L), &p, zn, u0);
        }
        lua_pop(L, 1);
        R0 = lua_newuserdatauv(L, p.cells * sizeof(double), 0);
        if (!l_column_initial_rke(L, init, &p, zc, R0))
            R0 = NULL;
    }
    p.initial_u = u0;
    p.initial_rke = R0;

    /* Progress. */
    memset(&pg, 0, sizeof pg);
    pg.L = L;
    lua_getfield(L, 1, "progress");
    if (lua_isfunction(L, -1)) {
        pg.fn = lua_gettop(L);
        lua_pushnil(L);
        pg.err = lua_gettop(L);
    } else {
        pg.tty = lua_toboolean(L, -1) || lua_isnil(L, -1) ? isatty(2) : 0;
    }
    pg.stoppable = p.interrupt != NULL;
    pg.start = pg.last = l_clock();
    p.progress = l_progress_report;
    p.progress_userdata = &pg;

    /* The run: a safe userdata first, so that any error frees it. */
    o = lua_newuserdatauv(L, sizeof *o, 1);
    memset(o, 0, sizeof *o);
    o->status = "failed";
    o->height = p.slope.height;
    o->duration = p.duration;
    l_setmetatable(L, L_COLUMN);
    lua_createtable(L, 0, 4);
    lua_pushvalue(L, inputs);
    lua_setfield(L, -2, "problem");
    lua_setiuservalue(L, -2, 1);
    if ((o->run = ava_column_alloc(&p, &err)) == NULL)
        return l_column_failure(L, &err, NULL);

    st = ava_column_run_solve(&p, o->run, &err);
    l_progress_clear(&pg);
    /* A failed callback while the host's flag is up is Ctrl-C landing in
     * Lua code (the host's hook raised there): an interruption.  A progress
     * function that failed on its own stopped the run (the engine stops
     * when the callback says so): its error is raised. */
    int ctrl_c = p.interrupt != NULL && *p.interrupt;
    if (pg.failed && !ctrl_c)
        return luaL_error(L, "ava.column: the progress function failed: %s",
                          lua_tostring(L, pg.err));
    if (st == AVA_EINTR || (ctrl_c && (st == AVA_ECALLBACK || pg.failed))) {
        o->status = "interrupted";
        if (pg.tty && o->run->samples > 0)
            fprintf(stderr, "ava.column: interrupted at t = %.6g s of %.6g s; "
                    "the run keeps %zu samples\n",
                    o->run->series[o->run->samples - 1].time, p.duration,
                    o->run->samples);
        nres = 1;
    } else if (st != AVA_OK) {
        l_column_failure(L, &err, errslot ? lua_tostring(L, errslot) : NULL);
        lua_pushvalue(L, -3);           /* run, nil, message, run */
        nres = 3;
    } else {
        o->status = "done";
        nres = 1;
    }
    if (holder) {
        int i, top = lua_gettop(L);

        for (i = 0; i < nres; i++) {
            lua_pushvalue(L, top - nres + 1 + i);
            lua_rawseti(L, holder, i + 1);
        }
        lua_pushinteger(L, nres);
        lua_setfield(L, holder, "n");
    }
    return nres;
}

/* The engine's defaults for ava.column (for the help data). */
int l_column_defaults(lua_State *L)
{
    ava_column_params p = ava_column_defaults();

    lua_createtable(L, 0, 10);
    l_setnumber(L, "diffusivity", p.diffusivity);
    l_setnumber(L, "conductivity", p.conductivity);
    l_setnumber(L, "heat_capacity", p.heat_capacity);
    lua_pushinteger(L, (lua_Integer)p.cells);
    lua_setfield(L, -2, "cells");
    l_setnumber(L, "tolerance", p.tolerance);
    lua_pushinteger(L, (lua_Integer)p.max_steps);
    lua_setfield(L, -2, "max_steps");
    l_setnumber(L, "slip", p.slip);
    lua_pushstring(L, l_column_policies[p.policy]);
    lua_setfield(L, -2, "policy");
    return 1;
}

/* ====================================================================== */
/* the run object                                                         */
/* ====================================================================== */

#define L_S(name) {#name, offsetof(ava_column_sample, name)}
static const struct {
    const char *name;
    size_t offset;
} l_series[] = {
    L_S(time), L_S(mean_velocity), L_S(surface_velocity), L_S(basal_velocity),
    L_S(mean_rke), L_S(plug_thickness), L_S(penetration_depth), L_S(kinetic),
    L_S(random), L_S(heat), L_S(gravity_work), L_S(basal_work),
    L_S(rke_inflow), L_S(rke_top_outflow), L_S(heat_inflow), L_S(residual),
};
#define L_NSERIES (sizeof l_series / sizeof l_series[0])

static double l_sample_value(const ava_column_sample *s, size_t i)
{
    return *(const double *)((const char *)s + l_series[i].offset);
}

static void l_pushlist(lua_State *L, const double *x, size_t n)
{
    size_t i;

    lua_createtable(L, n < INT_MAX ? (int)n : 0, 0);
    for (i = 0; i < n; i++) {
        lua_pushnumber(L, (lua_Number)x[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
}

/* Series i as a new list. */
static void l_push_series(lua_State *L, const ava_column_run *run, size_t i)
{
    size_t k;

    lua_createtable(L, run->samples < INT_MAX ? (int)run->samples : 0, 0);
    for (k = 0; k < run->samples; k++) {
        lua_pushnumber(L, (lua_Number)l_sample_value(&run->series[k], i));
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
}

/* The user value's cache entry `key`, built by build() on first use. */
typedef void (*l_builder)(lua_State *L, int idx, const l_run *o,
                          const char *key);

static void l_cached(lua_State *L, int idx, const char *key, l_builder build)
{
    const l_run *o = lua_touserdata(L, idx);

    lua_getiuservalue(L, idx, 1);
    if (lua_getfield(L, -1, key) == LUA_TNIL) {
        lua_pop(L, 1);
        build(L, idx, o, key);
        lua_pushvalue(L, -1);
        lua_setfield(L, -3, key);
    }
    lua_remove(L, -2);
}

static void l_build_series(lua_State *L, int idx, const l_run *o,
                           const char *key)
{
    size_t i;

    (void)idx;
    for (i = 0; i < L_NSERIES; i++)
        if (strcmp(key, l_series[i].name) == 0) {
            l_push_series(L, o->run, i);
            return;
        }
    lua_pushnil(L);
}

static void l_build_grid(lua_State *L, int idx, const l_run *o,
                         const char *key)
{
    (void)idx;
    if (strcmp(key, "z_nodes") == 0)
        l_pushlist(L, o->run->z_nodes, o->run->nodes);
    else
        l_pushlist(L, o->run->z_centres, o->run->cells);
}

/* run.series: every series by name (the same lists as run.<name>). */
static void l_build_all(lua_State *L, int idx, const l_run *o,
                        const char *key)
{
    size_t i;

    (void)o;
    (void)key;
    lua_createtable(L, 0, (int)L_NSERIES);
    for (i = 0; i < L_NSERIES; i++) {
        l_cached(L, idx, l_series[i].name, l_build_series);
        lua_setfield(L, -2, l_series[i].name);
    }
}

/* Snapshot k (0-based) as a table; z are the nodes (for u), z_centres the
 * cell centres (for the cell quantities). */
static void l_push_snapshot(lua_State *L, int idx, const l_run *o, size_t k)
{
    const ava_column_run *run = o->run;
    size_t i, N = run->nodes, M = run->cells;
    const ava_column_sample *s = &run->series[k];

    lua_createtable(L, 0, 24);
    lua_pushinteger(L, (lua_Integer)k + 1);
    lua_setfield(L, -2, "index");
    for (i = 0; i < L_NSERIES; i++) {
        lua_pushnumber(L, (lua_Number)l_sample_value(s, i));
        lua_setfield(L, -2, l_series[i].name);
    }
    lua_pushnumber(L, (lua_Number)o->height);
    lua_setfield(L, -2, "height");
    lua_pushinteger(L, (lua_Integer)N);
    lua_setfield(L, -2, "points");
    l_cached(L, idx, "z_nodes", l_build_grid);
    lua_setfield(L, -2, "z");
    l_cached(L, idx, "z_centres", l_build_grid);
    lua_setfield(L, -2, "z_centres");
    l_pushlist(L, run->u + k * N, N);
    lua_setfield(L, -2, "u");
    l_pushlist(L, run->rke + k * M, M);
    lua_setfield(L, -2, "rke");
    l_pushlist(L, run->shear_rate + k * M, M);
    lua_setfield(L, -2, "shear_rate");
    l_pushlist(L, run->stress + k * M, M);
    lua_setfield(L, -2, "stress");
    l_pushlist(L, run->temperature + k * M, M);
    lua_setfield(L, -2, "temperature");
}

/* run:snapshot(k): sample k, 1-based; negative counts from the end. */
static int l_column_snapshot(lua_State *L)
{
    const l_run *o = l_checkcolumn(L, 1);
    lua_Integer k = luaL_checkinteger(L, 2), n = (lua_Integer)o->run->samples;

    if (k < 0)
        k += n + 1;
    if (k < 1 || k > n)
        return luaL_error(L, "Column:snapshot: k = %I is outside [1, %I] (or "
                          "[-%I, -1] from the end)", luaL_checkinteger(L, 2), n, n);
    l_push_snapshot(L, 1, o, (size_t)(k - 1));
    return 1;
}

/* run:snapshots(): every sample, in order. */
static int l_column_snapshots(lua_State *L)
{
    const l_run *o = l_checkcolumn(L, 1);
    size_t k, n = o->run->samples;

    lua_createtable(L, n < INT_MAX ? (int)n : 0, 0);
    for (k = 0; k < n; k++) {
        l_push_snapshot(L, 1, o, k);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    return 1;
}

/* run:at_time(t): the sample nearest to t [s] (the earlier one on a tie). */
static int l_column_at_time(lua_State *L)
{
    const l_run *o = l_checkcolumn(L, 1);
    double t = (double)luaL_checknumber(L, 2);
    const ava_column_run *run = o->run;
    size_t k, best = 0, n = run->samples;
    double last;

    if (n == 0)
        return luaL_error(L, "Column:at_time: the run has no samples");
    last = run->series[n - 1].time;
    if (!(t >= -1e-9 * fmax(last, 1) && t <= last * (1 + 1e-9) + 1e-12))
        return l_column_error(L, "Column:at_time: t = %g s is outside the run, "
                          "[0, %g] s", t, last);
    for (k = 1; k < n; k++)
        if (fabs(run->series[k].time - t) < fabs(run->series[best].time - t))
            best = k;
    l_push_snapshot(L, 1, o, best);
    return 1;
}

static int l_column_index(lua_State *L)
{
    const l_run *o;
    const char *k;
    size_t i;

    lua_pushvalue(L, 2);
    if (lua_rawget(L, lua_upvalueindex(1)) != LUA_TNIL)
        return 1;
    o = l_checkcolumn(L, 1);
    if (lua_type(L, 2) != LUA_TSTRING)
        return 0;
    k = lua_tostring(L, 2);
    lua_getiuservalue(L, 1, 1);
    if (lua_getfield(L, -1, k) != LUA_TNIL)
        return 1;
    lua_pop(L, 2);
    for (i = 0; i < L_NSERIES; i++)
        if (strcmp(k, l_series[i].name) == 0) {
            l_cached(L, 1, k, l_build_series);
            return 1;
        }
    if (strcmp(k, "series") == 0) {
        l_cached(L, 1, k, l_build_all);
        return 1;
    }
    if (strcmp(k, "z_nodes") == 0 || strcmp(k, "z_centres") == 0) {
        l_cached(L, 1, k, l_build_grid);
        return 1;
    }
    if (strcmp(k, "status") == 0)
        lua_pushstring(L, o->status);
    else if (strcmp(k, "stopped_at") == 0) {
        if (isnan(o->run->stopped_at))
            return 0;
        lua_pushnumber(L, (lua_Number)o->run->stopped_at);
    } else if (strcmp(k, "samples") == 0)
        lua_pushinteger(L, (lua_Integer)o->run->samples);
    else if (strcmp(k, "steps") == 0)
        lua_pushinteger(L, (lua_Integer)o->run->steps);
    else if (strcmp(k, "rejected") == 0)
        lua_pushinteger(L, (lua_Integer)o->run->rejected);
    else if (strcmp(k, "newton_iterations") == 0)
        lua_pushinteger(L, (lua_Integer)o->run->newton_iterations);
    else if (strcmp(k, "cells") == 0)
        lua_pushinteger(L, (lua_Integer)o->run->cells);
    else if (strcmp(k, "nodes") == 0)
        lua_pushinteger(L, (lua_Integer)o->run->nodes);
    else if (strcmp(k, "height") == 0)
        lua_pushnumber(L, (lua_Number)o->height);
    else if (strcmp(k, "duration") == 0)
        lua_pushnumber(L, (lua_Number)o->duration);
    else if (strcmp(k, "end_time") == 0)
        lua_pushnumber(L, o->run->samples > 0
                          ? (lua_Number)o->run->series[o->run->samples - 1].time : 0);
    else
        return 0;
    return 1;
}

static int l_column_gc(lua_State *L)
{
    l_run *o = l_checkudata(L, 1, L_COLUMN);

    ava_column_free(o->run);
    o->run = NULL;
    return 0;
}

static int l_column_tostring(lua_State *L)
{
    const l_run *o = l_checkudata(L, 1, L_COLUMN);
    const ava_column_run *run = o->run;
    const ava_column_sample *a, *b;
    char text[512];
    int n;

    if (run == NULL) {
        lua_pushliteral(L, "column run (closed)");
        return 1;
    }
    if (run->samples == 0) {
        lua_pushfstring(L, "column run (%s, no samples)", o->status);
        return 1;
    }
    a = &run->series[0];
    b = &run->series[run->samples - 1];
    n = snprintf(text, sizeof text,
        "column run (%s): %zu samples from t = 0 to %.6g s, %zu cells, %zu "
        "steps (%zu rejected); mean velocity U_m %.6g -> %.6g m/s, mean random "
        "kinetic energy R_m %.6g -> %.6g J/m^3",
        o->status, run->samples, b->time, run->cells, run->steps,
        run->rejected, a->mean_velocity, b->mean_velocity, a->mean_rke,
        b->mean_rke);
    if (!isnan(run->stopped_at) && n > 0 && (size_t)n < sizeof text)
        snprintf(text + n, sizeof text - (size_t)n, ", at rest from t = %.6g s",
                 run->stopped_at);
    lua_pushstring(L, text);
    return 1;
}

void l_column_open(lua_State *L)
{
    static const luaL_Reg meta[] = {
        {"__gc", l_column_gc},
        {"__close", l_column_gc},
        {"__tostring", l_column_tostring},
        {NULL, NULL}
    };
    static const luaL_Reg methods[] = {
        {"snapshot", l_column_snapshot},
        {"snapshots", l_column_snapshots},
        {"at_time", l_column_at_time},
        {NULL, NULL}
    };

    l_newclass(L, L_COLUMN, meta, methods, l_column_index);
}
