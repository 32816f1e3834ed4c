/* lincov C runtime, psd.c: the PSD check of an output time; needs N, E[N][N], state_group, group_start, group_stop, rank_k_rows (rank_k.c) and <math.h>.
 * Pasted into every mission.c that uses it by lincov/codegen/c.py (the program stays one file). */
/* PSD check at an output time (SEMANTICS.md "Output"): on the correlation form
 * E_ij / sqrt(d_i d_j) of the states with d_i > 0, the smallest eigenvalue must be
 * >= -1e-8.  Gershgorin's discs or else a Cholesky factorization of C + 1e-8 I prove it
 * cheaply; only when both fail does a cyclic Jacobi eigenvalue routine find the
 * eigenvalue and its vector. */
static double Cw[N][N], Vw[N][N];
/* C + 1e-8 I = U'U (U upper, in Cw's upper triangle) by blocks of 32 rows: each block's rows are
 * factored and the trailing rows updated by one rank-32 product (rank_k.c), so the n^3/3 flops run
 * from cache and in vector registers; 0 when a pivot is not positive */
static double Cpanel[32][N];
static int cholesky_shifted(int m)
{
    int i, j, k, k0, kb;
    if (m > N) return 0; /* cannot happen; bounds the loops for the compiler */
    for (j = 0; j < m; ++j) Cw[j][j] += 1e-8;
    for (k0 = 0; k0 < m; k0 += kb) {
        kb = m - k0 < 32 ? m - k0 : 32;
        for (j = k0; j < k0 + kb; ++j) {
            double d = Cw[j][j];
            if (!(d > 0.0)) return 0;
            d = sqrt(d);
            Cw[j][j] = d;
            for (k = j + 1; k < m; ++k) Cw[j][k] /= d;
            for (i = j + 1; i < k0 + kb; ++i) {
                const double x = Cw[j][i];
                for (k = i; k < m; ++k) Cw[i][k] -= x * Cw[j][k];
            }
        }
        if (k0 + kb < m) {
            for (i = 0; i < kb; ++i)
                for (k = 0; k < m; ++k) Cpanel[i][k] = -Cw[k0 + i][k];
            rank_k_rows(Cw, kb, &Cw[k0], Cpanel, k0 + kb, m, 0);
        }
    }
    return 1;
}
/* cyclic Jacobi (Golub & Van Loan, Matrix Computations, 4th ed., alg. 8.5.3) on Cw[0:m,0:m];
 * eigenvalues on the diagonal of Cw, eigenvectors in the columns of Vw */
static void jacobi(int m)
{
    int i, j, k, sweep;
    if (m > N) m = N;
    for (i = 0; i < m; ++i)
        for (j = 0; j < m; ++j) Vw[i][j] = (i == j) ? 1.0 : 0.0;
    for (sweep = 0; sweep < 100; ++sweep) {
        double off = 0.0, tot = 0.0;
        for (i = 0; i < m; ++i)
            for (j = 0; j < m; ++j) { tot += Cw[i][j] * Cw[i][j]; if (i != j) off += Cw[i][j] * Cw[i][j]; }
        if (off <= 1e-30 * tot) break;
        for (i = 0; i < m - 1; ++i)
            for (j = i + 1; j < m; ++j) {
                double apq = Cw[i][j], theta, tt, c, s;
                if (apq == 0.0) continue;
                theta = (Cw[j][j] - Cw[i][i]) / (2.0 * apq);
                tt = (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                c = 1.0 / sqrt(tt * tt + 1.0);
                s = tt * c;
                for (k = 0; k < m; ++k) {
                    double a = Cw[k][i], b = Cw[k][j];
                    Cw[k][i] = c * a - s * b;
                    Cw[k][j] = s * a + c * b;
                }
                for (k = 0; k < m; ++k) {
                    double a = Cw[i][k], b = Cw[j][k];
                    Cw[i][k] = c * a - s * b;
                    Cw[j][k] = s * a + c * b;
                }
                for (k = 0; k < m; ++k) {
                    double a = Vw[k][i], b = Vw[k][j];
                    Vw[k][i] = c * a - s * b;
                    Vw[k][j] = s * a + c * b;
                }
            }
    }
}
/* Cw = the correlation form of E's rows and columns keep[0..m): E_ij s_i s_j with s_i =
 * 1 / sqrt(d_i), as the numpy engine forms it (lincov/engine/psd.py) */
static void correlation(int m, const int *keep)
{
    static double s[N];
    int i, j;
    for (i = 0; i < m; ++i) s[i] = 1.0 / sqrt(E[keep[i]][keep[i]]);
    for (i = 0; i < m; ++i)
        for (j = 0; j < m; ++j) Cw[i][j] = E[keep[i]][keep[j]] * s[i] * s[j];
}
static void numerical_failure(double t, int state);
static void check_psd(double t)
{
    static int keep[N];
    int i, j, m = 0, g;
    int worst = -1;
    double worst_ratio = 0.0;
    for (i = 0; i < N; ++i)
        for (j = 0; j < N; ++j)
            if (!isfinite(E[i][j])) numerical_failure(t, i);
    for (i = 0; i < N; ++i) {
        double dmax = -HUGE_VAL;
        g = state_group[i];
        for (j = group_start[g]; j < group_stop[g]; ++j) if (E[j][j] > dmax) dmax = E[j][j];
        /* no d_i < -1e-12 max(d over the group of i); name the worst d_i / max */
        if (E[i][i] < -1e-12 * dmax) {
            double ratio = E[i][i] / (dmax > 0.0 ? dmax : 1.0);
            if (worst < 0 || ratio < worst_ratio) { worst = i; worst_ratio = ratio; }
        }
        if (E[i][i] > 0.0) keep[m++] = i;
    }
    if (worst >= 0) numerical_failure(t, worst);
    if (m == 0) return;
    correlation(m, keep);
    /* Gershgorin: every eigenvalue of C lies within |C_ij| row sums of a diagonal 1,
     * so 1 - sum_j!=i |C_ij| >= -1e-8 on every row proves it in O(n^2) */
    {
        int gersh = 1;
        for (i = 0; i < m && gersh; ++i) {
            double r = 0.0;
            for (j = 0; j < m; ++j) if (j != i) r += fabs(Cw[i][j]);
            if (Cw[i][i] - r < -1e-8) gersh = 0;
        }
        if (gersh) return;
    }
    if (cholesky_shifted(m)) return;
    correlation(m, keep);
    jacobi(m);
    {
        int kmin = 0, imax = 0;
        for (i = 1; i < m; ++i) if (Cw[i][i] < Cw[kmin][kmin]) kmin = i;
        if (Cw[kmin][kmin] >= -1e-8) return;
        for (i = 1; i < m; ++i) if (fabs(Vw[i][kmin]) > fabs(Vw[imax][kmin])) imax = i;
        numerical_failure(t, keep[imax]);
    }
}
