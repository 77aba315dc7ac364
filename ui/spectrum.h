/*
 * spectrum.h -- the TUI's spectrum panel: a Welch PSD (app/analysis/spectral.h: Hann, 50 %
 * overlap, constant detrend, segments of about 2 s) of the most recent samples of a
 * scope's ring (up to SP_SPAN_S s), log magnitude against frequency 0..fmax Hz, drawn with
 * braille cells in UTF-8 and ASCII otherwise, the peak (largest line above SP_FMIN_HZ)
 * labelled with its frequency (parabolic interpolation of the log PSD around the largest
 * line).
 *
 * Ownership: sp_init allocates (the estimator, buffers), sp_free releases.  Failure: -1
 * with a message.
 */
#ifndef SAREC_UI_SPECTRUM_H
#define SAREC_UI_SPECTRUM_H

#include <stddef.h>
#include <stdint.h>

#include <curses.h>

#include "sarec_analysis.h"
#include "scope.h"

#define SP_SPAN_S 16.0     /* s of samples used (the ring holds SC_MAX_WINDOW_S) */
#define SP_FMIN_HZ 0.5     /* Hz: lines below are not candidates for the peak */
#define SP_PERIOD_S 0.5    /* s: recomputed at most this often */

typedef struct sp_view {
    spec_welch *w;
    size_t nfft, nfreq;
    double fs;             /* Hz */
    double *buf, *pxx;
    double fmax;           /* Hz shown */
    int valid;             /* pxx holds a spectrum of channel chan */
    int chan;
    uint64_t total;        /* scope samples when last computed */
    double when;           /* wall s of the last computation */
    size_t nseg, nsamp;    /* segments and samples of the shown spectrum */
    double peak_hz, peak;  /* Hz, U^2/Hz */
} sp_view;

int sp_init(sp_view *v, double fs, char *err, size_t errlen);
void sp_free(sp_view *v);

/* Recompute from the scope's ring if SP_PERIOD_S have passed and it has new samples (or
 * its channel changed).  1 if recomputed. */
int sp_update(sp_view *v, const sc_scope *sc, double now);

/* Next larger (dir +1) or smaller (-1) frequency range, within fs / 2. */
void sp_range(sp_view *v, int dir);

/* Title and plot into rows y..y+h-1, wd columns; attr for the trace. */
void sp_draw(const sp_view *v, const sc_scope *sc, WINDOW *win, int y, int h, int wd, int utf8,
             attr_t attr);

#endif
