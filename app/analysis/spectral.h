/*
 * spectral.h -- windows and Welch-averaged auto and cross spectra, computed as
 * scipy.signal.welch / scipy.signal.csd compute them (scipy 1.10):
 *
 *   segments   x[s*step .. s*step+nfft), step = nfft - noverlap, s = 0 .. nseg-1,
 *              nseg = (n - noverlap) / step (integer division); a partial last
 *              segment is dropped (no padding, no boundary extension)
 *   per segment detrend (none, constant: minus the mean, linear: minus the
 *              least-squares line), then multiply by the window w
 *   spectra    X_k = sum_j w_j x_j e^{-2 pi i jk/nfft}; Pxy_k = conj(X_k) Y_k
 *   scaling    'density': Pxy / (fs sum_j w_j^2), averaged (mean) over segments
 *   one-sided  k = 0 .. nfft/2; every line but DC (and Nyquist for even nfft) doubled
 * Units: with x in U and fs in Hz, Pxx is in U^2/Hz at frequencies k fs / nfft Hz.
 *
 * Windows are periodic ("DFT-even", scipy.signal.get_window's default, fftbins=True):
 * the symmetric window of length nfft + 1 without its last point.
 *
 * Ownership: a spec_welch owns its window, FFTW plan and buffers; results go into
 * caller-owned arrays.  Not thread-safe (FFTW planning).  Failure: -1 with a one-line
 * message in err; nothing is written to the outputs then.
 */
#ifndef SAREC_SPECTRAL_H
#define SAREC_SPECTRAL_H

#include <stddef.h>

enum { SPEC_HANN, SPEC_HAMMING, SPEC_BLACKMAN, SPEC_BOXCAR };
enum { SPEC_DETREND_NONE, SPEC_DETREND_CONSTANT, SPEC_DETREND_LINEAR };

/* Window or detrend kind from its name ("hann", "hamming", "blackman", "boxcar";
 * "none", "constant", "linear"); 0, or -1 if unknown. */
int spec_window_parse(const char *name, int *kind);
int spec_detrend_parse(const char *name, int *kind);
const char *spec_window_name(int kind);
const char *spec_detrend_name(int kind);

/* The periodic window of kind and length n (>= 1) into w[n]. 0, or -1 for a bad kind. */
int spec_window(int kind, size_t n, double *w);

/* Remove the mean (constant) or the least-squares line (linear) from x[n] in place. */
void spec_detrend(int kind, double *x, size_t n);

typedef struct spec_welch spec_welch;

/* A Welch estimator: nfft >= 2 samples per segment, 0 <= noverlap < nfft, fs > 0 Hz. */
int spec_welch_create(spec_welch **out, size_t nfft, size_t noverlap, int window, int detrend,
                      double fs, char *err, size_t errlen);
void spec_welch_destroy(spec_welch *w);

/* Frequency lines (nfft / 2 + 1) and the frequency of line k (Hz). */
size_t spec_welch_nfreq(const spec_welch *w);
double spec_welch_freq(const spec_welch *w, size_t k);

/* Segments a signal of n samples gives (0 when n < nfft). */
size_t spec_welch_nseg(const spec_welch *w, size_t n);

/* One-sided PSD of x[n] into pxx[nfreq] (U^2/Hz).  -1 if n < nfft. */
int spec_welch_psd(spec_welch *w, const double *x, size_t n, double *pxx, char *err,
                   size_t errlen);

/* Auto spectra of x and y and their cross spectrum Pxy = E[conj(X) Y] (scipy's csd(x, y)),
 * one-sided, density scaling: pxx, pyy [nfreq], pxy [2 nfreq] as (re, im) pairs.  pxx may
 * be NULL to skip it.  -1 if n < nfft. */
int spec_welch_csd(spec_welch *w, const double *x, const double *y, size_t n, double *pxx,
                   double *pyy, double *pxy, char *err, size_t errlen);

#endif
