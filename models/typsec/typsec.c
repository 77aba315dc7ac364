/*
 * typsec.c -- the example sarec plant plugin: a pitch-plunge typical section with a
 * trailing-edge flap in a wind tunnel, Theodorsen's unsteady thin-airfoil aerodynamics
 * put in state space with R. T. Jones' two-lag approximation of C(k).  The model is
 * computed, not read from a file, so it answers at any Mach and dynamic pressure.
 *
 * It is also the template for your own computed plant: copy this file, change the
 * parameters (ts_params, DEFAULTS, OPTS), the states and channels (STATE_NAMES, INPUTS,
 * OUTPUTS) and the physics (ts_model); the plugin glue at the bottom stays as it is:
 *     cc -shared -fPIC -fvisibility=hidden -I<prefix>/include -o myplant.so myplant.c -lm
 *
 * ---- Conventions (Theodorsen 1935; Hodges & Pierce, ch. 5)
 *   x       chordwise station in semichords from midchord, aft positive (LE -1, TE +1)
 *   b       semichord, ft;  a elastic (pitch) axis, e centre of mass, c flap hinge: stations
 *   h       plunge of the elastic axis, ft, positive DOWN (Theodorsen's sign)
 *   theta   pitch, rad, positive nose up
 *   beta    flap angle relative to the section, rad, positive trailing edge down
 *   wg      vertical gust velocity, ft/s, positive up
 *   L       aerodynamic lift per unit span, lbf/ft, positive up
 *   M       aerodynamic moment about the elastic axis per span, ft-lbf/ft, nose up
 *   U, rho  tunnel speed ft/s and density slug/ft^3;  q = rho U^2 / 2 psf
 *
 * ---- Structure, per unit span (the flap is massless: no flap inertia terms)
 *   m hdd + S thdd + c_h hd + k_h h = -L              m = mu pi rho_ref b^2     slug/ft
 *   S hdd + I thdd + c_t thd + k_t th = M             S = m b (e - a),  I = m b^2 r2
 *   k_h = m w_h^2, k_t = I w_t^2, w_h = sigma w_t,    c_h = 2 zeta m w_h, c_t = 2 zeta I w_t
 * mu is the mass ratio m / (pi rho b^2) at the reference density rho_ref: the section is
 * fixed, and at a given Mach a higher q means a denser test medium (heavy gas bled in).
 *
 * ---- Aerodynamics (Theodorsen 1935, with his flap functions T_i of the hinge c)
 *   Q  = U th + hd + b (1/2 - a) thd + (U/pi) T10 beta + (b/2pi) T11 betad + wg
 *        (U times the effective angle of attack: the upwash at 3/4 chord, ft/s)
 *   C Q ~ Q/2 + A1 w1 + A2 w2,   w_i' = (b_i U / b)(Q - w_i)                  (Jones 1940)
 *        A1 = 0.165, b1 = 0.0455, A2 = 0.335, b2 = 0.3, the same as
 *        C(k) ~ 1 - A1 ik/(ik + b1) - A2 ik/(ik + b2);  w1, w2 are Q lagged, ft/s
 *   L  = pi rho b^2 [hdd + wgd + U thd - b a thdd - (U/pi) T4 betad - (b/pi) T1 betadd]
 *        + P 2 pi rho U b  C Q
 *   M  = -rho b^2 [pi (1/2 - a) U b thd + pi b^2 (1/8 + a^2) thdd + (T4 + T10) U^2 beta
 *                  + (T1 - T8 - (c - a) T4 + T11/2) U b betad
 *                  - (T7 + (c - a) T1) b^2 betadd - pi a b (hdd + wgd)]
 *        + P 2 pi rho U b^2 (a + 1/2)  C Q
 *   P  = 1/sqrt(1 - Mach^2) with pg=1 (on the circulatory terms only), 1 with pg=0.
 * The gust is uniform over the chord (wavelength >> chord).  To the airfoil it is the
 * same as a downward plunge velocity wg, so it enters Q (circulatory lift, through the
 * same Jones lags rather than Sears' function) and the apparent mass through wgd.
 *
 * ---- State space  x' = A x + B u,  y = C x + D u   (in the channel units)
 *   x = [h ft, theta rad, hd ft/s, thd rad/s, w1 ft/s, w2 ft/s]
 *   u = [FLAPPOS deg, FLAPRAT deg/s, FLAPACC deg/s^2, WG ft/s, WGDOT ft/s^2]
 *   y = [TSLEZ, TSEAZ, TSTEZ g (vertical, up), TSLIFT lbf (up), TSMOM ft-lbf (nose up)]
 * The apparent mass joins the structural mass, so the accelerations -- and through
 * them the accelerometers and the loads -- depend directly on the inputs (D != 0).
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plugin_common.h"
#include "sarec_plugin.h"

enum { NX = 6, NU = 5, NY = 5, MAX_GRID = 512, SPEC_LEN = 256 };

static const double PI = 3.14159265358979323846;
static const double DEG = 3.14159265358979323846 / 180.0; /* rad per deg */
static const double G0 = 32.174049;                       /* standard gravity, ft/s^2 */

/* Jones' two-lag fit of Theodorsen's C(k): gains A_i and poles b_i (per semichord). */
static const double JONES_A[2] = {0.165, 0.335};
static const double JONES_B[2] = {0.0455, 0.3};

/* ---------------------------------------------------------- parameters and options */

typedef struct ts_params {
    double a, e, mu, r2, sigma, c;   /* nondimensional, as Hodges & Pierce */
    double b, ftheta, asound, zeta;  /* semichord ft, pitch frequency Hz, ft/s, damping ratio */
    double rho_ref, span, pg;        /* slug/ft^3; model span ft (loads); 1 = Prandtl-Glauert */
} ts_params;

/* The Hodges & Pierce section, a 20 % chord flap, and a 2-ft-chord model with a 20 Hz
 * pitch mode whose mass ratio 20 is quoted at sea-level air density: m = 0.149 slug/ft
 * (4.8 lb per ft of span).  zeta = 0 keeps the textbook check clean; a real model has
 * 0.01 to 0.02. */
static const ts_params DEFAULTS = {
    .a = -0.2, .e = -0.1, .mu = 20.0, .r2 = 0.24, .sigma = 0.4, .c = 0.6,
    .b = 1.0, .ftheta = 20.0, .asound = 1100.0, .zeta = 0.0,
    .rho_ref = 0.0023769, .span = 1.0, .pg = 1.0,
};
static const char DEFAULT_MACH[] = "0.3:0.8:6", DEFAULT_Q[] = "0:150:31";

/* A numeric option and the values it accepts. */
enum { OPT_OPEN, OPT_LO_CLOSED, OPT_SWITCH }; /* in (lo, hi); in [lo, hi); exactly 0 or 1 */
typedef struct ts_opt {
    const char *key;
    size_t off; /* offsetof(ts_params, field) */
    double lo, hi;
    int kind;
} ts_opt;

static const ts_opt OPTS[] = {
    {"a", offsetof(ts_params, a), -1.0, 1.0, OPT_OPEN},
    {"e", offsetof(ts_params, e), -1.0, 1.0, OPT_OPEN},
    {"mu", offsetof(ts_params, mu), 0.0, HUGE_VAL, OPT_OPEN},
    {"r2", offsetof(ts_params, r2), 0.0, HUGE_VAL, OPT_OPEN},
    {"sigma", offsetof(ts_params, sigma), 0.0, HUGE_VAL, OPT_OPEN},
    {"c", offsetof(ts_params, c), -1.0, 1.0, OPT_OPEN},
    {"b", offsetof(ts_params, b), 0.0, HUGE_VAL, OPT_OPEN},
    {"ftheta", offsetof(ts_params, ftheta), 0.0, HUGE_VAL, OPT_OPEN},
    {"asound", offsetof(ts_params, asound), 0.0, HUGE_VAL, OPT_OPEN},
    {"zeta", offsetof(ts_params, zeta), 0.0, 1.0, OPT_LO_CLOSED},
    {"rho_ref", offsetof(ts_params, rho_ref), 0.0, HUGE_VAL, OPT_OPEN},
    {"span", offsetof(ts_params, span), 0.0, HUGE_VAL, OPT_OPEN},
    {"pg", offsetof(ts_params, pg), 0.0, 1.0, OPT_SWITCH},
};
enum { N_OPTS = sizeof OPTS / sizeof OPTS[0] };

/* The instance holds everything a call needs; the plugin has no global mutable state. */
typedef struct ts_inst {
    ts_params p;
    double T1, T4, T7, T8, T10, T11;     /* Theodorsen's flap functions at the hinge c */
    uint32_t n_mach, n_q;
    double mach[MAX_GRID], q[MAX_GRID];  /* the grid point() serves, q in psf */
    char mach_spec[SPEC_LEN], q_spec[SPEC_LEN];
    char configuration[1024];            /* every option as used, for info() */
} ts_inst;

/* Write a message to (err, errlen) and return code. */

/* ---------------------------------------------------------------------- the model */

/* The plant at speed U (ft/s), density rho (slug/ft^3), Prandtl-Glauert factor P:
 * A is NX x NX, B NX x NU, C NY x NX, D NY x NU, row-major, in the channel units. */
static void ts_model(const ts_inst *s, double U, double rho, double P, double *A,
                     double *B, double *C, double *D)
{
    const ts_params *p = &s->p;
    const double a = p->a, b = p->b, c = p->c;
    const double ucv[NU] = {DEG, DEG, DEG, 1.0, 1.0}; /* channel units -> rad, ft */

    /* Structure, per ft of span. */
    double wt = 2.0 * PI * p->ftheta, wh = p->sigma * wt;     /* rad/s */
    double m = p->mu * PI * p->rho_ref * b * b;                /* slug/ft */
    double S = m * b * (p->e - a), I = m * b * b * p->r2;      /* slug, slug ft */
    double kh = m * wh * wh, kt = I * wt * wt;                 /* lbf/ft/ft, ft-lbf/ft/rad */
    double ch = 2.0 * p->zeta * m * wh, ct = 2.0 * p->zeta * I * wt;

    /* Q = dQx.x + dQu.u, x and u in the model's units (rad, ft). */
    double dQx[NX] = {0.0, U, 1.0, b * (0.5 - a), 0.0, 0.0};
    double dQu[NU] = {U * s->T10 / PI, b * s->T11 / (2.0 * PI), 0.0, 1.0, 0.0};

    /* L = Lacc.[hdd thdd] + Lx.x + Lu.u, and M likewise: first the noncirculatory part. */
    double nc = PI * rho * b * b, rb2 = rho * b * b;  /* nc: apparent mass, slug/ft */
    double Lacc[2] = {nc, -nc * b * a};
    double Macc[2] = {nc * a * b, -nc * b * b * (0.125 + a * a)};
    double Lx[NX] = {0}, Mx[NX] = {0}, Lu[NU] = {0}, Mu[NU] = {0};
    Lx[3] = nc * U;
    Mx[3] = -nc * (0.5 - a) * U * b;
    Lu[1] = -nc * U * s->T4 / PI;
    Lu[2] = -nc * b * s->T1 / PI;
    Lu[4] = nc;
    Mu[0] = -rb2 * (s->T4 + s->T10) * U * U;
    Mu[1] = -rb2 * (s->T1 - s->T8 - (c - a) * s->T4 + 0.5 * s->T11) * U * b;
    Mu[2] = rb2 * (s->T7 + (c - a) * s->T1) * b * b;
    Mu[4] = nc * a * b;
    /* Then the circulatory lift P 2 pi rho U b (Q/2 + A1 w1 + A2 w2), acting at the
     * quarter chord: its moment arm about the elastic axis is b (a + 1/2). */
    double circ = P * 2.0 * PI * rho * U * b, arm = b * (a + 0.5);
    for (int j = 0; j < NX; j++) {
        double l = circ * (0.5 * dQx[j] + (j >= 4 ? JONES_A[j - 4] : 0.0));
        Lx[j] += l;
        Mx[j] += arm * l;
    }
    for (int j = 0; j < NU; j++) {
        Lu[j] += circ * 0.5 * dQu[j];
        Mu[j] += arm * circ * 0.5 * dQu[j];
    }

    /* Equations of motion with the apparent mass moved left (generalized forces -L on
     * h, M on theta):  Mt [hdd thdd]' = R x + Ru u,  so  [hdd thdd]' = Xa x + Ua u. */
    double Mt[2][2] = {{m + Lacc[0], S + Lacc[1]}, {S - Macc[0], I - Macc[1]}};
    double det = Mt[0][0] * Mt[1][1] - Mt[0][1] * Mt[1][0];
    double Mi[2][2] = {{Mt[1][1] / det, -Mt[0][1] / det}, {-Mt[1][0] / det, Mt[0][0] / det}};
    double R[2][NX], Ru[2][NU], Xa[2][NX], Ua[2][NU];
    for (int j = 0; j < NX; j++) {
        R[0][j] = -Lx[j];
        R[1][j] = Mx[j];
    }
    R[0][0] -= kh;
    R[0][2] -= ch;
    R[1][1] -= kt;
    R[1][3] -= ct;
    for (int j = 0; j < NU; j++) {
        Ru[0][j] = -Lu[j];
        Ru[1][j] = Mu[j];
    }
    for (int i = 0; i < 2; i++) {
        for (int j = 0; j < NX; j++)
            Xa[i][j] = Mi[i][0] * R[0][j] + Mi[i][1] * R[1][j];
        for (int j = 0; j < NU; j++) /* per channel unit of input j */
            Ua[i][j] = (Mi[i][0] * Ru[0][j] + Mi[i][1] * Ru[1][j]) * ucv[j];
    }

    /* A and B: kinematics, the two equations of motion, the two Jones lags. */
    memset(A, 0, sizeof(double) * NX * NX);
    A[0 * NX + 2] = 1.0; /* h' = hd */
    A[1 * NX + 3] = 1.0; /* theta' = thd */
    for (int j = 0; j < NX; j++) {
        A[2 * NX + j] = Xa[0][j];
        A[3 * NX + j] = Xa[1][j];
    }
    for (int i = 0; i < 2; i++) { /* w_i' = (b_i U/b)(Q - w_i) */
        double lam = JONES_B[i] * U / b;
        for (int j = 0; j < NX; j++)
            A[(4 + i) * NX + j] = lam * dQx[j];
        A[(4 + i) * NX + 4 + i] -= lam;
    }
    for (int j = 0; j < NU; j++) {
        B[0 * NU + j] = B[1 * NU + j] = 0.0;
        B[2 * NU + j] = Ua[0][j];
        B[3 * NU + j] = Ua[1][j];
        B[4 * NU + j] = JONES_B[0] * U / b * dQu[j] * ucv[j];
        B[5 * NU + j] = JONES_B[1] * U / b * dQu[j] * ucv[j];
    }

    /* Accelerometers at the LE, the elastic axis and the TE: vertical acceleration, up,
     * in g, at station x is -(hdd + b (x - a) thdd) / g. */
    const double xs[3] = {-1.0, a, 1.0};
    for (int k = 0; k < 3; k++) {
        double r = b * (xs[k] - a);
        for (int j = 0; j < NX; j++)
            C[k * NX + j] = -(Xa[0][j] + r * Xa[1][j]) / G0;
        for (int j = 0; j < NU; j++)
            D[k * NU + j] = -(Ua[0][j] + r * Ua[1][j]) / G0;
    }
    /* Loads on the model span, accelerations substituted: lift (lbf, up) and moment
     * about the elastic axis (ft-lbf, nose up). */
    for (int j = 0; j < NX; j++) {
        C[3 * NX + j] = p->span * (Lx[j] + Lacc[0] * Xa[0][j] + Lacc[1] * Xa[1][j]);
        C[4 * NX + j] = p->span * (Mx[j] + Macc[0] * Xa[0][j] + Macc[1] * Xa[1][j]);
    }
    for (int j = 0; j < NU; j++) {
        D[3 * NU + j] = p->span * (Lu[j] * ucv[j] + Lacc[0] * Ua[0][j] + Lacc[1] * Ua[1][j]);
        D[4 * NU + j] = p->span * (Mu[j] * ucv[j] + Macc[0] * Ua[0][j] + Macc[1] * Ua[1][j]);
    }
}

/* ------------------------------------------------------------- names and channels */

static const char *const STATE_NAMES[NX] = {"h", "theta", "hdot", "thetadot", "jones1",
                                            "jones2"};

static const sarec_channel INPUTS[NU] = {
    {"FLAPPOS", "deg", "ted", "flap position", SAREC_GROUP_POS},
    {"FLAPRAT", "deg/s", "ted", "flap rate", SAREC_GROUP_RAT},
    {"FLAPACC", "deg/s^2", "ted", "flap acceleration", SAREC_GROUP_ACC},
    {"WG", "ft/s", "up", "vertical gust velocity, uniform over the chord", SAREC_GROUP_WG},
    {"WGDOT", "ft/s^2", "up", "vertical gust acceleration (d/dt of WG)", SAREC_GROUP_WGDOT},
};

static const sarec_channel OUTPUTS[NY] = {
    {"TSLEZ", "g", "up", "leading edge, vertical acceleration", SAREC_GROUP_ACCEL},
    {"TSEAZ", "g", "up", "elastic axis, vertical acceleration", SAREC_GROUP_ACCEL},
    {"TSTEZ", "g", "up", "trailing edge, vertical acceleration", SAREC_GROUP_ACCEL},
    {"TSLIFT", "lbf", "up", "aerodynamic lift on the model span", SAREC_GROUP_LOAD},
    {"TSMOM", "ft-lbf", "nose-up", "aerodynamic moment about the elastic axis on the model "
     "span", SAREC_GROUP_LOAD},
};

/* ------------------------------------------------------------------ option parsing */

/* The whole string as one finite number: 0, or -1. */
static int parse_num(const char *v, double *out)
{
    char *end;
    *out = strtod(v, &end);
    return (end == v || *end || !isfinite(*out)) ? -1 : 0;
}

/* The finite number at *pp, then sep (1: more follow) or the end of the string (0);
 * -1 if neither. */
static int next_num(const char **pp, char sep, double *out)
{
    char *end;
    *out = strtod(*pp, &end);
    if (end == *pp || !isfinite(*out) || (*end != sep && *end))
        return -1;
    *pp = *end ? end + 1 : end;
    return *end ? 1 : 0;
}

/* A grid: "lo:hi:n" (n evenly spaced values, both ends included) or "v1/v2/...". */
static int parse_grid(const char *key, const char *v, double *g, uint32_t *n, char *err,
                      size_t errlen)
{
    const char *cur = v;
    *n = 0;
    if (strchr(v, ':')) {
        double lo, hi, cnt;
        if (next_num(&cur, ':', &lo) != 1 || next_num(&cur, ':', &hi) != 1 ||
            next_num(&cur, ':', &cnt) != 0 || cnt != floor(cnt) || cnt < 2 || cnt > MAX_GRID)
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: option '%s': bad range '%s' "
                          "(expected lo:hi:n with 2 <= n <= %d)", key, v, MAX_GRID);
        *n = (uint32_t)cnt;
        for (uint32_t i = 0; i < *n; i++)
            g[i] = lo + (hi - lo) * i / (*n - 1);
        g[*n - 1] = hi;
    } else {
        int more = 1;
        while (more == 1 && *n < MAX_GRID)
            more = next_num(&cur, '/', &g[(*n)++]);
        if (more != 0)
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: option '%s': bad list '%s' "
                          "(expected up to %d numbers separated by '/')", key, v, MAX_GRID);
    }
    for (uint32_t i = 1; i < *n; i++)
        if (!(g[i] > g[i - 1]))
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: option '%s': values '%s' are "
                          "not strictly increasing", key, v);
    return SAREC_OK;
}

/* "key=value,key=value" ("" or NULL = all defaults; a later key overrides). */
static int parse_config(ts_inst *s, const char *config, char *err, size_t errlen)
{
    const char *cur = config ? config : "", *item;
    char key[32], val[SPEC_LEN];
    int rc, ilen;
    s->p = DEFAULTS;
    snprintf(s->mach_spec, SPEC_LEN, "%s", DEFAULT_MACH);
    snprintf(s->q_spec, SPEC_LEN, "%s", DEFAULT_Q);
    while ((rc = pc_next(&cur, key, sizeof key, val, sizeof val, &item, &ilen)) != 0) {
        if (rc < 0)
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: bad option '%.*s' (expected "
                          "key=value)", ilen, item);
        if (!strcmp(key, "mach") || !strcmp(key, "q")) { /* expanded in finish_config */
            snprintf(key[0] == 'm' ? s->mach_spec : s->q_spec, SPEC_LEN, "%s", val);
            continue;
        }
        const ts_opt *o = NULL;
        for (int k = 0; k < N_OPTS && !o; k++)
            if (!strcmp(key, OPTS[k].key))
                o = &OPTS[k];
        if (!o)
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: unknown option '%s'", key);
        double x;
        int ok = parse_num(val, &x) == 0;
        if (ok && o->kind == OPT_SWITCH)
            ok = x == 0.0 || x == 1.0;
        else if (ok)
            ok = (o->kind == OPT_LO_CLOSED ? x >= o->lo : x > o->lo) && x < o->hi;
        if (!ok && o->kind == OPT_SWITCH)
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: option '%s': bad value '%s' "
                          "(must be 0 or 1)", key, val);
        if (!ok && isinf(o->hi))
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: option '%s': bad value '%s' "
                          "(must be a number > %g)", key, val, o->lo);
        if (!ok)
            return pc_err(err, errlen, SAREC_EINVAL, "typsec: option '%s': bad value '%s' "
                          "(must be a number in %c%g, %g))", key, val,
                          o->kind == OPT_LO_CLOSED ? '[' : '(', o->lo, o->hi);
        *(double *)((char *)&s->p + o->off) = x;
    }
    return SAREC_OK;
}

/* What the options mean together; expand the grids; precompute the T functions. */
static int finish_config(ts_inst *s, char *err, size_t errlen)
{
    const ts_params *p = &s->p;
    double xt = p->e - p->a, c = p->c, sq = sqrt(1.0 - c * c), ac = acos(c);
    if (!(p->r2 > xt * xt))
        return pc_err(err, errlen, SAREC_EINVAL, "typsec: r2 %g must exceed (e - a)^2 = %g "
                      "(the radius of gyration about the centre of mass)", p->r2, xt * xt);
    int rc = parse_grid("mach", s->mach_spec, s->mach, &s->n_mach, err, errlen);
    if (rc == SAREC_OK)
        rc = parse_grid("q", s->q_spec, s->q, &s->n_q, err, errlen);
    if (rc != SAREC_OK)
        return rc;
    if (!(s->mach[0] > 0.0) || (p->pg != 0.0 && s->mach[s->n_mach - 1] >= 1.0))
        return pc_err(err, errlen, SAREC_EINVAL, "typsec: option 'mach': values must lie in "
                      "(0, %s", p->pg != 0.0 ? "1) with pg=1" : "inf)");
    if (!(s->q[0] >= 0.0))
        return pc_err(err, errlen, SAREC_EINVAL, "typsec: option 'q': negative value");
    /* Theodorsen (NACA Report 496); the flap hinge moment would need T3, T5, T12, T13. */
    s->T1 = -sq * (2.0 + c * c) / 3.0 + c * ac;
    s->T4 = -ac + c * sq;
    s->T7 = -(0.125 + c * c) * ac + 0.125 * c * sq * (7.0 + 2.0 * c * c);
    s->T8 = -sq * (1.0 + 2.0 * c * c) / 3.0 + c * ac;
    s->T10 = sq + ac;
    s->T11 = ac * (1.0 - 2.0 * c) + sq * (2.0 - c);
    snprintf(s->configuration, sizeof s->configuration,
             "a=%.10g,e=%.10g,mu=%.10g,r2=%.10g,sigma=%.10g,c=%.10g,b=%.10g,ftheta=%.10g,"
             "asound=%.10g,zeta=%.10g,rho_ref=%.10g,span=%.10g,pg=%d,mach=%s,q=%s",
             p->a, p->e, p->mu, p->r2, p->sigma, p->c, p->b, p->ftheta, p->asound, p->zeta,
             p->rho_ref, p->span, (int)p->pg, s->mach_spec, s->q_spec);
    return SAREC_OK;
}

/* ------------------------------------------------------------------ the plugin API */

static int ts_create(const sarec_host *host, const char *config, void **inst, char *err,
                     size_t errlen)
{
    if (!inst)
        return pc_err(err, errlen, SAREC_EINVAL, "typsec: create: null instance pointer");
    *inst = NULL;
    ts_inst *s = calloc(1, sizeof *s);
    if (!s)
        return pc_err(err, errlen, SAREC_ENOMEM, "typsec: out of memory");
    int rc = parse_config(s, config, err, errlen);
    if (rc == SAREC_OK)
        rc = finish_config(s, err, errlen);
    if (rc != SAREC_OK) {
        free(s);
        return rc;
    }
    /* Use a host service only if the host's table is recent enough to hold it. */
    if (host && host->size >= offsetof(sarec_host, log) + sizeof host->log && host->log) {
        char msg[1100];
        snprintf(msg, sizeof msg, "typsec: %s", s->configuration);
        host->log(host->ctx, SAREC_LOG_DEBUG, msg);
    }
    *inst = s;
    return SAREC_OK;
}

static void ts_destroy(void *inst) { free(inst); }

static int ts_info(void *inst, sarec_plant_info *out, char *err, size_t errlen)
{
    const ts_inst *s = inst;
    if (!s || !out)
        return pc_err(err, errlen, SAREC_EINVAL, "typsec: info: null argument");
    memset(out, 0, sizeof *out);
    out->name = "typsec";
    out->notes = "pitch-plunge typical section with a trailing-edge flap; Theodorsen (1935) "
                 "aerodynamics with R. T. Jones' (1940) two-lag C(k); computed";
    out->poc = "the sarec project (example plant plugin)";
    out->configuration = s->configuration;
    out->standard = "typsec";
    out->n_states = NX;
    out->n_inputs = NU;
    out->n_outputs = NY;
    out->state_names = STATE_NAMES;
    out->inputs = INPUTS;
    out->outputs = OUTPUTS;
    out->n_mach = s->n_mach;
    out->n_q = s->n_q;
    out->mach = s->mach;
    out->q_psf = s->q;
    return SAREC_OK;
}

/* The tunnel: U = Mach a_sound and rho = 2 q / U^2, so at a fixed Mach a higher q is a
 * denser medium.  q = 0 is the structure in vacuo; the Jones lags then stay decoupled
 * and stable, at -b_i U / b. */
static int ts_at(void *inst, double mach, double q_psf, double *A, double *B, double *C,
                 double *D, char *err, size_t errlen)
{
    const ts_inst *s = inst;
    int pg = s && s->p.pg != 0.0;
    if (!s || !A || !B || !C || !D)
        return pc_err(err, errlen, SAREC_EINVAL, "typsec: at: null argument");
    if (!(mach > 0.0) || !isfinite(mach) || (pg && mach >= 1.0))
        return pc_err(err, errlen, SAREC_ERANGE, "typsec: mach %g is outside (0, %s", mach,
                      pg ? "1) (prandtl-glauert, pg=1)" : "inf)");
    if (!(q_psf >= 0.0) || !isfinite(q_psf))
        return pc_err(err, errlen, SAREC_ERANGE, "typsec: q %g psf is negative or not finite",
                      q_psf);
    double U = mach * s->p.asound;
    ts_model(s, U, 2.0 * q_psf / (U * U), pg ? 1.0 / sqrt(1.0 - mach * mach) : 1.0, A, B, C,
             D);
    return SAREC_OK;
}

static int ts_point(void *inst, uint32_t im, uint32_t iq, double *A, double *B, double *C,
                    double *D, char *err, size_t errlen)
{
    const ts_inst *s = inst;
    if (!s)
        return pc_err(err, errlen, SAREC_EINVAL, "typsec: point: null instance");
    if (im >= s->n_mach || iq >= s->n_q)
        return pc_err(err, errlen, SAREC_ERANGE, "typsec: grid point (%u, %u) is outside the "
                      "%u x %u grid", (unsigned)im, (unsigned)iq, (unsigned)s->n_mach,
                      (unsigned)s->n_q);
    return ts_at(inst, s->mach[im], s->q[iq], A, B, C, D, err, errlen);
}

static const sarec_plant_api API = {
    .hdr = {SAREC_ABI_MAJOR, SAREC_ABI_MINOR, (uint32_t)sizeof(sarec_plant_api),
            SAREC_KIND_PLANT, "typsec", "1.0.0",
            "pitch-plunge typical section with flap, Theodorsen/Jones aerodynamics"},
    .create = ts_create,
    .destroy = ts_destroy,
    .info = ts_info,
    .point = ts_point,
    .at = ts_at,
};

/* The one exported symbol. */
SAREC_EXPORT const sarec_plugin_header *sarec_plugin_entry(void);
SAREC_EXPORT const sarec_plugin_header *sarec_plugin_entry(void) { return &API.hdr; }
