/* testutil.h -- comparisons of computed numbers for the cmocka unit tests.
 *
 * assert_close(a, b, rtol, floor): |a - b| <= max(rtol * max(|a|, |b|), floor).
 *   The bound scales with the values compared, so it means the same at any magnitude and
 *   whichever BLAS/LAPACK kernel (OPENBLAS_CORETYPE) did the sums; floor is a small
 *   absolute bound for values that should be (near) zero, where a relative difference
 *   means nothing -- give it at the scale of the quantity (e.g. rtol x the signal's
 *   amplitude), not as a way to loosen the relative bound.
 * assert_close_s(a, b, rtol, scale): |a - b| <= rtol * scale, for a difference whose
 *   natural size is some other quantity (a signal's amplitude, a matrix's norm).
 * assert_cclose(a, b, rtol, floor): the same for complex numbers (|a - b| of the modulus).
 * assert_close_n(n, a, b, rtol, floor): arrays, scaled by the largest |a[i]|, |b[i]|.
 * On failure each prints both values, the difference and the bound, with the expressions.
 * With SAREC_TOL_REPORT set each prints "TOL file:line ratio" (difference / bound) on
 * stderr, to see the margin a figure leaves on this machine's BLAS kernel.
 *
 * The build the tests run against (`make test` passes SAREC_BUILD):
 * tu_build_dir(): $SAREC_BUILD, else "build".
 * tu_build_path(buf, len, rel): buf = that folder/rel; returns buf.
 * tu_use_build(): SAREC_DATADIR and SAREC_PLUGINDIR (where not set already) to its
 *   share/sarec and lib/sarec/plugins, for util_data_dir() and util_plugin_dir().
 *
 * A temporary folder for a group of tests (made by its setup, removed by its teardown):
 * tu_tmpdir_make(dir, len, tag): dir = a new /tmp/sarec-test-TAG-XXXXXX; 0, or -1.
 * tu_tmpdir_remove(dir): remove it and everything in it; 0, or -1.
 * tu_path_in(dir, name): "dir/name" in one of four static buffers (four paths at once).
 */
#ifndef SAREC_TESTUTIL_H
#define SAREC_TESTUTIL_H

#include <complex.h>
#include <ftw.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

/* SAREC_TOL_REPORT=1 in the environment: every comparison prints its difference as a
 * fraction of its bound (file:line ratio), to see how much margin each figure leaves. */
static inline void tu_report(const char *file, int line, double d, double bound)
{
    static int on = -1;
    if (on < 0)
        on = getenv("SAREC_TOL_REPORT") != NULL;
    if (on)
        fprintf(stderr, "TOL %s:%d %.3g\n", file, line, bound > 0 ? d / bound : (d > 0 ? INFINITY : 0));
}

static inline void tu_fail_close(const char *ea, const char *eb, double a, double b, double d,
                                 double bound, const char *file, int line)
{
    print_error("%s = %.17g\n%s = %.17g\n|difference| %.3g > bound %.3g\n", ea, a, eb, b, d,
                bound);
    _fail(file, line);
}

static inline void tu_assert_close(double a, double b, double rtol, double floor, const char *ea,
                                   const char *eb, const char *file, int line)
{
    double d = fabs(a - b), bound = fmax(rtol * fmax(fabs(a), fabs(b)), floor);
    tu_report(file, line, d, bound);
    if (!(d <= bound)) /* a NaN fails too */
        tu_fail_close(ea, eb, a, b, d, bound, file, line);
}

static inline void tu_assert_close_s(double a, double b, double rtol, double scale,
                                     const char *ea, const char *eb, const char *file, int line)
{
    double d = fabs(a - b), bound = rtol * fabs(scale);
    tu_report(file, line, d, bound);
    if (!(d <= bound))
        tu_fail_close(ea, eb, a, b, d, bound, file, line);
}

static inline void tu_assert_cclose(double complex a, double complex b, double rtol,
                                    double floor, const char *ea, const char *eb,
                                    const char *file, int line)
{
    double d = cabs(a - b), bound = fmax(rtol * fmax(cabs(a), cabs(b)), floor);
    tu_report(file, line, d, bound);
    if (!(d <= bound)) {
        print_error("%s = %.17g%+.17gi\n%s = %.17g%+.17gi\n|difference| %.3g > bound %.3g\n", ea,
                    creal(a), cimag(a), eb, creal(b), cimag(b), d, bound);
        _fail(file, line);
    }
}

static inline void tu_assert_close_n(size_t n, const double *a, const double *b, double rtol,
                                     double floor, const char *ea, const char *eb,
                                     const char *file, int line)
{
    double s = 0, d = 0;
    size_t worst = 0;
    for (size_t i = 0; i < n; i++) {
        s = fmax(s, fmax(fabs(a[i]), fabs(b[i])));
        double di = fabs(a[i] - b[i]);
        if (isnan(di) || di > d) {
            d = di;
            worst = i;
            if (isnan(di))
                break; /* a NaN fails, at its index */
        }
    }
    double bound = fmax(rtol * s, floor);
    tu_report(file, line, d, bound);
    if (n && !(d <= bound)) {
        print_error("at [%zu] of %zu:\n", worst, n);
        tu_fail_close(ea, eb, a[worst], b[worst], d, bound, file, line);
    }
}

#define assert_close(a, b, rtol, floor) \
    tu_assert_close((a), (b), (rtol), (floor), #a, #b, __FILE__, __LINE__)
#define assert_close_s(a, b, rtol, scale) \
    tu_assert_close_s((a), (b), (rtol), (scale), #a, #b, __FILE__, __LINE__)
#define assert_cclose(a, b, rtol, floor) \
    tu_assert_cclose((a), (b), (rtol), (floor), #a, #b, __FILE__, __LINE__)
#define assert_close_n(n, a, b, rtol, floor) \
    tu_assert_close_n((n), (a), (b), (rtol), (floor), #a, #b, __FILE__, __LINE__)

/* The build folder holding bin/, lib/sarec/plugins, share/sarec and tests/plugins. */
static inline const char *tu_build_dir(void)
{
    const char *b = getenv("SAREC_BUILD");
    return b && *b ? b : "build";
}

/* buf = the build folder, a slash and rel; returns buf. */
static inline char *tu_build_path(char *buf, size_t len, const char *rel)
{
    snprintf(buf, len, "%s/%s", tu_build_dir(), rel);
    return buf;
}

/* Point util_data_dir() and util_plugin_dir() at the build's share/sarec and
 * lib/sarec/plugins, unless SAREC_DATADIR / SAREC_PLUGINDIR say otherwise already.  Call
 * it before anything asks for either folder: each is read once. */
static inline void tu_use_build(void)
{
    char buf[1024];
    setenv("SAREC_PLUGINDIR", tu_build_path(buf, sizeof buf, "lib/sarec/plugins"), 0);
    setenv("SAREC_DATADIR", tu_build_path(buf, sizeof buf, "share/sarec"), 0);
}

static inline int tu_tmpdir_make(char *dir, size_t len, const char *tag)
{
    snprintf(dir, len, "/tmp/sarec-test-%s-XXXXXX", tag);
    if (!mkdtemp(dir)) {
        perror(dir);
        return -1;
    }
    return 0;
}

static inline int tu_remove_one(const char *path, const struct stat *st, int flag,
                                struct FTW *ftw)
{
    (void)st, (void)flag, (void)ftw;
    return remove(path);
}

static inline int tu_tmpdir_remove(const char *dir)
{
    return nftw(dir, tu_remove_one, 16, FTW_DEPTH | FTW_PHYS) == 0 ? 0 : -1;
}

static inline const char *tu_path_in(const char *dir, const char *name)
{
    static char buf[4][512];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

#endif
