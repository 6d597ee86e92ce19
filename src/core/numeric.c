/* avashear engine: safeguarded bracketing root finder (Brent-Dekker). */
#include <float.h>
#include "internal.h"

/* Returns AVA_OK with *root within xtol (plus 4 eps |root|) of a sign
 * change of f, AVA_ENOCONV after 200 iterations, or the status f failed
 * with.  Follows Brent (1973), ch. 4: keep b as the best iterate and
 * [b, c] as a bracket; accept an interpolated step only when it falls well
 * inside the bracket and shrinks faster than bisection would. */
int ava__brent(ava__fn f, void *ctx, double lo, double hi, double flo,
               double fhi, double xtol, double *root)
{
    double a = lo, b = hi, c = lo, fa = flo, fb = fhi, fc = flo;
    double d = b - a, e = d;

    if (fa == 0) { *root = a; return AVA_OK; }
    if (fb == 0) { *root = b; return AVA_OK; }
    if ((fa > 0) == (fb > 0)) return AVA_ENOROOT;

    for (int it = 0; it < 200; it++) {
        if ((fb > 0) == (fc > 0)) { /* keep the sign change in [b, c] */
            c = a; fc = fa; d = e = b - a;
        }
        if (fabs(fc) < fabs(fb)) {  /* b is the best guess so far */
            a = b; b = c; c = a;
            fa = fb; fb = fc; fc = fa;
        }
        double tol = 2 * DBL_EPSILON * fabs(b) + 0.5 * xtol;
        double m = 0.5 * (c - b);
        if (fabs(m) <= tol || fb == 0) { *root = b; return AVA_OK; }

        if (fabs(e) >= tol && fabs(fa) > fabs(fb)) {
            double s = fb / fa, p, q;
            if (a == c) {           /* secant */
                p = 2 * m * s;
                q = 1 - s;
            } else {                /* inverse quadratic interpolation */
                double r = fb / fc, t = fa / fc;
                p = s * (2 * m * t * (t - r) - (b - a) * (r - 1));
                q = (t - 1) * (r - 1) * (s - 1);
            }
            if (p > 0) q = -q; else p = -p;
            if (2 * p < fmin(3 * m * q - fabs(tol * q), fabs(e * q))) {
                e = d; d = p / q;
            } else {
                d = m; e = m;
            }
        } else {
            d = m; e = m;
        }
        a = b; fa = fb;
        b += fabs(d) > tol ? d : (m > 0 ? tol : -tol);
        int st = f(ctx, b, &fb);
        if (st) return st;
    }
    *root = b;
    return AVA_ENOCONV;
}
