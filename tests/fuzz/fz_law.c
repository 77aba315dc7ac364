/* fz_law.c -- fuzz the `.law` reader: the lawfile plugin's create() on the input, then
 * info() and ss(), as the host does (app/engine/law.c). */
#include "fz.h"

#include "../../plugins/lawfile/lawfile.c"
#include "../../plugins/mpk/mpk.c" /* compiled into the plugin (PLUGIN_SRC_lawfile) */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512];
    void *inst;
    sarec_law_info in;
    if (fz_create(lf_api.create, data, size, &inst) != 0)
        return 0;
    memset(&in, 0, sizeof in);
    if (lf_api.info(inst, &in, err, sizeof err) == 0) {
        size_t n = in.n_states, ny = in.n_sensors, nu = in.n_controls;
        fz_ss m;
        if (fz_ss_alloc(&m, n, ny, nu))
            lf_api.ss(inst, m.A, m.B, m.C, m.D, err, sizeof err);
        size_t sum = strlen(in.name) + strlen(in.designer) + strlen(in.function);
        for (size_t i = 0; i < ny; i++)
            sum += strlen(in.sensors[i].name) + strlen(in.sensors[i].unit);
        for (size_t i = 0; i < nu; i++)
            sum += strlen(in.controls[i].name) + strlen(in.controls[i].unit);
        for (size_t i = 0; in.state_names && i < n; i++)
            sum += strlen(in.state_names[i]);
        (void)sum;
        fz_ss_free(&m);
    }
    lf_api.destroy(inst);
    return 0;
}
