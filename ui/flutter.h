/*
 * flutter.h -- the open-loop flutter q of the status panel, computed off the UI thread:
 * the plant set opened a second time (its own ps_set) and app/analysis/stability.h run over its q
 * grid at one Mach, crossings refined on the plant's models, as `sarec flutter PLANT
 * --mach M` does.  No curses.
 *
 * fl_want names the (plant, options, Mach) the panel shows; a computation starts at once
 * if none is running (else when the running one ends).  fl_poll, called from the UI loop,
 * collects a finished one without blocking.
 *
 * Ownership: fl_free joins the worker.  Failure: state FL_FAILED with the message in msg.
 */
#ifndef SAREC_UI_FLUTTER_H
#define SAREC_UI_FLUTTER_H

#include <pthread.h>
#include <stddef.h>

enum { FL_NONE, FL_COMPUTING, FL_DONE, FL_FAILED };

typedef struct fl_key {
    char plant[1024], options[256];
    double mach;
} fl_key;

typedef struct fl_result {
    int found;             /* 1: an oscillatory crossing inside the q grid */
    double q_psf, freq_hz; /* the lowest flutter crossing */
    int n_unstable0;       /* modes unstable at the first grid q */
    double q_max;          /* psf: end of the q grid */
    char msg[256];         /* why it failed */
} fl_result;

typedef struct fl_state {
    int state;             /* FL_*, of the key in `have` */
    fl_key have, want;     /* shown result's key; the key asked for */
    int has_want;
    fl_result res;
    /* the worker */
    pthread_t th;
    int busy;              /* a worker runs (or has ended and is not joined yet) */
    volatile int done;     /* set by the worker at its end */
    fl_key job;
    fl_result jres;
} fl_state;

void fl_init(fl_state *f);
void fl_free(fl_state *f);

/* The panel shows (plant, options, mach): starts a computation if that is not the key of
 * the result held or running. */
void fl_want(fl_state *f, const char *plant, const char *options, double mach);

/* Collect a finished worker (and start the next wanted key); 1 if the result changed. */
int fl_poll(fl_state *f);

#endif
