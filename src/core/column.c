/* avashear engine: the time-dependent column (see avashear/column.h). */
#include <float.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define WHO "column"

ava_column_params ava_column_defaults(void)
{
    ava_column_params p;
    memset(&p, 0, sizeof p);
    p.slope = ava_slope_defaults();
    p.alpha = 0;
    p.beta = 0;
    p.diffusivity = 0;
    p.conductivity = 0;
    p.heat_capacity = 2100;         /* ice, J/(kg K) */
    p.rke_base.kind = p.rke_top.kind = AVA_BC_FLUX;
    p.heat_base.kind = p.heat_top.kind = AVA_BC_FLUX;
    p.basal_law = 0;
    p.basal_friction = 0;
    p.basal_viscosity = NAN;
    p.cells = 200;
    p.duration = NAN;
    p.output_every = NAN;
    p.tolerance = 1e-4;
    p.max_step = NAN;
    p.max_steps = 10000000;
    p.policy = AVA_POLICY_CLIP;
    return p;
}

static int check_bc(const char *name, const ava_bc *bc, const char *unit, int nonnegative,
                    ava_error *err)
{
    int st;
    if (bc->kind != AVA_BC_FLUX && bc->kind != AVA_BC_VALUE)
        return ava_error_set(err, AVA_EINVAL, WHO ": %s condition kind = %d is not flux (0) or value (1)",
                             name, bc->kind);
    if (bc->kind == AVA_BC_FLUX) unit = "W/m^2";
    if ((st = bc->kind == AVA_BC_VALUE && nonnegative ? ava__check_nonnegative(WHO, name, bc->value, unit, err)
                                                      : ava__check_finite(WHO, name, bc->value, unit, err)))
        return st;
    if (fabs(bc->value) > 1e12)
        return ava_error_set(err, AVA_EINVAL, WHO ": %s condition value = %g %s is outside [-1e+12, 1e+12] %s",
                             name, bc->value, unit, unit);
    return AVA_OK;
}

int ava_column_check(const ava_column_params *p, ava_error *err)
{
    int st;
    if (!p) return ava_error_set(err, AVA_EINVAL, WHO ": no parameters given");
    if ((st = ava_slope_check(&p->slope, err)) || (st = ava_rheology_check(&p->rheology, err)) ||
        (st = ava__check_range_half(WHO, "alpha", p->alpha, 0, 1, "", err)) ||
        (st = ava__check_nonnegative(WHO, "beta", p->beta, "1/s", err)) ||
        (st = ava__check_span0(WHO, "beta", p->beta, "1/s", err)) ||
        (st = ava__check_nonnegative(WHO, "diffusivity", p->diffusivity, "m^2/s", err)) ||
        (st = ava__check_span0(WHO, "diffusivity", p->diffusivity, "m^2/s", err)) ||
        (st = ava__check_nonnegative(WHO, "conductivity", p->conductivity, "W/(m K)", err)) ||
        (st = ava__check_span0(WHO, "conductivity", p->conductivity, "W/(m K)", err)) ||
        (st = ava__check_span(WHO, "heat_capacity", p->heat_capacity, "J/(kg K)", err)) ||
        (st = check_bc("rke base", &p->rke_base, "J/m^3", 1, err)) ||
        (st = check_bc("rke top", &p->rke_top, "J/m^3", 1, err)) ||
        (st = check_bc("heat base", &p->heat_base, "K", 0, err)) ||
        (st = check_bc("heat top", &p->heat_top, "K", 0, err)) ||
        (st = ava__check_span(WHO, "duration", p->duration, "s", err)) ||
        (st = ava__check_span(WHO, "output_every", p->output_every, "s", err)) ||
        (st = ava__check_range_open(WHO, "tolerance", p->tolerance, 0, 1, "", err)))
        return st;
    if (!isnan(p->max_step) && (st = ava__check_span(WHO, "max_step", p->max_step, "s", err)))
        return st;
    if (p->basal_law == 0) {
        if (!(fabs(p->slip) <= 1e12))   /* beyond it rho u^2 overflows */
            return ava_error_set(err, AVA_EINVAL, WHO ": slip = %g m/s is outside [-1e+12, 1e+12] m/s", p->slip);
    } else if (p->basal_law == 1) {
        if ((st = ava__check_nonnegative(WHO, "basal_friction", p->basal_friction, "", err)) ||
            (st = ava__check_span0(WHO, "basal_friction", p->basal_friction, "", err)) ||
            (st = ava__check_span(WHO, "basal_viscosity", p->basal_viscosity, "Pa s/m", err)))
            return st;
    } else {
        return ava_error_set(err, AVA_EINVAL, WHO ": basal_law = %d is not 0 (u(0) = slip) or 1 (friction law)",
                             p->basal_law);
    }
    if (p->cells < 4 || p->cells > 1000000)
        return ava_error_set(err, AVA_EINVAL, WHO ": cells = %zu is outside [4, 1000000]", p->cells);
    if (p->duration / p->output_every > 1e7)
        return ava_error_set(err, AVA_EINVAL,
                             WHO ": duration/output_every = %g samples is outside [1, 1e7]",
                             p->duration / p->output_every);
    if (p->policy < AVA_POLICY_CLIP || p->policy > AVA_POLICY_ERROR)
        return ava_error_set(err, AVA_EINVAL, WHO ": policy = %d is not clip (0), allow (1) or error (2)",
                             p->policy);
    for (size_t j = 0; p->initial_u && j <= p->cells; j++)
        if (!(fabs(p->initial_u[j]) <= 1e12))   /* beyond it rho u^2 overflows */
            return ava_error_set(err, AVA_EINVAL, WHO ": initial u[%zu] = %g m/s is outside [-1e+12, 1e+12] m/s",
                                 j + 1, p->initial_u[j]);
    for (size_t j = 0; p->initial_rke && j < p->cells; j++)
        if (!(p->initial_rke[j] >= 0 && p->initial_rke[j] <= 1e12))
            return ava_error_set(err, AVA_EINVAL, WHO ": initial R[%zu] = %g J/m^3 is outside [0, 1e+12] J/m^3",
                                 j + 1, p->initial_rke[j]);
    return AVA_OK;
}

void ava_column_nodes(const ava_column_params *p, double *z)
{
    double h = p->slope.height;
    for (size_t j = 0; j <= p->cells; j++) z[j] = j == p->cells ? h : h * (double)j / (double)p->cells;
}

void ava_column_centres(const ava_column_params *p, double *z)
{
    double h = p->slope.height;
    for (size_t j = 0; j < p->cells; j++) z[j] = h * ((double)j + 0.5) / (double)p->cells;
}

/* ---- storage ----------------------------------------------------------- */

ava_column_run *ava_column_alloc(const ava_column_params *p, ava_error *err)
{
    if (ava_column_check(p, err)) return NULL;
    ava_column_run *r = calloc(1, sizeof *r);
    if (!r) { ava_error_set(err, AVA_ENOMEM, WHO ": out of memory"); return NULL; }
    size_t M = p->cells, n = (size_t)floor(p->duration / p->output_every + 1e-9) + 2;
    r->nodes = M + 1;
    r->cells = M;
    r->capacity = n;
    r->z_nodes = malloc((M + 1) * sizeof(double));
    r->z_centres = malloc(M * sizeof(double));
    r->series = calloc(n, sizeof *r->series);
    r->u = malloc(n * (M + 1) * sizeof(double));
    r->rke = malloc(n * M * sizeof(double));
    r->shear_rate = malloc(n * M * sizeof(double));
    r->stress = malloc(n * M * sizeof(double));
    r->temperature = malloc(n * M * sizeof(double));
    if (!r->z_nodes || !r->z_centres || !r->series || !r->u || !r->rke || !r->shear_rate ||
        !r->stress || !r->temperature) {
        ava_column_free(r);
        ava_error_set(err, AVA_ENOMEM, WHO ": out of memory for %zu samples of %zu cells", n, M);
        return NULL;
    }
    ava_column_nodes(p, r->z_nodes);
    ava_column_centres(p, r->z_centres);
    return r;
}

void ava_column_free(ava_column_run *r)
{
    if (!r) return;
    free(r->z_nodes); free(r->z_centres); free(r->series); free(r->u);
    free(r->rke); free(r->shear_rate); free(r->stress); free(r->temperature);
    free(r);
}

/* ---- the solver state -------------------------------------------------- */

typedef struct col {
    const ava_column_params *p;
    ava_error *err;
    size_t M, nx;            /* cells; unknown stresses (M, or M + 1 with a basal law) */
    int basal;               /* 1: basal law, unknown S(0) first in x */
    double h, dz, rho, rgs, rgc, Nb;
    double *V, *N;           /* node volumes [m], cell normal stress [Pa] */
    double *u, *un, *du, *du_prev;   /* node velocities and increments */
    double *x, *xt, *F, *Ft, *step, *sub, *diag, *sup;   /* Newton */
    double *R, *Rn, *phi, *phin, *gdot, *rigid, *src;  /* cells */
    double *Y, *G0;          /* per cell: yield stress, rate just above it */
    double *S, *G, *dS, *dG; /* per unknown: point on the law's graph and its
                                derivatives along xi (see graph_point) */
    double *kappa;           /* per unknown: xi = S + kappa gdot [Pa s or Pa s/m] */
    double *Ssave, *Gsave;   /* the graph points of the last accepted step */
    double *work;            /* tridiagonal scratch, 4 M */
    double E0, wg, wb, rin, rout, hin;   /* budget */
    int stop;                /* the progress callback asked to stop */
    size_t newton;
} col;

/* The law's own inverse at |S| (no sign), for cell j. */
static int law_rate(col *c, size_t j, double S, double *g)
{
    const ava_rheology *r = &c->p->rheology;
    ava_local loc;
    int st = r->type->shear_rate(r->params, S, c->N[j], c->R[j], (ava_policy)c->p->policy, &loc,
                                 c->err);
    *g = loc.shear_rate;
    return st;
}

/* Yield stress and the rate just above it, for every cell, with the
 * current R.  A law without the hook is bisected for its yield stress. */
static int prepare_yield(col *c)
{
    const ava_rheology *r = &c->p->rheology;
    int st;
    for (size_t j = 0; j < c->M; j++) {
        double Y;
        if (r->type->yield_stress) {
            Y = r->type->yield_stress(r->params, c->N[j], c->R[j], (ava_policy)c->p->policy);
        } else {
            double lo = 0, hi = c->rgc * c->h + c->rgs * c->h + 1, g;
            if ((st = law_rate(c, j, 0, &g))) return st;
            if (g > 0) Y = 0;
            else {
                for (int i = 0; i < 200; i++) {   /* grow until it moves */
                    if ((st = law_rate(c, j, hi, &g))) return st;
                    if (g > 0) break;
                    lo = hi; hi *= 2;
                }
                for (int i = 0; i < 100 && hi - lo > 1e-15 * hi; i++) {
                    double m = 0.5 * (lo + hi);
                    if ((st = law_rate(c, j, m, &g))) return st;
                    if (g > 0) hi = m; else lo = m;
                }
                Y = lo;
            }
        }
        c->Y[j] = Y;
        if ((st = law_rate(c, j, nextafter(Y, INFINITY), &c->G0[j]))) return st;
    }
    return AVA_OK;
}

/* gdot = G(S) of the law for a cell, odd in S: 0 up to the yield stress. */
static int cell_rate(col *c, size_t j, double S, double *g)
{
    double a = fabs(S), v;
    int st;
    if (a <= c->Y[j]) { *g = 0; return AVA_OK; }
    if ((st = law_rate(c, j, a, &v))) return st;
    *g = S < 0 ? -v : v;
    return AVA_OK;
}

typedef struct root_ctx { col *c; size_t j; double kappa, a; } root_ctx;

static int resolvent_residual(void *vctx, double S, double *f)
{
    root_ctx *k = vctx;
    double g;
    int st = law_rate(k->c, k->j, S, &g);
    *f = S + k->kappa * g - k->a;
    return st;
}

/* The point of cell j's law on its graph {(S, gdot)} with S + kappa gdot =
 * xi, and the derivatives of S and gdot along xi.  The graph is monotone:
 * rigid (gdot = 0) up to the yield stress Y, and where R thins the law its
 * rate jumps there from 0 to G0 = 2 sqrt(qR/m): the forward law has a
 * plateau S = Y for every rate up to G0.  In the variable xi (the
 * resolvent of the graph) S and gdot are both single-valued, monotone and
 * Lipschitz, with dS + kappa dgdot = 1: the implicit step is a well-posed
 * equation in xi whatever the law, rigid zones and plateaus exactly
 * represented, with no regularisation. */
static int graph_point(col *c, size_t i, double xi)
{
    double a = fabs(xi), kap = c->kappa[i], S, g, dS, dg;
    int st;
    if (c->basal && i == 0) {                      /* basal slip law, linear */
        double Yb = c->p->basal_friction * c->Nb, kb = c->p->basal_viscosity;
        if (a <= Yb) { S = a; g = 0; dS = 1; dg = 0; }
        else {
            dS = 1 / (1 + kap / kb);
            S = (a + kap * Yb / kb) * dS;
            g = (S - Yb) / kb;
            dg = dS / kb;
        }
    } else {
        size_t j = i - (size_t)c->basal;
        double Y = c->Y[j], G0 = c->G0[j];
        if (a <= Y) { S = a; g = 0; dS = 1; dg = 0; }
        else if (a <= Y + kap * G0) { S = Y; g = (a - Y) / kap; dS = 0; dg = 1 / kap; }
        else {
            root_ctx k = { c, j, kap, a };
            double lo = Y, hi = a - kap * G0, flo, fhi, g2;
            if ((st = resolvent_residual(&k, lo, &flo)) || (st = resolvent_residual(&k, hi, &fhi)))
                return st;
            if (flo > 0) flo = 0;                  /* rounding at the plateau's top */
            if (!(hi > lo) || fhi <= 0) {
                S = fmax(hi, lo);                  /* the bracket collapsed to rounding */
            } else {
                st = ava__brent(resolvent_residual, &k, lo, hi, flo, fhi, 4 * DBL_EPSILON * hi, &S);
                if (st && st != AVA_ENOCONV)
                    return st == AVA_ENOROOT
                               ? ava_error_set(c->err, st, WHO ": the law's graph cannot be followed at "
                                               "S = %g Pa in cell %zu (not monotone?)", a, j + 1)
                               : st;
            }
            if ((st = law_rate(c, j, S, &g))) return st;
            double d = 1e-7 * (S + 1e-3 * c->rgc * c->h);
            if ((st = law_rate(c, j, S + d, &g2))) return st;
            double slope = fmax((g2 - g) / d, 0);
            dS = 1 / (1 + kap * slope);
            dg = slope * dS;
        }
    }
    c->S[i] = xi < 0 ? -S : S;
    c->G[i] = xi < 0 ? -g : g;
    c->dS[i] = dS;
    c->dG[i] = dg;
    return AVA_OK;
}

/* The basal slip law inverted: u(0) = (|S| - mu_b N)/k_b, odd, 0 below yield. */
static double basal_rate(const col *c, double S)
{
    double d = fabs(S) - c->p->basal_friction * c->Nb;
    double u = d > 0 ? d / c->p->basal_viscosity : 0;
    return S < 0 ? -u : u;
}

/* Node velocities after a step dt with stresses x (momentum, backward Euler). */
static void velocities(col *c, const double *x, double dt, double *u)
{
    size_t M = c->M;
    const double *s = x + c->basal;      /* cell stresses */
    for (size_t j = 0; j <= M; j++) {
        double above = j < M ? s[j] : 0;  /* S(h) = 0 */
        double below = j > 0 ? s[j - 1] : (c->basal ? x[0] : 0);
        u[j] = c->un[j] + dt / (c->rho * c->V[j]) * (above - below + c->rgs * c->V[j]);
    }
    if (!c->basal) u[0] = c->p->slip;
}

/* Rigid means rigid: where the graph gives exactly no motion, the nodes of
 * each run of rigid cells are given one velocity (they agree to the Newton
 * tolerance already), so a stopped layer is at rest exactly and does not
 * creep by rounding.  A run held by the base takes the base's velocity;
 * any other takes its mass-weighted mean, which keeps its momentum (so the
 * gravity work of the step is unchanged) and can only lower its kinetic
 * energy: the snap never creates energy (fuzz finding F5). */
static void rigid_blocks(col *c)
{
    size_t M = c->M, o = (size_t)c->basal;
    if (c->basal && c->G[0] == 0) c->u[0] = 0;
    int held = !c->basal || c->G[0] == 0;   /* u(0) is fixed */
    for (size_t j = 0; j < M;) {
        if (c->G[o + j] != 0) { j++; continue; }
        size_t k = j;                        /* cells j..k-1 rigid: nodes j..k */
        while (k < M && c->G[o + k] == 0) k++;
        double v;
        if (j == 0 && held) v = c->u[0];
        else {
            double mv = 0, m = 0;
            for (size_t i = j; i <= k; i++) { mv += c->V[i] * c->u[i]; m += c->V[i]; }
            v = mv / m;
        }
        for (size_t i = j; i <= k; i++) c->u[i] = v;
        j = k;
    }
}

/* Residual of the implicit step in xi: kinematics minus the graph's rate
 * (the basal row: u(0) minus the slip law's velocity). */
static int residual(col *c, const double *x, double dt, double *F, int jac)
{
    size_t M = c->M, o = (size_t)c->basal;
    int st;
    for (size_t i = 0; i < c->nx; i++)
        if ((st = graph_point(c, i, x[i]))) return st;
    velocities(c, c->S, dt, c->u);
    for (size_t j = 0; j < M; j++) {
        F[o + j] = (c->u[j + 1] - c->u[j]) / c->dz - c->G[o + j];
        if (jac) {
            double a_up = dt / (c->rho * c->V[j + 1]), a_lo = dt / (c->rho * c->V[j]);
            int fixed_lo = j == 0 && !c->basal;
            c->sup[o + j] = j + 1 < M ? a_up / c->dz * c->dS[o + j + 1] : 0;
            c->diag[o + j] = (-a_up / c->dz - (fixed_lo ? 0 : a_lo / c->dz)) * c->dS[o + j] - c->dG[o + j];
            c->sub[o + j] = (j > 0 || c->basal) ? a_lo / c->dz * c->dS[o + j - 1] : 0;
        }
    }
    if (c->basal) {
        F[0] = c->u[0] - c->G[0];
        if (jac) {
            double a0 = dt / (c->rho * c->V[0]);
            c->sup[0] = a0 * c->dS[1];
            c->diag[0] = -a0 * c->dS[0] - c->dG[0];
            c->sub[0] = 0;
        }
    }
    return AVA_OK;
}

/* Thomas algorithm on (sub, diag, sup) x = rhs, n unknowns, in place. */
static void thomas(size_t n, const double *sub, double *diag, const double *sup, double *rhs)
{
    for (size_t j = 1; j < n; j++) {
        double w = sub[j] / diag[j - 1];
        diag[j] -= w * sup[j - 1];
        rhs[j] -= w * rhs[j - 1];
    }
    rhs[n - 1] /= diag[n - 1];
    for (size_t j = n - 1; j-- > 0;) rhs[j] = (rhs[j] - sup[j] * rhs[j + 1]) / diag[j];
}

static double norm_inf(const double *v, size_t n, double wbase, int basal)
{
    double m = 0;
    for (size_t i = 0; i < n; i++) m = fmax(m, fabs(v[i]) * (basal && i == 0 ? wbase : 1));
    return m;
}

/* The line search's merit: the 2-norm, differentiable where the max-norm
 * is not, so Newton's direction always lowers it for a small enough step. */
static double norm_2(const double *v, size_t n, double wbase, int basal)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        double x = v[i] * (basal && i == 0 ? wbase : 1);
        s += x * x;
    }
    return sqrt(s);
}

/* max-norm of the residual at x + lambda step (into c->xt, c->Ft). */
static int trial(col *c, double lambda, double dt, double wbase, double *norm)
{
    size_t n = c->nx;
    for (size_t i = 0; i < n; i++) c->xt[i] = c->x[i] + lambda * c->step[i];
    int st = residual(c, c->xt, dt, c->Ft, 0);
    *norm = st ? INFINITY : norm_2(c->Ft, n, wbase, c->basal);
    return st;
}

/* The interrupt flag, polled inside a step too: one step of a large column
 * (a long line search over thousands of cells) can take a second. */
static int interrupted(const col *c)
{
    return c->p->interrupt && *c->p->interrupt;
}

/* When backtracking fails, the Newton direction is still right but its
 * length is off by orders of magnitude: the one-sided derivative of gdot(S)
 * at a yield point is 0 on one side and 1/viscosity on the other, and with
 * a small dt the kinematic part barely depends on S.  Scan lambda over
 * powers of two from 2^-60 to 2^40, then refine the best bracket by golden
 * section. */
static int long_search(col *c, double dt, double wbase, double fn, double *best_lambda,
                       double *best_norm)
{
    double bl = 0, bn = fn, f;
    int st;
    for (int k = -60; k <= 40; k++) {
        double lambda = ldexp(1, k);
        if (interrupted(c)) return AVA_EINTR;
        if ((st = trial(c, lambda, dt, wbase, &f)) && st != AVA_ENOSTEADY) return st;
        if (f < bn) { bn = f; bl = lambda; }
    }
    if (bl > 0) {
        double a = 0.5 * bl, b = 2 * bl, g = 0.5 * (sqrt(5.0) - 1);
        for (int i = 0; i < 80 && b - a > 1e-13 * bl; i++) {
            if (interrupted(c)) return AVA_EINTR;
            double x1 = b - g * (b - a), x2 = a + g * (b - a), f1, f2;
            if ((st = trial(c, x1, dt, wbase, &f1)) && st != AVA_ENOSTEADY) return st;
            if ((st = trial(c, x2, dt, wbase, &f2)) && st != AVA_ENOSTEADY) return st;
            if (f1 < bn) { bn = f1; bl = x1; }
            if (f2 < bn) { bn = f2; bl = x2; }
            if (f1 < f2) b = x2; else a = x1;
        }
    }
    *best_lambda = bl;
    *best_norm = bn;
    return AVA_OK;
}

/* Damped Newton on the stresses; AVA_ENOCONV lets the caller shrink dt. */
static int newton(col *c, double dt)
{
    size_t n = c->nx;
    double vscale = 1e-3, sscale = 0;
    for (size_t j = 0; j <= c->M; j++) vscale = fmax(vscale, fabs(c->un[j]));
    for (size_t i = 0; i < n; i++) sscale = fmax(sscale, fabs(c->S[i]));
    /* Converged when the kinematic mismatch is far below the velocity
     * scale, or at the rounding level of the stress increments
     * dt S/(rho dz) that make up the velocities. */
    double round = 64 * DBL_EPSILON * (vscale + dt * sscale / (c->rho * 0.5 * c->dz)) / c->dz;
    double ftol = fmax(1e-11 * vscale / c->h, round), wbase = 1 / c->h;   /* base row is in m/s */
    int st;
    if ((st = residual(c, c->x, dt, c->F, 1))) return st;
    double fn = norm_2(c->F, n, wbase, c->basal);
    for (int it = 0; it < 60; it++) {
        if (norm_inf(c->F, n, wbase, c->basal) <= ftol) return AVA_OK;
        if (interrupted(c)) return AVA_EINTR;
        c->newton++;
        for (size_t i = 0; i < n; i++) c->step[i] = -c->F[i];
        thomas(n, c->sub, c->diag, c->sup, c->step);
        /* A step at the rounding level of the unknowns is convergence. */
        double big = 0, sig = 1e-3 * (c->rgc + c->rgs) * c->h;
        for (size_t i = 0; i < n; i++) big = fmax(big, fabs(c->step[i]) / (fabs(c->x[i]) + sig));
        if (big <= 16 * DBL_EPSILON) return AVA_OK;
        double lambda = 1, ft = INFINITY;
        for (int k = 0; k < 30; k++, lambda *= 0.5) {
            if (interrupted(c)) return AVA_EINTR;
            if ((st = trial(c, lambda, dt, wbase, &ft)) && st != AVA_ENOSTEADY) return st;
            if (ft < (1 - 1e-4 * lambda) * fn) break;
        }
        if (!(ft < fn)) {
            if ((st = long_search(c, dt, wbase, fn, &lambda, &ft))) return st;
            if (!(ft < fn)) return AVA_ENOCONV;
            trial(c, lambda, dt, wbase, &ft);
        }
        memcpy(c->x, c->xt, n * sizeof(double));
        if ((st = residual(c, c->x, dt, c->F, 1))) return st;
        fn = norm_2(c->F, n, wbase, c->basal);
    }
    return norm_inf(c->F, n, wbase, c->basal) <= ftol ? AVA_OK : AVA_ENOCONV;
}

/* One implicit step of  dz dX/dt = q_{j-1/2} - q_{j+1/2} + dz (src - decay X),
 * q = -kappa dX/dz, with the boundary conditions (value bc in X units);
 * returns the inflows through the base and the top [X m/s]. */
static void diffuse(col *c, double dt, double kappa, double decay, const ava_bc *base,
                    const ava_bc *top, double value_scale, const double *xold, const double *src,
                    double *x, double *in_base, double *in_top)
{
    size_t M = c->M;
    double dz = c->dz, k = kappa / dz;
    double *sub = c->work, *diag = c->work + M, *sup = c->work + 2 * M;
    for (size_t j = 0; j < M; j++) {
        sub[j] = j > 0 ? -k : 0;
        sup[j] = j + 1 < M ? -k : 0;
        diag[j] = dz / dt + dz * decay + (j > 0 ? k : 0) + (j + 1 < M ? k : 0);
        x[j] = dz / dt * xold[j] + dz * src[j];
    }
    double vb = base->value * value_scale, vt = top->value * value_scale;
    if (base->kind == AVA_BC_FLUX) x[0] += base->value;
    else { diag[0] += 2 * k; x[0] += 2 * k * vb; }
    if (top->kind == AVA_BC_FLUX) x[M - 1] += top->value;
    else { diag[M - 1] += 2 * k; x[M - 1] += 2 * k * vt; }
    thomas(M, sub, diag, sup, x);
    *in_base = base->kind == AVA_BC_FLUX ? base->value : 2 * k * (vb - x[0]);
    *in_top = top->kind == AVA_BC_FLUX ? top->value : 2 * k * (vt - x[M - 1]);
    /* Flux form: each cell is updated again from the face fluxes of the
     * solution, so the sum over cells telescopes and the balance holds to
     * rounding even where k dt/dz^2 is huge and the tridiagonal solve's own
     * residual is not small against dz/dt (fuzz finding F14). */
    for (size_t j = 1; j < M; j++) sub[j] = k * (x[j - 1] - x[j]);   /* up through face j */
    for (size_t j = 0; j < M; j++) {
        double in = j == 0 ? *in_base : sub[j], out = j + 1 < M ? sub[j + 1] : -*in_top;
        x[j] = (dz / dt * xold[j] + dz * src[j] + in - out) / (dz / dt + dz * decay);
    }
}

/* R_m/R(0) = (z0/h)(1 - exp(-h/z0)) solved for z0 (eq. 51), R(0) by linear
 * extrapolation of the two lowest cells. */
static double penetration(const col *c, double mean)
{
    double R0 = 1.5 * c->R[0] - 0.5 * c->R[1];
    if (!(R0 > 0) || mean <= 0) return 0;
    double ratio = mean / R0;
    if (ratio >= 1) return INFINITY;
    double lo = 1e-12 * c->h, hi = 1e12 * c->h;   /* ratio rises with z0 */
    for (int i = 0; i < 200; i++) {
        double z0 = sqrt(lo * hi), r = z0 / c->h * -expm1(-c->h / z0);
        if (r < ratio) lo = z0; else hi = z0;
        if (hi / lo < 1 + 1e-13) break;
    }
    return sqrt(lo * hi);
}

static double energy(const col *c)
{
    double E = 0;
    for (size_t j = 0; j <= c->M; j++) E += 0.5 * c->rho * c->V[j] * c->u[j] * c->u[j];
    for (size_t j = 0; j < c->M; j++) E += (c->R[j] + c->phi[j]) * c->dz;
    return E;
}

static void sample(col *c, ava_column_run *run, double t)
{
    size_t k = run->samples, M = c->M;
    if (k >= run->capacity) return;
    ava_column_sample *s = &run->series[k];
    double um = 0, K = 0, Rt = 0, Ht = 0;
    for (size_t j = 0; j <= M; j++) {
        um += c->V[j] * c->u[j];
        K += 0.5 * c->rho * c->V[j] * c->u[j] * c->u[j];
    }
    for (size_t j = 0; j < M; j++) { Rt += c->R[j] * c->dz; Ht += c->phi[j] * c->dz; }
    size_t top = M;
    while (top > 0 && c->rigid[top - 1] != 0) top--;
    s->time = t;
    s->mean_velocity = um / c->h;
    s->surface_velocity = c->u[M];
    s->basal_velocity = c->u[0];
    s->mean_rke = Rt / c->h;
    s->plug_thickness = (double)(M - top) * c->dz;
    s->penetration_depth = penetration(c, s->mean_rke);
    s->kinetic = K;
    s->random = Rt;
    s->heat = Ht;
    s->gravity_work = c->wg;
    s->basal_work = c->wb;
    s->rke_inflow = c->rin;
    s->rke_top_outflow = c->rout;
    s->heat_inflow = c->hin;
    s->residual = (K + Rt + Ht - c->E0) - (c->wg - c->wb + c->rin + c->hin);
    memcpy(run->u + k * (M + 1), c->u, (M + 1) * sizeof(double));
    memcpy(run->rke + k * M, c->R, M * sizeof(double));
    memcpy(run->shear_rate + k * M, c->gdot, M * sizeof(double));
    memcpy(run->stress + k * M, c->S + c->basal, M * sizeof(double));
    for (size_t j = 0; j < M; j++)
        run->temperature[k * M + j] = c->phi[j] / (c->rho * c->p->heat_capacity);
    run->samples++;
    if (c->p->progress && c->p->progress(c->p->progress_userdata, t, c->p->duration))
        c->stop = 1;
}

/* A first graph point: the static stress rho g sin(phi) (h - z) and the
 * law's rate there. */
static int initial_stress(col *c)
{
    size_t o = (size_t)c->basal;
    int st;
    for (size_t j = 0; j < c->M; j++) {
        c->S[o + j] = c->rgs * (c->h - (j + 0.5) * c->dz);
        if ((st = cell_rate(c, j, c->S[o + j], &c->G[o + j]))) return st;
    }
    if (c->basal) {
        c->S[0] = c->rgs * c->h;
        c->G[0] = basal_rate(c, c->S[0]);
    }
    return AVA_OK;
}

/* The unknowns of a step of length dt: xi = S + kappa gdot from the last
 * graph points, kappa = 1/|d(kinematic rate)/dS| so both terms weigh alike. */
static void start_step(col *c, double dt)
{
    size_t o = (size_t)c->basal;
    for (size_t j = 0; j < c->M; j++) c->kappa[o + j] = c->rho * c->dz * c->dz / (2 * dt);
    if (c->basal) c->kappa[0] = c->rho * 0.5 * c->dz / dt;
    for (size_t i = 0; i < c->nx; i++) c->x[i] = c->S[i] + c->kappa[i] * c->G[i];
}

/* Accepts the step: shear rates, R and heat updates, the energy budget. */
static int finish_step(col *c, double dt)
{
    size_t M = c->M;
    const double *s = c->S + c->basal;
    const ava_column_params *p = c->p;
    double ib, it;
    for (size_t j = 0; j < M; j++) {
        c->gdot[j] = (c->u[j + 1] - c->u[j]) / c->dz;
        c->rigid[j] = c->G[c->basal + j] == 0;
        c->src[j] = p->alpha * s[j] * c->gdot[j];
    }
    for (size_t j = 0; j <= M; j++) c->wg += dt * c->rgs * c->V[j] * c->u[j];
    double Sb = c->basal ? c->S[0] : s[0] + c->rgs * c->V[0];
    c->wb += dt * Sb * c->u[0];
    memcpy(c->Rn, c->R, M * sizeof(double));
    diffuse(c, dt, p->diffusivity, p->beta, &p->rke_base, &p->rke_top, 1, c->Rn, c->src, c->R, &ib, &it);
    for (size_t j = 0; j < M; j++) c->R[j] = fmax(c->R[j], 0);
    c->rin += dt * (ib + it);
    c->rout -= dt * it;
    for (size_t j = 0; j < M; j++) c->src[j] = (1 - p->alpha) * s[j] * c->gdot[j] + p->beta * c->R[j];
    memcpy(c->phin, c->phi, M * sizeof(double));
    double rc = c->rho * p->heat_capacity;
    diffuse(c, dt, p->conductivity / rc, 0, &p->heat_base, &p->heat_top, rc, c->phin, c->src, c->phi,
            &ib, &it);
    c->hin += dt * (ib + it);
    for (size_t j = 0; j < M; j++)
        if (!isfinite(c->R[j]) || !isfinite(c->phi[j]))
            return ava_error_set(c->err, AVA_EINVAL,
                                 WHO ": the %s leaves the range of double precision in cell %zu "
                                 "(R = %g J/m^3, heat = %g J/m^3): some parameter is too extreme",
                                 isfinite(c->R[j]) ? "heat" : "random kinetic energy", j + 1, c->R[j],
                                 c->phi[j]);
    return AVA_OK;
}

int ava_column_run_solve(const ava_column_params *p, ava_column_run *run, ava_error *err)
{
    col c;
    int st;
    ava_error_clear(err);
    if ((st = ava_column_check(p, err))) return st;
    if (!run || run->cells != p->cells)
        return ava_error_set(err, AVA_EINVAL, WHO ": the run was allocated for other parameters");
    memset(&c, 0, sizeof c);
    c.p = p;
    c.err = err;
    c.M = p->cells;
    c.basal = p->basal_law == 1;
    c.nx = c.M + (size_t)c.basal;
    c.h = p->slope.height;
    c.dz = c.h / (double)c.M;
    c.rho = p->slope.density;
    double phi = p->slope.angle * AVA_DEG;
    c.rgs = c.rho * p->slope.gravity * sin(phi);
    c.rgc = c.rho * p->slope.gravity * cos(phi);
    c.Nb = c.rgc * c.h;
    size_t M = c.M, nn = M + 1;
    double *mem = calloc(5 * nn + 16 * (M + 1) + 10 * M + 3 * M, sizeof(double));
    if (!mem) return ava_error_set(err, AVA_ENOMEM, WHO ": out of memory for %zu cells", M);
    double *q = mem;
    c.V = q; q += nn; c.u = q; q += nn; c.un = q; q += nn; c.du = q; q += nn; c.du_prev = q; q += nn;
    c.x = q; q += M + 1; c.xt = q; q += M + 1; c.F = q; q += M + 1; c.Ft = q; q += M + 1;
    c.step = q; q += M + 1; c.sub = q; q += M + 1; c.diag = q; q += M + 1; c.sup = q; q += M + 1;
    c.S = q; q += M + 1; c.G = q; q += M + 1; c.dS = q; q += M + 1; c.dG = q; q += M + 1;
    c.kappa = q; q += M + 1; c.Ssave = q; q += M + 1; c.Gsave = q; q += M + 1;
    c.N = q; q += M; c.R = q; q += M; c.Rn = q; q += M; c.phi = q; q += M; c.phin = q; q += M;
    c.gdot = q; q += M; c.rigid = q; q += M; c.src = q; q += M;
    c.Y = q; q += M; c.G0 = q; q += M;
    c.work = q;

    for (size_t j = 0; j <= M; j++) c.V[j] = (j == 0 || j == M) ? 0.5 * c.dz : c.dz;
    for (size_t j = 0; j < M; j++) c.N[j] = c.rgc * (c.h - (j + 0.5) * c.dz);
    for (size_t j = 0; j <= M; j++) c.u[j] = p->initial_u ? p->initial_u[j] : 0;
    if (!c.basal) c.u[0] = p->slip;
    for (size_t j = 0; j < M; j++) c.R[j] = p->initial_rke ? p->initial_rke[j] : 0;
    for (size_t j = 0; j < M; j++) c.gdot[j] = (c.u[j + 1] - c.u[j]) / c.dz;
    if ((st = prepare_yield(&c)) || (st = initial_stress(&c))) goto out;
    if (!isfinite(c.rgs * c.h) || !isfinite(c.rgc * c.h)) {
        st = ava_error_set(err, AVA_EINVAL,
                           WHO ": the stresses leave the range of double precision (rho g h = %g Pa): "
                           "density, gravity or height is too extreme", c.rgc * c.h);
        goto out;
    }
    for (size_t j = 0; j < M; j++) c.rigid[j] = c.G[c.basal + j] == 0 && c.gdot[j] == 0;
    c.E0 = energy(&c);

    run->samples = 0;
    run->steps = run->rejected = run->newton_iterations = 0;
    run->stopped_at = NAN;
    run->status = AVA_OK;
    {
        int rest = 1;   /* a layer at rest that cannot move is stopped from t = 0 */
        for (size_t j = 0; j <= M && rest; j++) rest = c.u[j] == 0;
        for (size_t j = 0; j < M && rest; j++) rest = c.G[c.basal + j] == 0;
        if (rest && (!c.basal || c.G[0] == 0)) run->stopped_at = 0;
    }
    sample(&c, run, 0);

    double t = 0, dt_max = isnan(p->max_step) ? p->output_every : fmin(p->max_step, p->output_every);
    /* First step: a small fraction of the viscous time rho h^2/m where the
     * law has a viscosity, else of a second; the controller takes over. */
    double t_visc = 1;
    if (p->rheology.type == &ava_norem_type)
        t_visc = c.rho * c.h * c.h / ((const ava_norem_params *)p->rheology.params)->viscosity;
    double dt = fmin(dt_max, 1e-4 * fmax(t_visc, 1e-6)), dt_prev = 0;
    size_t k_out = 1;
    double t_out = p->output_every;
    int have_prev = 0, just_rejected = 0;
    while (t < p->duration * (1 - 1e-12)) {
        if (c.stop) {
            run->status = st = ava_error_set(err, AVA_EINTR, WHO ": stopped by the progress callback at t = %g s", t);
            goto out;
        }
        if (interrupted(&c)) {
            sample(&c, run, t);
            run->status = st = ava_error_set(err, AVA_EINTR, WHO ": interrupted at t = %g s", t);
            goto out;
        }
        if (run->steps + run->rejected >= p->max_steps) {
            st = ava_error_set(err, AVA_ENOCONV, WHO ": %zu steps reached at t = %g s", p->max_steps, t);
            goto out;
        }
        double target = fmin(t_out, p->duration);
        double h_step = fmin(dt, target - t);
        memcpy(c.un, c.u, nn * sizeof(double));
        memcpy(c.Ssave, c.S, c.nx * sizeof(double));   /* keep the last graph points */
        memcpy(c.Gsave, c.G, c.nx * sizeof(double));
        start_step(&c, h_step);
        st = newton(&c, h_step);
        if (st == AVA_ENOCONV || st == AVA_EINTR) {   /* back to the last accepted step */
            memcpy(c.S, c.Ssave, c.nx * sizeof(double));
            memcpy(c.G, c.Gsave, c.nx * sizeof(double));
            memcpy(c.u, c.un, nn * sizeof(double));
            if (st == AVA_EINTR) continue;   /* the check at the top reports it */
            run->rejected++;
            dt = 0.25 * h_step;
            if (dt < 1e-14 * p->duration) {
                st = ava_error_set(err, AVA_ENOCONV, WHO ": Newton's method fails even for dt = %g s at t = %g s",
                                   dt, t);
                goto out;
            }
            continue;
        }
        if (st) goto out;
        velocities(&c, c.S, h_step, c.u);
        rigid_blocks(&c);
        for (size_t j = 0; j <= M; j++)
            if (!isfinite(c.u[j])) {
                st = ava_error_set(err, AVA_EINVAL,
                                   WHO ": the velocity leaves the range of double precision at t = %g s "
                                   "(u = %g m/s at node %zu): some parameter is too extreme", t, c.u[j], j + 1);
                goto out;
            }
        /* Local error of backward Euler ~ dt^2 u''/2, from two increments. */
        double vscale = 1e-3, e = 0;
        for (size_t j = 0; j <= M; j++) {
            c.du[j] = c.u[j] - c.un[j];
            vscale = fmax(vscale, fabs(c.u[j]));
            if (have_prev) e = fmax(e, 0.5 * fabs(c.du[j] - h_step / dt_prev * c.du_prev[j]));
        }
        double tol = p->tolerance * vscale;
        /* R is error-controlled too, relative to its own scale: without
         * shear it only decays, and a long step would decay it wrongly. */
        if (have_prev && p->beta > 0) {
            double rscale = 0;
            for (size_t j = 0; j < M; j++) rscale = fmax(rscale, c.R[j]);
            if (rscale > 0) {
                /* backward Euler's relative error per step on the decay
                 * dR/dt = -beta R is (beta dt)^2/2, held to the tolerance */
                double er = 0.5 * p->beta * p->beta * h_step * h_step;
                e = fmax(e, er / p->tolerance * tol);
            }
        }
        if (have_prev && e > tol && h_step > 1e-12 * p->duration) {
            memcpy(c.u, c.un, nn * sizeof(double));
            memcpy(c.S, c.Ssave, c.nx * sizeof(double));
            memcpy(c.G, c.Gsave, c.nx * sizeof(double));
            run->rejected++;
            dt = h_step * fmax(0.2, 0.9 * sqrt(tol / e));
            just_rejected = 1;
            continue;
        }
        if ((st = finish_step(&c, h_step))) goto out;
        if ((st = prepare_yield(&c))) goto out;    /* R has changed */
        t += h_step;
        run->steps++;
        int at_rest = 1;
        for (size_t j = 0; j <= M && at_rest; j++) at_rest = c.u[j] == 0;
        if (at_rest && isnan(run->stopped_at)) run->stopped_at = t;
        if (!at_rest) run->stopped_at = NAN;
        memcpy(c.du_prev, c.du, nn * sizeof(double));
        dt_prev = h_step;
        have_prev = 1;
        double grow = e > 0 ? fmin(2, fmax(0.2, 0.9 * sqrt(tol / e))) : 2;
        if (just_rejected) grow = fmin(grow, 1);   /* no growth right after a rejection */
        just_rejected = 0;
        dt = fmin(dt_max, fmax(h_step, dt) * grow);
        if (t >= target * (1 - 1e-12)) {
            sample(&c, run, t);
            k_out++;
            t_out = fmin((double)k_out * p->output_every, p->duration);
        }
    }
    st = AVA_OK;
out:
    run->newton_iterations = c.newton;
    free(mem);
    return st;
}
