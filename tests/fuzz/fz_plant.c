/* fz_plant.c -- fuzz the `.plant` reader: the plantfile plugin's create() on the input,
 * then info() and point() at every grid point, as the host does (plantset.c). */
#include "fz.h"

#include "../../plugins/plantfile/plantfile.c"
#include "../../plugins/mpk/mpk.c" /* compiled into the plugin (PLUGIN_SRC_plantfile) */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512];
    void *inst;
    sarec_plant_info in;
    if (fz_create(pf_api.create, data, size, &inst) != 0)
        return 0;
    memset(&in, 0, sizeof in);
    if (pf_api.info(inst, &in, err, sizeof err) == 0) {
        size_t n = in.n_states, m = in.n_inputs, p = in.n_outputs;
        fz_ss s;
        int ok = fz_ss_alloc(&s, n, m, p);
        for (uint32_t im = 0; ok && im < in.n_mach; im++)
            for (uint32_t iq = 0; iq < in.n_q; iq++)
                pf_api.point(inst, im, iq, s.A, s.B, s.C, s.D, err, sizeof err);
        /* touch every string and channel the host reads */
        size_t sum = strlen(in.name) + strlen(in.standard);
        for (size_t i = 0; i < m; i++)
            sum += strlen(in.inputs[i].name) + strlen(in.inputs[i].unit);
        for (size_t i = 0; i < p; i++)
            sum += strlen(in.outputs[i].name) + strlen(in.outputs[i].unit);
        for (size_t i = 0; i < n; i++)
            sum += strlen(in.state_names[i]);
        (void)sum;
        fz_ss_free(&s);
    }
    pf_api.destroy(inst);
    return 0;
}
