/* test_silent.c: the engine never prints: stdout and stderr are redirected
 * to a file while it solves, fails and calibrates; the file must stay empty. */
#define _POSIX_C_SOURCE 200809L
#include <unistd.h>

#include "check.h"
#include "fixture.h"

static int failing_rke(void *ud, double z, double *R)
{
    (void)ud;
    (void)z;
    *R = 0.0;
    return 1;
}

/* Everything the engine does here happens with fds 1 and 2 captured. */
static void exercise(int *statuses, int n)
{
    ava_norem_params p = ava_buser_bartelt_defaults();
    ava_rke_exponential_params e = ava_rke_exponential_defaults();
    ava_rke_callback_params cb = {failing_rke, NULL, "fails"};
    ava_problem pb;
    ava_profile *prof = ava_profile_alloc(201);
    ava_error err;
    double angle;
    int k = 0;
    p.friction = 0.6;
    p.viscosity = PAPER_M;
    p.production_decay = 0.9;
    p.alpha = NAN;
    p.beta = NAN;
    e.base = 3000.0;
    e.mean = NAN;
    e.depth = 0.2;
    pb = problem_make(28.0, 2.0, &ava_norem_type, &p, &ava_rke_exponential_type,
                      &e);
#define RUN(expr) if (k < n) statuses[k++] = (expr)
    RUN(ava_solve(&pb, prof, &err));                 /* OK (clip) */
    pb.policy = AVA_POLICY_ERROR;
    RUN(ava_solve(&pb, prof, &err));                 /* EMPRIME */
    pb.policy = AVA_POLICY_CLIP;
    pb.slope.angle = 95.0;
    RUN(ava_solve(&pb, prof, NULL));                 /* EINVAL */
    pb.slope.angle = 28.0;
    pb.rke.type = &ava_rke_callback_type;
    pb.rke.params = &cb;
    RUN(ava_solve(&pb, prof, &err));                 /* ECALLBACK */
    pb.rke.type = &ava_rke_exponential_type;
    pb.rke.params = &e;
    RUN(ava_calibrate_angle(&pb, 1e6, 0.0, &angle, prof, &err)); /* ENOROOT */
    p.viscosity = NAN;
    RUN(ava_solve(&pb, prof, &err));                 /* EINVAL */
#undef RUN
    ava_profile_free(prof);
}

int main(void)
{
    FILE *cap = tmpfile();
    int saved_out, saved_err, statuses[6] = {-1, -1, -1, -1, -1, -1};
    long size;
    static const int want[6] = {AVA_OK, AVA_EMPRIME, AVA_EINVAL,
                                AVA_ECALLBACK, AVA_ENOROOT, AVA_EINVAL};

    if (!CHECK(cap != NULL))
        return check_summary("test_silent");
    fflush(stdout);
    fflush(stderr);
    saved_out = dup(1);
    saved_err = dup(2);
    dup2(fileno(cap), 1);
    dup2(fileno(cap), 2);

    exercise(statuses, 6);

    fflush(stdout);
    fflush(stderr);
    dup2(saved_out, 1);
    dup2(saved_err, 2);
    close(saved_out);
    close(saved_err);
    fseek(cap, 0, SEEK_END);
    size = ftell(cap);
    if (!CHECK(size == 0)) {
        char buf[512];
        size_t got;
        rewind(cap);
        got = fread(buf, 1, sizeof buf - 1, cap);
        buf[got] = '\0';
        printf("the engine printed %ld bytes:\n%s\n", size, buf);
    }
    fclose(cap);
    for (int i = 0; i < 6; i++)
        CHECK_STATUS(statuses[i], want[i], NULL);
    return check_summary("test_silent");
}
