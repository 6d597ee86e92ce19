/* avashear engine: the slope angle that gives a wanted mean velocity. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include "internal.h"

#define LO_ANGLE 1e-6         /* deg: the ends of the open interval (0, 90) */
#define HI_ANGLE (90 - 1e-6)

typedef struct cal_ctx {
    ava_problem pb;
    ava_profile *work;
    double target;
    int status;               /* first failure inside the GSL callback */
    ava_error *err;
} cal_ctx;

/* U_m(angle); AVA_ENOSTEADY (no steady flow, e.g. mu(I) past mu_2) is
 * reported to the caller, which keeps the bracket below it. */
static int mean_at(cal_ctx *c, double angle, double *mean)
{
    c->pb.slope.angle = angle;
    int st = ava_solve(&c->pb, c->work, c->err);
    if (!st) *mean = c->work->mean_velocity;
    return st;
}

static double gsl_objective(double angle, void *vctx)
{
    cal_ctx *c = vctx;
    double mean = 0;
    if (c->status) return GSL_NAN;
    int st = mean_at(c, angle, &mean);
    if (st) { c->status = st; return GSL_NAN; }
    return mean - c->target;
}

int ava_calibrate_angle(const ava_problem *pb, double mean_velocity,
                        double angle_tolerance, double *angle,
                        ava_profile *work, ava_error *err)
{
    cal_ctx c;
    double lo = LO_ANGLE, hi = HI_ANGLE, mlo, mhi;
    int st;

    ava_error_clear(err);
    if ((st = ava__check_finite("calibrate_angle", "mean_velocity", mean_velocity, "m/s", err)))
        return st;
    if (!work) return ava_error_set(err, AVA_EINVAL, "calibrate_angle: no work profile given");
    if (angle_tolerance <= 0) angle_tolerance = 1e-10;
    c.pb = *pb;
    c.work = work;
    c.target = mean_velocity;
    c.status = AVA_OK;
    c.err = err;

    /* Check the rest of the problem once, at a harmless angle. */
    c.pb.slope.angle = 45;
    if ((st = ava_problem_check(&c.pb, err))) return st;

    if ((st = mean_at(&c, lo, &mlo))) return st;
    st = mean_at(&c, hi, &mhi);
    if (st == AVA_ENOSTEADY) {
        /* Steady flow ends at some angle: find it by bisection and keep
         * the bracket below it. */
        double ok = lo, bad = hi;
        for (int i = 0; i < 60 && bad - ok > 1e-12; i++) {
            double m = 0.5 * (ok + bad), um;
            int s2 = mean_at(&c, m, &um);
            if (s2 == AVA_OK) { ok = m; mhi = um; }
            else if (s2 == AVA_ENOSTEADY) bad = m;
            else return s2;
        }
        hi = ok;
        if ((st = mean_at(&c, hi, &mhi))) return st;
    } else if (st) {
        return st;
    }
    if (!(mlo < mean_velocity && mhi > mean_velocity))
        return ava_error_set(err, AVA_ENOROOT,
                             "calibrate_angle: no slope angle in (0, 90) deg gives mean_velocity = %g m/s: "
                             "U_m ranges from %g m/s at %g deg to %g m/s at %g deg",
                             mean_velocity, mlo, lo, mhi, hi);

    gsl_error_handler_t *old = gsl_set_error_handler_off();
    gsl_function F = { gsl_objective, &c };
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s) {
        gsl_set_error_handler(old);
        return ava_error_set(err, AVA_ENOMEM, "calibrate_angle: out of memory");
    }
    int gst = gsl_root_fsolver_set(s, &F, lo, hi), it = 0;
    double x = 0.5 * (lo + hi);
    while (gst == GSL_SUCCESS && it++ < 200) {
        gst = gsl_root_fsolver_iterate(s);
        if (gst != GSL_SUCCESS) break;
        x = gsl_root_fsolver_root(s);
        gst = gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s),
                                     angle_tolerance, 0);
        if (gst == GSL_SUCCESS) break;
        if (gst == GSL_CONTINUE) gst = GSL_SUCCESS;
    }
    gsl_root_fsolver_free(s);
    gsl_set_error_handler(old);

    if (c.status) return c.status;
    if (gst != GSL_SUCCESS || it > 200)
        return ava_error_set(err, AVA_ENOCONV,
                             "calibrate_angle: Brent iteration stopped (%s) after %d steps near %g deg",
                             gst != GSL_SUCCESS ? gsl_strerror(gst) : "too many steps", it, x);
    /* Brent also converges onto a jump of U_m(angle), e.g. where the local
     * balance switches from jammed to a finite R at the yield angle. */
    if ((st = mean_at(&c, x, &mlo))) return st;   /* leaves the profile in work */
    double slope_step = 1e-6 * fmax(fabs(mean_velocity), 1e-3);
    if (fabs(mlo - mean_velocity) > slope_step) {
        double below = 0, above = 0;
        mean_at(&c, fmax(lo, x - 1e3 * angle_tolerance), &below);
        mean_at(&c, fmin(hi, x + 1e3 * angle_tolerance), &above);
        mean_at(&c, x, &mlo);
        return ava_error_set(err, AVA_ENOROOT,
                             "calibrate_angle: no slope angle gives mean_velocity = %g m/s: U_m jumps "
                             "from %g m/s to %g m/s at %.10g deg", mean_velocity, below, above, x);
    }
    *angle = x;
    return AVA_OK;
}
