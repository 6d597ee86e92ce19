/* bench_fit: time of a two-parameter fit (friction b, production_decay q)
 * to 50 points with ava_fit, on synthetic data made from the closed form
 * (as tests/c/test_fit.c: Table 1's six rows at 18 deg, sensors at
 * z_i = h (i + 1/2)/50, start b = 0.8 b_true + 0.02, q = 1.3 q_true).
 *
 *   bench_fit [data=FILE] [min_time=S] [differences=1]
 *
 * Prints one JSON object per row (seconds per fit, averaged over enough
 * repeated fits to last min_time/6; the fitted values; the work counters:
 * solves, Jacobians and how many of them came from the sensitivities).
 * data=FILE writes the synthetic data and the starts for bench.py's
 * curve_fit reference.  differences=1: every Jacobian by central
 * differences of whole solves (the former method), for comparison. */
#include "bench_common.h"

#define ANGLE 18.0
#define SENSORS 50

int main(int argc, char **argv)
{
    const char *data_path = NULL;
    double min_time = 0.5;
    int differences = 0;
    for (int i = 1; i < argc; i++) {
        if (!strncmp(argv[i], "data=", 5)) data_path = argv[i] + 5;
        else if (!strncmp(argv[i], "min_time=", 9)) min_time = atof(argv[i] + 9);
        else if (!strncmp(argv[i], "differences=", 12)) differences = atoi(argv[i] + 12);
        else { fprintf(stderr, "bench_fit: unknown option %s\n", argv[i]); return 2; }
    }
    vdls_row rows[8];
    int n = vdls_load(rows, 8);
    if (n != 6) { fprintf(stderr, "bench_fit: Table 1 not found (%d rows)\n", n); return 1; }
    FILE *df = data_path ? fopen(data_path, "w") : NULL;
    if (df) fprintf(df, "row,angle,height,depth,mean_rke,slip,b_true,q_true,b_start,q_start,z,u\n");

    for (int k = 0; k < n; k++) {
        const vdls_row *r = &rows[k];
        ava_norem_params law = vdls_rheology(r);
        ava_rke_exponential_params rke = vdls_rke(r);
        ava_problem pb = problem_make(ANGLE, r->height, &ava_norem_type, &law,
                                      &ava_rke_exponential_type, &rke);
        pb.slip = r->slip;
        bb_ref ref = bb_ref_make(ANGLE, PAPER_RHO, PAPER_G, r->friction, PAPER_M, r->production_decay,
                                 ref_exp_base(r->mean_rke, r->depth, r->height), r->depth, r->height,
                                 r->slip);
        double z[SENSORS], u[SENSORS];
        for (int i = 0; i < SENSORS; i++) {
            z[i] = r->height * (i + 0.5) / SENSORS;
            u[i] = bb_ref_u(&ref, z[i]);
        }
        ava_data d = { SENSORS, z, u, NULL };
        ava_fit_options o = ava_fit_options_defaults();
        o.nfree = 2;
        o.free[0] = AVA_FIT_FRICTION;
        o.free[1] = AVA_FIT_PRODUCTION_DECAY;
        o.start[AVA_FIT_FRICTION] = 0.8 * r->friction + 0.02;
        o.start[AVA_FIT_PRODUCTION_DECAY] = 1.3 * r->production_decay;
        o.finite_differences = differences;
        if (df)
            for (int i = 0; i < SENSORS; i++)
                fprintf(df, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k + 1,
                        ANGLE, r->height, r->depth, r->mean_rke, r->slip, r->friction,
                        r->production_decay, o.start[AVA_FIT_FRICTION],
                        o.start[AVA_FIT_PRODUCTION_DECAY], z[i], u[i]);

        ava_fit_result res;
        ava_error err;
        double t0 = bench_now();
        if (ava_fit(&pb, &d, &o, &res, NULL, NULL, &err)) {
            fprintf(stderr, "row %d: %s\n", k + 1, err.message);
            return 1;
        }
        double one = bench_now() - t0;
        int reps = (int)fmax(1, min_time / 6 / fmax(one, 1e-9));
        t0 = bench_now();
        for (int rep = 0; rep < reps; rep++) ava_fit(&pb, &d, &o, &res, NULL, NULL, &err);
        double t = (bench_now() - t0) / reps;
        printf("{\"mode\": \"fit\", \"row\": %d, \"avalanche\": %d, \"seconds\": %.9g, "
               "\"repeats\": %d, \"b\": %.17g, \"q\": %.17g, \"b_true\": %.17g, \"q_true\": %.17g, "
               "\"iterations\": %zu, \"solves\": %zu, \"jacobians\": %zu, "
               "\"sensitivity_jacobians\": %zu, \"points\": %d}\n",
               k + 1, r->avalanche, t, reps, res.values[0], res.values[1],
               r->friction, r->production_decay, res.iterations, res.evaluations, res.jacobians,
               res.sensitivity_jacobians, SENSORS);
        fflush(stdout);
    }
    if (df) fclose(df);
    return 0;
}
