/* avashear engine: the steady profile integrator and its diagnostics.
 *
 * u(z) = u0 + integral_0^z gdot dz' is computed panel by panel between the
 * output heights and the breakpoints of R.  Each panel uses the 5-point
 * Gauss-Lobatto rule (exact to degree 7), whose end nodes are shared with
 * the neighbours and whose midpoint and ends carry the nested Simpson rule:
 * |Lobatto - Simpson| bounds the error of the cruder rule, so a panel that
 * passes is resolved with a wide margin.  A panel that fails is bisected,
 * keeping its midpoint node.  Where the local state changes (rigid, sheared,
 * thinned beyond m), gdot has a kink or a jump: that height is located by
 * bisection and the panel is split there, so plug boundaries cost a few
 * evaluations instead of a cascade of bisections.  For the fit, a solve
 * can record its accepted panels, and the sensitivities du/dp are then
 * integrated over the same panels (ava__sensitivity, at the end). */
#include <float.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

/* ---- defaults and checks ----------------------------------------------- */

ava_slope ava_slope_defaults(void)
{
    ava_slope s = { 30, 2, 350, 9.81 };
    return s;
}

int ava_slope_check(const ava_slope *s, ava_error *err)
{
    int st;
    if ((st = ava__check_range_open("slope", "angle", s->angle, 0, 90, "deg", err)) ||
        (st = ava__check_positive("slope", "height", s->height, "m", err)) ||
        (st = ava__check_positive("slope", "density", s->density, "kg/m^3", err)) ||
        (st = ava__check_positive("slope", "gravity", s->gravity, "m/s^2", err)))
        return st;
    /* Positive is not enough: stresses rho g h and velocities must stay
     * far from double's overflow and underflow (found by fuzzing). */
    if ((st = ava__check_span("slope", "height", s->height, "m", err)) ||
        (st = ava__check_span("slope", "density", s->density, "kg/m^3", err)) ||
        (st = ava__check_span("slope", "gravity", s->gravity, "m/s^2", err)))
        return st;
    return AVA_OK;
}

ava_problem ava_problem_defaults(void)
{
    ava_problem pb;
    memset(&pb, 0, sizeof pb);
    pb.slope = ava_slope_defaults();
    pb.slip = 0;
    pb.points = 201;
    pb.policy = AVA_POLICY_CLIP;
    pb.tolerance = 1e-8;
    return pb;
}

int ava_problem_check(const ava_problem *pb, ava_error *err)
{
    int st;
    if (!pb) return ava_error_set(err, AVA_EINVAL, "solve: no problem given");
    if ((st = ava_slope_check(&pb->slope, err)) ||
        (st = ava_rheology_check(&pb->rheology, err)) ||
        (st = ava_rke_check(&pb->rke, err)) ||
        (st = ava__check_finite("solve", "slip", pb->slip, "m/s", err)))
        return st;
    if (pb->rke.type && pb->rke.type->prepare) {
        /* the checks that need the flow height, e.g. a table covering [0, h] */
        double cache[AVA_RKE_CACHE];
        if ((st = pb->rke.type->prepare(pb->rke.params, pb->slope.height, cache, err))) return st;
    }
    if (pb->points < 2)
        return ava_error_set(err, AVA_EINVAL, "solve: points = %zu is outside [2, inf)", pb->points);
    if (pb->policy != AVA_POLICY_CLIP && pb->policy != AVA_POLICY_ALLOW &&
        pb->policy != AVA_POLICY_ERROR)
        return ava_error_set(err, AVA_EINVAL,
                             "solve: policy = %d is not clip (0), allow (1) or error (2)", pb->policy);
    if (pb->heights) {
        double h = pb->slope.height;
        if (pb->heights[0] != 0 || fabs(pb->heights[pb->points - 1] - h) > 1e-12 * h)
            return ava_error_set(err, AVA_EINVAL,
                                 "solve: heights run from %g m to %g m but must start at 0 and end at "
                                 "the flow height %g m", pb->heights[0], pb->heights[pb->points - 1], h);
        for (size_t i = 1; i < pb->points; i++)
            if (!(pb->heights[i] > pb->heights[i - 1]))
                return ava_error_set(err, AVA_EINVAL,
                                     "solve: heights must increase strictly: heights[%zu] = %g m follows "
                                     "heights[%zu] = %g m", i + 1, pb->heights[i], i, pb->heights[i - 1]);
    }
    if (!(pb->tolerance >= 1e-15 && pb->tolerance <= 0.1))
        return ava_error_set(err, AVA_EINVAL, "solve: tolerance = %g is outside [1e-15, 0.1]",
                             pb->tolerance);
    return AVA_OK;
}

/* ---- profile storage --------------------------------------------------- */

ava_profile *ava_profile_alloc(size_t capacity)
{
    if (capacity < 2) return NULL;
    ava_profile *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->capacity = capacity;
    double **arrays[] = { &p->z, &p->u, &p->shear_rate, &p->rke, &p->stress,
                          &p->normal_stress, &p->mprime };
    for (size_t i = 0; i < sizeof arrays / sizeof arrays[0]; i++)
        if (!(*arrays[i] = malloc(capacity * sizeof(double)))) {
            ava_profile_free(p);
            return NULL;
        }
    if (!(p->state = malloc(capacity))) {
        ava_profile_free(p);
        return NULL;
    }
    return p;
}

void ava_profile_free(ava_profile *p)
{
    if (!p) return;
    free(p->z); free(p->u); free(p->shear_rate); free(p->rke);
    free(p->stress); free(p->normal_stress); free(p->mprime); free(p->state);
    free(p);
}

/* ---- quadrature constants ---------------------------------------------- */

/* 5-point Gauss-Lobatto on [-1, 1]: nodes -1, -x, 0, x, 1 with x = sqrt(3/7). */
static const double LOB_X = 0.65465367070797714380;
static const double LOB_W[5] = { 0.1, 49.0 / 90, 32.0 / 45, 49.0 / 90, 0.1 };

/* LOB_A[i][j] = integral from -1 to node i of the Lagrange basis polynomial
 * of node j: the interpolant's running integral, which gives u at the inner
 * nodes (for the integral of u^2) to the order of the interpolant. */
static const double LOB_A[5][5] = {
    { 0, 0, 0, 0, 0 },
    { 1.35456864372313801e-01, 2.39489538686823378e-01, -4.34714437331162259e-02,
      2.12716484508309843e-02, -7.40027848482906116e-03 },
    { 8.125e-02, 6.06368366646085510e-01, 16.0 / 45, -6.19239222016411128e-02, 1.875e-02 },
    { 1.07400278484829068e-01, 5.23172795993613438e-01, 7.54582554844227316e-01,
      3.04954905757621075e-01, -3.54568643723137955e-02 },
    { 0.1, 49.0 / 90, 32.0 / 45, 49.0 / 90, 0.1 },
};

/* The integral over the left half [-1, 0] of the cubic through the first
 * four nodes: with LOB_A[2] (the quartic through all five) a null rule of
 * degree 3 that checks the velocity at the midpoint of a paired panel. */
static const double LOB_HALF3[4] = { 0.0625, 6.50118366646085600e-01, 11.0 / 36,
                                     -1.81739222016411100e-02 };

#define MAX_DEPTH 60
#define STACK_SIZE 160
#define MAX_EVALUATIONS 20000000u

/* Work bounds that keep rounding noise from turning bisection into an
 * exponential cascade (at the threshold of motion, D = S - Y is a
 * difference of nearly equal numbers and gdot is noise, its state even
 * flipping between rigid and sheared).  Past them panels are accepted as
 * they are and counted in `unresolved`. */
#define STALLS_PER_POINT 4        /* bisections that did not halve the error */
#define TRANSITIONS_PER_POINT 4   /* located changes of state */
#define PANELS_PER_POINT 500

/* ---- evaluators -------------------------------------------------------- */

void ava__flow_init(ava__flow *f, const ava_problem *pb)
{
    const ava_rheology *r = &pb->rheology;
    double phi = pb->slope.angle * AVA_DEG;
    double rg = pb->slope.density * pb->slope.gravity;
    f->pb = pb;
    f->h = pb->slope.height;
    f->rgs = rg * sin(phi);
    f->rgc = rg * cos(phi);
    memset(f->law, 0, sizeof f->law);
    if (r->type->prepare) r->type->prepare(r->params, f->law);
}

int ava__invert_refused(const ava__node *nd, ava_error *err)
{
    if (err) {
        char detail[AVA_MESSAGE_SIZE];
        memcpy(detail, err->message, sizeof detail);
        ava_error_set(err, AVA_EMPRIME, "at z = %.6g m: %s", nd->z, detail);
    }
    return AVA_EMPRIME;
}

int ava__eval_prescribed(void *ctx, const ava__flow *f, const double *z, size_t n,
                         ava__node *nd, ava_error *err)
{
    /* Everything the loop needs in locals: the calls it makes could, as
     * far as the compiler knows, change what f points to. */
    const ava_rke_type *rt = f->pb->rke.type;
    const void *rp = f->pb->rke.params;
    const ava_rheology_type *lt = f->pb->rheology.type;
    const void *lp = f->pb->rheology.params;
    const double *law = f->law;
    ava_policy policy = (ava_policy)f->pb->policy;
    for (size_t i = 0; i < n; i++) {
        int st;
        ava__stresses(f, z[i], &nd[i]);
        nd[i].R = 0;
        if (rt) {
            if (rt->value(rp, ctx, z[i], &nd[i].R))
                return ava_error_set(err, AVA_ECALLBACK, "rke %s: R(z) failed at z = %g m",
                                     rt->name, z[i]);
            if (!(nd[i].R >= 0 && nd[i].R <= DBL_MAX))   /* negative, infinite or NaN */
                return ava_error_set(err, AVA_EINVAL,
                                     "rke %s: R(z = %g m) = %g J/m^3 is outside [0, inf) J/m^3",
                                     rt->name, z[i], nd[i].R);
        }
        st = lt->shear_rate_prepared
                 ? lt->shear_rate_prepared(lp, law, nd[i].S, nd[i].N, nd[i].R, policy, &nd[i].loc, err)
                 : lt->shear_rate(lp, nd[i].S, nd[i].N, nd[i].R, policy, &nd[i].loc, err);
        if (st) return st == AVA_EMPRIME ? ava__invert_refused(&nd[i], err) : st;
    }
    return AVA_OK;
}

/* ---- the integrator ---------------------------------------------------- */

typedef struct integ {
    const ava__flow *f;
    ava__eval_fn eval;
    void *ctx;
    ava_error *err;
    const ava_rheology *split;   /* the law, where its split is summed over the nodes */
    ava__record *rec;            /* where the panels are recorded, or NULL */
    int mid_out;                 /* output index of a paired panel's midpoint */
    double tol, h, scale_g, scale_R;
    double allow_w, allow;       /* the last panel width and its error budget */
    double u;                    /* velocity at the start of the next panel [m/s] */
    double int_g, int_u, int_u2, int_R, int_d, phi_v, phi_n, phi_r;
    double rigid_from, over_thick, over_from, over_to;
    size_t evals, panels, unresolved;
    size_t stalls, transitions, max_stalls, max_transitions, max_panels;
} integ;

typedef struct panel {
    ava__node a, b;
    int depth;
    double parent_error;   /* |Lobatto - Simpson| of the panel it came from */
} panel;

static AVA_NOINLINE int too_many(integ *I)
{
    return ava_error_set(I->err, AVA_ENOCONV,
                         "solve: quadrature needed more than %u evaluations", MAX_EVALUATIONS);
}

static inline int evaluate(integ *I, const double *z, size_t n, ava__node *nd)
{
    if ((I->evals += n) > MAX_EVALUATIONS) return too_many(I);
    return I->eval(I->ctx, I->f, z, n, nd, I->err);
}

/* The scales panel errors are judged against: the largest h |gdot| and
 * h R seen so far (a NaN leaves them as they are). */
static inline void node_scale(integ *I, const ava__node *nd)
{
    double g = I->h * fabs(nd->loc.shear_rate), R = I->h * fabs(nd->R);
    if (g > I->scale_g) I->scale_g = g;
    if (R > I->scale_R) I->scale_R = R;
}

/* fmax without the call into libm: the larger, or the one that is a number. */
static inline double larger(double a, double b)
{
    return (a > b || isnan(b)) ? a : b;
}

/* ---- the record of a solve (for the sensitivities) ---- */

void ava__record_free(ava__record *r)
{
    if (!r) return;
    free(r->nodes);
    free(r->mid);
    free(r->jumps);
    memset(r, 0, sizeof *r);
}

static AVA_NOINLINE void record_panel(ava__record *r, const ava__node *const nd[5], int mid)
{
    if (r->failed) return;
    if (r->panels == r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 256;
        ava__node *nodes = realloc(r->nodes, 5 * cap * sizeof *nodes);
        if (nodes) r->nodes = nodes;
        int *m = nodes ? realloc(r->mid, cap * sizeof *m) : NULL;
        if (m) r->mid = m;
        if (!nodes || !m) { r->failed = 1; return; }
        r->cap = cap;
    }
    for (int j = 0; j < 5; j++) r->nodes[5 * r->panels + j] = *nd[j];
    r->mid[r->panels++] = mid;
}

/* Changes of state are located in order of z but for one nested inside the
 * left part of another: the record keeps them sorted (pairs of nodes). */
static int cmp_jump(const void *x, const void *y)
{
    double a = ((const ava__node *)x)->z, b = ((const ava__node *)y)->z;
    return (a > b) - (a < b);
}

static AVA_NOINLINE void record_jump(ava__record *r, const ava__node *lo, const ava__node *hi)
{
    if (r->failed) return;
    if (r->njumps == r->jcap) {
        size_t cap = r->jcap ? 2 * r->jcap : 16;
        ava__node *j = realloc(r->jumps, 2 * cap * sizeof *j);
        if (!j) { r->failed = 1; return; }
        r->jumps = j;
        r->jcap = cap;
    }
    r->jumps[2 * r->njumps] = *lo;
    r->jumps[2 * r->njumps + 1] = *hi;
    r->njumps++;
}

/* Adds an accepted panel's contributions to every integral.  g5 and r5 are
 * the panel's Lobatto integrals of gdot and R, computed by its checks.
 *
 * The stresses are linear in z (eq. 48: S = rho g sin(phi) (h - z), N the
 * same with cos), so their work integrals follow from one integral,
 * int (h - z) gdot = int (b - z) gdot + (h - b) int gdot over the panel
 * [a, b]; int (b - z) gdot is also int u by parts. */
static inline void accept(integ *I, const ava__node *const nd[5], double g5, double r5,
                          double *u_mid)
{
    double a = nd[0]->z, b = nd[4]->z, w = b - a, hw = 0.5 * w, u = I->u;
    double g[5];
    for (int j = 0; j < 5; j++) g[j] = nd[j]->loc.shear_rate;
    double Ub = LOB_W[0] * w * g[0];   /* b - z: w at the first node, 0 at the last */
    double s1 = LOB_A[1][0] * g[0], s2 = LOB_A[2][0] * g[0], s3 = LOB_A[3][0] * g[0];
    for (int j = 1; j < 5; j++) {
        if (j < 4) Ub += LOB_W[j] * (b - nd[j]->z) * g[j];
        s1 += LOB_A[1][j] * g[j];
        s2 += LOB_A[2][j] * g[j];
        s3 += LOB_A[3][j] * g[j];
    }
    /* u at the inner nodes from the interpolant's running integral; at the
     * ends it is u and u + g5 (LOB_A's first row is 0, its last LOB_W). */
    double u1 = u + hw * s1, u2 = u + hw * s2, u3 = u + hw * s3, ub = u + g5;
    if (u_mid) {
        /* The quartic's half-panel weights include a negative one, so where
         * gdot varies sharply (within the tolerance) u2 may leave [u, ub]
         * by a rounding-sized amount; u is monotone in z (fuzz finding F13). */
        double lo = u < ub ? u : ub, hi = u < ub ? ub : u;
        *u_mid = u2 < lo ? lo : u2 > hi ? hi : u2;
    }
    double U2 = LOB_W[0] * u * u + LOB_W[1] * u1 * u1 + LOB_W[2] * u2 * u2 +
                LOB_W[3] * u3 * u3 + LOB_W[4] * ub * ub;
    if (I->split) {
        const ava_rheology *r = I->split;
        double pv = 0, pn = 0, pr = 0;
        for (int j = 0; j < 5; j++) {
            ava_split s;
            r->type->split(r->params, nd[j]->S, nd[j]->N, nd[j]->R, &nd[j]->loc, &s);
            pv += LOB_W[j] * s.viscous;
            pn += LOB_W[j] * s.yield;
            pr += LOB_W[j] * s.random;
        }
        I->phi_v += hw * pv;
        I->phi_n += hw * pn;
        I->phi_r += hw * pr;
    }
    I->int_u += w * u + hw * Ub;
    I->int_u2 += hw * U2;
    I->int_R += r5;
    I->int_d += hw * Ub + (I->h - b) * g5;
    I->int_g += g5;
    I->u = ub;
    if (I->rec) record_panel(I->rec, nd, u_mid ? I->mid_out : -1);

    int state = nd[2]->loc.state;
    if (state == AVA_STATE_RIGID) {
        if (isnan(I->rigid_from)) I->rigid_from = a;
    } else {
        I->rigid_from = NAN;
    }
    if (state == AVA_STATE_OVERTHIN) {
        I->over_thick += w;
        if (isnan(I->over_from)) I->over_from = a;
        I->over_to = b;
    }
    I->panels++;
}

static void push(panel *stack, int *top, const ava__node *a, const ava__node *b, int depth,
                 double parent_error)
{
    stack[*top].a = *a;
    stack[*top].b = *b;
    stack[*top].depth = depth;
    stack[*top].parent_error = parent_error;
    (*top)++;
}

/* A panel's checks: its Lobatto integrals of gdot and R, and their
 * distances to the nested Simpson rule. */
typedef struct checks {
    double g5, r5, dg, dr;
} checks;

static inline void panel_checks(const ava__node *const nd[5], double w, checks *c)
{
    /* sums from their first term, not from 0 (x + 0 is an addition) */
    double g = LOB_W[0] * nd[0]->loc.shear_rate, r = LOB_W[0] * nd[0]->R, hw = 0.5 * w;
    for (int j = 1; j < 5; j++) {
        g += LOB_W[j] * nd[j]->loc.shear_rate;
        r += LOB_W[j] * nd[j]->R;
    }
    g *= hw;
    r *= hw;
    double g3 = w / 6 * (nd[0]->loc.shear_rate + 4 * nd[2]->loc.shear_rate + nd[4]->loc.shear_rate);
    double r3 = w / 6 * (nd[0]->R + 4 * nd[2]->R + nd[4]->R);
    c->g5 = g;
    c->r5 = r;
    c->dg = fabs(g - g3);
    c->dr = fabs(r - r3);
}

/* The panel's error: the distances relative to the scales, the larger. */
static inline double panel_error(const integ *I, const checks *c)
{
    return larger(c->dg / I->scale_g, c->dr / I->scale_R);
}

/* !(panel_error > allow) without the divisions: a quotient that is NaN
 * (0/0, nothing flows or no R anywhere) is passed over as in larger(). */
static inline int panel_fine(const integ *I, const checks *c, double allow)
{
    return !(c->dg > allow * I->scale_g) && !(c->dr > allow * I->scale_R);
}

/* The error budget of a panel of width w: tol sqrt(w/h), so that a
 * square-root singularity (Bagnold at the free surface) still converges
 * in about 35 halvings.  Panels of one width in a row share one root. */
static inline double panel_allow(integ *I, double w)
{
    if (w != I->allow_w) {
        I->allow_w = w;
        I->allow = I->tol * sqrt(w / I->h);
    }
    return I->allow;
}

/* Integrates from node a to node b, which must follow the last accepted
 * panel.  Depth-first with the left half first, so panels arrive in order
 * of z and I->u is always the velocity at the current panel's start: a
 * split panel stacks its right half and goes on with its left half in
 * place, and the stack holds the right halves still to do.
 *
 * With `pair` (an output node between a and b whose paired panel failed,
 * see paired() below), the panel is split there first, with pair_error
 * the failed panel's error; *u_pair receives the velocity at the pair. */
static AVA_NOINLINE int interval(integ *I, const ava__node *a, const ava__node *b,
                                 const ava__node *pair, double *u_pair, double pair_error)
{
    panel stack[STACK_SIZE];
    ava__node in[3], ends[2];     /* inner nodes; ends that are not the caller's */
    const ava__node *A = a, *B = b;
    int top = 0, depth = 0, st, k;
    double parent_error = INFINITY, h = I->h;
    volatile const int *stop = I->f->pb->interrupt;

    if (pair) {
        push(stack, &top, pair, b, 1, pair_error);
        ends[1] = *pair;
        B = &ends[1];
        depth = 1;
        parent_error = pair_error;
    }

    for (;;) {
        double w = B->z - A->z, mid = 0.5 * (A->z + B->z), hw = 0.5 * w;

        if (stop && *stop) return ava_error_set(I->err, AVA_EINTR, "solve: interrupted");
        if (!(w > 0)) goto next;
        double zs[3] = { mid - hw * LOB_X, mid, mid + hw * LOB_X };   /* in order of z */
        if ((st = evaluate(I, zs, 3, in))) return st;
        node_scale(I, &in[0]);
        node_scale(I, &in[1]);
        node_scale(I, &in[2]);
        const ava__node *const nd[5] = { A, &in[0], &in[1], &in[2], B };

        int room = top + 2 <= STACK_SIZE && depth < MAX_DEPTH && I->panels < I->max_panels;
        /* The free surface is a single point: its gdot = 0 (rigid) does
         * not make a plug, so its state is left out of the comparison. */
        int last = B->z >= h ? 3 : 4;
        for (k = 0; k < last; k++)
            if (nd[k]->loc.state != nd[k + 1]->loc.state) break;
        if (k < last && room && I->transitions < I->max_transitions) {
            /* A change of state between nodes k and k+1: locate it. */
            ava__node buf[3], *lo = &buf[0], *hi = &buf[1], *m = &buf[2], *t;
            *lo = *nd[k];
            *hi = *nd[k + 1];
            for (int it = 0; it < 80 && hi->z - lo->z > 4 * DBL_EPSILON * h; it++) {
                double zm = 0.5 * (lo->z + hi->z);
                if ((st = evaluate(I, &zm, 1, m))) return st;
                if (m->loc.state == lo->loc.state) { t = lo; lo = m; m = t; }
                else { t = hi; hi = m; m = t; }
            }
            I->transitions++;
            if (I->rec) record_jump(I->rec, lo, hi);
            push(stack, &top, hi, B, depth + 1, INFINITY);
            ends[1] = *lo;
            B = &ends[1];
            depth++;
            parent_error = INFINITY;
            continue;
        }

        checks c;
        panel_checks(nd, w, &c);
        int fine = panel_fine(I, &c, panel_allow(I, w));   /* also for 0/0: nothing flows */
        if (!fine) {
            /* A smooth integrand loses a factor 32 per halving, a singular
             * or discontinuous one at least 2; noise loses about 2 in
             * *both* halves, everywhere.  Stalls are counted and, past a
             * budget, no longer split. */
            double error = panel_error(I, &c);
            int stalled = error > 0.6 * parent_error;
            if (stalled) I->stalls++;
            if (room && w > 1e-13 * h && !(stalled && I->stalls > I->max_stalls)) {
                push(stack, &top, nd[2], B, depth + 1, error);
                ends[1] = *nd[2];
                B = &ends[1];
                depth++;
                parent_error = error;
                continue;
            }
        }
        if (!fine || k < last) {
            I->unresolved++;
            if (I->rec) I->rec->failed = 1;
        }
        accept(I, nd, c.g5, c.r5, NULL);
    next:
        if (top == 0) return AVA_OK;
        top--;
        ends[0] = stack[top].a;
        ends[1] = stack[top].b;
        A = &ends[0];
        B = &ends[1];
        depth = stack[top].depth;
        parent_error = stack[top].parent_error;
        if (pair && A->z == pair->z) *u_pair = I->u;   /* left half done */
    }
}

/* The heights of the inner nodes x-, x+ of the panel [za, zc]. */
static inline void inner_heights(double za, double zc, double z[2])
{
    double w = zc - za, mid = 0.5 * (za + zc), hw = 0.5 * w;
    z[0] = mid - hw * LOB_X;
    z[1] = mid + hw * LOB_X;
}

/* The panel [a, c] with the output node b as its Lobatto midpoint, where
 * b is halfway between a and c: two new evaluations for two output
 * intervals where the profile is smooth, the common case, straight
 * through.  It is accepted only if the velocity at the midpoint (from the
 * quartic through the five nodes) also passes a null-rule check;
 * otherwise, or at a change of state, it is split at b and each half goes
 * the ordinary way (interval).  *u_mid receives the velocity at b. */
static inline int paired(integ *I, const ava__node *a, const ava__node *b, const ava__node *c,
                         double *u_mid)
{
    double w = c->z - a->z, hw = 0.5 * w, error = INFINITY, zs[2];
    volatile const int *stop = I->f->pb->interrupt;
    ava__node in[2];
    int st, k;

    if (stop && *stop) return ava_error_set(I->err, AVA_EINTR, "solve: interrupted");
    inner_heights(a->z, c->z, zs);
    if ((st = evaluate(I, zs, 2, in))) return st;
    node_scale(I, &in[0]);
    node_scale(I, &in[1]);
    const ava__node *const nd[5] = { a, &in[0], b, &in[1], c };
    int last = c->z >= I->h ? 3 : 4;   /* the free surface's state does not count */
    for (k = 0; k < last; k++)
        if (nd[k]->loc.state != nd[k + 1]->loc.state) break;
    if (k == last) {
        checks ck;
        panel_checks(nd, w, &ck);
        double allow = panel_allow(I, w), d = (LOB_A[2][0] - LOB_HALF3[0]) * a->loc.shear_rate;
        for (int j = 1; j < 4; j++) d += (LOB_A[2][j] - LOB_HALF3[j]) * nd[j]->loc.shear_rate;
        d += LOB_A[2][4] * c->loc.shear_rate;
        /* |hw d| / scale_g <= allow, false for 0/0 */
        if (panel_fine(I, &ck, allow) && I->scale_g > 0 && fabs(hw * d) <= allow * I->scale_g) {
            accept(I, nd, ck.g5, ck.r5, u_mid);
            return AVA_OK;
        }
        error = panel_error(I, &ck);
    }
    return interval(I, a, c, b, u_mid, error);
}

static void store(ava_profile *out, size_t i, const ava__node *nd)
{
    out->z[i] = nd->z;
    out->stress[i] = nd->S;
    out->normal_stress[i] = nd->N;
    out->rke[i] = nd->R;
    out->shear_rate[i] = nd->loc.shear_rate;
    out->mprime[i] = nd->loc.mprime;
    out->state[i] = (unsigned char)nd->loc.state;
}

static void load(const ava_profile *out, size_t i, ava__node *nd)
{
    nd->z = out->z[i];
    nd->S = out->stress[i];
    nd->N = out->normal_stress[i];
    nd->R = out->rke[i];
    nd->loc.shear_rate = out->shear_rate[i];
    nd->loc.mprime = out->mprime[i];
    nd->loc.state = out->state[i];
}

/* c x, and 0 where x = 0 whatever c (a rigid layer does no work, even
 * against an infinite yield stress). */
static double term(double c, double x)
{
    return x == 0 ? 0 : c * x;
}

/* One part of a split linear in the layer's integrals.  int S gdot and
 * int N gdot are rho g sin(phi) and rho g cos(phi) times int (h - z) gdot:
 * the gradients go into the coefficients first, so that a part with a
 * tiny coefficient does not overflow with an integral it hardly sees. */
static double split_part(const integ *I, double c_g, double c_s, double c_n, double c_r)
{
    return term(c_g, I->int_g) + term(c_s * I->f->rgs, I->int_d) +
           term(c_n * I->f->rgc, I->int_d) + term(c_r, I->int_R);
}

#define BATCH 32   /* output heights evaluated per call of the evaluator */

int ava__integrate(const ava__flow *f, ava__eval_fn eval, void *ctx,
                   const double *breaks, size_t nbreaks, ava_profile *out,
                   ava__record *rec, ava_error *err)
{
    const ava_problem *pb = f->pb;
    const ava_rheology_type *law = pb->rheology.type;
    size_t n = pb->points, ib = 0;
    double h = f->h, dz = h / (double)(n - 1);
    ava_split_linear lin;
    integ I;
    int st;

    memset(&I, 0, sizeof I);
    I.f = f; I.eval = eval; I.ctx = ctx; I.err = err;
    I.tol = pb->tolerance;
    I.h = h;
    I.u = pb->slip;
    I.rigid_from = I.over_from = I.over_to = NAN;
    I.max_stalls = 64 + STALLS_PER_POINT * (n + nbreaks);
    I.max_transitions = 64 + TRANSITIONS_PER_POINT * (n + nbreaks);
    I.max_panels = 4096 + PANELS_PER_POINT * (n + nbreaks);
    if ((I.rec = rec)) rec->panels = rec->njumps = 0, rec->failed = 0;
    int linear = law->split_linear && law->split_linear(pb->rheology.params, &lin);
    if (!linear && law->split) I.split = &pb->rheology;
    out->points = 0;

    /* Output heights first: their values are stored as they are and set
     * the scales against which panel errors are judged. */
    for (size_t i0 = 0; i0 < n; i0 += BATCH) {
        ava__node nd[BATCH];
        double z[BATCH];
        size_t m = n - i0 < BATCH ? n - i0 : BATCH;
        if (pb->heights) memcpy(z, pb->heights + i0, m * sizeof *z);
        else for (size_t j = 0; j < m; j++) z[j] = dz * (double)(i0 + j);
        if (i0 + m == n) z[m - 1] = h;   /* the free surface exactly */
        if ((st = evaluate(&I, z, m, nd))) return st;
        for (size_t j = 0; j < m; j++) {
            store(out, i0 + j, &nd[j]);
            node_scale(&I, &nd[j]);
        }
    }
    out->u[0] = pb->slip;
    ava__node buf[3], *a = &buf[0], *b = &buf[1], *c = &buf[2], *t;
    load(out, 0, a);
    for (size_t i = 0; i + 1 < n;) {
        load(out, i + 1, b);
        while (ib < nbreaks && breaks[ib] <= a->z + 1e-12 * h) ib++;
        /* Two equal output intervals with no breakpoint make one panel. */
        if (i + 2 < n && !(ib < nbreaks && breaks[ib] < out->z[i + 2] - 1e-12 * h) &&
            fabs(b->z - 0.5 * (a->z + out->z[i + 2])) <= 4 * DBL_EPSILON * h) {
            load(out, i + 2, c);
            double u_mid = NAN;
            I.mid_out = (int)(i + 1);
            if ((st = paired(&I, a, b, c, &u_mid))) return st;
            out->u[i + 1] = u_mid;
            out->u[i + 2] = I.u;
            t = a; a = c; c = t;
            i += 2;
            continue;
        }
        for (; ib < nbreaks && breaks[ib] < b->z - 1e-12 * h; ib++) {
            if ((st = evaluate(&I, &breaks[ib], 1, c))) return st;
            node_scale(&I, c);
            if ((st = interval(&I, a, c, NULL, NULL, INFINITY))) return st;
            t = a; a = c; c = t;
        }
        if ((st = interval(&I, a, b, NULL, NULL, INFINITY))) return st;
        out->u[i + 1] = I.u;
        t = a; a = b; b = t;
        i++;
    }

    if (rec && rec->njumps > 1) qsort(rec->jumps, rec->njumps, 2 * sizeof *rec->jumps, cmp_jump);
    double mean = I.int_u / h, dissipation = f->rgs * I.int_d;   /* int S gdot dz */
    double gravity = f->rgs * I.int_u, basal = f->rgs * h * pb->slip;
    if (!isfinite(mean) || !isfinite(I.u) || !isfinite(dissipation) || !isfinite(I.int_R) ||
        !isfinite(gravity) || !isfinite(basal)) {
        /* positive, finite parameters (or a slip near DBL_MAX) whose
         * products leave double range */
        return ava_error_set(err, AVA_EINVAL,
                             "solve: the profile leaves the range of double precision (U_m = %g m/s, "
                             "u(h) = %g m/s, dissipation = %g W/m^2, gravity work = %g W/m^2): "
                             "some parameter is too extreme", mean, I.u, dissipation, gravity);
    }
    if (linear) {
        I.phi_v = split_part(&I, lin.shear_rate.viscous, lin.work.viscous,
                             lin.normal_work.viscous, lin.rke.viscous);
        I.phi_n = split_part(&I, lin.shear_rate.yield, lin.work.yield,
                             lin.normal_work.yield, lin.rke.yield);
        I.phi_r = split_part(&I, lin.shear_rate.random, lin.work.random,
                             lin.normal_work.random, lin.rke.random);
    }
    int has_split = linear || law->split;
    out->points = n;
    out->mean_velocity = mean;
    out->surface_velocity = out->u[n - 1];
    out->mean_rke = I.int_R / h;
    out->basal_shear_rate = out->shear_rate[0];
    out->plug_thickness = isnan(I.rigid_from) ? 0 : h - I.rigid_from;
    out->dissipation = dissipation;
    out->dissipation_viscous = has_split ? I.phi_v : NAN;
    out->dissipation_yield = has_split ? I.phi_n : NAN;
    out->dissipation_random = has_split ? I.phi_r : NAN;
    out->gravity_work = gravity;
    out->basal_work = basal;
    out->surface_factor = mean != 0 ? out->surface_velocity / mean : NAN;
    out->shear_factor = mean != 0 ? out->basal_shear_rate * h / mean : NAN;
    out->momentum_factor = mean != 0 ? I.int_u2 / (h * mean * mean) : NAN;
    out->overthin_thickness = I.over_thick;
    out->overthin_from = I.over_from;
    out->overthin_to = I.over_to;
    out->rke_top_outflow = 0;
    out->branch = 0;
    out->evaluations = I.evals;
    out->panels = I.panels;
    out->unresolved = I.unresolved;
    return AVA_OK;
}

/* ---- sensitivities ---------------------------------------------------- */

int ava__variant_init(ava__variant *v, const ava_problem *moved, int same_R, ava_error *err)
{
    memset(v, 0, sizeof *v);
    ava__flow_init(&v->f, moved);
    v->same_R = same_R;
    if (moved->rke.type && moved->rke.type->prepare)
        return moved->rke.type->prepare(moved->rke.params, v->f.h, v->rke, err);
    return AVA_OK;
}

/* The moved problem at height z; at a node of the solve (base) whose R is
 * unchanged, with that R. */
static int variant_eval(const ava__variant *v, double z, const ava__node *base, ava__node *nd,
                        ava_error *err)
{
    if (base && v->same_R) {
        ava__stresses(&v->f, z, nd);
        nd->R = base->R;
        return ava__invert(&v->f, nd, err);
    }
    return ava__eval_prescribed((void *)v->rke, &v->f, &z, 1, nd, err);
}

/* Failures of a variant that say nothing about differentiability. */
static int stops(int st)
{
    return st == AVA_EINTR || st == AVA_ECALLBACK || st == AVA_ENOMEM;
}

/* d gdot/dp at a node, the forward difference of the moved law; where the
 * move changes the node's state (it lies at a change of state that moves
 * with p) the backward difference, which keeps it on its side. */
static int node_derivative(const ava__variant *up, const ava__variant *down, double step,
                           const ava__node *nd, double *dg, ava_error *err)
{
    ava__node m;
    int st = variant_eval(up, nd->z, nd, &m, err);
    if (stops(st)) return st;
    if (!st && m.loc.state == nd->loc.state) {
        *dg = (m.loc.shear_rate - nd->loc.shear_rate) / step;
        return AVA_OK;
    }
    st = variant_eval(down, nd->z, nd, &m, err);
    if (stops(st)) return st;
    if (!st && m.loc.state == nd->loc.state) {
        *dg = (nd->loc.shear_rate - m.loc.shear_rate) / step;
        return AVA_OK;
    }
    return AVA_ENOCONV;
}

/* The state of the moved problem at z (-1 where it fails). */
static int variant_state(const ava__variant *v, double z, int *state, ava_error *err)
{
    ava__node m;
    int st = variant_eval(v, z, NULL, &m, err);
    if (stops(st)) return st;
    *state = st ? -1 : m.loc.state;
    return AVA_OK;
}

/* A located change of state between the nodes lo and hi, where gdot jumps
 * by g(lo) - g(hi): the jump times dz/dp, the move of the change of state
 * under the up variant, found by bisection like the change itself. */
static int jump_term(const ava__variant *up, double step, const ava__node *lo,
                     const ava__node *hi, double h, double *term, ava_error *err)
{
    int st, s_lo, s_hi, s;
    *term = 0;
    if ((st = variant_state(up, lo->z, &s_lo, err)) || (st = variant_state(up, hi->z, &s_hi, err)))
        return st;
    if (s_lo == lo->loc.state && s_hi == hi->loc.state)
        return AVA_OK;               /* it stays within [lo, hi]: moves less than 4 ulp of h */
    /* Step away from [lo, hi] on the side it moved to, doubling, until the
     * up variant shows the state of that side again; then [a, b] has lo's
     * state at a and hi's at b. */
    int below = s_lo != lo->loc.state;     /* it moved below lo */
    int target = below ? lo->loc.state : hi->loc.state;
    int other = below ? hi->loc.state : lo->loc.state;
    double prev = below ? lo->z : hi->z, a = lo->z, b = hi->z, d = 4 * DBL_EPSILON * h;
    if ((below ? s_lo : s_hi) != other) return AVA_ENOCONV;
    for (int it = 0;; it++, d *= 2) {
        double z = below ? lo->z - d : hi->z + d;
        if (it == 64 || z < 0 || z > h) return AVA_ENOCONV;
        if ((st = variant_state(up, z, &s, err))) return st;
        if (s == target) {
            if (below) { a = z; b = prev; } else { a = prev; b = z; }
            break;
        }
        if (s != other) return AVA_ENOCONV;
        prev = z;
    }
    for (int it = 0; it < 200 && b - a > 4 * DBL_EPSILON * h; it++) {
        double z = 0.5 * (a + b);
        if ((st = variant_state(up, z, &s, err))) return st;
        if (s == lo->loc.state) a = z;
        else if (s == hi->loc.state) b = z;
        else return AVA_ENOCONV;
    }
    *term = (lo->loc.shear_rate - hi->loc.shear_rate) * (0.5 * (a + b) - 0.5 * (lo->z + hi->z)) / step;
    return AVA_OK;
}

int ava__sensitivity(const ava__record *rec, const ava_profile *out, const ava__variant *up,
                     const ava__variant *down, double step, double *du, ava_error *err)
{
    const ava__node *nd = rec->nodes;
    volatile const int *stop = up->f.pb->interrupt;
    size_t n = out->points, j = 0, jj = 0;
    double h = up->f.h, s = 0, gmax = 0, dg[5], last_b = NAN, last_dg = 0;
    int st;

    if (rec->failed || rec->panels == 0) return AVA_ENOCONV;
    if (rec->njumps)   /* the scale a jump is measured against */
        for (size_t i = 0; i < 5 * rec->panels; i++) gmax = larger(gmax, fabs(nd[i].loc.shear_rate));
    while (j < n && out->z[j] <= nd[0].z) du[j++] = 0;
    for (size_t p = 0; p < rec->panels; p++, nd += 5) {
        double a = nd[0].z, b = nd[4].z, hw = 0.5 * (b - a), G = 0, M = 0;
        if (stop && *stop) return ava_error_set(err, AVA_EINTR, "solve: interrupted");
        for (; jj < rec->njumps && rec->jumps[2 * jj].z <= a; jj++) {
            const ava__node *lo = &rec->jumps[2 * jj], *hi = lo + 1;
            double term = 0;
            if (fabs(lo->loc.shear_rate - hi->loc.shear_rate) > 1e-10 * gmax &&
                (st = jump_term(up, step, lo, hi, h, &term, err)))
                return st;
            s += term;
        }
        for (int k = 0; k < 5; k++) {
            if (k == 0 && a == last_b) { dg[0] = last_dg; continue; }   /* the last panel's end */
            if ((st = node_derivative(up, down, step, &nd[k], &dg[k], err))) return st;
        }
        for (int k = 0; k < 5; k++) {
            G += LOB_W[k] * dg[k];
            M += LOB_A[2][k] * dg[k];
        }
        int mid = rec->mid[p];
        if (mid >= 0 && (size_t)mid < n) du[mid] = s + hw * M;
        s += hw * G;
        for (; j < n && out->z[j] <= b; j++) {
            if (out->z[j] == b) du[j] = s;
            else if ((int)j != mid) return AVA_ENOCONV;   /* an output inside a panel */
        }
        last_b = b;
        last_dg = dg[4];
    }
    return j == n ? AVA_OK : AVA_ENOCONV;
}

/* ---- public entry points ----------------------------------------------- */

static int solve_prescribed(const ava_problem *pb, ava_profile *out, ava__record *rec,
                            ava_error *err)
{
    double cache[AVA_RKE_CACHE] = { 0 };
    double *breaks = NULL;
    size_t nb = 0;
    ava__flow f;
    int st;

    ava__flow_init(&f, pb);
    if (pb->rke.type) {
        if ((st = pb->rke.type->prepare(pb->rke.params, f.h, cache, err))) return st;
        if (pb->rke.type->breakpoints) {
            nb = pb->rke.type->breakpoints(pb->rke.params, f.h, NULL, 0);
            if (nb && !(breaks = malloc(nb * sizeof *breaks)))
                return ava_error_set(err, AVA_ENOMEM, "solve: out of memory for %zu breakpoints", nb);
            pb->rke.type->breakpoints(pb->rke.params, f.h, breaks, nb);
        }
    }
    st = ava__integrate(&f, ava__eval_prescribed, cache, breaks, nb, out, rec, err);
    free(breaks);
    return st;
}

int ava__solve_prescribed(const ava_problem *pb, ava_profile *out, ava_error *err)
{
    return solve_prescribed(pb, out, NULL, err);
}

static int begin(const ava_problem *pb, ava_profile *out, ava_error *err)
{
    int st;
    ava_error_clear(err);
    if (!out) return ava_error_set(err, AVA_EINVAL, "solve: no profile to write into");
    out->points = 0;
    if ((st = ava_problem_check(pb, err))) return st;
    if (pb->points > out->capacity)
        return ava_error_set(err, AVA_EINVAL,
                             "solve: points = %zu exceeds the profile's capacity of %zu",
                             pb->points, out->capacity);
    return AVA_OK;
}

int ava_solve_branch(const ava_problem *pb, int branch, ava_profile *out, ava_error *err)
{
    int st = begin(pb, out, err);
    if (st) return st;
    if (pb->rke.type && pb->rke.type->solve) {
        st = pb->rke.type->solve(pb, branch, out, err);
        if (st) out->points = 0;
        return st;
    }
    if (branch != 0)
        return ava_error_set(err, AVA_EINVAL,
                             "solve: branch = %d, but a prescribed R profile has the single branch 0",
                             branch);
    st = solve_prescribed(pb, out, NULL, err);
    if (st) out->points = 0;
    return st;
}

int ava__solve_recorded(const ava_problem *pb, ava_profile *out, ava__record *rec,
                        ava_error *err)
{
    int st = begin(pb, out, err);
    rec->panels = rec->njumps = 0;
    rec->failed = 1;              /* until a prescribed solve records itself */
    if (st) return st;
    if (pb->rke.type && pb->rke.type->solve) return ava_solve(pb, out, err);
    st = solve_prescribed(pb, out, rec, err);
    if (st) out->points = 0;
    return st;
}

int ava_solve(const ava_problem *pb, ava_profile *out, ava_error *err)
{
    return ava_solve_branch(pb, 0, out, err);
}

int ava_branch_count(const ava_problem *pb, int *count, ava_error *err)
{
    int st;
    ava_error_clear(err);
    *count = 0;
    if ((st = ava_problem_check(pb, err))) return st;
    if (pb->rke.type && pb->rke.type->branches) return pb->rke.type->branches(pb, count, err);
    *count = 1;
    return AVA_OK;
}

int ava_profile_at(const ava_profile *p, double z, double *u, ava_error *err)
{
    if (!p || p->points < 2)
        return ava_error_set(err, AVA_EINVAL, "profile at: the profile holds no solution");
    double h = p->z[p->points - 1];
    if (!(z >= 0 && z <= h))
        return ava_error_set(err, AVA_EINVAL, "profile at: z = %g m is outside [0, %g] m", z, h);
    size_t i = 0, hi = p->points - 1;   /* z[i] <= z <= z[i+1] by bisection */
    while (hi - i > 1) {
        size_t mid = i + (hi - i) / 2;
        if (p->z[mid] <= z) i = mid; else hi = mid;
    }
    double w = p->z[i + 1] - p->z[i], t = (z - p->z[i]) / w;
    double t2 = t * t, t3 = t2 * t;
    *u = (2 * t3 - 3 * t2 + 1) * p->u[i] + (t3 - 2 * t2 + t) * w * p->shear_rate[i] +
         (-2 * t3 + 3 * t2) * p->u[i + 1] + (t3 - t2) * w * p->shear_rate[i + 1];
    return AVA_OK;
}
