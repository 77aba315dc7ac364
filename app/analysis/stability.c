/* stability.c -- eigenvalues over q, mode tracking by eigenvector continuity, flutter and
 * divergence boundaries.  See stability.h for the conventions. */
#include "stability.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sarec_engine.h"

static const double TWO_PI = 6.28318530717958647692;

double stab_freq_hz(const stab_root *r) { return hypot(r->re, r->im) / TWO_PI; }

double stab_zeta(const stab_root *r)
{
    double a = hypot(r->re, r->im);
    return a > 0.0 ? -r->re / a + 0.0 : 0.0; /* + 0.0: no -0 */
}

/* 1 if the root is unstable (Re above the tolerance, relative to |lambda| >= 1). */
static int unstable(const stab_root *r)
{
    return r->re > STAB_TOL * fmax(1.0, hypot(r->re, r->im));
}

/* Copy eigenvector column j of V (n x n row-major; j, j+1 the real and imaginary parts
 * when pair) into v, normalised to unit length. */
static void take_vec(size_t n, const double *V, size_t j, int pair, double *v)
{
    double nrm = 0.0;
    for (size_t i = 0; i < n; i++) {
        v[2 * i] = V[i * n + j];
        v[2 * i + 1] = pair ? V[i * n + j + 1] : 0.0;
        nrm += v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1];
    }
    nrm = nrm > 0.0 ? 1.0 / sqrt(nrm) : 0.0;
    for (size_t i = 0; i < 2 * n; i++)
        v[i] *= nrm;
}

int stab_roots(size_t n, const double *A, size_t *nroot, double *re, double *im,
               double *vec, double *lvec, char *err, size_t errlen)
{
    double *a = malloc(n * n * sizeof *a), *vr = malloc(n * n * sizeof *vr);
    double *vl = lvec ? malloc(n * n * sizeof *vl) : NULL;
    double *wr = malloc(n * sizeof *wr), *wi = malloc(n * sizeof *wi);
    int rc = -1;
    if (!a || !vr || !wr || !wi || (lvec && !vl)) {
        util_err(err, errlen, "out of memory for a %zu-state eigenproblem", n);
        goto done;
    }
    memcpy(a, A, n * n * sizeof *a);
    lapack_int info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, lvec ? 'V' : 'N', vec ? 'V' : 'N',
                                    (lapack_int)n, a, (lapack_int)n, wr, wi, vl, (lapack_int)n,
                                    vr, (lapack_int)n);
    if (info) {
        util_err(err, errlen, "eigenvalues of A: LAPACK dgeev failed (info %d)", (int)info);
        goto done;
    }
    size_t k = 0;
    for (size_t j = 0; j < n; j++) {
        int pair = wi[j] > 0.0 && j + 1 < n;
        if (wi[j] < 0.0)
            continue; /* the conjugate of the pair before */
        re[k] = wr[j];
        im[k] = pair ? wi[j] : 0.0;
        if (vec)
            take_vec(n, vr, j, pair, vec + 2 * n * k);
        if (lvec)
            take_vec(n, vl, j, pair, lvec + 2 * n * k);
        k++;
    }
    *nroot = k;
    rc = 0;
done:
    free(a);
    free(vr);
    free(vl);
    free(wr);
    free(wi);
    return rc;
}

/* ------------------------------------------------------- eigenvalues only */

/* Scratch for eigenvalue-only solves of matrices of up to n states. */
typedef struct eig_ws {
    size_t *num, *low, *stack, *path, *next, *member, *start;
    unsigned char *on;
    double *blk, *wr, *wi;
} eig_ws;

static void eig_ws_free(eig_ws *w)
{
    free(w->num);
    free(w->low);
    free(w->stack);
    free(w->path);
    free(w->next);
    free(w->member);
    free(w->start);
    free(w->on);
    free(w->blk);
    free(w->wr);
    free(w->wi);
    memset(w, 0, sizeof *w);
}

static int eig_ws_alloc(eig_ws *w, size_t n, char *err, size_t errlen)
{
    size_t m = n ? n : 1;
    w->num = malloc(m * sizeof *w->num);
    w->low = malloc(m * sizeof *w->low);
    w->stack = malloc(m * sizeof *w->stack);
    w->path = malloc(m * sizeof *w->path);
    w->next = malloc(m * sizeof *w->next);
    w->member = malloc(m * sizeof *w->member);
    w->start = malloc((m + 1) * sizeof *w->start);
    w->on = malloc(m);
    w->blk = malloc(m * m * sizeof *w->blk);
    w->wr = malloc(m * sizeof *w->wr);
    w->wi = malloc(m * sizeof *w->wi);
    if (!w->num || !w->low || !w->stack || !w->path || !w->next || !w->member || !w->start ||
        !w->on || !w->blk || !w->wr || !w->wi) {
        eig_ws_free(w);
        return util_err(err, errlen, "out of memory for a %zu-state eigenproblem", n);
    }
    return 0;
}

/* The diagonal blocks of the block-triangular form of the n x n row-major A: the strongly
 * connected components of the graph with an edge i -> j for each A[i][j] != 0, i != j
 * (states that feed each other, both ways), by Tarjan's algorithm without recursion.
 * Component c is the states w->member[w->start[c] .. w->start[c + 1] - 1]; returns the
 * number of components. */
static size_t components(size_t n, const double *A, eig_ws *w)
{
    const size_t NONE = (size_t)-1;
    size_t count = 0, sp = 0, nc = 0, out = 0;
    for (size_t i = 0; i < n; i++) {
        w->num[i] = NONE;
        w->on[i] = 0;
    }
    for (size_t s = 0; s < n; s++) {
        if (w->num[s] != NONE)
            continue;
        size_t depth = 0;
        w->num[s] = w->low[s] = count++;
        w->stack[sp++] = s;
        w->on[s] = 1;
        w->next[s] = 0;
        w->path[depth++] = s;
        while (depth) {
            size_t v = w->path[depth - 1];
            if (w->next[v] < n) {
                size_t j = w->next[v]++;
                if (j == v || A[v * n + j] == 0.0)
                    continue;
                if (w->num[j] == NONE) { /* descend */
                    w->num[j] = w->low[j] = count++;
                    w->stack[sp++] = j;
                    w->on[j] = 1;
                    w->next[j] = 0;
                    w->path[depth++] = j;
                } else if (w->on[j] && w->num[j] < w->low[v]) {
                    w->low[v] = w->num[j];
                }
                continue;
            }
            depth--; /* v done */
            if (depth && w->low[v] < w->low[w->path[depth - 1]])
                w->low[w->path[depth - 1]] = w->low[v];
            if (w->low[v] == w->num[v]) { /* v roots a component: pop it */
                w->start[nc++] = out;
                size_t x;
                do {
                    x = w->stack[--sp];
                    w->on[x] = 0;
                    w->member[out++] = x;
                } while (x != v);
            }
        }
    }
    w->start[nc] = out;
    return nc;
}

/* The roots of the n x n row-major A (not modified) as stab_roots gives them (in another
 * order, no vectors) from the diagonal blocks of its block-triangular form, each solved
 * alone: the same eigenvalues, to rounding, for less work where some states only feed
 * others (an S4T set's gust filters and surface lags feed the structure and nothing feeds
 * them; at q = 0 every mode is a block of its own).  Rounding differs from stab_roots', so
 * this serves only where a root is not tracked by its eigenvector: the scan above the
 * tracked locus (stab_flutter) and the bracket refinement. */
static int eig_values(size_t n, const double *A, eig_ws *w, size_t *nroot, double *re,
                      double *im, char *err, size_t errlen)
{
    for (size_t i = 0; i < n * n; i++)
        if (!isfinite(A[i]))
            return util_err(err, errlen, "eigenvalues of A: A[%zu][%zu] is not finite", i / n,
                            i % n);
    size_t nc = components(n, A, w), k = 0;
    for (size_t c = 0; c < nc; c++) {
        const size_t *mem = w->member + w->start[c];
        size_t m = w->start[c + 1] - w->start[c];
        if (m == 1) {
            re[k] = A[mem[0] * n + mem[0]];
            im[k++] = 0.0;
            continue;
        }
        for (size_t col = 0; col < m; col++) /* the block, column-major: no transposing */
            for (size_t row = 0; row < m; row++)
                w->blk[col * m + row] = A[mem[row] * n + mem[col]];
        lapack_int info = LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', (lapack_int)m, w->blk,
                                        (lapack_int)m, w->wr, w->wi, NULL, 1, NULL, 1);
        if (info)
            return util_err(err, errlen, "eigenvalues of A: LAPACK dgeev failed (info %d)",
                            (int)info);
        for (size_t j = 0; j < m; j++) {
            if (w->wi[j] < 0.0)
                continue; /* the conjugate of the pair before */
            re[k] = w->wr[j];
            im[k++] = w->wi[j] > 0.0 && j + 1 < m ? w->wi[j] : 0.0;
        }
    }
    *nroot = k;
    return 0;
}

double stab_similarity(size_t n, const double *v, const double *w)
{
    double sr = 0.0, si = 0.0, nv = 0.0, nw = 0.0;
    for (size_t i = 0; i < n; i++) {
        double vr = v[2 * i], vi = v[2 * i + 1], wr = w[2 * i], wi = w[2 * i + 1];
        sr += vr * wr + vi * wi; /* conj(v) w */
        si += vr * wi - vi * wr;
        nv += vr * vr + vi * vi;
        nw += wr * wr + wi * wi;
    }
    return nv > 0.0 && nw > 0.0 ? hypot(sr, si) / sqrt(nv * nw) : 0.0;
}

/* S[a nb + b] = stab_similarity of va's root a and vb's root b, for all pairs at once:
 * H = Vb Va^H by one complex matrix product (vectors as rows), then |H| over the norms. */
static int similarities(size_t n, size_t na, const double *va, size_t nb, const double *vb,
                        double *S)
{
    if (!na || !nb)
        return 0;
    double *H = malloc(2 * na * nb * sizeof *H), *norm = malloc((na + nb) * sizeof *norm);
    if (!H || !norm) {
        free(H);
        free(norm);
        return -1;
    }
    const double one[2] = {1.0, 0.0}, zero[2] = {0.0, 0.0};
    cblas_zgemm(CblasRowMajor, CblasNoTrans, CblasConjTrans, (int)nb, (int)na, (int)n, one, vb,
                (int)n, va, (int)n, zero, H, (int)na);
    for (size_t k = 0; k < na + nb; k++) {
        const double *v = k < na ? va + 2 * n * k : vb + 2 * n * (k - na);
        double s = 0.0;
        for (size_t i = 0; i < 2 * n; i++)
            s += v[i] * v[i];
        norm[k] = sqrt(s);
    }
    for (size_t a = 0; a < na; a++)
        for (size_t b = 0; b < nb; b++) {
            double d = norm[a] * norm[na + b];
            const double *h = H + 2 * (b * na + a); /* vb_b . conj(va_a) = conj(va_a^H vb_b) */
            S[a * nb + b] = d > 0.0 ? hypot(h[0], h[1]) / d : 0.0;
        }
    free(H);
    free(norm);
    return 0;
}

typedef struct pair_sim {
    double s;
    size_t r, c;
} pair_sim;

/* Largest similarity first; ties by row, then column. */
static int cmp_pair(const void *a, const void *b)
{
    const pair_sim *x = a, *y = b;
    if (x->s != y->s)
        return x->s > y->s ? -1 : 1;
    if (x->r != y->r)
        return x->r < y->r ? -1 : 1;
    return (x->c > y->c) - (x->c < y->c);
}

int stab_assign(const double *S, size_t nr, size_t nc, int *match)
{
    for (size_t j = 0; j < nc; j++)
        match[j] = -1;
    if (!nr || !nc)
        return 0;
    pair_sim *ps = malloc(nr * nc * sizeof *ps);
    unsigned char *used = calloc(nr, 1);
    if (!ps || !used) {
        free(ps);
        free(used);
        return -1;
    }
    /* The pairs above one half first, sorted: every one of them comes before every other
     * pair in the greedy order, and they (about one per root) usually settle everything,
     * sparing the sort of all nr x nc pairs. */
    size_t left = nr < nc ? nr : nc, nhi = 0;
    for (size_t r = 0; r < nr; r++)
        for (size_t c = 0; c < nc; c++)
            if (S[r * nc + c] > 0.5)
                ps[nhi++] = (pair_sim){S[r * nc + c], r, c};
    qsort(ps, nhi, sizeof *ps, cmp_pair);
    for (size_t k = 0; k < nhi && left; k++) {
        if (used[ps[k].r] || match[ps[k].c] >= 0)
            continue;
        used[ps[k].r] = 1;
        match[ps[k].c] = (int)ps[k].r;
        left--;
    }
    /* the rest: the largest remaining pair each time (the first in row-major order among
     * equals, as cmp_pair orders ties) -- a few picks, no sort */
    while (left) {
        double best = -1.0;
        size_t br = 0, bc = 0;
        for (size_t r = 0; r < nr; r++) {
            if (used[r])
                continue;
            for (size_t c = 0; c < nc; c++)
                if (match[c] < 0 && S[r * nc + c] > best) {
                    best = S[r * nc + c];
                    br = r;
                    bc = c;
                }
        }
        used[br] = 1;
        match[bc] = (int)br;
        left--;
    }
    free(ps);
    free(used);
    return 0;
}

double stab_zero_cross(double x0, double y0, double x1, double y1)
{
    if (y0 == y1)
        return x0;
    double x = x0 + (x1 - x0) * y0 / (y0 - y1);
    double lo = fmin(x0, x1), hi = fmax(x0, x1);
    return x < lo ? lo : x > hi ? hi : x;
}

/* ------------------------------------------------------------------ the locus */

void stab_locus_free(stab_locus *L)
{
    free(L->q);
    free(L->nroot);
    free(L->root);
    free(L->vec);
    free(L->where);
    free(L->mode_first);
    free(L->mode_freq0);
    free(L->mode_state);
    memset(L, 0, sizeof *L);
}

/* Root (k, j)'s eigenvector. */
static const double *root_vec(const stab_locus *L, size_t k, size_t j)
{
    return L->vec + 2 * L->n * (k * L->n + j);
}

/* Start mode number L->n_modes for root (k, j), growing the per-mode arrays.  lv: the
 * root's left eigenvector (NULL: name the mode by its largest right-vector component). */
static int new_mode(stab_locus *L, size_t *cap, size_t k, size_t j, const double *lv)
{
    if (L->n_modes == *cap) {
        size_t nc = *cap ? 2 * *cap : 16;
        int *f = realloc(L->mode_first, nc * sizeof *f);
        if (f)
            L->mode_first = f;
        double *q0 = realloc(L->mode_freq0, nc * sizeof *q0);
        if (q0)
            L->mode_freq0 = q0;
        int *st = realloc(L->mode_state, nc * sizeof *st);
        if (st)
            L->mode_state = st;
        if (!f || !q0 || !st)
            return -1;
        *cap = nc;
    }
    stab_root *r = &L->root[k * L->n + j];
    const double *v = root_vec(L, k, j);
    size_t best = 0;
    double bp = -1.0;
    for (size_t i = 0; i < L->n; i++) { /* participation |u_i| |v_i|, or |v_i| */
        double pi = hypot(v[2 * i], v[2 * i + 1]) * (lv ? hypot(lv[2 * i], lv[2 * i + 1]) : 1.0);
        if (pi > bp) {
            bp = pi;
            best = i;
        }
    }
    r->mode = (int)L->n_modes;
    L->mode_first[L->n_modes] = (int)k;
    L->mode_freq0[L->n_modes] = stab_freq_hz(r);
    L->mode_state[L->n_modes] = (int)best;
    L->n_modes++;
    return 0;
}

static const stab_root *g_sort_roots; /* qsort context for cmp_first (single-threaded) */

/* Numbering at the first q: oscillatory roots by frequency, then real roots by |lambda|. */
static int cmp_first(const void *a, const void *b)
{
    const stab_root *x = &g_sort_roots[*(const size_t *)a], *y = &g_sort_roots[*(const size_t *)b];
    int rx = x->im == 0.0, ry = y->im == 0.0;
    if (rx != ry)
        return rx - ry;
    double fx = stab_freq_hz(x), fy = stab_freq_hz(y);
    if (fx != fy)
        return fx < fy ? -1 : 1;
    return (x->re > y->re) - (x->re < y->re);
}

/* Give the nb roots at qb (vectors vb, imaginary parts imb) the mode labels la[] of the na
 * roots at qa (va, ima): lb[j] is a label, or -1 for a root that starts a new mode.  When
 * a match between two oscillatory roots is less similar than STAB_SIM_OK and depth > 0,
 * the step is halved on fn's model at the midpoint and tracked through it.  Matches of
 * real roots do not split a step: the aerodynamic lag roots are real and, near q = 0,
 * (nearly) repeated, so their eigenvectors are arbitrary within the repeated space and
 * no step is short enough to make them similar. */
static int track(size_t n, double qa, size_t na, const int *la, const double *va,
                 const double *ima, double qb, size_t nb, const double *vb, const double *imb,
                 int *lb, int depth, stab_model_fn fn, void *ctx, char *err, size_t errlen)
{
    double *S = malloc((na && nb ? na * nb : 1) * sizeof *S);
    int *m = malloc((nb ? nb : 1) * sizeof *m), rc = -1;
    double *A = NULL, *re = NULL, *im = NULL, *vm = NULL;
    int *lm = NULL;
    if (!S || !m)
        goto oom;
    if (similarities(n, na, va, nb, vb, S))
        goto oom;
    if (stab_assign(S, na, nb, m))
        goto oom;
    double worst = 1.0;
    for (size_t b = 0; b < nb; b++)
        if (m[b] >= 0 && imb[b] > 0.0 && ima[m[b]] > 0.0)
            worst = fmin(worst, S[(size_t)m[b] * nb + b]);
    if (depth <= 0 || !fn || worst >= STAB_SIM_OK) {
        for (size_t b = 0; b < nb; b++)
            lb[b] = m[b] >= 0 ? la[m[b]] : -1;
        rc = 0;
        goto done;
    }
    A = malloc(n * n * sizeof *A);
    re = malloc(n * sizeof *re);
    im = malloc(n * sizeof *im);
    vm = malloc(2 * n * n * sizeof *vm);
    lm = malloc(n * sizeof *lm);
    if (!A || !re || !im || !vm || !lm)
        goto oom;
    double qm = 0.5 * (qa + qb);
    size_t nm;
    if (fn(ctx, qm, A, err, errlen) || stab_roots(n, A, &nm, re, im, vm, NULL, err, errlen))
        goto done;
    if (track(n, qa, na, la, va, ima, qm, nm, vm, im, lm, depth - 1, fn, ctx, err, errlen) ||
        track(n, qm, nm, lm, vm, im, qb, nb, vb, imb, lb, depth - 1, fn, ctx, err, errlen))
        goto done;
    rc = 0;
    goto done;
oom:
    util_err(err, errlen, "out of memory tracking modes");
done:
    free(S);
    free(m);
    free(A);
    free(re);
    free(im);
    free(vm);
    free(lm);
    return rc;
}

/* Scratch of a locus computation. */
typedef struct locus_ws {
    double *A, *re, *im, *lvec, *imprev;
    size_t *order;
    int *match, *prev;
    size_t cap; /* entries allocated in the per-mode arrays of the locus */
} locus_ws;

static void locus_ws_free(locus_ws *w)
{
    free(w->A);
    free(w->re);
    free(w->im);
    free(w->lvec);
    free(w->imprev);
    free(w->order);
    free(w->match);
    free(w->prev);
    memset(w, 0, sizeof *w);
}

/* Allocate L for n states and the nq q values (increasing), and the scratch w.  On failure
 * both are freed, the message in err. */
static int locus_begin(stab_locus *L, locus_ws *w, size_t n, const double *q, size_t nq,
                       char *err, size_t errlen)
{
    memset(L, 0, sizeof *L);
    memset(w, 0, sizeof *w);
    L->n = n;
    L->nq = nq;
    w->A = malloc(n * n * sizeof *w->A);
    w->re = malloc(n * sizeof *w->re);
    w->im = malloc(n * sizeof *w->im);
    w->lvec = malloc(2 * n * n * sizeof *w->lvec);
    w->imprev = malloc(n * sizeof *w->imprev);
    w->order = malloc(n * sizeof *w->order);
    w->match = malloc(n * sizeof *w->match);
    w->prev = malloc(n * sizeof *w->prev);
    L->q = malloc(nq * sizeof *L->q);
    L->nroot = calloc(nq, sizeof *L->nroot);
    L->root = calloc(nq * n, sizeof *L->root);
    L->vec = malloc(nq * n * 2 * n * sizeof *L->vec);
    if (!w->A || !w->re || !w->im || !w->lvec || !w->imprev || !w->order || !w->match ||
        !w->prev || !L->q || !L->nroot || !L->root || !L->vec || !n || !nq) {
        util_err(err, errlen, n && nq ? "out of memory for the eigenvalues of %zu q points"
                                      : "no states or no q points (%zu)", nq);
        locus_ws_free(w);
        stab_locus_free(L);
        return -1;
    }
    memcpy(L->q, q, nq * sizeof *q);
    return 0;
}

/* Grid q k of L (k = 0 first, then each next one): its roots and eigenvectors from fn's
 * model, numbered at k = 0, tracked from k - 1 after that. */
static int locus_point(stab_locus *L, locus_ws *w, size_t k, stab_model_fn fn, void *ctx,
                       char *err, size_t errlen)
{
    size_t n = L->n;
    if (fn(ctx, L->q[k], w->A, err, errlen))
        return -1;
    double *vk = L->vec + 2 * n * n * k;
    if (stab_roots(n, w->A, &L->nroot[k], w->re, w->im, vk, k ? NULL : w->lvec, err, errlen)) {
        char why[UTIL_ERRLEN];
        snprintf(why, sizeof why, "%s", err);
        return util_err(err, errlen, "q %g psf: %s", L->q[k], why);
    }
    stab_root *rk = L->root + k * n;
    for (size_t j = 0; j < L->nroot[k]; j++)
        rk[j] = (stab_root){w->re[j], w->im[j], -1};
    if (k == 0) {
        for (size_t j = 0; j < L->nroot[0]; j++)
            w->order[j] = j;
        g_sort_roots = rk;
        qsort(w->order, L->nroot[0], sizeof *w->order, cmp_first);
        for (size_t j = 0; j < L->nroot[0]; j++)
            if (new_mode(L, &w->cap, 0, w->order[j], w->lvec + 2 * n * w->order[j]))
                goto oom;
        return 0;
    }
    for (size_t a = 0; a < L->nroot[k - 1]; a++) {
        w->prev[a] = L->root[(k - 1) * n + a].mode;
        w->imprev[a] = L->root[(k - 1) * n + a].im;
    }
    if (track(n, L->q[k - 1], L->nroot[k - 1], w->prev, root_vec(L, k - 1, 0), w->imprev, L->q[k],
              L->nroot[k], root_vec(L, k, 0), w->im, w->match, STAB_MAX_SPLIT, fn, ctx, err,
              errlen))
        return -1;
    for (size_t b = 0; b < L->nroot[k]; b++) {
        if (w->match[b] >= 0)
            rk[b].mode = w->match[b];
        else if (new_mode(L, &w->cap, k, b, NULL))
            goto oom;
    }
    return 0;
oom:
    return util_err(err, errlen, "out of memory tracking %zu modes", L->n_modes);
}

/* The locus ends after its first nq grid q: L->nq = nq and L->where filled. */
static int locus_end(stab_locus *L, size_t nq, char *err, size_t errlen)
{
    L->nq = nq;
    L->where = malloc(nq * (L->n_modes ? L->n_modes : 1) * sizeof *L->where);
    if (!L->where)
        return util_err(err, errlen, "out of memory tracking %zu modes", L->n_modes);
    for (size_t k = 0; k < nq; k++) {
        for (size_t i = 0; i < L->n_modes; i++)
            L->where[k * L->n_modes + i] = -1;
        for (size_t j = 0; j < L->nroot[k]; j++)
            L->where[k * L->n_modes + (size_t)L->root[k * L->n + j].mode] = (int)j;
    }
    return 0;
}

int stab_locus_compute(stab_locus *L, size_t n, const double *q, size_t nq,
                       stab_model_fn fn, void *ctx, char *err, size_t errlen)
{
    locus_ws w;
    if (locus_begin(L, &w, n, q, nq, err, errlen))
        return -1;
    for (size_t k = 0; k < nq; k++)
        if (locus_point(L, &w, k, fn, ctx, err, errlen))
            goto fail;
    if (locus_end(L, nq, err, errlen))
        goto fail;
    locus_ws_free(&w);
    return 0;
fail:
    locus_ws_free(&w);
    stab_locus_free(L);
    return -1;
}

/* -------------------------------------------------------------- boundaries */

enum { CROSS_FLUTTER = 0, CROSS_DIVERGENCE = 1 };

/* The quantity whose zero is the crossing: -zeta for flutter, Re for divergence. */
static double cross_g(const stab_root *r, int kind)
{
    return kind == CROSS_FLUTTER ? -stab_zeta(r) : r->re;
}

/* The root among the nr at q_lo + t (q_hi - q_lo) that continues the mode whose roots at
 * the bracket's ends are r0 and r1, judged by eigenvalues alone: the root nearest the
 * linear prediction r0 + t (r1 - r0), taken only when that is unambiguous -- within a
 * quarter of the mode's move across the bracket of the prediction, every other root more
 * than four moves away.  Returns its index, or nr (ambiguous: follow the eigenvectors). */
static size_t nearest_root(size_t nr, const double *re, const double *im, const stab_root *r0,
                           const stab_root *r1, double t)
{
    double pr = r0->re + t * (r1->re - r0->re), pi = r0->im + t * (r1->im - r0->im);
    double move = hypot(r1->re - r0->re, r1->im - r0->im);
    double eps = 1e-12 * fmax(1.0, hypot(pr, pi)); /* rounding, for a mode that barely moves */
    double d1 = HUGE_VAL, d2 = HUGE_VAL;
    size_t best = nr;
    for (size_t j = 0; j < nr; j++) {
        double d = hypot(re[j] - pr, im[j] - pi);
        if (d < d1) {
            d2 = d1;
            d1 = d;
            best = j;
        } else if (d < d2) {
            d2 = d;
        }
    }
    return best < nr && d1 <= 0.25 * move + eps && d2 > 4.0 * move + 4.0 * eps ? best : nr;
}

/* Refine the crossing of mode `mode` between grid q k (stable) and k + 1 (unstable) on
 * models from fn: Illinois regula falsi on cross_g, each point kept at least half the
 * tolerance inside the bracket (so that the bracket closes there, as in Brent's method),
 * until the bracket is 1e-7 relative wide.  The mode is followed from the bracket's ends
 * by eigenvalues alone (nearest_root, eigenvalue-only solves) where that is unambiguous,
 * else by track() with all the roots and their eigenvectors from the last stable point
 * where they were known (grid q k first).  Writes the crossing q and frequency. */
static int refine(const stab_locus *L, size_t k, int mode, int kind, stab_model_fn fn,
                  void *ctx, double *q_out, double *f_out, char *err, size_t errlen)
{
    size_t n = L->n, nlo = L->nroot[k], nr;
    double *A = malloc(n * n * sizeof *A), *re = malloc(n * sizeof *re);
    double *im = malloc(n * sizeof *im), *vm = malloc(2 * n * n * sizeof *vm);
    double *vlo = malloc(2 * n * n * sizeof *vlo);
    int *llo = malloc(n * sizeof *llo), *lm = malloc(n * sizeof *lm);
    double *imlo = malloc(n * sizeof *imlo);
    eig_ws ew = {0};
    int rc = -1, side = 0;
    if (!A || !re || !im || !vm || !vlo || !llo || !lm || !imlo) {
        util_err(err, errlen, "out of memory refining a crossing");
        goto done;
    }
    if (eig_ws_alloc(&ew, n, err, errlen))
        goto done;
    /* the anchor for track(): all roots, labels and eigenvectors at q qa (stable side) */
    double qa = L->q[k];
    memcpy(vlo, root_vec(L, k, 0), 2 * n * nlo * sizeof *vlo);
    for (size_t j = 0; j < nlo; j++) {
        llo[j] = L->root[k * n + j].mode;
        imlo[j] = L->root[k * n + j].im;
    }
    stab_root r0 = L->root[k * n + (size_t)L->where[k * L->n_modes + (size_t)mode]];
    stab_root r1 = L->root[(k + 1) * n + (size_t)L->where[(k + 1) * L->n_modes + (size_t)mode]];
    double lo = L->q[k], hi = L->q[k + 1];
    double glo = fmin(cross_g(&r0, kind), 0.0), ghi = cross_g(&r1, kind);
    double wlo = glo, whi = ghi; /* Illinois-weighted copies */
    for (int it = 0; it < 100 && hi - lo > 1e-7 * fmax(1.0, fabs(hi)); it++) {
        double tol = 0.5e-7 * fmax(1.0, fabs(hi)), qm = (lo * whi - hi * wlo) / (whi - wlo);
        if (!(qm > lo && qm < hi))
            qm = 0.5 * (lo + hi);
        qm = fmin(fmax(qm, lo + tol), hi - tol);
        if (fn(ctx, qm, A, err, errlen) || eig_values(n, A, &ew, &nr, re, im, err, errlen))
            goto done;
        size_t best = nearest_root(nr, re, im, &r0, &r1, (qm - lo) / (hi - lo));
        int tracked = best == nr;
        if (tracked) {
            if (stab_roots(n, A, &nr, re, im, vm, NULL, err, errlen) ||
                track(n, qa, nlo, llo, vlo, imlo, qm, nr, vm, im, lm, STAB_MAX_SPLIT, fn, ctx,
                      err, errlen))
                goto done;
            for (size_t j = 0; j < nr; j++)
                if (lm[j] == mode)
                    best = j;
            if (best == nr) /* the mode did not reach qm: stop at what is bracketed */
                break;
        }
        stab_root rm = {re[best], im[best], mode};
        double gm = cross_g(&rm, kind);
        if (gm > 0.0) {
            hi = qm;
            ghi = whi = gm;
            r1 = rm;
            if (side == 1)
                wlo *= 0.5;
            side = 1;
        } else {
            lo = qm;
            glo = wlo = gm;
            r0 = rm;
            if (tracked) { /* the new anchor */
                qa = qm;
                nlo = nr;
                memcpy(vlo, vm, 2 * n * nr * sizeof *vlo);
                memcpy(llo, lm, nr * sizeof *llo);
                memcpy(imlo, im, nr * sizeof *imlo);
            }
            if (side == -1)
                whi *= 0.5;
            side = -1;
            if (gm == 0.0)
                hi = lo;
        }
    }
    *q_out = stab_zero_cross(lo, glo, hi, ghi);
    double t = hi > lo ? (*q_out - lo) / (hi - lo) : 0.0;
    *f_out = kind == CROSS_FLUTTER ? stab_freq_hz(&r0) + t * (stab_freq_hz(&r1) - stab_freq_hz(&r0))
                                   : 0.0;
    rc = 0;
done:
    free(A);
    free(re);
    free(im);
    free(vm);
    free(vlo);
    free(llo);
    free(lm);
    free(imlo);
    eig_ws_free(&ew);
    return rc;
}

int stab_boundary(const stab_locus *L, stab_model_fn refine_fn, void *ctx, stab_result *r,
                  char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    size_t nm = L->n_modes, n = L->n;
    /* The bracket of each mode's first crossing, and the lowest bracket of each kind. */
    int kmin[2] = {-1, -1};
    for (size_t i = 0; i < nm; i++) {
        int j0 = L->where[i];
        if (j0 >= 0 && unstable(&L->root[(size_t)j0])) {
            if (r->n_unstable0 < STAB_MAX_UNSTABLE0)
                r->unstable0[r->n_unstable0] = (int)i;
            r->n_unstable0++;
        }
    }
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < nm; i++) {
            int seen[2] = {0, 0};
            for (size_t k = 0; k + 1 < L->nq; k++) {
                int ja = L->where[k * nm + i], jb = L->where[(k + 1) * nm + i];
                if (ja < 0 || jb < 0)
                    continue;
                const stab_root *ra = &L->root[k * n + (size_t)ja];
                const stab_root *rb = &L->root[(k + 1) * n + (size_t)jb];
                if (unstable(ra) || !unstable(rb))
                    continue;
                int kind = rb->im > 0.0 ? CROSS_FLUTTER : CROSS_DIVERGENCE;
                if (seen[kind])
                    continue;
                seen[kind] = 1;
                if (pass == 0) {
                    if (kmin[kind] < 0 || (int)k < kmin[kind])
                        kmin[kind] = (int)k;
                    continue;
                }
                if ((int)k != kmin[kind])
                    continue;
                /* pass 1: locate every crossing in the lowest bracket, keep the lowest q */
                double qa = L->q[k], qb = L->q[k + 1], qx, fx;
                double ga = fmin(cross_g(ra, kind), 0.0), gb = cross_g(rb, kind);
                qx = stab_zero_cross(qa, ga, qb, gb);
                double t = qb > qa ? (qx - qa) / (qb - qa) : 0.0;
                fx = kind == CROSS_FLUTTER ? stab_freq_hz(ra) + t * (stab_freq_hz(rb) - stab_freq_hz(ra))
                                           : 0.0;
                if (refine_fn && refine(L, k, (int)i, kind, refine_fn, ctx, &qx, &fx, err, errlen))
                    return -1;
                stab_crossing *c = kind == CROSS_FLUTTER ? &r->flutter : &r->divergence;
                if (!c->found || qx < c->q_psf)
                    *c = (stab_crossing){1, qx, fx, (int)i, refine_fn != NULL};
            }
        }
    }
    return 0;
}

/* ------------------------------------------- boundaries from a partial locus */

enum { MAY_FLUTTER = 1, MAY_DIVERGE = 2 };

/* The kinds of crossing (MAY_*) that could end at grid q k, into *may: fn's model there
 * solved for eigenvalues only (eig_values), every root that is not clearly stable counted:
 * Re > -(1e-4 max(1, |lambda|) + 1e-9 |A|), |A| the largest absolute row sum -- a margin
 * far above the amount by which these roots and the tracked locus' can differ (rounding,
 * amplified where roots nearly coincide) -- an oscillatory one for flutter, a real or
 * nearly real one (Im <= 1e-3 max(1, |lambda|): a pair here may be two real roots there)
 * for either kind. */
static int scan_point(const stab_locus *L, locus_ws *w, eig_ws *ew, size_t k, stab_model_fn fn,
                      void *ctx, unsigned char *may, char *err, size_t errlen)
{
    size_t n = L->n, nr;
    if (fn(ctx, L->q[k], w->A, err, errlen))
        return -1;
    if (eig_values(n, w->A, ew, &nr, w->re, w->im, err, errlen)) {
        char why[UTIL_ERRLEN];
        snprintf(why, sizeof why, "%s", err);
        return util_err(err, errlen, "q %g psf: %s", L->q[k], why);
    }
    double norm = 0.0;
    for (size_t i = 0; i < n; i++) {
        double s = 0.0;
        for (size_t j = 0; j < n; j++)
            s += fabs(w->A[i * n + j]);
        norm = fmax(norm, s);
    }
    *may = 0;
    for (size_t j = 0; j < nr; j++) {
        double s = fmax(1.0, hypot(w->re[j], w->im[j]));
        if (w->re[j] <= -(1e-4 * s + 1e-9 * norm))
            continue;
        if (w->im[j] > 0.0)
            *may |= MAY_FLUTTER;
        if (w->im[j] <= 1e-3 * s)
            *may |= MAY_FLUTTER | MAY_DIVERGE;
    }
    return 0;
}

/* The kinds of crossing (MAY_*) made between grid q k - 1 and k of the locus being built:
 * a mode stable at k - 1 and unstable at k, the kind by its root at k (as stab_boundary). */
static int crossings_into(const stab_locus *L, size_t k)
{
    const stab_root *ra = L->root + (k - 1) * L->n, *rb = L->root + k * L->n;
    int found = 0;
    for (size_t b = 0; b < L->nroot[k]; b++) {
        if (!unstable(&rb[b]))
            continue;
        for (size_t a = 0; a < L->nroot[k - 1]; a++)
            if (ra[a].mode == rb[b].mode) {
                if (!unstable(&ra[a]))
                    found |= rb[b].im > 0.0 ? MAY_FLUTTER : MAY_DIVERGE;
                break;
            }
    }
    return found;
}

int stab_flutter(stab_locus *L, size_t n, const double *q, size_t nq, stab_model_fn fn,
                 void *ctx, int refine, stab_result *r, char *err, size_t errlen)
{
    locus_ws w;
    eig_ws ew = {0};
    unsigned char *may = NULL;
    if (locus_begin(L, &w, n, q, nq, err, errlen))
        return -1;
    if (eig_ws_alloc(&ew, n, err, errlen))
        goto fail;
    if (!(may = calloc(nq, 1))) {
        util_err(err, errlen, "out of memory for the eigenvalues of %zu q points", nq);
        goto fail;
    }
    if (locus_point(L, &w, 0, fn, ctx, err, errlen))
        goto fail;
    /* The locus is tracked through grid q p; grid q top..nq-1 have been scanned. */
    size_t p = 0, top = nq;
    int open = MAY_FLUTTER | MAY_DIVERGE; /* the kinds whose lowest crossing is not found */
    while (open) {
        size_t need = p; /* the highest grid q that may end an open kind's crossing */
        for (size_t j = nq - 1; j > p; j--) {
            if (j < top) {
                if (scan_point(L, &w, &ew, j, fn, ctx, &may[j], err, errlen))
                    goto fail;
                top = j;
            }
            if (may[j] & open) {
                need = j;
                break;
            }
        }
        if (need == p)
            break;
        while (p < need) {
            p++;
            if (locus_point(L, &w, p, fn, ctx, err, errlen))
                goto fail;
            int found = crossings_into(L, p) & open;
            if (found) { /* the lowest crossing of that kind: what is above is not needed */
                open &= ~found;
                break;
            }
        }
    }
    if (locus_end(L, p + 1, err, errlen) ||
        stab_boundary(L, refine ? fn : NULL, ctx, r, err, errlen))
        goto fail;
    locus_ws_free(&w);
    eig_ws_free(&ew);
    free(may);
    return 0;
fail:
    locus_ws_free(&w);
    eig_ws_free(&ew);
    free(may);
    stab_locus_free(L);
    return -1;
}

int stab_plant_A(void *ctx, double q_psf, double *A, char *err, size_t errlen)
{
    stab_plant *c = ctx;
    if (ps_model_at(c->s, c->mach, q_psf, &c->md, err, errlen))
        return -1;
    memcpy(A, c->md.A, c->s->n * c->s->n * sizeof *A);
    return 0;
}
