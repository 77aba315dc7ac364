/* law.c -- the control-law host: load, map to the standard, Tustin-discretize, pad, step
 * (see law.h for the forms and the refusals). */
#include "law.h"

#include <cblas.h>
#include <complex.h>
#include <dirent.h>
#include <errno.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "find.h"
#include "sarec_lawname.h"
#include "units.h"
#include "util.h"

/* Below this reciprocal condition number of M = I - (h/2) A the Tustin map is refused. */
static const double LAW_RCOND_MIN = 1e-12;

/* A law pole at or above this fraction of the Nyquist frequency 1/(2h) is refused.  Tustin
 * without prewarping maps a continuous pole s to z = (1 + s h/2) / (1 - s h/2), which is
 * exp(s' h) for s' = (2/h) atanh(s h/2) = s (1 + (s h/2)^2/3 + ...): the pole the discrete
 * law has is off by about (|s| h/2)^2 / 3 = (pi^2/12) (f/fN)^2 relative, f = |s|/(2 pi) the
 * pole's frequency (Hz) and fN the Nyquist frequency.  At fN/10 that is 0.8%; at fN/4 4.7%
 * for an oscillatory pole (its frequency lands low) and 5.7% for a real one (it lands
 * fast); at fN/2 15% and 35%; a real pole beyond s = -2/h (0.64 fN) lands on the negative
 * real axis, an oscillation at fN, and one at fN or beyond is no longer the designed law at
 * all.  A few percent is what a law designer accepts without prewarping, so fN/4: at the
 * standard 1 kHz a law may have poles up to 125 Hz (the shipped laws' fastest is 7 Hz). */
static const double LAW_NYQ_FRACTION = 0.25;

static const double LAW_PI = 3.14159265358979323846;

/* Scratch space for one law_open (on the heap: about 50 KB). */
typedef struct law_work {
    double A[LAW_STATES * LAW_STATES], B[LAW_STATES * LAW_SENSORS];  /* row-major, */
    double C[LAW_CONTROLS * LAW_STATES], D[LAW_CONTROLS * LAW_SENSORS]; /* delivered dims */
    double M[LAW_STATES * LAW_STATES];                 /* column-major n x n, then its LU */
    double R[LAW_STATES * (LAW_STATES + LAW_SENSORS)]; /* column-major n x (n+ny): [Ad Bd] */
    double Y[LAW_STATES * LAW_CONTROLS];               /* column-major n x nu: Cd^T */
    double Dd[LAW_CONTROLS * LAW_SENSORS];             /* row-major nu x ny */
    double E[LAW_STATES * LAW_STATES];                 /* A, overwritten by dgeev */
    double wr[LAW_STATES], wi[LAW_STATES];             /* the poles of A, rad/s */
    lapack_int ipiv[LAW_STATES];
} law_work;

/* The slots: feedback channels and CMD channels of t, in file order. */
int law_std_make(law_std *ls, const std_table *t, char *err, size_t errlen)
{
    memset(ls, 0, sizeof *ls);
    ls->table = t;
    for (size_t i = 0; i < t->n; i++) {
        const std_channel *c = &t->ch[i];
        if (c->feedback) {
            if (ls->nsens == LAW_SENSORS)
                return util_err(err, errlen, "%s: more than %d feedback channels (the "
                                "standard law form has %d sensors)", t->path, LAW_SENSORS,
                                LAW_SENSORS);
            ls->sens[ls->nsens++] = c;
        }
        if (c->group == SAREC_GROUP_CMD) {
            if (ls->nctl == LAW_CONTROLS)
                return util_err(err, errlen, "%s: more than %d CMD channels (the standard "
                                "law form has %d controls)", t->path, LAW_CONTROLS,
                                LAW_CONTROLS);
            ls->ctl[ls->nctl++] = c;
        }
    }
    return 0;
}

/* The standard's name for messages. */
static const char *std_label(const law_std *ls)
{
    return ls->table && ls->table->name[0] ? ls->table->name : "vehicle";
}

/* Map one channel by name onto its slot, then check group, unit and sign. */
int law_map_channel(const law_std *ls, const sarec_channel *c, int sensor, int *slot,
                    double *scale, const char **sub, char *why, size_t wlen)
{
    size_t cnt = sensor ? ls->nsens : ls->nctl;
    const std_channel *const *tab = sensor ? ls->sens : ls->ctl;
    const std_channel *sc = NULL;
    char msg[256];
    double f, sg;

    *sub = "name";
    if (!c->name || !c->name[0])
        return util_err(why, wlen, "no name");
    for (size_t i = 0; i < cnt && !sc; i++)
        if (!strcmp(tab[i]->name, c->name)) {
            sc = tab[i];
            *slot = (int)i;
        }
    if (!sc) {
        const std_channel *any = ls->table ? std_find(ls->table, c->name) : NULL;
        const char *g = any ? std_group_name(any->group) : NULL;
        if (!any)
            return util_err(why, wlen, "'%s' is not a channel of the %s standard", c->name,
                            std_label(ls));
        if (sensor)
            return util_err(why, wlen, "'%s' is not in the %s feedback set (it is %s %s "
                            "channel)", c->name, std_label(ls), any->group == SAREC_GROUP_ACCEL
                            ? "a non-feedback" : "a", g ? g : "?");
        return util_err(why, wlen, "'%s' is not a command (CMD) channel of the %s standard "
                        "(it is a%s %s channel)", c->name, std_label(ls),
                        g && strchr("AEIOU", g[0]) ? "n" : "", g ? g : "?");
    }
    *sub = "group";
    if (c->group != sc->group)
        return util_err(why, wlen, "'%s' has group %s, the %s standard says %s", c->name,
                        std_group_name(c->group) ? std_group_name(c->group) : "?",
                        std_label(ls), std_group_name(sc->group));
    *sub = "unit";
    if (units_factor(c->unit, sc->unit, &f, msg, sizeof msg))
        return util_err(why, wlen, "%s (channel '%s' is in %s)", msg, c->name, sc->unit);
    *sub = "sign";
    if (units_sign(c->sign, sc->sign, &sg, msg, sizeof msg))
        return util_err(why, wlen, "%s (channel '%s' is %s positive)", msg, c->name, sc->sign);
    *scale = f * sg;
    return 0;
}

/* Function word, release date and, with all the parts given, the naming convention. */
int law_check_meta(const sarec_law_info *in, const char **field, char *why, size_t wlen)
{
    if (in->function && !lawname_function_ok(in->function)) {
        *field = "function";
        return util_err(why, wlen, "'%.40s' is not %s", in->function, LAWNAME_FUNCTIONS);
    }
    if (in->release_date && !lawname_date_ok(in->release_date)) {
        *field = "release_date";
        return util_err(why, wlen, "'%.40s' is not a date YYYY-MM-DD", in->release_date);
    }
    if (in->name && in->designer && in->function && in->configuration && in->version &&
        lawname_check(in->name, in->designer, in->function, in->configuration,
                      in->design_mach, in->design_q_psf, in->version, field, why, wlen))
        return -1;
    return 0;
}

/* Stage 1: load the plugin (path itself, or lawfile.so for a non-ELF file), create the
 * instance and read its info. */
static int open_source(law_set *l, const char *path, char *err, size_t errlen)
{
    char plugpath[1200], perr[UTIL_ERRLEN];
    const char *config;

    memset(l, 0, sizeof *l);
    l->is_plugin = find_source(FIND_LAW, path, l->source, sizeof l->source, l->path,
                               sizeof l->path, plugpath, sizeof plugpath, err, errlen);
    if (l->is_plugin < 0)
        return -1;
    path = l->source;
    config = l->is_plugin ? "" : path;
    if (ldr_open(&l->plugin, plugpath, SAREC_KIND_LAW, err, errlen))
        return -1;
    if (l->is_plugin)
        snprintf(l->sha256, sizeof l->sha256, "%s", l->plugin.sha256);
    else if (util_sha256_file(path, l->sha256, err, errlen))
        return -1;
    l->api = (const sarec_law_api *)l->plugin.hdr;
    perr[0] = 0;
    if (l->api->create(ldr_host(&l->plugin), config, &l->inst, perr, sizeof perr) != SAREC_OK ||
        !l->inst) {
        l->inst = NULL;
        if (l->is_plugin)
            return util_err(err, errlen, "%s: create failed: %s", path,
                            perr[0] ? perr : "no message");
        return util_err(err, errlen, "%s", perr[0] ? perr : "control law could not be read");
    }
    perr[0] = 0;
    memset(&l->info, 0, sizeof l->info);
    if (l->api->info(l->inst, &l->info, perr, sizeof perr) != SAREC_OK)
        return util_err(err, errlen, "%s: info failed: %s", path, perr[0] ? perr : "no message");
    return 0;
}

/* Check the sizes, pointers, standard and metadata the plugin reported. */
static int check_info(const law_set *l, const law_std *ls, char *err, size_t errlen)
{
    const sarec_law_info *in = &l->info;
    const char *field;
    char why[400];

    if (!in->name || !in->name[0])
        return util_err(err, errlen, "%s: field 'name': missing", l->source);
    if (in->n_states > LAW_STATES)
        return util_err(err, errlen, "%s: field 'states': %u states, the standard law form "
                        "holds at most %d", l->source, in->n_states, LAW_STATES);
    if (in->n_sensors < 1 || in->n_sensors > LAW_SENSORS)
        return util_err(err, errlen, "%s: field 'sensors': %u sensors, the standard law form "
                        "holds 1 to %d", l->source, in->n_sensors, LAW_SENSORS);
    if (in->n_controls < 1 || in->n_controls > LAW_CONTROLS)
        return util_err(err, errlen, "%s: field 'controls': %u controls, the standard law "
                        "form holds 1 to %d", l->source, in->n_controls, LAW_CONTROLS);
    if (!in->sensors || !in->controls)
        return util_err(err, errlen, "%s: field 'sensors'/'controls': no channel tables",
                        l->source);
    if (!isfinite(in->design_mach) || !isfinite(in->design_q_psf))
        return util_err(err, errlen, "%s: field 'design_mach'/'design_q_psf': not finite",
                        l->source);
    if (in->standard && in->standard[0] && ls->table &&
        strcasecmp(in->standard, ls->table->name) != 0)
        return util_err(err, errlen, "%s: field 'standard': the law is for the '%s' standard, "
                        "this one is '%s'", l->source, in->standard, ls->table->name);
    if (law_check_meta(in, &field, why, sizeof why))
        return util_err(err, errlen, "%s: field '%s': %s", l->source, field, why);
    return 0;
}

/* Map every sensor and control onto its slot; refuse one given twice. */
static int map_all(law_set *l, const law_std *ls, char *err, size_t errlen)
{
    char why[400];
    const char *sub;

    for (int side = 0; side < 2; side++) {
        size_t cnt = side ? l->nu : l->ny;
        const sarec_channel *ch = side ? l->info.controls : l->info.sensors;
        int *slot = side ? l->control_slot : l->sensor_slot;
        double *scale = side ? l->control_scale : l->sensor_scale;
        const char *what = side ? "controls" : "sensors";
        for (size_t i = 0; i < cnt; i++) {
            if (law_map_channel(ls, &ch[i], !side, &slot[i], &scale[i], &sub, why, sizeof why))
                return util_err(err, errlen, "%s: field '%s[%zu].%s': %s", l->source, what, i,
                                sub, why);
            for (size_t k = 0; k < i; k++)
                if (slot[k] == slot[i])
                    return util_err(err, errlen, "%s: field '%s[%zu].name': '%s' appears twice "
                                    "(also %s[%zu])", l->source, what, i, ch[i].name, what, k);
        }
    }
    return 0;
}

/* Refuse a non-finite element of the count values of matrix name (what: where from). */
static int check_finite(const law_set *l, const double *m, size_t count, const char *name,
                        const char *what, char *err, size_t errlen)
{
    for (size_t i = 0; i < count; i++)
        if (!isfinite(m[i]))
            return util_err(err, errlen, "%s: field '%s[%zu]': not finite (%s)%s", l->source,
                            name, i, isnan(m[i]) ? "nan" : m[i] > 0 ? "inf" : "-inf", what);
    return 0;
}

/* Scale B, D columns by 1/f_y and C, D rows by f_u (delivered -> standard units). */
static void convert(const law_set *l, double *B, double *C, double *D)
{
    size_t n = l->n, ny = l->ny, nu = l->nu;
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < ny; j++)
            B[i * ny + j] /= l->sensor_scale[j];
    for (size_t k = 0; k < nu; k++) {
        for (size_t i = 0; i < n; i++)
            C[k * n + i] *= l->control_scale[k];
        for (size_t j = 0; j < ny; j++)
            D[k * ny + j] *= l->control_scale[k] / l->sensor_scale[j];
    }
}

/* Refuse a pole of A (rad/s) at or above LAW_NYQ_FRACTION of the Nyquist frequency of the
 * step l->h, which the Tustin map would misplace; the message names the fastest pole. */
static int check_poles(const law_set *l, law_work *w, char *err, size_t errlen)
{
    const size_t n = l->n;
    const double h = l->h;
    if (n == 0)
        return 0;
    memcpy(w->E, w->A, n * n * sizeof *w->E);
    lapack_int N = (lapack_int)n;
    lapack_int info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', N, w->E, N, w->wr, w->wi, NULL, 1,
                                    NULL, 1);
    if (info != 0)
        return util_err(err, errlen, "%s: field 'A': the poles could not be computed "
                        "(LAPACKE_dgeev info %d)", l->source, (int)info);
    size_t k = 0;
    for (size_t i = 1; i < n; i++)
        if (hypot(w->wr[i], w->wi[i]) > hypot(w->wr[k], w->wi[k]))
            k = i;
    const double f = hypot(w->wr[k], w->wi[k]) / (2 * LAW_PI), fn = 0.5 / h; /* Hz */
    if (f < LAW_NYQ_FRACTION * fn)
        return 0;
    /* where Tustin puts it: z, and the continuous pole ln(z)/h that z stands for */
    double complex s = w->wr[k] + I * w->wi[k], z = (1 + s * h / 2) / (1 - s * h / 2);
    double complex sd = clog(z) / h;
    return util_err(err, errlen, "%s: field 'A': the law has a pole at s = %.6g%+.6gi rad/s "
                    "(%.4g Hz), at or above %g%% of the Nyquist frequency %g Hz of the rate %g "
                    "Hz: Tustin maps it to z = %.4g%+.4gi, i.e. s = %.4g%+.4gi rad/s (%.0f%% "
                    "off); raise the rate above %.4g Hz or move the pole", l->source, w->wr[k],
                    w->wi[k], f, 100 * LAW_NYQ_FRACTION, fn, 1.0 / h, creal(z), cimag(z),
                    creal(sd), cimag(sd), 100 * cabs(sd - s) / cabs(s), 2 * f / LAW_NYQ_FRACTION);
}

/* Tustin-discretize the converted law in w (row-major A n x n, B n x ny, C nu x n,
 * D nu x ny) at step l->h and pad it into l->Ad, Bd, Cd, Dd. */
static void pack_step(law_set *l);

static int tustin(law_set *l, law_work *w, char *err, size_t errlen)
{
    const size_t n = l->n, ny = l->ny, nu = l->nu;
    const double hh = 0.5 * l->h;
    const double *A = w->A, *B = w->B, *C = w->C, *D = w->D;
    double *M = w->M, *R = w->R, *Y = w->Y, *Dd = w->Dd;
    lapack_int *ipiv = w->ipiv;
    double anorm = 0.0, rcond = 1.0;

    memset(l->Ad, 0, sizeof l->Ad);
    memset(l->Bd, 0, sizeof l->Bd);
    memset(l->Cd, 0, sizeof l->Cd);
    memset(l->Dd, 0, sizeof l->Dd);
    for (size_t j = 0; j < n; j++) {
        double colsum = 0.0;
        for (size_t i = 0; i < n; i++) {
            double a = A[i * n + j], e = i == j ? 1.0 : 0.0;
            M[i + j * n] = e - hh * a;
            R[i + j * n] = e + hh * a;
            colsum += fabs(M[i + j * n]);
        }
        anorm = colsum > anorm ? colsum : anorm;
    }
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < n; i++)
            R[i + (n + j) * n] = l->h * B[i * ny + j];
    for (size_t k = 0; k < nu; k++)
        for (size_t i = 0; i < n; i++)
            Y[i + k * n] = C[k * n + i];
    if (n > 0) {
        lapack_int N = (lapack_int)n, info = LAPACKE_dgetrf(LAPACK_COL_MAJOR, N, N, M, N, ipiv);
        if (info < 0)
            return util_err(err, errlen, "%s: field 'A': LU factorization failed (%d)",
                            l->source, (int)info);
        if (info > 0)
            rcond = 0.0;
        else if (LAPACKE_dgecon(LAPACK_COL_MAJOR, '1', N, M, N, anorm, &rcond) != 0)
            return util_err(err, errlen, "%s: field 'A': condition estimate failed", l->source);
        if (!(rcond >= LAW_RCOND_MIN))
            return util_err(err, errlen, "%s: field 'A': the Tustin map at h = %g s is singular "
                            "or ill-conditioned (rcond %.3g < %g): the law has a pole at or "
                            "near s = 2/h = %g rad/s, or A is badly scaled", l->source, l->h,
                            rcond, LAW_RCOND_MIN, 2.0 / l->h);
        if (check_poles(l, w, err, errlen))
            return -1;
        if (LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'N', N, (lapack_int)(n + ny), M, N, ipiv, R, N) ||
            LAPACKE_dgetrs(LAPACK_COL_MAJOR, 'T', N, (lapack_int)nu, M, N, ipiv, Y, N))
            return util_err(err, errlen, "%s: field 'A': Tustin solve failed", l->source);
    }
    l->rcond = rcond;
    /* Dd = D + (h/2) C M^-1 B = D + C Bd / 2 */
    for (size_t k = 0; k < nu; k++)
        for (size_t j = 0; j < ny; j++) {
            double s = 0.0;
            for (size_t i = 0; i < n; i++)
                s += C[k * n + i] * R[i + (n + j) * n];
            Dd[k * ny + j] = D[k * ny + j] + 0.5 * s;
        }
    for (size_t i = 0; i < n; i++) {
        for (size_t j = 0; j < n; j++)
            l->Ad[i * LAW_STATES + j] = R[i + j * n];
        for (size_t j = 0; j < ny; j++)
            l->Bd[i * LAW_SENSORS + (size_t)l->sensor_slot[j]] = R[i + (n + j) * n];
    }
    for (size_t k = 0; k < nu; k++) {
        size_t row = (size_t)l->control_slot[k];
        for (size_t i = 0; i < n; i++)
            l->Cd[row * LAW_STATES + i] = Y[i + k * n];
        for (size_t j = 0; j < ny; j++)
            l->Dd[row * LAW_SENSORS + (size_t)l->sensor_slot[j]] = Dd[k * ny + j];
    }
    pack_step(l);
    const char *after = " after discretization";
    if (check_finite(l, l->Ad, sizeof l->Ad / sizeof *l->Ad, "A", after, err, errlen) ||
        check_finite(l, l->Bd, sizeof l->Bd / sizeof *l->Bd, "B", after, err, errlen) ||
        check_finite(l, l->Cd, sizeof l->Cd / sizeof *l->Cd, "C", after, err, errlen) ||
        check_finite(l, l->Dd, sizeof l->Dd / sizeof *l->Dd, "D", after, err, errlen))
        return -1;
    return 0;
}

/* S = [Cd Dd; Ad Bd] restricted to the delivered states, for law_step. */
static void pack_step(law_set *l)
{
    const size_t n = l->n, ld = n + LAW_SENSORS;
    for (size_t r = 0; r < LAW_CONTROLS + n; r++) {
        const double *a = r < LAW_CONTROLS ? &l->Cd[r * LAW_STATES] : &l->Ad[(r - LAW_CONTROLS) * LAW_STATES];
        const double *b = r < LAW_CONTROLS ? &l->Dd[r * LAW_SENSORS] : &l->Bd[(r - LAW_CONTROLS) * LAW_SENSORS];
        memcpy(&l->S[r * ld], a, n * sizeof *a);
        memcpy(&l->S[r * ld + n], b, LAW_SENSORS * sizeof *b);
    }
}

/* Stage 2: check, map, fetch, convert and discretize an opened law. */
static int finish(law_set *l, const law_std *ls, double h, char *err, size_t errlen)
{
    char perr[UTIL_ERRLEN] = "";
    law_work *w = NULL;
    int rc = -1;

    if (!(h > 0.0) || !isfinite(h))
        return util_err(err, errlen, "%s: step %g s: must be a positive number", l->source, h);
    l->h = h;
    if (check_info(l, ls, err, errlen))
        return -1;
    l->n = l->info.n_states;
    l->ny = l->info.n_sensors;
    l->nu = l->info.n_controls;
    if (map_all(l, ls, err, errlen))
        return -1;
    if (!(w = calloc(1, sizeof *w)))
        return util_err(err, errlen, "%s: out of memory", l->source);
    if (l->api->ss(l->inst, w->A, w->B, w->C, w->D, perr, sizeof perr) != SAREC_OK) {
        util_err(err, errlen, "%s: ss failed: %s", l->source, perr[0] ? perr : "no message");
        goto done;
    }
    const char *from = l->is_plugin ? " (from ss)" : "";
    if (check_finite(l, w->A, l->n * l->n, "A", from, err, errlen) ||
        check_finite(l, w->B, l->n * l->ny, "B", from, err, errlen) ||
        check_finite(l, w->C, l->nu * l->n, "C", from, err, errlen) ||
        check_finite(l, w->D, l->nu * l->ny, "D", from, err, errlen))
        goto done;
    convert(l, w->B, w->C, w->D);
    if (tustin(l, w, err, errlen))
        goto done;
    law_reset(l);
    rc = 0;
done:
    free(w);
    return rc;
}

/* Open, map and discretize against the caller's standard. */
int law_open(law_set *l, const char *path, const law_std *ls, double h, char *err,
             size_t errlen)
{
    if (open_source(l, path, err, errlen) || finish(l, ls, h, err, errlen)) {
        law_free(l);
        return -1;
    }
    return 0;
}

/* scandir filter: a visible NAME.std. */
static int is_std_file(const struct dirent *d)
{
    size_t n = strlen(d->d_name);
    return d->d_name[0] != '.' && n > 4 && !strcmp(d->d_name + n - 4, ".std");
}

/* 1 if every sensor and control of the opened law l maps onto ls. */
static int law_fits(const law_set *l, const law_std *ls)
{
    char why[400];
    const char *sub;
    int slot;
    double f;

    for (int side = 0; side < 2; side++) {
        uint32_t cnt = side ? l->info.n_controls : l->info.n_sensors;
        const sarec_channel *ch = side ? l->info.controls : l->info.sensors;
        for (uint32_t i = 0; i < cnt; i++)
            if (law_map_channel(ls, &ch[i], !side, &slot, &f, &sub, why, sizeof why))
                return 0;
    }
    return 1;
}

/* For a law that names no standard: load into t the one standard of the data folder's
 * standards/ onto which all its channels map; -1 when none or several do. */
static int infer_std(const law_set *l, std_table *t, char *err, size_t errlen)
{
    const sarec_law_info *in = &l->info;
    char dir[1024], why[UTIL_ERRLEN], names[256] = "";
    struct dirent **ent = NULL;
    int n, fits = 0;

    if (!in->sensors || !in->controls || in->n_sensors > LAW_SENSORS ||
        in->n_controls > LAW_CONTROLS)
        return util_err(err, errlen, "%s: field 'standard': the law names no channel standard",
                        l->source);
    snprintf(dir, sizeof dir, "%s/standards", util_data_dir());
    if ((n = scandir(dir, &ent, is_std_file, alphasort)) < 0)
        return util_err(err, errlen, "%s: field 'standard': the law names no channel standard, "
                        "and %s cannot be read: %s", l->source, dir, strerror(errno));
    for (int i = 0; i < n; i++) {
        char name[64];
        std_table c;
        law_std ls;
        snprintf(name, sizeof name, "%.*s", (int)(strlen(ent[i]->d_name) - 4), ent[i]->d_name);
        free(ent[i]);
        if (std_load_named(&c, name, why, sizeof why)) /* not a standard by that name */
            continue;
        if (law_std_make(&ls, &c, why, sizeof why) == 0 && law_fits(l, &ls)) {
            size_t k = strlen(names);
            snprintf(names + k, sizeof names - k, "%s%s", k ? ", " : "", c.name);
            if (!fits++) {
                *t = c;
                continue;
            }
        }
        std_free(&c);
    }
    free(ent);
    if (fits == 1)
        return 0;
    if (fits) {
        std_free(t);
        memset(t, 0, sizeof *t);
        return util_err(err, errlen, "%s: field 'standard': the law names no channel standard, "
                        "and its channels fit several in %s (%s)", l->source, dir, names);
    }
    return util_err(err, errlen, "%s: field 'standard': the law names no channel standard, and "
                    "no standard in %s has all its channels", l->source, dir);
}

/* Open, load the standard the law (or the caller) names, map and discretize. */
int law_open_with_std(law_set *l, const char *path, const char *std_name, std_table *t,
                      law_std *ls, double h, char *err, size_t errlen)
{
    char serr[UTIL_ERRLEN];
    const char *name = std_name && std_name[0] ? std_name : NULL;

    memset(t, 0, sizeof *t);
    memset(ls, 0, sizeof *ls);
    if (open_source(l, path, err, errlen))
        goto fail;
    if (!name)
        name = l->info.standard;
    if (!name || !name[0]) {
        if (infer_std(l, t, err, errlen))
            goto fail;
    } else if (std_load_named(t, name, serr, sizeof serr)) {
        util_err(err, errlen, "%s: channel standard '%s': %s", l->source, name, serr);
        goto fail;
    }
    if (law_std_make(ls, t, err, errlen) || finish(l, ls, h, err, errlen))
        goto fail;
    return 0;
fail:
    law_free(l);
    std_free(t);
    memset(ls, 0, sizeof *ls);
    return -1;
}

/* Destroy the instance and unload the plugin. */
void law_free(law_set *l)
{
    if (l->inst && l->api)
        l->api->destroy(l->inst);
    l->inst = NULL;
    l->api = NULL;
    ldr_close(&l->plugin);
}

/* Zero the discrete state. */
void law_reset(law_set *l)
{
    memset(l->z, 0, sizeof l->z);
}

/* u = Cd z + Dd y, then z = Ad z + Bd y, over the delivered states only: one product. */
void law_step(law_set *l, const double *y, double *u)
{
    const size_t n = l->n;
    double out[LAW_CONTROLS + LAW_STATES];

    memcpy(l->w, l->z, n * sizeof *l->w);
    memcpy(l->w + n, y, LAW_SENSORS * sizeof *l->w);
    cblas_dgemv(CblasRowMajor, CblasNoTrans, (int)(LAW_CONTROLS + n), (int)(n + LAW_SENSORS), 1.0,
                l->S, (int)(n + LAW_SENSORS), l->w, 1, 0.0, out, 1);
    memcpy(u, out, LAW_CONTROLS * sizeof *u);
    memcpy(l->z, out + LAW_CONTROLS, n * sizeof *l->z);
}
