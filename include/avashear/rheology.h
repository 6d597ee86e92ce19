/* avashear: constitutive laws S(gdot, N, R) for simple shear, as type objects.
 *
 * Units: shear stress S and normal stress N in Pa, shear rate gdot in 1/s,
 * random kinetic energy R in J/m^3 (= Pa).  A rheology is a type object (the
 * vtable below) plus a caller-owned parameter struct; new laws are added by
 * writing one type object, the solver never switches on the law. */
#ifndef AVASHEAR_RHEOLOGY_H
#define AVASHEAR_RHEOLOGY_H

#include "avashear/status.h"

/* What to do where the R shear thinning would need m' > m (physics.md 2.2). */
typedef enum ava_policy {
    AVA_POLICY_CLIP = 0,  /* treat the material as rigid there (a plug) */
    AVA_POLICY_ALLOW = 1, /* let it flow and report where */
    AVA_POLICY_ERROR = 2  /* refuse with AVA_EMPRIME */
} ava_policy;

/* Local state of the material at one height. */
typedef enum ava_state {
    AVA_STATE_RIGID = 0,    /* gdot = 0: stress below the yield stress */
    AVA_STATE_SHEARED = 1,  /* gdot > 0 with m' <= m */
    AVA_STATE_OVERTHIN = 2  /* gdot > 0 with m' > m (only under ALLOW) */
} ava_state;

/* Result of the local inversion at one height. */
typedef struct ava_local {
    double shear_rate;  /* gdot [1/s] >= 0 */
    double mprime;      /* m' [Pa s^n], eq. 36; 0 where R = 0 or undefined */
    int state;          /* ava_state */
} ava_local;

/* Split of the local dissipation, eqs. 33-35 [W/m^3]. */
typedef struct ava_split {
    double viscous;   /* Phi_v = (1-alpha) (m gdot^n - tau_R) gdot */
    double yield;     /* Phi_n = (1-alpha) (a + b N^k) gdot */
    double random;    /* Phi_r = beta R */
} ava_split;

/* A split linear in four integrals over the layer (each [0, h] in dz):
 *   Phi = c.shear_rate int gdot + c.work int S gdot + c.normal_work int N gdot
 *         + c.rke int R,
 * with one coefficient per part (viscous, yield, random) in each member. */
typedef struct ava_split_linear {
    ava_split shear_rate;    /* coefficients of int gdot dz [Pa] */
    ava_split work;          /* of int S gdot dz [-] */
    ava_split normal_work;   /* of int N gdot dz [-] */
    ava_split rke;           /* of int R dz [1/s] */
} ava_split_linear;

/* Doubles of per-solve constants a law's prepare() may fill. */
#define AVA_RHEOLOGY_CACHE 4

typedef struct ava_rheology_type {
    const char *name;        /* short identifier, e.g. "norem" */
    size_t params_size;      /* sizeof the parameter struct */
    int uses_rke;            /* non-zero if R changes the stress */

    /* Validates the parameters; message names parameter, value, range, unit. */
    int (*check)(const void *params, ava_error *err);

    /* Forward law: S at shear rate gdot >= 0 [Pa]. */
    int (*stress)(const void *params, double gdot, double N, double R,
                  double *S);

    /* Inverse: the shear rate at which the law carries stress S. */
    int (*shear_rate)(const void *params, double S, double N, double R,
                      ava_policy policy, ava_local *out, ava_error *err);

    /* Optional. Roots R > 0 of the local production-decay balance
     * R = ratio S gdot(S, N, R), ratio = alpha/beta [s] (physics.md 3.5).
     * Stores up to two roots in increasing order and their count; R = 0
     * (jammed) is not listed.  NULL: the solver uses a generic root find. */
    int (*balance)(const void *params, double S, double N, double ratio,
                   double roots[2], int *nroots, ava_error *err);

    /* Optional. Dissipation split at one point (NULL: split not defined). */
    void (*split)(const void *params, double S, double N, double R,
                  const ava_local *loc, ava_split *out);

    /* Plain-words description with formula, numbers and units. Returns the
     * length snprintf would have written. */
    int (*describe)(const void *params, char *buf, size_t size);

    /* Optional. The largest stress S >= 0 [Pa] at which shear_rate gives
     * no motion under the policy (the yield stress; 0 if any stress moves
     * the material).  NULL: found by bisection where needed. */
    double (*yield_stress)(const void *params, double N, double R, ava_policy policy);

    /* Optional, as a pair: constants of the law that do not change within
     * a solve (for the Norem law 4 m q, and whether its closed form for
     * n = 1 applies) computed once into cache, and the inverse with them,
     * which must give exactly what shear_rate gives.  The profile solver
     * uses them at every height; NULL: it calls shear_rate. */
    void (*prepare)(const void *params, double cache[AVA_RHEOLOGY_CACHE]);
    int (*shear_rate_prepared)(const void *params, const double *cache, double S,
                               double N, double R, ava_policy policy,
                               ava_local *out, ava_error *err);

    /* Optional. For parameters where the split (eqs. 33-35) is linear in
     * the integrals of ava_split_linear: fills the coefficients and returns
     * non-zero, and the solver splits the whole layer at once.  Returns 0
     * (or NULL hook) where it is not: the solver then sums split over its
     * quadrature nodes. */
    int (*split_linear)(const void *params, ava_split_linear *out);
} ava_rheology_type;

/* A rheology: a type and a pointer to its (caller-owned) parameters. */
typedef struct ava_rheology {
    const ava_rheology_type *type;
    const void *params;
} ava_rheology;

int ava_rheology_check(const ava_rheology *r, ava_error *err);
int ava_rheology_describe(const ava_rheology *r, char *buf, size_t size);

/* ---- Norem family with random-kinetic-energy shear thinning -------------
 *   S = a + b N^k + m gdot^n - tau_R,  tau_R = 2 sqrt(m q R) gdot^((n-1)/2)
 * (eqs. 30, 32, 36, 37; for n != 1 the kit's extension, physics.md 2.1).
 * q = beta/(1-alpha) [1/s] is given directly (alpha = beta = NaN) or through
 * alpha in [0,1) and beta >= 0 (then production_decay is NaN or equal). */
typedef struct ava_norem_params {
    double cohesion;          /* a [Pa], >= 0 */
    double friction;          /* b [-], >= 0 */
    double friction_exponent; /* k [-], > 0 */
    double viscosity;         /* m [Pa s^n], > 0 */
    double exponent;          /* n [-], > 0 */
    double production_decay;  /* q = beta/(1-alpha) [1/s], >= 0 */
    double alpha;             /* fraction of shear work producing R [-] */
    double beta;              /* collisional decay rate of R [1/s] */
} ava_norem_params;

extern const ava_rheology_type ava_norem_type;

/* Presets: the parameter sets below, each documented at its definition. */
ava_norem_params ava_norem_defaults(void);          /* general, as Buser-Bartelt */
ava_norem_params ava_newtonian_defaults(void);      /* a = b = q = 0, n = 1 */
ava_norem_params ava_bingham_defaults(void);        /* a > 0, b = q = 0, n = 1 */
ava_norem_params ava_coulomb_viscous_defaults(void);/* b > 0, a = q = 0, n = 1 */
ava_norem_params ava_bagnold_defaults(void);        /* n = 2, a = b = q = 0 */
ava_norem_params ava_buser_bartelt_defaults(void);  /* the paper's law, n = 1 */

/* q = beta/(1-alpha) of a Norem parameter set [1/s] (NaN if not set). */
double ava_norem_production_decay(const ava_norem_params *p);

/* ---- mu(I) dense granular rheology (GDR MiDi 2004; Jop et al. 2006) -----
 *   S = mu(I) N,  mu(I) = mu_s + (mu_2 - mu_s) / (I0/I + 1),
 *   I = gdot d / sqrt(N / rho_p).  R does not enter. */
typedef struct ava_mu_i_params {
    double mu_s;              /* static friction coefficient [-], >= 0 */
    double mu_2;              /* limiting friction coefficient [-], > mu_s */
    double i0;                /* I0 [-], > 0 */
    double grain_diameter;    /* d [m], > 0 */
    double particle_density;  /* rho_p [kg/m^3], > 0 */
} ava_mu_i_params;

extern const ava_rheology_type ava_mu_i_type;
ava_mu_i_params ava_mu_i_defaults(void);

/* ---- A law given by a callback ------------------------------------------
 * stress(userdata, gdot, N, R, &S) returns AVA_OK or a non-zero code (the
 * callback's own failure, reported as AVA_ECALLBACK).  The law must be
 * non-decreasing in gdot; it is inverted by a safeguarded bracketing root
 * find, with gdot = 0 (rigid) where stress(0, N, R) >= S. */
typedef int (*ava_stress_fn)(void *userdata, double gdot, double N, double R,
                             double *S);

typedef struct ava_custom_params {
    ava_stress_fn stress;
    void *userdata;
    const char *label;        /* shown by describe; may be NULL */
    double shear_rate_scale;  /* first bracket guess [1/s], > 0; default 1 */
} ava_custom_params;

extern const ava_rheology_type ava_custom_type;
ava_custom_params ava_custom_defaults(void);

#endif
