/*
 * test_band.c -- the banded LU (saw/band.h) against LAPACK's dgbtrf/dgbtrs on random
 * banded matrices of the aeroelastic tangent's shape and others, with and without
 * pivoting, and on exactly singular ones.
 */
#include <criterion/criterion.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "saw/band.h"

/* xorshift64*: a reproducible stream of uniforms in (-1, 1). */
static double unif(unsigned long long *s)
{
    *s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) * 0x1p-52 - 1.0;
}

/* A random n x n band matrix with kl, ku, diagonal dominance d (0: none, pivots needed). */
static void random_band(int n, int kl, int ku, double d, unsigned long long seed, double *ab,
                        int ldab)
{
    memset(ab, 0, sizeof(double) * (size_t)ldab * (size_t)n);
    for (int j = 0; j < n; j++)
        for (int i = j - ku < 0 ? 0 : j - ku; i <= j + kl && i < n; i++)
            ab[(kl + ku + i - j) + j * ldab] = unif(&seed) + (i == j ? d : 0.0);
}

static void compare(int n, int kl, int ku, double d, unsigned long long seed)
{
    const int ldab = 2 * kl + ku + 1, nrhs = 3;
    double *a = malloc(sizeof(double) * ldab * n), *b = malloc(sizeof(double) * ldab * n);
    double *x = malloc(sizeof(double) * n * nrhs), *y = malloc(sizeof(double) * n * nrhs);
    int *ip = malloc(sizeof(int) * n);
    lapack_int *jp = malloc(sizeof(lapack_int) * n);
    random_band(n, kl, ku, d, seed, a, ldab);
    memcpy(b, a, sizeof(double) * ldab * n);
    for (int i = 0; i < n * nrhs; i++)
        x[i] = y[i] = sin(1.0 + i);
    int info = saw_band_factor(n, kl, ku, a, ldab, ip);
    lapack_int linfo = LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, n, n, kl, ku, b, ldab, jp);
    cr_assert_eq(info, (int)linfo, "n %d kl %d ku %d: info %d vs LAPACK %d", n, kl, ku, info,
                 (int)linfo);
    for (int j = 0; j < n; j++)
        cr_assert_eq(ip[j] + 1, (int)jp[j], "pivot of column %d", j);
    double amax = 0, emax = 0;
    for (int k = 0; k < ldab * n; k++) {
        amax = fmax(amax, fabs(b[k]));
        emax = fmax(emax, fabs(a[k] - b[k]));
    }
    cr_expect_leq(emax, 1e-13 * amax, "factors differ by %g (max %g)", emax, amax);
    saw_band_solve(n, kl, ku, nrhs, a, ldab, ip, x, n);
    LAPACKE_dgbtrs_work(LAPACK_COL_MAJOR, 'N', n, kl, ku, nrhs, b, ldab, jp, y, n);
    double xmax = 0, dmax = 0;
    for (int i = 0; i < n * nrhs; i++) {
        xmax = fmax(xmax, fabs(y[i]));
        dmax = fmax(dmax, fabs(x[i] - y[i]));
    }
    cr_expect_leq(dmax, 1e-12 * xmax, "solutions differ by %g (max %g)", dmax, xmax);
    free(a), free(b), free(x), free(y), free(ip), free(jp);
}

Test(band, matches_lapack_on_the_tangent_shape_with_and_without_pivoting)
{
    for (unsigned long long s = 1; s <= 40; s++) {
        compare(45, 5, 5, 0.0, s);  /* pivots in most columns */
        compare(45, 5, 5, 20.0, s); /* diagonally dominant: no interchange */
    }
}

Test(band, matches_lapack_on_other_shapes)
{
    static const int shape[][3] = {{1, 0, 0},  {2, 1, 1},  {7, 2, 3}, {12, 4, 1},
                                   {30, 1, 6}, {90, 5, 5}, {6, 5, 5}};
    for (size_t k = 0; k < sizeof shape / sizeof shape[0]; k++)
        for (unsigned long long s = 1; s <= 10; s++)
            compare(shape[k][0], shape[k][1], shape[k][2], 0.0, 100 * k + s);
}

/* A zero column from the third on: U(2, 2) = 0 is reported as 3 (LAPACK's info). */
Test(band, exact_singularity_reported_like_lapack)
{
    const int n = 10, kl = 2, ku = 2, ldab = 2 * kl + ku + 1;
    double ab[7 * 10];
    random_band(n, kl, ku, 5.0, 7, ab, ldab);
    for (int i = 0; i < n; i++)
        if (abs(i - 2) <= kl)
            ab[(kl + ku + i - 2) + 2 * ldab] = 0.0;
    int ip[10];
    cr_expect_eq(saw_band_factor(n, kl, ku, ab, ldab, ip), 3);
}

/* The tangent's shape with U(20, 20) = 0 exactly, as LAPACK finds it: (a) column 20 zero
 * in the band (its updates are all skipped), (b) no subdiagonal in columns 0 .. 19 and column
 * 20 zero from the diagonal down, so column 19's update of it is made and leaves zeros
 * there; zeros above the diagonal skip other updates. The columns after the zero pivot are
 * not taken from an update of the singular column. The factors must match LAPACK's to
 * rounding, with the same pivots and info. */
Test(band, tangent_shape_with_a_zero_pivot_and_skipped_updates)
{
    enum { n = 45, kl = 5, ku = 5, ldab = 2 * kl + ku + 1 };
    for (unsigned long long s = 1; s <= 20; s++)
        for (int shape = 0; shape < 2; shape++) {
            double a[ldab * n], b[ldab * n];
            int ip[n];
            lapack_int jp[n];
            random_band(n, kl, ku, shape || s % 2 == 0 ? 20.0 : 0.0, 500 + s, a, ldab);
            for (int i = shape ? 20 : 20 - ku; i <= 20 + kl; i++)
                a[(kl + ku + i - 20) + 20 * ldab] = 0.0;
            for (int j = 0; shape && j < 20; j++)
                for (int i = j + 1; i <= j + kl; i++)
                    a[(kl + ku + i - j) + j * ldab] = 0.0;
            for (int j = 1; !shape && j < n; j += 3) /* A(j - 1, j) = 0 */
                a[(kl + ku - 1) + j * ldab] = 0.0;
            memcpy(b, a, sizeof a);
            int info = saw_band_factor(n, kl, ku, a, ldab, ip);
            lapack_int linfo = LAPACKE_dgbtrf_work(LAPACK_COL_MAJOR, n, n, kl, ku, b, ldab, jp);
            cr_assert_eq(info, (int)linfo, "seed %llu: info %d vs LAPACK %d", s, info, (int)linfo);
            cr_assert_gt(info, 0);
            for (int j = 0; j < n; j++)
                cr_assert_eq(ip[j] + 1, (int)jp[j], "seed %llu: pivot of column %d", s, j);
            double amax = 0, emax = 0;
            for (int k = 0; k < ldab * n; k++) {
                amax = fmax(amax, fabs(b[k]));
                emax = fmax(emax, fabs(a[k] - b[k]));
            }
            cr_expect_leq(emax, 1e-13 * amax, "seed %llu shape %d: factors differ by %g (max %g)",
                          s, shape, emax, amax);
        }
}
