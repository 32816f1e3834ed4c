/* lincov C runtime, block_rows.c: the n-sized sums of rows of a blocked update (SEMANTICS.md
 * "Blocked updates"); needs N.  Pasted by lincov/codegen/c.py into every mission.c with
 * measurements (the program stays one file). */
/* Y[row] = sum_{q<nb} b[q] X[idx[q]] (rows of N; the terms in the order q = 0, 1, ...) */
static void rows_times(double (*Y)[N], int row, double (*X)[N], const int *idx, const double *b, int nb)
{
    double *const y = Y[row];
    int i, q;
    for (i = 0; i < N; ++i) y[i] = 0.0;
    for (q = 0; q < nb; ++q) {
        const double *x = X[idx[q]];
        const double c = b[q];
        for (i = 0; i < N; ++i) y[i] += x[i] * c;
    }
}
/* Y[r] = sum_{m<p} C[r * ldc + m] X[m] for the rows r < rows (rows of N; the terms in the order
 * m = 0, 1, ..., from 0), in tiles of 4 rows x 32 columns; lower: C is lower triangular, so the
 * sum of row r stops at m = r (a tile's at its last row, over the zeros C holds above the
 * diagonal) */
static void rows_combine(double (*Y)[N], int rows, int p, const double *C, int ldc, double (*X)[N], int lower)
{
    const int full = N - N % 32;
    int r, j, m, rr, mp;
    r = 0;
#if N >= 32 /* (else no whole tile: no tiles, whose dead code compilers warn about) */
    for (; r + 4 <= rows; r += 4) {
        mp = lower && r + 4 < p ? r + 4 : p;
        for (j = 0; j < full; j += 32) {
            double s[4][32];
            int k;
            for (rr = 0; rr < 4; ++rr)
                for (k = 0; k < 32; ++k) s[rr][k] = 0.0;
            for (m = 0; m < mp; ++m)
                for (rr = 0; rr < 4; ++rr) {
                    const double x = C[(r + rr) * ldc + m];
                    for (k = 0; k < 32; ++k) s[rr][k] += x * X[m][j + k];
                }
            for (rr = 0; rr < 4; ++rr)
                for (k = 0; k < 32; ++k) Y[r + rr][j + k] = s[rr][k];
        }
    }
#endif
    for (rr = 0; rr < rows; ++rr) {
        mp = lower && rr + 1 < p ? rr + 1 : p;
        for (j = rr < r ? full : 0; j < N; ++j) {
            double x = 0.0;
            for (m = 0; m < mp; ++m) x += C[rr * ldc + m] * X[m][j];
            Y[rr][j] = x;
        }
    }
}
