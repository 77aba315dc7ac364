/*
 * lawfile.c -- the built-in control-law plugin: reads a `.law` file (one MessagePack map,
 * format "sarec-law", format_version 1; written by `sarec law pack` or tools/lawset.py)
 * into memory.  The sibling of plantfile.c, with the same approach.
 *
 * config is the path of the file.  create() reads the whole file, checks the bytes with
 * a bounded, non-recursive walk before msgpack-c builds any object (so no declared size
 * can make it allocate more than the file justifies), unpacks, validates every field
 * (including the naming convention of sarec_lawname.h) and copies strings and matrices into
 * the instance; the msgpack zone and the file buffer are freed before create() returns.
 * The law is continuous, in its own channel units: the host maps, converts, discretizes.
 *
 * Errors name the file and the field: "x.law: field 'design_mach': 0.9 disagrees with
 * the name ...".  Content problems give SAREC_EFORMAT; a file that cannot be opened or
 * read gives SAREC_EIO; bad arguments give SAREC_EINVAL.
 */
#include "sarec_plugin.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <msgpack.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sarec_lawname.h"

#ifndef SAREC_VERSION
#define SAREC_VERSION "0.0.0"
#endif

enum {
    LF_FORMAT_VERSION = 1,
    LF_MAX_STATES = 1024,  /* the reader's limit; the host's standard form holds 40 */
    LF_MAX_CHANNELS = 256, /* sensors, and controls, each */
    LF_MAX_DEPTH = 16,     /* container nesting (the schema needs 3) */
    LF_FIELD = 96,         /* room for a field name such as "sensors[255].description" */
    LF_NSTR = 10           /* string fields, in the order of lf_str_keys */
};
#define LF_MAX_FILE ((size_t)1 << 26) /* 64 MiB */

/* Where messages go, and the file they name. */
typedef struct lf_ctx {
    const char *path;
    char *err;
    size_t errlen;
} lf_ctx;

/* One instance: everything info() and ss() hand out, owned here. */
typedef struct lawfile {
    sarec_law_info info;
    char *path;
    char *str[LF_NSTR];
    const char **state_names;
    sarec_channel *sensors, *controls;
    double *mat[4]; /* A B C D, row-major, delivered units */
    size_t count[4];
} lawfile;

typedef struct lf_group {
    const char *name;
    int32_t group;
} lf_group;

/* String fields: required; the last (notes) may be empty. */
static const char *const lf_str_keys[LF_NSTR] = {
    "name", "designer", "function", "configuration", "version",
    "poc",  "release_date", "standard", "notes", "created"};

/* Group words; the first entry's name is the list of them all, for messages.  A sensor
 * may name any output group and a control any input group: the host refuses what is not
 * in the feedback set or not a command, naming the standard. */
static const lf_group lf_in_groups[] = {
    {"POS RAT ACC CMD WG WGDOT NOISE", 0}, {"POS", SAREC_GROUP_POS}, {"RAT", SAREC_GROUP_RAT},
    {"ACC", SAREC_GROUP_ACC}, {"CMD", SAREC_GROUP_CMD}, {"WG", SAREC_GROUP_WG},
    {"WGDOT", SAREC_GROUP_WGDOT}, {"NOISE", SAREC_GROUP_NOISE}, {NULL, 0}};
static const lf_group lf_out_groups[] = {
    {"ACCEL STRAIN LOAD", 0}, {"ACCEL", SAREC_GROUP_ACCEL}, {"STRAIN", SAREC_GROUP_STRAIN},
    {"LOAD", SAREC_GROUP_LOAD}, {NULL, 0}};

/* Write "path: message" into the caller's buffer; return status. */
__attribute__((format(printf, 3, 4))) static int lf_fail(const lf_ctx *c, int status,
                                                         const char *fmt, ...)
{
    char msg[448];
    va_list ap;

    if (c->err && c->errlen) {
        va_start(ap, fmt);
        vsnprintf(msg, sizeof msg, fmt, ap);
        va_end(ap);
        snprintf(c->err, c->errlen, "%s: %s", c->path, msg);
    }
    return status;
}

/* The article and name of a msgpack type, for "expected X, got Y". */
static const char *lf_type(const msgpack_object *o)
{
    static const char *const names[] = {"nil",     "a boolean", "an integer", "an integer",
                                        "a float", "a string",  "an array",   "a map",
                                        "a bin",   "an ext",    "a float"};
    return (unsigned)o->type < sizeof names / sizeof *names ? names[o->type] : "an unknown type";
}

/* A message-safe copy of p[0..size): at most 40 bytes, non-printables as '?'. */
static const char *lf_quote(const char *p, size_t size, char *buf, size_t len)
{
    size_t i, n = size < 40 ? size : 40;

    if (n >= len)
        n = len - 1;
    for (i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)p[i];
        buf[i] = (ch >= 0x20 && ch < 0x7f) ? (char)ch : '?';
    }
    buf[n] = 0;
    return buf;
}

/* 1 if msgpack string s equals the C string lit. */
static int lf_streq(const msgpack_object_str *s, const char *lit)
{
    size_t n = strlen(lit);
    return s->size == n && memcmp(s->ptr, lit, n) == 0;
}

/* The value of a msgpack int or float as a double; -1 if o is not a number. */
static int lf_num(const msgpack_object *o, double *v)
{
    switch (o->type) {
    case MSGPACK_OBJECT_POSITIVE_INTEGER: *v = (double)o->via.u64; return 0;
    case MSGPACK_OBJECT_NEGATIVE_INTEGER: *v = (double)o->via.i64; return 0;
    case MSGPACK_OBJECT_FLOAT32:
    case MSGPACK_OBJECT_FLOAT64: *v = o->via.f64; return 0;
    default: return -1;
    }
}

/* How to print a non-finite value. */
static const char *lf_nonfinite(double v)
{
    return isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
}

/* Walk one MessagePack object at p[0..len) without building it.  Every header, payload
 * and container count must fit in the bytes left (each pending element needs at least
 * one byte), nesting at most LF_MAX_DEPTH.  *end: offset after the object, or of the
 * element where the walk stopped.  Returns 0, -1 (truncated/malformed), -2 (too deep). */
static int lf_scan(const unsigned char *p, size_t len, size_t *end)
{
    uint64_t stack[LF_MAX_DEPTH], pending = 1;
    size_t off = 0, top = 0;

    while (pending > 0) {
        size_t at = off, lw = 0, i;
        uint64_t n = 0, payload = 0, v = 0;
        int kind = 0; /* 0 scalar, 1 sized payload, 2 array, 3 map */
        unsigned b;

        *end = at;
        if (off >= len)
            return -1;
        b = p[off];
        if (b <= 0x7f || b >= 0xe0 || b == 0xc0 || b == 0xc2 || b == 0xc3)
            kind = 0;
        else if (b <= 0x8f)
            kind = 3, n = b & 0x0f;
        else if (b <= 0x9f)
            kind = 2, n = b & 0x0f;
        else if (b <= 0xbf)
            payload = b & 0x1f;
        else if (b >= 0xc4 && b <= 0xc6) /* bin 8/16/32 */
            kind = 1, lw = (size_t)1 << (b - 0xc4);
        else if (b >= 0xc7 && b <= 0xc9) /* ext 8/16/32: length, type byte, data */
            kind = 1, lw = (size_t)1 << (b - 0xc7), payload = 1;
        else if (b == 0xca || b == 0xcb) /* float 32/64 */
            payload = b == 0xca ? 4 : 8;
        else if (b >= 0xcc && b <= 0xcf) /* uint 8..64 */
            payload = (uint64_t)1 << (b - 0xcc);
        else if (b >= 0xd0 && b <= 0xd3) /* int 8..64 */
            payload = (uint64_t)1 << (b - 0xd0);
        else if (b >= 0xd4 && b <= 0xd8) /* fixext 1..16: type byte, data */
            payload = 1 + ((uint64_t)1 << (b - 0xd4));
        else if (b >= 0xd9 && b <= 0xdb) /* str 8/16/32 */
            kind = 1, lw = (size_t)1 << (b - 0xd9);
        else if (b == 0xdc || b == 0xdd) /* array 16/32 */
            kind = 2, lw = b == 0xdc ? 2 : 4;
        else if (b == 0xde || b == 0xdf) /* map 16/32 */
            kind = 3, lw = b == 0xde ? 2 : 4;
        else
            return -1; /* 0xc1, never used */
        if (len - off - 1 < lw)
            return -1;
        for (i = 0; i < lw; i++)
            v = (v << 8) | p[off + 1 + i];
        off += 1 + lw;
        if (kind == 1)
            payload += v;
        else if (lw)
            n = v;
        if (kind == 3)
            n *= 2;
        if (payload > len - off)
            return -1;
        off += (size_t)payload;
        pending--;
        if (kind >= 2 && n > 0) {
            if (top == LF_MAX_DEPTH)
                return -2;
            pending += n;
            if (pending > len - off)
                return -1;
            stack[top++] = n;
        } else {
            while (top > 0 && --stack[top - 1] == 0)
                top--;
        }
    }
    *end = off;
    return 0;
}

/* Find key in map m (prefix names m in messages); a key given twice is an error.  If
 * absent, *out = NULL, which is an error when tname is given; with type >= 0 the value
 * must have that msgpack type (tname says what was expected). */
static int lf_get(const lf_ctx *c, const msgpack_object *m, const char *prefix,
                  const char *key, int type, const char *tname, const msgpack_object **out)
{
    uint32_t i;

    *out = NULL;
    for (i = 0; i < m->via.map.size; i++) {
        const msgpack_object_kv *kv = &m->via.map.ptr[i];
        if (kv->key.type != MSGPACK_OBJECT_STR || !lf_streq(&kv->key.via.str, key))
            continue;
        if (*out)
            return lf_fail(c, SAREC_EFORMAT, "field '%s%s': key given twice", prefix, key);
        *out = &kv->val;
    }
    if (!*out && tname)
        return lf_fail(c, SAREC_EFORMAT, "field '%s%s' missing", prefix, key);
    if (*out && type >= 0 && (int)(*out)->type != type)
        return lf_fail(c, SAREC_EFORMAT, "field '%s%s': expected %s, got %s", prefix, key,
                       tname, lf_type(*out));
    return 0;
}

/* Copy msgpack string s (field names it) into a new C string; refuses NUL bytes and,
 * if nonempty, the empty string. */
static int lf_dup(const lf_ctx *c, const msgpack_object_str *s, const char *field,
                  int nonempty, char **out)
{
    *out = NULL;
    if (nonempty && s->size == 0)
        return lf_fail(c, SAREC_EFORMAT, "field '%s': empty", field);
    if (memchr(s->ptr, 0, s->size))
        return lf_fail(c, SAREC_EFORMAT, "field '%s': contains a NUL byte", field);
    *out = malloc((size_t)s->size + 1);
    if (!*out)
        return lf_fail(c, SAREC_ENOMEM, "out of memory");
    memcpy(*out, s->ptr, s->size);
    (*out)[s->size] = 0;
    return 0;
}

/* Copy the string field prefix+key of map m; required unless optional (then *out stays
 * NULL when absent). */
static int lf_str(const lf_ctx *c, const msgpack_object *m, const char *prefix,
                  const char *key, int nonempty, int optional, char **out)
{
    const msgpack_object *o;
    char field[LF_FIELD];
    int rc = lf_get(c, m, prefix, key, MSGPACK_OBJECT_STR, optional ? NULL : "a string", &o);

    *out = NULL;
    if (rc || !o)
        return rc;
    snprintf(field, sizeof field, "%s%s", prefix, key);
    return lf_dup(c, &o->via.str, field, nonempty, out);
}

/* Look up the required array key of root: min..max entries; *out gets a zeroed array
 * of as many elements of size esize (at least one, so never NULL), *n their count. */
static int lf_list(const lf_ctx *c, const msgpack_object *root, const char *key,
                   const char *tname, const char *empty, uint32_t min, uint32_t max,
                   size_t esize, void **out, uint32_t *n, const msgpack_object **o)
{
    int rc = lf_get(c, root, "", key, MSGPACK_OBJECT_ARRAY, tname, o);

    if (rc)
        return rc;
    if ((*o)->via.array.size < min)
        return lf_fail(c, SAREC_EFORMAT, "field '%s': %s", key, empty);
    if ((*o)->via.array.size > max)
        return lf_fail(c, SAREC_EFORMAT, "field '%s': %u entries, over the limit of %u", key,
                       (*o)->via.array.size, max);
    if (!(*out = calloc((*o)->via.array.size + 1, esize)))
        return lf_fail(c, SAREC_ENOMEM, "out of memory");
    *n = (*o)->via.array.size;
    return 0;
}

/* Check "format" and "format_version". */
static int lf_format(const lf_ctx *c, const msgpack_object *root)
{
    const msgpack_object *o;
    char q[48];
    double v;
    int rc = lf_get(c, root, "", "format", -1, NULL, &o);

    if (rc)
        return rc;
    if (!o)
        return lf_fail(c, SAREC_EFORMAT, "not a sarec control law (field 'format' missing)");
    if (o->type != MSGPACK_OBJECT_STR)
        return lf_fail(c, SAREC_EFORMAT,
                       "not a sarec control law (field 'format': expected a string, got %s)",
                       lf_type(o));
    if (!lf_streq(&o->via.str, "sarec-law"))
        return lf_fail(c, SAREC_EFORMAT, "not a sarec control law (field 'format' is '%s')",
                       lf_quote(o->via.str.ptr, o->via.str.size, q, sizeof q));
    if ((rc = lf_get(c, root, "", "format_version", -1, "an integer", &o)))
        return rc;
    if (lf_num(o, &v))
        return lf_fail(c, SAREC_EFORMAT, "field 'format_version': expected an integer, got %s",
                       lf_type(o));
    if (v != LF_FORMAT_VERSION)
        return lf_fail(c, SAREC_EFORMAT,
                       "field 'format_version': unsupported version %.17g (this reader "
                       "reads version %d)", v, LF_FORMAT_VERSION);
    return 0;
}

/* Read the required number key of root into *v: finite, lo < v (lo <= v if lo_closed)
 * and v < hi; range says so in messages. */
static int lf_number(const lf_ctx *c, const msgpack_object *root, const char *key, double lo,
                     int lo_closed, double hi, const char *range, double *v)
{
    const msgpack_object *o;
    int rc = lf_get(c, root, "", key, -1, "a number", &o);

    if (rc)
        return rc;
    if (lf_num(o, v))
        return lf_fail(c, SAREC_EFORMAT, "field '%s': expected a number, got %s", key,
                       lf_type(o));
    if (!isfinite(*v))
        return lf_fail(c, SAREC_EFORMAT, "field '%s': not finite (%s)", key, lf_nonfinite(*v));
    if (*v >= hi || *v < lo || (!lo_closed && *v == lo))
        return lf_fail(c, SAREC_EFORMAT, "field '%s': %g is outside %s", key, *v, range);
    return 0;
}

/* Read "states" (array of strings, possibly empty: a pure gain law) into lf. */
static int lf_states(const lf_ctx *c, const msgpack_object *root, lawfile *lf)
{
    const msgpack_object *o;
    char field[LF_FIELD];
    void *mem = NULL;
    uint32_t i;
    int rc = lf_list(c, root, "states", "an array of strings", "", 0, LF_MAX_STATES,
                     sizeof *lf->state_names, &mem, &lf->info.n_states, &o);

    lf->state_names = mem;
    if (rc)
        return rc;
    for (i = 0; i < o->via.array.size; i++) {
        const msgpack_object *s = &o->via.array.ptr[i];
        char *copy;
        snprintf(field, sizeof field, "states[%u]", i);
        if (s->type != MSGPACK_OBJECT_STR)
            return lf_fail(c, SAREC_EFORMAT, "field '%s': expected a string, got %s", field,
                           lf_type(s));
        if ((rc = lf_dup(c, &s->via.str, field, 0, &copy)))
            return rc;
        lf->state_names[i] = copy;
    }
    return 0;
}

/* Read the channel list key ("sensors" or "controls") with groups from tab; *out and *n
 * are set as soon as the array exists so that the caller frees whatever was copied. */
static int lf_channels(const lf_ctx *c, const msgpack_object *root, const char *key,
                       const lf_group *tab, sarec_channel **out, uint32_t *n)
{
    static const char *const keys[4] = {"name", "unit", "sign", "description"};
    const msgpack_object *o, *g;
    char prefix[LF_FIELD], q[48];
    uint32_t i, j;
    void *mem = NULL;
    int rc = lf_list(c, root, key, "an array of maps", "no channels", 1, LF_MAX_CHANNELS,
                     sizeof **out, &mem, n, &o);

    *out = mem;
    if (rc)
        return rc;
    for (i = 0; i < *n; i++) {
        const msgpack_object *m = &o->via.array.ptr[i];
        sarec_channel *ch = &(*out)[i];
        char *s[4] = {NULL, NULL, NULL, NULL};
        snprintf(prefix, sizeof prefix, "%s[%u]", key, i);
        if (m->type != MSGPACK_OBJECT_MAP)
            return lf_fail(c, SAREC_EFORMAT, "field '%s': expected a map, got %s", prefix,
                           lf_type(m));
        snprintf(prefix, sizeof prefix, "%s[%u].", key, i);
        for (j = 0; j < 4 && !rc; j++) /* name, unit and sign must not be empty */
            rc = lf_str(c, m, prefix, keys[j], j < 3, 0, &s[j]);
        ch->name = s[0], ch->unit = s[1], ch->sign = s[2], ch->description = s[3];
        if (rc || (rc = lf_get(c, m, prefix, "group", MSGPACK_OBJECT_STR, "a string", &g)))
            return rc;
        for (j = 1; tab[j].name && !lf_streq(&g->via.str, tab[j].name); j++)
            ;
        if (!tab[j].name)
            return lf_fail(c, SAREC_EFORMAT, "field '%sgroup': unknown group '%s' (%s take %s)",
                           prefix, lf_quote(g->via.str.ptr, g->via.str.size, q, sizeof q),
                           key, tab[0].name);
        ch->group = tab[j].group;
        for (j = 0; j < i; j++)
            if (strcmp((*out)[j].name, ch->name) == 0)
                return lf_fail(c, SAREC_EFORMAT,
                               "field '%sname': duplicate name '%s' (also %s[%u])", prefix,
                               lf_quote(ch->name, strlen(ch->name), q, sizeof q), key, j);
    }
    return 0;
}

/* Decode matrix o (field names it) of rows x cols values into a new array *dst: an array
 * of that many numbers or a bin of 8 bytes (little-endian float64) per value; refuses
 * non-numbers and non-finite values. */
static int lf_matrix(const lf_ctx *c, const msgpack_object *o, const char *field,
                     uint32_t rows, uint32_t cols, double **dst)
{
    size_t i, count = (size_t)rows * cols; /* rows, cols <= 1024: no overflow */
    int bin = o->type == MSGPACK_OBJECT_BIN;

    if (!bin && o->type != MSGPACK_OBJECT_ARRAY)
        return lf_fail(c, SAREC_EFORMAT,
                       "field '%s': expected an array of numbers or a bin of float64, got %s",
                       field, lf_type(o));
    if (!bin && o->via.array.size != count)
        return lf_fail(c, SAREC_EFORMAT, "field '%s': expected %zu values (%ux%u), got %u",
                       field, count, rows, cols, o->via.array.size);
    if (bin && (o->via.bin.size % 8 != 0 || o->via.bin.size / 8 != count))
        return lf_fail(c, SAREC_EFORMAT, "field '%s': expected %zu bytes (%ux%u float64), got %u",
                       field, count * 8, rows, cols, o->via.bin.size);
    if (!(*dst = malloc((count + 1) * sizeof **dst))) /* + 1: never malloc(0) */
        return lf_fail(c, SAREC_ENOMEM, "out of memory");
    for (i = 0; i < count; i++) {
        double v;
        if (bin) {
            const unsigned char *b = (const unsigned char *)o->via.bin.ptr + 8 * i;
            uint64_t u = 0;
            int k;
            for (k = 7; k >= 0; k--)
                u = (u << 8) | b[k];
            memcpy(&v, &u, sizeof v);
        } else if (lf_num(&o->via.array.ptr[i], &v)) {
            return lf_fail(c, SAREC_EFORMAT, "field '%s[%zu]': expected a number, got %s",
                           field, i, lf_type(&o->via.array.ptr[i]));
        }
        if (!isfinite(v))
            return lf_fail(c, SAREC_EFORMAT, "field '%s[%zu]': not finite (%s)", field, i,
                           lf_nonfinite(v));
        (*dst)[i] = v;
    }
    return 0;
}

/* Read "A", "B", "C", "D": n x n, n x sensors, controls x n, controls x sensors. */
static int lf_matrices(const lf_ctx *c, const msgpack_object *root, lawfile *lf)
{
    static const char *const keys[4] = {"A", "B", "C", "D"};
    const uint32_t n = lf->info.n_states, ny = lf->info.n_sensors, nu = lf->info.n_controls;
    const uint32_t rows[4] = {n, n, nu, nu}, cols[4] = {n, ny, n, ny};
    const msgpack_object *o;
    int k, rc;

    for (k = 0; k < 4; k++) {
        if ((rc = lf_get(c, root, "", keys[k], -1, "a matrix", &o)) ||
            (rc = lf_matrix(c, o, keys[k], rows[k], cols[k], &lf->mat[k])))
            return rc;
        lf->count[k] = (size_t)rows[k] * cols[k];
    }
    return 0;
}

/* Check the metadata: function word, release date, and the name against the rest. */
static int lf_meta(const lf_ctx *c, lawfile *lf)
{
    const sarec_law_info *in = &lf->info;
    const char *field;
    char why[320], q[48];

    if (!lawname_function_ok(in->function))
        return lf_fail(c, SAREC_EFORMAT, "field 'function': '%s' is not %s",
                       lf_quote(in->function, strlen(in->function), q, sizeof q),
                       LAWNAME_FUNCTIONS);
    if (!lawname_date_ok(in->release_date))
        return lf_fail(c, SAREC_EFORMAT, "field 'release_date': '%s' is not a date YYYY-MM-DD",
                       lf_quote(in->release_date, strlen(in->release_date), q, sizeof q));
    if (lawname_check(in->name, in->designer, in->function, in->configuration, in->design_mach,
                      in->design_q_psf, in->version, &field, why, sizeof why))
        return lf_fail(c, SAREC_EFORMAT, "field '%s': %s", field, why);
    return 0;
}

/* Read the whole regular file c->path into a new buffer *buf of *len bytes. */
static int lf_read_file(const lf_ctx *c, unsigned char **buf, size_t *len)
{
    struct stat st;
    ssize_t r = 1;
    int rc = 0, fd = open(c->path, O_RDONLY | O_CLOEXEC);

    *buf = NULL;
    *len = 0;
    if (fd < 0)
        return lf_fail(c, SAREC_EIO, "cannot open: %s", strerror(errno));
    if (fstat(fd, &st) != 0)
        rc = lf_fail(c, SAREC_EIO, "cannot stat: %s", strerror(errno));
    else if (!S_ISREG(st.st_mode))
        rc = lf_fail(c, SAREC_EIO, "cannot read: %s",
                     S_ISDIR(st.st_mode) ? strerror(EISDIR) : "not a regular file");
    else if (st.st_size < 0 || (uint64_t)st.st_size > LF_MAX_FILE)
        rc = lf_fail(c, SAREC_EFORMAT, "file too large (%lld bytes, the limit is %zu)",
                     (long long)st.st_size, LF_MAX_FILE);
    else if (!(*buf = malloc(st.st_size > 0 ? (size_t)st.st_size : 1)))
        rc = lf_fail(c, SAREC_ENOMEM, "out of memory");
    while (!rc && *len < (size_t)st.st_size && r != 0) { /* r == 0: the file shrank */
        r = read(fd, *buf + *len, (size_t)st.st_size - *len);
        if (r > 0)
            *len += (size_t)r;
        else if (r < 0 && errno != EINTR)
            rc = lf_fail(c, SAREC_EIO, "cannot read: %s", strerror(errno));
    }
    close(fd);
    if (rc) {
        free(*buf);
        *buf = NULL;
    }
    return rc;
}

/* Validate the unpacked root map and copy it into lf. */
static int lf_parse(const lf_ctx *c, const msgpack_object *root, lawfile *lf)
{
    sarec_law_info *in = &lf->info;
    int i, rc;

    if (root->type != MSGPACK_OBJECT_MAP)
        return lf_fail(c, SAREC_EFORMAT, "not a sarec control law (top level is %s, not a map)",
                       lf_type(root));
    if ((rc = lf_format(c, root)))
        return rc;
    for (i = 0; i < LF_NSTR; i++) /* all but notes and created are non-empty */
        if ((rc = lf_str(c, root, "", lf_str_keys[i], i < 8, i == 9, &lf->str[i])))
            return rc;
    in->name = lf->str[0];
    in->designer = lf->str[1];
    in->function = lf->str[2];
    in->configuration = lf->str[3];
    in->version = lf->str[4];
    in->poc = lf->str[5];
    in->release_date = lf->str[6];
    in->standard = lf->str[7];
    in->notes = lf->str[8];
    if ((rc = lf_number(c, root, "design_mach", 0.0, 0, 5.0, "0 < design_mach < 5",
                        &in->design_mach)) ||
        (rc = lf_number(c, root, "design_q_psf", 0.0, 1, 1e6, "0 <= design_q_psf < 1e6",
                        &in->design_q_psf)) ||
        (rc = lf_meta(c, lf)))
        return rc;
    if ((rc = lf_states(c, root, lf)) ||
        (rc = lf_channels(c, root, "sensors", lf_out_groups, &lf->sensors, &in->n_sensors)) ||
        (rc = lf_channels(c, root, "controls", lf_in_groups, &lf->controls, &in->n_controls)))
        return rc;
    return lf_matrices(c, root, lf);
}

/* Free one channel list of n entries (entries may be partly filled). */
static void lf_free_channels(sarec_channel *ch, uint32_t n)
{
    uint32_t i;

    for (i = 0; ch && i < n; i++) {
        free((char *)ch[i].name);
        free((char *)ch[i].unit);
        free((char *)ch[i].sign);
        free((char *)ch[i].description);
    }
    free(ch);
}

/* destroy(): free an instance (NULL is fine). */
static void lf_destroy(void *inst)
{
    lawfile *lf = inst;
    uint32_t i;

    if (!lf)
        return;
    for (i = 0; lf->state_names && i < lf->info.n_states; i++)
        free((char *)lf->state_names[i]);
    free(lf->state_names);
    lf_free_channels(lf->sensors, lf->info.n_sensors);
    lf_free_channels(lf->controls, lf->info.n_controls);
    for (i = 0; i < LF_NSTR; i++)
        free(lf->str[i]);
    for (i = 0; i < 4; i++)
        free(lf->mat[i]);
    free(lf->path);
    free(lf);
}

/* Check the raw bytes (one MessagePack map, nothing after it) before unpacking. */
static int lf_check_bytes(const lf_ctx *c, const unsigned char *buf, size_t len)
{
    size_t end = 0;
    int sc;

    if (len == 0)
        return lf_fail(c, SAREC_EFORMAT, "empty file (not a sarec control law)");
    if ((buf[0] < 0x80 || buf[0] > 0x8f) && buf[0] != 0xde && buf[0] != 0xdf)
        return lf_fail(c, SAREC_EFORMAT, "not a sarec control law (not a MessagePack map)");
    sc = lf_scan(buf, len, &end);
    if (sc == -2)
        return lf_fail(c, SAREC_EFORMAT, "malformed MessagePack (nested deeper than %d at "
                       "byte %zu of %zu)", LF_MAX_DEPTH, end, len);
    if (sc)
        return lf_fail(c, SAREC_EFORMAT, "truncated or malformed MessagePack (ends at byte "
                       "%zu of %zu)", end, len);
    if (end != len)
        return lf_fail(c, SAREC_EFORMAT, "trailing data after the law map (byte %zu of %zu)",
                       end, len);
    return 0;
}

/* create(): read, check and copy the law whose path is config. */
static int lf_create(const sarec_host *host, const char *config, void **inst, char *err,
                     size_t errlen)
{
    lf_ctx c = {"lawfile", err, errlen};
    msgpack_unpacked up;
    unsigned char *buf = NULL;
    lawfile *lf = NULL;
    size_t len = 0, off = 0;
    char msg[512];
    int rc;

    msgpack_unpacked_init(&up);
    if (!inst || !config || !*config) {
        rc = lf_fail(&c, SAREC_EINVAL, "create: %s",
                     inst ? "no law path (config is empty)" : "no instance pointer");
        goto done;
    }
    *inst = NULL;
    c.path = config;
    if ((rc = lf_read_file(&c, &buf, &len)) || (rc = lf_check_bytes(&c, buf, len)))
        goto done;
    switch (msgpack_unpack_next(&up, (const char *)buf, len, &off)) {
    case MSGPACK_UNPACK_SUCCESS:
        break;
    case MSGPACK_UNPACK_NOMEM_ERROR:
        rc = lf_fail(&c, SAREC_ENOMEM, "out of memory while unpacking");
        goto done;
    default:
        rc = lf_fail(&c, SAREC_EFORMAT, "malformed MessagePack (refused by msgpack-c)");
        goto done;
    }
    lf = calloc(1, sizeof *lf);
    if (!lf || !(lf->path = strdup(config))) {
        rc = lf_fail(&c, SAREC_ENOMEM, "out of memory");
        goto done;
    }
    if ((rc = lf_parse(&c, &up.data, lf)))
        goto done;
    lf->info.state_names = lf->state_names;
    lf->info.sensors = lf->sensors;
    lf->info.controls = lf->controls;
    if (host && host->size >= offsetof(sarec_host, log) + sizeof host->log && host->log) {
        snprintf(msg, sizeof msg, "lawfile: %s: '%s', %u states, %u sensors, %u controls",
                 config, lf->info.name, lf->info.n_states, lf->info.n_sensors,
                 lf->info.n_controls);
        host->log(host->ctx, SAREC_LOG_DEBUG, msg);
    }
    *inst = lf;
    lf = NULL;
done:
    lf_destroy(lf);
    msgpack_unpacked_destroy(&up);
    free(buf);
    return rc;
}

/* info(): what the law is; pointers live until destroy(). */
static int lf_info(void *inst, sarec_law_info *out, char *err, size_t errlen)
{
    lf_ctx c = {"lawfile", err, errlen};

    if (!inst || !out)
        return lf_fail(&c, SAREC_EINVAL, "info: no instance or no output");
    *out = ((const lawfile *)inst)->info;
    return 0;
}

/* ss(): copy the stored continuous A, B, C, D (delivered units). */
static int lf_ss(void *inst, double *A, double *B, double *C, double *D, char *err,
                 size_t errlen)
{
    const lawfile *lf = inst;
    lf_ctx c = {lf ? lf->path : "lawfile", err, errlen};
    double *dst[4] = {A, B, C, D};

    if (!lf)
        return lf_fail(&c, SAREC_EINVAL, "ss: no instance");
    for (int k = 0; k < 4; k++) {
        if (!lf->count[k])
            continue;
        if (!dst[k])
            return lf_fail(&c, SAREC_EINVAL, "ss: no buffer for matrix %c", "ABCD"[k]);
        memcpy(dst[k], lf->mat[k], lf->count[k] * sizeof *dst[k]);
    }
    return 0;
}

static const sarec_law_api lf_api = {
    .hdr = {.abi_major = SAREC_ABI_MAJOR,
            .abi_minor = SAREC_ABI_MINOR,
            .size = sizeof(sarec_law_api),
            .kind = SAREC_KIND_LAW,
            .name = "lawfile",
            .version = SAREC_VERSION,
            .description = "control laws from .law files (MessagePack, format version 1)"},
    .create = lf_create,
    .destroy = lf_destroy,
    .info = lf_info,
    .ss = lf_ss,
};

SAREC_EXPORT const sarec_plugin_header *sarec_plugin_entry(void);

/* The plugin's one exported symbol. */
SAREC_EXPORT const sarec_plugin_header *sarec_plugin_entry(void)
{
    return &lf_api.hdr;
}
