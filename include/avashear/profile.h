/* avashear: steady simple-shear velocity profiles u(z) and their diagnostics.
 *
 * Geometry (physics.md 1): z is bed-normal, 0 <= z <= h, z = 0 the running
 * surface.  Steady momentum balance (eq. 48) gives
 *   S(z) = rho g sin(phi) (h - z),  N(z) = rho g cos(phi) (h - z),
 * and u(z) = u0 + integral_0^z gdot(S, N, R) dz'.  The integral is computed
 * by adaptive composite Gauss-Lobatto quadrature, split at every kink or
 * jump of gdot (plug boundaries, table nodes), so its accuracy does not
 * depend on the number of output points. */
#ifndef AVASHEAR_PROFILE_H
#define AVASHEAR_PROFILE_H

#include "avashear/rheology.h"
#include "avashear/rke.h"

typedef struct ava_slope {
    double angle;    /* phi [deg], in (0, 90) */
    double height;   /* h [m], > 0 */
    double density;  /* rho [kg/m^3], > 0; default 350 (paper) */
    double gravity;  /* g [m/s^2], > 0; default 9.81 */
} ava_slope;

ava_slope ava_slope_defaults(void);
int ava_slope_check(const ava_slope *s, ava_error *err);

typedef struct ava_problem {
    ava_slope slope;
    ava_rheology rheology;
    ava_rke rke;               /* type NULL means no R */
    double slip;               /* u0 [m/s], finite; default 0 */
    size_t points;             /* output points, >= 2 */
    const double *heights;     /* optional output heights [m]: `points` values,
                                  strictly increasing from 0 to h; NULL means
                                  uniform, z_i = h i/(points-1) */
    int policy;                /* ava_policy; default CLIP */
    double tolerance;          /* relative quadrature tolerance; default 1e-8 */
    volatile const int *interrupt; /* optional: non-zero stops with AVA_EINTR */
} ava_problem;

/* A problem with defaults: slope defaults, no R, 201 points, CLIP,
 * tolerance 1e-8 (mean velocities then agree with closed forms to about
 * 1e-11; see docs/c-api.md). */
ava_problem ava_problem_defaults(void);
int ava_problem_check(const ava_problem *pb, ava_error *err);

/* A computed profile.  Arrays have `points` entries at the output heights. */
typedef struct ava_profile {
    size_t points;             /* number of entries in the arrays */
    size_t capacity;           /* allocated entries */
    double *z;                 /* height [m] */
    double *u;                 /* velocity [m/s] */
    double *shear_rate;        /* gdot [1/s] */
    double *rke;               /* R [J/m^3] */
    double *stress;            /* S [Pa] */
    double *normal_stress;     /* N [Pa] */
    double *mprime;            /* m' [Pa s^n] (eq. 36) */
    unsigned char *state;      /* ava_state */

    double mean_velocity;      /* U_m = (1/h) int u dz [m/s] (eq. 50) */
    double surface_velocity;   /* u(h) [m/s] */
    double mean_rke;           /* R_m = (1/h) int R dz [J/m^3] (eq. 51) */
    double basal_shear_rate;   /* gdot(0) [1/s] */
    double plug_thickness;     /* extent of gdot = 0 below z = h [m] */
    double dissipation;        /* int S gdot dz [W/m^2] */
    double dissipation_viscous;/* int Phi_v dz [W/m^2] (eq. 33) */
    double dissipation_yield;  /* int Phi_n dz [W/m^2] (eq. 34) */
    double dissipation_random; /* int Phi_r dz [W/m^2] (eq. 35) */
    double gravity_work;       /* int rho g sin(phi) u dz [W/m^2] */
    double basal_work;         /* S(0) u0 [W/m^2] */
    double surface_factor;     /* u(h) / U_m [-] */
    double shear_factor;       /* gdot(0) h / U_m [-] */
    double momentum_factor;    /* int u^2 dz / (h U_m^2) [-] (Boussinesq) */
    double overthin_thickness; /* extent where m' > m (ALLOW only) [m] */
    double overthin_from;      /* lowest such height [m] (NaN if none) */
    double overthin_to;        /* highest such height [m] (NaN if none) */
    double rke_top_outflow;    /* flux of R out through z = h [W/m^2] (diffusive) */
    int branch;                /* which branch of a self-consistent R */
    size_t evaluations;        /* local inversions used by the quadrature */
    size_t panels;             /* accepted quadrature panels */
    size_t unresolved;         /* panels that hit the depth limit */
} ava_profile;

/* Allocates a profile for up to `capacity` points (>= 2); NULL on failure. */
ava_profile *ava_profile_alloc(size_t capacity);
/* Frees a profile; NULL is allowed. */
void ava_profile_free(ava_profile *p);

/* Solves the steady profile (branch 0 of a self-consistent R). `out` must
 * have capacity >= pb->points.  On failure `out` is left with points = 0. */
int ava_solve(const ava_problem *pb, ava_profile *out, ava_error *err);

/* Self-consistent R assumptions can have several solutions (physics.md 3.5):
 * their number (1 for prescribed R) and one of them. */
int ava_branch_count(const ava_problem *pb, int *count, ava_error *err);
int ava_solve_branch(const ava_problem *pb, int branch, ava_profile *out,
                     ava_error *err);

/* Velocity at height z by interpolation of a solved profile [m/s]; cubic
 * Hermite with the stored shear rates.  z must be in [0, h]. */
int ava_profile_at(const ava_profile *p, double z, double *u, ava_error *err);

/* The slope angle [deg] in (0, 90) whose steady profile has the given mean
 * velocity [m/s] (the rest of the problem fixed).  Bracketed root find
 * (GSL Brent) to `angle_tolerance` [deg] (<= 0: 1e-10).  `work` is a profile
 * of capacity >= pb->points; it holds the final profile on success. */
int ava_calibrate_angle(const ava_problem *pb, double mean_velocity,
                        double angle_tolerance, double *angle,
                        ava_profile *work, ava_error *err);

#endif
