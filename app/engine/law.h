/*
 * law.h -- the control-law host: a law delivered as continuous state space (a `.law`
 * file read by the built-in `lawfile` plugin, or a law plugin), mapped by name onto the
 * vehicle standard's feedback set (sensors) and surface commands (controls), converted to
 * standard units and signs, Tustin-discretized at the run rate, and padded to the standard
 * form of LAW_SENSORS x LAW_CONTROLS x LAW_STATES.
 *
 *   continuous:  x' = A x + B y,   u = C x + D y      (y: law sensors, u: law controls)
 *   conversion:  each sensor and control has a factor f (standard value = f x delivered
 *                value: unit factor times sign, +-1), so in standard units
 *                B_std = B / f_y (columns),  C_std = f_u C (rows),  D_std = f_u D / f_y
 *   Tustin:      s = (2/h) (z - 1)/(z + 1)  (bilinear, no prewarping), realized as
 *                z+ = Ad z + Bd y,  u = Cd z + Dd y  with  M = I - (h/2) A_std and
 *                Ad = M^-1 (I + (h/2) A_std),  Bd = M^-1 B_std h,  Cd = C_std M^-1,
 *                Dd = D_std + C_std M^-1 B_std h/2     (scipy's cont2discrete 'bilinear')
 *   standard form: sensors in the order of the feedback set of the standard (its `fb`
 *   channels, file order), controls in the order of the standard's CMD channels (for the
 *   S4T: RCVCMD, FLAPCMD, HTCMD); the delivered states are the first n; unused
 *   rows/columns/states are zero.
 *
 * Refused with a message naming the file and the field ("x.law: field 'sensors[1].name':
 * 'SGRUB' is not in the S4T feedback set (it is a STRAIN channel)"): more than LAW_STATES
 * states, LAW_SENSORS sensors or LAW_CONTROLS controls, a sensor not in the feedback set,
 * a control that is not a CMD channel, a channel given twice, units or signs that cannot
 * be converted, a law for another standard, non-finite values, metadata that break the
 * naming convention (sarec_lawname.h; checked for a plugin only when it gives designer,
 * function, configuration and version), a Tustin map that is singular or ill-conditioned
 * (reciprocal condition number of M below 1e-12: a pole at or near s = 2/h), a pole of A
 * at or above a quarter of the Nyquist frequency of h (|s| >= pi / (4 h)), which Tustin
 * would misplace by 5% or more (law.c, LAW_NYQ_FRACTION, says why).
 *
 * Stepping uses the standard form (so what runs is what a wind-tunnel computer would
 * load).  Ownership: law_set owns its plugin, instance and matrices; law_free releases.
 * law_std points into the std_table it was made from, which must outlive it and every
 * law_set opened with it.  law_step allocates nothing.
 */
#ifndef SAREC_LAW_H
#define SAREC_LAW_H

#include <stddef.h>

#include "loader.h"
#include "stdchan.h"

enum { LAW_SENSORS = 18, LAW_CONTROLS = 3, LAW_STATES = 40 };

typedef struct law_set {
    ldr_plugin plugin;
    const sarec_law_api *api;
    void *inst;
    sarec_law_info info;      /* as delivered (plugin-owned strings) */
    char source[1024];        /* the law file or plugin as given, or found by name (find.h) */
    char path[4096];          /* its absolute real path: what records and `sarec law show` show */
    char sha256[65];
    size_t n, ny, nu;         /* delivered states, sensors, controls */
    int sensor_slot[LAW_SENSORS];    /* delivered sensor i -> standard sensor slot */
    int control_slot[LAW_CONTROLS];  /* delivered control i -> standard control slot */
    /* standard form, discrete, standard units: row-major */
    double Ad[LAW_STATES * LAW_STATES], Bd[LAW_STATES * LAW_SENSORS];
    double Cd[LAW_CONTROLS * LAW_STATES], Dd[LAW_CONTROLS * LAW_SENSORS];
    double z[LAW_STATES];     /* discrete state */
    double h;                 /* s */
    /* appended: standard value = scale x delivered value (unit factor x sign) */
    double sensor_scale[LAW_SENSORS], control_scale[LAW_CONTROLS];
    double rcond;             /* reciprocal condition number (1-norm) of M; 1 if n = 0 */
    int is_plugin;            /* 1: source is a law plugin; 0: a .law file */
    /* the step as one product: [u; z+] = S [z; y], S = [Cd Dd; Ad Bd] over the delivered
     * states, (3 + n) x (n + 18) row-major; w holds [z; y] */
    double S[(LAW_CONTROLS + LAW_STATES) * (LAW_STATES + LAW_SENSORS)];
    double w[LAW_STATES + LAW_SENSORS];
} law_set;

/* The standard's feedback set (sensor slots) and command channels (control slots). */
typedef struct law_std {
    size_t nsens, nctl;
    const std_channel *sens[LAW_SENSORS];
    const std_channel *ctl[LAW_CONTROLS];
    const std_table *table;   /* appended: the table the slots point into */
} law_std;

/* Build the slots from a standard table; -1 if it has more than LAW_SENSORS feedback
 * channels or more than LAW_CONTROLS CMD channels. */
int law_std_make(law_std *ls, const std_table *t, char *err, size_t errlen);

/* Load a law from a `.law` file or a law plugin (any ELF file), map it with ls, discretize
 * at step h (s, > 0).  On failure l is left released (law_free is harmless). */
int law_open(law_set *l, const char *path, const law_std *ls, double h, char *err,
             size_t errlen);

/* law_open with the standard loaded here: the one named std_name, or (std_name NULL or
 * "") the one the law names in its `standard` field, or (a law plugin that names none)
 * the one standard of <datadir>/standards onto which all the law's channels map (refused
 * when none or several do).  t and ls are the caller's, filled here; release with
 * law_free(l) then std_free(t).  On failure both are released. */
int law_open_with_std(law_set *l, const char *path, const char *std_name, std_table *t,
                      law_std *ls, double h, char *err, size_t errlen);

/* Release everything l owns.  Safe on a zeroed struct and after a failed open. */
void law_free(law_set *l);

/* Zero the state. */
void law_reset(law_set *l);

/* One sample: y[LAW_SENSORS] standard sensors in, u[LAW_CONTROLS] commands out (deg).
 * Only the delivered states are stepped: the product equals the full padded one
 * (the padding adds exact zeros) for finite y. */
void law_step(law_set *l, const double *y, double *u);

/* Map one delivered channel (sensor = 1: a sensor, else a control) onto its slot of ls
 * and the factor to standard units.  0, or -1 with *sub = the channel's field at fault
 * ("name", "group", "unit", "sign") and a lowercase reason in why.  The law host and
 * `sarec law pack` share it. */
int law_map_channel(const law_std *ls, const sarec_channel *c, int sensor, int *slot,
                    double *scale, const char **sub, char *why, size_t wlen);

/* Check the metadata of a law: the function word and the release date (YYYY-MM-DD) when
 * given, and, when name, designer, function, configuration and version are all given,
 * the naming convention against them and the design Mach and q.  0, or -1 with *field
 * the field at fault and a lowercase reason in why. */
int law_check_meta(const sarec_law_info *in, const char **field, char *why, size_t wlen);

#endif
