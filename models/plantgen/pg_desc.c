/*
 * pg_desc.c -- the model-description reader of sarec-plantgen.
 *
 * A description is a text file of lines "keyword value ..." ('#' starts a comment); the
 * keywords and their fields are listed in sarec-files(5), MODEL DESCRIPTIONS.  Numeric
 * fields are checked as they are read (each has a name and a rule: positive, >= 0, a
 * fraction, ...); whole-model rules (grids increasing, the elastic axis inside the
 * chord, the sections covering the span, required keywords) are checked at the end.
 * Every message is one line "FILE:LINE: field 'X': problem".
 */
#include "pg.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { PG_MAX_TOK = 64, PG_MAX_DEPTH = 4 };
#define PG_PSF 47.880259 /* Pa per psf */

typedef struct rd {
    pg_desc *d;
    const char *file;
    int line;
    char *err;
    size_t errlen;
    int has_fluid, speed_grid, depth;
    double sp_from, sp_to, sp_step;
    int sp_line;
} rd;

/* Write "FILE:LINE: field 'F': message"; return -1. */
__attribute__((format(printf, 4, 5))) static int fail(rd *r, int line, const char *field,
                                                      const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(r->err, r->errlen, "%s:%d: field '%s': %s", r->file, line, field, msg);
    return -1;
}

/* Parse one number by rule: p > 0, n >= 0, a any, f in [0,1], i integer >= 1, o in (0,1). */
static int num(rd *r, const char *tok, const char *field, char rule, double *v)
{
    char *end;
    if (!tok)
        return fail(r, r->line, field, "missing");
    *v = strtod(tok, &end);
    if (end == tok || *end || !isfinite(*v))
        return fail(r, r->line, field, "not a number: '%s'", tok);
    switch (rule) {
    case 'p': if (*v <= 0) return fail(r, r->line, field, "must be positive (%g)", *v); break;
    case 'n': if (*v < 0) return fail(r, r->line, field, "must not be negative (%g)", *v); break;
    case 'f': if (*v < 0 || *v > 1) return fail(r, r->line, field, "must be in [0, 1] (%g)", *v); break;
    case 'o': if (*v <= 0 || *v >= 1) return fail(r, r->line, field, "must be in (0, 1) (%g)", *v); break;
    case 'i':
        if (*v < 1 || *v != floor(*v) || *v > 1e6)
            return fail(r, r->line, field, "must be a positive integer (%g)", *v);
        break;
    default: break;
    }
    return 0;
}

/* Parse fields tok[0..] by spec "name:rule name:rule ..." into v[]; extra tokens fail. */
static int nums(rd *r, char **tok, int ntok, const char *spec, double *v)
{
    char buf[256], *save = NULL;
    int i = 0;
    snprintf(buf, sizeof buf, "%s", spec);
    for (char *f = strtok_r(buf, " ", &save); f; f = strtok_r(NULL, " ", &save), i++) {
        char *colon = strchr(f, ':');
        *colon = 0;
        if (num(r, i < ntok ? tok[i] : NULL, f, colon[1], &v[i]))
            return -1;
    }
    if (ntok > i)
        return fail(r, r->line, tok[i], "unexpected extra value");
    return 0;
}

/* Copy tokens tok[0..n-1] joined by spaces into dst. */
static void rest(char *dst, size_t len, char **tok, int n)
{
    dst[0] = 0;
    for (int i = 0; i < n; i++) {
        size_t l = strlen(dst);
        snprintf(dst + l, len - l, "%s%s", i ? " " : "", tok[i]);
    }
}

static int word(rd *r, char *dst, size_t len, char **tok, int ntok, int i, const char *field)
{
    if (i >= ntok)
        return fail(r, r->line, field, "missing");
    if (strlen(tok[i]) >= len)
        return fail(r, r->line, field, "too long");
    snprintf(dst, len, "%s", tok[i]);
    return 0;
}

/* A grid list: strictly increasing values by rule into a[]; *n their count. */
static int grid(rd *r, char **tok, int ntok, const char *field, char rule, double *a, int *n)
{
    if (ntok < 1)
        return fail(r, r->line, field, "empty grid");
    if (ntok > PG_MAX_GRID)
        return fail(r, r->line, field, "more than %d values", PG_MAX_GRID);
    for (int i = 0; i < ntok; i++) {
        if (num(r, tok[i], field, rule, &a[i]))
            return -1;
        if (i && a[i] <= a[i - 1])
            return fail(r, r->line, field, "grid not increasing (%g after %g)", a[i], a[i - 1]);
    }
    *n = ntok;
    return 0;
}

/* The number of values from..to by step (step > 0) into *k; at most PG_MAX_GRID, counted
 * as a double first (a tiny step makes it too large for an int). */
static int range_count(rd *r, int line, const char *field, double from, double to,
                       double step, int *k)
{
    double kd = floor((to - from) / step + 1e-9) + 1;
    if (!(kd <= PG_MAX_GRID))
        return fail(r, line, field, "more than %d values", PG_MAX_GRID);
    *k = (int)kd;
    return 0;
}

/* Fill a range from..to by step. */
static int range(rd *r, char **tok, int ntok, const char *field, double *a, int *n)
{
    double v[3];
    int k = 0;
    if (nums(r, tok, ntok, "from:n to:p step:p", v))
        return -1;
    if (v[1] <= v[0])
        return fail(r, r->line, field, "grid not increasing (to %g <= from %g)", v[1], v[0]);
    if (range_count(r, r->line, field, v[0], v[1], v[2], &k))
        return -1;
    for (int i = 0; i < k; i++)
        a[i] = v[0] + i * v[2];
    *n = k;
    return 0;
}

static int room(rd *r, int n, int max, const char *what)
{
    if (n >= max)
        return fail(r, r->line, what, "more than %d entries", max);
    return 0;
}

static int read_file(rd *r, const char *path);

/* One line, already split into tokens; tok[0] is the keyword. */
static int line(rd *r, char **t, int n)
{
    pg_desc *d = r->d;
    const char *k = t[0];
    char **a = t + 1;
    int na = n - 1;
    double v[16];

    if (!strcmp(k, "include")) {
        char p[PG_PATH];
        if (na != 1)
            return fail(r, r->line, "include", "expected one file name");
        const char *slash = strrchr(r->file, '/');
        if (a[0][0] == '/' || !slash)
            snprintf(p, sizeof p, "%s", a[0]);
        else
            snprintf(p, sizeof p, "%.*s/%s", (int)(slash - r->file), r->file, a[0]);
        if (r->depth >= PG_MAX_DEPTH)
            return fail(r, r->line, "include", "nested too deeply");
        rd sub = *r;
        sub.depth++;
        if (read_file(&sub, p))
            return -1;
        r->has_fluid = sub.has_fluid, r->speed_grid = sub.speed_grid;
        r->sp_from = sub.sp_from, r->sp_to = sub.sp_to, r->sp_step = sub.sp_step;
        r->sp_line = sub.sp_line;
        return 0;
    }
    if (!strcmp(k, "name")) { rest(d->name, sizeof d->name, a, na); return 0; }
    if (!strcmp(k, "poc")) { rest(d->poc, sizeof d->poc, a, na); return 0; }
    if (!strcmp(k, "configuration"))
        return word(r, d->configuration, sizeof d->configuration, a, na, 0, "configuration");
    if (!strcmp(k, "standard"))
        return word(r, d->standard, sizeof d->standard, a, na, 0, "standard");
    if (!strcmp(k, "notes")) {
        size_t l = strlen(d->notes);
        char buf[PG_TEXT];
        rest(buf, sizeof buf, a, na);
        snprintf(d->notes + l, sizeof d->notes - l, "%s%s", l ? "\n" : "", buf);
        return 0;
    }
    if (!strcmp(k, "fluid")) {
        if (na >= 1 && !strcmp(a[0], "tunnel")) {
            d->fixed_density = 0;
            r->has_fluid = 1;
            return nums(r, a + 1, na - 1, "a_sound:p", &d->a_sound);
        }
        if (na >= 1 && !strcmp(a[0], "fixed")) {
            d->fixed_density = 1;
            r->has_fluid = 1;
            return nums(r, a + 1, na - 1, "rho:p", &d->rho);
        }
        return fail(r, r->line, "fluid", "expected 'tunnel A_SOUND' or 'fixed RHO'");
    }
    if (!strcmp(k, "mach")) {
        d->mach_line = r->line;
        if (grid(r, a, na, "mach", 'p', d->mach, &d->n_mach))
            return -1;
        for (int i = 0; i < d->n_mach; i++)
            if (d->mach[i] >= 5)
                return fail(r, r->line, "mach", "must be below 5 (%g)", d->mach[i]);
        return 0;
    }
    if (!strcmp(k, "q_psf")) {
        d->q_line = r->line;
        return grid(r, a, na, "q_psf", 'n', d->q_psf, &d->n_q);
    }
    if (!strcmp(k, "q_range")) {
        d->q_line = r->line;
        return range(r, a, na, "q_range", d->q_psf, &d->n_q);
    }
    if (!strcmp(k, "speed_range")) {
        if (nums(r, a, na, "from:p to:p step:p", v))
            return -1;
        if (v[1] <= v[0])
            return fail(r, r->line, "speed_range", "grid not increasing (to %g <= from %g)",
                        v[1], v[0]);
        r->speed_grid = 1, r->sp_from = v[0], r->sp_to = v[1], r->sp_step = v[2];
        r->sp_line = d->q_line = r->line;
        return 0;
    }
    if (!strcmp(k, "modes")) {
        if (nums(r, a, na, "modes:i", v))
            return -1;
        if (v[0] > PG_MAX_MODES)
            return fail(r, r->line, "modes", "more than %d", PG_MAX_MODES);
        d->n_modes = (int)v[0];
        return 0;
    }
    if (!strcmp(k, "zeta")) {
        if (nums(r, a, na, "zeta:n", v))
            return -1;
        if (v[0] >= 1)
            return fail(r, r->line, "zeta", "must be below 1 (%g)", v[0]);
        d->zeta = v[0];
        return 0;
    }
    if (!strcmp(k, "compress")) {
        if (na != 1 || (strcmp(a[0], "on") && strcmp(a[0], "off")))
            return fail(r, r->line, "compress", "expected on or off");
        d->compress = !strcmp(a[0], "on");
        return 0;
    }
    if (!strcmp(k, "transonic")) {
        if (nums(r, a, na, "tr_mach:p tr_width:p tr_gain:n", v))
            return -1;
        d->tr_mach = v[0], d->tr_width = v[1], d->tr_gain = v[2];
        return 0;
    }
    if (!strcmp(k, "supersonic")) {
        if (nums(r, a, na, "sup_start:p sup_full:p", v))
            return -1;
        if (v[1] <= v[0] || v[0] < 1)
            return fail(r, r->line, "sup_full", "need 1 <= sup_start < sup_full");
        d->sup_start = v[0], d->sup_full = v[1];
        return 0;
    }
    if (!strcmp(k, "mn_cap")) {
        if (nums(r, a, na, "mn_cap:o", v))
            return -1;
        d->mn_cap = v[0];
        return 0;
    }
    if (!strcmp(k, "bref")) {
        if (nums(r, a, na, "bref:p", v))
            return -1;
        d->bref = v[0];
        return 0;
    }
    if (!strcmp(k, "wing_strips")) {
        if (nums(r, a, na, "wing_strips:i", v))
            return -1;
        d->wing_strips = (int)v[0];
        return 0;
    }
    if (!strcmp(k, "wing_cla")) {
        if (nums(r, a, na, "wing_cla:p", v))
            return -1;
        d->wing_cla = v[0];
        return 0;
    }
    if (!strcmp(k, "fuselage")) {
        if (room(r, d->n_fus, PG_MAX_SEG, "fuselage") ||
            nums(r, a, na, "from:n to:p nel:i EI:p m:p", v))
            return -1;
        if (v[1] <= v[0])
            return fail(r, r->line, "to", "grid not increasing (to %g <= from %g)", v[1], v[0]);
        pg_beamseg *s = &d->fus[d->n_fus++];
        memset(s, 0, sizeof *s);
        s->from = v[0], s->to = v[1], s->nel = (int)v[2], s->EI = v[3], s->m = v[4];
        s->line = r->line;
        return 0;
    }
    if (!strcmp(k, "mount") || !strcmp(k, "attach")) {
        int isat = k[0] == 'a';
        if (room(r, isat ? d->n_att : d->n_mount, PG_MAX_ITEM, k) || nums(r, a, na, "x:n k:p", v))
            return -1;
        pg_spring *s = isat ? &d->att[d->n_att++] : &d->mount[d->n_mount++];
        s->x = v[0], s->k = v[1], s->line = r->line;
        return 0;
    }
    if (!strcmp(k, "mass")) {
        if (room(r, d->n_mass, PG_MAX_ITEM, "mass") || nums(r, a, na, "x:n mass:p Iy:n", v))
            return -1;
        pg_mass *m = &d->mass[d->n_mass++];
        m->x = v[0], m->m = v[1], m->Iy = v[2], m->line = r->line;
        return 0;
    }
    if (!strcmp(k, "ea")) {
        if (room(r, d->n_ea, PG_MAX_SEG, "ea") || nums(r, a, na, "x:a y:n nel:i", v))
            return -1;
        if (d->n_ea && v[1] <= d->ea_y[d->n_ea - 1])
            return fail(r, r->line, "ea", "grid not increasing (y %g after %g)", v[1],
                        d->ea_y[d->n_ea - 1]);
        d->ea_x[d->n_ea] = v[0], d->ea_y[d->n_ea] = v[1], d->ea_nel[d->n_ea] = (int)v[2];
        d->ea_line[d->n_ea++] = r->line;
        return 0;
    }
    if (!strcmp(k, "wing_section")) {
        if (room(r, d->n_wsec, PG_MAX_SEG, "wing_section") ||
            nums(r, a, na, "y0:n y1:p EI:p GJ:p m:p xcg:a Ia:p", v))
            return -1;
        if (v[1] <= v[0])
            return fail(r, r->line, "y1", "grid not increasing (y1 %g <= y0 %g)", v[1], v[0]);
        pg_beamseg *s = &d->wsec[d->n_wsec++];
        memset(s, 0, sizeof *s);
        s->from = v[0], s->to = v[1], s->EI = v[2], s->GJ = v[3], s->m = v[4];
        s->xcg = v[5], s->Ia = v[6], s->line = r->line;
        if (s->Ia < s->m * s->xcg * s->xcg)
            return fail(r, r->line, "Ia", "less than m xcg^2 (negative inertia about the CG)");
        return 0;
    }
    if (!strcmp(k, "planform")) {
        if (room(r, d->n_pf, PG_MAX_SEG, "planform") || nums(r, a, na, "y:n le:a te:a", v))
            return -1;
        if (d->n_pf && v[0] <= d->pf_y[d->n_pf - 1])
            return fail(r, r->line, "planform", "grid not increasing (y %g after %g)", v[0],
                        d->pf_y[d->n_pf - 1]);
        if (v[2] <= v[1])
            return fail(r, r->line, "te", "trailing edge not aft of the leading edge");
        d->pf_y[d->n_pf] = v[0], d->pf_le[d->n_pf] = v[1], d->pf_te[d->n_pf] = v[2];
        d->pf_line[d->n_pf++] = r->line;
        return 0;
    }
    if (!strcmp(k, "root")) {
        d->root_line = r->line;
        if (na == 1 && !strcmp(a[0], "clamp")) {
            d->root_clamp = 1;
            return 0;
        }
        if (na >= 1 && !strcmp(a[0], "free")) {
            d->root_clamp = 0;
            if (nums(r, a + 1, na - 1, "root_roll:p", v))
                return -1;
            d->root_roll = v[0];
            return 0;
        }
        return fail(r, r->line, "root", "expected 'clamp' or 'free ROLL_STIFFNESS'");
    }
    if (!strcmp(k, "nacelle")) {
        if (room(r, d->n_nac, PG_MAX_ITEM, "nacelle"))
            return -1;
        pg_nacelle *c = &d->nac[d->n_nac];
        if (word(r, c->name, sizeof c->name, a, na, 0, "nacelle") ||
            nums(r, a + 1, na - 1, "y:n xa:a x:a z:a mass:p Iy:p kz:p kt:p ky:p", v))
            return -1;
        c->y = v[0], c->xa = v[1], c->x = v[2], c->z = v[3], c->mass = v[4], c->Iy = v[5];
        c->kz = v[6], c->kt = v[7], c->ky = v[8], c->line = r->line;
        d->n_nac++;
        return 0;
    }
    if (!strcmp(k, "nacelle_mass_factor") || !strcmp(k, "pylon_factor")) {
        if (nums(r, a, na, k[0] == 'n' ? "nacelle_mass_factor:p" : "pylon_factor:p", v))
            return -1;
        *(k[0] == 'n' ? &d->nac_mass_factor : &d->pylon_factor) = v[0];
        return 0;
    }
    if (!strcmp(k, "surface")) {
        if (room(r, d->n_surf, PG_MAX_ITEM, "surface"))
            return -1;
        pg_surface *s = &d->surf[d->n_surf];
        memset(s, 0, sizeof *s);
        if (word(r, s->name, sizeof s->name, a, na, 0, "surface"))
            return -1;
        if (na >= 2 && !strcmp(a[1], "allmoving")) {
            if (nums(r, a + 2, na - 2,
                     "hinge:n y0:n y1:p le0:a le1:a c0:p c1:p mass:n xcg:a Ih:n cla:p strips:i", v))
                return -1;
            s->kind = PG_SURF_ALLMOVING;
            s->hinge = v[0], s->y0 = v[1], s->y1 = v[2], s->le0 = v[3], s->le1 = v[4];
            s->c0 = v[5], s->c1 = v[6], s->mass = v[7], s->xcg = v[8], s->Ih = v[9];
            s->cla = v[10], s->strips = (int)v[11];
        } else if (na >= 2 && !strcmp(a[1], "flap")) {
            if (nums(r, a + 2, na - 2, "y0:n y1:p hfrac:o mass:n xcg:a Ih:n", v))
                return -1;
            s->kind = PG_SURF_FLAP;
            s->y0 = v[0], s->y1 = v[1], s->hfrac = v[2], s->mass = v[3], s->xcg = v[4];
            s->Ih = v[5];
        } else
            return fail(r, r->line, "surface", "expected NAME allmoving ... or NAME flap ...");
        if (s->y1 <= s->y0)
            return fail(r, r->line, "y1", "grid not increasing (y1 %g <= y0 %g)", s->y1, s->y0);
        if (s->Ih < s->mass * s->xcg * s->xcg)
            return fail(r, r->line, "Ih", "less than mass xcg^2");
        s->act_p1 = 200, s->act_w2 = 250, s->act_z2 = 0.6;
        s->line = r->line;
        d->n_surf++;
        return 0;
    }
    if (!strcmp(k, "actuator")) {
        int i;
        for (i = 0; i < d->n_surf; i++)
            if (na && !strcmp(d->surf[i].name, a[0]))
                break;
        if (i == d->n_surf)
            return fail(r, r->line, "actuator", "no surface named '%s' before this line",
                        na ? a[0] : "");
        if (nums(r, a + 1, na - 1, "p1:p w2:p z2:p", v))
            return -1;
        d->surf[i].act_p1 = v[0], d->surf[i].act_w2 = v[1], d->surf[i].act_z2 = v[2];
        return 0;
    }
    if (!strcmp(k, "actuators")) {
        if (na != 3 || strcmp(a[0], "internal"))
            return fail(r, r->line, "actuators", "expected 'internal UNIT SIGN'");
        d->act_internal = 1;
        if (word(r, d->cmd_unit, sizeof d->cmd_unit, a, na, 1, "unit") ||
            word(r, d->cmd_sign, sizeof d->cmd_sign, a, na, 2, "sign"))
            return -1;
        if (strcmp(d->cmd_unit, "deg") && strcmp(d->cmd_unit, "rad"))
            return fail(r, r->line, "unit", "expected deg or rad");
        if (strcmp(d->cmd_sign, "ted") && strcmp(d->cmd_sign, "teu"))
            return fail(r, r->line, "sign", "expected ted or teu");
        return 0;
    }
    if (!strcmp(k, "turbulence")) {
        if (na < 1 || strcmp(a[0], "dryden"))
            return fail(r, r->line, "turbulence", "expected 'dryden SIGMA SCALE'");
        if (nums(r, a + 1, na - 1, "sigma:p scale:p", v))
            return -1;
        d->turb_internal = 1, d->turb_sigma = v[0], d->turb_scale = v[1];
        return 0;
    }
    if (!strcmp(k, "zone")) {
        if (room(r, d->n_zone, PG_MAX_ITEM, "zone"))
            return -1;
        pg_zone *z = &d->zone[d->n_zone];
        if (word(r, z->name, sizeof z->name, a, na, 0, "zone") ||
            nums(r, a + 1, na - 1, "x:a", v))
            return -1;
        if (d->n_zone && v[0] <= d->zone[d->n_zone - 1].x)
            return fail(r, r->line, "zone", "grid not increasing (x %g after %g)", v[0],
                        d->zone[d->n_zone - 1].x);
        z->x = v[0], z->line = r->line;
        d->n_zone++;
        return 0;
    }
    if (!strcmp(k, "accel")) {
        if (room(r, d->n_acc, PG_MAX_SENSOR, "accel"))
            return -1;
        pg_accel *c = &d->acc[d->n_acc];
        memset(c, 0, sizeof *c);
        c->line = r->line, c->dir = 2;
        if (word(r, c->name, sizeof c->name, a, na, 0, "accel") || na < 2)
            return na < 2 ? fail(r, r->line, "body", "missing") : -1;
        int used;
        if (!strcmp(a[1], "wing")) {
            c->body = PG_BODY_WING, used = 4;
            if (nums(r, a + 2, na < 4 ? na - 2 : 2, "y:n chord:f", v))
                return -1;
            c->a = v[0], c->b = v[1];
        } else if (!strcmp(a[1], "fuselage")) {
            c->body = PG_BODY_FUSELAGE, used = 3;
            if (nums(r, a + 2, na < 3 ? na - 2 : 1, "x:a", v))
                return -1;
            c->a = v[0];
        } else if (!strcmp(a[1], "nacelle")) {
            c->body = PG_BODY_NACELLE, used = 5;
            int i;
            for (i = 0; i < d->n_nac; i++)
                if (na > 2 && !strcmp(d->nac[i].name, a[2]))
                    break;
            if (i == d->n_nac)
                return fail(r, r->line, "nacelle", "no nacelle named '%s' before this line",
                            na > 2 ? a[2] : "");
            c->nacelle = i;
            if (nums(r, a + 3, na < 4 ? na - 3 : 1, "dx:a", v))
                return -1;
            c->a = v[0];
            if (na < 5 || (strcmp(a[4], "z") && strcmp(a[4], "y")))
                return fail(r, r->line, "dir", "expected z or y");
            c->dir = a[4][0] == 'z' ? 2 : 1;
        } else
            return fail(r, r->line, "body", "expected wing, fuselage or nacelle");
        if (word(r, c->sign, sizeof c->sign, a, na, used, "sign"))
            return -1;
        rest(c->desc, sizeof c->desc, a + used + 1, na - used - 1);
        d->n_acc++;
        return 0;
    }
    if (!strcmp(k, "strain")) {
        if (room(r, d->n_sg, PG_MAX_SENSOR, "strain"))
            return -1;
        pg_strain *g = &d->sg[d->n_sg];
        memset(g, 0, sizeof *g);
        if (word(r, g->name, sizeof g->name, a, na, 0, "strain") ||
            nums(r, a + 1, na < 4 ? na - 1 : 3, "y:n depth:p rt:p", v))
            return -1;
        g->y = v[0], g->t = v[1], g->rt = v[2], g->line = r->line;
        if (na < 6 || (strcmp(a[4], "upper") && strcmp(a[4], "lower")) ||
            (strcmp(a[5], "bend") && strcmp(a[5], "torsion")))
            return fail(r, r->line, "surface", "expected upper|lower bend|torsion");
        g->upper = !strcmp(a[4], "upper"), g->torsion = !strcmp(a[5], "torsion");
        rest(g->desc, sizeof g->desc, a + 6, na - 6);
        d->n_sg++;
        return 0;
    }
    if (!strcmp(k, "load")) {
        if (room(r, d->n_ld, PG_MAX_LOAD, "load"))
            return -1;
        pg_load *l = &d->ld[d->n_ld];
        if (word(r, l->name, sizeof l->name, a, na, 0, "load"))
            return -1;
        if (na < 2)
            return fail(r, r->line, "kind", "missing");
        l->kind = !strcmp(a[1], "shear") ? PG_LOAD_SHEAR : !strcmp(a[1], "bending") ?
                  PG_LOAD_BENDING : !strcmp(a[1], "torsion") ? PG_LOAD_TORSION : 0;
        if (!l->kind)
            return fail(r, r->line, "kind", "expected shear, bending or torsion");
        rest(l->desc, sizeof l->desc, a + 2, na - 2);
        l->line = r->line;
        d->n_ld++;
        return 0;
    }
    return fail(r, r->line, k, "unknown keyword");
}

/* Read one file (the top one or an include). */
static int read_file(rd *r, const char *path)
{
    FILE *f = fopen(path, "r");
    char buf[4096];
    if (!f) {
        snprintf(r->err, r->errlen, "%s: cannot open", path);
        return -1;
    }
    r->file = path;
    r->line = 0;
    int rc = 0;
    while (!rc && fgets(buf, sizeof buf, f)) {
        char *tok[PG_MAX_TOK], *save = NULL;
        int n = 0;
        r->line++;
        char *hash = strchr(buf, '#');
        if (hash)
            *hash = 0;
        for (char *t = strtok_r(buf, " \t\r\n", &save); t && n < PG_MAX_TOK;
             t = strtok_r(NULL, " \t\r\n", &save))
            tok[n++] = t;
        if (n)
            rc = line(r, tok, n);
    }
    fclose(f);
    return rc;
}

int pg_planform(const pg_desc *d, double y, double *le, double *chord)
{
    if (d->n_pf < 2 || y < d->pf_y[0] - 1e-12 || y > d->pf_y[d->n_pf - 1] + 1e-12)
        return -1;
    int i = 0;
    while (i < d->n_pf - 2 && y > d->pf_y[i + 1])
        i++;
    double t = (y - d->pf_y[i]) / (d->pf_y[i + 1] - d->pf_y[i]);
    double l = d->pf_le[i] + t * (d->pf_le[i + 1] - d->pf_le[i]);
    double te = d->pf_te[i] + t * (d->pf_te[i + 1] - d->pf_te[i]);
    *le = l, *chord = te - l;
    return 0;
}

/* Whole-model checks after reading. */
static int check(rd *r, const char *path, int last)
{
    pg_desc *d = r->d;
    r->file = path;
    if (!d->standard[0]) return fail(r, last, "standard", "missing");
    if (!r->has_fluid) return fail(r, last, "fluid", "missing");
    if (!d->n_mach) return fail(r, last, "mach", "missing");
    if (r->speed_grid) {
        if (!d->fixed_density)
            return fail(r, r->sp_line, "speed_range", "needs 'fluid fixed RHO'");
        int k = 0;
        if (range_count(r, r->sp_line, "speed_range", r->sp_from, r->sp_to, r->sp_step, &k))
            return -1;
        for (int i = 0; i < k; i++) {
            double U = r->sp_from + i * r->sp_step;
            d->q_psf[i] = 0.5 * d->rho * U * U / PG_PSF;
        }
        d->n_q = k;
    }
    if (!d->n_q) return fail(r, last, "q_psf", "missing");
    if (!d->n_modes) return fail(r, last, "modes", "missing");
    if (d->n_ea < 2) return fail(r, last, "ea", "need at least two elastic-axis vertices");
    if (d->n_pf < 2) return fail(r, last, "planform", "need at least two stations");
    if (!d->n_wsec) return fail(r, last, "wing_section", "missing");
    if (!d->root_line) return fail(r, last, "root", "missing");
    if (!d->root_clamp && !d->n_fus)
        return fail(r, d->root_line, "root", "a free root needs a fuselage beam");
    if (!d->root_clamp && !d->n_att)
        return fail(r, d->root_line, "attach", "a free root needs attachments");
    if (d->n_fus && d->n_mount < 2) return fail(r, last, "mount", "need two mount springs");
    for (int i = 0; i < d->n_ea; i++) {
        double le, c;
        if (pg_planform(d, d->ea_y[i], &le, &c))
            return fail(r, d->ea_line[i], "ea", "span station %g outside the planform",
                        d->ea_y[i]);
        if (d->ea_x[i] <= le || d->ea_x[i] >= le + c)
            return fail(r, d->ea_line[i], "ea",
                        "elastic axis outside the chord (x %g, chord %g..%g)", d->ea_x[i],
                        le, le + c);
    }
    /* the sections must cover the elastic axis span without gaps */
    double y0 = d->ea_y[0], y1 = d->ea_y[d->n_ea - 1];
    for (double y = y0; y <= y1; y += (y1 - y0) / 200) {
        int ok = 0;
        for (int i = 0; i < d->n_wsec; i++)
            ok |= y >= d->wsec[i].from - 1e-9 && y <= d->wsec[i].to + 1e-9;
        if (!ok)
            return fail(r, d->wsec[0].line, "wing_section", "no section covers span %g", y);
    }
    for (int i = 0; i < d->n_surf; i++) {
        const pg_surface *s = &d->surf[i];
        double le, c;
        if (s->kind == PG_SURF_FLAP && (pg_planform(d, s->y0, &le, &c) ||
                                        pg_planform(d, s->y1, &le, &c)))
            return fail(r, s->line, "y1", "flap outside the wing planform");
    }
    if (!d->n_zone) {
        snprintf(d->zone[0].name, sizeof d->zone[0].name, "all");
        d->zone[0].x = 0, d->n_zone = 1;
    }
    for (int i = 0; i < d->n_nac; i++) {
        d->nac[i].mass *= d->nac_mass_factor, d->nac[i].Iy *= d->nac_mass_factor;
        d->nac[i].kz *= d->pylon_factor, d->nac[i].kt *= d->pylon_factor;
        d->nac[i].ky *= d->pylon_factor;
    }
    return 0;
}

int pg_desc_read(pg_desc *d, const char *path, char *err, size_t errlen)
{
    memset(d, 0, sizeof *d);
    snprintf(d->path, sizeof d->path, "%s", path);
    snprintf(d->name, sizeof d->name, "plantgen");
    d->zeta = 0.02, d->compress = 1, d->mn_cap = 0.92;
    d->tr_mach = 0.97, d->tr_width = 0.05, d->tr_gain = 0;
    d->sup_start = 1.02, d->sup_full = 1.08;
    d->wing_strips = 16, d->wing_cla = 1;
    d->nac_mass_factor = 1, d->pylon_factor = 1;
    rd r = {.d = d, .file = path, .err = err, .errlen = errlen};
    if (read_file(&r, path))
        return -1;
    return check(&r, path, r.line);
}
