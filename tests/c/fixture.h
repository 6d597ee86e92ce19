/* fixture.h: shared test inputs (the paper's constants, Table 1 rows read
 * from data/vdls_table1.csv) and independent reference formulas. */
#ifndef AVA_TEST_FIXTURE_H
#define AVA_TEST_FIXTURE_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avashear/avashear.h"

#define PAPER_RHO 350.0  /* flow density [kg/m^3] (paper, section 5.3) */
#define PAPER_M 200.0    /* viscosity of non-fluidized snow [Pa s] */
#define PAPER_G 9.81     /* gravity [m/s^2] */

#ifndef AVA_TEST_DATA_DIR
#define AVA_TEST_DATA_DIR "data"
#endif

/* M_PI is not part of strict C11. */
#define TEST_PI 3.14159265358979323846

static inline double deg2rad(double deg) { return deg * (TEST_PI / 180.0); }

/* One row of Table 1, in SI units (R_m converted from kJ/m^3 to J/m^3). */
typedef struct vdls_row {
    int avalanche;
    double mean_velocity;  /* measured U_m [m/s] */
    double height;         /* h [m] */
    double depth;          /* z0 [m] */
    double mean_rke;       /* R_m [J/m^3] */
    double friction;       /* b [-] */
    double production_decay; /* q [1/s] */
    double slip;           /* u0 [m/s] */
} vdls_row;

/* Reads up to max rows of the table; returns the count (0 on failure). */
static inline int vdls_load(vdls_row *rows, int max)
{
    FILE *f = fopen(AVA_TEST_DATA_DIR "/vdls_table1.csv", "r");
    char line[512];
    int n = 0, header = 1;
    if (!f) {
        printf("cannot open %s\n", AVA_TEST_DATA_DIR "/vdls_table1.csv");
        return 0;
    }
    while (n < max && fgets(line, sizeof line, f)) {
        double t0, t1, ferr, qerr, fit;
        vdls_row r;
        if (line[0] == '#' || line[0] == '\n')
            continue;
        if (header) { /* the column names */
            header = 0;
            continue;
        }
        if (sscanf(line, "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf",
                   &r.avalanche, &t0, &t1, &r.mean_velocity, &r.height,
                   &r.depth, &r.mean_rke, &r.friction, &ferr,
                   &r.production_decay, &qerr, &fit, &r.slip) != 13)
            continue;
        r.mean_rke *= 1000.0; /* kJ/m^3 -> J/m^3 */
        rows[n++] = r;
    }
    fclose(f);
    return n;
}

/* The paper's law (n = 1, a = 0, k = 1) for a table row. */
static inline ava_norem_params vdls_rheology(const vdls_row *r)
{
    ava_norem_params p = ava_buser_bartelt_defaults();
    p.cohesion = 0.0;
    p.friction = r->friction;
    p.friction_exponent = 1.0;
    p.viscosity = PAPER_M;
    p.exponent = 1.0;
    p.production_decay = r->production_decay;
    p.alpha = NAN;
    p.beta = NAN;
    return p;
}

static inline ava_rke_exponential_params vdls_rke(const vdls_row *r)
{
    ava_rke_exponential_params e = ava_rke_exponential_defaults();
    e.base = NAN;
    e.mean = r->mean_rke;
    e.depth = r->depth;
    return e;
}

/* R0 from the mean (eq. 51), written with expm1 so that h/z0 large or
 * small both keep full precision. */
static inline double ref_exp_base(double mean, double z0, double h)
{
    return mean * h / (z0 * -expm1(-h / z0));
}

/* Closed form for n = 1 with R = R0 exp(-z/z0) where D >= 0 everywhere
 * (tan(phi) >= b): gdot = C (h - z)/m + 2 sqrt(q R0/m) exp(-z/(2 z0)),
 * C = rho g (sin - b cos).  Integrating once:
 *   u(z) = u0 + (C/m)(h z - z^2/2) + 4 z0 s (1 - exp(-z/(2 z0))),
 * s = sqrt(q R0/m); integrating again over [0, h] and dividing by h:
 *   U_m = u0 + C h^2/(3 m) + 4 z0 s (1 - (2 z0/h)(1 - exp(-h/(2 z0)))). */
typedef struct bb_ref {
    double C, s, z0, h, u0, m;
} bb_ref;

static inline bb_ref bb_ref_make(double angle_deg, double rho, double g,
                                 double b, double m, double q, double R0,
                                 double z0, double h, double u0)
{
    bb_ref r;
    double phi = deg2rad(angle_deg);
    r.C = rho * g * (sin(phi) - b * cos(phi));
    r.s = sqrt(q * R0 / m);
    r.z0 = z0;
    r.h = h;
    r.u0 = u0;
    r.m = m;
    return r;
}

static inline double bb_ref_u(const bb_ref *r, double z)
{
    return r->u0 + r->C / r->m * (r->h * z - 0.5 * z * z) +
           4.0 * r->z0 * r->s * -expm1(-z / (2.0 * r->z0));
}

static inline double bb_ref_gdot(const bb_ref *r, double z)
{
    return r->C * (r->h - z) / r->m + 2.0 * r->s * exp(-z / (2.0 * r->z0));
}

static inline double bb_ref_mean(const bb_ref *r)
{
    double w = 2.0 * r->z0 / r->h;
    return r->u0 + r->C * r->h * r->h / (3.0 * r->m) +
           4.0 * r->z0 * r->s * (1.0 - w * -expm1(-r->h / (2.0 * r->z0)));
}

/* Composite 5-point Gauss-Legendre quadrature of f over [a, b] on `panels`
 * equal panels: the tests' own second method, independent of the engine's
 * adaptive Gauss-Lobatto rule. */
static inline double gl5(double (*f)(double, void *), void *ctx, double a,
                         double b, int panels)
{
    static const double x[5] = {0.0, 0.5384693101056831, -0.5384693101056831,
                                0.9061798459386640, -0.9061798459386640};
    static const double w[5] = {0.5688888888888889, 0.4786286704993665,
                                0.4786286704993665, 0.2369268850561891,
                                0.2369268850561891};
    double hp = (b - a) / panels, sum = 0.0;
    for (int i = 0; i < panels; i++) {
        double c = a + (i + 0.5) * hp;
        for (int k = 0; k < 5; k++)
            sum += w[k] * f(c + 0.5 * hp * x[k], ctx);
    }
    return 0.5 * hp * sum;
}

/* A problem on the paper's constants with the given rheology and R. */
static inline ava_problem problem_make(double angle_deg, double h,
                                       const ava_rheology_type *rt,
                                       const void *rp,
                                       const ava_rke_type *kt, const void *kp)
{
    ava_problem pb = ava_problem_defaults();
    pb.slope.angle = angle_deg;
    pb.slope.height = h;
    pb.slope.density = PAPER_RHO;
    pb.slope.gravity = PAPER_G;
    pb.rheology.type = rt;
    pb.rheology.params = rp;
    pb.rke.type = kt;
    pb.rke.params = kp;
    return pb;
}

#endif
