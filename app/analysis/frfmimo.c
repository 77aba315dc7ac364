/* frfmimo.c -- MIMO H1 = Gyx Gxx^-1 and multiple coherence per line (see frfmimo.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "frfmimo.h"
#include "sarec_engine.h"

/* The workspace of n x n solves with k right-hand sides (LAPACKE_zgesv): the matrix, the
 * right-hand sides, the pivots. */
typedef struct solve_ws {
    lapack_complex_double *a, *b;
    lapack_int *ipiv;
} solve_ws;

static void ws_free(solve_ws *w)
{
    free(w->a);
    free(w->b);
    free(w->ipiv);
}

static int ws_alloc(solve_ws *w, size_t n, size_t k, char *err, size_t errlen)
{
    w->a = malloc((n * n + 1) * sizeof *w->a);
    w->b = malloc((n * k + 1) * sizeof *w->b);
    w->ipiv = malloc((n + 1) * sizeof *w->ipiv);
    if (!w->a || !w->b || !w->ipiv) {
        ws_free(w);
        return util_err(err, errlen, "out of memory");
    }
    return 0;
}

int frfmimo_h1(size_t m, size_t p, size_t nfreq, const double complex *gxx,
               const double complex *gxy, const double *gyy, double complex *h, double *mcoh,
               char *err, size_t errlen)
{
    solve_ws w;
    if (ws_alloc(&w, m, p, err, errlen))
        return -1;
    lapack_complex_double *a = w.a, *z = w.b;
    lapack_int *ipiv = w.ipiv;
    for (size_t k = 0; k < nfreq; k++) {
        memcpy(a, gxx + k * m * m, m * m * sizeof *a);
        memcpy(z, gxy + k * m * p, m * p * sizeof *z);
        lapack_int info = LAPACKE_zgesv(LAPACK_ROW_MAJOR, (lapack_int)m, (lapack_int)p, a,
                                        (lapack_int)m, ipiv, z, (lapack_int)p);
        for (size_t c = 0; c < p; c++) {
            double complex s = 0;
            for (size_t i = 0; i < m; i++) {
                h[(k * p + c) * m + i] = info == 0 ? z[i * p + c] : NAN;
                s += conj(gxy[(k * m + i) * p + c]) * z[i * p + c];
            }
            mcoh[k * p + c] = info == 0 ? creal(s) / gyy[k * p + c] : NAN;
        }
    }
    ws_free(&w);
    return 0;
}

int frfmimo_law_keff(size_t n, const double *Ad, size_t lda, const double *Bd, size_t ldb,
                     const double *Cd, size_t ldc, const double *Dd, size_t ldd, size_t ctl,
                     const int *sens, size_t nsens, double h, size_t nfreq,
                     const double *freq, double complex *keff, char *err, size_t errlen)
{
    solve_ws w;
    if (ws_alloc(&w, n, nsens, err, errlen))
        return -1;
    lapack_complex_double *a = w.a, *v = w.b;
    lapack_int *ipiv = w.ipiv;
    for (size_t k = 0; k < nfreq; k++) {
        double complex z = cexp(I * 2.0 * M_PI * freq[k] * h);
        for (size_t r = 0; r < n; r++) {
            for (size_t c = 0; c < n; c++)
                a[r * n + c] = (r == c ? z : 0) - Ad[r * lda + c];
            for (size_t s = 0; s < nsens; s++)
                v[r * nsens + s] = Bd[r * ldb + (size_t)sens[s]];
        }
        lapack_int info = n ? LAPACKE_zgesv(LAPACK_ROW_MAJOR, (lapack_int)n,
                                            (lapack_int)nsens, a, (lapack_int)n, ipiv, v,
                                            (lapack_int)nsens)
                            : 0;
        for (size_t s = 0; s < nsens; s++) {
            double complex kk = Dd[ctl * ldd + (size_t)sens[s]];
            for (size_t r = 0; r < n; r++)
                kk += Cd[ctl * ldc + r] * v[r * nsens + s];
            keff[s * nfreq + k] = info == 0 ? kk / z : NAN;
        }
    }
    ws_free(&w);
    return 0;
}
