/* units.c -- tables of units (dimension, SI factor) and of sign-convention pairs. */
#include <stddef.h>
#include <string.h>

#include "units.h"
#include "util.h"

typedef struct unit_def {
    const char *name;
    const char *dim;  /* dimension tag */
    double si;        /* value in SI units = si * value in this unit */
} unit_def;

#define G0 9.80665          /* standard gravity, m/s^2 */
#define FT 0.3048           /* m */
#define INCH 0.0254         /* m */
#define DEG (3.14159265358979323846 / 180.0)
#define LBF 4.4482216152605 /* N */

static const unit_def UNITS[] = {
    {"g", "accel", G0},           {"m/s^2", "accel", 1.0},
    {"ft/s^2", "accel", FT},      {"in/s^2", "accel", INCH},
    {"deg", "angle", DEG},        {"rad", "angle", 1.0},
    {"deg/s", "angrate", DEG},    {"rad/s", "angrate", 1.0},
    {"deg/s^2", "angacc", DEG},   {"rad/s^2", "angacc", 1.0},
    {"ft/s", "speed", FT},        {"m/s", "speed", 1.0},
    {"in/s", "speed", INCH},      {"microstrain", "strain", 1e-6},
    {"strain", "strain", 1.0},    {"lbf", "force", LBF},
    {"N", "force", 1.0},          {"in-lbf", "moment", LBF * INCH},
    {"ft-lbf", "moment", LBF * FT}, {"N-m", "moment", 1.0},
    {"1", "none", 1.0},
};

static const char *const SIGN_PAIRS[][2] = {
    {"up", "down"},   {"starboard", "port"},  {"fwd", "aft"},
    {"ted", "teu"},   {"nose-up", "nose-down"}, {"tension", "compression"},
};

static const unit_def *unit_find(const char *name)
{
    for (size_t i = 0; i < sizeof UNITS / sizeof UNITS[0]; i++)
        if (strcmp(UNITS[i].name, name) == 0)
            return &UNITS[i];
    return NULL;
}

int units_known(const char *unit) { return unit && unit_find(unit) != NULL; }

int units_factor(const char *from, const char *to, double *f, char *err, size_t errlen)
{
    const unit_def *a = from ? unit_find(from) : NULL, *b = to ? unit_find(to) : NULL;
    if (!a)
        return util_err(err, errlen, "unknown unit '%s'", from ? from : "(null)");
    if (!b)
        return util_err(err, errlen, "unknown unit '%s'", to ? to : "(null)");
    if (strcmp(a->dim, b->dim) != 0)
        return util_err(err, errlen, "unit '%s' cannot be converted to '%s'", from, to);
    *f = a->si / b->si;
    return 0;
}

static int is_none(const char *s) { return !s || !*s || !strcmp(s, "none") || !strcmp(s, "-"); }

int units_sign_known(const char *sign)
{
    if (is_none(sign))
        return 1;
    for (size_t i = 0; i < sizeof SIGN_PAIRS / sizeof SIGN_PAIRS[0]; i++)
        if (!strcmp(SIGN_PAIRS[i][0], sign) || !strcmp(SIGN_PAIRS[i][1], sign))
            return 1;
    return 0;
}

int units_sign(const char *from, const char *to, double *s, char *err, size_t errlen)
{
    if (is_none(from) && is_none(to)) {
        *s = 1.0;
        return 0;
    }
    if (!is_none(from) && !is_none(to)) {
        if (strcmp(from, to) == 0) {
            *s = 1.0;
            return 0;
        }
        for (size_t i = 0; i < sizeof SIGN_PAIRS / sizeof SIGN_PAIRS[0]; i++) {
            if ((!strcmp(SIGN_PAIRS[i][0], from) && !strcmp(SIGN_PAIRS[i][1], to)) ||
                (!strcmp(SIGN_PAIRS[i][1], from) && !strcmp(SIGN_PAIRS[i][0], to))) {
                *s = -1.0;
                return 0;
            }
        }
    }
    return util_err(err, errlen, "sign convention '%s' cannot be converted to '%s'",
                    is_none(from) ? "none" : from, is_none(to) ? "none" : to);
}
