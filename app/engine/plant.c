/* plant.c -- RK4 plant integration in modal or dense form (see plant.h). */
#include "plant.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "util.h"

struct plant_sim {
    size_t n, m, p, block, count;
    int modal;
    double rho;       /* spectral radius of Phi */
    double *Phi;      /* dense: n x n; modal: unused */
    double *blk;      /* modal: 4 per block start: a, b, c, d of [[a,b],[c,d]] (1x1: a only) */
    int *bsize;       /* modal: block size (1 or 2) at each block start index, 0 inside */
    double *G;        /* n x m input map (in the coordinates used) */
    double *Cz;       /* p x n output map in the coordinates used */
    double *D;        /* p x m */
    double *z, *tmp;  /* n */
    double *Z;        /* block x n: state of each buffered sample (sample-major) */
    double *U;        /* block x m: input of each buffered sample */
    size_t nw;        /* watched outputs (plant_watch) */
    double *Wc, *Wd;  /* nw x n rows of Cz, nw x m rows of D */
    size_t *wrows;    /* nw: the output rows watched (plant_set_model re-copies them) */
};

int plant_rk4_map(size_t n, size_t m, const double *A, const double *B, double h, double *Phi,
                  double *G)
{
    double *M = malloc(n * n * sizeof *M), *T = malloc(n * n * sizeof *T);
    if (!M || !T) {
        free(M);
        free(T);
        return -1;
    }
    /* M = I + hA/4; M = I + (hA/3) M; M = I + (hA/2) M; Phi = I + hA M; Gamma = h M B */
    const double div[3] = {4.0, 3.0, 2.0};
    memset(M, 0, n * n * sizeof *M);
    for (size_t i = 0; i < n; i++)
        M[i * n + i] = 1;
    for (int k = 0; k < 3; k++) {
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)n, (int)n, h / div[k],
                    A, (int)n, M, (int)n, 0.0, T, (int)n);
        for (size_t i = 0; i < n; i++)
            T[i * n + i] += 1;
        memcpy(M, T, n * n * sizeof *M);
    }
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)n, (int)n, h, A, (int)n,
                M, (int)n, 0.0, Phi, (int)n);
    for (size_t i = 0; i < n; i++)
        Phi[i * n + i] += 1;
    if (m)
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)m, (int)n, h, M,
                    (int)n, B, (int)m, 0.0, G, (int)m);
    free(M);
    free(T);
    return 0;
}

/* The step map of model md. */
static int rk4_map(const ps_model *md, double h, double *Phi, double *G)
{
    return plant_rk4_map(md->n, md->m, md->A, md->B, h, Phi, G);
}

/* Refuse a step map with a non-finite element: A (or B) so large for the step h (s) that
 * the RK4 map overflows, which would make the first step non-finite. */
static int check_map(const ps_model *md, double h, const double *Phi, const double *G,
                     char *err, size_t errlen)
{
    size_t n = md->n, m = md->m;
    double amax = 0;
    int bad = 0;
    for (size_t i = 0; i < n * n; i++)
        bad |= !isfinite(Phi[i]);
    for (size_t i = 0; i < n * m; i++)
        bad |= !isfinite(G[i]);
    if (!bad)
        return 0;
    for (size_t i = 0; i < n * n; i++)
        amax = fmax(amax, fabs(md->A[i]));
    return util_err(err, errlen,
                    "plant: model at Mach %g, q %g psf: the RK4 step map is not finite "
                    "(largest |A| element %g is too large for the step of %g s: ill-conditioned model)",
                    md->mach, md->q_psf, amax, h);
}

/* Try the real modal form of Phi: Phi = V L V^-1 with L block diagonal.  On success
 * fill blk/bsize and transform G -> V^-1 G and Cz -> C V; 1 if used, 0 if not worth it. */
static int try_modal(plant_sim *s, const double *Phi, const ps_model *md)
{
    size_t n = s->n, m = s->m, p = s->p;
    int ok = 0;
    double *a = malloc(n * n * sizeof *a), *wr = malloc(n * sizeof *wr), *wi = malloc(n * sizeof *wi);
    double *V = malloc(n * n * sizeof *V), *LU = malloc(n * n * sizeof *LU);
    double *R = malloc(n * n * sizeof *R), *W = malloc(n * n * sizeof *W);
    lapack_int *ipiv = malloc(n * sizeof *ipiv);
    if (!a || !wr || !wi || !V || !LU || !R || !W || !ipiv)
        goto done;
    memcpy(a, Phi, n * n * sizeof *a);
    if (LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'V', (lapack_int)n, a, (lapack_int)n, wr, wi, NULL,
                      (lapack_int)n, V, (lapack_int)n) != 0)
        goto done;
    s->rho = 0;
    for (size_t i = 0; i < n; i++)
        s->rho = fmax(s->rho, hypot(wr[i], wi[i]));
    /* dgeev stores a complex pair as columns j (real part) and j+1 (imaginary part). */
    memcpy(LU, V, n * n * sizeof *LU);
    double anorm = LAPACKE_dlange(LAPACK_ROW_MAJOR, '1', (lapack_int)n, (lapack_int)n, LU, (lapack_int)n);
    double rcond = 0;
    if (LAPACKE_dgetrf(LAPACK_ROW_MAJOR, (lapack_int)n, (lapack_int)n, LU, (lapack_int)n, ipiv) != 0)
        goto done;
    if (LAPACKE_dgecon(LAPACK_ROW_MAJOR, '1', (lapack_int)n, LU, (lapack_int)n, anorm, &rcond) != 0 ||
        rcond < 1e-9)
        goto done;
    /* R = V^-1 Phi V, which must equal the block-diagonal L to rounding. */
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)n, (int)n, (int)n, 1.0, Phi,
                (int)n, V, (int)n, 0.0, R, (int)n);
    if (LAPACKE_dgetrs(LAPACK_ROW_MAJOR, 'N', (lapack_int)n, (lapack_int)n, LU, (lapack_int)n, ipiv,
                       R, (lapack_int)n) != 0)
        goto done;
    double off = 0, scale = 0;
    for (size_t i = 0; i < n; i++) {
        size_t b0 = i, b1 = i;
        if (wi[i] != 0) {
            b0 = (i > 0 && wi[i] < 0) ? i - 1 : i;
            b1 = b0 + 1;
        }
        for (size_t j = 0; j < n; j++) {
            scale = fmax(scale, fabs(R[i * n + j]));
            if (j < b0 || j > b1)
                off = fmax(off, fabs(R[i * n + j]));
        }
    }
    if (!(off <= 1e-10 * fmax(scale, 1.0)))
        goto done;
    memset(s->bsize, 0, n * sizeof *s->bsize);
    for (size_t i = 0; i < n;) {
        if (wi[i] != 0 && i + 1 < n) {
            s->bsize[i] = 2;
            s->blk[4 * i] = R[i * n + i];
            s->blk[4 * i + 1] = R[i * n + i + 1];
            s->blk[4 * i + 2] = R[(i + 1) * n + i];
            s->blk[4 * i + 3] = R[(i + 1) * n + i + 1];
            i += 2;
        } else {
            s->bsize[i] = 1;
            s->blk[4 * i] = R[i * n + i];
            i += 1;
        }
    }
    /* G <- V^-1 G; Cz <- C V */
    if (LAPACKE_dgetrs(LAPACK_ROW_MAJOR, 'N', (lapack_int)n, (lapack_int)m, LU, (lapack_int)n, ipiv,
                       s->G, (lapack_int)m) != 0)
        goto done;
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)p, (int)n, (int)n, 1.0, md->C,
                (int)n, V, (int)n, 0.0, s->Cz, (int)n);
    ok = 1;
done:
    free(a);
    free(wr);
    free(wi);
    free(V);
    free(LU);
    free(R);
    free(W);
    free(ipiv);
    return ok;
}

/* Allocate s's arrays for its n, m, p and block; 0 or -1 (out of memory). */
static int sim_alloc(plant_sim *s)
{
    size_t n = s->n, m = s->m, p = s->p, block = s->block;
    s->Phi = malloc(n * n * sizeof *s->Phi);
    s->blk = calloc(4 * n, sizeof *s->blk);
    s->bsize = calloc(n, sizeof *s->bsize);
    s->G = malloc(n * m * sizeof *s->G);
    s->Cz = malloc(p * n * sizeof *s->Cz);
    s->D = malloc(p * m * sizeof *s->D);
    s->z = calloc(n, sizeof *s->z);
    s->tmp = calloc(n, sizeof *s->tmp);
    s->Z = calloc(n * block, sizeof *s->Z);
    s->U = calloc(m * block, sizeof *s->U);
    if (!s->Phi || !s->blk || !s->bsize || !s->G || !s->Cz || !s->D || !s->z || !s->tmp || !s->Z ||
        !s->U)
        return -1;
    return 0;
}

/* A simulator of n states, m inputs, p outputs stepping block samples, its buffers
 * allocated; NULL (and the message in err) when out of memory. */
static plant_sim *sim_new(size_t n, size_t m, size_t p, size_t block, char *err, size_t errlen)
{
    plant_sim *s = calloc(1, sizeof *s);
    if (!s) {
        util_err(err, errlen, "plant: out of memory");
        return NULL;
    }
    s->n = n;
    s->m = m;
    s->p = p;
    s->block = block;
    if (sim_alloc(s)) {
        plant_destroy(s);
        util_err(err, errlen, "plant: out of memory for %zu states", n);
        return NULL;
    }
    return s;
}

int plant_create(plant_sim **out, const ps_model *md, double h, size_t block, int force_dense,
                 char *err, size_t errlen)
{
    size_t n = md->n, m = md->m, p = md->p;
    plant_sim *s;
    *out = NULL;
    if (!(h > 0) || block == 0)
        return util_err(err, errlen, "plant: step and block size must be positive");
    if (!(s = sim_new(n, m, p, block, err, errlen)))
        return -1;
    if (rk4_map(md, h, s->Phi, s->G)) {
        plant_destroy(s);
        return util_err(err, errlen, "plant: out of memory for %zu states", n);
    }
    if (check_map(md, h, s->Phi, s->G, err, errlen)) {
        plant_destroy(s);
        return -1;
    }
    memcpy(s->D, md->D, p * m * sizeof *s->D);
    s->modal = force_dense ? 0 : try_modal(s, s->Phi, md);
    if (!s->modal) {
        /* try_modal may have failed half-way: rebuild G, Cz for the dense form. */
        if (rk4_map(md, h, s->Phi, s->G)) {
            plant_destroy(s);
            return util_err(err, errlen, "plant: out of memory for %zu states", n);
        }
        memcpy(s->Cz, md->C, p * n * sizeof *s->Cz);
        double *a = malloc(n * n * sizeof *a), *wr = malloc(n * sizeof *wr), *wi = malloc(n * sizeof *wi);
        if (a && wr && wi) {
            memcpy(a, s->Phi, n * n * sizeof *a);
            if (LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', (lapack_int)n, a, (lapack_int)n, wr, wi,
                              NULL, (lapack_int)n, NULL, (lapack_int)n) == 0)
                for (size_t i = 0; i < n; i++)
                    s->rho = fmax(s->rho, hypot(wr[i], wi[i]));
        }
        free(a);
        free(wr);
        free(wi);
    }
    *out = s;
    return 0;
}

int plant_clone(plant_sim **out, const plant_sim *src, size_t block, char *err, size_t errlen)
{
    size_t n = src->n, m = src->m, p = src->p;
    plant_sim *s;
    *out = NULL;
    if (block == 0)
        return util_err(err, errlen, "plant: step and block size must be positive");
    if (!(s = sim_new(n, m, p, block, err, errlen)))
        return -1;
    s->modal = src->modal;
    s->rho = src->rho;
    memcpy(s->Phi, src->Phi, n * n * sizeof *s->Phi);
    memcpy(s->blk, src->blk, 4 * n * sizeof *s->blk);
    memcpy(s->bsize, src->bsize, n * sizeof *s->bsize);
    memcpy(s->G, src->G, n * m * sizeof *s->G);
    memcpy(s->Cz, src->Cz, p * n * sizeof *s->Cz);
    memcpy(s->D, src->D, p * m * sizeof *s->D);
    *out = s;
    return 0;
}

void plant_destroy(plant_sim *s)
{
    if (!s)
        return;
    free(s->Phi);
    free(s->blk);
    free(s->bsize);
    free(s->G);
    free(s->Cz);
    free(s->D);
    free(s->z);
    free(s->tmp);
    free(s->Z);
    free(s->U);
    free(s->Wc);
    free(s->Wd);
    free(s->wrows);
    free(s);
}

void plant_reset(plant_sim *s)
{
    memset(s->z, 0, s->n * sizeof *s->z);
    s->count = 0;
}

size_t plant_step(plant_sim *s, const double *u)
{
    size_t n = s->n, m = s->m, k = s->count;
    double *z = s->z, *t = s->tmp;
    memcpy(&s->Z[k * n], z, n * sizeof *z);
    memcpy(&s->U[k * m], u, m * sizeof *u);
    if (s->modal) {
        for (size_t i = 0; i < n;) {
            const double *b = &s->blk[4 * i];
            if (s->bsize[i] == 2) {
                t[i] = b[0] * z[i] + b[1] * z[i + 1];
                t[i + 1] = b[2] * z[i] + b[3] * z[i + 1];
                i += 2;
            } else {
                t[i] = b[0] * z[i];
                i += 1;
            }
        }
    } else {
        cblas_dgemv(CblasRowMajor, CblasNoTrans, (int)n, (int)n, 1.0, s->Phi, (int)n, z, 1, 0.0, t, 1);
    }
    memcpy(z, t, n * sizeof *z);
    cblas_dgemv(CblasRowMajor, CblasNoTrans, (int)n, (int)m, 1.0, s->G, (int)m, u, 1, 1.0, z, 1);
    return ++s->count;
}

size_t plant_outputs(plant_sim *s, double *Y, double *U, size_t ldy)
{
    size_t k = s->count, n = s->n, m = s->m, p = s->p;
    if (k == 0)
        return 0;
    /* Y (p x k) = Cz Z^T + D U^T */
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)p, (int)k, (int)n, 1.0, s->Cz,
                (int)n, s->Z, (int)n, 0.0, Y, (int)ldy);
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)p, (int)k, (int)m, 1.0, s->D,
                (int)m, s->U, (int)m, 1.0, Y, (int)ldy);
    if (U)
        for (size_t j = 0; j < m; j++)
            for (size_t i = 0; i < k; i++)
                U[j * ldy + i] = s->U[i * m + j];
    s->count = 0;
    return k;
}

int plant_watch(plant_sim *s, const size_t *rows, size_t k, char *err, size_t errlen)
{
    free(s->Wc);
    free(s->Wd);
    free(s->wrows);
    s->Wc = s->Wd = NULL;
    s->wrows = NULL;
    s->nw = 0;
    if (k == 0)
        return 0;
    s->Wc = malloc(k * s->n * sizeof *s->Wc);
    s->Wd = malloc(k * (s->m ? s->m : 1) * sizeof *s->Wd);
    s->wrows = malloc(k * sizeof *s->wrows);
    if (!s->Wc || !s->Wd || !s->wrows)
        return util_err(err, errlen, "plant: out of memory for %zu watched outputs", k);
    for (size_t j = 0; j < k; j++) {
        if (rows[j] >= s->p)
            return util_err(err, errlen, "plant: output %zu does not exist (%zu outputs)", rows[j],
                            s->p);
        memcpy(&s->Wc[j * s->n], &s->Cz[rows[j] * s->n], s->n * sizeof *s->Wc);
        memcpy(&s->Wd[j * s->m], &s->D[rows[j] * s->m], s->m * sizeof *s->Wd);
        s->wrows[j] = rows[j];
    }
    s->nw = k;
    return 0;
}

void plant_watched(const plant_sim *s, const double *u, double *y)
{
    if (!s->nw)
        return;
    cblas_dgemv(CblasRowMajor, CblasNoTrans, (int)s->nw, (int)s->n, 1.0, s->Wc, (int)s->n, s->z,
                1, 0.0, y, 1);
    if (s->m)
        cblas_dgemv(CblasRowMajor, CblasNoTrans, (int)s->nw, (int)s->m, 1.0, s->Wd, (int)s->m, u, 1,
                    1.0, y, 1);
}

int plant_set_model(plant_sim *s, const ps_model *md, double h, char *err, size_t errlen)
{
    if (s->modal)
        return util_err(err, errlen, "plant: the model can only be swapped in the dense form");
    if (s->count)
        return util_err(err, errlen, "plant: %zu buffered samples not yet taken", s->count);
    if (md->n != s->n || md->m != s->m || md->p != s->p)
        return util_err(err, errlen, "plant: new model %zux%zux%zu, expected %zux%zux%zu", md->n,
                        md->m, md->p, s->n, s->m, s->p);
    if (rk4_map(md, h, s->Phi, s->G))
        return util_err(err, errlen, "plant: out of memory for %zu states", s->n);
    if (check_map(md, h, s->Phi, s->G, err, errlen))
        return -1;
    memcpy(s->Cz, md->C, s->p * s->n * sizeof *s->Cz);
    memcpy(s->D, md->D, s->p * s->m * sizeof *s->D);
    for (size_t j = 0; j < s->nw; j++) {
        memcpy(&s->Wc[j * s->n], &s->Cz[s->wrows[j] * s->n], s->n * sizeof *s->Wc);
        memcpy(&s->Wd[j * s->m], &s->D[s->wrows[j] * s->m], s->m * sizeof *s->Wd);
    }
    return 0;
}

int plant_is_modal(const plant_sim *s) { return s->modal; }

double plant_spectral_radius(const plant_sim *s) { return s->rho; }
