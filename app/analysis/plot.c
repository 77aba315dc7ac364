/* plot.c -- PLplot line plots (see plot.h). */
#include "plot.h"
#include "sarec_engine.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <plplot.h>

enum { NPAL = 10, MAXDEV = 128 };

/* tab10-like palette after white (background) and black (axes, text). */
static const PLINT PAL_R[NPAL + 2] = {255, 0, 31, 255, 44, 214, 148, 140, 227, 127, 188, 23};
static const PLINT PAL_G[NPAL + 2] = {255, 0, 119, 127, 160, 39, 103, 86, 119, 127, 189, 190};
static const PLINT PAL_B[NPAL + 2] = {255, 0, 180, 14, 44, 40, 189, 75, 194, 127, 34, 207};

/* 1 if PLplot has an output device called name. */
static int have_device(const char *name)
{
    const char *menu[MAXDEV], *devs[MAXDEV];
    const char **pm = menu, **pd = devs;
    int n = MAXDEV;
    plgDevs(&pm, &pd, &n);
    for (int i = 0; i < n; i++)
        if (devs[i] && !strcmp(devs[i], name))
            return 1;
    return 0;
}

/* The device for path's extension, or NULL with err set. */
static const char *pick_device(const char *path, char *err, size_t errlen)
{
    const char *dev = NULL;
    if (util_ends_with(path, ".png"))
        dev = "pngcairo";
    else if (util_ends_with(path, ".pdf"))
        dev = "pdfcairo";
    else if (util_ends_with(path, ".svg"))
        dev = have_device("svgcairo") ? "svgcairo" : "svg";
    else {
        util_err(err, errlen, "%s: plot file must end in .png, .svg or .pdf", path);
        return NULL;
    }
    if (!have_device(dev)) {
        util_err(err, errlen, "%s: PLplot has no '%s' driver (install plplot-driver-cairo)", path,
                 dev);
        return NULL;
    }
    return dev;
}

/* Axis value: log10 when log (NAN for v <= 0), else v. */
static double axval(double v, int log)
{
    if (!isfinite(v))
        return NAN;
    if (log)
        return v > 0 ? log10(v) : NAN;
    return v;
}

/* Range of the transformed data of a panel; -1 when nothing is finite. */
static int panel_range(const plot_panel *p, double *x0, double *x1, double *y0, double *y1)
{
    *x0 = *y0 = INFINITY;
    *x1 = *y1 = -INFINITY;
    for (size_t i = 0; i < p->ns; i++)
        for (size_t k = 0; k < p->s[i].n; k++) {
            double x = axval(p->s[i].x[k], p->logx), y = axval(p->s[i].y[k], p->logy);
            if (isnan(x) || isnan(y))
                continue;
            *x0 = fmin(*x0, x);
            *x1 = fmax(*x1, x);
            *y0 = fmin(*y0, y);
            *y1 = fmax(*y1, y);
        }
    if (!(*x0 <= *x1))
        return -1;
    if (p->fixed_y) {
        *y0 = axval(p->ymin, p->logy);
        *y1 = axval(p->ymax, p->logy);
    }
    if (*x1 - *x0 < 1e-12) {
        *x0 -= 0.5;
        *x1 += 0.5;
    }
    if (*y1 - *y0 < 1e-12) {
        *y0 -= 0.5;
        *y1 += 0.5;
    }
    if (!p->fixed_y) {
        double pad = 0.04 * (*y1 - *y0);
        *y0 -= pad;
        *y1 += pad;
    }
    return 0;
}

/* Draw one series as polylines broken at points that cannot be shown. */
static void draw_series(const plot_panel *p, const plot_series *s, PLFLT *bx, PLFLT *by)
{
    plcol0(2 + (s->color % NPAL + NPAL) % NPAL);
    pllsty(s->dashed ? 3 : 1);
    plwidth(s->dashed ? 1.6 : 1.2);
    size_t m = 0;
    for (size_t k = 0; k <= s->n; k++) {
        double x = k < s->n ? axval(s->x[k], p->logx) : NAN;
        double y = k < s->n ? axval(s->y[k], p->logy) : NAN;
        if (!isnan(x) && !isnan(y)) {
            bx[m] = x;
            by[m] = y;
            m++;
            continue;
        }
        if (m > 1)
            plline((PLINT)m, bx, by);
        m = 0;
    }
    pllsty(1);
    plwidth(1.0);
}

/* The legend of a panel in its top-right corner. */
static void draw_legend(const plot_panel *p)
{
    PLINT nl = 0;
    for (size_t i = 0; i < p->ns; i++)
        nl += p->s[i].label != NULL;
    if (nl == 0)
        return;
    PLINT *opt = calloc((size_t)nl, sizeof *opt), *col = calloc((size_t)nl, sizeof *col);
    PLINT *sty = calloc((size_t)nl, sizeof *sty);
    PLFLT *wid = calloc((size_t)nl, sizeof *wid);
    const char **txt = calloc((size_t)nl, sizeof *txt);
    if (opt && col && sty && wid && txt) {
        PLINT j = 0;
        for (size_t i = 0; i < p->ns; i++) {
            if (!p->s[i].label)
                continue;
            opt[j] = PL_LEGEND_LINE;
            col[j] = 2 + (p->s[i].color % NPAL + NPAL) % NPAL;
            sty[j] = p->s[i].dashed ? 3 : 1;
            wid[j] = 1.5;
            txt[j] = p->s[i].label;
            j++;
        }
        PLFLT lw, lh;
        PLINT ncol = nl > 12 ? 3 : 1;
        pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
                 PL_POSITION_RIGHT | PL_POSITION_TOP | PL_POSITION_INSIDE, 0.01, 0.01, 0.06, 0, 1,
                 1, (nl + ncol - 1) / ncol, ncol, nl, opt, 0.6, 0.6, 1.8, 0.0, col, txt, NULL, NULL,
                 NULL, NULL, col, sty, wid, NULL, NULL, NULL, NULL);
    }
    free(opt);
    free(col);
    free(sty);
    free(wid);
    free(txt);
}

int plot_write(const char *path, const plot_panel *p, size_t np, char *err, size_t errlen)
{
    if (np == 0)
        return util_err(err, errlen, "%s: nothing to plot", path);
    const char *dev = pick_device(path, err, errlen);
    if (!dev)
        return -1;
    size_t maxn = 0;
    double r[4];
    for (size_t i = 0; i < np; i++) {
        if (panel_range(&p[i], &r[0], &r[1], &r[2], &r[3]))
            return util_err(err, errlen, "%s: panel '%s': no finite data to plot", path,
                            p[i].title ? p[i].title : "");
        for (size_t k = 0; k < p[i].ns; k++)
            maxn = p[i].s[k].n > maxn ? p[i].s[k].n : maxn;
    }
    FILE *f = fopen(path, "wb");
    if (!f)
        return util_err(err, errlen, "%s: %s", path, strerror(errno));
    fclose(f);
    PLFLT *bx = malloc((maxn + 1) * sizeof *bx), *by = malloc((maxn + 1) * sizeof *by);
    if (!bx || !by) {
        free(bx);
        free(by);
        return util_err(err, errlen, "%s: out of memory", path);
    }
    plsdev(dev);
    plsfnam(path);
    PLINT h = (PLINT)(np * 300 < 750 ? 750 : np * 300);
    plspage(0, 0, 1000, h, 0, 0);
    plscmap0(PAL_R, PAL_G, PAL_B, NPAL + 2);
    plssub(1, (PLINT)np);
    plinit();
    for (size_t i = 0; i < np; i++) {
        const plot_panel *q = &p[i];
        double x0, x1, y0, y1;
        panel_range(q, &x0, &x1, &y0, &y1);
        pladv(0);
        plschr(0, 0.8);
        plvsta();
        plcol0(1);
        plwind(x0, x1, y0, y1);
        /* many decades: label every k-th one, no minor grid */
        double yt = q->logy && y1 - y0 > 8 ? ceil((y1 - y0) / 8) : 0;
        plcol0(9);
        plbox(q->logx ? "ghlnst" : "ghnst", 0, 0, q->logy ? (yt > 0 ? "glnstv" : "ghlnstv") : "ghnstv",
              yt, yt > 0 ? 1 : 0);
        plcol0(1);
        plbox(q->logx ? "bclnst" : "bcnst", 0, 0, q->logy ? "bclnstv" : "bcnstv", yt,
              yt > 0 ? 1 : 0);
        pllab(q->xlabel ? q->xlabel : "", q->ylabel ? q->ylabel : "", q->title ? q->title : "");
        for (size_t k = 0; k < q->ns; k++)
            draw_series(q, &q->s[k], bx, by);
        plcol0(1);
        draw_legend(q);
    }
    plend();
    free(bx);
    free(by);
    return 0;
}
