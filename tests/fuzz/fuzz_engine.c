/* fuzz_engine.c: libFuzzer harness for the engine (src/core, no Lua).
 *
 * Each input is decoded (fuzz_input.h) into one parameter set: a rheology
 * (Norem with q or with alpha and beta, mu(I), a Herschel-Bulkley law
 * written here as a C callback, with optional faults, or a preset), an R
 * assumption (none, constant, exponential from base or mean, linear, table,
 * R(z) callback, local balance, diffusive), a slope, slip, output points,
 * policy and tolerance, and invalid values of every kind.  Then one of
 *
 *   mode 0-4  ava_solve of every branch (ava_branch_count, ava_solve_branch)
 *   mode 5    ava_calibrate_angle
 *   mode 6    ava_fit on a small synthetic data set
 *   mode 7    ava_column_run_solve with a few cells and a short duration
 *
 * and the results are checked: every call returns a known status; every
 * failure carries a non-empty message; every success holds finite numbers
 * that satisfy the invariants of the physics (below, check_profile and
 * check_column).  A violation prints the decoded case and aborts, which
 * libFuzzer (or the replay driver, replay_main.c) reports as a crash.
 *
 * Work per input is bounded: at most 500 output points (64 with a callback
 * law, 24 inside calibration and fits), at most 48 diffusive cells, 12
 * column cells and 200 column steps, a budget of callback evaluations
 * past which the callbacks fail (the engine must then report
 * AVA_ECALLBACK, not crash), and a CPU budget per input (default 1000 ms,
 * AVA_FUZZ_BUDGET_MS) after which a SIGVTALRM handler raises the
 * problem's interrupt flag: every solver polls it and must stop with
 * AVA_EINTR (libFuzzer's own -timeout uses SIGALRM).
 *
 * Environment:
 *   AVA_FUZZ_BUDGET_MS=N CPU budget per input before the interrupt flag
 *                        is raised (0: none)
 *   AVA_FUZZ_VERBOSE=1   print each decoded case and the status of every
 *                        call (used to check the seed corpus, gen_seeds.py)
 *   AVA_FUZZ_KNOWN=overflow
 *                        count and skip, instead of aborting, an input whose
 *                        success holds non-finite numbers, or that fails any
 *                        check after drawing a magnitude beyond 1e+-12: the
 *                        known finding F1 (findings/README.md), so that a run
 *                        looks past it until it is fixed.  Sanitizer reports
 *                        and every check of tame inputs stay fatal.
 *   AVA_FUZZ_KNOWN=message
 *                        the same for a failure status stored without a
 *                        message (known finding F2); both: overflow,message */
#define _XOPEN_SOURCE 700   /* setitimer, sigaction */
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/time.h>

#include "fuzz_budget.h"
#include "avashear/avashear.h"
#include "fuzz_input.h"

#define MAX_POINTS 500
#define MAX_POINTS_CALLBACK 64
#define MAX_POINTS_ITERATIVE 24
#define MAX_TABLE 8
#define MAX_DIFFUSIVE_CELLS 48
#define MAX_COLUMN_CELLS 12
#define MAX_COLUMN_STEPS 200
#define MAX_FIT_DATA 12
#define CALL_BUDGET 400000L   /* callback evaluations per input */

#define ENERGY_RTOL 1e-6           /* steady profiles: an exact discrete identity */
#define COLUMN_ENERGY_RTOL 1e-4    /* the column: energy created, of the turnover (F5) */

/* ---- the case being run, kept for the failure report -------------------- */

enum { RHEO_NOREM_Q, RHEO_NOREM_AB, RHEO_MU_I, RHEO_CUSTOM, RHEO_PRESET, RHEO_KINDS };
enum {
    RKE_NULL, RKE_NONE, RKE_CONSTANT, RKE_EXP_BASE, RKE_EXP_MEAN, RKE_EXP_BAD, RKE_LINEAR,
    RKE_TABLE, RKE_CALLBACK, RKE_BALANCE, RKE_DIFFUSIVE, RKE_KINDS
};
static const char *const RHEO_NAMES[RHEO_KINDS] = { "norem(q)", "norem(alpha,beta)", "mu(I)",
                                                    "custom Herschel-Bulkley", "preset" };
static const char *const RKE_NAMES[RKE_KINDS] = {
    "no type (NULL)", "none", "constant", "exponential(base)", "exponential(mean)",
    "exponential(both or neither)", "linear", "table", "callback", "balance", "diffusive"
};
static const char *const MODE_NAMES[8] = { "solve", "solve", "solve", "solve", "solve",
                                           "calibrate_angle", "fit", "column" };

/* Herschel-Bulkley with friction and an R thinning term, S = tau_y + b N +
 * K gdot^n - c sqrt(K R) (non-decreasing in gdot), and optional faults past
 * a shear rate: 1 the callback fails, 2 it returns NaN, 3 it returns inf,
 * 4 the law turns decreasing (a broken promise the engine must survive). */
typedef struct hb_law {
    double tau, friction, consistency, exponent, thinning;
    int fault;
    double fault_at;
} hb_law;

/* R = base exp(-z/depth), with faults past a height: 1 failure, 2 NaN,
 * 3 negative; or an interrupt raised after a number of calls. */
typedef struct rke_fn {
    double base, depth;
    int fault;
    double fault_at;
    long interrupt_after;
} rke_fn;

typedef void (*cleanup_fn)(void *);

typedef struct fuzz_case {
    int mode, rheo_kind, rke_kind, preset;
    ava_norem_params norem;
    ava_mu_i_params mu_i;
    ava_custom_params custom;
    hb_law hb;
    ava_rke_constant_params rke_constant;
    ava_rke_exponential_params rke_exp;
    ava_rke_linear_params rke_linear;
    ava_rke_table_params rke_table;
    ava_rke_callback_params rke_callback;
    rke_fn rfn;
    ava_rke_balance_params rke_balance;
    ava_rke_diffusive_params rke_diffusive;
    ava_problem pb;
    int use_err;
    ava_error err;
    volatile int interrupt;
    long calls;
    double *table_z, *table_v, *heights;
    const ava_column_params *column;    /* mode 7, for the report */
    /* every allocation of the input, freed after it (also after a skip) */
    struct { cleanup_fn fn; void *p; } cleanup[32];
    int ncleanup;
} fuzz_case;

static fuzz_case C;
static int verbose = -1;
static long budget_ms = 1000;
static volatile sig_atomic_t budget_hit;

static void on_budget(int sig)
{
    (void)sig;
    C.interrupt = 1;
    budget_hit = 1;
}


/* AVA_FUZZ_KNOWN=overflow,message (see the top of the file). */
static int tolerate_overflow, tolerate_message;
static unsigned long tolerated;
static jmp_buf skip_input;

/* Registers an allocation to free after the input; aborts on NULL (the
 * harness's own allocations are tiny). */
static void *keep(void *p, cleanup_fn fn)
{
    if (!p || C.ncleanup == (int)(sizeof C.cleanup / sizeof C.cleanup[0])) abort();
    C.cleanup[C.ncleanup].fn = fn;
    C.cleanup[C.ncleanup].p = p;
    C.ncleanup++;
    return p;
}
#define KEEP(p) keep((p), free)

static void free_profile(void *p) { ava_profile_free(p); }
static void free_run(void *p) { ava_column_free(p); }

static void print_case(FILE *f)
{
    const ava_problem *pb = &C.pb;
    char buf[AVA_MESSAGE_SIZE * 2];
    fprintf(f, "  mode %d (%s), rheology %s", C.mode, MODE_NAMES[C.mode], RHEO_NAMES[C.rheo_kind]);
    if (C.rheo_kind == RHEO_PRESET) fprintf(f, " %d", C.preset);
    fprintf(f, ", R %s\n", RKE_NAMES[C.rke_kind]);
    if (pb->rheology.type == &ava_norem_type) {
        const ava_norem_params *p = pb->rheology.params;
        fprintf(f, "  norem: cohesion %.17g friction %.17g friction_exponent %.17g viscosity %.17g\n"
                   "         exponent %.17g production_decay %.17g alpha %.17g beta %.17g\n",
                p->cohesion, p->friction, p->friction_exponent, p->viscosity, p->exponent,
                p->production_decay, p->alpha, p->beta);
    } else if (pb->rheology.type == &ava_mu_i_type) {
        const ava_mu_i_params *p = pb->rheology.params;
        fprintf(f, "  mu(I): mu_s %.17g mu_2 %.17g i0 %.17g grain_diameter %.17g particle_density %.17g\n",
                p->mu_s, p->mu_2, p->i0, p->grain_diameter, p->particle_density);
    } else if (pb->rheology.type == &ava_custom_type) {
        fprintf(f, "  custom: tau %.17g friction %.17g K %.17g n %.17g thinning %.17g fault %d at %.17g;"
                   " shear_rate_scale %.17g\n",
                C.hb.tau, C.hb.friction, C.hb.consistency, C.hb.exponent, C.hb.thinning, C.hb.fault,
                C.hb.fault_at, C.custom.shear_rate_scale);
    }
    switch (C.rke_kind) {
    case RKE_CONSTANT: fprintf(f, "  R constant %.17g\n", C.rke_constant.value); break;
    case RKE_EXP_BASE: case RKE_EXP_MEAN: case RKE_EXP_BAD:
        fprintf(f, "  R exponential base %.17g mean %.17g depth %.17g\n", C.rke_exp.base, C.rke_exp.mean,
                C.rke_exp.depth);
        break;
    case RKE_LINEAR: fprintf(f, "  R linear %.17g .. %.17g\n", C.rke_linear.base, C.rke_linear.top); break;
    case RKE_TABLE:
        fprintf(f, "  R table n %zu:", C.rke_table.n);
        for (size_t i = 0; i < C.rke_table.n; i++)
            fprintf(f, " (%.17g, %.17g)", C.rke_table.z[i], C.rke_table.value[i]);
        fprintf(f, "\n");
        break;
    case RKE_CALLBACK:
        fprintf(f, "  R callback base %.17g depth %.17g fault %d at %.17g interrupt after %ld\n",
                C.rfn.base, C.rfn.depth, C.rfn.fault, C.rfn.fault_at, C.rfn.interrupt_after);
        break;
    case RKE_BALANCE: fprintf(f, "  R balance alpha %.17g beta %.17g\n", C.rke_balance.alpha, C.rke_balance.beta); break;
    case RKE_DIFFUSIVE: {
        const ava_rke_diffusive_params *d = &C.rke_diffusive;
        fprintf(f, "  R diffusive alpha %.17g beta %.17g k %.17g base (%d, %.17g) top (%d, %.17g) cells %zu\n",
                d->alpha, d->beta, d->diffusivity, d->base.kind, d->base.value, d->top.kind, d->top.value,
                d->cells);
        break;
    }
    }
    fprintf(f, "  slope: angle %.17g deg height %.17g m density %.17g gravity %.17g\n", pb->slope.angle,
            pb->slope.height, pb->slope.density, pb->slope.gravity);
    fprintf(f, "  slip %.17g points %zu heights %s policy %d tolerance %.17g err %s\n", pb->slip, pb->points,
            pb->heights ? "given" : "uniform", pb->policy, pb->tolerance, C.use_err ? "given" : "NULL");
    if (C.column) {
        const ava_column_params *c = C.column;
        fprintf(f, "  column: alpha %.17g beta %.17g k_R %.17g k_T %.17g c %.17g\n"
                   "          R bc base (%d, %.17g) top (%d, %.17g), heat bc base (%d, %.17g) top (%d, %.17g)\n"
                   "          basal_law %d slip %.17g basal_friction %.17g basal_viscosity %.17g\n"
                   "          cells %zu duration %.17g output_every %.17g tolerance %.17g max_step %.17g\n"
                   "          max_steps %zu policy %d initial u %s R %s interrupt %s progress %s\n",
                c->alpha, c->beta, c->diffusivity, c->conductivity, c->heat_capacity, c->rke_base.kind,
                c->rke_base.value, c->rke_top.kind, c->rke_top.value, c->heat_base.kind, c->heat_base.value,
                c->heat_top.kind, c->heat_top.value, c->basal_law, c->slip, c->basal_friction,
                c->basal_viscosity, c->cells, c->duration, c->output_every, c->tolerance, c->max_step,
                c->max_steps, c->policy, c->initial_u ? "given" : "rest", c->initial_rke ? "given" : "0",
                c->interrupt ? "flag" : "none", c->progress ? "callback" : "none");
    }
    if (ava_rheology_check(&pb->rheology, NULL) == AVA_OK) {
        ava_rheology_describe(&pb->rheology, buf, sizeof buf);
        fprintf(f, "  law: %s\n", buf);
    }
    if (ava_rke_check(&pb->rke, NULL) == AVA_OK) {
        ava_rke_describe(&pb->rke, buf, sizeof buf);
        fprintf(f, "  R: %s\n", buf);
    }
}

#if defined(__GNUC__)
__attribute__((noreturn))
#endif
static void vfail(const char *kind, const char *fmt, va_list ap)
{
    fprintf(stderr, "\navashear fuzz: %s: ", kind);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    print_case(stderr);
    fflush(stderr);
    abort();
}

#if defined(__GNUC__)
__attribute__((noreturn))
#endif
static void skip(const char *fmt, va_list ap)
{
    if (verbose > 0) {
        fprintf(stderr, "fuzz: skipped as a known finding (AVA_FUZZ_KNOWN): ");
        vfprintf(stderr, fmt, ap);
        fprintf(stderr, "\n");
    }
    tolerated++;
    longjmp(skip_input, 1);
}

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2), noreturn))
#endif
static void fail(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (tolerate_overflow && fz_extreme_seen) skip(fmt, ap);
    vfail(fz_extreme_seen ? "invariant violated (input with extreme magnitudes)" : "invariant violated",
          fmt, ap);
}

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2), noreturn))
#endif
static void fail_nonfinite(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (tolerate_overflow) skip(fmt, ap);
    vfail("invariant violated (non-finite result)", fmt, ap);
}

#define REQUIRE(cond, ...) do { if (!(cond)) fail(__VA_ARGS__); } while (0)
/* A success must hold finite numbers: a separate class (finding F1). */
#define FINITE(cond, ...) do { if (!(cond)) fail_nonfinite(__VA_ARGS__); } while (0)

static ava_error *errp(void) { return C.use_err ? &C.err : NULL; }

/* A known status; a failure has a non-empty, terminated message. */
static void check_status(const char *what, int st)
{
    REQUIRE(st >= AVA_OK && st <= AVA_EINTR, "%s returned unknown status %d", what, st);
    REQUIRE(ava_strerror(st) && ava_strerror(st)[0], "ava_strerror(%d) is empty", st);
    if (verbose > 0)
        fprintf(stderr, "fuzz: %s -> %d (%s)%s%s\n", what, st, ava_strerror(st),
                st && C.use_err ? ": " : "", st && C.use_err ? C.err.message : "");
    if (st == AVA_OK || !C.use_err) return;
    REQUIRE(memchr(C.err.message, 0, sizeof C.err.message) != NULL, "%s: message not terminated", what);
    if (C.err.status != st || C.err.message[0] == 0) {
        if (tolerate_message) {
            tolerated++;
            longjmp(skip_input, 1);
        }
        REQUIRE(C.err.status == st, "%s returned %d but stored status %d (\"%s\")", what, st, C.err.status,
                C.err.message);
        REQUIRE(C.err.message[0] != 0, "%s returned %d (%s) with an empty message", what, st,
                ava_strerror(st));
    }
}

static int close_to(double a, double b, double rtol, double scale)
{
    return fabs(a - b) <= rtol * fmax(fmax(fabs(a), fabs(b)), scale) + 1e-250;
}

/* ---- callbacks ------------------------------------------------------------ */

static int hb_stress(void *ud, double gdot, double N, double R, double *S)
{
    const hb_law *p = ud;
    if (++C.calls > CALL_BUDGET) return 1;      /* work bound: reported as a callback failure */
    if (p->fault && gdot > p->fault_at) {
        switch (p->fault) {
        case 1: return 7;
        case 2: *S = NAN; return 0;
        case 3: *S = INFINITY; return 0;
        case 4: *S = p->tau - p->consistency * (gdot - p->fault_at); return 0;
        }
    }
    *S = p->tau + p->friction * N + p->consistency * pow(gdot, p->exponent) -
         p->thinning * sqrt(p->consistency * R);
    return 0;
}

static int rke_value(void *ud, double z, double *R)
{
    const rke_fn *p = ud;
    if (++C.calls > CALL_BUDGET) return 1;
    if (p->interrupt_after > 0 && C.calls >= p->interrupt_after) C.interrupt = 1;
    if (p->fault && z > p->fault_at) {
        switch (p->fault) {
        case 1: return 3;
        case 2: *R = NAN; return 0;
        case 3: *R = -1; return 0;
        }
    }
    *R = p->base * exp(-z / p->depth);
    return 0;
}

/* ---- decoding --------------------------------------------------------------- */

static void decode_norem(fz_reader *r, ava_norem_params *p, int with_alpha)
{
    *p = ava_norem_defaults();
    p->cohesion = fz_real_d(r, 0, 5000, 0);
    p->friction = fz_real_d(r, 0, 1.5, 0.25);
    p->friction_exponent = fz_real_d(r, 0.2, 3, 1);
    p->viscosity = fz_log_d(r, 1e-2, 1e5, 200);
    p->exponent = fz_real_d(r, 0.3, 3, 1);
    if (with_alpha) {
        p->alpha = fz_real(r, 0, 1);
        p->beta = fz_log_d(r, 1e-4, 100, 1);
        int q = fz_below(r, 4);   /* production_decay: NaN, consistent, or anything */
        p->production_decay = q < 2 ? NAN : q == 2 ? p->beta / (1 - p->alpha) : fz_log(r, 1e-4, 100);
    } else {
        p->production_decay = fz_log_d(r, 1e-4, 100, 1);
        p->alpha = p->beta = NAN;
    }
}

static void decode_rheology(fz_reader *r)
{
    ava_problem *pb = &C.pb;
    C.rheo_kind = fz_below(r, RHEO_KINDS);
    switch (C.rheo_kind) {
    case RHEO_NOREM_Q:
    case RHEO_NOREM_AB:
        decode_norem(r, &C.norem, C.rheo_kind == RHEO_NOREM_AB);
        pb->rheology.type = &ava_norem_type;
        pb->rheology.params = &C.norem;
        break;
    case RHEO_MU_I:
        C.mu_i = ava_mu_i_defaults();
        C.mu_i.mu_s = fz_real_d(r, 0, 1, C.mu_i.mu_s);
        C.mu_i.mu_2 = fz_real_d(r, 0, 2, C.mu_i.mu_2);
        C.mu_i.i0 = fz_log_d(r, 1e-3, 10, C.mu_i.i0);
        C.mu_i.grain_diameter = fz_log_d(r, 1e-4, 0.1, C.mu_i.grain_diameter);
        C.mu_i.particle_density = fz_log_d(r, 100, 3000, C.mu_i.particle_density);
        pb->rheology.type = &ava_mu_i_type;
        pb->rheology.params = &C.mu_i;
        break;
    case RHEO_CUSTOM:
        C.hb.tau = fz_real_d(r, 0, 2000, 0);
        C.hb.friction = fz_real_d(r, 0, 1, 0.2);
        C.hb.consistency = fz_log_d(r, 1e-2, 1e4, 200);
        C.hb.exponent = fz_real_d(r, 0.2, 3, 1);
        C.hb.thinning = fz_real_d(r, 0, 2, 0);
        C.hb.fault = fz_u8(r) >= 224 ? 1 + fz_below(r, 4) : 0;
        C.hb.fault_at = C.hb.fault ? fz_log(r, 1e-3, 1e3) : 0;
        C.custom = ava_custom_defaults();
        C.custom.stress = fz_u8(r) == 255 ? NULL : hb_stress;   /* no function: EINVAL */
        C.custom.userdata = &C.hb;
        C.custom.label = fz_u8(r) & 1 ? "Herschel-Bulkley (fuzz)" : NULL;
        C.custom.shear_rate_scale = fz_log_d(r, 1e-6, 1e6, 1);
        pb->rheology.type = &ava_custom_type;
        pb->rheology.params = &C.custom;
        break;
    default:
        C.preset = fz_below(r, 6);
        switch (C.preset) {
        case 0: C.norem = ava_norem_defaults(); break;
        case 1: C.norem = ava_newtonian_defaults(); break;
        case 2: C.norem = ava_bingham_defaults(); break;
        case 3: C.norem = ava_coulomb_viscous_defaults(); break;
        case 4: C.norem = ava_bagnold_defaults(); break;
        default: C.norem = ava_buser_bartelt_defaults(); break;
        }
        pb->rheology.type = &ava_norem_type;
        pb->rheology.params = &C.norem;
        break;
    }
}

static void decode_bc(fz_reader *r, ava_bc *bc, double lo, double hi)
{
    int k = fz_u8(r);
    bc->kind = k < 128 ? AVA_BC_FLUX : k < 250 ? AVA_BC_VALUE : k;   /* k >= 250: invalid kind */
    bc->value = bc->kind == AVA_BC_FLUX ? fz_real_d(r, lo, hi, 0) : fz_real(r, 0, hi);
}

static void decode_rke(fz_reader *r, double h)
{
    ava_problem *pb = &C.pb;
    const void *params = NULL;
    const ava_rke_type *type = NULL;
    C.rke_kind = fz_below(r, RKE_KINDS);
    switch (C.rke_kind) {
    case RKE_NULL: break;
    case RKE_NONE: type = &ava_rke_none_type; break;
    case RKE_CONSTANT:
        C.rke_constant.value = fz_real(r, 0, 5000);
        type = &ava_rke_constant_type;
        params = &C.rke_constant;
        break;
    case RKE_EXP_BASE: case RKE_EXP_MEAN: case RKE_EXP_BAD:
        C.rke_exp = ava_rke_exponential_defaults();
        C.rke_exp.base = C.rke_kind == RKE_EXP_MEAN ? NAN : fz_log_d(r, 1, 1e5, 2000);
        C.rke_exp.mean = C.rke_kind == RKE_EXP_BASE ? NAN : fz_log_d(r, 1, 1e5, 700);
        if (C.rke_kind == RKE_EXP_BAD && fz_u8(r) & 1) C.rke_exp.base = C.rke_exp.mean = NAN;
        C.rke_exp.depth = fz_log_d(r, 1e-3, 100, 0.24);
        type = &ava_rke_exponential_type;
        params = &C.rke_exp;
        break;
    case RKE_LINEAR:
        C.rke_linear.base = fz_real(r, 0, 5000);
        C.rke_linear.top = fz_real(r, 0, 5000);
        type = &ava_rke_linear_type;
        params = &C.rke_linear;
        break;
    case RKE_TABLE: {
        size_t n = 2 + (size_t)fz_below(r, MAX_TABLE - 1);
        int layout = fz_u8(r);        /* < 200: covers [0, h] in order; else anything */
        C.table_z = KEEP(malloc(n * sizeof(double)));
        C.table_v = KEEP(malloc(n * sizeof(double)));
        for (size_t i = 0; i < n; i++) {
            if (layout < 200) {
                double frac = ((double)i + (i > 0 && i + 1 < n ? fz_unit(r) - 0.5 : 0)) / (double)(n - 1);
                C.table_z[i] = (i + 1 == n ? 1.0 + (layout & 1 ? 0.25 : 0) : frac) * (isfinite(h) ? h : 1);
            } else {
                C.table_z[i] = fz_real(r, -1, 5);
            }
            C.table_v[i] = fz_real(r, 0, 5000);
        }
        C.rke_table.n = layout == 255 ? (size_t)fz_below(r, 2) : n;   /* n = 0 or 1: EINVAL */
        C.rke_table.z = C.table_z;
        C.rke_table.value = C.table_v;
        type = &ava_rke_table_type;
        params = &C.rke_table;
        break;
    }
    case RKE_CALLBACK: {
        int f = fz_u8(r);
        C.rfn.base = fz_log_d(r, 1, 1e4, 1500);
        C.rfn.depth = fz_log_d(r, 1e-3, 10, 0.2);
        C.rfn.fault = f >= 224 ? 1 + f % 3 : 0;
        C.rfn.fault_at = C.rfn.fault ? fz_real(r, 0, isfinite(h) ? h : 1) : 0;
        C.rfn.interrupt_after = (f >= 192 && f < 224) ? 1 + fz_u16(r) : 0;
        C.rke_callback.fn = rke_value;
        C.rke_callback.userdata = &C.rfn;
        C.rke_callback.label = f & 1 ? "fuzz R(z)" : NULL;
        type = &ava_rke_callback_type;
        params = &C.rke_callback;
        break;
    }
    case RKE_BALANCE:
        C.rke_balance.alpha = fz_real(r, 0, 1);
        C.rke_balance.beta = fz_log_d(r, 1e-3, 100, 1);
        type = &ava_rke_balance_type;
        params = &C.rke_balance;
        break;
    default: {
        ava_rke_diffusive_params *d = &C.rke_diffusive;
        *d = ava_rke_diffusive_defaults();
        d->alpha = fz_real(r, 0, 1);
        d->beta = fz_log_d(r, 1e-3, 100, 1);
        d->diffusivity = fz_log_d(r, 1e-6, 10, 0.01);
        decode_bc(r, &d->base, -1e4, 1e4);
        decode_bc(r, &d->top, -1e4, 1e4);
        int c = fz_u8(r);
        d->cells = c < 250 ? 8 + (size_t)(c % (MAX_DIFFUSIVE_CELLS - 7)) : (size_t)(c - 250);  /* 0..5: EINVAL */
        type = &ava_rke_diffusive_type;
        params = &C.rke_diffusive;
        break;
    }
    }
    if (type && type->params_size && fz_u8(r) == 255) params = NULL;   /* no parameters: EINVAL */
    pb->rke.type = type;
    pb->rke.params = params;
}

static void decode_slope(fz_reader *r, ava_slope *s)
{
    *s = ava_slope_defaults();
    s->angle = fz_real_d(r, 0, 90, 30);
    s->height = fz_log_d(r, 1e-3, 100, 2);
    s->density = fz_log_d(r, 10, 3000, 350);
    s->gravity = fz_log_d(r, 0.1, 100, 9.81);
}

/* Output heights: uniform, or given (valid, or broken in one of a few ways). */
static void decode_heights(fz_reader *r)
{
    ava_problem *pb = &C.pb;
    int k = fz_u8(r);
    if (k < 224 || pb->points < 2) return;
    double h = pb->slope.height;
    size_t n = pb->points;
    C.heights = KEEP(malloc(n * sizeof(double)));
    for (size_t i = 0; i < n; i++) {
        double t = ((double)i + (i > 0 && i + 1 < n ? 0.9 * (fz_unit(r) - 0.5) : 0)) / (double)(n - 1);
        C.heights[i] = i + 1 == n ? h : t * h;
    }
    switch (k % 4) {
    case 1: C.heights[n / 2] = C.heights[0]; break;     /* not increasing (or not from 0) */
    case 2: C.heights[n - 1] = 2 * h; break;            /* not ending at h */
    case 3: C.heights[fz_below(r, (int)(n > 255 ? 255 : n))] = NAN; break;
    }
    pb->heights = C.heights;
}

static void decode_problem(fz_reader *r, size_t max_points)
{
    ava_problem *pb = &C.pb;
    *pb = ava_problem_defaults();
    decode_rheology(r);
    decode_slope(r, &pb->slope);
    decode_rke(r, pb->slope.height);
    pb->slip = fz_real_d(r, -5, 20, 0);
    unsigned pts = fz_u16(r);
    if (pb->rheology.type == &ava_custom_type || C.rke_kind == RKE_CALLBACK)
        max_points = max_points < MAX_POINTS_CALLBACK ? max_points : MAX_POINTS_CALLBACK;
    pb->points = pts >= 65000 ? pts - 65000 : 2 + pts % (max_points - 1);   /* 0, 1: EINVAL */
    decode_heights(r);
    int pol = fz_u8(r);
    pb->policy = pol < 250 ? pol % 3 : pol == 250 ? -1 : 3;
    pb->tolerance = fz_log_d(r, 1e-14, 1e-2, 1e-10);
    int flags = fz_u8(r);
    C.use_err = flags != 255;
    /* the interrupt flag: raised by the CPU budget, by the R callback,
     * or from the start (AVA_EINTR or a status of the checks before) */
    pb->interrupt = &C.interrupt;
    if (flags >= 240 && flags < 255) C.interrupt = 1;
}

/* ---- checks of results ------------------------------------------------------ */

static void check_profile(const char *what, const ava_problem *pb, const ava_profile *p)
{
    size_t n = pb->points;
    double h = pb->slope.height, u0 = pb->slip;
    REQUIRE(p->points == n, "%s: %zu points for %zu asked", what, p->points, n);
    double umin = INFINITY, umax = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        FINITE(isfinite(p->z[i]) && isfinite(p->u[i]) && isfinite(p->shear_rate[i]) &&
                    isfinite(p->rke[i]) && isfinite(p->stress[i]) && isfinite(p->normal_stress[i]) &&
                    isfinite(p->mprime[i]),
                "%s: non-finite value at point %zu: z %g u %g gdot %g R %g S %g N %g m' %g", what, i,
                p->z[i], p->u[i], p->shear_rate[i], p->rke[i], p->stress[i], p->normal_stress[i],
                p->mprime[i]);
        REQUIRE(p->shear_rate[i] >= 0, "%s: gdot[%zu] = %g < 0", what, i, p->shear_rate[i]);
        REQUIRE(p->rke[i] >= 0, "%s: R[%zu] = %g < 0", what, i, p->rke[i]);
        REQUIRE(p->stress[i] >= 0 && p->normal_stress[i] >= 0, "%s: S[%zu] = %g, N = %g: negative", what,
                i, p->stress[i], p->normal_stress[i]);
        REQUIRE(p->state[i] <= AVA_STATE_OVERTHIN, "%s: state[%zu] = %d", what, i, p->state[i]);
        REQUIRE(pb->policy == AVA_POLICY_ALLOW || p->state[i] != AVA_STATE_OVERTHIN,
                "%s: point %zu thinned beyond m under policy %d", what, i, pb->policy);
        if (i > 0) {
            REQUIRE(p->z[i] >= p->z[i - 1], "%s: z[%zu] = %g below z[%zu] = %g", what, i, p->z[i], i - 1,
                    p->z[i - 1]);
            /* gdot >= 0, so u never decreases */
            REQUIRE(p->u[i] >= p->u[i - 1], "%s: u[%zu] = %.17g below u[%zu] = %.17g with gdot >= 0", what,
                    i, p->u[i], i - 1, p->u[i - 1]);
        }
        umin = fmin(umin, p->u[i]);
        umax = fmax(umax, p->u[i]);
    }
    REQUIRE(p->z[0] == 0 && p->z[n - 1] == h, "%s: heights run from %g to %g, not 0 to h = %g", what,
            p->z[0], p->z[n - 1], h);
    REQUIRE(p->u[0] == u0, "%s: u(0) = %.17g but slip = %.17g", what, p->u[0], u0);
    REQUIRE(p->surface_velocity == p->u[n - 1], "%s: surface velocity %.17g but u[last] = %.17g", what,
            p->surface_velocity, p->u[n - 1]);

    double slack = 1e-9 * fmax(fabs(umin), fabs(umax)) + 1e-300;
    FINITE(isfinite(p->mean_velocity), "%s: mean velocity %g", what, p->mean_velocity);
    REQUIRE(p->mean_velocity >= umin - slack && p->mean_velocity <= umax + slack,
            "%s: mean velocity %.17g outside [min u, max u] = [%.17g, %.17g]", what, p->mean_velocity, umin,
            umax);
    FINITE(isfinite(p->mean_rke), "%s: mean R = %g", what, p->mean_rke);
    REQUIRE(p->mean_rke >= 0, "%s: mean R = %g", what, p->mean_rke);
    REQUIRE(p->basal_shear_rate == p->shear_rate[0],
            "%s: basal shear rate %g vs gdot[0] %g", what, p->basal_shear_rate, p->shear_rate[0]);
    REQUIRE(p->plug_thickness >= 0 && p->plug_thickness <= h, "%s: plug thickness %g outside [0, %g]", what,
            p->plug_thickness, h);
    REQUIRE(p->overthin_thickness >= 0 && p->overthin_thickness <= h * (1 + 1e-9),
            "%s: overthin thickness %g outside [0, %g]", what, p->overthin_thickness, h);
    REQUIRE(pb->policy == AVA_POLICY_ALLOW || p->overthin_thickness == 0,
            "%s: overthin thickness %g under policy %d", what, p->overthin_thickness, pb->policy);

    /* Energy: int S gdot dz = int rho g sin(phi) u dz - S(0) u0 */
    double D = p->dissipation, G = p->gravity_work, B = p->basal_work;
    FINITE(isfinite(D) && isfinite(G) && isfinite(B), "%s: dissipation %g, gravity work %g, basal work %g",
            what, D, G, B);
    REQUIRE(D >= 0, "%s: dissipation %g < 0", what, D);
    double escale = fmax(fmax(fabs(D), fabs(G)), fabs(B));
    REQUIRE(fabs(D - (G - B)) <= ENERGY_RTOL * escale + 1e-250,
            "%s: energy invariant: dissipation %.17g vs gravity work - basal work %.17g - %.17g = %.17g "
            "(relative %.3g)", what, D, G, B, G - B, fabs(D - (G - B)) / escale);
    if (p->mean_velocity != 0) {
        REQUIRE(!isnan(p->surface_factor) && !isnan(p->shear_factor),
                "%s: shape factors NaN with U_m = %g: surface %g shear %g", what, p->mean_velocity,
                p->surface_factor, p->shear_factor);
    }
    REQUIRE(p->unresolved <= p->panels, "%s: %zu unresolved of %zu panels", what, p->unresolved, p->panels);

    /* The Norem split, eqs. 33-35: viscous + yield = (1 - alpha) S gdot, random = beta R. */
    if (pb->rheology.type == &ava_norem_type) {
        const ava_norem_params *q = pb->rheology.params;
        double alpha = isnan(q->alpha) ? 0 : q->alpha;
        double beta = isnan(q->beta) ? ava_norem_production_decay(q) : q->beta;
        double v = p->dissipation_viscous, y = p->dissipation_yield, rr = p->dissipation_random;
        FINITE(isfinite(v) && isfinite(y) && isfinite(rr), "%s: split %g %g %g", what, v, y, rr);
        REQUIRE(close_to(v + y, (1 - alpha) * D, ENERGY_RTOL, fabs(v) + fabs(y)),
                "%s: viscous %.17g + yield %.17g != (1 - alpha) dissipation %.17g", what, v, y,
                (1 - alpha) * D);
        double expect = p->mean_rke == 0 ? 0 : beta * (h * p->mean_rke);
        REQUIRE(close_to(rr, expect, ENERGY_RTOL, 0), "%s: random dissipation %.17g != beta h R_m = %.17g",
                what, rr, expect);
    }
}

/* Interpolation at a height inside (finite) and outside (EINVAL). */
static void check_at(fz_reader *r, const ava_profile *p, double h)
{
    double u = NAN, z = fz_real(r, -0.1 * h, 1.1 * h);
    int st = ava_profile_at(p, z, &u, errp());
    check_status("ava_profile_at", st);
    if (z >= 0 && z <= h) {
        REQUIRE(st == AVA_OK, "ava_profile_at(z = %g in [0, %g]) failed", z, h);
        FINITE(isfinite(u), "ava_profile_at(z = %g) = %g", z, u);
    } else {
        REQUIRE(st == AVA_EINVAL, "ava_profile_at(z = %g outside [0, %g]) returned %d", z, h, st);
    }
}

/* Describe into a buffer of random size (0 .. 96), heap-allocated so that
 * AddressSanitizer sees any write past it. */
static void check_describe(fz_reader *r)
{
    size_t size = (size_t)fz_below(r, 97);
    /* Only parameter sets that pass their check: describing unchecked ones
     * reads through NULL or before a table (finding F3). */
    if (ava_rheology_check(&C.pb.rheology, NULL) || ava_rke_check(&C.pb.rke, NULL)) return;
    char *buf = KEEP(malloc(size ? size : 1));
    int n = ava_rheology_describe(&C.pb.rheology, buf, size);
    REQUIRE(n > 0, "rheology describe returned %d", n);
    if (size) REQUIRE(memchr(buf, 0, size) != NULL, "rheology describe: not terminated in %zu bytes", size);
    n = ava_rke_describe(&C.pb.rke, buf, size);
    REQUIRE(n > 0, "rke describe returned %d", n);
    if (size) REQUIRE(memchr(buf, 0, size) != NULL, "rke describe: not terminated in %zu bytes", size);
}

/* ---- modes -------------------------------------------------------------------- */

static void run_solve(fz_reader *r)
{
    ava_problem *pb = &C.pb;
    int cap_mode = fz_u8(r);
    size_t cap = pb->points;
    if (cap_mode >= 248 && cap > 2) cap -= 1;     /* too small: EINVAL */
    check_describe(r);
    ava_profile *p = keep(ava_profile_alloc(cap < 2 ? 2 : cap), free_profile);
    if (cap_mode == 247) {   /* no profile at all */
        int st = ava_solve(pb, NULL, errp());
        check_status("ava_solve(NULL profile)", st);
        REQUIRE(st == AVA_EINVAL, "ava_solve without a profile returned %d", st);
    }
    int count = 0;
    int st = ava_branch_count(pb, &count, errp());
    check_status("ava_branch_count", st);
    if (st == AVA_OK) REQUIRE(count >= 1 && count <= 3, "ava_branch_count = %d", count);
    int nb = st == AVA_OK ? count : 1;
    for (int b = 0; b < nb; b++) {
        char what[64];
        snprintf(what, sizeof what, "ava_solve_branch(%d)", b);
        st = ava_solve_branch(pb, b, p, errp());
        check_status(what, st);
        if (st != AVA_OK) {
            REQUIRE(p->points == 0, "%s failed (%d) but left %zu points", what, st, p->points);
            continue;
        }
        REQUIRE(pb->points <= cap, "%s succeeded with points %zu > capacity %zu", what, pb->points, cap);
        check_profile(what, pb, p);
        check_at(r, p, pb->slope.height);
        if (b == 0 && cap_mode < 16 && C.calls < CALL_BUDGET / 2) {
            /* the same problem solved again gives the same numbers, bit for bit */
            double m = p->mean_velocity, d = p->dissipation;
            int st2 = ava_solve_branch(pb, 0, p, errp());
            if (C.calls <= CALL_BUDGET && !C.interrupt) {
                REQUIRE(st2 == AVA_OK, "second solve of the same problem returned %d", st2);
                REQUIRE(p->mean_velocity == m && p->dissipation == d,
                        "second solve differs: U_m %.17g vs %.17g, dissipation %.17g vs %.17g",
                        p->mean_velocity, m, p->dissipation, d);
            }
        }
    }
    if (st == AVA_OK && count >= 1) {
        st = ava_solve_branch(pb, count, p, errp());
        check_status("ava_solve_branch(count)", st);
        REQUIRE(st != AVA_OK, "branch %d of %d solved", count, count);
    }
}

static void run_calibrate(fz_reader *r)
{
    ava_problem *pb = &C.pb;
    double target = fz_real(r, -2, 40);
    double atol = fz_log_d(r, 1e-12, 1, 0);
    double angle = NAN;
    int null_work = fz_u8(r) == 255;
    ava_profile *work = keep(ava_profile_alloc(pb->points < 2 ? 2 : pb->points), free_profile);
    int st = ava_calibrate_angle(pb, target, atol, &angle, null_work ? NULL : work, errp());
    check_status("ava_calibrate_angle", st);
    if (st == AVA_OK) {
        REQUIRE(!null_work, "calibrate_angle succeeded without a work profile");
        REQUIRE(angle > 0 && angle < 90, "calibrated angle %.17g outside (0, 90)", angle);
        ava_problem at = *pb;
        at.slope.angle = angle;
        check_profile("calibrated profile", &at, work);
        REQUIRE(fabs(work->mean_velocity - target) <= 1.000001e-6 * fmax(fabs(target), 1e-3),
                "calibrated U_m %.17g != target %.17g at %.17g deg", work->mean_velocity, target, angle);
    }
}

static double *param_slot(int q)
{
    switch (q) {
    case AVA_FIT_FRICTION: return &C.norem.friction;
    case AVA_FIT_PRODUCTION_DECAY: return &C.norem.production_decay;
    case AVA_FIT_VISCOSITY: return &C.norem.viscosity;
    case AVA_FIT_COHESION: return &C.norem.cohesion;
    case AVA_FIT_RKE_LEVEL: return isnan(C.rke_exp.base) ? &C.rke_exp.mean : &C.rke_exp.base;
    case AVA_FIT_RKE_DEPTH: return &C.rke_exp.depth;
    case AVA_FIT_SLIP: return &C.pb.slip;
    case AVA_FIT_ANGLE: return &C.pb.slope.angle;
    }
    return NULL;
}

static void report_tolerated(void)
{
    if (tolerated)
        fprintf(stderr, "fuzz_engine: %lu inputs skipped as known findings (AVA_FUZZ_KNOWN=%s)\n", tolerated,
                getenv("AVA_FUZZ_KNOWN"));
}

static void run_fit(fz_reader *r)
{
    ava_problem *pb = &C.pb;
    double h = pb->slope.height;
    size_t n = 2 + (size_t)fz_below(r, MAX_FIT_DATA - 1);
    double *z = KEEP(malloc(n * sizeof(double))), *u = KEEP(malloc(n * sizeof(double)));
    double *sigma = fz_u8(r) < 64 ? KEEP(malloc(n * sizeof(double))) : NULL;
    double *resid = KEEP(malloc(n * sizeof(double))), *fitted = KEEP(malloc(n * sizeof(double)));

    /* data: the model at the data heights, with noise, or anything */
    ava_profile *truth = keep(ava_profile_alloc(pb->points < 2 ? 2 : pb->points), free_profile);
    int have = ava_solve(pb, truth, NULL) == AVA_OK;
    double noise = fz_real_d(r, 0, 0.2, 0.02);
    for (size_t i = 0; i < n; i++) {
        double t = fz_unit(r), m = 0;
        z[i] = fz_u8(r) == 255 ? fz_special(r, fz_below(r, FZ_NSPECIAL)) : t * (isfinite(h) ? h : 1);
        if (have && ava_profile_at(truth, z[i], &m, NULL) == AVA_OK)
            u[i] = m * (1 + noise * (fz_unit(r) - 0.5));
        else
            u[i] = fz_real(r, -1, 30);
        if (sigma) sigma[i] = fz_log_d(r, 1e-3, 1, 0.05);
    }
    ava_data data = { fz_u8(r) == 255 ? 0 : n, z, u, sigma };

    /* the options: 1-3 parameters, start and bounds around the truth */
    ava_fit_options opt = ava_fit_options_defaults();
    int nf = fz_u8(r);
    opt.nfree = nf < 240 ? 1 + nf % 3 : nf - 240 - 4;     /* -4 .. 11: some invalid */
    for (int k = 0; k < opt.nfree && k < AVA_FIT_NPARAMS; k++) {
        int q = fz_u8(r);
        opt.free[k] = q < 248 ? q % AVA_FIT_NPARAMS : q - 250;   /* -2 .. 5 */
        if (opt.free[k] < 0 || opt.free[k] >= AVA_FIT_NPARAMS) continue;
        double *s = param_slot(opt.free[k]), x = s ? *s : 0;
        int how = fz_u8(r);
        if (how >= 128) opt.start[opt.free[k]] = x * (0.5 + fz_unit(r));
        if (how & 1) opt.lower[opt.free[k]] = fz_real_d(r, -1, 0, 0) * (1 + fabs(x));
        if (how & 2) opt.upper[opt.free[k]] = (1 + fabs(x)) * fz_real_d(r, 1, 4, 2);
        if ((how & 12) == 12) opt.start[opt.free[k]] = fz_special(r, fz_below(r, FZ_NSPECIAL));
    }
    /* the fit starts from the problem perturbed: move the first free one */
    if (opt.nfree >= 1 && opt.free[0] >= 0 && opt.free[0] < AVA_FIT_NPARAMS && param_slot(opt.free[0]))
        *param_slot(opt.free[0]) *= fz_real_d(r, 0.7, 1.3, 1.1);
    opt.max_iterations = 1 + (size_t)fz_below(r, 20);
    opt.xtol = fz_log_d(r, 1e-15, 1e-2, opt.xtol);
    opt.gtol = fz_log_d(r, 1e-15, 1e-2, opt.gtol);
    opt.ftol = fz_log_d(r, 1e-15, 1e-2, opt.ftol);
    int arrays = fz_u8(r);

    ava_fit_result res;
    memset(&res, 0xA5, sizeof res);
    int st = ava_fit(pb, &data, &opt, &res, arrays & 1 ? resid : NULL, arrays & 2 ? fitted : NULL, errp());
    check_status("ava_fit", st);
    if (st == AVA_OK || st == AVA_ENOCONV) {
        if (st == AVA_OK || res.nfree > 0) {
            REQUIRE(memchr(res.message, 0, sizeof res.message) && memchr(res.warning, 0, sizeof res.warning),
                    "fit: message or warning not terminated");
            REQUIRE(res.message[0], "fit returned %d with an empty res.message", st);
        }
    }
    if (st == AVA_OK) {
        REQUIRE(res.nfree == opt.nfree && res.converged, "fit: nfree %d (asked %d), converged %d", res.nfree,
                opt.nfree, res.converged);
        FINITE(isfinite(res.chi2), "fit: chi2 = %g", res.chi2);
        REQUIRE(res.chi2 >= 0, "fit: chi2 = %g", res.chi2);
        REQUIRE(isnan(res.r_squared) || res.r_squared <= 1 + 1e-12, "fit: R^2 = %g", res.r_squared);
        for (int k = 0; k < res.nfree; k++) {
            int q = opt.free[k];
            double lo = isnan(opt.lower[q]) ? -INFINITY : opt.lower[q];
            double hi = isnan(opt.upper[q]) ? INFINITY : opt.upper[q];
            FINITE(isfinite(res.values[k]), "fit: %s = %g", ava_fit_param_name(q), res.values[k]);
            /* x = lo + (hi - lo)/(1 + exp(-t)) can round past hi by an ulp
             * or two (finding F4): that much is allowed */
            double ulps = 8 * DBL_EPSILON * (fabs(lo) + fabs(hi));
            REQUIRE(res.values[k] >= lo && res.values[k] <= hi + (isfinite(lo) ? ulps : 0),
                    "fit: %s = %.17g outside its bounds [%g, %g]", ava_fit_param_name(q), res.values[k], lo, hi);
            REQUIRE(!(res.errors[k] < 0), "fit: error of %s = %g", ava_fit_param_name(q), res.errors[k]);
        }
        for (size_t i = 0; i < data.n; i++) {
            if (arrays & 1) FINITE(isfinite(resid[i]), "fit: residual[%zu] = %g", i, resid[i]);
            if (arrays & 2) FINITE(isfinite(fitted[i]), "fit: fitted[%zu] = %g", i, fitted[i]);
            if ((arrays & 3) == 3)
                REQUIRE(close_to(resid[i], u[i] - fitted[i], 1e-9, fabs(u[i])),
                        "fit: residual[%zu] %.17g != u - fitted = %.17g", i, resid[i], u[i] - fitted[i]);
        }
    }
}

typedef struct col_progress {
    size_t samples, stop_after;
    int by_return;     /* stop by the return value, else by the interrupt flag */
    double last_t;
} col_progress;

static int on_progress(void *ud, double t, double duration)
{
    col_progress *cp = ud;
    FINITE(isfinite(t), "column progress: t = %g", t);
    REQUIRE(t >= cp->last_t && t <= duration * (1 + 1e-9),
            "column progress: t = %.17g after %.17g, duration %.17g", t, cp->last_t, duration);
    cp->last_t = t;
    if (++cp->samples < cp->stop_after) return 0;
    if (cp->by_return) return 1;
    C.interrupt = 1;
    return 0;
}

static void check_column(const ava_column_params *p, const ava_column_run *run, int st)
{
    size_t M = p->cells;
    double h = p->slope.height;
    REQUIRE(run->samples >= 1 && run->samples <= run->capacity, "column: %zu samples, capacity %zu",
            run->samples, run->capacity);
    REQUIRE(run->status == st || st == AVA_OK, "column: run status %d, returned %d", run->status, st);
    const ava_column_sample *last = &run->series[run->samples - 1];
    if (st == AVA_OK)
        REQUIRE(fabs(last->time - p->duration) <= 1e-9 * p->duration,
                "column: last sample at %.17g s, duration %.17g s", last->time, p->duration);
    for (size_t k = 0; k < run->samples; k++) {
        const ava_column_sample *s = &run->series[k];
        const double *u = run->u + k * (M + 1);
        double umin = INFINITY, umax = -INFINITY;
        REQUIRE(k == 0 || s->time >= run->series[k - 1].time, "column: sample %zu at %.17g s before %.17g s",
                k, s->time, run->series[k - 1].time);
        double f[] = { s->time, s->mean_velocity, s->surface_velocity, s->basal_velocity, s->mean_rke,
                       s->plug_thickness, s->kinetic, s->random, s->heat, s->gravity_work, s->basal_work,
                       s->rke_inflow, s->rke_top_outflow, s->heat_inflow, s->residual };
        for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
            FINITE(isfinite(f[i]), "column: sample %zu field %zu = %g", k, i, f[i]);
        FINITE(!isnan(s->penetration_depth), "column: sample %zu penetration depth NaN", k);
        REQUIRE(s->penetration_depth >= 0,
                "column: sample %zu penetration depth %g", k, s->penetration_depth);
        for (size_t j = 0; j <= M; j++) {
            FINITE(isfinite(u[j]), "column: sample %zu u[%zu] = %g", k, j, u[j]);
            umin = fmin(umin, u[j]);
            umax = fmax(umax, u[j]);
        }
        for (size_t j = 0; j < M; j++) {
            double R = run->rke[k * M + j];
            FINITE(isfinite(R), "column: sample %zu R[%zu] = %g", k, j, R);
            REQUIRE(R >= 0, "column: sample %zu R[%zu] = %g", k, j, R);
            FINITE(isfinite(run->shear_rate[k * M + j]) && isfinite(run->stress[k * M + j]) &&
                        isfinite(run->temperature[k * M + j]),
                    "column: sample %zu cell %zu: gdot %g S %g T %g", k, j, run->shear_rate[k * M + j],
                    run->stress[k * M + j], run->temperature[k * M + j]);
        }
        double slack = 1e-9 * fmax(fabs(umin), fabs(umax)) + 1e-300;
        REQUIRE(s->mean_velocity >= umin - slack && s->mean_velocity <= umax + slack,
                "column: sample %zu mean velocity %.17g outside [%.17g, %.17g]", k, s->mean_velocity, umin,
                umax);
        REQUIRE(s->surface_velocity == u[M] && s->basal_velocity == u[0],
                "column: sample %zu surface/basal velocity differ from u", k);
        REQUIRE(s->plug_thickness >= 0 && s->plug_thickness <= h * (1 + 1e-12),
                "column: sample %zu plug %g outside [0, %g]", k, s->plug_thickness, h);
        REQUIRE(s->kinetic >= 0 && s->random >= 0 && s->mean_rke >= 0, "column: sample %zu K %g R %g", k,
                s->kinetic, s->random);
    }
    /* Energy (eq. 19): the residual is backward Euler's own dissipation,
     * so it does not create energy (beyond 1e-4 of the turnover and the
     * creep allowance below), unless R is clipped at 0 where a prescribed outflow
     * drains more than there is (checked only without outflows: every
     * boundary a flux >= 0). */
    double scale = fabs(last->kinetic) + fabs(last->random) + fabs(last->heat) + fabs(last->gravity_work) +
                   fabs(last->basal_work) + fabs(last->rke_inflow) + fabs(last->heat_inflow);
    const ava_bc *bcs[4] = { &p->rke_base, &p->rke_top, &p->heat_base, &p->heat_top };
    int no_outflow = 1;
    for (int i = 0; i < 4; i++) no_outflow &= bcs[i]->kind == AVA_BC_FLUX && bcs[i]->value >= 0;
    if (verbose > 0)
        fprintf(stderr, "fuzz: column energy residual %.6g of scale %.6g (%.3g)%s\n", last->residual, scale,
                scale > 0 ? last->residual / scale : 0.0, no_outflow ? "" : ", with outflows");
    /* Newton's absolute resolution of the velocities is 1e-11 x 1e-3 m/s
     * (column.h): a flow creeping below it (a 7 nm layer, F5) has shear
     * rates, hence a dissipation S gdot, resolved only to rho g sin h x
     * 1e-14 m/s; allowed ten times that over the run. */
    double creep = 10 * 1e-14 * fabs(p->slope.density * p->slope.gravity *
                                     sin(p->slope.angle * (3.14159265358979323846 / 180)) * p->slope.height) * last->time;
    if (no_outflow)
        REQUIRE(last->residual <= COLUMN_ENERGY_RTOL * scale + creep + 1e-250,
                "column: energy residual %.17g > 0 (scale %.17g): the scheme created energy", last->residual,
                scale);
}

static void run_column(fz_reader *r)
{
    ava_column_params p = ava_column_defaults();
    p.slope = C.pb.slope;
    p.rheology = C.pb.rheology;
    p.alpha = fz_real_d(r, 0, 1, 0);
    p.beta = fz_log_d(r, 1e-3, 100, 0);
    p.diffusivity = fz_log_d(r, 1e-6, 1, 0);
    p.conductivity = fz_log_d(r, 1e-3, 10, 0);
    p.heat_capacity = fz_log_d(r, 100, 1e4, 2100);
    decode_bc(r, &p.rke_base, -1e3, 1e4);
    decode_bc(r, &p.rke_top, -1e3, 1e3);
    decode_bc(r, &p.heat_base, -1e3, 1e3);
    decode_bc(r, &p.heat_top, -1e3, 10);
    int bl = fz_u8(r);
    p.basal_law = bl < 160 ? 0 : bl < 250 ? 1 : bl - 248;        /* 2..7: invalid */
    p.slip = fz_real_d(r, -2, 10, 0);
    p.basal_friction = fz_real_d(r, 0, 1, 0.2);
    p.basal_viscosity = fz_log_d(r, 1, 1e5, 1e3);
    int c = fz_u8(r);
    p.cells = c < 250 ? 4 + (size_t)(c % (MAX_COLUMN_CELLS - 3)) : (size_t)(c - 250);   /* 0..5 */
    p.duration = fz_log_d(r, 1e-3, 5, 1);
    int every = fz_u8(r);
    p.output_every = every < 250 ? p.duration / (1 + every % 8) : fz_special(r, fz_below(r, FZ_NSPECIAL));
    p.tolerance = fz_log_d(r, 1e-6, 0.1, 1e-4);
    p.max_step = fz_u8(r) < 200 ? NAN : fz_log(r, 1e-4, 10);
    p.max_steps = MAX_COLUMN_STEPS - (size_t)(fz_u16(r) % MAX_COLUMN_STEPS);   /* 0: the most */
    int pol = fz_u8(r);
    p.policy = pol < 252 ? pol % 3 : pol - 252 - 1;    /* -1, 3 ..: invalid */
    int init = fz_u8(r);
    double *u0, *r0;
    size_t M = p.cells;
    if (init & 1) {
        u0 = KEEP(malloc((M + 1) * sizeof(double)));
        for (size_t j = 0; j <= M; j++) u0[j] = fz_real_d(r, -5, 20, 0);
        p.initial_u = u0;
    }
    if (init & 2) {
        r0 = KEEP(malloc((M ? M : 1) * sizeof(double)));
        for (size_t j = 0; j < M; j++) r0[j] = fz_real_d(r, 0, 5000, 0);
        p.initial_rke = r0;
    }
    col_progress cp = { 0, (size_t)-1, 0, 0 };
    p.interrupt = &C.interrupt;      /* the CPU budget */
    if (init & 4) {
        cp.stop_after = 1 + (size_t)fz_below(r, 4);
        cp.by_return = (init & 16) != 0;
    }
    if (init & 8) {
        p.progress = on_progress;
        p.progress_userdata = &cp;
    } else if (init & 4) {
        C.interrupt = 1;   /* interrupted before the first step */
    }

    C.column = &p;
    ava_column_run *run = ava_column_alloc(&p, errp());
    if (!run) {
        check_status("ava_column_alloc", C.use_err ? C.err.status : AVA_EINVAL);
        REQUIRE(!C.use_err || C.err.status != AVA_OK, "ava_column_alloc returned NULL with status OK");
    } else {
        keep(run, free_run);
        REQUIRE(run->cells == M && run->nodes == M + 1, "column: run of %zu cells for %zu", run->cells, M);
        int st = ava_column_run_solve(&p, run, errp());
        check_status("ava_column_run_solve", st);
        if (st == AVA_OK || st == AVA_EINTR) check_column(&p, run, st);
    }
}

/* ---- entry point -------------------------------------------------------------- */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_reader rd = { data, size, 0 };
    if (verbose < 0) {
        const char *v = getenv("AVA_FUZZ_VERBOSE"), *k = getenv("AVA_FUZZ_KNOWN");
        const char *b = getenv("AVA_FUZZ_BUDGET_MS");
        verbose = v && *v && *v != '0';
        if (b && *b) budget_ms = atol(b);
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_budget;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGVTALRM, &sa, NULL);
        tolerate_overflow = k && strstr(k, "overflow") != NULL;
        tolerate_message = k && strstr(k, "message") != NULL;
        if (tolerate_overflow || tolerate_message) atexit(report_tolerated);
    }
    fz_arm_budget(0);
    memset(&C, 0, sizeof C);
    budget_hit = 0;
    fz_extreme_seen = 0;
    if (setjmp(skip_input)) goto done;
    if (budget_ms > 0) fz_arm_budget(budget_ms);
    C.mode = fz_below(&rd, 8);
    size_t max_points = C.mode < 5 ? MAX_POINTS : MAX_POINTS_ITERATIVE;
    decode_problem(&rd, max_points);
    if (verbose > 0) {
        fprintf(stderr, "fuzz: case of %zu bytes\n", size);
        print_case(stderr);
    }
    switch (C.mode) {
    case 5: run_calibrate(&rd); break;
    case 6: run_fit(&rd); break;
    case 7: run_column(&rd); break;
    default: run_solve(&rd); break;
    }
done:
    fz_arm_budget(0);
    if (verbose > 0 && budget_hit) fprintf(stderr, "fuzz: CPU budget of %ld ms reached\n", budget_ms);
    while (C.ncleanup > 0) {
        C.ncleanup--;
        C.cleanup[C.ncleanup].fn(C.cleanup[C.ncleanup].p);
    }
    return 0;
}
