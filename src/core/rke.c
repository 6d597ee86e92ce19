/* avashear engine: prescribed random-kinetic-energy profiles R(z). */
#include <stdio.h>
#include "internal.h"

int ava_rke_check(const ava_rke *rke, ava_error *err)
{
    if (!rke || !rke->type) return AVA_OK;           /* no R */
    if (!rke->params && rke->type->params_size)
        return ava_error_set(err, AVA_EINVAL, "rke %s: no parameters given", rke->type->name);
    return rke->type->check ? rke->type->check(rke->params, err) : AVA_OK;
}

int ava_rke_describe(const ava_rke *rke, char *buf, size_t size)
{
    if (!rke || !rke->type) return snprintf(buf, size, "no random kinetic energy: R = 0");
    if (!rke->params && rke->type->params_size)
        return snprintf(buf, size, "rke %s without parameters", rke->type->name);
    return rke->type->describe(rke->params, buf, size);
}

/* ---- none -------------------------------------------------------------- */

static int none_prepare(const void *p, double h, double *cache, ava_error *err)
{
    (void)p; (void)h; (void)cache; (void)err;
    return AVA_OK;
}

static int none_value(const void *p, const double *cache, double z, double *R)
{
    (void)p; (void)cache; (void)z;
    *R = 0;
    return AVA_OK;
}

static int none_describe(const void *p, char *buf, size_t size)
{
    (void)p;
    return snprintf(buf, size, "no random kinetic energy: R = 0");
}

const ava_rke_type ava_rke_none_type = {
    "none", 0, NULL, none_prepare, none_value, NULL, NULL, NULL, none_describe,
};

/* ---- constant ---------------------------------------------------------- */

static int constant_check(const void *vp, ava_error *err)
{
    const ava_rke_constant_params *p = vp;
    return ava__check_rke("rke constant", "value", p->value, err);
}

static int constant_value(const void *vp, const double *cache, double z, double *R)
{
    (void)cache; (void)z;
    *R = ((const ava_rke_constant_params *)vp)->value;
    return AVA_OK;
}

static int constant_describe(const void *vp, char *buf, size_t size)
{
    return snprintf(buf, size, "constant random kinetic energy: R = %g J/m^3",
                    ((const ava_rke_constant_params *)vp)->value);
}

const ava_rke_type ava_rke_constant_type = {
    "constant", sizeof(ava_rke_constant_params), constant_check, none_prepare,
    constant_value, NULL, NULL, NULL, constant_describe,
};

/* ---- exponential (eq. 49) ---------------------------------------------- */

ava_rke_exponential_params ava_rke_exponential_defaults(void)
{
    ava_rke_exponential_params p = { NAN, NAN, NAN };
    return p;
}

/* eq. 51 solved for R0; -expm1 keeps digits when h/z0 is small. */
double ava_rke_exponential_base(double mean, double depth, double height)
{
    return mean * height / (depth * -expm1(-height / depth));
}

static int exponential_check(const void *vp, ava_error *err)
{
    const ava_rke_exponential_params *p = vp;
    int st;
    int has_base = !isnan(p->base), has_mean = !isnan(p->mean);
    if (has_base == has_mean)
        return ava_error_set(err, AVA_EINVAL,
                             "rke exponential: give exactly one of base (R0 [J/m^3]) and mean (R_m [J/m^3])%s",
                             has_base ? ", not both" : "");
    if ((st = ava__check_rke("rke exponential", has_base ? "base" : "mean", has_base ? p->base : p->mean,
                             err)) ||
        (st = ava__check_positive("rke exponential", "depth", p->depth, "m", err)))
        return st;
    return ava__check_span("rke exponential", "depth", p->depth, "m", err);
}

static int exponential_prepare(const void *vp, double h, double *cache, ava_error *err)
{
    const ava_rke_exponential_params *p = vp;
    (void)err;
    cache[0] = isnan(p->base) ? ava_rke_exponential_base(p->mean, p->depth, h) : p->base;
    cache[1] = -1 / p->depth;
    return AVA_OK;
}

static int exponential_value(const void *vp, const double *cache, double z, double *R)
{
    (void)vp;
    *R = cache[0] * exp(z * cache[1]);   /* eq. 49 */
    return AVA_OK;
}

static int exponential_describe(const void *vp, char *buf, size_t size)
{
    const ava_rke_exponential_params *p = vp;
    if (isnan(p->base))
        return snprintf(buf, size,
                        "exponential random kinetic energy R = R0 exp(-z/z0) (eq. 49) with mean "
                        "R_m = %g J/m^3 over the flow height (eq. 51) and depth z0 = %g m", p->mean, p->depth);
    return snprintf(buf, size,
                    "exponential random kinetic energy R = R0 exp(-z/z0) (eq. 49) with "
                    "R0 = %g J/m^3 and depth z0 = %g m", p->base, p->depth);
}

const ava_rke_type ava_rke_exponential_type = {
    "exponential", sizeof(ava_rke_exponential_params), exponential_check,
    exponential_prepare, exponential_value, NULL, NULL, NULL, exponential_describe,
};

/* ---- linear ------------------------------------------------------------ */

static int linear_check(const void *vp, ava_error *err)
{
    const ava_rke_linear_params *p = vp;
    int st;
    if ((st = ava__check_rke("rke linear", "base", p->base, err))) return st;
    return ava__check_rke("rke linear", "top", p->top, err);
}

static int linear_prepare(const void *vp, double h, double *cache, ava_error *err)
{
    const ava_rke_linear_params *p = vp;
    (void)err;
    cache[0] = p->base;
    cache[1] = (p->top - p->base) / h;
    return AVA_OK;
}

static int linear_value(const void *vp, const double *cache, double z, double *R)
{
    (void)vp;
    *R = cache[0] + cache[1] * z;
    return AVA_OK;
}

static int linear_describe(const void *vp, char *buf, size_t size)
{
    const ava_rke_linear_params *p = vp;
    return snprintf(buf, size,
                    "linear random kinetic energy from R(0) = %g J/m^3 to R(h) = %g J/m^3",
                    p->base, p->top);
}

const ava_rke_type ava_rke_linear_type = {
    "linear", sizeof(ava_rke_linear_params), linear_check, linear_prepare,
    linear_value, NULL, NULL, NULL, linear_describe,
};

/* ---- table (piecewise linear) ------------------------------------------ */

static int table_check(const void *vp, ava_error *err)
{
    const ava_rke_table_params *p = vp;
    if (p->n < 2)
        return ava_error_set(err, AVA_EINVAL, "rke table: %zu points given, at least 2 needed", p->n);
    if (!p->z || !p->value)
        return ava_error_set(err, AVA_EINVAL, "rke table: missing z or value array");
    for (size_t i = 0; i < p->n; i++) {
        char name[32];
        int st;
        snprintf(name, sizeof name, "z[%zu]", i + 1);
        if ((st = ava__check_finite("rke table", name, p->z[i], "m", err)) ||
            (st = ava__check_range_closed("rke table", name, p->z[i], -1e12, 1e12, "m", err)))
            return st;
        snprintf(name, sizeof name, "value[%zu]", i + 1);
        if ((st = ava__check_rke("rke table", name, p->value[i], err))) return st;
        if (i > 0 && !(p->z[i] > p->z[i - 1]))
            return ava_error_set(err, AVA_EINVAL,
                                 "rke table: z must increase strictly: z[%zu] = %g m follows z[%zu] = %g m",
                                 i + 1, p->z[i], i, p->z[i - 1]);
    }
    return AVA_OK;
}

static int table_prepare(const void *vp, double h, double *cache, ava_error *err)
{
    const ava_rke_table_params *p = vp;
    (void)cache;
    double slack = 1e-12 * h;
    if (p->z[0] > slack || p->z[p->n - 1] < h - slack)
        return ava_error_set(err, AVA_EINVAL,
                             "rke table: z spans [%g, %g] m but must cover the flow [0, %g] m",
                             p->z[0], p->z[p->n - 1], h);
    return AVA_OK;
}

static int table_value(const void *vp, const double *cache, double z, double *R)
{
    const ava_rke_table_params *p = vp;
    size_t lo = 0, hi = p->n - 1;
    (void)cache;
    while (hi - lo > 1) {             /* z[lo] <= z < z[hi] by bisection */
        size_t mid = lo + (hi - lo) / 2;
        if (p->z[mid] <= z) lo = mid; else hi = mid;
    }
    double t = (z - p->z[lo]) / (p->z[hi] - p->z[lo]);
    t = fmin(fmax(t, 0), 1);
    *R = p->value[lo] + t * (p->value[hi] - p->value[lo]);
    return AVA_OK;
}

/* The nodes inside (0, h): R has a kink there, the quadrature splits. */
static size_t table_breakpoints(const void *vp, double h, double *z, size_t max)
{
    const ava_rke_table_params *p = vp;
    size_t k = 0;
    for (size_t i = 0; i < p->n; i++)
        if (p->z[i] > 0 && p->z[i] < h) {
            if (k < max) z[k] = p->z[i];
            k++;
        }
    return k;
}

static int table_describe(const void *vp, char *buf, size_t size)
{
    const ava_rke_table_params *p = vp;
    if (p->n < 1 || !p->z || !p->value)
        return snprintf(buf, size, "tabulated random kinetic energy with no points");
    return snprintf(buf, size,
                    "tabulated random kinetic energy, piecewise linear through %zu points "
                    "from z = %g m (R = %g J/m^3) to z = %g m (R = %g J/m^3)",
                    p->n, p->z[0], p->value[0], p->z[p->n - 1], p->value[p->n - 1]);
}

const ava_rke_type ava_rke_table_type = {
    "table", sizeof(ava_rke_table_params), table_check, table_prepare,
    table_value, table_breakpoints, NULL, NULL, table_describe,
};

/* ---- callback ---------------------------------------------------------- */

static int callback_check(const void *vp, ava_error *err)
{
    if (!((const ava_rke_callback_params *)vp)->fn)
        return ava_error_set(err, AVA_EINVAL, "rke fn: no function given");
    return AVA_OK;
}

static int callback_value(const void *vp, const double *cache, double z, double *R)
{
    const ava_rke_callback_params *p = vp;
    (void)cache;
    return p->fn(p->userdata, z, R) ? AVA_ECALLBACK : AVA_OK;
}

static int callback_describe(const void *vp, char *buf, size_t size)
{
    const ava_rke_callback_params *p = vp;
    return snprintf(buf, size, "random kinetic energy R(z) from a function%s%s (J/m^3)",
                    p->label ? ": " : "", p->label ? p->label : "");
}

const ava_rke_type ava_rke_callback_type = {
    "fn", sizeof(ava_rke_callback_params), callback_check, none_prepare,
    callback_value, NULL, NULL, NULL, callback_describe,
};
