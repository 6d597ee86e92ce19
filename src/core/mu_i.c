/* avashear engine: the mu(I) dense granular rheology.
 *
 *   S = mu(I) N,  mu(I) = mu_s + (mu_2 - mu_s) / (I0/I + 1),
 *   I = gdot d / sqrt(N / rho_p)
 * (GDR MiDi 2004; Jop, Forterre & Pouliquen 2006).  R does not enter. */
#include <stdio.h>
#include <string.h>
#include "internal.h"

#define WHO "mu_i"

/* Glass beads of Jop, Forterre & Pouliquen (2006): mu_s = tan 20.9 deg,
 * mu_2 = tan 32.76 deg, I0 = 0.279, d = 0.5 mm, rho_p = 2450 kg/m^3. */
ava_mu_i_params ava_mu_i_defaults(void)
{
    ava_mu_i_params p = { 0.38, 0.64, 0.279, 0.5e-3, 2450 };
    return p;
}

static int mu_i_check(const void *vp, ava_error *err)
{
    const ava_mu_i_params *p = vp;
    int st;
    if ((st = ava__check_nonnegative(WHO, "mu_s", p->mu_s, "", err)) ||
        (st = ava__check_finite(WHO, "mu_2", p->mu_2, "", err)) ||
        (st = ava__check_positive(WHO, "i0", p->i0, "", err)) ||
        (st = ava__check_positive(WHO, "grain_diameter", p->grain_diameter, "m", err)) ||
        (st = ava__check_positive(WHO, "particle_density", p->particle_density, "kg/m^3", err)) ||
        (st = ava__check_range_closed(WHO, "mu_s", p->mu_s, 0, 1e12, "", err)) ||
        (st = ava__check_range_closed(WHO, "mu_2", p->mu_2, -1e12, 1e12, "", err)) ||
        (st = ava__check_span(WHO, "i0", p->i0, "", err)) ||
        (st = ava__check_span(WHO, "grain_diameter", p->grain_diameter, "m", err)) ||
        (st = ava__check_span(WHO, "particle_density", p->particle_density, "kg/m^3", err)))
        return st;
    if (!(p->mu_2 > p->mu_s))
        return ava_error_set(err, AVA_EINVAL, WHO ": mu_2 = %g must exceed mu_s = %g",
                             p->mu_2, p->mu_s);
    return AVA_OK;
}

static int mu_i_stress(const void *vp, double gdot, double N, double R, double *S)
{
    const ava_mu_i_params *p = vp;
    (void)R;
    if (N <= 0) { *S = 0; return AVA_OK; }
    double I = gdot * p->grain_diameter / sqrt(N / p->particle_density);
    *S = (p->mu_s + (p->mu_2 - p->mu_s) * I / (p->i0 + I)) * N;
    return AVA_OK;
}

/* Inverse in closed form: mu = S/N fixes I = I0 (mu - mu_s)/(mu_2 - mu). */
static int mu_i_shear_rate(const void *vp, double S, double N, double R,
                           ava_policy policy, ava_local *out, ava_error *err)
{
    const ava_mu_i_params *p = vp;
    (void)R; (void)policy;
    out->shear_rate = 0;
    out->mprime = 0;
    out->state = AVA_STATE_RIGID;
    if (N <= 0) return AVA_OK;          /* free surface: no stress, no shear */
    double mu = S / N;
    if (mu <= p->mu_s) return AVA_OK;
    if (mu >= p->mu_2)
        return ava_error_set(err, AVA_ENOSTEADY,
                             WHO ": S/N = %g reaches mu_2 = %g: friction cannot balance "
                             "gravity and the layer accelerates (no steady profile)", mu, p->mu_2);
    double I = p->i0 * (mu - p->mu_s) / (p->mu_2 - mu);
    out->shear_rate = I * sqrt(N / p->particle_density) / p->grain_diameter;
    out->state = AVA_STATE_SHEARED;
    return AVA_OK;
}

static void mu_i_split(const void *vp, double S, double N, double R,
                       const ava_local *loc, ava_split *out)
{
    (void)vp; (void)N; (void)R;
    out->viscous = 0;                  /* all friction: Phi_n = S gdot */
    out->yield = S * loc->shear_rate;
    out->random = 0;
}

/* The same over the layer: Phi_n = int S gdot, linear in it. */
static int mu_i_split_linear(const void *vp, ava_split_linear *out)
{
    (void)vp;
    memset(out, 0, sizeof *out);
    out->work.yield = 1;
    return 1;
}

static int mu_i_describe(const void *vp, char *buf, size_t size)
{
    const ava_mu_i_params *p = vp;
    return snprintf(buf, size,
                    "mu(I) rheology: S = mu(I) N, mu(I) = mu_s + (mu_2 - mu_s)/(I0/I + 1), "
                    "I = gdot d/sqrt(N/rho_p), with mu_s = %g, mu_2 = %g, I0 = %g, d = %g m, "
                    "rho_p = %g kg/m^3; R is not used; S, N in Pa, gdot in 1/s",
                    p->mu_s, p->mu_2, p->i0, p->grain_diameter, p->particle_density);
}

static double mu_i_yield(const void *vp, double N, double R, ava_policy policy)
{
    (void)R; (void)policy;
    return ((const ava_mu_i_params *)vp)->mu_s * N;
}

const ava_rheology_type ava_mu_i_type = {
    "mu_i", sizeof(ava_mu_i_params), 0,
    mu_i_check, mu_i_stress, mu_i_shear_rate, NULL, mu_i_split, mu_i_describe, mu_i_yield,
    NULL, NULL, mu_i_split_linear,
};
