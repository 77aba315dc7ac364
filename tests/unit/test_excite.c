/* test_excite.c -- the excitation library: exact derivatives of every type, fades, windows,
 * Schroeder crest factor, multichannel orthogonality, white-noise band and RMS, doublet and
 * pulse shapes, spec errors, input files and their strict check. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "excite.h"
#include "rng.h"
#include "util.h"
#include "testutil.h"

/* n samples of generator g into p, r, a (allocated; the caller frees). */
static void run_gen(exc_gen *g, size_t n, double **p, double **r, double **a)
{
    *p = malloc(n * sizeof **p);
    *r = malloc(n * sizeof **r);
    *a = malloc(n * sizeof **a);
    assert_non_null(*p);
    assert_non_null(*r);
    assert_non_null(*a);
    for (size_t k = 0; k < n; k++)
        exc_next(g, &(*p)[k], &(*r)[k], &(*a)[k]);
}

/* 1 if sample k is within 2 steps of a kink: one of kinks[0..nk) (s), or of off + m per
 * (s, m = 0, 1, ...; per = 0 for none). */
static int near_kink(size_t k, double h, const double *kinks, int nk, double per, double off)
{
    double t = (double)k * h;
    for (int i = 0; i < nk; i++)
        if (fabs(t - kinks[i]) <= 2.5 * h)
            return 1;
    if (per > 0) {
        double m = floor((t - off) / per + 0.5);
        if (fabs(t - off - m * per) <= 2.5 * h)
            return 1;
    }
    return 0;
}

/* Rate and acceleration of target chan of spec (a 2 s run) must be the derivatives of
 * position: central differences at a fine step agree to O(h^2), except at the samples next
 * to the given kinks (where the signal is not twice differentiable). */
static void check_derivs(const char *spec, int chan, const double *kinks, int nk, double per,
                         double off)
{
    const double h = 1e-5;
    const size_t n = 200000; /* 2 s */
    exc_gen g[EXC_MAX_TARGETS];
    char err[UTIL_ERRLEN];
    int m = exc_parse_all(g, EXC_MAX_TARGETS, spec, 2.0, h, 7, err, sizeof err);
    if (m < 1)
        fail_msg("%s: %s", spec, err);
    assert_true(chan < m);
    double *p, *r, *a;
    run_gen(&g[chan], n, &p, &r, &a);
    double rmax = 0, amax = 0, er = 0, ea = 0;
    for (size_t k = 1; k + 1 < n; k++) {
        rmax = fmax(rmax, fabs(r[k]));
        amax = fmax(amax, fabs(a[k]));
        if (near_kink(k, h, kinks, nk, per, off))
            continue;
        er = fmax(er, fabs((p[k + 1] - p[k - 1]) / (2 * h) - r[k]));
        ea = fmax(ea, fabs((r[k + 1] - r[k - 1]) / (2 * h) - a[k]));
    }
    if (er > 1e-5 * rmax || ea > 1e-5 * amax || rmax == 0)
        fail_msg("%s [%d]: derivative errors %g (of %g), %g (of %g)", spec, chan, er, rmax, ea, amax);
    free(p);
    free(r);
    free(a);
    for (int j = 0; j < m; j++)
        exc_free(&g[j]);
}

static void test_derivatives(void **state)
{
    check_derivs("logsweep:HT:0.3:0.5-25", 0, NULL, 0, 0, 0);
    check_derivs("linsweep:FLAP:1:1-30", 0, NULL, 0, 0, 0);
    check_derivs("sine:RCV:0.5:7.5", 0, NULL, 0, 0, 0);
    check_derivs("noise:HT:0.2:0.5-25", 0, NULL, 0, 0, 0);
    check_derivs("multisine:HT:0.2:0.5-25", 0, NULL, 0, 0, 0);
    check_derivs("randms:HT:0.2:0.5-25", 0, NULL, 0, 0, 0);
    check_derivs("multisine:HT+FLAP:0.2:1-30", 0, NULL, 0, 0, 0);
    check_derivs("multisine:HT+FLAP:0.2:1-30", 1, NULL, 0, 0, 0);
    check_derivs("sine:NIBAFTZ:0.05:3:start=0.25:dur=1.5", 0, (double[]){0.25, 1.75}, 2, 0, 0);
    /* triangle: exact slope between the corners at (2m+1)/(4F) */
    check_derivs("triangle:HT:1:7.5", 0, NULL, 0, 1 / 15.0, 1 / 30.0);
    /* faded: product rule, exact except where the taper's second derivative jumps */
    check_derivs("logsweep:HT:0.3:0.5-25:fade=0.4", 0, (double[]){0.4, 1.6}, 2, 0, 0);
    check_derivs("linsweep:FLAP:1:1-30:start=0.2:dur=1.5:fade=0.3", 0,
                 (double[]){0.2, 0.5, 1.4, 1.7}, 4, 0, 0);
    check_derivs("noise:HT:0.2:0.5-25:fade=0.5", 0, (double[]){0.5, 1.5}, 2, 0, 0);
    check_derivs("multisine:HT+FLAP:0.2:1-30:fade=1", 1, (double[]){1.0}, 1, 0, 0);
    check_derivs("triangle:HT:1:7.5:fade=0.5", 0, (double[]){0.5, 1.5}, 2, 1 / 15.0, 1 / 30.0);
    check_derivs("square:HT:1:4:fade=0.5", 0, (double[]){0.5, 1.5}, 2, 1 / 8.0, 0);
}

/* Discontinuous types: rate and acceleration zero everywhere (no fade). */
static void test_piecewise_zero_derivatives(void **state)
{
    const char *specs[] = {"square:HT:1:4", "doublet:RCV:1:0.2", "pulse:FLAP:1:0.1:start=0.5"};
    char err[UTIL_ERRLEN];
    for (size_t s = 0; s < sizeof specs / sizeof specs[0]; s++) {
        exc_gen g;
        assert_int_equal(exc_parse(&g, specs[s], 2.0, 1e-3, 0, err, sizeof err), 0);
        double pmax = 0;
        for (int k = 0; k < 2000; k++) {
            double p, r, a;
            exc_next(&g, &p, &r, &a);
            assert_true(r == 0 && a == 0);
            pmax = fmax(pmax, fabs(p));
        }
        assert_true(pmax == 1);
        exc_free(&g);
    }
}

static void test_sweep_shape(void **state)
{
    exc_gen g;
    char err[UTIL_ERRLEN];
    const double h = 1e-3;
    /* log sweep over the first 5 s of a 10 s run, then zero (the old positional DURATION) */
    assert_int_equal(exc_parse(&g, "logsweep:HT:0.3:0.5-25:5", 10.0, h, 0, err, sizeof err), 0);
    assert_float_equal(g.duration, 5, 0);
    double pmax = 0, p, r, a;
    for (int k = 0; k < 10000; k++) {
        exc_next(&g, &p, &r, &a);
        if (k < 5000)
            pmax = fmax(pmax, fabs(p));
        else
            assert_true(p == 0 && r == 0 && a == 0);
    }
    /* a sampled crest never passes the amplitude and, over 2500+ cycles, lands within
     * ~1e-9 of it here; 3e-4 relative (the old 1e-4 deg) allows a coarser sampling */
    assert_close(pmax, 0.3, 3e-4, 0);
    exc_free(&g);
    /* instantaneous frequency at the start: rate/amp at t=0 = 2 pi f0 */
    assert_int_equal(exc_parse(&g, "logsweep:HT:0.3:0.5-25", 10.0, h, 0, err, sizeof err), 0);
    assert_string_equal(g.target, "HT");
    assert_string_equal(g.surface, "HT"); /* the old name of the field */
    exc_next(&g, &p, &r, &a);
    assert_close(r, 0.3 * 2 * M_PI * 0.5, 1e-12, 0); /* the analytic rate at t = 0 */
    exc_free(&g);
}

/* start= and dur= (and the positional DURATION) place the signal; zero outside. */
static void test_windows(void **state)
{
    const double h = 1e-3;
    char err[UTIL_ERRLEN];
    const char *specs[] = {"sine:HT:0.5:5:start=1:dur=2", "sine:HT:0.5:5:dur=2:start=1"};
    for (int s = 0; s < 2; s++) {
        exc_gen g;
        assert_int_equal(exc_parse(&g, specs[s], 4.0, h, 0, err, sizeof err), 0);
        for (int k = 0; k < 4000; k++) {
            double p, r, a;
            exc_next(&g, &p, &r, &a);
            if (k < 1000 || k >= 3000) {
                assert_true(p == 0 && r == 0 && a == 0);
            } else {
                double tau = (double)(k - 1000) * h;
                /* the generator's phase accumulates over the window: a few ulps of the
                 * phase (~60 rad) times the amplitude; relative to the amplitudes */
                assert_close_s(p, 0.5 * sin(2 * M_PI * 5 * tau), 1e-12, 0.5);
                assert_close_s(r, 0.5 * 2 * M_PI * 5 * cos(2 * M_PI * 5 * tau), 1e-11,
                               0.5 * 2 * M_PI * 5);
            }
        }
        exc_free(&g);
    }
    /* start rounds up to the next sample; the default dur runs to the end of the run */
    exc_gen g;
    assert_int_equal(exc_parse(&g, "pulse:HT:2:0.0105:start=0.0105", 0.1, h, 0, err, sizeof err), 0);
    assert_int_equal(g.kstart, 11);
    assert_int_equal(g.nwidth, 11);
    assert_int_equal(g.nwin, 100 - 11);
    for (int k = 0; k < 100; k++) {
        double p, r, a;
        exc_next(&g, &p, &r, &a);
        assert_true(p == ((k >= 11 && k < 22) ? 2 : 0));
    }
    exc_free(&g);
    /* a multisine in a window is periodic in its own duration */
    assert_int_equal(exc_parse(&g, "multisine:FLAP:0.3:1-20:start=2:dur=4", 10.0, h, 0, err,
                               sizeof err), 0);
    assert_int_equal(g.nsamp, 4000);
    double sum2 = 0;
    for (int k = 0; k < 10000; k++) {
        double p, r, a;
        exc_next(&g, &p, &r, &a);
        if (k < 2000 || k >= 6000)
            assert_true(p == 0 && r == 0 && a == 0);
        sum2 += p * p;
    }
    assert_close(sqrt(sum2 / 4000), 0.3, 1e-11, 0); /* a 4000-term sum: ~1e-13 relative */
    exc_free(&g);
}

/* A fade starts the signal at zero (with zero rate), ends it near zero, leaves the middle
 * untouched, and keeps it zero outside the window. */
static void test_fade(void **state)
{
    const double h = 1e-3, F = 0.5;
    const char *pairs[][2] = {
        {"multisine:HT:0.2:1-30:start=1:dur=4:fade=0.5", "multisine:HT:0.2:1-30:start=1:dur=4"},
        {"square:FLAP:1:3:start=1:dur=4:fade=0.5", "square:FLAP:1:3:start=1:dur=4"},
        {"logsweep:RCV:1:1-30:start=1:dur=4:fade=0.5", "logsweep:RCV:1:1-30:start=1:dur=4"},
    };
    char err[UTIL_ERRLEN];
    for (size_t s = 0; s < sizeof pairs / sizeof pairs[0]; s++) {
        exc_gen g, u;
        assert_int_equal(exc_parse(&g, pairs[s][0], 6.0, h, 3, err, sizeof err), 0);
        assert_int_equal(exc_parse(&u, pairs[s][1], 6.0, h, 3, err, sizeof err), 0);
        for (int k = 0; k < 6000; k++) {
            double p, r, a, up, ur, ua;
            exc_next(&g, &p, &r, &a);
            exc_next(&u, &up, &ur, &ua);
            double tau = (double)(k - 1000) * h;
            if (k < 1000 || k >= 5000)
                assert_true(p == 0 && r == 0 && a == 0);
            else if (k == 1000)
                assert_true(p == 0 && r == 0);
            else if (k == 4999) /* tau = D - h: w = (1 - cos(pi h/F))/2 */
                assert_true(fabs(p) <= fabs(up) * 0.5 * (1 - cos(M_PI * h / F)) * (1 + 1e-9));
            else if (tau >= F && tau <= 4 - F)
                assert_true(p == up && r == ur && a == ua);
            else
                assert_true(fabs(p) <= fabs(up));
        }
        exc_free(&g);
        exc_free(&u);
    }
    /* fade up to half the duration is allowed */
    exc_gen g;
    assert_int_equal(exc_parse(&g, "sine:HT:1:5:dur=2:fade=1", 6.0, h, 0, err, sizeof err), 0);
    exc_free(&g);
}

/* Square, triangle, doublet and pulse shapes. */
static void test_shapes(void **state)
{
    const double h = 1e-3;
    char err[UTIL_ERRLEN];
    exc_gen g;
    double p, r, a;
    /* square at 5 Hz: +A for the first half period (100 samples), -A for the next */
    assert_int_equal(exc_parse(&g, "square:HT:0.7:5", 1.0, h, 0, err, sizeof err), 0);
    for (int k = 0; k < 1000; k++) {
        exc_next(&g, &p, &r, &a);
        int ph = k % 200;
        if (ph != 0 && ph != 100)
            assert_true(p == (ph < 100 ? 0.7 : -0.7));
    }
    exc_free(&g);
    /* triangle at 5 Hz: 0 at 0, +A at 50, 0 at 100, -A at 150 samples; slope 4 A F */
    assert_int_equal(exc_parse(&g, "triangle:HT:0.7:5", 1.0, h, 0, err, sizeof err), 0);
    for (int k = 0; k < 1000; k++) {
        exc_next(&g, &p, &r, &a);
        double want = 0.7 * (2 / M_PI) * asin(sin(2 * M_PI * 5 * (double)k * h));
        /* asin(sin x) near the crest is ill-conditioned (~sqrt(eps)): 1e-9 of the
         * amplitude; the slope is exact but for the rounding of 4 A F */
        assert_close_s(p, want, 1e-9 / 0.7, 0.7);
        int ph = k % 200;
        if (ph != 50 && ph != 150)
            assert_close(r, (ph < 50 || ph > 150 ? 4 : -4) * 0.7 * 5, 1e-13, 0);
        assert_true(a == 0);
    }
    exc_free(&g);
    /* doublet: +A for W = 0.1 s, -A for W, then zero */
    assert_int_equal(exc_parse(&g, "doublet:RCV:1.5:0.1", 1.0, h, 0, err, sizeof err), 0);
    for (int k = 0; k < 1000; k++) {
        exc_next(&g, &p, &r, &a);
        assert_true(p == (k < 100 ? 1.5 : k < 200 ? -1.5 : 0));
        assert_true(r == 0 && a == 0);
    }
    exc_free(&g);
    /* pulse from t = 0.5 s for 0.05 s */
    assert_int_equal(exc_parse(&g, "pulse:FLAP:0.25:0.05:start=0.5", 1.0, h, 0, err, sizeof err), 0);
    for (int k = 0; k < 1000; k++) {
        exc_next(&g, &p, &r, &a);
        assert_true(p == (k >= 500 && k < 550 ? 0.25 : 0));
    }
    exc_free(&g);
}

/* Schroeder multisine: RMS exact, crest factor low for a wide band (random phases are
 * much worse), deterministic. */
static void test_schroeder(void **state)
{
    const double T = 10, h = 1e-3;
    const char *specs[] = {"multisine:HT:1:0.1-50", "multisine:HT:1:1-200", "multisine:HT:1:0.5-25",
                           "randms:HT:1:0.1-50"};
    char err[UTIL_ERRLEN];
    double crest[4];
    for (int s = 0; s < 4; s++) {
        exc_gen g;
        assert_int_equal(exc_parse(&g, specs[s], T, h, 5, err, sizeof err), 0);
        double pk = 0, sum2 = 0;
        for (int k = 0; k < 10000; k++) {
            double p, r, a;
            exc_next(&g, &p, &r, &a);
            pk = fmax(pk, fabs(p));
            sum2 += p * p;
        }
        double rms = sqrt(sum2 / 10000);
        assert_close(rms, 1, 1e-9, 0); /* a 10000-term sum of the scaled lines: ~1e-12 */
        crest[s] = pk / rms;
        print_message("%s: %zu lines, crest factor %.3f\n", specs[s], g.nlines, crest[s]);
        exc_free(&g);
    }
    /* Schroeder's phases give about 1.67 for a band from the first line k = 1, and 1.75 to
     * 1.85 for a band-pass set of lines (a sine is 1.41, Gaussian noise 3 to 4) */
    assert_true(crest[0] < 1.7);
    assert_true(crest[1] < 1.85);
    assert_true(crest[2] < 1.8);
    assert_true(crest[3] > 2.5); /* random phases */
    /* deterministic: the seed does not matter */
    exc_gen g1, g2;
    assert_int_equal(exc_parse(&g1, specs[0], T, h, 1, err, sizeof err), 0);
    assert_int_equal(exc_parse(&g2, specs[0], T, h, 2, err, sizeof err), 0);
    assert_memory_equal(g1.wave, g2.wave, 3 * g1.nsamp * sizeof(double));
    exc_free(&g1);
    exc_free(&g2);
}

/* Plain DFT of x[0..N) at every bin 0..N/2 into re[], im[] (N/2 + 1 each). */
static void dft(const double *x, size_t N, double *re, double *im)
{
    double *c = malloc(N * sizeof *c), *s = malloc(N * sizeof *s);
    assert_non_null(c);
    assert_non_null(s);
    for (size_t n = 0; n < N; n++) {
        c[n] = cos(2 * M_PI * (double)n / (double)N);
        s[n] = sin(2 * M_PI * (double)n / (double)N);
    }
    for (size_t k = 0; k <= N / 2; k++) {
        double sr = 0, si = 0;
        for (size_t n = 0, idx = 0; n < N; n++, idx = (idx + k) % N) {
            sr += x[n] * c[idx];
            si -= x[n] * s[idx];
        }
        re[k] = sr;
        im[k] = si;
    }
    free(c);
    free(s);
}

/* MultiSine MultiChannel: lines dealt out in turn; over one period each target's spectrum
 * is flat on its own lines and zero elsewhere, and every cross-spectrum is zero. */
static void test_multichannel(void **state)
{
    const double T = 4, h = 1e-3, A = 0.2;
    const size_t N = 4000, nb = N / 2 + 1;
    const char *spec = "multisine:HT+FLAP:0.2:1-30";
    char err[UTIL_ERRLEN];
    exc_gen g[4];
    assert_int_equal(exc_parse_all(g, 4, spec, T, h, 0, err, sizeof err), 2);
    assert_string_equal(g[0].target, "HT");
    assert_string_equal(g[1].target, "FLAP");
    assert_int_equal(g[0].chan, 0);
    assert_int_equal(g[1].chan, 1);
    assert_int_equal(g[0].nchan, 2);
    /* lines k = 4..120 (1..30 Hz at 0.25 Hz): HT gets 4, 6, ..., 120; FLAP 5, 7, ..., 119 */
    assert_int_equal(g[0].nlines, 59);
    assert_int_equal(g[1].nlines, 58);
    double *x[2], *re[2], *im[2];
    for (int j = 0; j < 2; j++) {
        double *r, *a;
        run_gen(&g[j], N, &x[j], &r, &a);
        free(r);
        free(a);
        re[j] = malloc(nb * sizeof(double));
        im[j] = malloc(nb * sizeof(double));
        dft(x[j], N, re[j], im[j]);
        double sum2 = 0;
        for (size_t n = 0; n < N; n++)
            sum2 += x[j][n] * x[j][n];
        assert_close(sqrt(sum2 / (double)N), A, 1e-11, 0); /* each target's RMS is AMP */
    }
    double worst_cross = 0, worst_flat = 0, worst_off = 0, xcorr = 0;
    for (size_t k = 0; k < nb; k++) {
        int owner = (k >= 4 && k <= 120) ? (int)(k % 2) : -1; /* HT even, FLAP odd */
        for (int j = 0; j < 2; j++) {
            double mag = hypot(re[j][k], im[j][k]);
            double line = (double)N * A * sqrt(2.0 / (double)g[j].nlines) / 2; /* |X| of a line */
            if (owner == j)
                worst_flat = fmax(worst_flat, fabs(mag / line - 1));
            else
                worst_off = fmax(worst_off, mag / line);
        }
        if (owner >= 0) {
            /* S_ab = X_a conj(X_b), relative to the line's power */
            double cr = re[0][k] * re[1][k] + im[0][k] * im[1][k];
            double ci = im[0][k] * re[1][k] - re[0][k] * im[1][k];
            double pw = fmax(re[0][k] * re[0][k] + im[0][k] * im[0][k],
                             re[1][k] * re[1][k] + im[1][k] * im[1][k]);
            worst_cross = fmax(worst_cross, hypot(cr, ci) / pw);
        }
    }
    for (size_t n = 0; n < N; n++)
        xcorr += x[0][n] * x[1][n];
    print_message("two-target multisine: |S_ab|/S_line <= %.2e, flatness %.2e, off-line %.2e, "
                  "sum x_a x_b / N = %.2e\n", worst_cross, worst_flat, worst_off, xcorr / (double)N);
    assert_true(worst_cross < 1e-9);
    assert_true(worst_flat < 1e-9);
    assert_true(worst_off < 1e-9);
    assert_close_s(xcorr / (double)N, 0.0, 1e-10, A * A); /* rounding of a 4000-term sum */
    for (int j = 0; j < 2; j++) {
        free(x[j]);
        free(re[j]);
        free(im[j]);
        exc_free(&g[j]);
    }
    /* three targets, and randms: the same dealing; the three lines of 0.25-0.75 Hz go round */
    assert_int_equal(exc_parse_all(g, 4, "randms:HT+FLAP+RCV:0.1:0.25-0.75", T, h, 9, err,
                                   sizeof err), 3);
    for (int j = 0; j < 3; j++) {
        assert_int_equal(g[j].nlines, 1);
        assert_close(g[j].w[0], 2 * M_PI * (1 + j) / T, 1e-14, 0);
        exc_free(&g[j]);
    }
    /* exc_parse refuses several targets, pointing to exc_parse_all */
    char err2[UTIL_ERRLEN] = "";
    assert_int_equal(exc_parse(g, spec, T, h, 0, err2, sizeof err2), -1);
    assert_non_null(strstr(err2, "exc_parse_all"));
    assert_non_null(strstr(err2, spec));
    assert_int_equal(exc_parse_all(g, 1, spec, T, h, 0, err2, sizeof err2), -1);
    assert_non_null(strstr(err2, "room for 1"));
    /* and a single target works through either */
    assert_int_equal(exc_parse_all(g, 4, "sine:HT:1:2", T, h, 0, err, sizeof err), 1);
    exc_free(&g[0]);
}

/* Band-limited white noise: RMS exactly AMP, no power outside the band, seeded, random
 * (Rayleigh) line amplitudes. */
static void test_noise(void **state)
{
    exc_gen g, g2;
    char err[UTIL_ERRLEN];
    const double T = 8.0, h = 1e-3;
    const size_t n = 8000, nb = n / 2 + 1;
    assert_int_equal(exc_parse(&g, "noise:FLAP:0.2:1-20", T, h, 42, err, sizeof err), 0);
    assert_int_equal(exc_parse(&g2, "noise:FLAP:0.2:1-20", T, h, 42, err, sizeof err), 0);
    assert_int_equal(g.nlines, (size_t)(20 * 8 - 8 + 1)); /* lines k/T from 1 to 20 Hz */
    double *x = malloc(n * sizeof *x), sum = 0, sum2 = 0, maxdiff = 0, pmax = 0;
    for (size_t k = 0; k < n; k++) {
        double p, r, a, p2, r2, a2;
        exc_next(&g, &p, &r, &a);
        exc_next(&g2, &p2, &r2, &a2);
        assert_true(p == p2 && r == r2 && a == a2); /* same seed, same signal */
        double t = (double)k * h, direct = 0;
        for (size_t i = 0; i < g.nlines; i++)
            direct += g.a[i] * sin(g.w[i] * t + g.phase[i]);
        maxdiff = fmax(maxdiff, fabs(direct - p));
        pmax = fmax(pmax, fabs(p));
        x[k] = p;
        sum += p;
        sum2 += p * p;
    }
    /* the generator's table vs a direct sum of 153 sines with phases up to ~1e3 rad: a few
     * ulps of the phase times the line amplitudes, ~1e-12 of the peak; 1e-10 leaves margin */
    assert_close_s(maxdiff, 0.0, 1e-10, pmax);
    /* whole periods of every line: the mean is zero to the rounding of the sum */
    assert_close_s(sum / (double)n, 0.0, 1e-9, pmax);
    assert_close(sqrt(sum2 / (double)n), 0.2, 1e-9, 0);
    /* power outside bins 8..160 */
    double *re = malloc(nb * sizeof *re), *im = malloc(nb * sizeof *im), in = 0, out = 0;
    dft(x, n, re, im);
    for (size_t k = 0; k < nb; k++) {
        double pw = re[k] * re[k] + im[k] * im[k];
        if (k >= 8 && k <= 160)
            in += pw;
        else
            out += pw;
    }
    print_message("white noise: power outside the band %.2e of the total\n", out / (in + out));
    assert_true(out < 1e-6 * (in + out));
    /* the line amplitudes are random: mean a^2 / (mean a)^2 is 4/pi for Rayleigh, 1 if flat */
    double m1 = 0, m2 = 0;
    for (size_t i = 0; i < g.nlines; i++) {
        m1 += g.a[i];
        m2 += g.a[i] * g.a[i];
    }
    m1 /= (double)g.nlines;
    m2 /= (double)g.nlines;
    print_message("white noise: mean a^2/(mean a)^2 = %.3f (Rayleigh 1.273)\n", m2 / (m1 * m1));
    assert_true(m2 / (m1 * m1) > 1.1 && m2 / (m1 * m1) < 1.5);
    exc_free(&g);
    /* another seed, another signal; and noise and randms draw from different streams */
    assert_int_equal(exc_parse(&g, "noise:FLAP:0.2:1-20", T, h, 43, err, sizeof err), 0);
    assert_true(g.phase[0] != g2.phase[0]);
    exc_free(&g);
    assert_int_equal(exc_parse(&g, "randms:FLAP:0.2:1-20", T, h, 42, err, sizeof err), 0);
    assert_true(fmod(g.phase[0] - g2.phase[0], 2 * M_PI) != 0);
    exc_free(&g);
    exc_free(&g2);
    free(x);
    free(re);
    free(im);
}

/* randms is the old `noise`: equal amplitudes, phases uniform from the seed's stream. */
static void test_randms(void **state)
{
    exc_gen g;
    char err[UTIL_ERRLEN];
    const double T = 8.0, h = 1e-3;
    assert_int_equal(exc_parse(&g, "randms:FLAP:0.2:1-20", T, h, 42, err, sizeof err), 0);
    assert_int_equal(g.nlines, 153);
    rng r;
    rng_seed(&r, 42 ^ 0x6578636974650000ULL);
    for (size_t i = 0; i < g.nlines; i++) {
        assert_true(g.phase[i] == 2 * M_PI * rng_uniform(&r));
        assert_true(g.a[i] == 0.2 * sqrt(2.0 / 153));
        assert_close(g.w[i], 2 * M_PI * (double)(8 + i) / T, 1e-14, 0);
    }
    double sum2 = 0, maxdiff = 0, pmax = 0;
    for (size_t k = 0; k < 8000; k++) {
        double p, ra, a, t = (double)k * h, direct = 0;
        exc_next(&g, &p, &ra, &a);
        for (size_t i = 0; i < g.nlines; i++)
            direct += g.a[i] * sin(g.w[i] * t + g.phase[i]);
        maxdiff = fmax(maxdiff, fabs(direct - p));
        pmax = fmax(pmax, fabs(p));
        sum2 += p * p;
    }
    assert_close_s(maxdiff, 0.0, 1e-10, pmax); /* as in test_noise */
    assert_close(sqrt(sum2 / 8000), 0.2, 1e-9, 0);
    exc_free(&g);
}

/* A bad spec: -1, and a message naming the spec and the field. */
static void bad_spec(const char *spec, const char *want)
{
    exc_gen g[EXC_MAX_TARGETS];
    char err[UTIL_ERRLEN] = "", quoted[256];
    int rc = exc_parse_all(g, EXC_MAX_TARGETS, spec, 10, 1e-3, 0, err, sizeof err);
    for (int j = 0; j < rc; j++)
        exc_free(&g[j]);
    if (rc != -1)
        fail_msg("'%s': accepted (%d generators)", spec, rc);
    snprintf(quoted, sizeof quoted, "excitation '%s': ", spec);
    if (!strstr(err, want) || strncmp(err, quoted, strlen(quoted)))
        fail_msg("'%s': message '%s' lacks '%s'", spec, err, want);
}

static void test_bad_specs(void **state)
{
    bad_spec("logsweep:HT:0.3", "expected TYPE:SURFACE:AMP:BAND");
    bad_spec("logsweep:HT:0.3", "TYPE:TARGET:AMP:PARAMS");
    bad_spec("chirp:HT:0.3:1-2", "unknown type 'chirp'");
    bad_spec("sine::0.3:5", "target '' is empty");
    bad_spec("multisine:HT+:0.3:1-20", "target 'HT+': an empty name");
    bad_spec("sine:H T:0.3:5", "target 'H T'");
    bad_spec("sine:ABCDEFGHIJKLMNOP:0.3:5", "longer than 15");
    bad_spec("logsweep:HT+FLAP:0.3:1-20", "logsweep takes one target");
    bad_spec("noise:HT+FLAP:0.3:1-20", "noise takes one target");
    bad_spec("multisine:HT+HT:0.3:1-20", "'HT' is named twice");
    bad_spec("logsweep:HT:abc:1-2", "amplitude 'abc'");
    bad_spec("logsweep:HT:-0.3:1-2", "amplitude '-0.3' is not a non-negative number");
    bad_spec("sine:HT::5", "amplitude ''");
    bad_spec("logsweep:HT:0.3:5-2", "band '5-2'");
    bad_spec("multisine:HT:0.3:5-5", "band '5-5'");
    bad_spec("logsweep:HT:0.3:0-2", "band '0-2'");
    bad_spec("logsweep:HT:0.3:1-600", "band '1-600': 600 Hz is at or above the Nyquist");
    bad_spec("square:HT:0.3:500", "frequency '500': 500 Hz is at or above the Nyquist");
    bad_spec("sine:HT:0.3:-1", "frequency '-1'");
    bad_spec("doublet:HT:1:0", "width '0'");
    bad_spec("pulse:HT:1:1e-4", "width '1e-4' is shorter than one step");
    bad_spec("doublet:HT:1:6", "width '6': the doublet lasts 12 s, longer than its duration 10 s");
    bad_spec("pulse:HT:1:3:dur=2", "longer than the pulse's duration");
    bad_spec("linsweep:HT:0.3:1-2:-4", "duration '-4'");
    bad_spec("linsweep:HT:0.3:1-2:dur=20", "option 'dur=20': start + duration = 20 s runs past the end of the run (10 s)");
    bad_spec("linsweep:HT:0.3:1-2:start=5:dur=6", "option 'dur=6': start + duration = 11 s runs past");
    bad_spec("sine:HT:0.3:5:start=10", "option 'start=10': at or after the end of the run");
    bad_spec("sine:HT:0.3:5:start=-1", "option 'start=-1'");
    bad_spec("sine:HT:0.3:5:dur=0", "option 'dur=0'");
    bad_spec("sine:HT:0.3:5:foo=1", "option 'foo=1': unknown key 'foo'");
    bad_spec("sine:HT:0.3:5:2:fade", "option 'fade' is not KEY=VALUE");
    bad_spec("sine:HT:0.3:5:dur=2:dur=3", "option 'dur=3': 'dur' given twice (here and in 'dur=2')");
    bad_spec("sine:HT:0.3:5:2:dur=3", "option 'dur=3': 'dur' given twice (here and in '2')");
    bad_spec("linsweep:HT:0.3:1-2:20", "duration '20': start + duration = 20 s runs past");
    bad_spec("sine:HT:0.3:5:fade=6", "option 'fade=6': 6 s is longer than half the 10 s duration");
    bad_spec("sine:HT:0.3:5:dur=2:fade=1.5", "option 'fade=1.5': 1.5 s is longer than half the 2 s duration");
    bad_spec("sine:HT:0.3:5:fade=x", "option 'fade=x'");
    bad_spec("noise:HT:0.3:0.01-0.05", "band '0.01-0.05': no frequency line k/10 s");
    bad_spec("multisine:HT+FLAP+RCV+NIBAFTZ:0.3:0.1-0.3", "band '0.1-0.3': holds 3 lines k/10 s, fewer than the 4 targets");
    bad_spec("sine:HT:1:2:a:b:c:d:e:f:g:h:i", "more than 12 fields");
}

/* A temporary file holding text; its path in path[] (unlinked by the caller). */
static void write_tmp(char *path, const char *text)
{
    strcpy(path, "/tmp/sarec-exc-XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
    close(fd);
}

static void test_input_file(void **state)
{
    char path[64], err[UTIL_ERRLEN];
    write_tmp(path, "t,HT,FLAP\n0,0,1\n1,2,1\n2,0,-1\n");
    exc_file f;
    assert_int_equal(exc_file_load(&f, path, err, sizeof err), 0);
    assert_int_equal(f.ncol, 2);
    assert_int_equal(f.nrow, 3);
    double p, r;
    exc_file_eval(&f, 0, 0.25, &p, &r);
    /* linear interpolation between rows of ~1..2: a few ulps of the column's size */
    assert_close(p, 0.5, 1e-14, 0);
    assert_close(r, 2.0, 1e-14, 0);
    exc_file_eval(&f, 1, 1.5, &p, &r);
    assert_close_s(p, 0.0, 1e-14, 1.0);
    assert_close(r, -2.0, 1e-14, 0);
    exc_file_eval(&f, 0, 2.5, &p, &r);
    assert_true(p == 0 && r == 0);
    exc_file_free(&f);
    unlink(path);
}

/* A file of n rows from t0 every dt (the row at skip_t, if any, left out; one at extra_t
 * added), column HT = t; then exc_file_check against duration / rate, 0 or -1, message in
 * err. */
static int check_file(const char *head, size_t n, double t0, double dt, double skip_t,
                      double extra_t, double duration, double rate, char *err, size_t errlen)
{
    size_t cap = 64 + 40 * (n + 1);
    char *text = malloc(cap), path[64];
    size_t len = (size_t)snprintf(text, cap, "%s", head);
    for (size_t i = 0; i < n; i++) {
        double t = t0 + (double)i * dt;
        if (fabs(t - skip_t) < 1e-9)
            continue;
        if (extra_t > t - dt && extra_t < t)
            len += (size_t)snprintf(text + len, cap - len, "%.9f,%.9f\n", extra_t, extra_t);
        len += (size_t)snprintf(text + len, cap - len, "%.9f,%.9f\n", t, t);
    }
    write_tmp(path, text);
    free(text);
    exc_file f;
    assert_int_equal(exc_file_load(&f, path, err, errlen), 0);
    int rc = exc_file_check(&f, duration, rate, err, errlen);
    exc_file_free(&f);
    unlink(path);
    return rc;
}

static void test_file_check(void **state)
{
    char err[UTIL_ERRLEN];
    /* at the run's rate, 0 .. 1.999 s: covers every sample of a 2 s run at 1 kHz */
    assert_int_equal(check_file("t,HT\n", 2000, 0, 1e-3, -1, -1, 2, 1000, err, sizeof err), 0);
    /* too short: says by how much */
    assert_int_equal(check_file("t,HT\n", 1501, 0, 1e-3, -1, -1, 2, 1000, err, sizeof err), -1);
    print_message("%s\n", err);
    assert_non_null(strstr(err, "covers 0..1.5 s, the run lasts 2 s"));
    assert_non_null(strstr(err, "ends 0.499 s early"));
    /* starts late */
    assert_int_equal(check_file("t,HT\n", 2000, 0.5, 1e-3, -1, -1, 2, 1000, err, sizeof err), -1);
    assert_non_null(strstr(err, "covers 0.5..2.499 s, the run lasts 2 s: it starts 0.5 s late"));
    /* longer than the run, and starting before 0: fine */
    assert_int_equal(check_file("t,HT\n", 6000, -1, 1e-3, -1, -1, 2, 1000, err, sizeof err), 0);
    /* the wrong rate, coarser (200 Hz) or finer (4 kHz): interpolated, accepted */
    assert_int_equal(check_file("t,HT\n", 401, 0, 5e-3, -1, -1, 2, 1000, err, sizeof err), 0);
    assert_int_equal(check_file("t,HT\n", 8000, 0, 2.5e-4, -1, -1, 2, 1000, err, sizeof err), 0);
    /* a sampled file with a row missing, or a stray row */
    assert_int_equal(check_file("t,HT\n", 2000, 0, 1e-3, 1.0, -1, 2, 1000, err, sizeof err), -1);
    print_message("%s\n", err);
    assert_non_null(strstr(err, "rows are every 0.001 s, but the row after t = 0.999 s comes 0.002 s later"));
    assert_non_null(strstr(err, "missing rows"));
    assert_int_equal(check_file("t,HT\n", 401, 0, 5e-3, -1, 1.0004, 2, 1000, err, sizeof err), -1);
    assert_non_null(strstr(err, "stray row"));
    /* a breakpoint table: irregular, covering the run */
    char path[64];
    write_tmp(path, "t,HT\n0,0\n0.5,0\n0.6,1\n1.2,1\n1.21,-1\n1.5,-1\n1.55,0\n1.9,0.3\n1.95,0\n2,0\n");
    exc_file f;
    assert_int_equal(exc_file_load(&f, path, err, sizeof err), 0);
    assert_int_equal(exc_file_check(&f, 2, 1000, err, sizeof err), 0);
    assert_int_equal(exc_file_check(&f, 3, 1000, err, sizeof err), -1);
    assert_non_null(strstr(err, "covers 0..2 s, the run lasts 3 s"));
    assert_int_equal(exc_file_check(&f, 0, 1000, err, sizeof err), -1);
    exc_file_free(&f);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_derivatives),
        cmocka_unit_test(test_piecewise_zero_derivatives),
        cmocka_unit_test(test_sweep_shape),
        cmocka_unit_test(test_windows),
        cmocka_unit_test(test_fade),
        cmocka_unit_test(test_shapes),
        cmocka_unit_test(test_schroeder),
        cmocka_unit_test(test_multichannel),
        cmocka_unit_test(test_noise),
        cmocka_unit_test(test_randms),
        cmocka_unit_test(test_bad_specs),
        cmocka_unit_test(test_input_file),
        cmocka_unit_test(test_file_check),
    };
    return cmocka_run_group_tests_name("excite", tests, NULL, NULL);
}
