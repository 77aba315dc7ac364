/* test_stability.c -- app/stability: the one-to-one assignment, the similarity, the
 * zero-crossing interpolation, mode tracking through a frequency crossing and the
 * flutter / divergence boundaries, on synthetic state matrices with known eigenvalues. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <math.h>

#include "stability.h"
#include "util.h"
#include "testutil.h"

static const double TWO_PI = 6.28318530717958647692;

static void test_assign(void **state)
{
    /* Greedy from the top: 0.95 (r1,c0), then 0.9 (r0,c2), then r2 gets c1 (0.1) although
     * r2's best column (c0, 0.92) is taken -- one-to-one. */
    const double S[9] = {0.80, 0.20, 0.90,
                         0.95, 0.30, 0.10,
                         0.92, 0.10, 0.05};
    int match[3];
    assert_int_equal(stab_assign(S, 3, 3, match), 0);
    assert_int_equal(match[0], 1);
    assert_int_equal(match[1], 2);
    assert_int_equal(match[2], 0);
    /* more columns than rows: one column is left unmatched */
    const double T[6] = {0.1, 0.7, 0.6,
                         0.2, 0.9, 0.3};
    int m3[3];
    assert_int_equal(stab_assign(T, 2, 3, m3), 0);
    assert_int_equal(m3[1], 1);
    assert_int_equal(m3[2], 0);
    assert_int_equal(m3[0], -1);
    /* more rows than columns: every column matched, each row at most once */
    int m2[2];
    const double U[6] = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5}; /* all tied: by row, then column */
    assert_int_equal(stab_assign(U, 3, 2, m2), 0);
    assert_int_equal(m2[0], 0);
    assert_int_equal(m2[1], 1);
    assert_int_equal(stab_assign(U, 0, 2, m2), 0);
    assert_int_equal(m2[0], -1);
    assert_int_equal(m2[1], -1);
}

static void test_zero_cross_and_similarity(void **state)
{
    /* one division: a few ulps */
    assert_close(stab_zero_cross(10, -1, 20, 3), 12.5, 1e-14, 0);
    assert_close(stab_zero_cross(10, 2, 20, -2), 15.0, 1e-14, 0);
    assert_float_equal(stab_zero_cross(10, 0, 20, 5), 10.0, 0);
    assert_float_equal(stab_zero_cross(10, -5, 20, -1), 20.0, 0); /* clamped */
    assert_float_equal(stab_zero_cross(10, 1, 20, 1), 10.0, 0);
    /* v and i v are the same direction; orthogonal vectors are 0; scale does not count */
    const double v[4] = {1, 0, 0, 1};     /* (1, i) */
    const double w[4] = {0, 2, -2, 0};    /* 2i (1, i) */
    const double o[4] = {1, 0, 0, -1};    /* (1, -i): orthogonal to (1, i) */
    /* a normalized |v^H w|, at most 1: a few ulps of 1 */
    assert_close(stab_similarity(2, v, w), 1.0, 1e-15, 0);
    assert_close(stab_similarity(2, v, o), 0.0, 0, 1e-15);
    const double z[4] = {0, 0, 0, 0};
    assert_float_equal(stab_similarity(2, v, z), 0.0, 0);
}

/* ---- synthetic families A(q) = T blockdiag(...) T^-1 with known eigenvalues */

enum { N = 5 };

/* A fixed, well-conditioned mixing matrix and its inverse (computed once). */
static double g_T[N * N], g_Ti[N * N];

static void make_mixing(void)
{
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            g_T[i * N + j] = (i == j ? 2.0 : 0.0) + 0.3 * sin(1.0 + 3.0 * i + 7.0 * j);
    /* Gauss-Jordan inverse */
    double a[N][2 * N];
    for (int i = 0; i < N; i++)
        for (int j = 0; j < 2 * N; j++)
            a[i][j] = j < N ? g_T[i * N + j] : (j - N == i);
    for (int c = 0; c < N; c++) {
        int p = c;
        for (int r = c + 1; r < N; r++)
            if (fabs(a[r][c]) > fabs(a[p][c]))
                p = r;
        for (int j = 0; j < 2 * N; j++) {
            double t = a[c][j];
            a[c][j] = a[p][j];
            a[p][j] = t;
        }
        double d = a[c][c];
        for (int j = 0; j < 2 * N; j++)
            a[c][j] /= d;
        for (int r = 0; r < N; r++)
            if (r != c) {
                double f = a[r][c];
                for (int j = 0; j < 2 * N; j++)
                    a[r][j] -= f * a[c][j];
            }
    }
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            g_Ti[i * N + j] = a[i][N + j];
}

/* The parameters of one family at q: two second-order modes (f Hz, zeta) and one real
 * root r (1/s). */
typedef struct family {
    void (*at)(double q, double *f1, double *z1, double *f2, double *z2, double *r);
    int calls;
} family;

static void osc_block(double *D, int k, double f, double z)
{
    double w = TWO_PI * f;
    D[k * N + k + 1] = 1.0;
    D[(k + 1) * N + k] = -w * w;
    D[(k + 1) * N + k + 1] = -2.0 * z * w;
}

/* P = X Y for N x N matrices (row-major). */
static void matmul(double *P, const double *X, const double *Y)
{
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double s = 0;
            for (int k = 0; k < N; k++)
                s += X[i * N + k] * Y[k * N + j];
            P[i * N + j] = s;
        }
}

static int family_A(void *ctx, double q, double *A, char *err, size_t errlen)
{
    family *fam = ctx;
    double f1, z1, f2, z2, r, D[N * N] = {0}, TD[N * N];
    fam->calls++;
    fam->at(q, &f1, &z1, &f2, &z2, &r);
    osc_block(D, 0, f1, z1);
    osc_block(D, 2, f2, z2);
    D[4 * N + 4] = r;
    matmul(TD, g_T, D);
    matmul(A, TD, g_Ti);
    return 0;
}

/* Mode 1 rises from 5 to 15 Hz, mode 2 falls from 12 to 2 Hz over q 0..100: they cross
 * at q 35 (8.5 Hz), where sorting by frequency would swap them. */
static void crossing_family(double q, double *f1, double *z1, double *f2, double *z2, double *r)
{
    *f1 = 5.0 + 0.1 * q;
    *z1 = 0.02;
    *f2 = 12.0 - 0.1 * q;
    *z2 = 0.05;
    *r = -3.0;
}

static void test_tracking_through_crossing(void **state)
{
    family fam = {crossing_family, 0};
    double q[21];
    for (int k = 0; k < 21; k++)
        q[k] = 5.0 * k + 1.0; /* 1, 6, ..., 101: never exactly at the crossing */
    stab_locus L;
    char err[UTIL_ERRLEN];
    assert_int_equal(stab_locus_compute(&L, N, q, 21, family_A, &fam, err, sizeof err), 0);
    assert_int_equal(L.n_modes, 3); /* two oscillatory, one real: no mode lost or added */
    /* Numbering at q 1: mode 1 (5.1 Hz) is 0, mode 2 (11.9 Hz) is 1, the real root 2. */
    /* LAPACK's eigenvalues of T D T^-1 (cond T ~ 2, |A| ~ 6e3): ~1e-14 relative of |lambda|
     * on any kernel; 1e-9 leaves margin and still sees a 1e-6 slip */
    assert_close(L.mode_freq0[0], 5.1, 1e-9, 0);
    assert_close(L.mode_freq0[1], 11.9, 1e-9, 0);
    assert_close(L.mode_freq0[2], 3.0 / TWO_PI, 1e-9, 0);
    for (int k = 0; k < 21; k++) {
        double f1, z1, f2, z2, r;
        crossing_family(q[k], &f1, &z1, &f2, &z2, &r);
        assert_int_equal(L.nroot[k], 3);
        int j0 = L.where[k * 3 + 0], j1 = L.where[k * 3 + 1], j2 = L.where[k * 3 + 2];
        assert_true(j0 >= 0 && j1 >= 0 && j2 >= 0);
        const stab_root *r0 = &L.root[k * N + j0], *r1 = &L.root[k * N + j1],
                        *r2 = &L.root[k * N + j2];
        /* as above; zeta = -Re/|lambda| errs by the eigenvalue's error over |lambda|:
         * relative, floor 1e-12 for a zeta near 0 */
        assert_close(stab_freq_hz(r0), f1, 1e-9, 0); /* keeps its identity */
        assert_close(stab_zeta(r0), z1, 1e-9, 1e-12);
        assert_close(stab_freq_hz(r1), f2, 1e-9, 0);
        assert_close(stab_zeta(r1), z2, 1e-9, 1e-12);
        assert_close(r2->re, r, 1e-9, 0);
        assert_true(r2->im == 0.0 && r0->im > 0.0 && r1->im > 0.0);
    }
    stab_result res;
    assert_int_equal(stab_boundary(&L, NULL, NULL, &res, err, sizeof err), 0);
    assert_false(res.flutter.found);
    assert_false(res.divergence.found);
    assert_int_equal(res.n_unstable0, 0);
    stab_locus_free(&L);
}

/* Mode 1's damping falls linearly to 0 at q 50 (10 Hz); mode 2 is unstable from the start
 * (zeta -0.01, 20 Hz); the real root crosses 0 at q 80. */
static void linear_family(double q, double *f1, double *z1, double *f2, double *z2, double *r)
{
    *f1 = 10.0;
    *z1 = 0.05 - 0.001 * q;
    *f2 = 20.0;
    *z2 = -0.01;
    *r = -0.8 + 0.01 * q;
}

/* The same crossings, quadratic in q: zeta 0 at q 50 exactly, Re 0 at q 80. */
static void quad_family(double q, double *f1, double *z1, double *f2, double *z2, double *r)
{
    *f1 = 8.0 + 0.04 * q; /* 10 Hz at q 50 */
    *z1 = 0.05 - 0.00002 * q * q;
    *f2 = 20.0;
    *z2 = -0.01;
    *r = -0.64 + 0.0001 * q * q;
}

static void test_boundaries(void **state)
{
    double q[15];
    for (int k = 0; k < 15; k++)
        q[k] = 7.0 * k; /* 0, 7, ..., 98: 50 and 80 lie between grid points */
    char err[UTIL_ERRLEN];
    stab_locus L;
    stab_result res;

    family lin = {linear_family, 0};
    assert_int_equal(stab_locus_compute(&L, N, q, 15, family_A, &lin, err, sizeof err), 0);
    assert_int_equal(stab_boundary(&L, NULL, NULL, &res, err, sizeof err), 0);
    /* linear in q: the grid interpolation is exact */
    assert_true(res.flutter.found && !res.flutter.refined);
    /* interpolation between two grid points of LAPACK eigenvalues (~1e-14 relative):
     * 1e-9 relative leaves margin */
    assert_close(res.flutter.q_psf, 50.0, 1e-9, 0);
    assert_close(res.flutter.freq_hz, 10.0, 1e-9, 0);
    assert_close(L.mode_freq0[res.flutter.mode], 10.0, 1e-9, 0);
    assert_true(res.divergence.found);
    assert_close(res.divergence.q_psf, 80.0, 1e-9, 0);
    assert_float_equal(res.divergence.freq_hz, 0.0, 0);
    assert_true(L.root[(size_t)L.where[res.divergence.mode]].im == 0.0);
    /* the mode unstable at q 0 is reported as such, not as flutter at q 0 */
    assert_int_equal(res.n_unstable0, 1);
    assert_close(L.mode_freq0[res.unstable0[0]], 20.0, 1e-9, 0);
    assert_int_not_equal(res.unstable0[0], res.flutter.mode);
    stab_locus_free(&L);

    family quad = {quad_family, 0};
    assert_int_equal(stab_locus_compute(&L, N, q, 15, family_A, &quad, err, sizeof err), 0);
    assert_int_equal(stab_boundary(&L, NULL, NULL, &res, err, sizeof err), 0);
    /* quadratic: grid interpolation is off by the chord error (49.94 between 49 and 56) */
    double zq49 = 0.05 - 0.00002 * 49 * 49, zq56 = 0.05 - 0.00002 * 56 * 56;
    double expect = 49 + 7 * zq49 / (zq49 - zq56);
    assert_close(res.flutter.q_psf, expect, 1e-9, 0);
    assert_true(fabs(res.flutter.q_psf - 50.0) > 0.03);
    /* refined on the model function: the exact crossings */
    quad.calls = 0;
    assert_int_equal(stab_boundary(&L, family_A, &quad, &res, err, sizeof err), 0);
    assert_true(res.flutter.refined && res.divergence.refined);
    /* the refinement stops on a bracket 1e-7 relative wide (stability.c), not on
     * rounding: 2e-7 relative of q; the frequency follows the mode across it */
    assert_close(res.flutter.q_psf, 50.0, 2e-7, 0);
    assert_close(res.flutter.freq_hz, 10.0, 1e-6, 0);
    assert_close(res.divergence.q_psf, 80.0, 2e-7, 0);
    printf("    refined both crossings in %d model evaluations\n", quad.calls);
    assert_true(quad.calls < 60);
    stab_locus_free(&L);
}

/* ---- stab_flutter: the boundaries of stab_locus_compute + stab_boundary from less */

/* The same crossings, mode numbers and flags, to the bit. */
static void assert_same_result(const stab_result *a, const stab_result *b)
{
    const stab_crossing *ca[2] = {&a->flutter, &a->divergence};
    const stab_crossing *cb[2] = {&b->flutter, &b->divergence};
    for (int i = 0; i < 2; i++) {
        assert_int_equal(ca[i]->found, cb[i]->found);
        assert_true(ca[i]->q_psf == cb[i]->q_psf);
        assert_true(ca[i]->freq_hz == cb[i]->freq_hz);
        assert_int_equal(ca[i]->mode, cb[i]->mode);
        assert_int_equal(ca[i]->refined, cb[i]->refined);
    }
    assert_int_equal(a->n_unstable0, b->n_unstable0);
    for (size_t i = 0; i < a->n_unstable0 && i < STAB_MAX_UNSTABLE0; i++)
        assert_int_equal(a->unstable0[i], b->unstable0[i]);
}

/* stab_flutter against the whole locus on fn over q; returns the q points it tracked. */
static size_t check_flutter(size_t n, const double *q, size_t nq, stab_model_fn fn, void *ctx,
                            stab_result *res)
{
    char err[UTIL_ERRLEN];
    stab_locus L, P;
    stab_result full;
    size_t tracked = 0;
    assert_int_equal(stab_locus_compute(&L, n, q, nq, fn, ctx, err, sizeof err), 0);
    for (int refine = 0; refine < 2; refine++) {
        assert_int_equal(stab_boundary(&L, refine ? fn : NULL, ctx, &full, err, sizeof err), 0);
        assert_int_equal(stab_flutter(&P, n, q, nq, fn, ctx, refine, res, err, sizeof err), 0);
        assert_same_result(&full, res);
        assert_true(P.nq >= 1 && P.nq <= nq);
        assert_true(P.n_modes <= L.n_modes);
        for (size_t i = 0; i < P.n_modes; i++) { /* a prefix of the same locus */
            assert_int_equal(P.mode_first[i], L.mode_first[i]);
            assert_true(P.mode_freq0[i] == L.mode_freq0[i]);
            assert_int_equal(P.mode_state[i], L.mode_state[i]);
        }
        tracked = P.nq;
        stab_locus_free(&P);
    }
    stab_locus_free(&L);
    return tracked;
}

/* The 5-state family with a second-order filter (states 5, 6) feeding it: A is block
 * triangular, the filter's root its own block.  Its damping 0.02 - 0.0004 (q - 10.5)
 * crosses 0 at q 60.5 (8 Hz). */
enum { NF = N + 2 };

static int filtered_A(void *ctx, double q, double *A, char *err, size_t errlen)
{
    double A5[N * N], w = TWO_PI * 8.0, z = 0.02 - 0.0004 * (q - 10.5);
    if (family_A(ctx, q, A5, err, errlen))
        return -1;
    memset(A, 0, NF * NF * sizeof *A);
    for (int i = 0; i < N; i++) {
        for (int j = 0; j < N; j++)
            A[i * NF + j] = A5[i * N + j];
        A[i * NF + 5] = 0.1 * (i + 1); /* the filter feeds the structure ... */
        A[i * NF + 6] = -0.05 * i;
    }
    A[5 * NF + 6] = 1.0; /* ... and nothing feeds the filter */
    A[6 * NF + 5] = -w * w;
    A[6 * NF + 6] = -2.0 * z * w;
    return 0;
}

static void test_flutter_partial(void **state)
{
    double q[15], q21[21];
    for (int k = 0; k < 15; k++)
        q[k] = 7.0 * k;
    for (int k = 0; k < 21; k++)
        q21[k] = 5.0 * k + 1.0;
    stab_result res;

    /* flutter at 50 (bracket 49..56), divergence at 80 (77..84), mode 2 unstable from the
     * start: tracked through q 84 (13 points), not to 98 */
    family lin = {linear_family, 0}, quad = {quad_family, 0};
    assert_int_equal(check_flutter(N, q, 15, family_A, &lin, &res), 13);
    assert_true(res.flutter.found && res.divergence.found && res.n_unstable0 == 1);
    assert_int_equal(check_flutter(N, q, 15, family_A, &quad, &res), 13);
    assert_close(res.flutter.q_psf, 50.0, 2e-7, 0); /* refined: as in test_boundaries */
    assert_close(res.divergence.q_psf, 80.0, 2e-7, 0);

    /* nothing is ever close to unstable: the first q alone is tracked, the rest scanned
     * once each for eigenvalues */
    family cross = {crossing_family, 0};
    assert_int_equal(check_flutter(N, q21, 21, family_A, &cross, &res), 1);
    assert_false(res.flutter.found || res.divergence.found);
    cross.calls = 0;
    stab_locus P;
    char err[UTIL_ERRLEN];
    assert_int_equal(stab_flutter(&P, N, q21, 21, family_A, &cross, 1, &res, err, sizeof err), 0);
    assert_int_equal(cross.calls, 21);
    stab_locus_free(&P);

    /* the crossing is in a block of its own (the filter): found, and refined, the same;
     * tracked through q 63 (10 points), nothing real is ever unstable above */
    assert_int_equal(check_flutter(NF, q, 15, filtered_A, &cross, &res), 10);
    assert_true(res.flutter.found && !res.divergence.found);
    assert_close(res.flutter.q_psf, 60.5, 2e-7, 0);
    assert_close(res.flutter.freq_hz, 8.0, 1e-6, 0);
}

/* A failing model function's message comes back. */
static int failing_A(void *ctx, double q, double *A, char *err, size_t errlen)
{
    return q > 10 ? util_err(err, errlen, "q %g psf is outside the grid", q) : family_A(ctx, q, A, err, errlen);
}

static void test_failure(void **state)
{
    family fam = {crossing_family, 0};
    double q[3] = {0, 10, 20};
    stab_locus L;
    char err[UTIL_ERRLEN] = "";
    assert_int_equal(stab_locus_compute(&L, N, q, 3, failing_A, &fam, err, sizeof err), -1);
    assert_string_equal(err, "q 20 psf is outside the grid");
    assert_null(L.root);
    stab_result res;
    strcpy(err, "");
    assert_int_equal(stab_flutter(&L, N, q, 3, failing_A, &fam, 1, &res, err, sizeof err), -1);
    assert_string_equal(err, "q 20 psf is outside the grid"); /* the scan from the top */
    assert_null(L.root);
}

int main(void)
{
    make_mixing();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_assign),
        cmocka_unit_test(test_zero_cross_and_similarity),
        cmocka_unit_test(test_tracking_through_crossing),
        cmocka_unit_test(test_boundaries),
        cmocka_unit_test(test_flutter_partial),
        cmocka_unit_test(test_failure),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
