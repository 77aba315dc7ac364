/* tp_common.h -- pieces shared by the loader test plugins: a one-state plant whose
 * descriptor each test plugin bends in one way (tp_law.c takes its create and destroy). */
#ifndef TP_COMMON_H
#define TP_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sarec_plugin.h"

static const sarec_channel tp_in[] = {{"HTPOS", "deg", "ted", "tail", SAREC_GROUP_POS}};
static const sarec_channel tp_out[] = {{"FB4Z", "g", "up", "tail accel", SAREC_GROUP_ACCEL}};
static const char *const tp_states[] = {"x"};
static const double tp_mach[] = {0.5};
static const double tp_q[] = {0, 100};

static inline int tp_create(const sarec_host *host, const char *config, void **inst, char *err,
                     size_t errlen)
{
    *inst = malloc(1);
    return *inst ? SAREC_OK : SAREC_ENOMEM;
}

static inline void tp_destroy(void *inst) { free(inst); }

static inline int tp_info(void *inst, sarec_plant_info *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    out->name = "tp";
    out->notes = "test plugin";
    out->poc = "";
    out->configuration = "test";
    out->standard = "S4T";
    out->n_states = 1;
    out->n_inputs = 1;
    out->n_outputs = 1;
    out->state_names = tp_states;
    out->inputs = tp_in;
    out->outputs = tp_out;
    out->n_mach = 1;
    out->n_q = 2;
    out->mach = tp_mach;
    out->q_psf = tp_q;
    return SAREC_OK;
}

static inline int tp_point(void *inst, uint32_t im, uint32_t iq, double *A, double *B, double *C,
                    double *D, char *err, size_t errlen)
{
    A[0] = -1.0 - (double)iq;
    B[0] = 1.0;
    C[0] = 1.0;
    D[0] = 0.0;
    return SAREC_OK;
}

#endif
