/*
 * sarec_lawname.h -- the control-law naming convention of SAREC-ASV, shared by the `.law`
 * reader plugin (lawfile.c), the host (app/engine/law.c) and law plugins, so they cannot
 * drift apart.  Header-only: every function is static inline and allocates nothing.
 *
 *     <designer><FUNC>_<configuration>_m<MMM>q<QQQ>_<version>
 *     e.g.  NasaFSS_B_m095q050_v1
 *
 * designer and configuration: letters and digits; FUNC: FSS (flutter suppression),
 * GLA (gust load alleviation) or RQE (ride quality enhancement); MMM: design Mach x 100
 * and QQQ: design q in psf, three digits each, each within 0.5 of the field's value;
 * version: letters, digits, '.', '-' and '_'.
 */
#ifndef SAREC_LAWNAME_H
#define SAREC_LAWNAME_H

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The function words, for messages. */
static const char LAWNAME_FUNCTIONS[] = "FSS, GLA or RQE";

/* 1 if the n characters at f are one of the function words. */
static inline int lawname_function_n(const char *f, size_t n)
{
    return f && n == 3 &&
           (!strncmp(f, "FSS", 3) || !strncmp(f, "GLA", 3) || !strncmp(f, "RQE", 3));
}

/* 1 if the string f is one of the function words. */
static inline int lawname_function_ok(const char *f)
{
    return f && lawname_function_n(f, strlen(f));
}

/* 1 if s[0..n) is non-empty and every character is a letter or digit, or one of extra. */
static inline int lawname_word_ok(const char *s, size_t n, const char *extra)
{
    if (n == 0)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
              (c && strchr(extra, c))))
            return 0;
    }
    return 1;
}

/* 1 if s is a date YYYY-MM-DD (month 01..12, day 01..31). */
static inline int lawname_date_ok(const char *s)
{
    if (!s || strlen(s) != 10 || s[4] != '-' || s[7] != '-')
        return 0;
    for (int i = 0; i < 10; i++)
        if (i != 4 && i != 7 && (s[i] < '0' || s[i] > '9'))
            return 0;
    int mo = (s[5] - '0') * 10 + (s[6] - '0'), d = (s[8] - '0') * 10 + (s[9] - '0');
    return mo >= 1 && mo <= 12 && d >= 1 && d <= 31;
}

/* The value of three digits at s, or -1. */
static inline int lawname_3digits(const char *s)
{
    for (int i = 0; i < 3; i++)
        if (s[i] < '0' || s[i] > '9')
            return -1;
    return (s[0] - '0') * 100 + (s[1] - '0') * 10 + (s[2] - '0');
}

/* Check that name follows the convention and agrees with the other fields (any may be
 * NULL: it is then not compared).  0 if so; else -1, *field = the field that disagrees
 * ("name" when the name itself is malformed) and a lowercase reason in why. */
static inline int lawname_check(const char *name, const char *designer, const char *function,
                                const char *configuration, double mach, double q_psf,
                                const char *version, const char **field, char *why,
                                size_t wlen)
{
    static const char form[] = "<designer><FSS|GLA|RQE>_<configuration>_m<MMM>q<QQQ>_<version>,"
                               " e.g. NasaFSS_B_m095q050_v1";
    const char *u1 = name ? strchr(name, '_') : NULL;
    const char *u2 = u1 ? strchr(u1 + 1, '_') : NULL;
    const char *u3 = u2 ? strchr(u2 + 1, '_') : NULL;
    size_t head = u1 ? (size_t)(u1 - name) : 0;

    *field = "name";
    if (!u3 || head < 4 || !lawname_function_n(u1 - 3, 3) ||
        !lawname_word_ok(name, head - 3, "") ||
        !lawname_word_ok(u1 + 1, (size_t)(u2 - u1 - 1), "") || u3 - u2 != 9 ||
        u2[1] != 'm' || lawname_3digits(u2 + 2) < 0 || u2[5] != 'q' ||
        lawname_3digits(u2 + 6) < 0 || !lawname_word_ok(u3 + 1, strlen(u3 + 1), "._-")) {
        snprintf(why, wlen, "'%.64s' does not follow the naming convention %s",
                 name ? name : "", form);
        return -1;
    }
    int mmm = lawname_3digits(u2 + 2), qqq = lawname_3digits(u2 + 6);
    if (designer && (strlen(designer) != head - 3 || strncmp(designer, name, head - 3))) {
        *field = "designer";
        snprintf(why, wlen, "'%.64s' disagrees with the name '%s' (designer '%.*s')", designer,
                 name, (int)(head - 3), name);
        return -1;
    }
    if (function && (strlen(function) != 3 || strncmp(function, u1 - 3, 3) != 0)) {
        *field = "function";
        snprintf(why, wlen, "'%.64s' disagrees with the name '%s' (function '%.3s')", function,
                 name, u1 - 3);
        return -1;
    }
    if (configuration && (strlen(configuration) != (size_t)(u2 - u1 - 1) ||
                          strncmp(configuration, u1 + 1, (size_t)(u2 - u1 - 1)))) {
        *field = "configuration";
        snprintf(why, wlen, "'%.64s' disagrees with the name '%s' (configuration '%.*s')",
                 configuration, name, (int)(u2 - u1 - 1), u1 + 1);
        return -1;
    }
    if (!(fabs(100.0 * mach - mmm) <= 0.5 + 1e-9)) {
        *field = "design_mach";
        snprintf(why, wlen, "%.10g disagrees with the name '%s' (m%03d: Mach %.2f)", mach, name,
                 mmm, mmm / 100.0);
        return -1;
    }
    if (!(fabs(q_psf - qqq) <= 0.5 + 1e-9)) {
        *field = "design_q_psf";
        snprintf(why, wlen, "%.10g psf disagrees with the name '%s' (q%03d: %d psf)", q_psf,
                 name, qqq, qqq);
        return -1;
    }
    if (version && strcmp(version, u3 + 1) != 0) {
        *field = "version";
        snprintf(why, wlen, "'%.64s' disagrees with the name '%s' (version '%s')", version,
                 name, u3 + 1);
        return -1;
    }
    return 0;
}

#endif
