/* avashear: least-squares fits of steady profiles to measured u(z).
 *
 * The paper's Table 1 comes from such fits of the friction b and the
 * production/decay ratio q = beta/(1-alpha).  Here any subset of the
 * parameters below can be freed.  Method: Levenberg-Marquardt from GSL
 * (gsl_multifit_nlinear, trust region with geodesic-free LM steps), the
 * model being the steady solver at the data heights.  The Jacobian comes
 * from the sensitivities du/dp integrated in the solve's own quadrature:
 * the derivative of the local shear rate at every node (a difference of
 * the law at that height, not of the whole solve), and at a change of
 * state that moves with p, the jump of gdot times the move; du/du0 = 1.
 * Where that does not apply (an R assumption solved with the flow, the
 * balance or diffusive one; a node whose state changes under the move
 * both ways; an unresolved panel) the Jacobian is the central difference
 * of whole solves.  Bounds are handled by a change of variable:
 *   [lo, hi]:  x = lo + (hi - lo) / (1 + exp(-t))
 *   [lo, inf): x = lo + exp(t)        (-inf, hi]: x = hi - exp(t)
 * and standard errors are mapped back with dx/dt (delta method). */
#ifndef AVASHEAR_FIT_H
#define AVASHEAR_FIT_H

#include "avashear/profile.h"

typedef enum ava_fit_param {
    AVA_FIT_FRICTION = 0,         /* b [-] (Norem family) */
    AVA_FIT_PRODUCTION_DECAY,     /* q = beta/(1-alpha) [1/s] (Norem family) */
    AVA_FIT_VISCOSITY,            /* m [Pa s^n] (Norem family) */
    AVA_FIT_COHESION,             /* a [Pa] (Norem family) */
    AVA_FIT_RKE_LEVEL,            /* R0 or R_m [J/m^3], whichever the
                                     exponential assumption was given */
    AVA_FIT_RKE_DEPTH,            /* z0 [m] (exponential R) */
    AVA_FIT_SLIP,                 /* u0 [m/s] */
    AVA_FIT_ANGLE,                /* phi [deg] */
    AVA_FIT_NPARAMS
} ava_fit_param;

/* "friction", "production_decay", "viscosity", "cohesion", "rke_level",
 * "rke_depth", "slip", "angle"; NULL outside the range. */
const char *ava_fit_param_name(int which);
/* Unit of a parameter, e.g. "1/s" ("" for none). */
const char *ava_fit_param_unit(int which);
/* The index of a name, or -1. */
int ava_fit_param_lookup(const char *name);

/* Measured profile: n heights [m] in [0, h], velocities [m/s] and, when
 * not NULL, their standard deviations [m/s] (> 0). */
typedef struct ava_data {
    size_t n;
    const double *z;
    const double *u;
    const double *sigma;
} ava_data;

typedef struct ava_fit_options {
    int nfree;                          /* 1 .. AVA_FIT_NPARAMS */
    int free[AVA_FIT_NPARAMS];          /* ava_fit_param, no repeats */
    double start[AVA_FIT_NPARAMS];      /* per parameter; NaN: the problem's value */
    double lower[AVA_FIT_NPARAMS];      /* -INFINITY or NaN: unbounded */
    double upper[AVA_FIT_NPARAMS];      /* +INFINITY or NaN: unbounded */
    size_t max_iterations;              /* default 200 */
    double xtol, gtol, ftol;            /* GSL driver tolerances */
    int finite_differences;             /* non-zero: every Jacobian by central
                                           differences of whole solves (for
                                           checks); default 0 */
} ava_fit_options;

ava_fit_options ava_fit_options_defaults(void);

#define AVA_FIT_WARNING_SIZE 256

typedef struct ava_fit_result {
    int nfree;
    int free[AVA_FIT_NPARAMS];
    double values[AVA_FIT_NPARAMS];          /* fitted, indexed like free[] */
    double errors[AVA_FIT_NPARAMS];          /* standard errors */
    double covariance[AVA_FIT_NPARAMS][AVA_FIT_NPARAMS];
    double correlation[AVA_FIT_NPARAMS][AVA_FIT_NPARAMS];
    double chi2;                /* sum of squared (weighted) residuals */
    double reduced_chi2;        /* chi2 / (n - nfree) */
    double r_squared;           /* coefficient of determination
                                   1 - sum (u_i - f_i)^2 / sum (u_i - mean u)^2,
                                   unweighted, as the paper's goodness of fit */
    size_t iterations;
    size_t evaluations;         /* profile solves */
    size_t jacobians;           /* Jacobians evaluated */
    size_t sensitivity_jacobians; /* of which from the sensitivities; the
                                     others by finite differences */
    double rcond;               /* reciprocal condition number of the Jacobian */
    int converged;              /* non-zero when the driver met a tolerance */
    int identifiable;           /* zero when the Jacobian is rank-deficient */
    char warning[AVA_FIT_WARNING_SIZE];   /* rank deficiency or a correlation
                                             above 0.99, naming the
                                             parameters; "" when neither */
    char message[AVA_FIT_WARNING_SIZE];   /* how the iteration ended */
} ava_fit_result;

/* Fits the free parameters of pb to data.  On AVA_OK every field of res is
 * set; residuals (n entries, data minus model [m/s]) and fitted (the model
 * at the data heights [m/s]) are filled when not NULL.  Non-convergence is
 * AVA_ENOCONV with res holding the last iterate and res->message saying
 * why; bad data or options are AVA_EINVAL naming the entry. */
int ava_fit(const ava_problem *pb, const ava_data *data, const ava_fit_options *opt,
            ava_fit_result *res, double *residuals, double *fitted, ava_error *err);

#endif
