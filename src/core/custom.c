/* avashear engine: a constitutive law given as a callback S(gdot, N, R). */
#include <stdio.h>
#include "internal.h"

#define WHO "custom_rheology"

ava_custom_params ava_custom_defaults(void)
{
    ava_custom_params p = { NULL, NULL, NULL, 1.0 };
    return p;
}

static int custom_check(const void *vp, ava_error *err)
{
    const ava_custom_params *p = vp;
    if (!p->stress)
        return ava_error_set(err, AVA_EINVAL, WHO ": no stress function given");
    int st = ava__check_positive(WHO, "shear_rate_scale", p->shear_rate_scale, "1/s", err);
    return st ? st : ava__check_span(WHO, "shear_rate_scale", p->shear_rate_scale, "1/s", err);
}

static int call(const ava_custom_params *p, double gdot, double N, double R,
                double *S, ava_error *err)
{
    if (p->stress(p->userdata, gdot, N, R, S) != 0)
        return ava_error_set(err, AVA_ECALLBACK,
                             WHO ": stress function failed at shear rate %g 1/s, N = %g Pa, R = %g J/m^3",
                             gdot, N, R);
    if (!isfinite(*S))
        return ava_error_set(err, AVA_ECALLBACK,
                             WHO ": stress function returned %g Pa at shear rate %g 1/s, N = %g Pa, R = %g J/m^3",
                             *S, gdot, N, R);
    return AVA_OK;
}

static int custom_stress(const void *vp, double gdot, double N, double R, double *S)
{
    return call(vp, gdot, N, R, S, NULL);
}

typedef struct inv_ctx {
    const ava_custom_params *p;
    double S, N, R;
    ava_error *err;
} inv_ctx;

static int residual(void *vctx, double g, double *f)
{
    inv_ctx *k = vctx;
    double s;
    int st = call(k->p, g, k->N, k->R, &s, k->err);
    *f = s - k->S;
    return st;
}

/* gdot = 0 where the law already carries S at rest (rigid); otherwise the
 * bracket grows by doubling from shear_rate_scale and Brent's method finds
 * the root.  Monotonicity is the caller's promise, not checked. */
static int custom_shear_rate(const void *vp, double S, double N, double R,
                             ava_policy policy, ava_local *out, ava_error *err)
{
    const ava_custom_params *p = vp;
    inv_ctx k = { p, S, N, R, err };
    double flo, fhi, lo = 0, hi = p->shear_rate_scale, g;
    int st;
    (void)policy;
    out->shear_rate = 0;
    out->mprime = 0;
    if ((st = residual(&k, 0, &flo))) return st;
    out->state = AVA_STATE_RIGID;
    if (flo >= 0) return AVA_OK;     /* carries S at rest */
    if ((st = residual(&k, hi, &fhi))) return st;
    for (int i = 0; fhi < 0; i++) {
        if (i == 1000)
            return ava_error_set(err, AVA_ENOSTEADY,
                                 WHO ": the law never reaches S = %g Pa (N = %g Pa, R = %g J/m^3) "
                                 "at any finite shear rate", S, N, R);
        lo = hi; flo = fhi; hi *= 2;
        if ((st = residual(&k, hi, &fhi))) return st;
    }
    st = ava__brent(residual, &k, lo, hi, flo, fhi, 1e-15 * hi, &g);
    if (st == AVA_ENOCONV || st == AVA_ENOROOT)
        return ava_error_set(err, st, WHO ": inversion %s at S = %g Pa (is the law non-decreasing?)",
                             st == AVA_ENOCONV ? "did not converge" : "lost its bracket", S);
    if (st) return st;
    out->shear_rate = g;
    if (g > 0) out->state = AVA_STATE_SHEARED;
    return AVA_OK;
}

static int custom_describe(const void *vp, char *buf, size_t size)
{
    const ava_custom_params *p = vp;
    return snprintf(buf, size,
                    "custom law S = f(gdot, N, R)%s%s, inverted by a bracketing root find; "
                    "S, N in Pa, gdot in 1/s, R in J/m^3",
                    p->label ? ": " : "", p->label ? p->label : "");
}

const ava_rheology_type ava_custom_type = {
    "custom", sizeof(ava_custom_params), 1,
    custom_check, custom_stress, custom_shear_rate, NULL, NULL, custom_describe, NULL,
    NULL, NULL, NULL,
};
