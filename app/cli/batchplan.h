/*
 * batchplan.h -- the plan of `sarec batch`: a text file naming a base configuration (as
 * `sarec run` options) and axes of values; each case is the base plus one value of every
 * axis (the cross product).  Format (documented in sarec(1), PLAN FILES):
 *
 *     # comment (to the end of the line); blank lines ignored; words split at blanks,
 *     # '...' and "..." quote a word
 *     base      --plant P --duration 30 ...   `sarec run` options; repeatable, joined
 *     seeds     0 1 2 | seeds count N | seeds clock N
 *     point     M:Q ...                       Mach:q pairs (psf)
 *     mach      M ...      q  Q ...           separate axes (their cross product)
 *     gridpoint IM,IQ ...                     grid points by index
 *     law1      FILE ...   law2 FILE ...      control laws
 *     set       NAME=V1,V2,...                one flag at the start, one axis per line
 *     at        T:NAME=V1,V2,...              one scheduled change, one axis per line
 *     axis      --OPTION V1 V2 ...            any other `sarec run` option with a value
 *     metrics   rms:CH,... peak:CH,... sat    summary columns; CH a channel or @GROUP
 *
 * Case order: the axes in plan order, the first outermost and the last fastest; case k
 * has the id "c%04d" (k from 0) and a settings string "label=value ..." in axis order.
 *
 * Ownership: bp_plan owns every string; bp_case_args returns pointers into the plan.
 * Failure: -1 with "PLAN:LINE: ..." in err.
 */
#ifndef SAREC_BATCHPLAN_H
#define SAREC_BATCHPLAN_H

#include <stddef.h>

#include "sarec_engine.h"

enum { BP_RMS = 1, BP_PEAK = 2 };

typedef struct bp_value {
    char *show;          /* as written in the plan */
    const char *opt[2];  /* `sarec run` options this value adds (opt[1] may be NULL) */
    char *arg[2];
} bp_value;

typedef struct bp_axis {
    int line;
    char key[16];        /* the plan key: seeds, point, mach, q, law1, set, ... */
    char label[80];      /* settings name: seed, point, mach, turb_sel, 5:cmd_fdbk, ... */
    size_t n, cap;       /* values, and room for them in v */
    bp_value *v;
} bp_axis;

typedef struct bp_metric {
    int kind;            /* BP_RMS or BP_PEAK */
    char *name;          /* channel name, or "@GROUP" */
} bp_metric;

typedef struct bp_plan {
    char *path;
    char *text;          /* the whole file, for comparing with an earlier batch */
    size_t text_len;
    char **base;         /* base words */
    size_t nbase;
    int base_line;       /* first base line (0: none) */
    bp_axis *axes;
    size_t naxes;
    bp_metric *met;
    size_t nmet;
    int sat;             /* 1: saturation time per surface */
    int metrics_line;
    int seed_axis;       /* index into axes, or -1 */
    size_t ncases;
} bp_plan;

/* Read and check the plan at path (syntax and option values; nothing is loaded).
 * Without a metrics line the metrics are "peak:@POS,@RAT sat". */
int bp_load(bp_plan *p, const char *path, char *err, size_t errlen);

/* Parse plan text (for tests and --merge's stored copy); path names it in messages. */
int bp_parse(bp_plan *p, const char *path, const char *text, size_t len, char *err,
             size_t errlen);

void bp_free(bp_plan *p);

/* The `sarec run` argv of case k (argv[0] = "batch"), NULL-terminated; the count, or -1
 * if cap is too small.  The strings belong to the plan. */
int bp_case_args(const bp_plan *p, size_t k, char **argv, size_t cap);

/* Parse case k into o (argv must hold bp_case_args' result and outlive o). */
int bp_case_opts(const bp_plan *p, size_t k, ro_opts *o, char **argv, size_t cap, char *err,
                 size_t errlen);

/* "c0007" */
void bp_case_id(size_t k, char *buf, size_t len);

/* The settings of case k, "label=value ..."; without the seed axis if no_seed. */
void bp_case_settings(const bp_plan *p, size_t k, int no_seed, char *buf, size_t len);

/* The value index of axis a in case k. */
size_t bp_case_value(const bp_plan *p, size_t k, size_t a);

struct eng_shared;

/* Load checks before any case runs: every distinct configuration (seeds aside) is
 * created as an engine (plant set, grid point, laws, excitation targets, biases) and the
 * metric channels are looked up.  The engines are made on sh (eng_create_shared; NULL:
 * eng_create), which so keeps every plant set, step map and plugin for the cases
 * (br_opts).  -1 with "PLAN:LINE: cNNNN (settings): ..." in err. */
int bp_preflight(const bp_plan *p, struct eng_shared *sh, char *err, size_t errlen);

#endif
