/* fuzz_input.h: turns the fuzzer's bytes into numbers, choices and counts.
 *
 * Every harness reads its input front to back through one fz_reader; past
 * the end every read returns 0, so any byte string, even the empty one, is
 * a valid input.  The encoding is fixed (the seed corpus and
 * tests/fuzz/gen_seeds.py depend on it):
 *
 *   fz_u8, fz_u16        1 and 2 bytes (little endian)
 *   fz_below(n)          1 byte, modulo n
 *   fz_real(lo, hi)      1 selector byte b, then
 *                          b <  224: 2 bytes, lo + (hi - lo) * u16/65535
 *                          b >= 224: a special value SPECIALS[b - 224];
 *                          b == 255: 8 more bytes, a raw IEEE double
 *   fz_real_d(lo, hi, d) as fz_real, but b < 32 gives the default d
 *                        (and 32 <= b < 224 the range)
 *   fz_log(lo, hi)       as fz_real with the range on a log scale (lo > 0)
 *   fz_log_d(lo, hi, d)  log scale with a default
 *
 * so that most inputs are physically plausible and every special value
 * (NaN, infinities, zeros of both signs, subnormals, huge, negative) is
 * one byte away from any of them. */
#ifndef AVA_FUZZ_INPUT_H
#define AVA_FUZZ_INPUT_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct fz_reader {
    const uint8_t *data;
    size_t size, pos;
} fz_reader;

static inline uint8_t fz_u8(fz_reader *r)
{
    return r->pos < r->size ? r->data[r->pos++] : 0;
}

static inline unsigned fz_u16(fz_reader *r)
{
    unsigned lo = fz_u8(r);
    return lo | (unsigned)fz_u8(r) << 8;
}

static inline int fz_below(fz_reader *r, int n)
{
    return (int)(fz_u8(r) % (unsigned)n);
}

#define FZ_NSPECIAL 32
#define FZ_SPECIAL_FROM 224

/* Set when the input drew a finite non-zero magnitude >= 1e12 or <= 1e-12
 * (only special values can be that large or small; the ranges are tame):
 * products of such values overflow or underflow.  The harness resets it
 * for every input. */
static int fz_extreme_seen;

static inline double fz_mark(double v)
{
    if (isfinite(v) && v != 0 && (fabs(v) >= 1e12 || fabs(v) <= 1e-12)) fz_extreme_seen = 1;
    return v;
}

static inline double fz_special(fz_reader *r, int k)
{
    static const double table[FZ_NSPECIAL - 1] = {
        NAN, -NAN, INFINITY, -INFINITY, 0.0, -0.0, -1.0, 1.0,
        1e300, -1e300, 1e-300, 4.9406564584124654e-324 /* smallest subnormal */,
        DBL_MAX, -DBL_MAX, DBL_MIN, 1e12, -1e12, 1e-12, -1e-12, 90.0,
        180.0, -90.0, 0.5, 2.0, 1e6, 1e-6, 9007199254740993.0 /* 2^53 + 1 */,
        1e154, 1e-154, 1.0 + DBL_EPSILON, 1.0 - DBL_EPSILON / 2,
    };
    if (k < FZ_NSPECIAL - 1) return fz_mark(table[k]);
    /* the last selector: a raw double, any bit pattern (signalling NaNs too) */
    uint64_t bits = 0;
    for (int i = 0; i < 8; i++) bits |= (uint64_t)fz_u8(r) << (8 * i);
    double v;
    memcpy(&v, &bits, sizeof v);
    return fz_mark(v);
}

static inline double fz_unit(fz_reader *r)
{
    return (double)fz_u16(r) / 65535.0;
}

static inline double fz_real(fz_reader *r, double lo, double hi)
{
    int b = fz_u8(r);
    if (b >= FZ_SPECIAL_FROM) return fz_special(r, b - FZ_SPECIAL_FROM);
    return lo + (hi - lo) * fz_unit(r);
}

static inline double fz_real_d(fz_reader *r, double lo, double hi, double dflt)
{
    int b = fz_u8(r);
    if (b >= FZ_SPECIAL_FROM) return fz_special(r, b - FZ_SPECIAL_FROM);
    if (b < 32) return dflt;
    return lo + (hi - lo) * fz_unit(r);
}

static inline double fz_log(fz_reader *r, double lo, double hi)
{
    int b = fz_u8(r);
    if (b >= FZ_SPECIAL_FROM) return fz_special(r, b - FZ_SPECIAL_FROM);
    return lo * pow(hi / lo, fz_unit(r));
}

static inline double fz_log_d(fz_reader *r, double lo, double hi, double dflt)
{
    int b = fz_u8(r);
    if (b >= FZ_SPECIAL_FROM) return fz_special(r, b - FZ_SPECIAL_FROM);
    if (b < 32) return dflt;
    return lo * pow(hi / lo, fz_unit(r));
}

#endif
