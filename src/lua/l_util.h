/* avashear: what the binding's files share (types, option reading, errors). */
#ifndef AVASHEAR_L_UTIL_H
#define AVASHEAR_L_UTIL_H

#include <lua.h>
#include <lauxlib.h>

#include "avashear/avashear.h"

#define L_SLOPE    "avashear.Slope"
#define L_RHEOLOGY "avashear.Rheology"
#define L_RKE      "avashear.Rke"
#define L_PROFILE  "avashear.Profile"
#define L_COLUMN   "avashear.Column"

/* ---- objects ------------------------------------------------------------
 * Slopes, rheologies and R assumptions are immutable.  Each userdata starts
 * with its kind (the public constructor's name) and has one user value: the
 * table of its resolved options, which is what obj:options() copies and
 * obj.field reads, and which anchors the Lua values the C side points to
 * (callback functions, labels). */

/* A Lua function the engine calls back.  L, fn and err are set just before
 * an engine call and are valid only during it: the thread running the call
 * and the stack slots of the function and of its error message. */
typedef struct l_callback {
    lua_State *L;
    int fn;
    int err;
    const char *what;         /* what the function computes, with unit */
} l_callback;

typedef struct l_slope {
    const char *kind;
    ava_slope s;
} l_slope;

typedef struct l_rheology {
    const char *kind;
    ava_rheology r;           /* r.params points into u */
    l_callback cb;            /* custom_rheology only */
    union {
        ava_norem_params norem;
        ava_mu_i_params mu_i;
        ava_custom_params custom;
    } u;
} l_rheology;

typedef struct l_rke {
    const char *kind;
    ava_rke rke;              /* rke.params points into u */
    l_callback cb;            /* rke.fn only */
    union {
        ava_rke_constant_params constant;
        ava_rke_exponential_params exponential;
        ava_rke_linear_params linear;
        ava_rke_table_params table;
        ava_rke_callback_params callback;
        ava_rke_balance_params balance;
        ava_rke_diffusive_params diffusive;
    } u;
    double data[];            /* rke.table: z then value, owned here */
} l_rke;

/* ---- per-file openers and cross-file entry points ---------------------- */
void l_slope_open(lua_State *L);      /* each leaves its methods table */
void l_rheology_open(lua_State *L);
void l_rke_open(lua_State *L);
void l_profile_open(lua_State *L);
void l_column_open(lua_State *L);

int l_slope_new(lua_State *L);
void l_slope_push(lua_State *L, const ava_slope *s);
void l_slope_fields(lua_State *L, const ava_slope *s);
extern const luaL_Reg l_rheology_funcs[];
extern const luaL_Reg l_rke_funcs[];
int l_rheology_defaults(lua_State *L, const char *kind);
int l_rke_defaults(lua_State *L, const char *kind);
int l_solve(lua_State *L);
int l_calibrate_angle(lua_State *L);
int l_problem_defaults(lua_State *L);
int l_fit(lua_State *L);
int l_fit_defaults(lua_State *L);
void l_fit_parameters(lua_State *L);
int l_column(lua_State *L);
int l_column_defaults(lua_State *L);

/* ---- problems (l_profile.c), shared by solve, calibrate_angle and fit ---
 * A problem read from an option table (already checked) with the keys
 * slope, rheology, rke, slip, points, policy, tolerance.  Reading leaves on
 * the stack the guard, the objects, their callback slots and the table of
 * the inputs (p.problem: the options that reproduce the profile with
 * ava.solve); they must stay there while the engine runs. */
typedef struct l_problem {
    ava_problem pb;
    int guard;
    int inputs;
    int errslot[2];           /* callbacks' error slots (0: none) */
} l_problem;

void l_problem_read(lua_State *L, int t, l_problem *lp);
/* l_failure for an engine call on lp by fname ("ava.solve"), whose engine
 * context is fname without "ava." ("solve"); a callback's error is the
 * detail. */
int l_problem_fail(lua_State *L, const l_problem *lp, const char *fname,
                   const ava_error *err);

/* ---- shared helpers (l_util.c) ------------------------------------------ */

/* Creates metatable tname with the metamethods in meta and a methods table
 * from methods; __index is the closure index(methods) or, if index is NULL,
 * the methods table.  Leaves the methods table on the stack. */
void l_newclass(lua_State *L, const char *tname, const luaL_Reg *meta,
                const luaL_Reg *methods, lua_CFunction index);

/* Checks the option table at arg against the public spec of `name` (unknown
 * names, types, required options) by calling the Lua checker. */
void l_checkopts(lua_State *L, int arg, const char *name);

/* Replaces a non-table, non-nil argument at arg by the table {[key] = arg},
 * for the constructors that also take their one option positionally. */
void l_positional(lua_State *L, int arg, const char *key);

/* Reading options (already checked): each returns 1 if the option is
 * given and stores it, 0 if it is absent and leaves *v alone. */
int l_optnumber(lua_State *L, int t, const char *key, double *v);
int l_optcount(lua_State *L, int t, const char *key, size_t *v);

/* t[key] = v at the table on top of the stack, skipping NaN (unset). */
void l_setnumber(lua_State *L, const char *key, double v);

/* The userdata at idx if it is one of the three immutable kinds, or NULL. */
void *l_toobject(lua_State *L, int idx);
int l_object_index(lua_State *L);     /* __index closure over methods */
int l_object_options(lua_State *L);   /* obj:options() */

/* Callbacks.  l_guard_push pushes a to-be-closed guard; l_callback_bind
 * makes the function stored under key in the options of the object at obj
 * callable by the engine (pushing it and an error slot) and records in the
 * guard what it replaced.  When the calling C function exits, normally or
 * by an error, the guard restores it, so nested engine calls (a callback
 * that solves another problem) see their own bindings. */
int l_guard_push(lua_State *L);
void l_callback_bind(lua_State *L, int guard, int obj, const char *key,
                     l_callback *cb);
int l_callback_call(l_callback *cb, int nargs, const double *args,
                    double *result);
void l_guard_open(lua_State *L);

/* The host's interrupt flag, or NULL. */
volatile const int *l_interrupt(lua_State *L);

/* Reports a failed engine call made by fname.  Misuse (EINVAL), lack of
 * memory and a failed callback raise; EINTR raises "interrupted"; honest
 * numerical failures push nil and a message and return 2.  The engine's
 * message starts with its own context ("slope: angle = ..."): when that is
 * ctx, the object fname builds, fname replaces it.  detail, if not NULL, is
 * appended (a callback's Lua error with its traceback). */
int l_failure(lua_State *L, const char *fname, const char *ctx,
              const ava_error *err, const char *detail);

/* Pushes what an engine describe function writes for obj (any length):
 * the __tostring of the types that carry a formula. */
typedef int (*l_describe_fn)(const void *obj, char *buf, size_t size);
int l_push_description(lua_State *L, l_describe_fn fn, const void *obj);

#endif
