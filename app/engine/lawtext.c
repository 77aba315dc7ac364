/* lawtext.c -- the control-law text format (sarec-files(5), CONTROL-LAW TEXT): read a
 * law written by a person, check it with FILE:LINE messages, pack it as a `.law` map. */
#include "lawtext.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <msgpack.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "law.h"
#include "util.h"

enum {
    LT_LINE = 4096,    /* longest text line */
    LT_WORD = 64,      /* longest name or unit word */
    LT_TEXT = 256,     /* longest one-line value (poc, description) */
    LT_NOTES = 4096,   /* notes, all lines */
    LT_NKEYS = 8       /* single-value keys, in the order of LT_KEYS */
};

/* Single-value header keys; all required.  poc is free text, the others one word. */
static const char *const LT_KEYS[LT_NKEYS] = {"name",    "designer", "function",
                                              "configuration", "version", "poc",
                                              "release_date",  "standard"};
enum { K_NAME, K_DESIGNER, K_FUNCTION, K_CONFIG, K_VERSION, K_POC, K_DATE, K_STANDARD };

/* One sensor or control line. */
typedef struct lt_chan {
    char name[LT_WORD], unit[LT_WORD], sign[LT_WORD], desc[LT_TEXT];
    int line;
} lt_chan;

/* A law as read from the text. */
struct lawtext {
    const char *path;
    char key[LT_NKEYS][LT_TEXT];
    int key_line[LT_NKEYS];                  /* 0: not given */
    double mach, q;
    int mach_line, q_line;
    char notes[LT_NOTES];
    int notes_line;
    char states[LAW_STATES][LT_WORD];
    size_t n;
    int states_line;
    lt_chan sens[LAW_SENSORS], ctl[LAW_CONTROLS];
    size_t ny, nu;
    double A[LAW_STATES * LAW_STATES], B[LAW_STATES * LAW_SENSORS];
    double C[LAW_CONTROLS * LAW_STATES], D[LAW_CONTROLS * LAW_SENSORS];
    size_t rows[4];                           /* rows read per matrix */
    int mat_line[4];                          /* line of the block keyword; 0: absent */
    int cur;                                  /* matrix being read, or -1 */
};
typedef struct lawtext lt_law;

/* ---------------------------------------------------------------- text reading */

/* The next whitespace-separated word of *p (at most len-1 bytes) into buf: 1, 0 if none,
 * -1 if too long. */
static int lt_word(const char **p, char *buf, size_t len)
{
    const char *s = *p;
    while (*s && isspace((unsigned char)*s))
        s++;
    size_t n = strcspn(s, " \t\r\n\v\f");
    *p = s + n;
    if (n == 0)
        return 0;
    if (n >= len)
        return -1;
    memcpy(buf, s, n);
    buf[n] = 0;
    return 1;
}

/* The rest of the line at p, without surrounding blanks, into buf; -1 if too long. */
static int lt_rest(const char *p, char *buf, size_t len)
{
    while (*p && isspace((unsigned char)*p))
        p++;
    size_t n = strlen(p);
    while (n > 0 && isspace((unsigned char)p[n - 1]))
        n--;
    if (n >= len)
        return -1;
    memcpy(buf, p, n);
    buf[n] = 0;
    return 0;
}

/* 1 if s is only blanks or a '#' comment. */
static int lt_blank(const char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    return !*s || *s == '#';
}

/* Parse a strict decimal number ([+-] digits [. digits] [e [+-] digits]) that is finite;
 * -1 otherwise. */
static int lt_number(const char *s, double *v)
{
    const char *p = s;
    int digits = 0;
    if (*p == '+' || *p == '-')
        p++;
    while (isdigit((unsigned char)*p))
        p++, digits++;
    if (*p == '.')
        for (p++; isdigit((unsigned char)*p); p++)
            digits++;
    if (!digits)
        return -1;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!isdigit((unsigned char)*p))
            return -1;
        while (isdigit((unsigned char)*p))
            p++;
    }
    if (*p)
        return -1;
    errno = 0;
    *v = strtod(s, NULL);
    return isfinite(*v) ? 0 : -1;
}

/* Which matrix a block keyword names (0..3), or -1. */
static int lt_matrix_key(const char *w)
{
    return (w[0] >= 'A' && w[0] <= 'D' && !w[1]) ? w[0] - 'A' : -1;
}

/* Rows and columns of matrix k of law t. */
static void lt_dims(const lt_law *t, int k, size_t *rows, size_t *cols)
{
    *rows = k < 2 ? t->n : t->nu;
    *cols = (k == 0 || k == 2) ? t->n : t->ny;
}

/* Storage of matrix k. */
static double *lt_mat(lt_law *t, int k)
{
    double *m[4] = {t->A, t->B, t->C, t->D};
    return m[k];
}

/* Close the block being read: it must have all its rows. */
static int lt_end_block(lt_law *t, char *err, size_t errlen)
{
    size_t rows, cols;
    if (t->cur < 0)
        return 0;
    lt_dims(t, t->cur, &rows, &cols);
    if (t->rows[t->cur] != rows)
        return util_err(err, errlen, "%s:%d: matrix %c: expected %zu rows, got %zu", t->path,
                        t->mat_line[t->cur], 'A' + t->cur, rows, t->rows[t->cur]);
    t->cur = -1;
    return 0;
}

/* One row of the block being read. */
static int lt_row(lt_law *t, char *line, int lineno, char *err, size_t errlen)
{
    size_t rows, cols, got = 0;
    char *hash = strchr(line, '#'), word[LT_LINE];
    const char *p = line;
    int k = t->cur;

    if (hash)
        *hash = 0;
    lt_dims(t, k, &rows, &cols);
    if (t->rows[k] == rows)
        return util_err(err, errlen, "%s:%d: matrix %c: more than %zu rows", t->path, lineno,
                        'A' + k, rows);
    double *dst = lt_mat(t, k) + t->rows[k] * cols;
    while (lt_word(&p, word, sizeof word) > 0) {
        double v;
        if (got == cols)
            return util_err(err, errlen, "%s:%d: matrix %c row %zu: more than %zu values",
                            t->path, lineno, 'A' + k, t->rows[k] + 1, cols);
        if (lt_number(word, &v))
            return util_err(err, errlen, "%s:%d: matrix %c row %zu column %zu: '%.40s' is not "
                            "a finite decimal number", t->path, lineno, 'A' + k,
                            t->rows[k] + 1, got + 1, word);
        dst[got++] = v;
    }
    if (got != cols)
        return util_err(err, errlen, "%s:%d: matrix %c row %zu: %zu values, expected %zu",
                        t->path, lineno, 'A' + k, t->rows[k] + 1, got, cols);
    t->rows[k]++;
    return 0;
}

/* A `sensor` or `control` line: NAME UNIT SIGN [description]. */
static int lt_channel(lt_law *t, const char *kw, const char *p, int lineno, char *err,
                      size_t errlen)
{
    int sensor = kw[0] == 's';
    size_t *cnt = sensor ? &t->ny : &t->nu, max = sensor ? LAW_SENSORS : LAW_CONTROLS;
    if (*cnt == max)
        return util_err(err, errlen, "%s:%d: more than %zu %ss (the standard law form holds "
                        "%zu)", t->path, lineno, max, kw, max);
    lt_chan *c = sensor ? &t->sens[*cnt] : &t->ctl[*cnt];
    if (lt_word(&p, c->name, sizeof c->name) <= 0 || lt_word(&p, c->unit, sizeof c->unit) <= 0 ||
        lt_word(&p, c->sign, sizeof c->sign) <= 0)
        return util_err(err, errlen, "%s:%d: expected '%s NAME UNIT SIGN [DESCRIPTION]'",
                        t->path, lineno, kw);
    if (lt_rest(p, c->desc, sizeof c->desc))
        return util_err(err, errlen, "%s:%d: %s description longer than %d bytes", t->path,
                        lineno, kw, LT_TEXT - 1);
    c->line = lineno;
    const lt_chan *all = sensor ? t->sens : t->ctl;
    for (size_t i = 0; i < *cnt; i++)
        if (!strcmp(all[i].name, c->name))
            return util_err(err, errlen, "%s:%d: %s '%s' given twice (also line %d)", t->path,
                            lineno, kw, c->name, all[i].line);
    ++*cnt;
    return 0;
}

/* A `states` line: names (appended to any before), or a count N alone (x1..xN). */
static int lt_states(lt_law *t, const char *p, int lineno, char *err, size_t errlen)
{
    char w[LT_WORD], extra[LT_WORD];
    const char *q = p;
    int r, words = 0;
    if (!t->states_line)
        t->states_line = lineno;
    if (lt_word(&q, w, sizeof w) > 0 && strspn(w, "0123456789") == strlen(w) &&
        lt_word(&q, extra, sizeof extra) == 0) {
        long cnt = strtol(p, NULL, 10);
        if (t->n)
            return util_err(err, errlen, "%s:%d: 'states N' must be the only states line",
                            t->path, lineno);
        if (cnt > LAW_STATES)
            return util_err(err, errlen, "%s:%d: %ld states, the standard law form holds at "
                            "most %d", t->path, lineno, cnt, LAW_STATES);
        for (t->n = 0; t->n < (size_t)cnt; t->n++)
            snprintf(t->states[t->n], LT_WORD, "x%zu", t->n + 1);
        t->states_line = -lineno; /* a count: no more states lines */
        return 0;
    }
    if (t->states_line < 0)
        return util_err(err, errlen, "%s:%d: states already given as a count (line %d)",
                        t->path, lineno, -t->states_line);
    while ((r = lt_word(&p, w, sizeof w)) > 0) {
        if (t->n == LAW_STATES)
            return util_err(err, errlen, "%s:%d: more than %d states, the standard law form "
                            "holds at most %d", t->path, lineno, LAW_STATES, LAW_STATES);
        for (size_t i = 0; i < t->n; i++)
            if (!strcmp(t->states[i], w))
                return util_err(err, errlen, "%s:%d: state '%s' given twice", t->path, lineno,
                                w);
        snprintf(t->states[t->n++], LT_WORD, "%s", w);
        words++;
    }
    if (r < 0)
        return util_err(err, errlen, "%s:%d: state name longer than %d bytes", t->path, lineno,
                        LT_WORD - 1);
    if (!words)
        return util_err(err, errlen, "%s:%d: expected 'states NAME...' or 'states N'", t->path,
                        lineno);
    return 0;
}

/* A header line: keyword kw, the rest at p. */
static int lt_header(lt_law *t, const char *kw, const char *p, int lineno, char *err,
                     size_t errlen)
{
    char w[LT_TEXT], extra[8];
    if (!strcmp(kw, "sensor") || !strcmp(kw, "control"))
        return lt_channel(t, kw, p, lineno, err, errlen);
    if (!strcmp(kw, "states"))
        return lt_states(t, p, lineno, err, errlen);
    if (!strcmp(kw, "notes")) {
        size_t used = strlen(t->notes);
        if (lt_rest(p, w, sizeof w) || used + strlen(w) + 2 > sizeof t->notes)
            return util_err(err, errlen, "%s:%d: notes longer than %d bytes", t->path, lineno,
                            LT_NOTES - 1);
        snprintf(t->notes + used, sizeof t->notes - used, "%s%s", used ? "\n" : "", w);
        t->notes_line = t->notes_line ? t->notes_line : lineno;
        return 0;
    }
    if (!strcmp(kw, "design_mach") || !strcmp(kw, "design_q_psf")) {
        int mach = kw[7] == 'm';
        int *at = mach ? &t->mach_line : &t->q_line;
        if (*at)
            return util_err(err, errlen, "%s:%d: %s given twice (also line %d)", t->path,
                            lineno, kw, *at);
        if (lt_word(&p, w, sizeof w) <= 0 || lt_word(&p, extra, sizeof extra) != 0 ||
            lt_number(w, mach ? &t->mach : &t->q))
            return util_err(err, errlen, "%s:%d: expected '%s NUMBER'", t->path, lineno, kw);
        if (mach ? !(t->mach > 0 && t->mach < 5) : !(t->q >= 0 && t->q < 1e6))
            return util_err(err, errlen, "%s:%d: %s %g is outside %s", t->path, lineno, kw,
                            mach ? t->mach : t->q, mach ? "0 < Mach < 5" : "0 <= q < 1e6 psf");
        *at = lineno;
        return 0;
    }
    for (int k = 0; k < LT_NKEYS; k++) {
        if (strcmp(kw, LT_KEYS[k]))
            continue;
        if (t->key_line[k])
            return util_err(err, errlen, "%s:%d: %s given twice (also line %d)", t->path,
                            lineno, kw, t->key_line[k]);
        if (k == K_POC) {
            if (lt_rest(p, t->key[k], sizeof t->key[k]) || !t->key[k][0])
                return util_err(err, errlen, "%s:%d: expected 'poc TEXT' (at most %d bytes)",
                                t->path, lineno, LT_TEXT - 1);
        } else if (lt_word(&p, t->key[k], sizeof t->key[k]) <= 0 ||
                   lt_word(&p, extra, sizeof extra) != 0) {
            return util_err(err, errlen, "%s:%d: expected '%s VALUE' (one word)", t->path,
                            lineno, kw);
        }
        t->key_line[k] = lineno;
        return 0;
    }
    return util_err(err, errlen, "%s:%d: unknown keyword '%.40s' (expected name, designer, "
                    "function, configuration, design_mach, design_q_psf, version, poc, "
                    "release_date, standard, notes, states, sensor, control or a matrix "
                    "A, B, C, D)", t->path, lineno, kw);
}

/* 1 if w is a header keyword (so a matrix block ends before it). */
static int lt_is_keyword(const char *w)
{
    static const char *const other[] = {"design_mach", "design_q_psf", "notes", "states",
                                        "sensor", "control"};
    for (int k = 0; k < LT_NKEYS; k++)
        if (!strcmp(w, LT_KEYS[k]))
            return 1;
    for (size_t k = 0; k < sizeof other / sizeof *other; k++)
        if (!strcmp(w, other[k]))
            return 1;
    return 0;
}

/* Read the whole text file into t. */
static int lt_read(lt_law *t, const char *path, char *err, size_t errlen)
{
    char line[LT_LINE], kw[LT_WORD];
    int lineno = 0, got, rc = -1, in_mats = 0;
    FILE *f = fopen(path, "r");

    memset(t, 0, sizeof *t);
    t->path = path;
    t->cur = -1;
    if (!f)
        return util_err(err, errlen, "%s: cannot open: %s", path, strerror(errno));
    while ((got = util_read_line(f, line, sizeof line, &lineno, path, err, errlen)) > 0) {
        const char *p = line;
        if (lt_blank(line))
            continue;
        if (lt_word(&p, kw, sizeof kw) < 0) {
            util_err(err, errlen, "%s:%d: word longer than %d bytes", path, lineno, LT_WORD - 1);
            goto done;
        }
        int k = lt_matrix_key(kw);
        if (k >= 0 && lt_blank(p)) {
            if (lt_end_block(t, err, errlen))
                goto done;
            if (t->mat_line[k]) {
                util_err(err, errlen, "%s:%d: matrix %c given twice (also line %d)", path,
                         lineno, 'A' + k, t->mat_line[k]);
                goto done;
            }
            t->mat_line[k] = lineno;
            t->cur = k;
            in_mats = 1;
        } else if (t->cur >= 0 && !lt_is_keyword(kw)) {
            if (lt_row(t, line, lineno, err, errlen))
                goto done;
        } else if (in_mats) {
            util_err(err, errlen, "%s:%d: '%.40s' after the matrices: header lines come "
                     "before A, B, C, D", path, lineno, kw);
            goto done;
        } else if (lt_header(t, kw, p, lineno, err, errlen)) {
            goto done;
        }
    }
    if (got < 0 || lt_end_block(t, err, errlen))
        goto done;
    rc = 0;
done:
    fclose(f);
    return rc;
}

/* ---------------------------------------------------------------- checking */

/* The line of header field `field` (as law_check_meta names it). */
static int lt_field_line(const lt_law *t, const char *field)
{
    if (!strcmp(field, "design_mach"))
        return t->mach_line;
    if (!strcmp(field, "design_q_psf"))
        return t->q_line;
    for (int k = 0; k < LT_NKEYS; k++)
        if (!strcmp(field, LT_KEYS[k]))
            return t->key_line[k];
    return 0;
}

/* The law's info as the host sees it (channels filled into sens[] and ctl[]). */
static void lt_info(const lt_law *t, sarec_law_info *in, sarec_channel *sens,
                    sarec_channel *ctl)
{
    memset(in, 0, sizeof *in);
    in->name = t->key[K_NAME];
    in->designer = t->key[K_DESIGNER];
    in->function = t->key[K_FUNCTION];
    in->configuration = t->key[K_CONFIG];
    in->version = t->key[K_VERSION];
    in->poc = t->key[K_POC];
    in->release_date = t->key[K_DATE];
    in->standard = t->key[K_STANDARD];
    in->notes = t->notes;
    in->design_mach = t->mach;
    in->design_q_psf = t->q;
    in->n_states = (uint32_t)t->n;
    in->n_sensors = (uint32_t)t->ny;
    in->n_controls = (uint32_t)t->nu;
    for (size_t i = 0; i < t->ny; i++)
        sens[i] = (sarec_channel){t->sens[i].name, t->sens[i].unit, t->sens[i].sign,
                                  t->sens[i].desc, SAREC_GROUP_ACCEL};
    for (size_t i = 0; i < t->nu; i++)
        ctl[i] = (sarec_channel){t->ctl[i].name, t->ctl[i].unit, t->ctl[i].sign,
                                 t->ctl[i].desc, SAREC_GROUP_CMD};
    in->sensors = sens;
    in->controls = ctl;
}

/* Check what the text gives against the rules and the standard, with FILE:LINE. */
static int lt_check(const lt_law *t, char *err, size_t errlen)
{
    sarec_channel sens[LAW_SENSORS], ctl[LAW_CONTROLS];
    sarec_law_info in;
    char why[400];
    const char *field, *sub;
    std_table st;
    law_std ls;
    int rc = -1;

    for (int k = 0; k < LT_NKEYS; k++)
        if (!t->key_line[k])
            return util_err(err, errlen, "%s: no '%s' line", t->path, LT_KEYS[k]);
    if (!t->mach_line || !t->q_line)
        return util_err(err, errlen, "%s: no '%s' line", t->path,
                        t->mach_line ? "design_q_psf" : "design_mach");
    if (!t->ny || !t->nu)
        return util_err(err, errlen, "%s: no '%s' line", t->path, t->ny ? "control" : "sensor");
    for (int k = 0; k < 4; k++) {
        size_t rows, cols;
        lt_dims(t, k, &rows, &cols);
        if (rows * cols > 0 && !t->mat_line[k])
            return util_err(err, errlen, "%s: no matrix %c (%zu x %zu)", t->path, 'A' + k,
                            rows, cols);
    }
    lt_info(t, &in, sens, ctl);
    if (law_check_meta(&in, &field, why, sizeof why))
        return util_err(err, errlen, "%s:%d: %s: %s", t->path, lt_field_line(t, field), field,
                        why);
    if (std_load_named(&st, t->key[K_STANDARD], why, sizeof why))
        return util_err(err, errlen, "%s:%d: standard '%s': %s", t->path,
                        t->key_line[K_STANDARD], t->key[K_STANDARD], why);
    if (law_std_make(&ls, &st, err, errlen))
        goto done;
    for (int side = 0; side < 2; side++) {
        size_t cnt = side ? t->nu : t->ny;
        const lt_chan *lc = side ? t->ctl : t->sens;
        for (size_t i = 0; i < cnt; i++) {
            int slot;
            double f;
            if (law_map_channel(&ls, side ? &ctl[i] : &sens[i], !side, &slot, &f, &sub, why,
                                sizeof why)) {
                util_err(err, errlen, "%s:%d: %s %s: %s", t->path, lc[i].line,
                         side ? "control" : "sensor", sub, why);
                goto done;
            }
        }
    }
    rc = 0;
done:
    std_free(&st);
    return rc;
}

/* ---------------------------------------------------------------- writing */

/* Pack a C string. */
static void mp_str(msgpack_packer *pk, const char *s)
{
    msgpack_pack_str_with_body(pk, s, strlen(s));
}

/* Pack a row-major matrix of count values: an array of float64, or a bin of
 * little-endian float64. */
static void mp_matrix(msgpack_packer *pk, const double *m, size_t count, int binary)
{
    if (!binary) {
        msgpack_pack_array(pk, count);
        for (size_t i = 0; i < count; i++)
            msgpack_pack_double(pk, m[i]);
        return;
    }
    msgpack_pack_bin(pk, 8 * count);
    for (size_t i = 0; i < count; i++) {
        unsigned char b[8];
        uint64_t u;
        memcpy(&u, &m[i], sizeof u);
        for (int k = 0; k < 8; k++)
            b[k] = (unsigned char)(u >> (8 * k));
        msgpack_pack_bin_body(pk, b, 8);
    }
}

/* Pack the channel list of cnt channels with group word g. */
static void mp_channels(msgpack_packer *pk, const lt_chan *c, size_t cnt, const char *g)
{
    msgpack_pack_array(pk, cnt);
    for (size_t i = 0; i < cnt; i++) {
        msgpack_pack_map(pk, 5);
        mp_str(pk, "name"), mp_str(pk, c[i].name);
        mp_str(pk, "unit"), mp_str(pk, c[i].unit);
        mp_str(pk, "sign"), mp_str(pk, c[i].sign);
        mp_str(pk, "description"), mp_str(pk, c[i].desc);
        mp_str(pk, "group"), mp_str(pk, g);
    }
}

/* The whole law as one MessagePack map into sb. */
static void lt_pack(const lt_law *t, msgpack_sbuffer *sb, int binary)
{
    msgpack_packer pk;
    msgpack_packer_init(&pk, sb, msgpack_sbuffer_write);
    msgpack_pack_map(&pk, 20); /* keep in step with the keys below */
    mp_str(&pk, "format"), mp_str(&pk, "sarec-law");
    mp_str(&pk, "format_version"), msgpack_pack_int(&pk, 1);
    for (int k = 0; k < LT_NKEYS; k++)
        mp_str(&pk, LT_KEYS[k]), mp_str(&pk, t->key[k]);
    mp_str(&pk, "design_mach"), msgpack_pack_double(&pk, t->mach);
    mp_str(&pk, "design_q_psf"), msgpack_pack_double(&pk, t->q);
    mp_str(&pk, "notes"), mp_str(&pk, t->notes);
    mp_str(&pk, "states");
    msgpack_pack_array(&pk, t->n);
    for (size_t i = 0; i < t->n; i++)
        mp_str(&pk, t->states[i]);
    mp_str(&pk, "sensors"), mp_channels(&pk, t->sens, t->ny, "ACCEL");
    mp_str(&pk, "controls"), mp_channels(&pk, t->ctl, t->nu, "CMD");
    const double *m[4] = {t->A, t->B, t->C, t->D};
    for (int k = 0; k < 4; k++) {
        size_t rows, cols;
        lt_dims(t, k, &rows, &cols);
        char key[2] = {(char)('A' + k), 0};
        mp_str(&pk, key), mp_matrix(&pk, m[k], rows * cols, binary);
    }
}

/* ---------------------------------------------------------------- API */

/* Read the text into a new law and check it. */
int lawtext_read(lawtext **out, const char *path, char *err, size_t errlen)
{
    lt_law *t = calloc(1, sizeof *t);

    *out = NULL;
    if (!t)
        return util_err(err, errlen, "%s: out of memory", path);
    if (lt_read(t, path, err, errlen) || lt_check(t, err, errlen)) {
        free(t);
        return -1;
    }
    *out = t;
    return 0;
}

/* The name line. */
const char *lawtext_name(const lawtext *t)
{
    return t->key[K_NAME];
}

/* Pack into a buffer the caller frees. */
int lawtext_pack(const lawtext *t, int binary, void **buf, size_t *len, char *err,
                 size_t errlen)
{
    msgpack_sbuffer sb;

    msgpack_sbuffer_init(&sb);
    lt_pack(t, &sb, binary);
    if (!sb.data) {
        msgpack_sbuffer_destroy(&sb);
        return util_err(err, errlen, "%s: out of memory", t->path);
    }
    *len = sb.size;
    *buf = msgpack_sbuffer_release(&sb);
    return 0;
}

/* Release a law read by lawtext_read. */
void lawtext_free(lawtext *t)
{
    free(t);
}
