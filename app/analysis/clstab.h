/*
 * clstab.h -- closed-loop linear analysis of exactly what `sarec run` flies with one
 * control law: eigenvalues over q, loop frequency responses, SISO stability margins and
 * singular values of the return difference.
 *
 * The discrete closed loop at step h (the run rate), states in this order:
 *     x   plant (n):        x+ = Phi x + Gamma u   (Phi, Gamma: the RK4 map of plant.h)
 *     xa  actuators (3 per law control whose surface the host's actuator moves):
 *                           p, r, a (deg, deg/s, deg/s^2); xa+ = Pa xa + Ga c_delayed,
 *                           Pa, Ga: ACT_SUBSTEPS (10) RK4 substeps of actuator.c's free
 *                           chain (limits ignored: linear analysis)
 *     s   delay registers (round(delay / h) per actuator): s1+ = cmd, s_i+ = s_(i-1),
 *                           c_delayed = s_last (cmd itself without delay)
 *     zl  law (delivered states): zl+ = Ad zl + Bd y   (Tustin at h, law.c's standard form)
 *     c   the law's outputs of the previous sample (one per law control): c+ = Cd zl + Dd y
 * with y = Cy x + D u (the law's sensors, standard units), u = the actuator states on
 * the surfaces' POS/RAT/ACC inputs (and cmd on a plant's own CMD inputs), and the
 * junction cmd = -c (CMD = EXC - CLO with EXC = 0; engine.h step 4).  Surfaces the law
 * does not command are at rest and left out (their actuators are decoupled and stable).
 *
 * Loops.  Broken at the controls, L_u(z) = z^-1 K(z) G(z) (nu x nu): from the command
 * into the delay line to c; broken at the sensors, L_y(z) = G(z) z^-1 K(z) (ny x ny),
 * G: cmd -> y (delays, actuators, plant), K: y -> law output.  The feedback is negative,
 * so I + L is the return difference and the closed loop is stable iff every eigenvalue
 * of Acl is inside the unit circle.
 *
 * Roots.  z -> s = ln(z) / h (principal branch): frequency |s| / 2 pi, damping
 * -Re s / |s| as in stability.h; z = 0 counts as damping 1.  A root is unstable when
 * Re s > STAB_TOL max(1, |s|), the criterion of `sarec flutter`.
 *
 * Ownership: a cls_plan keeps pointers into the ps_set and law_set it was made from
 * (both must outlive it) and owns its arrays; a cls_sys owns its matrices; a cls_frf owns
 * its reduced matrices.  Failure: -1 and one line in err naming the law or the plant set.
 */
#ifndef SAREC_CLSTAB_H
#define SAREC_CLSTAB_H

#include <complex.h>
#include <stddef.h>

#include "sarec_engine.h"

enum { CLS_AT_CONTROLS = 0, CLS_AT_SENSORS = 1 };

/* How a law meets a plant set: fixed over q. */
typedef struct cls_plan {
    size_t n, m, p;                 /* plant states, inputs, outputs */
    size_t nu, ny, nz;              /* law controls, sensors, states */
    double h;                       /* s */
    int y_row[LAW_SENSORS];         /* plant output of law sensor i */
    int has_act[LAW_CONTROLS];      /* 1: the host's actuator moves control i's surface */
    size_t nd[LAW_CONTROLS];        /* its delay, samples */
    char surface[LAW_CONTROLS][16];
    double Pa[LAW_CONTROLS][9], Ga[LAW_CONTROLS][3]; /* one sample of the actuator */
    int *in_ctl, *in_sig;           /* m: law control driving plant input j (-1 none) and
                                       its signal: 0 POS, 1 RAT, 2 ACC, 3 CMD */
    double *Ad, *Bd, *Cd, *Dd;      /* the law, delivered states and channels, standard units */
} cls_plan;

/* The closed loop at one flight condition. */
typedef struct cls_sys {
    size_t N;                       /* states */
    size_t nu, ny;
    double h;
    double *Acl;                    /* N x N, row-major */
    double *Bc, *Cc;                /* N x nu, nu x N: X+ = (Acl + Bc Cc) X + Bc cmd, c = Cc X */
    double *Bv, *Cy;                /* N x ny, ny x N: X+ = (Acl - Bv Cy) X + Bv e, y = Cy X */
} cls_sys;

/* Tie a law (law_open'd at step h with the standard of set s) to the plant set: its
 * sensors to plant outputs, its controls to surfaces and their actuators (table acts,
 * may be NULL when no surface has the host's actuator).  Refused: a law for another
 * configuration than the set's (the law's "B" against the set's "ballasted": first
 * letter or whole word, ignoring case; not compared when the set's configuration is not
 * a name, e.g. a plugin's option string), a sensor or control the set does not have, a
 * surface without an actuator entry, a law discretized at another step than h.  (A law
 * pole Tustin would misplace at h is refused by law_open, law.h.) */
int cls_plan_make(cls_plan *pl, const ps_set *s, const law_set *law, const act_table *acts,
                  double h, char *err, size_t errlen);
void cls_plan_free(cls_plan *pl);


/* The closed loop with the plant model md (standard units, e.g. from ps_model_at). */
int cls_build(const cls_plan *pl, const ps_model *md, cls_sys *sys, char *err, size_t errlen);
void cls_sys_free(cls_sys *sys);

/* Eigenvalues of an N x N row-major matrix (not modified) into zr, zi (N each). */
int cls_eig(size_t N, const double *A, double *zr, double *zi, char *err, size_t errlen);

typedef struct cls_roots {
    int stable;        /* 1: no root unstable */
    double min_zeta;   /* least damping ratio of any root */
    double freq_hz;    /* its frequency */
    double rho;        /* largest |z| */
} cls_roots;

/* Summary of N discrete roots at step h. */
void cls_summarize(size_t N, const double *zr, const double *zi, double h, cls_roots *r);

/* The open-loop plant alone (RK4 map of md at step h): its roots summarized the same way. */
int cls_plant_roots(const ps_model *md, double h, cls_roots *r, char *err, size_t errlen);

/* A loop ready for frequency responses: Hessenberg form of the loop's state matrix. */
typedef struct cls_frf {
    size_t N, k;       /* states, loop size (nu or ny) */
    double h;
    double *H;         /* N x N upper Hessenberg, Q^T A Q */
    double *B, *C;     /* N x k (Q^T B), k x N (C Q) */
    double complex *W; /* N x (N + k) work */
} cls_frf;

int cls_frf_make(cls_frf *f, const cls_sys *sys, int at, char *err, size_t errlen);
void cls_frf_free(cls_frf *f);

/* L(e^{j 2 pi f h}) (k x k, row-major) at frequency f_hz. */
void cls_frf_eval(const cls_frf *f, double f_hz, double complex *L);

/* Singular values of I + L (k x k): smallest and largest. */
int cls_sigma(size_t k, const double complex *L, double *smin, double *smax, char *err,
              size_t errlen);

typedef struct cls_margins {
    int have_gm, have_pm;
    double gm_db, gm_hz;     /* -20 log10 |L| where arg L = 180 deg (smallest |gm_db|) */
    double pm_deg, pm_hz;    /* 180 + arg L where |L| = 1, in (-180, 180] (smallest |pm|) */
} cls_margins;

/* SISO margins of f (k = 1) over [fmin, fmax] Hz: crossings found on npts log-spaced
 * frequencies and refined by bisection to 1e-10 relative in frequency. */
void cls_margins_compute(const cls_frf *f, double fmin, double fmax, size_t npts,
                         cls_margins *m);

#endif
