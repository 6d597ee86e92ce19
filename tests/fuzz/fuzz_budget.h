/* fuzz_budget.h: the CPU budget of one fuzz input, shared by the harnesses.
 *
 * fz_arm_budget(ms) arms a one-shot ITIMER_VIRTUAL (the process's own CPU
 * time) that raises SIGVTALRM after ms milliseconds; fz_arm_budget(0)
 * disarms it.  Each harness installs its own handler, which raises the
 * interrupt flag the code under test polls. */
#ifndef AVA_FUZZ_BUDGET_H
#define AVA_FUZZ_BUDGET_H

#include <string.h>
#include <sys/time.h>

static inline void fz_arm_budget(long ms)
{
    struct itimerval t;
    memset(&t, 0, sizeof t);
    t.it_value.tv_sec = ms / 1000;
    t.it_value.tv_usec = (ms % 1000) * 1000;
    setitimer(ITIMER_VIRTUAL, &t, NULL);
}

#endif
