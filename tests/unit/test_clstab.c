/* test_clstab.c -- app/clstab: the actuator's sample map against actuator.c stepping, the
 * root summary, the Hessenberg frequency response against a direct solve, singular values
 * and the SISO margins of a pure delay loop with known margins. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <math.h>

#include "clstab.h"
#include "plant.h"
#include "util.h"
#include "testutil.h"

static const double PI = 3.14159265358979323846;

/* act_sample_map reproduces act_step (limits off, no delay) sample for sample. */
static void test_act_map(void **state)
{
    (void)state;
    act_params p = {"HT", 12, 300, 250, 220, 0.6, 0.0};
    double h = 1e-3, Pa[9], Ga[3], x[3] = {0, 0, 0};
    act_sample_map(&p, h, Pa, Ga);
    actuator *a;
    char err[UTIL_ERRLEN];
    assert_int_equal(act_create(&a, &p, h, 0, 0, err, sizeof err), 0);
    for (int k = 0; k < 200; k++) {
        double u = sin(0.05 * k) + (k > 50 ? 1.0 : 0.0), pos, rat, acc, t[3];
        act_output(a, &pos, &rat, &acc, NULL);
        /* the same 10 RK4 substeps, composed into one map vs stepped: rounding only
         * (~1e-15 of the state's size); rate and acceleration carry the larger products
         * of the stiff 3rd-order map (k0 ~ 1e7), hence 1e-9 and 1e-7; floors at the
         * ~1 deg command's scale */
        assert_close(pos, x[0], 1e-12, 1e-12);
        assert_close(rat, x[1], 1e-9, 1e-9);
        assert_close(acc, x[2], 1e-7, 1e-7);
        act_step(a, u);
        for (int i = 0; i < 3; i++)
            t[i] = Pa[i * 3] * x[0] + Pa[i * 3 + 1] * x[1] + Pa[i * 3 + 2] * x[2] + Ga[i] * u;
        memcpy(x, t, sizeof x);
    }
    act_destroy(a);
    /* DC gain 1: (I - Pa)^-1 Ga has p = 1 */
    double s = 0;
    for (int k = 0; k < 20000; k++) {
        double t[3];
        for (int i = 0; i < 3; i++)
            t[i] = Pa[i * 3] * x[0] + Pa[i * 3 + 1] * x[1] + Pa[i * 3 + 2] * x[2] + Ga[i];
        memcpy(x, t, sizeof x);
        s = x[0];
    }
    assert_close(s, 1.0, 1e-9, 0); /* 20000 steps of rounding, ~1e-12; 1e-9 leaves margin */
}

static void test_summarize(void **state)
{
    (void)state;
    double h = 1e-3, re = -2.0, w = 2 * PI * 7.0;
    double zr[3], zi[3];
    /* a root s = -2 + j 2 pi 7 and its conjugate, and z = 0 */
    zr[0] = exp(re * h) * cos(w * h);
    zi[0] = exp(re * h) * sin(w * h);
    zr[1] = zr[0];
    zi[1] = -zi[0];
    zr[2] = zi[2] = 0;
    cls_roots r;
    cls_summarize(3, zr, zi, h, &r);
    assert_int_equal(r.stable, 1);
    double mag = hypot(re, w);
    /* log of a z built from the same s: a few ulps, relative */
    assert_close(r.min_zeta, -re / mag, 1e-12, 0);
    assert_close(r.freq_hz, mag / (2 * PI), 1e-12, 0);
    zr[0] = zr[1] = exp(0.1 * h) * cos(w * h);
    cls_summarize(3, zr, zi, h, &r);
    assert_int_equal(r.stable, 0);
    assert_true(r.min_zeta < 0);
}

/* A loop c -> delay chain of d samples -> gain k -> c: L(z) = k z^-d (N = d states). */
static void delay_loop(cls_sys *s, size_t d, double k)
{
    memset(s, 0, sizeof *s);
    s->N = d;
    s->nu = s->ny = 1;
    s->h = 1e-3;
    s->Acl = calloc(d * d, sizeof *s->Acl);
    s->Bc = calloc(d, sizeof *s->Bc);
    s->Cc = calloc(d, sizeof *s->Cc);
    s->Bv = calloc(d, sizeof *s->Bv);
    s->Cy = calloc(d, sizeof *s->Cy);
    /* x1+ = k cmd, x_i+ = x_(i-1); c = x_d; closed: cmd = -c */
    for (size_t i = 1; i < d; i++)
        s->Acl[i * d + i - 1] = 1;
    s->Bc[0] = k;
    s->Cc[d - 1] = 1;
    s->Acl[0 * d + d - 1] -= k;
    /* the same loop broken at the "sensor" x_d: e enters x1 */
    s->Bv[0] = k;
    s->Cy[d - 1] = -1; /* y = -c ... so that L_y = -Cy (zI - A_s)^-1 Bv = k z^-d too */
    s->Acl[0 * d + d - 1] += 0; /* Acl - Bv Cy = open chain */
}

static void test_frf_margins(void **state)
{
    (void)state;
    cls_sys s;
    size_t d = 5;
    delay_loop(&s, d, 0.5);
    char err[UTIL_ERRLEN];
    for (int at = 0; at < 2; at++) {
        cls_frf f;
        assert_int_equal(cls_frf_make(&f, &s, at, err, sizeof err), 0);
        for (double hz = 1; hz < 400; hz *= 1.7) {
            double complex L, want = 0.5 * cexp(-I * 2 * PI * hz * s.h * (double)d);
            cls_frf_eval(&f, hz, &L);
            /* Hessenberg solve vs the closed form, |L| = 0.5: LAPACK rounding ~1e-15
             * relative whatever its kernel; 1e-12 leaves margin */
            assert_cclose(L, want, 1e-12, 0);
        }
        if (at == 0) {
            cls_margins m;
            cls_margins_compute(&f, 1, 499, 500, &m);
            assert_int_equal(m.have_gm, 1);
            assert_int_equal(m.have_pm, 0);
            /* the root finder's tolerance on the phase crossing, not rounding, sets
             * these: 1e-9 relative of 6 dB, 1e-8 relative of 100 Hz */
            assert_close(m.gm_db, 20 * log10(2.0), 1e-9, 0);
            assert_close(m.gm_hz, 100.0, 1e-8, 0); /* 2 pi f h d = pi */
        }
        cls_frf_free(&f);
    }
    cls_sys_free(&s);
    /* gain 2: |L| = 2 > 1 everywhere, no gain crossover; GM = -6 dB */
    delay_loop(&s, d, 2.0);
    cls_frf f;
    assert_int_equal(cls_frf_make(&f, &s, 0, err, sizeof err), 0);
    cls_margins m;
    cls_margins_compute(&f, 1, 499, 500, &m);
    assert_close(m.gm_db, -20 * log10(2.0), 1e-9, 0);
    cls_frf_free(&f);
    /* its closed loop z^d = -2: unstable */
    double zr[5], zi[5];
    assert_int_equal(cls_eig(s.N, s.Acl, zr, zi, err, sizeof err), 0);
    cls_roots r;
    cls_summarize(s.N, zr, zi, s.h, &r);
    assert_int_equal(r.stable, 0);
    /* eigenvalues of a companion-like 5x5 (LAPACK): ~1e-15 relative; 1e-12 leaves margin */
    assert_close(r.rho, pow(2.0, 1.0 / 5), 1e-12, 0);
    cls_sys_free(&s);
}

static void test_sigma(void **state)
{
    (void)state;
    double complex L[4] = {1.0, 0.0, 0.0, -0.75 + 0.0 * I};
    double smin, smax;
    char err[UTIL_ERRLEN];
    assert_int_equal(cls_sigma(2, L, &smin, &smax, err, sizeof err), 0);
    /* LAPACK's SVD of a diagonal 2x2: a few ulps of sigma_max (2); 1e-14 relative */
    assert_close(smin, 0.25, 0, 1e-14 * 2.0);
    assert_close(smax, 2.0, 1e-14, 0);
}

/* plant_set_model (the q ramp): the state is kept, the new map and outputs apply from
 * the next step; refused in the modal form and with buffered samples. */
static void test_set_model(void **state)
{
    (void)state;
    double A1[4] = {0, 1, -100, -1}, A2[4] = {0, 1, -150, -2}, B[2] = {0, 1};
    double C1[2] = {1, 0}, C2[2] = {2, 0.5}, D1[1] = {0}, D2[1] = {0.25};
    ps_model m1 = {2, 1, 1, A1, B, C1, D1, 0.5, 0, -1, -1, PS_INTERPOLATED};
    ps_model m2 = {2, 1, 1, A2, B, C2, D2, 0.5, 1, -1, -1, PS_INTERPOLATED};
    plant_sim *s, *ref;
    char err[UTIL_ERRLEN];
    double h = 1e-3, u = 1.0, Y[4];
    assert_int_equal(plant_create(&s, &m1, h, 4, 1, err, sizeof err), 0);
    assert_int_equal(plant_create(&ref, &m1, h, 4, 1, err, sizeof err), 0);
    for (int k = 0; k < 3; k++)
        plant_step(s, &u);
    assert_int_equal(plant_set_model(s, &m2, h, err, sizeof err), -1); /* buffered */
    plant_outputs(s, Y, NULL, 4);
    assert_int_equal(plant_set_model(s, &m2, h, err, sizeof err), 0);
    /* the reference: the same three steps with m1, then the state into a fresh m2 plant is
     * not accessible -- compare against the explicit RK4 map instead */
    double x[2] = {0, 0};
    for (int k = 0; k < 3; k++) {
        double hA[4], t[2];
        for (int i = 0; i < 4; i++)
            hA[i] = h * A1[i];
        /* Phi x + Gamma u with the Horner form of plant.h, by brute force on 2x2 */
        double M[4] = {1, 0, 0, 1}, T[4];
        const double dv[3] = {4, 3, 2};
        for (int j = 0; j < 3; j++) {
            for (int r = 0; r < 2; r++)
                for (int c = 0; c < 2; c++)
                    T[r * 2 + c] = (r == c) + (hA[r * 2] * M[c] + hA[r * 2 + 1] * M[2 + c]) / dv[j];
            memcpy(M, T, sizeof M);
        }
        double Phi[4];
        for (int r = 0; r < 2; r++)
            for (int c = 0; c < 2; c++)
                Phi[r * 2 + c] = (r == c) + hA[r * 2] * M[c] + hA[r * 2 + 1] * M[2 + c];
        double G0 = h * (M[0] * B[0] + M[1] * B[1]), G1 = h * (M[2] * B[0] + M[3] * B[1]);
        t[0] = Phi[0] * x[0] + Phi[1] * x[1] + G0 * u;
        t[1] = Phi[2] * x[0] + Phi[3] * x[1] + G1 * u;
        memcpy(x, t, sizeof x);
    }
    /* the next sample's output uses the new C, D on the kept state */
    plant_step(s, &u);
    plant_outputs(s, Y, NULL, 4);
    /* the plant's RK4 map vs the same Horner form here, summed in another order */
    assert_close(Y[0], C2[0] * x[0] + C2[1] * x[1] + D2[0] * u, 1e-12, 0);
    plant_destroy(s);
    plant_destroy(ref);
    /* modal form: refused */
    assert_int_equal(plant_create(&s, &m1, h, 4, 0, err, sizeof err), 0);
    if (plant_is_modal(s))
        assert_int_equal(plant_set_model(s, &m2, h, err, sizeof err), -1);
    plant_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_act_map),
        cmocka_unit_test(test_summarize),
        cmocka_unit_test(test_frf_margins),
        cmocka_unit_test(test_sigma),
        cmocka_unit_test(test_set_model),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
