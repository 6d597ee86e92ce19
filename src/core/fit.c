/* avashear engine: least-squares fits of steady profiles (GSL nlinear). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit_nlinear.h>
#include "internal.h"

#define WHO "fit"

static const struct { const char *name, *unit; } PARAMS[AVA_FIT_NPARAMS] = {
    { "friction", "" },        { "production_decay", "1/s" },
    { "viscosity", "Pa s^n" }, { "cohesion", "Pa" },
    { "rke_level", "J/m^3" },  { "rke_depth", "m" },
    { "slip", "m/s" },         { "angle", "deg" },
};

const char *ava_fit_param_name(int which)
{
    return which >= 0 && which < AVA_FIT_NPARAMS ? PARAMS[which].name : NULL;
}

const char *ava_fit_param_unit(int which)
{
    return which >= 0 && which < AVA_FIT_NPARAMS ? PARAMS[which].unit : NULL;
}

int ava_fit_param_lookup(const char *name)
{
    for (int i = 0; i < AVA_FIT_NPARAMS; i++)
        if (strcmp(name, PARAMS[i].name) == 0) return i;
    return -1;
}

ava_fit_options ava_fit_options_defaults(void)
{
    ava_fit_options o;
    memset(&o, 0, sizeof o);
    for (int i = 0; i < AVA_FIT_NPARAMS; i++) {
        o.start[i] = NAN;
        o.lower[i] = -INFINITY;
        o.upper[i] = INFINITY;
    }
    o.max_iterations = 200;
    o.xtol = 1e-12;
    o.gtol = 1e-12;
    o.ftol = 1e-14;
    return o;
}

#define sp ava__sp

/* ---- the model --------------------------------------------------------- */

typedef struct model {
    ava_problem pb;
    ava_norem_params norem;
    ava_rke_exponential_params expo;
    const ava_data *data;
    const ava_fit_options *opt;
    ava_profile *prof;
    double *heights;       /* 0, the distinct data heights, h */
    size_t *index;         /* data point -> height index */
    double penalty;        /* residual used where the model fails [m/s] */
    size_t evaluations;
    int status;            /* an interrupt or callback failure stops the fit */
    ava_error *err;

    /* The Jacobian from the sensitivities of the last solve (fit.h). */
    int sens;              /* R is prescribed and they are not turned off */
    ava__record rec;       /* the panels of the last solve */
    int rec_ok;            /* ... which was at t_rec and can serve */
    gsl_vector *t_rec;
    double *du;            /* du/dp at the output heights */
    ava_problem vpb[2];    /* the problem with one parameter moved up, down */
    ava_norem_params vnorem[2];
    ava_rke_exponential_params vexpo[2];
    gsl_multifit_nlinear_fdf fd;   /* f alone: central differences of solves */
    gsl_vector *work;      /* n, for them */
    double h_df;           /* relative step of every difference */
    size_t jacobians, sens_jacobians;
} model;

/* Bounded parameters live in an unbounded variable t (see fit.h). */
static double to_x(const model *M, int k, double t)
{
    int p = M->opt->free[k];
    double lo = M->opt->lower[p], hi = M->opt->upper[p];
    int has_lo = isfinite(lo), has_hi = isfinite(hi);
    /* clamped: rounding must not land a value an ulp past its bound */
    if (has_lo && has_hi) return fmin(fmax(lo + (hi - lo) / (1 + exp(-t)), lo), hi);
    if (has_lo) return fmax(lo + exp(t), lo);
    if (has_hi) return fmin(hi - exp(t), hi);
    return t;
}

static double dx_dt(const model *M, int k, double t)
{
    int p = M->opt->free[k];
    double lo = M->opt->lower[p], hi = M->opt->upper[p];
    int has_lo = isfinite(lo), has_hi = isfinite(hi);
    if (has_lo && has_hi) {
        double s = 1 / (1 + exp(-t));
        return (hi - lo) * s * (1 - s);
    }
    if (has_lo) return exp(t);
    if (has_hi) return -exp(t);
    return 1;
}

static double to_t(const model *M, int k, double x)
{
    int p = M->opt->free[k];
    double lo = M->opt->lower[p], hi = M->opt->upper[p];
    int has_lo = isfinite(lo), has_hi = isfinite(hi);
    if (has_lo && has_hi) return -log((hi - lo) / (x - lo) - 1);
    if (has_lo) return log(x - lo);
    if (has_hi) return log(hi - x);
    return x;
}

/* Where parameter p lives in a problem and its law and R parameters. */
static double *slot_in(ava_problem *pb, ava_norem_params *norem, ava_rke_exponential_params *expo,
                       int p)
{
    switch (p) {
    case AVA_FIT_FRICTION: return &norem->friction;
    case AVA_FIT_PRODUCTION_DECAY: return &norem->production_decay;
    case AVA_FIT_VISCOSITY: return &norem->viscosity;
    case AVA_FIT_COHESION: return &norem->cohesion;
    case AVA_FIT_RKE_LEVEL: return isnan(expo->base) ? &expo->mean : &expo->base;
    case AVA_FIT_RKE_DEPTH: return &expo->depth;
    case AVA_FIT_SLIP: return &pb->slip;
    case AVA_FIT_ANGLE: return &pb->slope.angle;
    }
    return NULL;
}

static double *slot(model *M, int p)
{
    return slot_in(&M->pb, &M->norem, &M->expo, p);
}

/* f_i = (model - data)_i at the parameters t; GSL weights them. */
static int model_f(const gsl_vector *t, void *vm, gsl_vector *f)
{
    model *M = vm;
    const ava_data *d = M->data;
    ava_error local;
    for (int k = 0; k < M->opt->nfree; k++)
        *slot(M, M->opt->free[k]) = to_x(M, k, gsl_vector_get(t, (size_t)k));
    M->evaluations++;
    int st = M->sens ? ava__solve_recorded(&M->pb, M->prof, &M->rec, &local)
                     : ava_solve(&M->pb, M->prof, &local);
    M->rec_ok = M->sens && st == AVA_OK && !M->rec.failed;
    if (M->rec_ok) gsl_vector_memcpy(M->t_rec, t);
    if (st == AVA_EINTR || st == AVA_ECALLBACK || st == AVA_ENOMEM) {
        /* not a property of the trial point: stop the whole fit */
        if (M->err) *M->err = local;
        M->status = st;
        return GSL_EBADFUNC;
    }
    for (size_t i = 0; i < d->n; i++)
        /* A trial outside the law's domain (negative friction, m' > m under
         * 'error', no steady flow) costs a large residual: the trust region
         * shrinks back instead of the iteration stopping. */
        gsl_vector_set(f, i, st ? M->penalty : M->prof->u[M->index[i]] - d->u[i]);
    return GSL_SUCCESS;
}

/* ---- the Jacobian ------------------------------------------------------ */

/* The scale below which a parameter's difference step does not shrink:
 * the step is h_df max(|x|, scale) in the parameter's unit. */
static double step_scale(const model *M, int p)
{
    const ava_slope *s = &M->pb.slope;
    switch (p) {
    case AVA_FIT_COHESION:   /* the basal shear stress [Pa] */
        return s->density * s->gravity * s->height * sin(s->angle * AVA_DEG);
    case AVA_FIT_RKE_DEPTH: return s->height;
    default: return 1;       /* b [-], q [1/s], m, R [J/m^3], phi [deg] */
    }
}

/* J from the sensitivities of the solve recorded at t (fit.h): column k is
 * du/dx_k at the data heights times dx_k/dt_k. */
static int sensitivity_jacobian(model *M, const gsl_vector *t, gsl_matrix *J, ava_error *err)
{
    const ava_data *d = M->data;
    for (int k = 0; k < M->opt->nfree; k++) {
        int p = M->opt->free[k], st;
        double dxdt = dx_dt(M, k, gsl_vector_get(t, (size_t)k));
        if (p == AVA_FIT_SLIP) {   /* u = u0 + int gdot, and gdot does not see u0 */
            for (size_t i = 0; i < d->n; i++) gsl_matrix_set(J, i, (size_t)k, dxdt);
            continue;
        }
        double x = *slot(M, p), up = x + M->h_df * fmax(fabs(x), step_scale(M, p));
        double step = up - x;      /* exactly the difference of the two doubles */
        ava__variant var[2];
        for (int v = 0; v < 2; v++) {
            M->vpb[v] = M->pb;
            M->vnorem[v] = M->norem;
            M->vexpo[v] = M->expo;
            if (M->pb.rheology.params == &M->norem) M->vpb[v].rheology.params = &M->vnorem[v];
            if (M->pb.rke.params == &M->expo) M->vpb[v].rke.params = &M->vexpo[v];
            *slot_in(&M->vpb[v], &M->vnorem[v], &M->vexpo[v], p) = v ? x - step : up;
            /* R(z) moves only with the exponential assumption's parameters */
            int same_R = p != AVA_FIT_RKE_LEVEL && p != AVA_FIT_RKE_DEPTH;
            if (ava__variant_init(&var[v], &M->vpb[v], same_R, err)) return AVA_ENOCONV;
        }
        if ((st = ava__sensitivity(&M->rec, M->prof, &var[0], &var[1], step, M->du, err)))
            return st;
        for (size_t i = 0; i < d->n; i++)
            gsl_matrix_set(J, i, (size_t)k, M->du[M->index[i]] * dxdt);
    }
    return AVA_OK;
}

/* GSL's Jacobian callback: from the sensitivities where the last solve was
 * at t and can serve, else central differences of whole solves with GSL's
 * step (the weights are applied by GSL, to either). */
static int model_df(const gsl_vector *t, void *vm, gsl_matrix *J)
{
    model *M = vm;
    ava_error local;
    M->jacobians++;
    if (M->rec_ok && gsl_vector_equal(t, M->t_rec)) {
        int st = sensitivity_jacobian(M, t, J, &local);
        if (st == AVA_OK) {
            M->sens_jacobians++;
            return GSL_SUCCESS;
        }
        if (st == AVA_EINTR || st == AVA_ECALLBACK || st == AVA_ENOMEM) {
            if (M->err) *M->err = local;
            M->status = st;
            return GSL_EBADFUNC;
        }
    }
    int gst = gsl_multifit_nlinear_df(M->h_df, GSL_MULTIFIT_NLINEAR_CTRDIFF, t, NULL, &M->fd, NULL,
                                      J, M->work);
    return M->status ? GSL_EBADFUNC : gst;
}

/* ---- checks ------------------------------------------------------------ */

static int check_inputs(const ava_problem *pb, const ava_data *d, const ava_fit_options *o,
                        ava_error *err)
{
    int st, seen[AVA_FIT_NPARAMS] = { 0 };
    if ((st = ava_problem_check(pb, err))) return st;
    if (!d || !d->z || !d->u)
        return ava_error_set(err, AVA_EINVAL, WHO ": no data given");
    if (o->nfree < 1 || o->nfree > AVA_FIT_NPARAMS)
        return ava_error_set(err, AVA_EINVAL, WHO ": %d free parameters, allowed 1 to %d",
                             o->nfree, AVA_FIT_NPARAMS);
    if (d->n <= (size_t)o->nfree)
        return ava_error_set(err, AVA_EINVAL,
                             WHO ": %zu data points for %d free parameters: need more points than parameters",
                             d->n, o->nfree);
    for (int k = 0; k < o->nfree; k++) {
        int p = o->free[k];
        if (p < 0 || p >= AVA_FIT_NPARAMS)
            return ava_error_set(err, AVA_EINVAL, WHO ": free parameter %d is unknown", p);
        if (seen[p]++)
            return ava_error_set(err, AVA_EINVAL, WHO ": %s is freed twice", PARAMS[p].name);
        if (p <= AVA_FIT_COHESION && pb->rheology.type != &ava_norem_type)
            return ava_error_set(err, AVA_EINVAL,
                                 WHO ": %s can be fitted only for the Norem family, not the %s law",
                                 PARAMS[p].name, pb->rheology.type->name);
        if ((p == AVA_FIT_RKE_LEVEL || p == AVA_FIT_RKE_DEPTH) &&
            pb->rke.type != &ava_rke_exponential_type)
            return ava_error_set(err, AVA_EINVAL,
                                 WHO ": %s can be fitted only with the exponential R assumption",
                                 PARAMS[p].name);
        double lo = isnan(o->lower[p]) ? -INFINITY : o->lower[p];
        double hi = isnan(o->upper[p]) ? INFINITY : o->upper[p];
        if (!(lo < hi))
            return ava_error_set(err, AVA_EINVAL, WHO ": bounds of %s are [%g, %g]%s%s: lower must be below upper",
                                 PARAMS[p].name, lo, hi, sp(PARAMS[p].unit), PARAMS[p].unit);
        if (!isnan(o->start[p]) && !isfinite(o->start[p]))
            return ava_error_set(err, AVA_EINVAL, WHO ": start %s = %g%s%s is not finite",
                                 PARAMS[p].name, o->start[p], sp(PARAMS[p].unit), PARAMS[p].unit);
    }
    double h = pb->slope.height;
    for (size_t i = 0; i < d->n; i++) {
        if (!(d->z[i] >= 0 && d->z[i] <= h))
            return ava_error_set(err, AVA_EINVAL, WHO ": data z[%zu] = %g m is outside [0, %g] m",
                                 i + 1, d->z[i], h);
        if (!isfinite(d->u[i]))
            return ava_error_set(err, AVA_EINVAL, WHO ": data u[%zu] = %g m/s is not finite", i + 1, d->u[i]);
        if (d->sigma && !(d->sigma[i] > 0 && isfinite(d->sigma[i])))
            return ava_error_set(err, AVA_EINVAL, WHO ": data sigma[%zu] = %g m/s is outside (0, inf) m/s",
                                 i + 1, d->sigma[i]);
    }
    return AVA_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Output heights: 0, every distinct data height, h; and the index map. */
static int build_heights(model *M, double h, ava_error *err)
{
    const ava_data *d = M->data;
    size_t n = d->n, k = 0;
    double *sorted = malloc((n + 2) * sizeof *sorted);
    M->heights = malloc((n + 2) * sizeof *M->heights);
    M->index = malloc(n * sizeof *M->index);
    if (!sorted || !M->heights || !M->index) {
        free(sorted);
        return ava_error_set(err, AVA_ENOMEM, WHO ": out of memory for %zu data points", n);
    }
    memcpy(sorted, d->z, n * sizeof *sorted);
    sorted[n] = 0;
    sorted[n + 1] = h;
    qsort(sorted, n + 2, sizeof *sorted, cmp_double);
    for (size_t i = 0; i < n + 2; i++)
        if (k == 0 || sorted[i] > M->heights[k - 1]) M->heights[k++] = sorted[i];
    free(sorted);
    for (size_t i = 0; i < n; i++) {
        double *hit = bsearch(&d->z[i], M->heights, k, sizeof *M->heights, cmp_double);
        M->index[i] = (size_t)(hit - M->heights);
    }
    M->pb.heights = M->heights;
    M->pb.points = k;
    if (!(M->prof = ava_profile_alloc(k)))
        return ava_error_set(err, AVA_ENOMEM, WHO ": out of memory for the model profile");
    return AVA_OK;
}

/* ---- statistics after convergence -------------------------------------- */

/* Identifiability from the singular values of the Jacobian with unit
 * columns (scale-free): a tiny smallest singular value means a direction
 * the data cannot see; its singular vector names the parameters. */
static void identifiability(model *M, const gsl_matrix *J, ava_fit_result *res)
{
    size_t n = J->size1, p = J->size2;
    gsl_matrix *A = gsl_matrix_alloc(n, p), *V = gsl_matrix_alloc(p, p);
    gsl_vector *S = gsl_vector_alloc(p), *work = gsl_vector_alloc(p);
    res->identifiable = 1;
    res->warning[0] = '\0';
    res->rcond = NAN;
    if (!A || !V || !S || !work) goto done;
    gsl_matrix_memcpy(A, J);
    for (size_t k = 0; k < p; k++) {
        gsl_vector_view c = gsl_matrix_column(A, k);
        double nrm = gsl_blas_dnrm2(&c.vector);
        if (nrm > 0) gsl_vector_scale(&c.vector, 1 / nrm);
    }
    if (gsl_linalg_SV_decomp(A, V, S, work)) goto done;
    double smax = gsl_vector_get(S, 0), smin = gsl_vector_get(S, p - 1);
    res->rcond = smax > 0 ? smin / smax : 0;

    char names[128] = "";
    size_t used = 0;
    if (res->rcond < 1e-6) {
        for (size_t k = 0; k < p; k++)
            if (fabs(gsl_matrix_get(V, k, p - 1)) > 0.1)
                used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "",
                                         PARAMS[M->opt->free[k]].name);
        snprintf(res->warning, sizeof res->warning,
                 "not identifiable: the Jacobian is rank-deficient (rcond = %.2g) in %s; "
                 "these data cannot tell them apart", res->rcond, names);
        res->identifiable = 0;
        goto done;
    }
    for (int i = 0; i < res->nfree; i++)
        for (int j = i + 1; j < res->nfree; j++)
            if (fabs(res->correlation[i][j]) > 0.99) {
                snprintf(res->warning, sizeof res->warning,
                         "poorly identifiable: %s and %s are correlated (%.4f); their errors are "
                         "not independent", PARAMS[res->free[i]].name, PARAMS[res->free[j]].name,
                         res->correlation[i][j]);
                goto done;
            }
done:
    gsl_matrix_free(A);
    gsl_matrix_free(V);
    gsl_vector_free(S);
    gsl_vector_free(work);
}

static void statistics(model *M, gsl_multifit_nlinear_workspace *w, ava_fit_result *res,
                       double *residuals, double *fitted)
{
    const ava_data *d = M->data;
    size_t n = d->n, p = (size_t)res->nfree;
    gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    gsl_vector *t = gsl_multifit_nlinear_position(w);
    gsl_vector *f = gsl_multifit_nlinear_residual(w);
    gsl_matrix *cov = gsl_matrix_alloc(p, p);
    double chi2;

    gsl_blas_ddot(f, f, &chi2);
    res->chi2 = chi2;
    res->reduced_chi2 = chi2 / (double)(n - p);
    if (cov) gsl_multifit_nlinear_covar(J, 0.0, cov);
    /* Without sigma the data scatter sets the scale (chi2/dof). */
    double scale = d->sigma ? 1 : res->reduced_chi2;
    for (size_t i = 0; i < p; i++) {
        double ti = gsl_vector_get(t, i);
        res->values[i] = to_x(M, (int)i, ti);
        for (size_t j = 0; j < p; j++) {
            double c = cov ? gsl_matrix_get(cov, i, j) : NAN;
            res->covariance[i][j] = scale * c * dx_dt(M, (int)i, ti) *
                                    dx_dt(M, (int)j, gsl_vector_get(t, j));
        }
    }
    for (size_t i = 0; i < p; i++) res->errors[i] = sqrt(res->covariance[i][i]);
    for (size_t i = 0; i < p; i++)
        for (size_t j = 0; j < p; j++)
            res->correlation[i][j] = res->covariance[i][j] / (res->errors[i] * res->errors[j]);
    gsl_matrix_free(cov);
    identifiability(M, J, res);

    /* The model at the fitted values, for R^2 and the caller's arrays. */
    gsl_vector *fx = gsl_vector_alloc(n);
    if (fx) {
        model_f(t, M, fx);
        double mean = 0, ss_tot = 0, ss_res = 0;
        for (size_t i = 0; i < n; i++) mean += d->u[i] / (double)n;
        for (size_t i = 0; i < n; i++) {
            double r = -gsl_vector_get(fx, i);
            ss_res += r * r;
            ss_tot += (d->u[i] - mean) * (d->u[i] - mean);
            if (residuals) residuals[i] = r;
            if (fitted) fitted[i] = d->u[i] - r;
        }
        res->r_squared = ss_tot > 0 ? 1 - ss_res / ss_tot : NAN;
        gsl_vector_free(fx);
    }
}

/* ---- entry point ------------------------------------------------------- */

int ava_fit(const ava_problem *pb, const ava_data *data, const ava_fit_options *opt,
            ava_fit_result *res, double *residuals, double *fitted, ava_error *err)
{
    model M;
    int st;
    size_t p = opt ? (size_t)opt->nfree : 0;
    gsl_multifit_nlinear_workspace *w = NULL;
    gsl_vector *t0 = NULL, *wts = NULL;

    ava_error_clear(err);
    if (!opt || !res) return ava_error_set(err, AVA_EINVAL, WHO ": no options or result given");
    memset(res, 0, sizeof *res);
    if ((st = check_inputs(pb, data, opt, err))) return st;

    memset(&M, 0, sizeof M);
    M.pb = *pb;
    M.data = data;
    M.opt = opt;
    M.err = err;
    if (pb->rheology.type == &ava_norem_type) {
        M.norem = *(const ava_norem_params *)pb->rheology.params;
        M.pb.rheology.params = &M.norem;
    }
    if (pb->rke.type == &ava_rke_exponential_type) {
        M.expo = *(const ava_rke_exponential_params *)pb->rke.params;
        M.pb.rke.params = &M.expo;
    }
    for (int k = 0; k < opt->nfree; k++)
        if (opt->free[k] == AVA_FIT_PRODUCTION_DECAY && !isnan(M.norem.alpha)) {
            /* q is the fitted quantity: alpha and beta cannot be separated */
            M.norem.production_decay = ava_norem_production_decay(&M.norem);
            M.norem.alpha = M.norem.beta = NAN;
        }
    double umax = 0;
    for (size_t i = 0; i < data->n; i++) umax = fmax(umax, fabs(data->u[i]));
    M.penalty = 1e3 * (umax + 1);

    if ((st = build_heights(&M, pb->slope.height, err))) goto out;
    res->nfree = opt->nfree;
    memcpy(res->free, opt->free, sizeof res->free);
    /* sensitivities where R is prescribed (not solved with the flow) */
    M.sens = !opt->finite_differences && !(pb->rke.type && pb->rke.type->solve);

    t0 = gsl_vector_alloc(p);
    wts = data->sigma ? gsl_vector_alloc(data->n) : NULL;
    M.t_rec = gsl_vector_alloc(p);
    M.work = gsl_vector_alloc(data->n);
    M.du = malloc(M.pb.points * sizeof *M.du);
    if (!t0 || (data->sigma && !wts) || !M.t_rec || !M.work || !M.du) {
        st = ava_error_set(err, AVA_ENOMEM, WHO ": out of memory");
        goto out;
    }
    for (int k = 0; k < opt->nfree; k++) {
        int q = opt->free[k];
        double x = isnan(opt->start[q]) ? *slot(&M, q) : opt->start[q];
        double lo = opt->lower[q], hi = opt->upper[q];
        if ((isfinite(lo) && !(x > lo)) || (isfinite(hi) && !(x < hi))) {
            st = ava_error_set(err, AVA_EINVAL,
                               WHO ": start %s = %g%s%s is not strictly inside its bounds [%g, %g]%s%s",
                               PARAMS[q].name, x, sp(PARAMS[q].unit), PARAMS[q].unit, lo, hi,
                               sp(PARAMS[q].unit), PARAMS[q].unit);
            goto out;
        }
        gsl_vector_set(t0, (size_t)k, to_t(&M, k, x));
    }
    if (wts)
        for (size_t i = 0; i < data->n; i++)
            gsl_vector_set(wts, i, 1 / (data->sigma[i] * data->sigma[i]));

    gsl_error_handler_t *old = gsl_set_error_handler_off();
    gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
    params.fdtype = GSL_MULTIFIT_NLINEAR_CTRDIFF;
    gsl_multifit_nlinear_fdf fdf;
    memset(&fdf, 0, sizeof fdf);
    fdf.f = model_f;
    fdf.n = data->n;
    fdf.p = p;
    fdf.params = &M;
    M.fd = fdf;             /* without df: what gsl_multifit_nlinear_df differences */
    M.h_df = params.h_df;
    fdf.df = model_df;
    w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, data->n, p);
    int info = 0, gst = GSL_ENOMEM;
    if (w) {
        gst = wts ? gsl_multifit_nlinear_winit(t0, wts, &fdf, w) : gsl_multifit_nlinear_init(t0, &fdf, w);
        if (gst == GSL_SUCCESS)
            gst = gsl_multifit_nlinear_driver(opt->max_iterations, opt->xtol, opt->gtol, opt->ftol,
                                              NULL, NULL, &info, w);
    }
    gsl_set_error_handler(old);

    if (M.status) { st = M.status; goto out; }
    if (!w) { st = ava_error_set(err, AVA_ENOMEM, WHO ": out of memory for the GSL workspace"); goto out; }
    res->iterations = gsl_multifit_nlinear_niter(w);
    res->evaluations = M.evaluations;
    res->jacobians = M.jacobians;
    res->sensitivity_jacobians = M.sens_jacobians;
    /* GSL_ENOPROG: no step lowers the cost any more, which for a zero
     * residual or a noise floor is convergence to machine precision. */
    res->converged = gst == GSL_SUCCESS || gst == GSL_ENOPROG;
    statistics(&M, w, res, residuals, fitted);
    if (gst == GSL_SUCCESS)
        snprintf(res->message, sizeof res->message, "converged (%s) after %zu iterations",
                 info == 1 ? "small step" : info == 2 ? "small gradient" : "small cost change",
                 res->iterations);
    else if (gst == GSL_ENOPROG)
        snprintf(res->message, sizeof res->message,
                 "converged: no further progress possible after %zu iterations", res->iterations);
    else
        snprintf(res->message, sizeof res->message, "did not converge: %s after %zu iterations",
                 gsl_strerror(gst), res->iterations);
    if (!isfinite(res->chi2)) {
        /* residuals beyond 1e154 m/s: their squares leave double range */
        st = ava_error_set(err, AVA_EINVAL,
                           WHO ": chi2 = %g: the residuals leave the range of double precision "
                           "(a data value or parameter is too extreme)", res->chi2);
        goto out;
    }
    st = res->converged ? AVA_OK : ava_error_set(err, AVA_ENOCONV, WHO ": %s", res->message);
out:
    if (w) gsl_multifit_nlinear_free(w);
    gsl_vector_free(t0);
    gsl_vector_free(wts);
    ava_profile_free(M.prof);
    free(M.heights);
    free(M.index);
    ava__record_free(&M.rec);
    gsl_vector_free(M.t_rec);
    gsl_vector_free(M.work);
    free(M.du);
    return st;
}
