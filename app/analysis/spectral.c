/* spectral.c -- periodic windows and Welch auto/cross spectra with FFTW (see spectral.h). */
#include "sarec_engine.h"
#include "spectral.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <fftw3.h>

struct spec_welch {
    size_t nfft, noverlap, nfreq;
    int detrend;
    double fs;        /* Hz */
    double scale;     /* 1 / (fs sum w^2): density scaling, Hz^-1 */
    double *win;      /* nfft */
    double *buf;      /* nfft, FFT input (fftw_malloc) */
    fftw_complex *X;  /* nfreq, FFT of the x segment */
    fftw_complex *Y;  /* nfreq, FFT of the y segment */
    fftw_plan plan_x; /* buf -> X */
    fftw_plan plan_y; /* buf -> Y */
};

static const char *const WIN_NAMES[] = {"hann", "hamming", "blackman", "boxcar"};
static const char *const DT_NAMES[] = {"none", "constant", "linear"};

int spec_window_parse(const char *name, int *kind)
{
    for (int i = 0; i < 4; i++)
        if (name && !strcmp(name, WIN_NAMES[i])) {
            *kind = i;
            return 0;
        }
    return -1;
}

int spec_detrend_parse(const char *name, int *kind)
{
    for (int i = 0; i < 3; i++)
        if (name && !strcmp(name, DT_NAMES[i])) {
            *kind = i;
            return 0;
        }
    return -1;
}

const char *spec_window_name(int kind)
{
    return kind >= 0 && kind < 4 ? WIN_NAMES[kind] : "?";
}

const char *spec_detrend_name(int kind)
{
    return kind >= 0 && kind < 3 ? DT_NAMES[kind] : "?";
}

/* Periodic generalized cosine windows: w_j = sum_k (-1)^k a_k cos(2 pi k j / n). */
int spec_window(int kind, size_t n, double *w)
{
    double a[3] = {0, 0, 0};
    switch (kind) {
    case SPEC_HANN: a[0] = 0.5; a[1] = 0.5; break;
    case SPEC_HAMMING: a[0] = 0.54; a[1] = 0.46; break;
    case SPEC_BLACKMAN: a[0] = 0.42; a[1] = 0.5; a[2] = 0.08; break;
    case SPEC_BOXCAR:
        for (size_t j = 0; j < n; j++)
            w[j] = 1.0;
        return 0;
    default: return -1;
    }
    for (size_t j = 0; j < n; j++) {
        double t = 2.0 * M_PI * (double)j / (double)n;
        w[j] = a[0] - a[1] * cos(t) + a[2] * cos(2.0 * t);
    }
    return 0;
}

void spec_detrend(int kind, double *x, size_t n)
{
    if (kind == SPEC_DETREND_NONE || n == 0)
        return;
    double mean = 0;
    for (size_t j = 0; j < n; j++)
        mean += x[j];
    mean /= (double)n;
    if (kind == SPEC_DETREND_CONSTANT) {
        for (size_t j = 0; j < n; j++)
            x[j] -= mean;
        return;
    }
    /* least-squares line about the centre tm: x - mean - slope (t - tm) */
    double tm = 0.5 * (double)(n - 1), sxy = 0, sxx = 0;
    for (size_t j = 0; j < n; j++) {
        double d = (double)j - tm;
        sxy += d * (x[j] - mean);
        sxx += d * d;
    }
    double slope = sxx > 0 ? sxy / sxx : 0;
    for (size_t j = 0; j < n; j++)
        x[j] -= mean + slope * ((double)j - tm);
}

int spec_welch_create(spec_welch **out, size_t nfft, size_t noverlap, int window, int detrend,
                      double fs, char *err, size_t errlen)
{
    *out = NULL;
    if (nfft < 2 || nfft > ((size_t)1 << 26))
        return util_err(err, errlen, "block of %zu samples: must be 2 .. 2^26", nfft);
    if (noverlap >= nfft)
        return util_err(err, errlen, "overlap of %zu samples: must be less than the block (%zu)",
                        noverlap, nfft);
    if (!(fs > 0) || !isfinite(fs))
        return util_err(err, errlen, "sample rate %g Hz: must be > 0", fs);
    if (detrend < SPEC_DETREND_NONE || detrend > SPEC_DETREND_LINEAR)
        return util_err(err, errlen, "unknown detrend kind %d", detrend);
    spec_welch *w = calloc(1, sizeof *w);
    if (!w)
        return util_err(err, errlen, "out of memory");
    w->nfft = nfft;
    w->noverlap = noverlap;
    w->nfreq = nfft / 2 + 1;
    w->detrend = detrend;
    w->fs = fs;
    w->win = malloc(nfft * sizeof *w->win);
    w->buf = fftw_malloc(nfft * sizeof *w->buf);
    w->X = fftw_malloc(w->nfreq * sizeof *w->X);
    w->Y = fftw_malloc(w->nfreq * sizeof *w->Y);
    if (!w->win || !w->buf || !w->X || !w->Y) {
        spec_welch_destroy(w);
        return util_err(err, errlen, "out of memory for a block of %zu samples", nfft);
    }
    if (spec_window(window, nfft, w->win)) {
        spec_welch_destroy(w);
        return util_err(err, errlen, "unknown window kind %d", window);
    }
    double s2 = 0;
    for (size_t j = 0; j < nfft; j++)
        s2 += w->win[j] * w->win[j];
    w->scale = 1.0 / (fs * s2);
    w->plan_x = fftw_plan_dft_r2c_1d((int)nfft, w->buf, w->X, FFTW_ESTIMATE);
    w->plan_y = fftw_plan_dft_r2c_1d((int)nfft, w->buf, w->Y, FFTW_ESTIMATE);
    if (!w->plan_x || !w->plan_y) {
        spec_welch_destroy(w);
        return util_err(err, errlen, "FFTW could not plan a transform of %zu points", nfft);
    }
    *out = w;
    return 0;
}

void spec_welch_destroy(spec_welch *w)
{
    if (!w)
        return;
    if (w->plan_x)
        fftw_destroy_plan(w->plan_x);
    if (w->plan_y)
        fftw_destroy_plan(w->plan_y);
    fftw_free(w->buf);
    fftw_free(w->X);
    fftw_free(w->Y);
    free(w->win);
    free(w);
}

size_t spec_welch_nfreq(const spec_welch *w) { return w->nfreq; }

double spec_welch_freq(const spec_welch *w, size_t k)
{
    return (double)k * w->fs / (double)w->nfft;
}

size_t spec_welch_nseg(const spec_welch *w, size_t n)
{
    if (n < w->nfft)
        return 0;
    return (n - w->noverlap) / (w->nfft - w->noverlap);
}

/* Detrend and window segment s of x into buf, then transform it with plan. */
static void segment_fft(spec_welch *w, const double *x, size_t s, fftw_plan plan)
{
    const double *src = x + s * (w->nfft - w->noverlap);
    if (w->detrend == SPEC_DETREND_CONSTANT) { /* one pass: (x - mean) w */
        double mean = 0;
        for (size_t j = 0; j < w->nfft; j++)
            mean += src[j];
        mean /= (double)w->nfft;
        for (size_t j = 0; j < w->nfft; j++)
            w->buf[j] = (src[j] - mean) * w->win[j];
    } else {
        memcpy(w->buf, src, w->nfft * sizeof *w->buf);
        spec_detrend(w->detrend, w->buf, w->nfft);
        for (size_t j = 0; j < w->nfft; j++)
            w->buf[j] *= w->win[j];
    }
    fftw_execute(plan);
}

/* Average over nseg segments, density scaling, one-sided doubling of v[nfreq * stride]. */
static void finish(const spec_welch *w, double *v, size_t stride, size_t nseg)
{
    double f = w->scale / (double)nseg;
    size_t last = (w->nfft % 2 == 0) ? w->nfreq - 1 : w->nfreq; /* Nyquist not doubled */
    for (size_t k = 0; k < w->nfreq; k++) {
        double g = (k == 0 || k >= last) ? f : 2.0 * f;
        for (size_t c = 0; c < stride; c++)
            v[k * stride + c] *= g;
    }
}

int spec_welch_psd(spec_welch *w, const double *x, size_t n, double *pxx, char *err,
                   size_t errlen)
{
    size_t nseg = spec_welch_nseg(w, n);
    if (nseg == 0)
        return util_err(err, errlen, "%zu samples: shorter than one block of %zu", n, w->nfft);
    memset(pxx, 0, w->nfreq * sizeof *pxx);
    for (size_t s = 0; s < nseg; s++) {
        segment_fft(w, x, s, w->plan_x);
        for (size_t k = 0; k < w->nfreq; k++)
            pxx[k] += w->X[k][0] * w->X[k][0] + w->X[k][1] * w->X[k][1];
    }
    finish(w, pxx, 1, nseg);
    return 0;
}

int spec_welch_csd(spec_welch *w, const double *x, const double *y, size_t n, double *pxx,
                   double *pyy, double *pxy, char *err, size_t errlen)
{
    size_t nseg = spec_welch_nseg(w, n);
    if (nseg == 0)
        return util_err(err, errlen, "%zu samples: shorter than one block of %zu", n, w->nfft);
    if (pxx)
        memset(pxx, 0, w->nfreq * sizeof *pxx);
    memset(pyy, 0, w->nfreq * sizeof *pyy);
    memset(pxy, 0, 2 * w->nfreq * sizeof *pxy);
    for (size_t s = 0; s < nseg; s++) {
        segment_fft(w, x, s, w->plan_x);
        segment_fft(w, y, s, w->plan_y);
        for (size_t k = 0; k < w->nfreq; k++) {
            double xr = w->X[k][0], xi = w->X[k][1], yr = w->Y[k][0], yi = w->Y[k][1];
            if (pxx)
                pxx[k] += xr * xr + xi * xi;
            pyy[k] += yr * yr + yi * yi;
            pxy[2 * k] += xr * yr + xi * yi;     /* Re(conj(X) Y) */
            pxy[2 * k + 1] += xr * yi - xi * yr; /* Im(conj(X) Y) */
        }
    }
    if (pxx)
        finish(w, pxx, 1, nseg);
    finish(w, pyy, 1, nseg);
    finish(w, pxy, 2, nseg);
    return 0;
}
