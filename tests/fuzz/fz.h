/*
 * fz.h -- shared by the fuzz harnesses in tests/fuzz/ (see tests/fuzz/README).
 *
 * Every harness defines LLVMFuzzerTestOneInput (and may define LLVMFuzzerInitialize).
 * Built with clang -fsanitize=fuzzer,... (`make fuzz`) libFuzzer drives it; built with
 * the normal compiler it is linked with replay.c, which feeds it every file of the seed
 * and regression corpora (`make test`, `make asan`).
 *
 * The readers under test take a path, so the input is put in a memory file (memfd) and
 * handed over as /proc/self/fd/N: no disk traffic, nothing left behind.
 *
 * A harness of a reader plugin (fz_plant, fz_law) includes the plugin's source and drives
 * its descriptor as the host does: fz_create() makes an instance of the input, fz_ss_alloc()
 * the matrices its state-space call fills.
 */
#ifndef SAREC_FZ_H
#define SAREC_FZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "sarec_plugin.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* The input as a readable file: the path of a memory file holding exactly data[0..size). */
static inline const char *fz_path(const uint8_t *data, size_t size)
{
    static int fd = -1;
    static char path[64];
    if (fd < 0) {
        fd = memfd_create("sarec-fuzz", 0);
        if (fd < 0) {
            perror("memfd_create");
            abort();
        }
        snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    }
    if (ftruncate(fd, 0) != 0 || (size && pwrite(fd, data, size, 0) != (ssize_t)size)) {
        perror("fz_path: write");
        abort();
    }
    return path;
}

static char fz_tmp[64];

static inline void fz_tmp_remove(void) { unlink(fz_tmp); }

/* The input as a real file (for HDF5, which resolves the path and cannot open a memfd):
 * a file in /dev/shm (else /tmp) made once, rewritten for each input, removed at exit. */
static inline const char *fz_tmpfile(const uint8_t *data, size_t size)
{
    if (!fz_tmp[0]) {
        int fd;
        snprintf(fz_tmp, sizeof fz_tmp, "/dev/shm/sarec-fuzz-XXXXXX");
        if ((fd = mkstemp(fz_tmp)) < 0) {
            snprintf(fz_tmp, sizeof fz_tmp, "/tmp/sarec-fuzz-XXXXXX");
            fd = mkstemp(fz_tmp);
        }
        if (fd < 0) {
            perror("mkstemp");
            abort();
        }
        close(fd);
        atexit(fz_tmp_remove);
    }
    FILE *f = fopen(fz_tmp, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
        perror(fz_tmp);
        abort();
    }
    return fz_tmp;
}

/* Point SAREC_DATADIR at the data of the build the harness belongs to (B/share/sarec,
 * the harness being B/tests/fuzz/fz_NAME), unless it is set already. */
static inline void fz_datadir(void)
{
    char exe[4096], dir[4200];
    ssize_t n;
    if (getenv("SAREC_DATADIR") || (n = readlink("/proc/self/exe", exe, sizeof exe - 1)) <= 0)
        return;
    exe[n] = 0;
    char *s = strrchr(exe, '/');
    if (s)
        *s = 0;
    snprintf(dir, sizeof dir, "%s/../../share/sarec", exe);
    setenv("SAREC_DATADIR", dir, 0);
}

/* With FZ_VERBOSE set, print why an input was refused (to check that seeds are valid). */
static inline void fz_refused(const char *err)
{
    static int verbose = -1;
    if (verbose < 0)
        verbose = getenv("FZ_VERBOSE") != NULL;
    if (verbose)
        fprintf(stderr, "refused: %s\n", err);
}

static inline void fz_quiet(void *ctx, int level, const char *msg)
{
    (void)ctx, (void)level, (void)msg;
}

/* create() of a reader plugin (its descriptor's function) on the input into *inst, with a
 * host of this ABI whose log says nothing: 0, or -1 (the refusal goes to fz_refused). */
static inline int fz_create(int (*create)(const sarec_host *host, const char *config,
                                          void **inst, char *err, size_t errlen),
                            const uint8_t *data, size_t size, void **inst)
{
    static const sarec_host host = {sizeof(sarec_host), SAREC_ABI_MAJOR, SAREC_ABI_MINOR, NULL,
                                    fz_quiet};
    char err[512];
    *inst = NULL;
    if (create(&host, fz_path(data, size), inst, err, sizeof err) != 0) {
        fz_refused(err);
        return -1;
    }
    return 0;
}

/* The matrices of a state-space model with n states, m inputs and p outputs (one element
 * more each, so that none is empty). */
typedef struct fz_ss {
    double *A, *B, *C, *D;
} fz_ss;

/* Allocate them (zeroed): 1 when all four are there; free with fz_ss_free either way. */
static inline int fz_ss_alloc(fz_ss *s, size_t n, size_t m, size_t p)
{
    s->A = calloc(n * n + 1, sizeof *s->A);
    s->B = calloc(n * m + 1, sizeof *s->B);
    s->C = calloc(p * n + 1, sizeof *s->C);
    s->D = calloc(p * m + 1, sizeof *s->D);
    return s->A && s->B && s->C && s->D;
}

static inline void fz_ss_free(fz_ss *s)
{
    free(s->A);
    free(s->B);
    free(s->C);
    free(s->D);
}

#endif
