/* avashear engine: declarations shared by the files of src/core only. */
#ifndef AVASHEAR_INTERNAL_H
#define AVASHEAR_INTERNAL_H

#include <math.h>
#include "avashear/avashear.h"

/* Keeps a rarely taken, register-hungry path out of a hot caller. */
#if defined(__GNUC__)
#define AVA_NOINLINE __attribute__((noinline))
#else
#define AVA_NOINLINE
#endif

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
/* a random kinetic energy: within [0, 1e12] J/m^3 */
int ava__check_rke(const char *who, const char *name, double v, ava_error *err);
/* v = 0 (the process is off) or within [1e-12, 1e12] */
int ava__check_span0(const char *who, const char *name, double v, const char *unit,
                     ava_error *err);
int ava__check_range_closed(const char *who, const char *name, double v,
                            double lo, double hi, const char *unit, ava_error *err);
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
 * the stress gradients rho g sin(phi) and rho g cos(phi) [Pa/m] and the
 * law's per-solve constants (its prepare hook). */
typedef struct ava__flow {
    const ava_problem *pb;
    double h, rgs, rgc;
    double law[AVA_RHEOLOGY_CACHE];
} ava__flow;

/* After ava_problem_check (the law's parameters must be valid). */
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

/* Fills everything at the n heights z[]: S, N, R from the assumption, and
 * the local inversion from the rheology, into out[0 .. n-1].  Heights come
 * in batches (the inner nodes of a panel, the output heights) so that the
 * evaluator's set-up is paid once per batch. */
typedef int (*ava__eval_fn)(void *ctx, const ava__flow *f, const double *z, size_t n,
                            ava__node *out, ava_error *err);

/* The accepted panels of a solve in order of z, and the changes of state
 * located between them, as the sensitivities of the fit need them
 * (ava__sensitivity).  The buffers belong to the caller, who frees them
 * with ava__record_free; the integrator grows them with realloc. */
typedef struct ava__record {
    ava__node *nodes;      /* 5 per panel, the panel's Lobatto nodes */
    int *mid;              /* per panel: the output index of its midpoint, or -1 */
    size_t panels, cap;
    ava__node *jumps;      /* 2 per located change of state: below and above it */
    size_t njumps, jcap;
    int failed;            /* out of memory, or a panel accepted unresolved */
} ava__record;

void ava__record_free(ava__record *r);

/* Integrates the profile of f->pb with the given evaluator; `breaks` are
 * heights in (0, h), sorted ascending, where gdot may have a kink.  With
 * rec, the panels are recorded as well. */
int ava__integrate(const ava__flow *f, ava__eval_fn eval, void *ctx,
                   const double *breaks, size_t nbreaks, ava_profile *out,
                   ava__record *rec, ava_error *err);

/* The evaluator for prescribed R: ctx is the R cache (double[4]). */
int ava__eval_prescribed(void *ctx, const ava__flow *f, const double *z, size_t n,
                         ava__node *out, ava_error *err);

/* Local inversion with the height added to an m' > m refusal; through the
 * law's prepared inverse where it has one. */
int ava__invert_refused(const ava__node *nd, ava_error *err);
static inline int ava__invert(const ava__flow *f, ava__node *nd, ava_error *err)
{
    const ava_rheology *r = &f->pb->rheology;
    ava_policy policy = (ava_policy)f->pb->policy;
    int st = r->type->shear_rate_prepared
                 ? r->type->shear_rate_prepared(r->params, f->law, nd->S, nd->N, nd->R, policy,
                                                &nd->loc, err)
                 : r->type->shear_rate(r->params, nd->S, nd->N, nd->R, policy, &nd->loc, err);
    return st == AVA_EMPRIME ? ava__invert_refused(nd, err) : st;
}

/* The prescribed path of ava_solve_branch, for solve() hooks that reduce
 * their problem to a prescribed R (the diffusive assumption). */
int ava__solve_prescribed(const ava_problem *pb, ava_profile *out, ava_error *err);

/* ---- sensitivities of a profile to one parameter (for the fit) ----------
 * du/dp(z) = d(u0)/dp + int_0^z d gdot/dp dz': the derivative of the
 * shear rate at fixed height is taken at the nodes of the solve's own
 * panels (a difference of the local law, not of the whole solve) and
 * integrated with their weights; where a change of state moves and gdot
 * jumps across it, the jump times the move is added. */

/* ava_solve for a problem whose R is prescribed, with its panels recorded
 * (rec->failed set where the record cannot serve). */
int ava__solve_recorded(const ava_problem *pb, ava_profile *out, ava__record *rec,
                        ava_error *err);

/* The problem with one parameter moved, prepared for evaluations at any
 * height.  same_R: R(z) is that of the solved problem (the moved parameter
 * is the law's or the slope's), so a node keeps its R. */
typedef struct ava__variant {
    ava__flow f;
    double rke[AVA_RKE_CACHE];
    int same_R;
} ava__variant;

int ava__variant_init(ava__variant *v, const ava_problem *moved, int same_R, ava_error *err);

/* du/dp at the output heights of `out` (the recorded solve), without the
 * d(u0)/dp term, for a parameter moved by +step in `up` and by -step in
 * `down`.  AVA_ENOCONV where u is not differentiable this way (a node
 * whose state changes both ways, an unresolved panel, a variant the law
 * refuses): the caller then differences whole solves.  AVA_EINTR,
 * AVA_ECALLBACK and AVA_ENOMEM are passed on. */
int ava__sensitivity(const ava__record *rec, const ava_profile *out, const ava__variant *up,
                     const ava__variant *down, double step, double *du, ava_error *err);

#define AVA_DEG (3.14159265358979323846 / 180.0)

#endif
