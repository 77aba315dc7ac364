/* fz_law.c -- fuzz the `.law` reader: the lawfile plugin's create() on the input, then
 * info() and ss(), as the host does (app/engine/law.c). */
#include "fz.h"

#include "../../plugins/lawfile/lawfile.c"
#include "../../plugins/mpk/mpk.c" /* compiled into the plugin (PLUGIN_SRC_lawfile) */

static void fz_log(void *ctx, int level, const char *msg) { (void)ctx, (void)level, (void)msg; }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const sarec_host host = {sizeof(sarec_host), SAREC_ABI_MAJOR, SAREC_ABI_MINOR, NULL,
                                    fz_log};
    char err[512];
    void *inst = NULL;
    sarec_law_info in;
    if (lf_api.create(&host, fz_path(data, size), &inst, err, sizeof err) != 0) {
        fz_refused(err);
        return 0;
    }
    memset(&in, 0, sizeof in);
    if (lf_api.info(inst, &in, err, sizeof err) == 0) {
        size_t n = in.n_states, ny = in.n_sensors, nu = in.n_controls;
        double *A = calloc(n * n + 1, sizeof *A), *B = calloc(n * ny + 1, sizeof *B);
        double *C = calloc(nu * n + 1, sizeof *C), *D = calloc(nu * ny + 1, sizeof *D);
        if (A && B && C && D)
            lf_api.ss(inst, A, B, C, D, err, sizeof err);
        size_t sum = strlen(in.name) + strlen(in.designer) + strlen(in.function);
        for (size_t i = 0; i < ny; i++)
            sum += strlen(in.sensors[i].name) + strlen(in.sensors[i].unit);
        for (size_t i = 0; i < nu; i++)
            sum += strlen(in.controls[i].name) + strlen(in.controls[i].unit);
        for (size_t i = 0; in.state_names && i < n; i++)
            sum += strlen(in.state_names[i]);
        (void)sum;
        free(A);
        free(B);
        free(C);
        free(D);
    }
    lf_api.destroy(inst);
    return 0;
}
