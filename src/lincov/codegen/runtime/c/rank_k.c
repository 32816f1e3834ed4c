/* lincov C runtime, rank_k.c: the rank-k product of a blocked update and of the PSD check's
 * Cholesky factorization; needs N.  Pasted into every mission.c by lincov/codegen/c.py (the program
 * stays one file). */
/* A[i][j] += sum_{l<p} G[l][i] M[l][j] for i0 <= i <= j < n (SEMANTICS.md "Blocked updates"; i0 a
 * multiple of 4), in tiles of 4 rows x 32 columns whose sums stay in registers over the p terms, so
 * A is read and written once a block (then groups of 4 x 8, then single entries).  Squares of 8 x 8
 * lie on the diagonal; the rows of one square start at its first column, so they also write the
 * square's entries left of the diagonal.  t = 0: those are the only writes to the lower triangle,
 * and no caller of that kind reads it (the PSD check's Cholesky factor is the upper triangle).
 * t = 1 or 2: the lower triangle is made the upper one's mirror image, bit for bit, so a symmetric A
 * stays exactly symmetric (the updates read E's rows, not its columns): every group right of its
 * rows' square also stores its transpose (in registers, then eight rows of four), and the squares
 * are computed whole; t = 2 then mirrors each square, while t = 1 is for callers whose terms are
 * symmetric themselves (M = -G: G[l][i] M[l][j] and G[l][j] M[l][i] are the same number), so a
 * square's two halves come out equal as they are.  For each entry the terms are added in the order
 * l = 0, 1, ..., p-1 (every path below, so GNU C's vector types, used where the CPU has wide
 * vectors, and the plain C99 loops give the same numbers, bit for bit). */
static void rank_k_row(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j0, int n, int t)
{
    int j, l;
    for (j = j0; j < n; ++j) {
        double s = A[i][j];
        for (l = 0; l < p; ++l) s += G[l][i] * M[l][j];
        A[i][j] = s;
        if (t) A[j][i] = s;
    }
}
#if N >= 8 /* (with fewer states there is no whole group: no tiles, whose dead code compilers warn about) */
#if defined(__GNUC__) && (defined(__AVX__) || defined(__aarch64__))
/* eight doubles, at any address of a double, that may alias them; and four */
typedef double rank_k_vec __attribute__((vector_size(64), aligned(8), may_alias));
typedef double rank_k_half __attribute__((vector_size(32), aligned(8), may_alias));
#define RK_AT(a, i, j) (*(rank_k_vec *)&(a)[i][j])
#define RK_HALF(a, i, j) (*(rank_k_half *)&(a)[i][j])
#if defined(__has_builtin)
#if __has_builtin(__builtin_shufflevector)
#define RK_SHUFFLE 1
#endif
#endif
/* A[j + c][i + r] = s_r[c] for the rows r < 4 and columns c < 8 of one group */
static void rank_k_put_transposed(double (*A)[N], int i, int j, rank_k_vec s0, rank_k_vec s1, rank_k_vec s2, rank_k_vec s3)
{
#ifdef RK_SHUFFLE
    const rank_k_vec e01 = __builtin_shufflevector(s0, s1, 0, 8, 2, 10, 4, 12, 6, 14);
    const rank_k_vec o01 = __builtin_shufflevector(s0, s1, 1, 9, 3, 11, 5, 13, 7, 15);
    const rank_k_vec e23 = __builtin_shufflevector(s2, s3, 0, 8, 2, 10, 4, 12, 6, 14);
    const rank_k_vec o23 = __builtin_shufflevector(s2, s3, 1, 9, 3, 11, 5, 13, 7, 15);
    const rank_k_vec c04 = __builtin_shufflevector(e01, e23, 0, 1, 8, 9, 4, 5, 12, 13);
    const rank_k_vec c15 = __builtin_shufflevector(o01, o23, 0, 1, 8, 9, 4, 5, 12, 13);
    const rank_k_vec c26 = __builtin_shufflevector(e01, e23, 2, 3, 10, 11, 6, 7, 14, 15);
    const rank_k_vec c37 = __builtin_shufflevector(o01, o23, 2, 3, 10, 11, 6, 7, 14, 15);
    RK_HALF(A, j, i) = __builtin_shufflevector(c04, c04, 0, 1, 2, 3);
    RK_HALF(A, j + 1, i) = __builtin_shufflevector(c15, c15, 0, 1, 2, 3);
    RK_HALF(A, j + 2, i) = __builtin_shufflevector(c26, c26, 0, 1, 2, 3);
    RK_HALF(A, j + 3, i) = __builtin_shufflevector(c37, c37, 0, 1, 2, 3);
    RK_HALF(A, j + 4, i) = __builtin_shufflevector(c04, c04, 4, 5, 6, 7);
    RK_HALF(A, j + 5, i) = __builtin_shufflevector(c15, c15, 4, 5, 6, 7);
    RK_HALF(A, j + 6, i) = __builtin_shufflevector(c26, c26, 4, 5, 6, 7);
    RK_HALF(A, j + 7, i) = __builtin_shufflevector(c37, c37, 4, 5, 6, 7);
#else
    int c;
    for (c = 0; c < 8; ++c) {
        A[j + c][i] = s0[c]; A[j + c][i + 1] = s1[c]; A[j + c][i + 2] = s2[c]; A[j + c][i + 3] = s3[c];
    }
#endif
}
/* one tile of 4 rows x 32 columns; its groups of 8 columns from tg on also store their transpose */
static void rank_k_tile(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j, int tg)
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
    if (tg <= 0) rank_k_put_transposed(A, i, j, s00, s10, s20, s30);
    if (tg <= 1) rank_k_put_transposed(A, i, j + 8, s01, s11, s21, s31);
    if (tg <= 2) rank_k_put_transposed(A, i, j + 16, s02, s12, s22, s32);
    if (tg <= 3) rank_k_put_transposed(A, i, j + 24, s03, s13, s23, s33);
}
/* one group of 4 rows x 8 columns, and its transpose when t */
static void rank_k_group(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j, int t)
{
    rank_k_vec s0 = RK_AT(A, i, j), s1 = RK_AT(A, i + 1, j), s2 = RK_AT(A, i + 2, j), s3 = RK_AT(A, i + 3, j);
    int l;
    for (l = 0; l < p; ++l) {
        const rank_k_vec m0 = RK_AT(M, l, j);
        s0 += G[l][i] * m0; s1 += G[l][i + 1] * m0; s2 += G[l][i + 2] * m0; s3 += G[l][i + 3] * m0;
    }
    RK_AT(A, i, j) = s0; RK_AT(A, i + 1, j) = s1; RK_AT(A, i + 2, j) = s2; RK_AT(A, i + 3, j) = s3;
    if (t) rank_k_put_transposed(A, i, j, s0, s1, s2, s3);
}
#undef RK_AT
#undef RK_HALF
#else
static void rank_k_group(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j, int t)
{
    double s[8];
    int r, k, l;
    for (r = 0; r < 4; ++r) {
        for (k = 0; k < 8; ++k) s[k] = A[i + r][j + k];
        for (l = 0; l < p; ++l) {
            const double x = G[l][i + r];
            for (k = 0; k < 8; ++k) s[k] += x * M[l][j + k];
        }
        for (k = 0; k < 8; ++k) A[i + r][j + k] = s[k];
        if (t)
            for (k = 0; k < 8; ++k) A[j + k][i + r] = s[k];
    }
}
static void rank_k_tile(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i, int j, int tg)
{
    int g;
    for (g = 0; g < 4; ++g) rank_k_group(A, p, G, M, i, j + 8 * g, g >= tg);
}
#endif
#endif
static void rank_k_rows(double (*A)[N], int p, double (*G)[N], double (*M)[N], int i0, int n, int t)
{
    const int full = n - n % 8; /* columns in whole groups */
    int i, j, b;
    i = i0;
#if N >= 8
    for (; i + 4 <= full; i += 4) {
        const int d = i - i % 8; /* the first column of these rows' square */
        int r;
        for (j = d; j + 32 <= full; j += 32) rank_k_tile(A, p, G, M, i, j, !t ? 4 : (j == d ? 1 : 0));
        for (; j < full; j += 8) rank_k_group(A, p, G, M, i, j, t && j != d);
        for (r = 0; r < 4; ++r) rank_k_row(A, p, G, M, i + r, full, n, t);
    }
#endif
    for (; i < n; ++i) rank_k_row(A, p, G, M, i, t ? full : i, n, 0); /* i >= full: inside the last square */
    if (t == 2) /* each square's lower triangle := its upper one */
        for (b = i0 - i0 % 8; b < n; b += 8)
            for (i = b > i0 ? b : i0; i < n && i < b + 8; ++i)
                for (j = b > i0 ? b : i0; j < i; ++j) A[i][j] = A[j][i];
}
