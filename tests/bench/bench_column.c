/* bench_column: the time-dependent column (ava_column_run_solve), timed.
 *
 *   bench_column [flow=bb|bb_b0|cv] cells=M[,M...] duration=T[,T...]
 *                [repeat=K] [tol=E] [output_every=S]
 *
 * The flows, all on 27 deg with h = 2.4 m (Table 1's first row), m = 200
 * Pa s, a = 0, n = 1, insulated for R and heat, no slip, from rest, R = 0:
 *   bb     the Buser-Bartelt law b = 0.2554 with alpha = 0.3, beta = 0.7 1/s
 *          (q = beta/(1 - alpha) = 1 1/s) and k_R = 0.01 m^2/s;
 *   bb_b0  the same without friction (b = 0): production, decay, diffusion
 *          and thinning of R, no yield stress;
 *   cv     the same law without R (alpha = beta = 0): Coulomb-viscous, with
 *          its yield stress b N.
 * For every (cells, duration) pair prints one JSON object: wall seconds of
 * each repeat, the step counts and the final U_m, which bench.py compares
 * with a converged reference run; a failed run prints its status and
 * message instead. */
#include "bench_common.h"

static size_t parse_list(const char *s, double *v, size_t max)
{
    size_t n = 0;
    while (*s && n < max) {
        char *end;
        v[n++] = strtod(s, &end);
        s = *end == ',' ? end + 1 : end;
        if (end == s && *s) break;
    }
    return n;
}

int main(int argc, char **argv)
{
    double cells[16] = { 200 }, durations[16] = { 10 }, tol = NAN, every = 0.1;
    size_t nc = 1, nd = 1;
    int repeat = 1;
    const char *flow = "bb";
    for (int i = 1; i < argc; i++) {
        if (!strncmp(argv[i], "flow=", 5)) flow = argv[i] + 5;
        else if (!strncmp(argv[i], "cells=", 6)) nc = parse_list(argv[i] + 6, cells, 16);
        else if (!strncmp(argv[i], "duration=", 9)) nd = parse_list(argv[i] + 9, durations, 16);
        else if (!strncmp(argv[i], "repeat=", 7)) repeat = atoi(argv[i] + 7);
        else if (!strncmp(argv[i], "tol=", 4)) tol = atof(argv[i] + 4);
        else if (!strncmp(argv[i], "output_every=", 13)) every = atof(argv[i] + 13);
        else { fprintf(stderr, "bench_column: unknown option %s\n", argv[i]); return 2; }
    }
    if (repeat < 1 || repeat > 50) repeat = 1;

    ava_norem_params law = ava_buser_bartelt_defaults();
    double alpha = 0.3, beta = 0.7;
    if (!strcmp(flow, "bb_b0")) law.friction = 0;
    else if (!strcmp(flow, "cv")) alpha = beta = 0;
    else if (strcmp(flow, "bb")) { fprintf(stderr, "bench_column: unknown flow %s\n", flow); return 2; }
    law.production_decay = NAN;
    law.alpha = alpha;
    law.beta = beta;
    for (size_t c = 0; c < nc; c++)
        for (size_t d = 0; d < nd; d++) {
            ava_column_params p = ava_column_defaults();
            ava_error err;
            p.slope.angle = 27;
            p.slope.height = 2.4;
            p.slope.density = PAPER_RHO;
            p.slope.gravity = PAPER_G;
            p.rheology = (ava_rheology){ &ava_norem_type, &law };
            p.alpha = alpha;
            p.beta = beta;
            p.diffusivity = alpha > 0 ? 0.01 : 0;
            p.cells = (size_t)cells[c];
            p.duration = durations[d];
            p.output_every = every;
            if (!isnan(tol)) p.tolerance = tol;
            double t[50];
            ava_column_run *run = NULL;
            int failed = 0;
            for (int r = 0; r < repeat && !failed; r++) {
                ava_column_free(run);
                if (!(run = ava_column_alloc(&p, &err))) { fprintf(stderr, "%s\n", err.message); return 1; }
                double t0 = bench_now();
                int st = ava_column_run_solve(&p, run, &err);
                t[r] = bench_now() - t0;
                if (st) {
                    printf("{\"mode\": \"column\", \"flow\": \"%s\", \"cells\": %zu, \"duration\": %g, "
                           "\"status\": %d, \"message\": \"%s\", \"seconds\": [%.9g]}\n",
                           flow, p.cells, p.duration, st, err.message, t[r]);
                    fflush(stdout);
                    failed = 1;
                }
            }
            if (failed) { ava_column_free(run); continue; }
            const ava_column_sample *last = &run->series[run->samples - 1];
            printf("{\"mode\": \"column\", \"flow\": \"%s\", \"status\": 0, \"cells\": %zu, \"duration\": %g, "
                   "\"tolerance\": %g, \"output_every\": %g, \"seconds\": [", flow, p.cells, p.duration,
                   p.tolerance, every);
            for (int r = 0; r < repeat; r++) printf("%s%.9g", r ? ", " : "", t[r]);
            printf("], \"steps\": %zu, \"rejected\": %zu, \"newton_iterations\": %zu, "
                   "\"samples\": %zu, \"time\": %.17g, \"mean_velocity\": %.17g, \"mean_rke\": %.17g, "
                   "\"residual\": %.6g}\n",
                   run->steps, run->rejected, run->newton_iterations, run->samples, last->time,
                   last->mean_velocity, last->mean_rke, last->residual);
            fflush(stdout);
            ava_column_free(run);
        }
    return 0;
}
