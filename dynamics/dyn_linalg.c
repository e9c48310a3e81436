/* SPDX-License-Identifier: MIT
 * Small dense linear algebra for the mass matrix. */
#include "dyn.h"

#include <math.h>
#include <string.h>

/* Gauss-Jordan elimination with partial pivoting on [A | I]. A pivot smaller
 * than n * DBL_EPSILON-ish times the largest entry of A means the matrix is
 * singular to working precision: refuse rather than return garbage. */
int dyn_mat_invert(int n, const double *a, double *inv)
{
    double w[6][12];
    if (n < 1 || n > 6)
        return -1;
    double amax = 0;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            w[i][j] = a[i * n + j];
            w[i][n + j] = i == j ? 1.0 : 0.0;
            if (fabs(w[i][j]) > amax)
                amax = fabs(w[i][j]);
        }
    }
    if (!(amax > 0) || !isfinite(amax))
        return -1;
    const double tiny = amax * 1e-14;
    for (int c = 0; c < n; c++) {
        int piv = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(w[r][c]) > fabs(w[piv][c]))
                piv = r;
        if (!(fabs(w[piv][c]) > tiny))
            return -1;
        if (piv != c) {
            double t[12];
            memcpy(t, w[c], sizeof t);
            memcpy(w[c], w[piv], sizeof t);
            memcpy(w[piv], t, sizeof t);
        }
        double d = w[c][c];
        for (int j = 0; j < 2 * n; j++)
            w[c][j] /= d;
        for (int r = 0; r < n; r++) {
            if (r == c || w[r][c] == 0.0)
                continue;
            double f = w[r][c];
            for (int j = 0; j < 2 * n; j++)
                w[r][j] -= f * w[c][j];
        }
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            inv[i * n + j] = w[i][n + j];
    return 0;
}
