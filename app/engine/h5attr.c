/* h5attr.c -- scalar attributes of HDF5 files, read defensively (see h5attr.h). */
#include "h5attr.h"

#include <stdio.h>
#include <stdlib.h>

/* Attempts at reading a piece of metadata whose checksum fails, as a SWMR reader (HDF5's
 * default is 100, waiting longer each time: minutes on a damaged file).  A writer's
 * flush is over in milliseconds; sarec's flushes are a second apart. */
enum { SWMR_READ_ATTEMPTS = 8 };

hid_t h5a_open_read(const char *path)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT), fapl;
    if (f >= 0)
        return f;
    /* HDF5 refuses a plain open of a file whose SWMR-write mark is set */
    fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl >= 0 && H5Pset_metadata_read_attempts(fapl, SWMR_READ_ATTEMPTS) >= 0)
        f = H5Fopen(path, H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl);
    h5a_drop(fapl);
    return f;
}

void h5a_drop(hid_t id)
{
    if (id >= 0)
        H5Idec_ref(id);
}

/* The attribute, its type and its space, if it exists and is a scalar; -1 otherwise. */
static int open_scalar(hid_t file, const char *obj, const char *attr, hid_t *a, hid_t *t)
{
    *a = *t = -1;
    if (H5Aexists_by_name(file, obj, attr, H5P_DEFAULT) <= 0)
        return -1;
    *a = H5Aopen_by_name(file, obj, attr, H5P_DEFAULT, H5P_DEFAULT);
    *t = *a >= 0 ? H5Aget_type(*a) : -1;
    hid_t sp = *a >= 0 ? H5Aget_space(*a) : -1;
    int ok = *t >= 0 && sp >= 0 && H5Sget_simple_extent_npoints(sp) == 1;
    h5a_drop(sp);
    if (ok)
        return 0;
    h5a_drop(*t);
    h5a_drop(*a);
    *a = *t = -1;
    return -1;
}

int h5a_str(hid_t file, const char *obj, const char *attr, char *buf, size_t len)
{
    hid_t a, t;
    int rc = -1;
    buf[0] = 0;
    if (open_scalar(file, obj, attr, &a, &t))
        return -1;
    if (H5Tget_class(t) == H5T_STRING) {
        hid_t mt = H5Tcopy(H5T_C_S1);
        if (H5Tis_variable_str(t) > 0) {
            char *s = NULL;
            H5Tset_size(mt, H5T_VARIABLE);
            H5Tset_cset(mt, H5Tget_cset(t));
            if (H5Aread(a, mt, &s) >= 0 && s) {
                snprintf(buf, len, "%s", s);
                rc = 0;
            }
            if (s)
                H5free_memory(s);
        } else {
            size_t sz = H5Tget_size(t);
            char *tmp = calloc(1, sz + 1);
            H5Tset_size(mt, sz);
            if (tmp && H5Aread(a, mt, tmp) >= 0) {
                snprintf(buf, len, "%s", tmp);
                rc = 0;
            }
            free(tmp);
        }
        h5a_drop(mt);
    }
    h5a_drop(t);
    h5a_drop(a);
    return rc;
}

int h5a_num(hid_t file, const char *obj, const char *attr, double *v)
{
    hid_t a, t;
    int rc = -1;
    if (open_scalar(file, obj, attr, &a, &t))
        return -1;
    if (H5Tget_class(t) == H5T_FLOAT || H5Tget_class(t) == H5T_INTEGER)
        rc = H5Aread(a, H5T_NATIVE_DOUBLE, v) >= 0 ? 0 : -1;
    h5a_drop(t);
    h5a_drop(a);
    return rc;
}
