/* tp_law.c -- a valid control-law plugin (a plant loader must refuse it as the wrong kind):
 * one state, sensor NIBAFTZ (g, up), control HTCMD (deg, ted), no standard named.
 * t_law_plugin_std.py builds variants of it with -D: TP_LAW_STD (the standard it names, a
 * C expression such as NULL or "typsec"), TP_LAW_SENS and TP_LAW_CTL (the two channels),
 * TP_LAW_NAME (the law's name) and TP_LAW_PLUGIN (the plugin's). */
#include "tp_common.h"

#ifndef TP_LAW_STD
#define TP_LAW_STD NULL
#endif
#ifndef TP_LAW_SENS
#define TP_LAW_SENS "NIBAFTZ"
#endif
#ifndef TP_LAW_CTL
#define TP_LAW_CTL "HTCMD"
#endif
#ifndef TP_LAW_NAME
#define TP_LAW_NAME "TestFSS_B_m095q050_v1"
#endif
#ifndef TP_LAW_PLUGIN
#define TP_LAW_PLUGIN "tp_law"
#endif

static const sarec_channel sens[] = {{TP_LAW_SENS, "g", "up", "", SAREC_GROUP_ACCEL}};
static const sarec_channel ctl[] = {{TP_LAW_CTL, "deg", "ted", "", SAREC_GROUP_CMD}};

static int l_info(void *inst, sarec_law_info *o, char *e, size_t n)
{
    memset(o, 0, sizeof *o);
    o->name = TP_LAW_NAME;
    o->n_states = 1;
    o->n_sensors = 1;
    o->n_controls = 1;
    o->sensors = sens;
    o->controls = ctl;
    o->standard = TP_LAW_STD;
    return SAREC_OK;
}
static int l_ss(void *inst, double *A, double *B, double *C, double *D, char *e, size_t n)
{
    A[0] = -10;
    B[0] = 1;
    C[0] = 10;
    D[0] = 0;
    return SAREC_OK;
}

static const sarec_law_api API = {
    {SAREC_ABI_MAJOR, SAREC_ABI_MINOR, sizeof(sarec_law_api), SAREC_KIND_LAW, TP_LAW_PLUGIN, "1.0",
     ""},
    tp_create, tp_destroy, l_info, l_ss};

SAREC_EXPORT const sarec_plugin_header *sarec_plugin_entry(void) { return &API.hdr; }
