/* flutter.c -- the status panel's open-loop flutter q, off the UI thread (flutter.h). */
#include "flutter.h"

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "sarec_analysis.h"
#include "sarec_engine.h"

/* The flutter boundary of key k into r; 0 or -1 with r->msg. */
static int compute(const fl_key *k, fl_result *r)
{
    char err[UTIL_ERRLEN];
    ps_set s;
    stab_plant c = {.s = &s, .mach = k->mach};
    memset(r, 0, sizeof *r);
    if (ps_open(&s, k->plant, k->options[0] ? k->options : NULL, err, sizeof err)) {
        snprintf(r->msg, sizeof r->msg, "%s", err);
        return -1;
    }
    int rc = -1;
    stab_locus L = {0};
    stab_result res;
    if (ps_model_alloc(&c.md, &s, err, sizeof err))
        goto done;
    if (stab_flutter(&L, s.n, s.info.q_psf, s.info.n_q, stab_plant_A, &c, 1, &res, err, sizeof err))
        goto done;
    r->found = res.flutter.found;
    r->q_psf = res.flutter.q_psf;
    r->freq_hz = res.flutter.freq_hz;
    r->n_unstable0 = (int)res.n_unstable0;
    r->q_max = s.info.n_q ? s.info.q_psf[s.info.n_q - 1] : 0;
    rc = 0;
done:
    if (rc)
        snprintf(r->msg, sizeof r->msg, "%s", err);
    stab_locus_free(&L);
    ps_model_free(&c.md);
    ps_close(&s);
    return rc;
}

static void *worker(void *arg)
{
    fl_state *f = arg;
    compute(&f->job, &f->jres);
    __atomic_store_n(&f->done, 1, __ATOMIC_RELEASE);
    return NULL;
}

static int same(const fl_key *a, const fl_key *b)
{
    return !strcmp(a->plant, b->plant) && !strcmp(a->options, b->options) && a->mach == b->mach;
}

void fl_init(fl_state *f) { memset(f, 0, sizeof *f); }

/* Start the worker on the wanted key. */
static void start(fl_state *f)
{
    f->job = f->want;
    f->done = 0;
    f->have = f->want;
    f->state = FL_COMPUTING;
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old); /* signals stay with the UI thread */
    int rc = pthread_create(&f->th, NULL, worker, f);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (rc) {
        f->state = FL_FAILED;
        snprintf(f->res.msg, sizeof f->res.msg, "no thread for the stability computation");
        return;
    }
    f->busy = 1;
}

void fl_want(fl_state *f, const char *plant, const char *options, double mach)
{
    fl_key k;
    memset(&k, 0, sizeof k);
    snprintf(k.plant, sizeof k.plant, "%s", plant ? plant : "");
    snprintf(k.options, sizeof k.options, "%s", options ? options : "");
    k.mach = mach;
    if (f->has_want && same(&k, &f->want))
        return;
    f->want = k;
    f->has_want = 1;
    if (!f->busy)
        start(f);
}

int fl_poll(fl_state *f)
{
    if (!f->busy || !__atomic_load_n(&f->done, __ATOMIC_ACQUIRE))
        return 0;
    pthread_join(f->th, NULL);
    f->busy = 0;
    if (same(&f->job, &f->want)) {
        f->res = f->jres;
        f->state = f->res.msg[0] ? FL_FAILED : FL_DONE;
    } else {
        start(f);
    }
    return 1;
}

void fl_free(fl_state *f)
{
    if (f->busy)
        pthread_join(f->th, NULL);
    f->busy = 0;
}
