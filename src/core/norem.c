/* avashear engine: the Norem family with random-kinetic-energy thinning.
 *
 *   S = a + b N^k + m gdot^n - tau_R,  tau_R = 2 sqrt(m q R) gdot^((n-1)/2)
 *
 * eq. 30 (Norem et al. 1987) with the paper's shear thinning m' (eqs. 32,
 * 36, 37): for n = 1, tau_R = m' gdot = 2 sqrt(m q R), q = beta/(1-alpha).
 * For n != 1 the same completion of the square with X_v = gdot^((n+1)/2)
 * gives the exponent (n-1)/2: the kit's extension (physics.md 2.1). */
#include <stdio.h>
#include <string.h>
#include "internal.h"

#define WHO "rheology"

ava_norem_params ava_norem_defaults(void) { return ava_buser_bartelt_defaults(); }

/* Plain viscous flow; m = 200 Pa s is the paper's non-fluidised snow
 * viscosity from chute experiments (section 5.3). */
ava_norem_params ava_newtonian_defaults(void)
{
    ava_norem_params p = { 0, 0, 1, 200, 1, 0, NAN, NAN };
    return p;
}

/* Yield stress a = 500 Pa: a plug of a/(rho g sin phi) ~ 0.3 m on 30 deg
 * at 350 kg/m^3, enough to see one; illustrative, not calibrated. */
ava_norem_params ava_bingham_defaults(void)
{
    ava_norem_params p = ava_newtonian_defaults();
    p.cohesion = 500;
    return p;
}

/* b = 0.32: the paper's b0, friction without random energy (eq. 52). */
ava_norem_params ava_coulomb_viscous_defaults(void)
{
    ava_norem_params p = ava_newtonian_defaults();
    p.friction = 0.32;
    return p;
}

/* Bagnold scaling S ~ gdot^2 (Norem's n = 2); m = 20 Pa s^2 gives mean
 * velocities of metres per second for a 2 m flow on 30 deg; illustrative. */
ava_norem_params ava_bagnold_defaults(void)
{
    ava_norem_params p = ava_newtonian_defaults();
    p.exponent = 2;
    p.viscosity = 20;
    return p;
}

/* The paper's law with the first row of Table 1 (avalanche 7226, 44.8 s):
 * a = 0, k = 1, m = 200 Pa s, b = 0.2554, q = 1.0737 1/s. */
ava_norem_params ava_buser_bartelt_defaults(void)
{
    ava_norem_params p = ava_newtonian_defaults();
    p.friction = 0.2554;
    p.production_decay = 1.0737;
    return p;
}

double ava_norem_production_decay(const ava_norem_params *p)
{
    if (!isnan(p->alpha) && !isnan(p->beta)) return p->beta / (1 - p->alpha);
    return p->production_decay;
}

static int norem_check(const void *vp, ava_error *err)
{
    const ava_norem_params *p = vp;
    int st;
    /* Magnitudes are bounded where their powers and products would leave
     * double precision (fuzz findings F1, F8): exponents within [0.05, 20],
     * the stress and rate constants within [1e-12, 1e12] (or 0). */
    if ((st = ava__check_nonnegative(WHO, "cohesion", p->cohesion, "Pa", err)) ||
        (st = ava__check_span0(WHO, "cohesion", p->cohesion, "Pa", err)) ||
        (st = ava__check_nonnegative(WHO, "friction", p->friction, "", err)) ||
        (st = ava__check_span0(WHO, "friction", p->friction, "", err)) ||
        (st = ava__check_positive(WHO, "friction_exponent", p->friction_exponent, "", err)) ||
        (st = ava__check_range_closed(WHO, "friction_exponent", p->friction_exponent, 0.05, 20, "", err)) ||
        (st = ava__check_positive(WHO, "exponent", p->exponent, "", err)) ||
        (st = ava__check_range_closed(WHO, "exponent", p->exponent, 0.05, 20, "", err)) ||
        (st = ava__check_positive(WHO, "viscosity", p->viscosity, p->exponent == 1 ? "Pa s" : "Pa s^n", err)) ||
        (st = ava__check_span(WHO, "viscosity", p->viscosity, p->exponent == 1 ? "Pa s" : "Pa s^n", err)))
        return st;
    int has_a = !isnan(p->alpha), has_b = !isnan(p->beta);
    if (has_a != has_b)
        return ava_error_set(err, AVA_EINVAL,
                             WHO ": %s given without %s: give both, or production_decay alone",
                             has_a ? "alpha" : "beta", has_a ? "beta" : "alpha");
    if (has_a) {
        if ((st = ava__check_range_half(WHO, "alpha", p->alpha, 0, 1, "", err)) ||
            (st = ava__check_nonnegative(WHO, "beta", p->beta, "1/s", err)) ||
            (st = ava__check_span0(WHO, "beta", p->beta, "1/s", err)))
            return st;
        double q = p->beta / (1 - p->alpha);
        if ((st = ava__check_span0(WHO, "production_decay = beta/(1-alpha)", q, "1/s", err))) return st;
        if (!isnan(p->production_decay) &&
            fabs(p->production_decay - q) > 1e-12 * fmax(q, 1e-300))
            return ava_error_set(err, AVA_EINVAL,
                                 WHO ": production_decay = %g 1/s differs from beta/(1-alpha) = %g 1/s: "
                                 "give one or the other", p->production_decay, q);
        return AVA_OK;
    }
    if ((st = ava__check_nonnegative(WHO, "production_decay", p->production_decay, "1/s", err))) return st;
    return ava__check_span0(WHO, "production_decay", p->production_decay, "1/s", err);
}

/* Yield stress Y = a + b N^k [Pa] (eq. 30); k = 1 without pow, it is the
 * hot path. */
static inline double yield_linear(const ava_norem_params *p, double N)
{
    return p->friction == 0 ? p->cohesion : p->cohesion + p->friction * N;
}

static double yield_stress(const ava_norem_params *p, double N)
{
    if (p->friction == 0 || p->friction_exponent == 1) return yield_linear(p, N);
    return p->cohesion + p->friction * pow(N, p->friction_exponent);
}

/* The constants of a solve (the law's cache): 4 m q [Pa s^(n-1)] with
 * q = beta/(1-alpha), so that the coefficient of tau_R costs one product
 * and one root per height, and whether the law is the paper's case n = 1
 * with a linear yield stress (k = 1 or b = 0), inverted in closed form. */
enum { K_4MQ, K_LINEAR };

static void norem_prepare(const void *vp, double cache[AVA_RHEOLOGY_CACHE])
{
    const ava_norem_params *p = vp;
    double q = ava_norem_production_decay(p);
    cache[K_4MQ] = q > 0 ? 4 * (p->viscosity * q) : 0;
    cache[K_LINEAR] = p->exponent == 1 && (p->friction == 0 || p->friction_exponent == 1);
}

/* 2 sqrt(m q R) [Pa s^((n-1)/2)], the coefficient of tau_R (eqs. 36, 37),
 * as sqrt(4 m q R): the same double, the factor 4 being exact. */
static inline double thinning_coefficient(const double *cache, double R)
{
    return (R > 0 && cache[K_4MQ] > 0) ? sqrt(cache[K_4MQ] * R) : 0;
}

static int norem_stress(const void *vp, double gdot, double N, double R, double *S)
{
    const ava_norem_params *p = vp;
    double cache[AVA_RHEOLOGY_CACHE];
    norem_prepare(vp, cache);
    double n = p->exponent, c = thinning_coefficient(cache, R);
    double tau_R = c == 0 ? 0 : c * (n == 1 ? 1 : pow(gdot, 0.5 * (n - 1)));
    *S = yield_stress(p, N) + p->viscosity * pow(gdot, n) - tau_R;
    return AVA_OK;
}

/* f(x) = m x^n - c x^((n-1)/2) - D, whose root is the shear rate. */
typedef struct inv_ctx { double m, n, c, D; } inv_ctx;

static int inv_residual(void *vctx, double x, double *f)
{
    const inv_ctx *k = vctx;
    *f = k->m * pow(x, k->n) - k->c * pow(x, 0.5 * (k->n - 1)) - k->D;
    return AVA_OK;
}

/* Root of f on (lo, inf) where f(lo) <= 0 and f increases beyond lo. */
static int inv_root_above(const inv_ctx *k, double lo, double *x)
{
    double flo, hi, fhi;
    inv_residual((void *)k, lo, &flo);
    hi = fmax(2 * lo, pow(fabs(k->D) / k->m + 1e-300, 1 / k->n));
    inv_residual((void *)k, hi, &fhi);
    for (int i = 0; fhi < 0; i++) {
        if (i == 2000) return AVA_ENOCONV;
        lo = hi; flo = fhi; hi *= 2;
        inv_residual((void *)k, hi, &fhi);
    }
    return ava__brent(inv_residual, (void *)k, lo, hi, flo, fhi, 1e-15 * hi, x);
}

static AVA_NOINLINE int refuse(ava_error *err, double S, double Y, double R)
{
    return ava_error_set(err, AVA_EMPRIME,
                         "m' > m: S = %g Pa is below the yield stress %g Pa, yet R = %g J/m^3 "
                         "would make the layer flow with m' > m (policy 'error')", S, Y, R);
}

/* n != 1: f(x) = m x^n - c x^((n-1)/2) - D by a bracketing root find.  Out
 * of line, so that the closed form of n = 1 stays a leaf call. */
static AVA_NOINLINE int shear_rate_power(const ava_norem_params *p, double c, double S,
                                         double Y, double R, ava_policy policy,
                                         ava_local *out, ava_error *err)
{
    double m = p->viscosity, n = p->exponent, D = S - Y;
    inv_ctx k = { m, n, c, D };
    double x = 0;
    int st;
    if (c == 0) {
        if (D > 0) x = pow(D / m, 1 / n);
    } else if (n > 1) {
        /* m x^n - c x^p (p = (n-1)/2 < n) falls from 0 to a minimum at x*
         * and then rises: one root above x* for D >= 0, two or none for
         * D < 0 (both with m' > m; the upper one continues the D >= 0
         * branch and is the one taken under ALLOW). */
        double pw = 0.5 * (n - 1);
        double xs = pow(c * pw / (n * m), 1 / (n - pw));
        if (D < 0) {
            double fmin_;
            inv_residual(&k, xs, &fmin_);
            if (fmin_ > 0) return AVA_OK;          /* rigid, no thinning root */
            if (policy == AVA_POLICY_CLIP) return AVA_OK;
            if (policy == AVA_POLICY_ERROR) return refuse(err, S, Y, R);
        }
        st = inv_root_above(&k, xs, &x);
        if (st) return ava_error_set(err, st, WHO ": shear rate not found at S = %g Pa, R = %g J/m^3", S, R);
    } else {
        /* n < 1: tau_R grows without bound as gdot -> 0, so f rises from
         * -inf and any R > 0 moves the material; below the yield stress
         * that motion needs m' > m. */
        if (D < 0) {
            if (policy == AVA_POLICY_CLIP) return AVA_OK;
            if (policy == AVA_POLICY_ERROR) return refuse(err, S, Y, R);
        }
        double lo = 1, flo;
        inv_residual(&k, lo, &flo);
        for (int i = 0; flo > 0; i++) {
            if (i == 2000) return ava_error_set(err, AVA_ENOCONV, WHO ": shear rate not bracketed");
            lo *= 0.5;
            inv_residual(&k, lo, &flo);
        }
        st = inv_root_above(&k, lo, &x);
        if (st) return ava_error_set(err, st, WHO ": shear rate not found at S = %g Pa, R = %g J/m^3", S, R);
    }
    out->shear_rate = x;
    if (x > 0) out->state = D < 0 ? AVA_STATE_OVERTHIN : AVA_STATE_SHEARED;
    out->mprime = (x > 0 && c > 0) ? c * pow(x, 0.5 * (n - 1)) / pow(x, n) : 0;
    return AVA_OK;
}

/* n = 1: S = Y + m gdot - c (eqs. 32, 36, 37) in closed form, gdot =
 * max(0, (D + c)/m) with D = S - Y (physics.md 2.2). */
static inline int shear_rate_newtonian(const ava_norem_params *p, double c, double S, double Y,
                                       double R, ava_policy policy, ava_local *out,
                                       ava_error *err)
{
    double D = S - Y, g = (D + c) / p->viscosity;
    /* moves where g > 0, below the yield stress (m' > m) only if allowed */
    int moves = !(g <= 0) && (D >= 0 || (policy != AVA_POLICY_CLIP && policy != AVA_POLICY_ERROR));
    if (moves) {
        out->shear_rate = g;
        out->mprime = c / g;
        out->state = D < 0 ? AVA_STATE_OVERTHIN : AVA_STATE_SHEARED;
        return AVA_OK;
    }
    out->shear_rate = 0;
    out->mprime = 0;
    out->state = AVA_STATE_RIGID;
    if (!(g <= 0) && policy == AVA_POLICY_ERROR) return refuse(err, S, Y, R);
    return AVA_OK;
}

/* Any n and k. */
static AVA_NOINLINE int shear_rate_general(const ava_norem_params *p, const double *cache,
                                           double S, double N, double R, ava_policy policy,
                                           ava_local *out, ava_error *err)
{
    double Y = yield_stress(p, N), c = thinning_coefficient(cache, R);
    if (p->exponent == 1) return shear_rate_newtonian(p, c, S, Y, R, policy, out, err);
    out->shear_rate = 0;
    out->mprime = 0;
    out->state = AVA_STATE_RIGID;      /* until a positive shear rate is found */
    return shear_rate_power(p, c, S, Y, R, policy, out, err);
}

/* The hot path of the profile solver: n = 1 and a linear yield stress. */
static int norem_shear_rate_prepared(const void *vp, const double *cache, double S, double N,
                                     double R, ava_policy policy, ava_local *out, ava_error *err)
{
    const ava_norem_params *p = vp;
    if (!cache[K_LINEAR]) return shear_rate_general(p, cache, S, N, R, policy, out, err);
    return shear_rate_newtonian(p, thinning_coefficient(cache, R), S, yield_linear(p, N), R,
                                policy, out, err);
}

static int norem_shear_rate(const void *vp, double S, double N, double R,
                            ava_policy policy, ava_local *out, ava_error *err)
{
    double cache[AVA_RHEOLOGY_CACHE];
    norem_prepare(vp, cache);
    return norem_shear_rate_prepared(vp, cache, S, N, R, policy, out, err);
}

/* Roots of R = ratio S gdot for n = 1 in closed form (physics.md 3.5):
 * with x = sqrt(R), x^2 - 2 A x - B = 0, A = ratio S sqrt(m q)/m,
 * B = ratio S D/m. */
static int norem_balance(const void *vp, double S, double N, double ratio,
                         double roots[2], int *nroots, ava_error *err)
{
    const ava_norem_params *p = vp;
    if (p->exponent != 1)
        return ava__balance_generic(&ava_norem_type, vp, S, N, ratio, roots, nroots, err);
    double m = p->viscosity, q = ava_norem_production_decay(p);
    double D = S - yield_stress(p, N);
    double A = ratio * S * sqrt(m * q) / m, B = ratio * S * D / m;
    double disc = A * A + B;
    *nroots = 0;
    if (D >= 0) {
        double x = A + sqrt(disc);
        if (x > 0) { roots[0] = x * x; *nroots = 1; }
    } else if (disc >= 0 && A > 0) {
        double s = sqrt(disc);
        double lower = -B / (A + s);    /* A - s without cancellation */
        roots[0] = lower * lower;
        roots[1] = (A + s) * (A + s);
        *nroots = disc == 0 ? 1 : 2;
    }
    return AVA_OK;
}

/* eqs. 33-35: Phi_v = (1-alpha)(m - m') gdot^(n+1) = (1-alpha)(S - Y) gdot,
 * Phi_n = (1-alpha) Y gdot, Phi_r = beta R.  With only q known the split
 * is the one for alpha = 0, beta = q. */
static void split_rates(const ava_norem_params *p, double *alpha, double *beta)
{
    *alpha = isnan(p->alpha) ? 0 : p->alpha;
    *beta = isnan(p->beta) ? ava_norem_production_decay(p) : p->beta;
}

static void norem_split(const void *vp, double S, double N, double R,
                        const ava_local *loc, ava_split *out)
{
    const ava_norem_params *p = vp;
    double alpha, beta;
    split_rates(p, &alpha, &beta);
    double Y = yield_stress(p, N), g = loc->shear_rate;
    out->viscous = g > 0 ? (1 - alpha) * (S - Y) * g : 0;   /* rigid: no work, even if Y = inf */
    out->yield = g > 0 ? (1 - alpha) * Y * g : 0;
    out->random = beta * R;
}

/* The same split over the layer.  With Y = a + b N (k = 1, or b = 0) it is
 * linear in the profile's integrals: int Phi_n = (1-alpha)(a int gdot +
 * b int N gdot), int Phi_v = (1-alpha) int S gdot - int Phi_n, int Phi_r =
 * beta int R (rigid heights have gdot = 0 and add nothing to any of them).
 * Y = a + b N^k with k != 1 needs the nodes. */
static int norem_split_linear(const void *vp, ava_split_linear *out)
{
    const ava_norem_params *p = vp;
    double alpha, beta;
    if (p->friction != 0 && p->friction_exponent != 1) return 0;
    split_rates(p, &alpha, &beta);
    double c = 1 - alpha;
    memset(out, 0, sizeof *out);
    out->work.viscous = c;
    out->shear_rate.viscous = -c * p->cohesion;
    out->shear_rate.yield = c * p->cohesion;
    out->normal_work.viscous = -c * p->friction;
    out->normal_work.yield = c * p->friction;
    out->rke.random = beta;
    return 1;
}

static const char *law_name(const ava_norem_params *p, double q)
{
    if (q > 0) return p->exponent == 1 ? "Buser-Bartelt law (Norem type with random-kinetic-energy thinning)"
                                       : "Norem-type law with random-kinetic-energy thinning";
    if (p->exponent == 2 && p->cohesion == 0) return p->friction > 0 ? "Bagnold-Coulomb law (Norem n = 2)" : "Bagnold law";
    if (p->exponent != 1) return "Norem-type power law";
    if (p->friction > 0) return p->cohesion > 0 ? "Coulomb-viscous law with cohesion" : "Coulomb-viscous law";
    if (p->cohesion > 0) return "Bingham law";
    return "Newtonian law";
}

static int norem_describe(const void *vp, char *buf, size_t size)
{
    const ava_norem_params *p = vp;
    double q = ava_norem_production_decay(p);
    char qtext[96];
    if (!isnan(p->alpha))
        snprintf(qtext, sizeof qtext, "q = beta/(1-alpha) = %g/(1-%g) = %g 1/s", p->beta, p->alpha, q);
    else
        snprintf(qtext, sizeof qtext, "q = beta/(1-alpha) = %g 1/s", q);
    char munit[32];
    if (p->exponent == 1) snprintf(munit, sizeof munit, "Pa s");
    else snprintf(munit, sizeof munit, "Pa s^%g", p->exponent);
    return snprintf(buf, size,
                    "%s: S = a + b N^k + m gdot^n - 2 sqrt(m q R) gdot^((n-1)/2) "
                    "(eqs. 30, 32, 36%s) with a = %g Pa, b = %g, k = %g, m = %g %s, n = %g, %s; "
                    "S, N in Pa, gdot in 1/s, R in J/m^3",
                    law_name(p, q), p->exponent == 1 ? "" : "; n != 1 is the kit's extension",
                    p->cohesion, p->friction, p->friction_exponent, p->viscosity, munit,
                    p->exponent, qtext);
}

/* Y = a + b N^k, less under ALLOW where R lets the material flow below it
 * with m' > m: n = 1 moves for D > -c; n > 1 once D exceeds the minimum of
 * m x^n - c x^p; n < 1 at any stress. */
static double norem_yield(const void *vp, double N, double R, ava_policy policy)
{
    const ava_norem_params *p = vp;
    double cache[AVA_RHEOLOGY_CACHE];
    norem_prepare(vp, cache);
    double Y = yield_stress(p, N), c = thinning_coefficient(cache, R), n = p->exponent;
    if (policy != AVA_POLICY_ALLOW || c == 0) return Y;
    if (n == 1) return fmax(Y - c, 0);
    if (n < 1) return 0;
    double pw = 0.5 * (n - 1), xs = pow(c * pw / (n * p->viscosity), 1 / (n - pw));
    return fmax(Y + p->viscosity * pow(xs, n) - c * pow(xs, pw), 0);
}

const ava_rheology_type ava_norem_type = {
    "norem", sizeof(ava_norem_params), 1,
    norem_check, norem_stress, norem_shear_rate, norem_balance, norem_split,
    norem_describe, norem_yield, norem_prepare, norem_shear_rate_prepared, norem_split_linear,
};
