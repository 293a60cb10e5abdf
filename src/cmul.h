/* The complex product of dva's small kernels (internal). */
#ifndef DVA_CMUL_H
#define DVA_CMUL_H

#include <complex.h>
#include <math.h>

/* glibc's <complex.h> defines CMPLX only for GCC (>= 4.7); clang has the
 * same builtin. */
#ifndef CMPLX
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

/* a b without Annex G's care for infinities: GCC's inline product tests
 * for NaN and may call __muldc3, a branch on every product of a small
 * kernel whose operands are finite. The same four products and two sums,
 * so the same rounding. */
static inline double complex cmul(double complex a, double complex b)
{
    return CMPLX(creal(a) * creal(b) - cimag(a) * cimag(b),
                 creal(a) * cimag(b) + cimag(a) * creal(b));
}

/* |z|^2 without hypot's care for overflow (the kernels' magnitudes are
 * compared, not taken, or their square root is). */
static inline double cabs2(double complex z)
{
    return creal(z) * creal(z) + cimag(z) * cimag(z);
}

/* |z| and 1 / z without the care of hypot and of C's complex division
 * (Annex G): the modal quantities of the time domain and of the modes
 * are far from overflow, and these sit in their inner loops. */
static inline double zabs(double complex z)
{
    return sqrt(cabs2(z));
}

static inline double complex zinv(double complex z)
{
    return conj(z) / cabs2(z);
}

/* fmax inline (glibc's is a call): the larger, a NaN losing to a number. */
static inline double max2(double a, double b)
{
    return a > b || b != b ? a : b;
}

#endif
