/* fz_plant.c -- fuzz the `.plant` reader: the plantfile plugin's create() on the input,
 * then info() and point() at every grid point, as the host does (plantset.c). */
#include "fz.h"

#include "../../plugins/plantfile/plantfile.c"
#include "../../plugins/mpk/mpk.c" /* compiled into the plugin (PLUGIN_SRC_plantfile) */

static void fz_log(void *ctx, int level, const char *msg) { (void)ctx, (void)level, (void)msg; }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const sarec_host host = {sizeof(sarec_host), SAREC_ABI_MAJOR, SAREC_ABI_MINOR, NULL,
                                    fz_log};
    char err[512];
    void *inst = NULL;
    sarec_plant_info in;
    if (pf_api.create(&host, fz_path(data, size), &inst, err, sizeof err) != 0) {
        fz_refused(err);
        return 0;
    }
    memset(&in, 0, sizeof in);
    if (pf_api.info(inst, &in, err, sizeof err) == 0) {
        size_t n = in.n_states, m = in.n_inputs, p = in.n_outputs;
        double *A = calloc(n * n + 1, sizeof *A), *B = calloc(n * m + 1, sizeof *B);
        double *C = calloc(p * n + 1, sizeof *C), *D = calloc(p * m + 1, sizeof *D);
        for (uint32_t im = 0; A && B && C && D && im < in.n_mach; im++)
            for (uint32_t iq = 0; iq < in.n_q; iq++)
                pf_api.point(inst, im, iq, A, B, C, D, err, sizeof err);
        /* touch every string and channel the host reads */
        size_t sum = strlen(in.name) + strlen(in.standard);
        for (size_t i = 0; i < m; i++)
            sum += strlen(in.inputs[i].name) + strlen(in.inputs[i].unit);
        for (size_t i = 0; i < p; i++)
            sum += strlen(in.outputs[i].name) + strlen(in.outputs[i].unit);
        for (size_t i = 0; i < n; i++)
            sum += strlen(in.state_names[i]);
        (void)sum;
        free(A);
        free(B);
        free(C);
        free(D);
    }
    pf_api.destroy(inst);
    return 0;
}
