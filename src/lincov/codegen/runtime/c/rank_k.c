/* lincov C runtime, rank_k.c: the rank-k product of a blocked update and of the PSD check's
 * Cholesky factorization; needs N.  Pasted into every mission.c by lincov/codegen/c.py (the program
 * stays one file). */
/* A[i][j] += sum_{l<p} G[l][i] M[l][j] for i0 <= i <= j < n (SEMANTICS.md "Blocked updates"), in tiles of
 * 4 rows x 32 columns whose sums stay in registers over the p terms, so A is read and written once
 * a block.  A tile starts at a multiple of 32 and may write entries left of the diagonal: those lie
 * in the lower triangle, which no caller reads (the update mirrors the upper triangle into it; the
 * PSD check's Cholesky factor is the upper triangle).  For each
 * entry the terms are added in the order l = 0, 1, ..., p-1 (every path below, so GNU C's vector
 * types, used where the CPU has wide vectors, and the plain C99 loops give the same numbers, bit
 * for bit). */
static void rank_k_row(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j0, int n)
{
    int j, l;
    for (j = j0; j < n; ++j) {
        double s = A[i][j];
        for (l = 0; l < p; ++l) s += G[l][i] * M[l][j];
        A[i][j] = s;
    }
}
#if defined(__GNUC__) && (defined(__AVX__) || defined(__aarch64__))
/* eight doubles, at any address of a double, that may alias them */
typedef double rank_k_vec __attribute__((vector_size(64), aligned(8), may_alias));
#define RK_AT(a, i, j) (*(rank_k_vec *)&(a)[i][j])
static void rank_k_tile(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j)
{
    rank_k_vec s00 = RK_AT(A, i, j), s01 = RK_AT(A, i, j + 8), s02 = RK_AT(A, i, j + 16), s03 = RK_AT(A, i, j + 24);
    rank_k_vec s10 = RK_AT(A, i + 1, j), s11 = RK_AT(A, i + 1, j + 8), s12 = RK_AT(A, i + 1, j + 16), s13 = RK_AT(A, i + 1, j + 24);
    rank_k_vec s20 = RK_AT(A, i + 2, j), s21 = RK_AT(A, i + 2, j + 8), s22 = RK_AT(A, i + 2, j + 16), s23 = RK_AT(A, i + 2, j + 24);
    rank_k_vec s30 = RK_AT(A, i + 3, j), s31 = RK_AT(A, i + 3, j + 8), s32 = RK_AT(A, i + 3, j + 16), s33 = RK_AT(A, i + 3, j + 24);
    int l;
    for (l = 0; l < p; ++l) {
        const rank_k_vec m0 = RK_AT(M, l, j), m1 = RK_AT(M, l, j + 8), m2 = RK_AT(M, l, j + 16), m3 = RK_AT(M, l, j + 24);
        const double x0 = G[l][i], x1 = G[l][i + 1], x2 = G[l][i + 2], x3 = G[l][i + 3];
        s00 += x0 * m0; s01 += x0 * m1; s02 += x0 * m2; s03 += x0 * m3;
        s10 += x1 * m0; s11 += x1 * m1; s12 += x1 * m2; s13 += x1 * m3;
        s20 += x2 * m0; s21 += x2 * m1; s22 += x2 * m2; s23 += x2 * m3;
        s30 += x3 * m0; s31 += x3 * m1; s32 += x3 * m2; s33 += x3 * m3;
    }
    RK_AT(A, i, j) = s00; RK_AT(A, i, j + 8) = s01; RK_AT(A, i, j + 16) = s02; RK_AT(A, i, j + 24) = s03;
    RK_AT(A, i + 1, j) = s10; RK_AT(A, i + 1, j + 8) = s11; RK_AT(A, i + 1, j + 16) = s12; RK_AT(A, i + 1, j + 24) = s13;
    RK_AT(A, i + 2, j) = s20; RK_AT(A, i + 2, j + 8) = s21; RK_AT(A, i + 2, j + 16) = s22; RK_AT(A, i + 2, j + 24) = s23;
    RK_AT(A, i + 3, j) = s30; RK_AT(A, i + 3, j + 8) = s31; RK_AT(A, i + 3, j + 16) = s32; RK_AT(A, i + 3, j + 24) = s33;
}
#undef RK_AT
#else
static void rank_k_tile(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j)
{
    double s[32];
    int r, k, l;
    for (r = 0; r < 4; ++r) {
        for (k = 0; k < 32; ++k) s[k] = A[i + r][j + k];
        for (l = 0; l < p; ++l) {
            const double x = G[l][i + r];
            for (k = 0; k < 32; ++k) s[k] += x * M[l][j + k];
        }
        for (k = 0; k < 32; ++k) A[i + r][j + k] = s[k];
    }
}
#endif
static void rank_k_rows(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i0, int n)
{
    const int full = n - n % 32; /* columns in whole tiles */
    int i, j, r;
    for (i = i0; i + 4 <= n; i += 4) {
        for (j = i - i % 32; j < full; j += 32) rank_k_tile(A, p, G, M, i, j);
        for (r = 0; r < 4; ++r) rank_k_row(A, p, G, M, i + r, i + r > full ? i + r : full, n);
    }
    for (; i < n; ++i) rank_k_row(A, p, G, M, i, i, n);
}
