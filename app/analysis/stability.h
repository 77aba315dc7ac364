/*
 * stability.h -- open-loop stability of a plant set: eigenvalues of A over q at one
 * Mach, modes tracked along q, flutter and divergence boundaries.
 *
 * Roots.  At each q the eigenvalues of A (LAPACKE_dgeev, right eigenvectors too) are
 * kept as *roots*: every real eigenvalue, and of each complex-conjugate pair only the
 * member with Im > 0 (the pair is one mode).  Re is in 1/s, Im in rad/s.  For a root:
 *     frequency   f    = |lambda| / (2 pi)  Hz   (undamped natural frequency, as
 *                                                 MATLAB's damp(); Im/2pi at Re = 0)
 *     damping     zeta = -Re / |lambda|          (> 0 stable, < 0 unstable; +-1 real)
 *
 * Tracking.  Modes are followed from one q to the next by eigenvector continuity, not by
 * sorting frequencies: the similarity of an old root v and a new root w is
 * |v^H w| / (|v| |w|) in [0, 1], and stab_assign matches roots one-to-one, greedily on the
 * similarities sorted from the largest down.  Where a step between two q is doubtful (a
 * matched pair of oscillatory roots less similar than STAB_SIM_OK, as near a coalescence;
 * real roots never split a step: aerodynamic lag roots are repeated near q = 0, their
 * eigenvectors arbitrary within the repeated space) the step is halved, the model
 * evaluated at the midpoint by the model function (for a plant set: ps_model_at, the
 * plugin's at() or interpolation), up to STAB_MAX_SPLIT times; only the grid q are kept in
 * the locus.  A new root left unmatched (a complex pair
 * that splits into two real roots gives one more root) starts a new mode; an old mode
 * left unmatched ends.  At the first q the modes are numbered oscillatory roots first by
 * increasing frequency, then real roots by increasing |lambda|; later modes get the next
 * numbers.  Mode numbers are 0-based here (the commands print them 1-based).
 *
 * Boundaries.  A root is unstable when Re > STAB_TOL * max(1, |lambda|).  Along q, a mode
 * that is stable at q_k and unstable at q_k+1 crosses between them: flutter if the
 * unstable root is oscillatory (Im > 0), divergence if it is real.  The crossing is
 * located by linear interpolation of the damping ratio zeta for flutter (dimensionless,
 * the quantity of a V-g plot; it vanishes where Re does) and of Re for divergence (zeta
 * of a real root is +-1 and cannot be interpolated); the frequency is interpolated with
 * the same weight.  With a model function, the bracket is then refined (Illinois
 * regula falsi on the same quantity, to 1e-7 relative in q) on models evaluated between
 * the grid points, the mode followed there by its eigenvalue where the nearest root to
 * the prediction is unambiguous, else by eigenvector similarity from the stable side.
 * A mode already unstable at the first q is not a crossing there; it is listed in
 * unstable0 (and counts as crossing only if it becomes stable and then unstable again).
 *
 * Ownership: a stab_locus owns its arrays (stab_locus_free).  Failure: -1 and one line in
 * err (a failing model function's message, or the LAPACK error with the q).
 */
#ifndef SAREC_STABILITY_H
#define SAREC_STABILITY_H

#include <stddef.h>

#include "sarec_engine.h"

#define STAB_TOL 1e-9      /* relative Re above which a root is unstable */
#define STAB_SIM_OK 0.9    /* a step whose matches are all at least this similar is kept */
#define STAB_MAX_SPLIT 5   /* a doubtful step is halved at most this many times */

/* The state matrix A (n x n, row-major, into A) at dynamic pressure q_psf (psf).
 * Returns 0 or -1 with a message in err. */
typedef int (*stab_model_fn)(void *ctx, double q_psf, double *A, char *err, size_t errlen);

typedef struct stab_root {
    double re, im;   /* 1/s and rad/s, im >= 0 */
    int mode;        /* tracked mode, 0-based */
} stab_root;

typedef struct stab_locus {
    size_t n;            /* states */
    size_t nq;           /* q points */
    double *q;           /* nq, psf, increasing */
    size_t *nroot;       /* nq: roots at each q (<= n) */
    stab_root *root;     /* nq * n: root[k*n + j], j < nroot[k] */
    double *vec;         /* nq * n * n * 2: the unit right eigenvector of root (k, j) at
                            vec + 2n (k*n + j), complex interleaved (re, im) */
    size_t n_modes;
    int *where;          /* nq * n_modes: root index of mode i at q k, or -1 */
    int *mode_first;     /* n_modes: first q index where the mode exists */
    double *mode_freq0;  /* n_modes: its frequency there, Hz */
    int *mode_state;     /* n_modes: the state that participates most in the mode where
                            it starts: largest |u_i| |v_i| (left u, right v; independent
                            of state scaling) at the first q, largest |v_i| later */
} stab_locus;

typedef struct stab_crossing {
    int found;           /* 1 if the mode crosses inside the q range */
    double q_psf;        /* where Re = 0 */
    double freq_hz;      /* frequency there (0 for divergence) */
    int mode;            /* 0-based */
    int refined;         /* 1 if located on models between the grid points */
} stab_crossing;

enum { STAB_MAX_UNSTABLE0 = 32 };

typedef struct stab_result {
    stab_crossing flutter;     /* the lowest q of any oscillatory crossing */
    stab_crossing divergence;  /* the lowest q of any real crossing */
    size_t n_unstable0;        /* modes unstable at the first q (all of them counted) */
    int unstable0[STAB_MAX_UNSTABLE0]; /* the first STAB_MAX_UNSTABLE0 of them */
} stab_result;

/* The roots of the n x n row-major A (not modified): *nroot of them into re[], im[] and,
 * if vec is not NULL, their unit right eigenvectors into vec (2n doubles each), if lvec
 * is not NULL their unit left eigenvectors u (u^H A = lambda u^H) into lvec. */
int stab_roots(size_t n, const double *A, size_t *nroot, double *re, double *im,
               double *vec, double *lvec, char *err, size_t errlen);

/* |v^H w| / (|v| |w|) of two complex n-vectors (interleaved); 0 if either is zero. */
double stab_similarity(size_t n, const double *v, const double *w);

/* One-to-one assignment on the nr x nc row-major similarity matrix S: match[j] (nc
 * entries) is the row given to column j, or -1.  Greedy from the largest similarity
 * down (ties: lower row, then lower column).  Returns 0, -1 out of memory. */
int stab_assign(const double *S, size_t nr, size_t nc, int *match);

/* The x where the line through (x0, y0) and (x1, y1) crosses y = 0, clamped to
 * [x0, x1]; x0 if y0 == y1. */
double stab_zero_cross(double x0, double y0, double x1, double y1);

/* Frequency (Hz) and damping ratio of a root. */
double stab_freq_hz(const stab_root *r);
double stab_zeta(const stab_root *r);

/* Eigenvalues and tracked modes of A(q) at the nq q values (increasing), A from fn. */
int stab_locus_compute(stab_locus *L, size_t n, const double *q, size_t nq,
                       stab_model_fn fn, void *ctx, char *err, size_t errlen);
void stab_locus_free(stab_locus *L);

/* Flutter and divergence boundaries of a locus.  refine_fn NULL: grid interpolation
 * only; else the bracket is refined on refine_fn's models to 1e-7 relative in q. */
int stab_boundary(const stab_locus *L, stab_model_fn refine_fn, void *ctx, stab_result *r,
                  char *err, size_t errlen);

/* The boundaries stab_boundary finds on the locus of stab_locus_compute (the same result;
 * refine: on fn's models), for less work: the locus is tracked up the q grid only as far
 * as the lowest crossing of each kind, or until no q above could end one -- the q above
 * are solved for eigenvalues alone, and a q where no root is even close to unstable ends
 * no crossing.  L receives the tracked part (L->nq <= nq; it holds every mode r names);
 * on failure L is freed. */
int stab_flutter(stab_locus *L, size_t n, const double *q, size_t nq, stab_model_fn fn,
                 void *ctx, int refine, stab_result *r, char *err, size_t errlen);

/* ---- a plant set as the model function */

typedef struct stab_plant {
    const ps_set *s; /* the plant set */
    double mach;     /* the Mach of its models */
    ps_model md;     /* scratch: the caller's, ps_model_alloc'd and ps_model_free'd */
} stab_plant;

/* A stab_model_fn with ctx a stab_plant: A of the plant set at (mach, q_psf) as
 * ps_model_at makes it (interpolated between grid points, or the plugin's at()). */
int stab_plant_A(void *ctx, double q_psf, double *A, char *err, size_t errlen);

#endif
