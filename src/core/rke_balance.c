/* avashear engine: R from the local production-decay balance (physics.md 3.5).
 *
 * dR/dt = 0 without diffusion in eq. 26 gives R = (alpha/beta) S gdot, and
 * gdot depends on R: at every height the balance is solved with the
 * rheology.  Where S exceeds the yield stress there is one root.  Below it
 * the jammed state R = 0 always solves the balance, and up to two more
 * roots may exist, both needing m' > m.  They are never picked silently:
 * CLIP takes the jammed state, ERROR refuses, ALLOW reports every branch:
 *   branch 0: jammed wherever the yield stress is not exceeded;
 *   branch 1: the upper root of the thinned state where it exists;
 *   branch 2: the lower root where two exist. */
#include <stdio.h>
#include "internal.h"

#define WHO "rke balance"
#define SCAN_POINTS 1000   /* heights scanned to count branches */

static int balance_check(const void *vp, ava_error *err)
{
    const ava_rke_balance_params *p = vp;
    int st;
    if ((st = ava__check_range_open(WHO, "alpha", p->alpha, 0, 1, "", err))) return st;
    if ((st = ava__check_positive(WHO, "beta", p->beta, "1/s", err))) return st;
    return ava__check_span(WHO, "beta", p->beta, "1/s", err);
}

typedef struct roots_at {
    double sheared;        /* the root with m' <= m, or NaN */
    double thin[2];        /* roots with m' > m, ascending */
    int nthin;
} roots_at;

static int find_roots(const ava__flow *f, const ava_rke_balance_params *p,
                      ava__node *nd, roots_at *out, ava_error *err)
{
    const ava_rheology *r = &f->pb->rheology;
    double roots[2], ratio = p->alpha / p->beta;
    int nr = 0, st;
    st = r->type->balance
             ? r->type->balance(r->params, nd->S, nd->N, ratio, roots, &nr, err)
             : ava__balance_generic(r->type, r->params, nd->S, nd->N, ratio, roots, &nr, err);
    if (st) return st;
    out->sheared = NAN;
    out->nthin = 0;
    for (int i = 0; i < nr; i++) {
        ava_local loc;
        if ((st = r->type->shear_rate(r->params, nd->S, nd->N, roots[i], AVA_POLICY_ALLOW, &loc, err)))
            return st;
        if (loc.state == AVA_STATE_OVERTHIN) out->thin[out->nthin++] = roots[i];
        else out->sheared = roots[i];
    }
    return AVA_OK;
}

typedef struct eval_ctx {
    const ava_rke_balance_params *p;
    int branch;
} eval_ctx;

static int eval_balance_at(const eval_ctx *c, const ava__flow *f, double z, ava__node *nd,
                           ava_error *err)
{
    const ava_rheology *r = &f->pb->rheology;
    roots_at ra;
    int st;

    ava__stresses(f, z, nd);
    if ((st = find_roots(f, c->p, nd, &ra, err))) return st;
    nd->R = 0;
    if (!isnan(ra.sheared)) {
        nd->R = ra.sheared;
    } else if (ra.nthin > 0) {
        if (f->pb->policy == AVA_POLICY_ERROR)
            return ava_error_set(err, AVA_EMPRIME,
                                 "at z = %.6g m: " WHO ": below the yield stress the balance has %d root%s "
                                 "with m' > m (R = %g J/m^3%s); policy 'clip' takes the jammed state R = 0, "
                                 "'allow' reports every branch",
                                 z, ra.nthin, ra.nthin > 1 ? "s" : "", ra.thin[ra.nthin - 1],
                                 ra.nthin > 1 ? " and lower" : "");
        if (f->pb->policy == AVA_POLICY_ALLOW) {
            if (c->branch == 1) nd->R = ra.thin[ra.nthin - 1];
            else if (c->branch == 2 && ra.nthin == 2) nd->R = ra.thin[0];
        }
    }
    if (nd->R > 0 && isnan(ra.sheared))   /* a thinned root: let it flow */
        return r->type->shear_rate(r->params, nd->S, nd->N, nd->R, AVA_POLICY_ALLOW, &nd->loc, err);
    return ava__invert(f, nd, err);
}

static int eval_balance(void *vctx, const ava__flow *f, const double *z, size_t n,
                        ava__node *nd, ava_error *err)
{
    for (size_t i = 0; i < n; i++) {
        int st = eval_balance_at(vctx, f, z[i], &nd[i], err);
        if (st) return st;
    }
    return AVA_OK;
}

static int balance_branches(const ava_problem *pb, int *count, ava_error *err)
{
    const ava_rke_balance_params *p = pb->rke.params;
    ava__flow f;
    int most = 0, st;
    ava__flow_init(&f, pb);
    *count = 1;
    if (pb->policy == AVA_POLICY_CLIP) return AVA_OK;
    size_t n = pb->points > SCAN_POINTS ? pb->points : SCAN_POINTS;
    for (size_t i = 0; i < n; i++) {
        ava__node nd;
        roots_at ra;
        ava__stresses(&f, f.h * (double)i / (double)(n - 1), &nd);
        if ((st = find_roots(&f, p, &nd, &ra, err))) return st;
        if (isnan(ra.sheared) && ra.nthin > most) most = ra.nthin;
        if (most > 0 && pb->policy == AVA_POLICY_ERROR)
            return ava_error_set(err, AVA_EMPRIME,
                                 "at z = %.6g m: " WHO ": below the yield stress the balance has roots "
                                 "with m' > m; policy 'clip' takes the jammed state R = 0, 'allow' "
                                 "reports every branch", nd.z);
    }
    *count = 1 + most;
    return AVA_OK;
}

static int balance_solve(const ava_problem *pb, int branch, ava_profile *out, ava_error *err)
{
    eval_ctx c = { pb->rke.params, branch };
    ava__flow f;
    int count, st;
    if ((st = balance_branches(pb, &count, err))) return st;
    if (branch < 0 || branch >= count)
        return ava_error_set(err, AVA_EINVAL, WHO ": branch = %d is outside [0, %d]", branch, count - 1);
    ava__flow_init(&f, pb);
    if ((st = ava__integrate(&f, eval_balance, &c, NULL, 0, out, NULL, err))) return st;
    out->branch = branch;
    return AVA_OK;
}

static int balance_describe(const void *vp, char *buf, size_t size)
{
    const ava_rke_balance_params *p = vp;
    return snprintf(buf, size,
                    "local production-decay balance R = (alpha/beta) S gdot (eq. 26 in steady state, "
                    "no diffusion) with alpha = %g, beta = %g 1/s, solved with the rheology at every height",
                    p->alpha, p->beta);
}

const ava_rke_type ava_rke_balance_type = {
    "balance", sizeof(ava_rke_balance_params), balance_check, NULL, NULL, NULL,
    balance_branches, balance_solve, balance_describe,
};
