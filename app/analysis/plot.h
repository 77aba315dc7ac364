/*
 * plot.h -- line plots of spectra and frequency responses with PLplot (C API).
 *
 * A figure is one or more panels stacked vertically, each with its own axes, labels
 * and legend.  The output format follows the file name: .png (pngcairo), .svg (svgcairo,
 * else PLplot's svg driver), .pdf (pdfcairo); 1000 x 300*panels (min 750) pixels/points.
 * Log axes are decades of the data (the data must be > 0; other points are skipped and
 * break the line, as do non-finite ones).
 *
 * Ownership: the caller keeps every array and string; plot_write copies nothing past its
 * return.  Failure: -1 and a one-line message (unknown extension, the driver missing,
 * the file not writable, no finite data).  PLplot itself exits the process on an internal
 * fatal error; everything checkable is checked before it starts.
 */
#ifndef SAREC_PLOT_H
#define SAREC_PLOT_H

#include <stddef.h>

typedef struct plot_series {
    const char *label; /* legend text; NULL: not in the legend */
    const double *x, *y;
    size_t n;
    int dashed;        /* 1: dashed line (e.g. an analytic reference) */
    int color;         /* palette index 0..9 (cycled) */
} plot_series;

typedef struct plot_panel {
    const char *title, *xlabel, *ylabel;
    int logx, logy;
    int fixed_y;       /* 1: use ymin .. ymax instead of the data range */
    double ymin, ymax;
    const plot_series *s;
    size_t ns;
} plot_panel;

/* Write the figure of np panels to path. */
int plot_write(const char *path, const plot_panel *p, size_t np, char *err, size_t errlen);

#endif
