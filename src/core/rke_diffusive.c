/* avashear engine: steady production, decay and diffusion of R (eq. 28).
 *
 *   k_R R'' + alpha S gdot(S, N, R) - beta R = 0,  0 < z < h,
 * with a prescribed flux into the layer or a prescribed value at each end.
 * Second-order finite differences on a uniform grid (ghost nodes for the
 * flux conditions), Newton's method on the tridiagonal system, started from
 * the local balance (the solution as k_R -> 0).  The converged nodal R is
 * handed to the profile integrator as a piecewise-linear table. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define WHO "rke diffusive"

ava_rke_diffusive_params ava_rke_diffusive_defaults(void)
{
    ava_rke_diffusive_params p;
    p.alpha = p.beta = p.diffusivity = NAN;
    p.base.kind = p.top.kind = AVA_BC_FLUX;
    p.base.value = p.top.value = 0;
    p.cells = 2000;
    return p;
}

static int check_bc(const char *name, const ava_bc *bc, ava_error *err)
{
    char field[32];
    snprintf(field, sizeof field, "%s value", name);
    if (bc->kind == AVA_BC_FLUX)
        return ava__check_range_closed(WHO, name, bc->value, -1e12, 1e12, "W/m^2", err);
    if (bc->kind == AVA_BC_VALUE)
        return ava__check_rke(WHO, field, bc->value, err);
    return ava_error_set(err, AVA_EINVAL, WHO ": %s condition kind = %d is not flux (0) or value (1)",
                         name, bc->kind);
}

static int diffusive_check(const void *vp, ava_error *err)
{
    const ava_rke_diffusive_params *p = vp;
    int st;
    if ((st = ava__check_range_open(WHO, "alpha", p->alpha, 0, 1, "", err)) ||
        (st = ava__check_positive(WHO, "beta", p->beta, "1/s", err)) ||
        (st = ava__check_span(WHO, "beta", p->beta, "1/s", err)) ||
        (st = ava__check_positive(WHO, "diffusivity", p->diffusivity, "m^2/s", err)) ||
        (st = ava__check_span(WHO, "diffusivity", p->diffusivity, "m^2/s", err)) ||
        (st = check_bc("base", &p->base, err)) || (st = check_bc("top", &p->top, err)))
        return st;
    if (p->cells < 8 || p->cells > 10000000)
        return ava_error_set(err, AVA_EINVAL, WHO ": cells = %zu is outside [8, 10000000]", p->cells);
    return AVA_OK;
}

typedef struct grid {
    const ava__flow *f;
    const ava_rke_diffusive_params *p;
    size_t n;                      /* nodes = cells + 1 */
    double dz;
    double *z, *R, *F, *sub, *diag, *sup, *step, *trial;
} grid;

/* Source alpha S gdot at node j for a given R, with the problem's policy. */
static int source(const grid *G, size_t j, double R, double *s, ava_error *err)
{
    ava__node nd;
    ava__stresses(G->f, G->z[j], &nd);
    nd.R = R;
    int st = ava__invert(G->f, &nd, err);
    *s = G->p->alpha * nd.S * nd.loc.shear_rate;
    return st;
}

/* Residual of the discrete equations at R; with jac, also the Jacobian. */
static int residual(grid *G, const double *R, double *F, int jac, ava_error *err)
{
    const ava_rke_diffusive_params *p = G->p;
    double c = p->diffusivity / (G->dz * G->dz), scale = 0;
    size_t n = G->n, last = n - 1;
    int st;
    for (size_t j = 0; j < n; j++) scale = fmax(scale, R[j]);
    scale = fmax(scale, 1e-300);
    for (size_t j = 0; j < n; j++) {
        double s, left, right;
        if ((st = source(G, j, R[j], &s, err))) return st;
        if (j == 0) { left = right = R[1]; }
        else if (j == last) { left = right = R[last - 1]; }
        else { left = R[j - 1]; right = R[j + 1]; }
        F[j] = c * (left - 2 * R[j] + right) + s - p->beta * R[j];
        if (j == 0 && p->base.kind == AVA_BC_FLUX) F[j] += 2 * p->base.value / G->dz;
        if (j == last && p->top.kind == AVA_BC_FLUX) F[j] += 2 * p->top.value / G->dz;
        if (jac) {
            double dR = 1e-7 * (R[j] + 1e-3 * scale) + 1e-300, s2;
            if ((st = source(G, j, R[j] + dR, &s2, err))) return st;
            G->diag[j] = -2 * c - p->beta + (s2 - s) / dR;
            G->sub[j] = j == last ? 2 * c : c;
            G->sup[j] = j == 0 ? 2 * c : c;
        }
    }
    if (p->base.kind == AVA_BC_VALUE) {
        F[0] = p->base.value - R[0];
        if (jac) { G->diag[0] = -1; G->sup[0] = 0; }
    }
    if (p->top.kind == AVA_BC_VALUE) {
        F[last] = p->top.value - R[last];
        if (jac) { G->diag[last] = -1; G->sub[last] = 0; }
    }
    return AVA_OK;
}

static double max_abs(const double *x, size_t n)
{
    double m = 0;
    for (size_t j = 0; j < n; j++) m = fmax(m, fabs(x[j]));
    return m;
}

/* Solves J step = -F in place (Thomas algorithm; J is diagonally dominant
 * for beta > 0 and a source that grows slower than beta R). */
static void tridiagonal(grid *G, const double *F)
{
    size_t n = G->n;
    for (size_t j = 0; j < n; j++) G->step[j] = -F[j];
    for (size_t j = 1; j < n; j++) {
        double w = G->sub[j] / G->diag[j - 1];
        G->diag[j] -= w * G->sup[j - 1];
        G->step[j] -= w * G->step[j - 1];
    }
    G->step[n - 1] /= G->diag[n - 1];
    for (size_t j = n - 1; j-- > 0;)
        G->step[j] = (G->step[j] - G->sup[j] * G->step[j + 1]) / G->diag[j];
}

static int newton(grid *G, ava_error *err)
{
    size_t n = G->n;
    volatile const int *stop = G->f->pb->interrupt;
    int st;
    if ((st = residual(G, G->R, G->F, 1, err))) return st;
    double norm = max_abs(G->F, n);
    for (int it = 0; it < 100; it++) {
        if (stop && *stop) return ava_error_set(err, AVA_EINTR, WHO ": interrupted");
        tridiagonal(G, G->F);
        double lambda = 1, trial_norm = 0;
        for (int half = 0; half < 40; half++, lambda *= 0.5) {
            for (size_t j = 0; j < n; j++) G->trial[j] = fmax(G->R[j] + lambda * G->step[j], 0);
            if ((st = residual(G, G->trial, G->F, 0, err))) return st;
            trial_norm = max_abs(G->F, n);
            if (trial_norm <= (1 - 1e-4 * lambda) * norm || trial_norm == 0) break;
        }
        double change = 0;
        for (size_t j = 0; j < n; j++) change = fmax(change, fabs(G->trial[j] - G->R[j]));
        memcpy(G->R, G->trial, n * sizeof(double));
        norm = trial_norm;
        if (change <= 1e-12 * fmax(max_abs(G->R, n), 1e-300) || norm == 0) return AVA_OK;
        if ((st = residual(G, G->R, G->F, 1, err))) return st;
    }
    return ava_error_set(err, AVA_ENOCONV,
                         WHO ": Newton's method did not converge in 100 steps (residual %g W/m^3)", norm);
}

/* Start from the local balance R = (alpha/beta) S gdot, the k_R -> 0 limit. */
static int initial_guess(grid *G, ava_error *err)
{
    const ava_rheology *r = &G->f->pb->rheology;
    double ratio = G->p->alpha / G->p->beta;
    for (size_t j = 0; j < G->n; j++) {
        ava__node nd;
        double roots[2];
        int nr = 0, st;
        ava__stresses(G->f, G->z[j], &nd);
        st = r->type->balance
                 ? r->type->balance(r->params, nd.S, nd.N, ratio, roots, &nr, err)
                 : ava__balance_generic(r->type, r->params, nd.S, nd.N, ratio, roots, &nr, err);
        if (st) return st;
        /* Two roots are both thinned (m' > m): start from the jammed state. */
        G->R[j] = nr == 1 ? roots[0] : 0;
    }
    if (G->p->base.kind == AVA_BC_VALUE) G->R[0] = G->p->base.value;
    if (G->p->top.kind == AVA_BC_VALUE) G->R[G->n - 1] = G->p->top.value;
    return AVA_OK;
}

static int diffusive_solve(const ava_problem *pb, int branch, ava_profile *out, ava_error *err)
{
    const ava_rke_diffusive_params *p = pb->rke.params;
    ava__flow f;
    grid G;
    int st;

    if (branch != 0)
        return ava_error_set(err, AVA_EINVAL, WHO ": branch = %d, but this assumption has the single branch 0",
                             branch);
    ava__flow_init(&f, pb);
    G.f = &f;
    G.p = p;
    G.n = p->cells + 1;
    G.dz = f.h / (double)p->cells;
    double *mem = malloc(8 * G.n * sizeof(double));
    if (!mem) return ava_error_set(err, AVA_ENOMEM, WHO ": out of memory for %zu cells", p->cells);
    G.z = mem; G.R = mem + G.n; G.F = mem + 2 * G.n; G.sub = mem + 3 * G.n;
    G.diag = mem + 4 * G.n; G.sup = mem + 5 * G.n; G.step = mem + 6 * G.n; G.trial = mem + 7 * G.n;
    for (size_t j = 0; j < G.n; j++) G.z[j] = j + 1 == G.n ? f.h : G.dz * (double)j;

    if (!(st = initial_guess(&G, err)) && !(st = newton(&G, err))) {
        ava_rke_table_params table = { G.n, G.z, G.R };
        ava_problem tab = *pb;
        tab.rke.type = &ava_rke_table_type;
        tab.rke.params = &table;
        st = ava__solve_prescribed(&tab, out, err);
        if (!st) {
            size_t m = G.n - 1;
            /* Outflow through the top, -k_R R'(h): the prescribed flux, or a
             * one-sided second-order difference. */
            out->rke_top_outflow =
                p->top.kind == AVA_BC_FLUX
                    ? 0.0 - p->top.value
                    : -p->diffusivity * (3 * G.R[m] - 4 * G.R[m - 1] + G.R[m - 2]) / (2 * G.dz);
            out->branch = 0;
        }
    }
    free(mem);
    return st;
}

static int diffusive_describe(const void *vp, char *buf, size_t size)
{
    const ava_rke_diffusive_params *p = vp;
    char base[64], top[64];
    snprintf(base, sizeof base, p->base.kind == AVA_BC_FLUX ? "flux in %g W/m^2" : "R = %g J/m^3",
             p->base.value);
    snprintf(top, sizeof top, p->top.kind == AVA_BC_FLUX ? "flux in %g W/m^2" : "R = %g J/m^3",
             p->top.value);
    return snprintf(buf, size,
                    "steady production, decay and diffusion k_R R'' + alpha S gdot - beta R = 0 "
                    "(eq. 28) with alpha = %g, beta = %g 1/s, k_R = %g m^2/s; base: %s, top: %s; "
                    "%zu finite-difference cells",
                    p->alpha, p->beta, p->diffusivity, base, top, p->cells);
}

const ava_rke_type ava_rke_diffusive_type = {
    "diffusive", sizeof(ava_rke_diffusive_params), diffusive_check, NULL, NULL, NULL,
    NULL, diffusive_solve, diffusive_describe,
};
