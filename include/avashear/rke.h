/* avashear: assumptions on the random kinetic energy profile R(z).
 *
 * R is in J/m^3 (= Pa), heights z in m with 0 at the running surface and h
 * at the free surface.  An assumption is a type object plus a caller-owned
 * parameter struct.  Prescribed assumptions give R(z) through prepare() and
 * value(); self-consistent ones (the local production-decay balance, the
 * diffusive boundary-value problem) couple R to the flow and provide solve()
 * instead, which the profile solver calls in place of its prescribed path. */
#ifndef AVASHEAR_RKE_H
#define AVASHEAR_RKE_H

#include "avashear/status.h"

struct ava_problem;
struct ava_profile;

#define AVA_RKE_CACHE 4  /* doubles of per-height state prepare() may fill */

typedef struct ava_rke_type {
    const char *name;
    size_t params_size;

    /* Validates the parameters that do not depend on the flow height. */
    int (*check)(const void *params, ava_error *err);

    /* Prescribed: binds to a flow height h [m] (checks that need h, and
     * constants such as R0 from a given mean go into cache), then
     * value(z) for 0 <= z <= h.  value() must not fail except for a
     * callback's own failure. */
    int (*prepare)(const void *params, double height,
                   double cache[AVA_RKE_CACHE], ava_error *err);
    int (*value)(const void *params, const double *cache, double z,
                 double *R);

    /* Optional: heights in (0, h), ascending, where R has a kink or a jump.
     * Writes at most max of them and returns how many there are in all. */
    size_t (*breakpoints)(const void *params, double height, double *z,
                          size_t max);

    /* Self-consistent: number of solution branches, and one branch. */
    int (*branches)(const struct ava_problem *pb, int *count, ava_error *err);
    int (*solve)(const struct ava_problem *pb, int branch,
                 struct ava_profile *out, ava_error *err);

    int (*describe)(const void *params, char *buf, size_t size);
} ava_rke_type;

typedef struct ava_rke {
    const ava_rke_type *type;
    const void *params;
} ava_rke;

int ava_rke_check(const ava_rke *rke, ava_error *err);
int ava_rke_describe(const ava_rke *rke, char *buf, size_t size);

/* R = 0 everywhere: classic Norem, Bingham and Bagnold behaviour. */
extern const ava_rke_type ava_rke_none_type;

/* R = value. */
typedef struct ava_rke_constant_params {
    double value;             /* R [J/m^3], >= 0 */
} ava_rke_constant_params;
extern const ava_rke_type ava_rke_constant_type;

/* R = R0 exp(-z/z0) (eq. 49), given R0 (base) or the mean R_m over the flow
 * height (mean), with R_m = R0 (z0/h)(1 - exp(-h/z0)) (eq. 51).  Exactly one
 * of base and mean is finite; the other is NaN. */
typedef struct ava_rke_exponential_params {
    double base;              /* R0 [J/m^3], >= 0, or NaN */
    double mean;              /* R_m [J/m^3], >= 0, or NaN */
    double depth;             /* z0 [m], > 0 */
} ava_rke_exponential_params;
extern const ava_rke_type ava_rke_exponential_type;
ava_rke_exponential_params ava_rke_exponential_defaults(void);

/* R0 of an exponential profile with mean R_m, depth z0, height h (eq. 51). */
double ava_rke_exponential_base(double mean, double depth, double height);

/* R varies linearly from base at z = 0 to top at z = h. */
typedef struct ava_rke_linear_params {
    double base;              /* R(0) [J/m^3], >= 0 */
    double top;               /* R(h) [J/m^3], >= 0 */
} ava_rke_linear_params;
extern const ava_rke_type ava_rke_linear_type;

/* Piecewise linear through (z[i], value[i]); z strictly increasing, and the
 * table must cover [0, h].  Arrays are caller-owned. */
typedef struct ava_rke_table_params {
    size_t n;                 /* >= 2 */
    const double *z;          /* [m] */
    const double *value;      /* R [J/m^3], >= 0 */
} ava_rke_table_params;
extern const ava_rke_type ava_rke_table_type;

/* R(z) from a callback: fn(userdata, z, &R) returns AVA_OK or non-zero. */
typedef int (*ava_rke_fn)(void *userdata, double z, double *R);
typedef struct ava_rke_callback_params {
    ava_rke_fn fn;
    void *userdata;
    const char *label;        /* shown by describe; may be NULL */
} ava_rke_callback_params;
extern const ava_rke_type ava_rke_callback_type;

/* Local production-decay balance, dR/dt = 0 without diffusion in eq. 26:
 * R = (alpha/beta) S gdot, solved with the rheology at every height.  Where
 * the yield stress exceeds S the jammed state R = 0 always solves it; the
 * other roots need m' > m and are reported as branches under ALLOW. */
typedef struct ava_rke_balance_params {
    double alpha;             /* [-], in (0, 1) */
    double beta;              /* [1/s], > 0 */
} ava_rke_balance_params;
extern const ava_rke_type ava_rke_balance_type;

/* Steady production, decay and diffusion (eq. 28 with d/dt = 0):
 *   k_R R'' + alpha S gdot - beta R = 0 on 0 < z < h,
 * with at each boundary either a prescribed flux of R into the layer
 * [W/m^2] (0: insulated) or a prescribed value [J/m^3].  Solved by finite
 * differences (second order) on `cells` cells and Newton's method. */
typedef enum ava_bc_kind { AVA_BC_FLUX = 0, AVA_BC_VALUE = 1 } ava_bc_kind;
typedef struct ava_bc {
    int kind;                 /* ava_bc_kind */
    double value;             /* flux into the layer [W/m^2] or R [J/m^3] */
} ava_bc;
typedef struct ava_rke_diffusive_params {
    double alpha;             /* [-], in (0, 1) */
    double beta;              /* [1/s], > 0 */
    double diffusivity;       /* k_R [m^2/s], > 0 */
    ava_bc base;              /* at z = 0; default zero flux */
    ava_bc top;               /* at z = h; default zero flux */
    size_t cells;             /* >= 8; default 2000 */
} ava_rke_diffusive_params;
extern const ava_rke_type ava_rke_diffusive_type;
ava_rke_diffusive_params ava_rke_diffusive_defaults(void);

#endif
