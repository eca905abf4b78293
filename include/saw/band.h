/*
 * saw/band.h -- LU with partial pivoting of a small banded matrix, and its solves.
 *
 * The aeroelastic tangent (45 dofs, 5 sub- and 5 super-diagonals) is factored thousands of
 * times per table. LAPACK's dgbtrf does this in its unblocked dgbtf2, one idamax/dswap/
 * dscal/dger call per column; at this size the calls cost several times the arithmetic.
 * These are the same algorithms (dgbtf2 and dgbtrs of LAPACK 3, column by column, the first
 * largest pivot) written out for the compiler to inline and vectorise.
 *
 * Storage is LAPACK's band storage, column major: A(i, j) (0-based) at
 * ab[(kl + ku + i - j) + j * ldab] for max(0, j - ku) <= i <= min(n - 1, j + kl), with
 * ldab >= 2 kl + ku + 1; the top kl rows hold the fill-in of the factorisation. ipiv is
 * 0-based (LAPACK's is 1-based): row j was interchanged with row ipiv[j].
 */
#ifndef SAW_BAND_H
#define SAW_BAND_H

/* Factor A = P L U in place. Returns 0, or j + 1 when U(j, j) is exactly zero (the first
 * such j; the factorisation is completed, as LAPACK's info > 0, but cannot be used to
 * solve). */
int saw_band_factor(int n, int kl, int ku, double *ab, int ldab, int *ipiv);

/* Solve A X = B with the factors; b is n x nrhs, column major with leading dimension ldb. */
void saw_band_solve(int n, int kl, int ku, int nrhs, const double *ab, int ldab, const int *ipiv,
                    double *b, int ldb);

#endif
