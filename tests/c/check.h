/* check.h: a tiny assertion helper for the C tests (counts failures, prints
 * file:line with the numbers, check_summary() gives main's exit code). */
#ifndef AVA_TEST_CHECK_H
#define AVA_TEST_CHECK_H

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "avashear/status.h"

/* One test program is one translation unit, so file-scope counters are
 * shared by every check in it. */
static int check_failures_;
static int check_count_;

static inline void check_fail_head_(const char *file, int line)
{
    check_failures_++;
    printf("FAIL %s:%d: ", file, line);
}

/* |got - want| <= rtol |want|; a NaN or infinite `got` always fails. */
static inline int check_rel_(double got, double want, double rtol,
                             const char *gexpr, const char *file, int line)
{
    double err = fabs(got - want);
    double scale = fabs(want);
    check_count_++;
    if (isfinite(got) && err <= rtol * scale)
        return 1;
    check_fail_head_(file, line);
    printf("%s = %.17g, want %.17g, relative error %.3g > %.3g\n", gexpr, got,
           want, scale > 0 ? err / scale : err, rtol);
    return 0;
}

/* |got - want| <= atol. */
static inline int check_abs_(double got, double want, double atol,
                             const char *gexpr, const char *file, int line)
{
    double err = fabs(got - want);
    check_count_++;
    if (isfinite(got) && err <= atol)
        return 1;
    check_fail_head_(file, line);
    printf("%s = %.17g, want %.17g, absolute error %.3g > %.3g\n", gexpr, got,
           want, err, atol);
    return 0;
}

static inline int check_true_(int ok, const char *expr, const char *file,
                              int line)
{
    check_count_++;
    if (ok)
        return 1;
    check_fail_head_(file, line);
    printf("%s is false\n", expr);
    return 0;
}

static inline int check_int_(long got, long want, const char *gexpr,
                             const char *file, int line)
{
    check_count_++;
    if (got == want)
        return 1;
    check_fail_head_(file, line);
    printf("%s = %ld, want %ld\n", gexpr, got, want);
    return 0;
}

/* Status codes are compared by value and shown by their generic text; the
 * engine's detail message (err may be NULL) helps to see why. */
static inline int check_status_(int got, int want, const ava_error *err,
                                const char *gexpr, const char *file, int line)
{
    check_count_++;
    if (got == want)
        return 1;
    check_fail_head_(file, line);
    printf("%s = %d (%s), want %d (%s)%s%s\n", gexpr, got, ava_strerror(got),
           want, ava_strerror(want), err ? "; message: " : "",
           err ? err->message : "");
    return 0;
}

/* Case-insensitive substring: "NaN", "nan" and "NAN" are the same value. */
static inline int check_contains_ci_(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    if (!hay)
        return 0;
    for (; *hay; hay++) {
        size_t i = 0;
        while (i < n && hay[i] &&
               tolower((unsigned char)hay[i]) ==
                   tolower((unsigned char)needle[i]))
            i++;
        if (i == n)
            return 1;
    }
    return n == 0;
}

static inline int check_msg_contains_(const char *msg, const char *needle,
                                      const char *file, int line)
{
    check_count_++;
    if (check_contains_ci_(msg, needle))
        return 1;
    check_fail_head_(file, line);
    printf("message \"%s\" does not contain \"%s\"\n", msg ? msg : "(null)",
           needle);
    return 0;
}

/* Prints the tally and returns the exit status for main. */
static inline int check_summary(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count_, check_failures_);
    return check_failures_ ? 1 : 0;
}

#define CHECK(cond) check_true_(!!(cond), #cond, __FILE__, __LINE__)
#define CHECK_REL(got, want, rtol) \
    check_rel_((got), (want), (rtol), #got, __FILE__, __LINE__)
#define CHECK_ABS(got, want, atol) \
    check_abs_((got), (want), (atol), #got, __FILE__, __LINE__)
#define CHECK_INT(got, want) \
    check_int_((long)(got), (long)(want), #got, __FILE__, __LINE__)
#define CHECK_STATUS(got, want, err) \
    check_status_((got), (want), (err), #got, __FILE__, __LINE__)
#define CHECK_MSG_CONTAINS(msg, needle) \
    check_msg_contains_((msg), (needle), __FILE__, __LINE__)

#endif
