/*
 * band.c -- banded LU with partial pivoting (see saw/band.h): LAPACK's dgbtf2 and dgbtrs
 * (Anderson et al., LAPACK Users' Guide, 3rd ed., 1999, section 5.3.2) written out.
 */
#include "saw/band.h"

#include <assert.h>
#if defined(__SSE2__)
#include <emmintrin.h> /* SSE2: the x86-64 baseline */
#endif
#include <math.h>
#include <stddef.h>

#define AB(i, j) ab[(size_t)(kv + (i) - (j)) + (size_t)(j) * (size_t)ldab]

/* One column's update of the column k to its right with five multipliers (kl = 5 away from
 * the last columns, the tangent's case), in SSE2 registers: c = &A(j, j + k), p the pivot's
 * offset, l12, l34, l5 the multipliers. The operations on each element and their order are
 * the generic loop's (interchange, then the update, skipped when the row-j entry is zero),
 * so the factors are the same bits. Returns whether it updated; if so, the updated rows
 * j + 1 .. j + 5 are also left in *o12, *o34 and *o5 (for the next column, see below). */
#if defined(__SSE2__)
static inline int update_column5(double *c, int p, __m128d l12, __m128d l34, double l5,
                                 __m128d *o12, __m128d *o34, double *o5)
{
    double u = c[0];
    if (p) {
        u = c[p];
        c[p] = c[0];
        c[0] = u;
    }
    if (u == 0.0)
        return 0;
    const __m128d vu = _mm_set1_pd(u);
    *o12 = _mm_sub_pd(_mm_loadu_pd(c + 1), _mm_mul_pd(l12, vu));
    *o34 = _mm_sub_pd(_mm_loadu_pd(c + 3), _mm_mul_pd(l34, vu));
    *o5 = c[5] - l5 * u;
    _mm_storeu_pd(c + 1, *o12);
    _mm_storeu_pd(c + 3, *o34);
    c[5] = *o5;
    return 1;
}
#endif

int saw_band_factor(int n, int kl, int ku, double *ab, int ldab, int *ipiv)
{
    const int kv = kl + ku;
    int info = 0, ju = 0;
#if defined(__SSE2__)
    /* the previous column's update of this one, rows j + 1 .. j + 5, when carry */
    int carry = 0;
    __m128d c12 = _mm_setzero_pd(), c34 = _mm_setzero_pd();
    double c5 = 0.0;
#endif
    /* the storage dgbtrf expects: kl rows of fill-in above the kl + ku + 1 of the band */
    assert(n >= 0 && kl >= 0 && ku >= 0 && ldab >= 2 * kl + ku + 1 && ab && ipiv);
    /* The fill-in rows of the first columns start out zero (dgbtf2's set-up). */
    for (int j = ku + 1; j < kv && j < n; j++)
        for (int r = kv - j; r < kl; r++)
            ab[(size_t)r + (size_t)j * (size_t)ldab] = 0.0;
    for (int j = 0; j < n; j++) {
        if (j + kv < n) { /* fill-in rows of the column entering the band */
            double *f = ab + (size_t)(j + kv) * (size_t)ldab;
#if defined(__SSE2__)
            /* (as stores, not the call to memset the loop becomes: that call would make
             * the column carried in registers below be saved and reloaded around it) */
            if (kl == 5) {
                _mm_storeu_pd(f, _mm_setzero_pd());
                _mm_storeu_pd(f + 2, _mm_setzero_pd());
                f[4] = 0.0;
            } else
#endif
                for (int r = 0; r < kl; r++)
                    f[r] = 0.0;
        }
        const int km = kl < n - 1 - j ? kl : n - 1 - j;
#if defined(__SSE2__)
        if (km == 5) {
            /* Five multipliers, in SSE2 registers. The column's rows j .. j + 4 were the
             * last thing the previous column's update wrote; when that update was made
             * here, they are taken from its registers (carry) rather than reloaded: the
             * reload waited on those stores, and its pairs straddle them, which the
             * store-to-load forwarding does not serve. Row j + 5 the previous column did
             * not reach. Pivot search, interchange, scaling and updates are the generic
             * loop's, element by element and in the same order: the same bits. */
            double *a = &AB(j, j);
            double x0;
            __m128d x12, x34;
            if (carry) {
                x0 = _mm_cvtsd_f64(c12);
                x12 = _mm_shuffle_pd(c12, c34, 1);
                x34 = _mm_shuffle_pd(c34, _mm_set_sd(c5), 1);
            } else {
                x0 = a[0];
                x12 = _mm_loadu_pd(a + 1);
                x34 = _mm_loadu_pd(a + 3);
            }
            carry = 0;
            const double x5 = a[5];
            const double x1 = _mm_cvtsd_f64(x12), x2 = _mm_cvtsd_f64(_mm_unpackhi_pd(x12, x12));
            const double x3 = _mm_cvtsd_f64(x34), x4 = _mm_cvtsd_f64(_mm_unpackhi_pd(x34, x34));
            int p = 0;
            double amax = fabs(x0), pv = x0;
#define PIVOT_CANDIDATE(k, x)                                                                      \
    if (fabs(x) > amax)                                                                            \
    amax = fabs(x), p = k, pv = x
            PIVOT_CANDIDATE(1, x1);
            PIVOT_CANDIDATE(2, x2);
            PIVOT_CANDIDATE(3, x3);
            PIVOT_CANDIDATE(4, x4);
            PIVOT_CANDIDATE(5, x5);
#undef PIVOT_CANDIDATE
            ipiv[j] = j + p;
            if (pv == 0.0) {
                if (!info)
                    info = j + 1;
                continue;
            }
            const int last = j + ku + p < n - 1 ? j + ku + p : n - 1;
            if (last > ju)
                ju = last;
            __m128d m12 = x12, m34 = x34;
            double m5 = x5;
            if (p) {
                a[p] = x0;
                a[0] = pv;
                const __m128d v0 = _mm_set_sd(x0);
                if (p == 1)
                    m12 = _mm_move_sd(x12, v0);
                else if (p == 2)
                    m12 = _mm_shuffle_pd(x12, v0, 0);
                else if (p == 3)
                    m34 = _mm_move_sd(x34, v0);
                else if (p == 4)
                    m34 = _mm_shuffle_pd(x34, v0, 0);
                else
                    m5 = x0;
            }
            const double r = 1.0 / pv;
            const __m128d vr = _mm_set1_pd(r);
            const __m128d l12 = _mm_mul_pd(m12, vr);
            const __m128d l34 = _mm_mul_pd(m34, vr);
            const double l5 = m5 * r;
            _mm_storeu_pd(a + 1, l12);
            _mm_storeu_pd(a + 3, l34);
            a[5] = l5;
            const int cs = ldab - 1, nc = ju - j;
            double *c = a;
            if (nc >= 1) {
                c += cs;
                carry = update_column5(c, p, l12, l34, l5, &c12, &c34, &c5);
            }
            for (int k = 2; k <= nc; k++) {
                __m128d o12, o34;
                double o5;
                c += cs;
                update_column5(c, p, l12, l34, l5, &o12, &o34, &o5);
            }
            continue;
        }
        carry = 0;
#endif
        int p = 0;
        double amax = fabs(AB(j, j));
        for (int k = 1; k <= km; k++)
            if (fabs(AB(j + k, j)) > amax)
                amax = fabs(AB(j + k, j)), p = k;
        ipiv[j] = j + p;
        if (AB(j + p, j) == 0.0) {
            if (!info)
                info = j + 1;
            continue;
        }
        const int last = j + ku + p < n - 1 ? j + ku + p : n - 1;
        if (last > ju)
            ju = last;
        if (p)
            for (int c = j; c <= ju; c++) {
                double t = AB(j + p, c);
                AB(j + p, c) = AB(j, c);
                AB(j, c) = t;
            }
        if (km > 0) {
            const double r = 1.0 / AB(j, j);
            for (int k = 1; k <= km; k++)
                AB(j + k, j) *= r;
            for (int c = j + 1; c <= ju; c++) {
                const double u = AB(j, c);
                if (u != 0.0)
                    for (int k = 1; k <= km; k++)
                        AB(j + k, c) -= AB(j + k, j) * u;
            }
        }
    }
    return info;
}

/* x[0..len) -= a[0..len) t, each element on its own (no sums reordered: the same values as
 * the scalar loop), two at a time where SSE2 is there. */
static inline void sub_scaled(double *x, const double *a, double t, int len)
{
    int k = 0;
#if defined(__SSE2__)
    const __m128d vt = _mm_set1_pd(t);
    for (; k + 2 <= len; k += 2)
        _mm_storeu_pd(x + k, _mm_sub_pd(_mm_loadu_pd(x + k), _mm_mul_pd(_mm_loadu_pd(a + k), vt)));
#endif
    for (; k < len; k++)
        x[k] -= a[k] * t;
}

/* The right-hand sides are taken together column by column of the factors: their updates
 * and divisions are independent, so they overlap in the pipeline rather than waiting on
 * one another (the division's latency dominated one right-hand side at a time). The
 * operations on each right-hand side, and their order, are dgbtrs' and dtbsv's. */
/* (aligned: where it landed after the factor, its loops ran 15 % slower in the several
 * right-hand sides' case, from placement alone) */
__attribute__((aligned(64))) void saw_band_solve(int n, int kl, int ku, int nrhs, const double *ab,
                                                 int ldab, const int *ipiv, double *b, int ldb)
{
    const int kv = kl + ku;
    assert(n >= 0 && kl >= 0 && ku >= 0 && nrhs >= 0 && ldab >= 2 * kl + ku + 1 && ldb >= n);
    if (nrhs == 1 && n > 1) {
        /* One right-hand side (a Newton step): as below, but the element that the next
         * column's interchange brings to row j + 1 gets this column's update in a register,
         * so that the chain from one column's x[j] to the next does not also wait for a
         * store to be forwarded to a load (~2 ns a link here). Same operations, same values. */
        double *x = b;
        if (ipiv[0] != 0) {
            const double t = x[ipiv[0]];
            x[ipiv[0]] = x[0];
            x[0] = t;
        }
        double xj = x[0];
        for (int j = 0; j < n - 1; j++) {
            const int lm = kl < n - 1 - j ? kl : n - 1 - j;
            const double *m = &AB(j + 1, j);
            const int jn = j + 1, more = jn < n - 1;
            const int ln = more ? ipiv[jn] : jn;
            double xn = more ? x[ln] : 0.0;
            if (xj != 0.0) {
                if (more && ln - jn < lm)
                    xn -= m[ln - jn] * xj;
                for (int k = 0; k < lm; k++)
                    x[j + 1 + k] -= m[k] * xj;
            }
            if (more) {
                if (ln != jn) {
                    x[ln] = x[jn];
                    x[jn] = xn;
                }
                xj = xn;
            }
        }
    } else {
        /* L: the row interchanges and multipliers in the order they were made */
        for (int j = 0; j < n - 1; j++) {
            const int lm = kl < n - 1 - j ? kl : n - 1 - j;
            const int l = ipiv[j];
            const double *m = &AB(j + 1, j);
            for (int q = 0; q < nrhs; q++) {
                double *x = b + (size_t)q * (size_t)ldb;
                if (l != j) {
                    double t = x[l];
                    x[l] = x[j];
                    x[j] = t;
                }
                const double xj = x[j];
                if (xj != 0.0)
                    sub_scaled(x + j + 1, m, xj, lm);
            }
        }
    }
    /* U, upper triangular with kl + ku superdiagonals (dtbsv) */
    if (nrhs == 1 && n > 0) {
        /* One right-hand side (a Newton step): the chain runs x[j] -> x[j] / d -> the update
         * of x[j - 1] -> its division. Through memory each link also paid a store-to-load
         * forwarding (~2 ns here); x[j - 1]'s last update is made in a register instead.
         * The other rows' updates, and every value, are those of the loop below. */
        double *x = b;
        double xj = x[n - 1];
        for (int j = n - 1; j >= 0; j--) {
            const int i0 = j - kv > 0 ? j - kv : 0;
            double xnext = j > 0 ? x[j - 1] : 0.0;
            if (xj != 0.0) {
                xj /= AB(j, j);
                x[j] = xj;
                if (j - 1 >= i0)
                    xnext -= xj * AB(j - 1, j);
                for (int i = j - 2; i >= i0; i--)
                    x[i] -= xj * AB(i, j);
            }
            if (j > 0)
                x[j - 1] = xnext;
            xj = xnext;
        }
        return;
    }
    for (int j = n - 1; j >= 0; j--) {
        const double d = AB(j, j);
        const int i0 = j - kv > 0 ? j - kv : 0;
        for (int q = 0; q < nrhs; q++) {
            double *x = b + (size_t)q * (size_t)ldb;
            if (x[j] == 0.0)
                continue;
            x[j] /= d;
            const double t = x[j];
            sub_scaled(x + i0, &AB(i0, j), t, j - i0);
        }
    }
}
