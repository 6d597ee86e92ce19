/* avashear: what the binding's files share (types, option reading, errors). */
#ifndef AVASHEAR_L_UTIL_H
#define AVASHEAR_L_UTIL_H

#include <lua.h>
#include <lauxlib.h>

#include "avashear/avashear.h"

/* The type names ("avashear.Slope", ...).  Their addresses also key the
 * metatables in the registry (l_newmetatable): l_testudata and
 * l_setmetatable find them by one light-userdata lookup, where the luaL_
 * functions intern the name first. */
extern const char l_slope_name[], l_rheology_name[], l_rke_name[],
    l_profile_name[], l_column_name[];
#define L_SLOPE    l_slope_name
#define L_RHEOLOGY l_rheology_name
#define L_RKE      l_rke_name
#define L_PROFILE  l_profile_name
#define L_COLUMN   l_column_name

/* luaL_newmetatable, luaL_testudata, luaL_checkudata and
 * luaL_setmetatable for a type name above (or another string constant
 * registered with l_newmetatable). */
int l_newmetatable(lua_State *L, const char *tname);
void *l_testudata(lua_State *L, int idx, const char *tname);
void *l_checkudata(lua_State *L, int idx, const char *tname);
void l_setmetatable(lua_State *L, const char *tname);

/* ---- objects ------------------------------------------------------------
 * Slopes, rheologies and R assumptions are immutable.  Each userdata starts
 * with its kind (the public constructor's name) and the function that
 * builds its options table from the C struct, and has one user value: the
 * table of its resolved options, which is what obj:options() copies and
 * obj.field reads.  Objects made of numbers only build that table on first
 * use (l_object_fields); those that refer to Lua values (callback
 * functions, labels) store it at once, as it anchors those values. */

typedef struct l_object l_object;
/* Pushes the options table of obj, built from its C struct. */
typedef void (*l_fields_fn)(lua_State *L, const l_object *obj);
struct l_object {
    const char *kind;
    l_fields_fn fields;       /* NULL: the table is stored at creation */
};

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
    l_fields_fn fields;
    ava_slope s;
} l_slope;

typedef union l_rheology_params {
    ava_norem_params norem;
    ava_mu_i_params mu_i;
    ava_custom_params custom;
} l_rheology_params;

typedef struct l_rheology {
    const char *kind;
    l_fields_fn fields;
    ava_rheology r;           /* r.params points into u */
    l_callback cb;            /* custom_rheology only */
    l_rheology_params u;
} l_rheology;

typedef union l_rke_params {
    ava_rke_constant_params constant;
    ava_rke_exponential_params exponential;
    ava_rke_linear_params linear;
    ava_rke_table_params table;
    ava_rke_callback_params callback;
    ava_rke_balance_params balance;
    ava_rke_diffusive_params diffusive;
} l_rke_params;

typedef struct l_rke {
    const char *kind;
    l_fields_fn fields;
    ava_rke rke;              /* rke.params points into u */
    l_callback cb;            /* rke.fn only */
    l_rke_params u;
    double data[];            /* rke.table: z then value, owned here */
} l_rke;

/* ---- per-file openers and cross-file entry points ---------------------- */
void l_slope_open(lua_State *L);      /* each leaves its methods table */
void l_rheology_open(lua_State *L);
void l_rke_open(lua_State *L);
void l_profile_open(lua_State *L);
void l_column_open(lua_State *L);
void l_sweep_open(lua_State *L);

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
extern const luaL_Reg l_sweep_funcs[];
extern const luaL_Reg l_profile_funcs[];

/* ---- problems (l_profile.c), shared by solve, calibrate_angle, fit and
 * the sweeps.  A problem read from an option table with the keys slope,
 * rheology, rke, slip, points, policy, tolerance, checked first against
 * the spec of the public function `name` (l_readopts).  Reading
 * leaves the three objects on the stack (obj: their slots, 0 for no R);
 * binding pushes a guard and, per Lua callback, its function and error
 * slot.  They must stay there while the engine runs. */
typedef struct l_problem {
    ava_problem pb;
    int obj[3];               /* stack slots of slope, rheology, rke (0: none) */
    int guard;                /* 0 until a callback is bound */
    int errslot[2];           /* callbacks' error slots (0: none) */
} l_problem;

void l_problem_read(lua_State *L, int t, const char *name, l_problem *lp);
/* Makes the Lua callbacks of the problem's rheology and R assumption
 * callable by the engine until the calling C function returns (or its
 * guard slot is closed).  Without callbacks it does nothing. */
void l_problem_bind(lua_State *L, l_problem *lp);
/* The option of pb that is a Lua callback ("rheology", then "rke"), or
 * NULL: such a problem can only be solved on the Lua thread. */
const char *l_problem_callback(const ava_problem *pb);
/* l_failure for an engine call on lp by fname ("ava.solve"), whose engine
 * context is fname without "ava." ("solve"); a callback's error is the
 * detail. */
int l_problem_fail(lua_State *L, const l_problem *lp, const char *fname,
                   const ava_error *err);

/* ---- profiles (l_profile.c) ---------------------------------------------
 * A profile is one userdata: the engine's struct and its arrays (57 bytes a
 * point), so the collector sees all of it; its user values are a cache
 * (arrays built, p.problem, p.branches), and the slope, rheology and R
 * objects of its problem. */

/* Pushes a new profile of capacity pb->points for problem pb, whose objects
 * are at the stack slots slope, rheology and rke (0: none); returns the
 * engine's struct to solve into. */
ava_profile *l_profile_new(lua_State *L, const ava_problem *pb, int slope,
                           int rheology, int rke, const char *fname);
/* Branches 1 .. count-1 of pb (a self-consistent R), whose branch 0 is the
 * profile at first (0: not kept): new profiles, and p.branches set on all
 * of them.
 * Returns AVA_OK, or the status of a failed branch (err filled). */
int l_profile_branches(lua_State *L, int first, const ava_problem *pb,
                       const int obj[3], int count, ava_error *err);
/* Sets p.branches of the profile at idx to the list at branches. */
void l_profile_set_branches(lua_State *L, int idx, int branches);
/* Bytes of a profile's arrays, and a profile placed in such memory. */
size_t l_profile_bytes(size_t capacity);
void l_profile_place(ava_profile *p, void *mem, size_t capacity);
/* Resolves the result names in the list at keys to codes, in codes[]
 * (at most max; unknown names get 0); returns how many. */
int l_profile_codes(lua_State *L, int keys, int *codes, int max);
/* Pushes a new table with the pairs of the table at point and room for
 * extra more: a sweep row, sized once. */
void l_row_new(lua_State *L, int point, int extra);
/* row[name] = the scalar result `name` of p, for the names of the list at
 * keys (codes from l_profile_codes): a sweep row in one call. */
void l_profile_copy(lua_State *L, const ava_profile *p, int row, int keys,
                    const int *codes, int n);

/* ---- shared helpers (l_util.c) ------------------------------------------ */

/* Creates metatable tname with the metamethods in meta and a methods table
 * from methods; __index is the closure index(methods) or, if index is NULL,
 * the methods table.  Leaves the methods table on the stack. */
void l_newclass(lua_State *L, const char *tname, const luaL_Reg *meta,
                const luaL_Reg *methods, lua_CFunction index);

/* Checks the option table at arg against the public spec of `name` (unknown
 * names, types, required options); nil stands for {}.  The spec is
 * avashear/options.lua's, compiled on first use; a table of known names
 * with values of the plain types passes in C, anything else (a mistake, or
 * a type only the Lua checker knows) goes to the Lua checker core._check,
 * whose messages are the only ones there are.  name must be a string
 * constant (its address keys the compiled spec). */
void l_checkopts(lua_State *L, int arg, const char *name);

/* An option a constructor reads into its struct: the option's name, the
 * offset of its field, and 'd' (a double), 'z' (a size_t, for an option of
 * type count) or 'u' (an object of type tname: the field is an int, the
 * stack slot the value is copied to, checked to be of that type). */
typedef struct l_field {
    const char *name;
    size_t offset;
    char kind;
    const char *tname;        /* 'u' only */
    unsigned clears;          /* the fields (bits 1 << k, by index in the
                                 list) that giving this one unsets: what
                                 the constructor does, for ava.sweep's
                                 base form, which varies one option */
} l_field;

/* l_checkopts, storing the given options of fields (at most 32; one list
 * per name) into the struct at base, in the same pass over the table.
 * Returns the bits (1 << k) of the fields given. */
unsigned l_readopts(lua_State *L, int arg, const char *name,
                    const l_field *fields, int nfields, void *base);

/* The options of an object that ava.sweep's base form can vary: the list
 * its constructor reads (numbers and counts, offsets into the object's
 * struct: l_slope.s, l_rheology.u, l_rke.u); 0 for a kind with none (a
 * law or R(z) written in Lua, a table). */
int l_slope_vary(const l_field **list);
/* The numeric options of ava.solve (slip, points, tolerance); their
 * offsets are into l_problem. */
int l_solve_vary(const l_field **list);
int l_rheology_vary(const l_rheology *o, const l_field **list);
int l_rke_vary(const l_rke *o, const l_field **list);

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
/* Pushes the options table of the object at idx (building it if needed). */
void l_object_fields(lua_State *L, int idx);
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

/* The host's interrupt flag, or NULL; the registry holds it under the
 * address of l_interrupt_key. */
extern const char l_interrupt_key[];
volatile const int *l_interrupt(lua_State *L);

/* How a failed engine call is reported: nil and a message, a Lua error,
 * or the error "interrupted". */
enum { L_FAIL_RETURN, L_FAIL_RAISE, L_FAIL_INTERRUPT };
/* Pushes the message l_failure reports for err and returns how. */
int l_failure_message(lua_State *L, const char *fname, const char *ctx,
                      const ava_error *err, const char *detail);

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
