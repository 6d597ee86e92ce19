/* avashear engine: status texts, the error record and value checks. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "internal.h"

const char *ava_strerror(int status)
{
    switch (status) {
#define AVA_STATUS_CASE(name, code, text) case code: return text;
        AVA_STATUS_LIST(AVA_STATUS_CASE)
#undef AVA_STATUS_CASE
    }
    return "unknown status";
}

const char *ava_version(void) { return AVA_VERSION; }

int ava_error_set(ava_error *err, int status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        err->status = status;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return status;
}

void ava_error_clear(ava_error *err)
{
    if (err) {
        err->status = AVA_OK;
        err->message[0] = '\0';
    }
}

/* The unit goes after the value, as a person would write it. */
#define sp ava__sp

/* %g prints NaN as "-nan" or "nan" depending on its sign bit; say NaN. */
static double shown(double v) { return isnan(v) ? NAN : v; }

int ava__check_finite(const char *who, const char *name, double v,
                      const char *unit, ava_error *err)
{
    if (isfinite(v)) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL, "%s: %s = %g%s%s is not a finite number",
                         who, name, shown(v), sp(unit), unit);
}

int ava__check_positive(const char *who, const char *name, double v,
                        const char *unit, ava_error *err)
{
    if (isfinite(v) && v > 0) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL,
                         "%s: %s = %g%s%s is outside (0, inf)%s%s", who, name,
                         shown(v), sp(unit), unit, sp(unit), unit);
}

int ava__check_nonnegative(const char *who, const char *name, double v,
                           const char *unit, ava_error *err)
{
    if (isfinite(v) && v >= 0) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL,
                         "%s: %s = %g%s%s is outside [0, inf)%s%s", who, name,
                         shown(v), sp(unit), unit, sp(unit), unit);
}

int ava__check_span(const char *who, const char *name, double v, const char *unit,
                    ava_error *err)
{
    if (v >= 1e-12 && v <= 1e12) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL, "%s: %s = %g%s%s is outside [1e-12, 1e+12]%s%s",
                         who, name, shown(v), sp(unit), unit, sp(unit), unit);
}

int ava__check_rke(const char *who, const char *name, double v, ava_error *err)
{
    int st = ava__check_nonnegative(who, name, v, "J/m^3", err);
    return st ? st : ava__check_range_closed(who, name, v, 0, 1e12, "J/m^3", err);
}

int ava__check_span0(const char *who, const char *name, double v, const char *unit,
                     ava_error *err)
{
    if (v == 0 || (v >= 1e-12 && v <= 1e12)) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL, "%s: %s = %g%s%s is outside 0 or [1e-12, 1e+12]%s%s",
                         who, name, shown(v), sp(unit), unit, sp(unit), unit);
}

int ava__check_range_closed(const char *who, const char *name, double v,
                            double lo, double hi, const char *unit,
                            ava_error *err)
{
    if (isfinite(v) && v >= lo && v <= hi) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL, "%s: %s = %g%s%s is outside [%g, %g]%s%s",
                         who, name, shown(v), sp(unit), unit, lo, hi, sp(unit), unit);
}

int ava__check_range_open(const char *who, const char *name, double v,
                          double lo, double hi, const char *unit,
                          ava_error *err)
{
    if (isfinite(v) && v > lo && v < hi) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL, "%s: %s = %g%s%s is outside (%g, %g)%s%s",
                         who, name, shown(v), sp(unit), unit, lo, hi, sp(unit), unit);
}

int ava__check_range_half(const char *who, const char *name, double v,
                          double lo, double hi, const char *unit,
                          ava_error *err)
{
    if (isfinite(v) && v >= lo && v < hi) return AVA_OK;
    return ava_error_set(err, AVA_EINVAL, "%s: %s = %g%s%s is outside [%g, %g)%s%s",
                         who, name, shown(v), sp(unit), unit, lo, hi, sp(unit), unit);
}
