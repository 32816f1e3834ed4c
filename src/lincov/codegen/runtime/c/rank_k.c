/* lincov C runtime, rank_k.c: the rank-k product of a blocked update; needs N.
 * Pasted into every mission.c with measurements by lincov/codegen/c.py (the program stays one file). */
/* A[i][j] += sum_{l<p} G[l][i] M[l][j] for j >= i (SEMANTICS.md "Blocked updates"): row by row,
 * in chunks of 32 columns held in registers over the p terms, so A is read and written once a
 * block.  A chunk starts at a multiple of 32 and may write a few entries left of the diagonal:
 * those lie in the lower triangle, which the program mirrors from the upper one before it is read.
 * For each entry the terms are added in the order l = 0, 1, ..., p-1. */
static void rank_k_upper(double (*A)[N], int p, double (*G)[N], double (*M)[N])
{
    enum { W = 32 };
    const int full = N - N % W;
    int i, j, l, k;
    for (i = 0; i < N; ++i) {
        double *Ei = A[i];
        for (j = i - i % W; j < full; j += W) {
            double acc[W];
            for (k = 0; k < W; ++k) acc[k] = Ei[j + k];
            for (l = 0; l < p; ++l) {
                const double x = G[l][i];
                const double *Ml = &M[l][j];
                for (k = 0; k < W; ++k) acc[k] += x * Ml[k];
            }
            for (k = 0; k < W; ++k) Ei[j + k] = acc[k];
        }
        if (full < N) {
            const int j0 = i > full ? i : full;
            for (k = j0; k < N; ++k) {
                double s = Ei[k];
                for (l = 0; l < p; ++l) s += G[l][i] * M[l][k];
                Ei[k] = s;
            }
        }
    }
}
