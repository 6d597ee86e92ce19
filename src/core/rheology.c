/* avashear engine: operations common to every rheology type. */
#include <stdio.h>
#include "internal.h"

int ava_rheology_check(const ava_rheology *r, ava_error *err)
{
    if (!r || !r->type)
        return ava_error_set(err, AVA_EINVAL, "rheology: no constitutive law given");
    if (!r->params)
        return ava_error_set(err, AVA_EINVAL, "%s: no parameters given", r->type->name);
    return r->type->check(r->params, err);
}

int ava_rheology_describe(const ava_rheology *r, char *buf, size_t size)
{
    if (!r || !r->type || !r->params)
        return snprintf(buf, size, "no rheology");
    return r->type->describe(r->params, buf, size);
}

/* ---- generic local production-decay balance --------------------------- */

typedef struct balance_ctx {
    const ava_rheology_type *type;
    const void *params;
    double S, N, ratio;
    ava_error *err;
} balance_ctx;

/* F(R) = R - ratio S gdot(S, N, R), with the flow allowed to thin so that
 * F is continuous; which roots are physical is decided by the caller. */
static int balance_residual(void *vctx, double R, double *F)
{
    balance_ctx *c = vctx;
    ava_local loc;
    int st = c->type->shear_rate(c->params, c->S, c->N, R, AVA_POLICY_ALLOW,
                                 &loc, c->err);
    if (st) return st;
    *F = R - c->ratio * c->S * loc.shear_rate;
    return AVA_OK;
}

int ava__balance_generic(const ava_rheology_type *type, const void *params,
                         double S, double N, double ratio, double roots[2],
                         int *nroots, ava_error *err)
{
    balance_ctx c = { type, params, S, N, ratio, err };
    ava_local loc;
    int st;

    *nroots = 0;
    st = type->shear_rate(params, S, N, 0, AVA_POLICY_CLIP, &loc, err);
    if (st) return st;
    /* Where the material is rigid without R, only the jammed state R = 0 is
     * found on this generic path (the closed-form hooks find the others). */
    if (loc.state == AVA_STATE_RIGID || loc.shear_rate <= 0) return AVA_OK;

    double lo = 0, flo, hi = ratio * S * loc.shear_rate, fhi;
    if ((st = balance_residual(&c, lo, &flo))) return st;
    if ((st = balance_residual(&c, hi, &fhi))) return st;
    for (int i = 0; fhi < 0; i++) {   /* F grows like R for large R */
        if (i == 200)
            return ava_error_set(err, AVA_ENOSTEADY,
                                 "rke balance: production outgrows decay at S = %g Pa: "
                                 "no finite R balances it", S);
        lo = hi; flo = fhi; hi *= 2;
        if ((st = balance_residual(&c, hi, &fhi))) return st;
    }
    double R;
    st = ava__brent(balance_residual, &c, lo, hi, flo, fhi, 1e-14 * hi, &R);
    if (st == AVA_ENOCONV || st == AVA_ENOROOT)
        return ava_error_set(err, st, "rke balance: the root find %s at S = %g Pa",
                             st == AVA_ENOCONV ? "did not converge" : "lost its bracket", S);
    if (st) return st;
    roots[0] = R;
    *nroots = 1;
    return AVA_OK;
}
