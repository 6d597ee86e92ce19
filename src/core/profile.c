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
 * evaluations instead of a cascade of bisections. */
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
    double phi = pb->slope.angle * AVA_DEG;
    double rg = pb->slope.density * pb->slope.gravity;
    f->pb = pb;
    f->h = pb->slope.height;
    f->rgs = rg * sin(phi);
    f->rgc = rg * cos(phi);
}

int ava__invert(const ava__flow *f, ava__node *nd, ava_error *err)
{
    const ava_rheology *r = &f->pb->rheology;
    int st = r->type->shear_rate(r->params, nd->S, nd->N, nd->R, (ava_policy)f->pb->policy,
                                 &nd->loc, err);
    if (st == AVA_EMPRIME && err) {
        char detail[AVA_MESSAGE_SIZE];
        memcpy(detail, err->message, sizeof detail);
        ava_error_set(err, st, "at z = %.6g m: %s", nd->z, detail);
    }
    return st;
}

int ava__eval_prescribed(void *ctx, const ava__flow *f, double z, ava__node *nd,
                         ava_error *err)
{
    const ava_rke *rke = &f->pb->rke;
    ava__stresses(f, z, nd);
    nd->R = 0;
    if (rke->type) {
        if (rke->type->value(rke->params, ctx, z, &nd->R))
            return ava_error_set(err, AVA_ECALLBACK, "rke %s: R(z) failed at z = %g m",
                                 rke->type->name, z);
        if (!(nd->R >= 0) || !isfinite(nd->R))
            return ava_error_set(err, AVA_EINVAL,
                                 "rke %s: R(z = %g m) = %g J/m^3 is outside [0, inf) J/m^3",
                                 rke->type->name, z, nd->R);
    }
    return ava__invert(f, nd, err);
}

/* ---- the integrator ---------------------------------------------------- */

typedef struct integ {
    const ava__flow *f;
    ava__eval_fn eval;
    void *ctx;
    ava_error *err;
    double tol, scale_g, scale_R;
    double u, int_u, int_u2, int_R, int_Sg, phi_v, phi_n, phi_r;
    double rigid_from, over_thick, over_from, over_to;
    size_t evals, panels, unresolved;
    size_t stalls, transitions, max_stalls, max_transitions, max_panels;
} integ;

typedef struct panel {
    ava__node a, b;
    int depth;
    double parent_error;   /* |Lobatto - Simpson| of the panel it came from */
} panel;

static int evaluate(integ *I, double z, ava__node *nd)
{
    if (++I->evals > MAX_EVALUATIONS)
        return ava_error_set(I->err, AVA_ENOCONV,
                             "solve: quadrature needed more than %u evaluations", MAX_EVALUATIONS);
    return I->eval(I->ctx, I->f, z, nd, I->err);
}

static void node_scale(integ *I, const ava__node *nd)
{
    I->scale_g = fmax(I->scale_g, I->f->h * fabs(nd->loc.shear_rate));
    I->scale_R = fmax(I->scale_R, I->f->h * fabs(nd->R));
}

/* Adds an accepted panel's contributions to every integral. */
static void accept(integ *I, const ava__node nd[5], double *u_mid)
{
    const ava_rheology *r = &I->f->pb->rheology;
    double a = nd[0].z, b = nd[4].z, w = b - a, hw = 0.5 * w;
    double G = 0, Ub = 0, U2 = 0, Rr = 0, Sg = 0, pv = 0, pn = 0, pr = 0;
    for (int j = 0; j < 5; j++) {
        double g = nd[j].loc.shear_rate, uj = I->u;
        for (int k = 0; k < 5; k++) uj += hw * LOB_A[j][k] * nd[k].loc.shear_rate;
        if (j == 2 && u_mid) *u_mid = uj;
        G += LOB_W[j] * g;
        Ub += LOB_W[j] * (b - nd[j].z) * g;   /* int (b - z) gdot: int u by parts */
        U2 += LOB_W[j] * uj * uj;
        Rr += LOB_W[j] * nd[j].R;
        Sg += LOB_W[j] * nd[j].S * g;
        if (r->type->split) {
            ava_split s;
            r->type->split(r->params, nd[j].S, nd[j].N, nd[j].R, &nd[j].loc, &s);
            pv += LOB_W[j] * s.viscous;
            pn += LOB_W[j] * s.yield;
            pr += LOB_W[j] * s.random;
        }
    }
    I->int_u += w * I->u + hw * Ub;
    I->int_u2 += hw * U2;
    I->int_R += hw * Rr;
    I->int_Sg += hw * Sg;
    I->phi_v += hw * pv;
    I->phi_n += hw * pn;
    I->phi_r += hw * pr;
    I->u += hw * G;

    int state = nd[2].loc.state;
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

/* Integrates from node a to node b, which must follow the last accepted
 * panel.  Depth-first with the left half first, so panels arrive in order
 * of z and I->u is always the velocity at the current panel's start. */
static void push(panel *stack, int *top, const ava__node *a, const ava__node *b, int depth,
                 double parent_error)
{
    stack[*top].a = *a;
    stack[*top].b = *b;
    stack[*top].depth = depth;
    stack[*top].parent_error = parent_error;
    (*top)++;
}

/* Integrates from node a to node b, which must follow the last accepted
 * panel.  Depth-first with the left half first, so panels arrive in order
 * of z and I->u is always the velocity at the current panel's start.
 *
 * With `pair` (an output node halfway between a and b), the first panel
 * spans two output intervals and reuses that node as its Lobatto midpoint:
 * two new evaluations for two intervals where the profile is smooth.  It is
 * accepted only if the velocity at the midpoint (from the quartic through
 * the five nodes) also passes a null-rule check; otherwise, or at a change
 * of state, it is split there and each half goes the ordinary way.
 * *u_pair receives the velocity at the pair's midpoint. */
static int interval(integ *I, const ava__node *a, const ava__node *b, const ava__node *pair,
                    double *u_pair)
{
    panel stack[STACK_SIZE];
    int top = 0;
    double h = I->f->h;
    volatile const int *stop = I->f->pb->interrupt;

    push(stack, &top, a, b, 0, INFINITY);
    while (top > 0) {
        panel P = stack[--top];
        double w = P.b.z - P.a.z, mid = 0.5 * (P.a.z + P.b.z), hw = 0.5 * w;
        ava__node nd[5];
        int st, k, paired = pair && P.depth == 0;

        if (stop && *stop) return ava_error_set(I->err, AVA_EINTR, "solve: interrupted");
        if (pair && P.depth > 0 && P.a.z == pair->z) *u_pair = I->u;   /* left half done */
        if (w <= 0) continue;
        nd[0] = P.a;
        nd[4] = P.b;
        if (paired) nd[2] = *pair;
        if ((st = evaluate(I, mid - hw * LOB_X, &nd[1])) ||
            (!paired && (st = evaluate(I, mid, &nd[2]))) ||
            (st = evaluate(I, mid + hw * LOB_X, &nd[3])))
            return st;
        for (int j = 1; j < 4; j++) node_scale(I, &nd[j]);

        int room = top + 2 <= STACK_SIZE && P.depth < MAX_DEPTH && I->panels < I->max_panels;
        /* The free surface is a single point: its gdot = 0 (rigid) does
         * not make a plug, so its state is left out of the comparison. */
        int last = nd[4].z >= h ? 3 : 4;
        for (k = 0; k < last; k++)
            if (nd[k].loc.state != nd[k + 1].loc.state) break;
        if (paired && k < last) {           /* keep the midpoint an output */
            push(stack, &top, &nd[2], &P.b, 1, INFINITY);
            push(stack, &top, &P.a, &nd[2], 1, INFINITY);
            continue;
        }
        if (k < last && room && I->transitions < I->max_transitions) {
            /* A change of state between nodes k and k+1: locate it. */
            ava__node lo = nd[k], hi = nd[k + 1], m;
            for (int it = 0; it < 80 && hi.z - lo.z > 4 * DBL_EPSILON * h; it++) {
                if ((st = evaluate(I, 0.5 * (lo.z + hi.z), &m))) return st;
                if (m.loc.state == lo.loc.state) lo = m; else hi = m;
            }
            I->transitions++;
            push(stack, &top, &hi, &P.b, P.depth + 1, INFINITY);
            push(stack, &top, &P.a, &lo, P.depth + 1, INFINITY);
            continue;
        }

        double g5 = 0, r5 = 0;
        for (int j = 0; j < 5; j++) {
            g5 += LOB_W[j] * nd[j].loc.shear_rate;
            r5 += LOB_W[j] * nd[j].R;
        }
        g5 *= hw;
        r5 *= hw;
        double g3 = w / 6 * (nd[0].loc.shear_rate + 4 * nd[2].loc.shear_rate + nd[4].loc.shear_rate);
        double r3 = w / 6 * (nd[0].R + 4 * nd[2].R + nd[4].R);
        /* Budget grows like sqrt(width): a square-root singularity (Bagnold
         * at the free surface) still converges in about 35 halvings. */
        double allow = I->tol * sqrt(w / h);
        double error = fmax(fabs(g5 - g3) / I->scale_g, fabs(r5 - r3) / I->scale_R);
        int fine = !(error > allow);      /* also true for 0/0: nothing flows */
        if (paired) {
            double d = 0;
            for (int j = 0; j < 4; j++) d += (LOB_A[2][j] - LOB_HALF3[j]) * nd[j].loc.shear_rate;
            d += LOB_A[2][4] * nd[4].loc.shear_rate;
            if (!fine || !(fabs(hw * d) / I->scale_g <= allow)) {
                push(stack, &top, &nd[2], &P.b, 1, error);
                push(stack, &top, &P.a, &nd[2], 1, error);
                continue;
            }
        }
        /* A smooth integrand loses a factor 32 per halving, a singular or
         * discontinuous one at least 2; noise loses about 2 in *both*
         * halves, everywhere.  Stalls are counted and, past a budget, no
         * longer split. */
        int stalled = error > 0.6 * P.parent_error;
        if (!fine && stalled) I->stalls++;
        if (!fine && room && w > 1e-13 * h && !(stalled && I->stalls > I->max_stalls)) {
            push(stack, &top, &nd[2], &P.b, P.depth + 1, error);
            push(stack, &top, &P.a, &nd[2], P.depth + 1, error);
            continue;
        }
        if (!fine || k < last) I->unresolved++;
        accept(I, nd, paired ? u_pair : NULL);
    }
    return AVA_OK;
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

int ava__integrate(const ava__flow *f, ava__eval_fn eval, void *ctx,
                   const double *breaks, size_t nbreaks, ava_profile *out,
                   ava_error *err)
{
    const ava_problem *pb = f->pb;
    size_t n = pb->points, ib = 0;
    double h = f->h, dz = h / (double)(n - 1);
    integ I;
    int st;

    memset(&I, 0, sizeof I);
    I.f = f; I.eval = eval; I.ctx = ctx; I.err = err;
    I.tol = pb->tolerance;
    I.u = pb->slip;
    I.rigid_from = I.over_from = I.over_to = NAN;
    I.max_stalls = 64 + STALLS_PER_POINT * (n + nbreaks);
    I.max_transitions = 64 + TRANSITIONS_PER_POINT * (n + nbreaks);
    I.max_panels = 4096 + PANELS_PER_POINT * (n + nbreaks);
    out->points = 0;

    /* Output heights first: their values are stored as they are and set
     * the scales against which panel errors are judged. */
    for (size_t i = 0; i < n; i++) {
        ava__node nd;
        double z = i + 1 == n ? h : pb->heights ? pb->heights[i] : dz * (double)i;
        if ((st = evaluate(&I, z, &nd))) return st;
        store(out, i, &nd);
        node_scale(&I, &nd);
    }
    out->u[0] = pb->slip;
    for (size_t i = 0; i + 1 < n;) {
        ava__node a, b, c;
        load(out, i, &a);
        load(out, i + 1, &b);
        while (ib < nbreaks && breaks[ib] <= a.z + 1e-12 * h) ib++;
        /* Two equal output intervals with no breakpoint make one panel. */
        if (i + 2 < n && !(ib < nbreaks && breaks[ib] < out->z[i + 2] - 1e-12 * h) &&
            fabs(out->z[i + 1] - 0.5 * (out->z[i] + out->z[i + 2])) <= 4 * DBL_EPSILON * h) {
            load(out, i + 2, &c);
            double u_mid = NAN;
            if ((st = interval(&I, &a, &c, &b, &u_mid))) return st;
            out->u[i + 1] = u_mid;
            out->u[i + 2] = I.u;
            i += 2;
            continue;
        }
        for (; ib < nbreaks && breaks[ib] < b.z - 1e-12 * h; ib++) {
            if ((st = evaluate(&I, breaks[ib], &c))) return st;
            node_scale(&I, &c);
            if ((st = interval(&I, &a, &c, NULL, NULL))) return st;
            a = c;
        }
        if ((st = interval(&I, &a, &b, NULL, NULL))) return st;
        out->u[i + 1] = I.u;
        i++;
    }

    double mean = I.int_u / h;
    if (!isfinite(mean) || !isfinite(I.u) || !isfinite(I.int_Sg) || !isfinite(I.int_R)) {
        /* positive, finite parameters whose products leave double range */
        return ava_error_set(err, AVA_EINVAL,
                             "solve: the profile leaves the range of double precision (U_m = %g m/s, "
                             "u(h) = %g m/s, dissipation = %g W/m^2): some parameter is too extreme",
                             mean, I.u, I.int_Sg);
    }
    out->points = n;
    out->mean_velocity = mean;
    out->surface_velocity = out->u[n - 1];
    out->mean_rke = I.int_R / h;
    out->basal_shear_rate = out->shear_rate[0];
    out->plug_thickness = isnan(I.rigid_from) ? 0 : h - I.rigid_from;
    out->dissipation = I.int_Sg;
    out->dissipation_viscous = pb->rheology.type->split ? I.phi_v : NAN;
    out->dissipation_yield = pb->rheology.type->split ? I.phi_n : NAN;
    out->dissipation_random = pb->rheology.type->split ? I.phi_r : NAN;
    out->gravity_work = f->rgs * I.int_u;
    out->basal_work = f->rgs * h * pb->slip;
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

/* ---- public entry points ----------------------------------------------- */

int ava__solve_prescribed(const ava_problem *pb, ava_profile *out, ava_error *err)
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
    st = ava__integrate(&f, ava__eval_prescribed, cache, breaks, nb, out, err);
    free(breaks);
    return st;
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
    st = ava__solve_prescribed(pb, out, err);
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
