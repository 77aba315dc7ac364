/* tp_ctor.c -- a correct plant plugin whose constructor leaves a mark: it creates the file
 * $SAREC_TEST_CTOR_MARK when the object is loaded (t_data_is_data: a shared object named
 * as a .plant or .law must never be loaded, so the mark must not appear). */
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include "tp_common.h"

__attribute__((constructor)) static void mark(void)
{
    const char *p = getenv("SAREC_TEST_CTOR_MARK");
    int fd = p && *p ? open(p, O_WRONLY | O_CREAT | O_TRUNC, 0644) : -1;
    if (fd >= 0)
        close(fd);
}

static const sarec_plant_api API = {
    {SAREC_ABI_MAJOR, SAREC_ABI_MINOR, sizeof(sarec_plant_api), SAREC_KIND_PLANT, "tp_ctor",
     "1.0", "test plant with a constructor"},
    tp_create, tp_destroy, tp_info, tp_point, NULL};

SAREC_EXPORT const sarec_plugin_header *sarec_plugin_entry(void) { return &API.hdr; }
