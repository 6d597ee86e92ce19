/* avashear engine: declarations shared by the files of src/core only. */
#ifndef AVASHEAR_INTERNAL_H
#define AVASHEAR_INTERNAL_H

#include <math.h>
#include "avashear/avashear.h"

/* A space before a unit, none when there is no unit ("" for none). */
static inline const char *ava__sp(const char *unit) { return unit[0] ? " " : ""; }

/* ---- checks of single values; each names parameter, value, range, unit -- */
int ava__check_finite(const char *who, const char *name, double v,
                      const char *unit, ava_error *err);
int ava__check_positive(const char *who, const char *name, double v,
                        const char *unit, ava_error *err);
int ava__check_nonnegative(const char *who, const char *name, double v,
                           const char *unit, ava_error *err);
/* v within [1e-12, 1e12] (after a positivity check): magnitudes whose
 * products stay far from double's limits. */
int ava__check_span(const char *who, const char *name, double v, const char *unit,
                    ava_error *err);
int ava__check_range_open(const char *who, const char *name, double v,
                          double lo, double hi, const char *unit,
                          ava_error *err);   /* lo < v < hi */
int ava__check_range_half(const char *who, const char *name, double v,
                          double lo, double hi, const char *unit,
                          ava_error *err);   /* lo <= v < hi */

/* ---- safeguarded root finding on a bracket -----------------------------
 * Brent-Dekker: inverse quadratic interpolation and secant steps, falling
 * back to bisection, on [lo, hi] with f(lo) and f(hi) of opposite signs (or
 * zero).  Hand-written rather than GSL's fsolver because it runs inside
 * the per-height inversion of the constitutive law, where an allocated
 * solver object per call would dominate the cost. */
typedef int (*ava__fn)(void *ctx, double x, double *fx);
int ava__brent(ava__fn f, void *ctx, double lo, double hi, double flo,
               double fhi, double xtol, double *root);

/* Root R > 0 of R = ratio S gdot(S, N, R) for a law without a closed-form
 * balance hook; the jammed state is not listed.  Used by rke_balance.c and
 * by laws whose hook covers only part of their parameter space. */
int ava__balance_generic(const ava_rheology_type *type, const void *params,
                         double S, double N, double ratio, double roots[2],
                         int *nroots, ava_error *err);

/* ---- the profile integrator, shared by every R assumption -------------- */
typedef struct ava__node {
    double z, S, N, R;   /* m, Pa, Pa, J/m^3 */
    ava_local loc;       /* shear rate, m', state */
} ava__node;

/* The flow a profile is integrated for: the problem and, computed once,
 * the stress gradients rho g sin(phi) and rho g cos(phi) [Pa/m]. */
typedef struct ava__flow {
    const ava_problem *pb;
    double h, rgs, rgc;
} ava__flow;

void ava__flow_init(ava__flow *f, const ava_problem *pb);

/* S and N at height z from the momentum balance (eq. 48 integrated). */
static inline void ava__stresses(const ava__flow *f, double z, ava__node *nd)
{
    double d = f->h - z;
    if (d < 0) d = 0;
    nd->z = z;
    nd->S = f->rgs * d;
    nd->N = f->rgc * d;
}

/* Fills everything at height z: S, N, R from the assumption, and the local
 * inversion from the rheology. */
typedef int (*ava__eval_fn)(void *ctx, const ava__flow *f, double z,
                            ava__node *out, ava_error *err);

/* Integrates the profile of f->pb with the given evaluator; `breaks` are
 * heights in (0, h), sorted ascending, where gdot may have a kink. */
int ava__integrate(const ava__flow *f, ava__eval_fn eval, void *ctx,
                   const double *breaks, size_t nbreaks, ava_profile *out,
                   ava_error *err);

/* The evaluator for prescribed R: ctx is the R cache (double[4]). */
int ava__eval_prescribed(void *ctx, const ava__flow *f, double z,
                         ava__node *out, ava_error *err);

/* Local inversion with the height added to an m' > m refusal. */
int ava__invert(const ava__flow *f, ava__node *nd, ava_error *err);

/* The prescribed path of ava_solve_branch, for solve() hooks that reduce
 * their problem to a prescribed R (the diffusive assumption). */
int ava__solve_prescribed(const ava_problem *pb, ava_profile *out, ava_error *err);

#define AVA_DEG (3.14159265358979323846 / 180.0)

#endif
