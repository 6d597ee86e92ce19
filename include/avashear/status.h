/* avashear: status codes and the error record every entry point fills. */
#ifndef AVASHEAR_STATUS_H
#define AVASHEAR_STATUS_H

#include <stddef.h>

/* One list, so that codes, names and messages never drift apart. */
#define AVA_STATUS_LIST(X)                                                   \
    X(AVA_OK,        0, "success")                                           \
    X(AVA_EINVAL,    1, "invalid parameter")                                 \
    X(AVA_ENOMEM,    2, "out of memory")                                     \
    X(AVA_EMPRIME,   3, "m' > m: random kinetic energy thins beyond the viscosity") \
    X(AVA_ENOSTEADY, 4, "no steady profile exists")                          \
    X(AVA_ENOCONV,   5, "numerical method did not converge")                 \
    X(AVA_ENOROOT,   6, "no solution in the allowed range")                  \
    X(AVA_ECALLBACK, 7, "user callback failed")                              \
    X(AVA_EINTR,     8, "interrupted")

typedef enum ava_status {
#define AVA_STATUS_ENUM(name, code, text) name = code,
    AVA_STATUS_LIST(AVA_STATUS_ENUM)
#undef AVA_STATUS_ENUM
} ava_status;

/* Generic text of a status code (never NULL). */
const char *ava_strerror(int status);

/* Detail of the last failure: which parameter, which value, which range.
 * Every function that can fail takes an ava_error * (NULL is allowed and
 * means "no detail wanted") and returns the same status it stores here. */
#define AVA_MESSAGE_SIZE 320
typedef struct ava_error {
    int status;
    char message[AVA_MESSAGE_SIZE];
} ava_error;

/* Sets err (if not NULL) from a printf-style message and returns status. */
int ava_error_set(ava_error *err, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Clears err to AVA_OK with an empty message. */
void ava_error_clear(ava_error *err);

#endif
