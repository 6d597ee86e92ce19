/* avashear: the time-dependent column (physics.md 5), beyond the paper's
 * steady fits.  A layer of fixed depth h in simple shear:
 *
 *   rho du/dt   = dS/dz + rho g sin(phi)                      (momentum)
 *   dR/dt       = k_R d2R/dz2 + alpha S gdot - beta R         (eq. 26/28)
 *   dPhi/dt     = k_T d2T/dz2 + (1 - alpha) S gdot + beta R   (eq. 27/29)
 *
 * with Phi = rho c T the heat gained since the start [J/m^3] and T its
 * temperature rise [K]; any rheology of the engine with R taken from the
 * evolving field; u(0) = u0 or a basal Coulomb-viscous law; S(h) = 0; at
 * each boundary a prescribed flux or value for R and T.
 *
 * Numerics: velocities at the nodes z_j = j h/M, stresses, shear rates, R
 * and T at the cell centres, so every flux is conservative (second order in
 * space).  Backward Euler in time, solved for the cell stresses: the
 * inverse law gdot(S) of every rheology is single-valued and monotone even
 * where the law itself is set-valued (a Coulomb or Bingham yield), so the
 * implicit step is a strictly monotone tridiagonal system solved by a
 * damped Newton method, and rigid zones are exactly rigid: a layer stops in
 * finite time and stays stopped, with no regularisation.  R and heat follow
 * in the same step from the new S gdot (linear implicit solves).  Steps
 * adapt to a local error estimate of the velocity. */
#ifndef AVASHEAR_COLUMN_H
#define AVASHEAR_COLUMN_H

#include "avashear/profile.h"

typedef struct ava_column_params {
    ava_slope slope;
    ava_rheology rheology;       /* its q must be the thinning of R: the
                                    law's own production_decay is used */
    double alpha;                /* [-] in [0, 1): share of S gdot into R */
    double beta;                 /* [1/s] >= 0: decay of R */
    double diffusivity;          /* k_R [m^2/s] >= 0 */
    double conductivity;         /* k_T [W/(m K)] >= 0; default 0 */
    double heat_capacity;        /* c [J/(kg K)] > 0; default 2100 (ice) */
    ava_bc rke_base, rke_top;    /* R: flux into the layer [W/m^2] or value [J/m^3] */
    ava_bc heat_base, heat_top;  /* heat: flux into the layer [W/m^2] or T rise [K] */
    int basal_law;               /* 0: u(0) = slip; 1: Coulomb-viscous slip law
                                    S(0) = basal_friction N(0) + basal_viscosity u(0) */
    double slip;                 /* u0 [m/s] (basal_law 0) */
    double basal_friction;       /* mu_b [-] >= 0 (basal_law 1) */
    double basal_viscosity;      /* k_b [Pa s/m] > 0 (basal_law 1) */
    size_t cells;                /* M >= 4; default 200 */
    double duration;             /* [s] > 0 */
    double output_every;         /* [s] > 0: sample and snapshot interval */
    double tolerance;            /* local error per step relative to the
                                    velocity scale; default 1e-4 */
    double max_step;             /* [s] > 0; default output_every */
    size_t max_steps;            /* default 10^7 */
    const double *initial_u;     /* M+1 node velocities [m/s], or NULL: rest */
    const double *initial_rke;   /* M cell values [J/m^3], or NULL: R = 0 */
    int policy;                  /* ava_policy for m' > m; default CLIP */
    volatile const int *interrupt;  /* non-zero: stop and keep what is done (polled
                                     * between steps and in every Newton iteration;
                                     * a step in progress is dropped) */
    /* optional progress report, called after every sample; a non-zero
     * return stops the run as an interrupt would (AVA_EINTR, samples kept) */
    int (*progress)(void *userdata, double t, double duration);
    void *progress_userdata;
} ava_column_params;

ava_column_params ava_column_defaults(void);
int ava_column_check(const ava_column_params *p, ava_error *err);

/* Heights of the grid: nodes (M+1, velocities) and cell centres (M). */
void ava_column_nodes(const ava_column_params *p, double *z);
void ava_column_centres(const ava_column_params *p, double *z);

/* One sample of the time series; energies per unit area [J/m^2], rates
 * [W/m^2] integrated in time since t = 0. */
typedef struct ava_column_sample {
    double time;               /* [s] */
    double mean_velocity;      /* U_m [m/s] */
    double surface_velocity;   /* u(h) [m/s] */
    double basal_velocity;     /* u(0) [m/s] */
    double mean_rke;           /* R_m [J/m^3] */
    double plug_thickness;     /* rigid layer below the surface [m] */
    double penetration_depth;  /* z0 [m] with R_m/R(0) = (z0/h)(1 - exp(-h/z0)) (eq. 51); inf if R does not fall */
    double kinetic;            /* K = int rho u^2/2 dz */
    double random;             /* int R dz */
    double heat;               /* int Phi dz */
    double gravity_work;       /* int_0^t int rho g sin(phi) u dz dt */
    double basal_work;         /* int_0^t S(0) u(0) dt: work done against the base */
    double rke_inflow;         /* int_0^t (R flux in at base + top) dt; outflow negative */
    double rke_top_outflow;    /* int_0^t R flux out through z = h dt (powder-cloud link) */
    double heat_inflow;        /* int_0^t heat flux in dt */
    double residual;           /* eq. 19: K + R + Phi - (K0 + R0 + Phi0)
                                  - (gravity_work - basal_work + inflows) */
} ava_column_sample;

typedef struct ava_column_run {
    size_t nodes, cells;
    double *z_nodes, *z_centres;          /* [m] */
    size_t samples, capacity;             /* time series length, allocated */
    ava_column_sample *series;
    double *u;                            /* samples x nodes [m/s] */
    double *rke;                          /* samples x cells [J/m^3] */
    double *shear_rate;                   /* samples x cells [1/s] */
    double *stress;                       /* samples x cells [Pa] */
    double *temperature;                  /* samples x cells [K] rise */
    size_t steps, rejected;               /* accepted and rejected time steps */
    size_t newton_iterations;
    double stopped_at;                    /* [s] time from which u = 0 everywhere, or NaN */
    int status;                           /* AVA_OK, or AVA_EINTR if stopped */
} ava_column_run;

/* Allocates a run for the given parameters (checked); NULL on failure. */
ava_column_run *ava_column_alloc(const ava_column_params *p, ava_error *err);
void ava_column_free(ava_column_run *run);

/* Runs the column.  On AVA_EINTR (interrupted) the run holds every sample
 * up to the interruption, which is also a sample.
 *
 * Resolution: each step's Newton iteration resolves velocities to
 * 1e-11 max(1e-3 m/s, max |u|), so a flow creeping slower than about
 * 1e-12 m/s (a layer of micrometres, say) has shear rates, and hence a
 * dissipation S gdot and a residual of eq. 19, resolved only to about
 * rho g sin(phi) h x 1e-14 m/s per second of flow. */
int ava_column_run_solve(const ava_column_params *p, ava_column_run *run, ava_error *err);

#endif
