/* test_loader.c -- the plugin loader accepts a good plugin and refuses each bad one with
 * a message naming the file and the cause. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "loader.h"
#include "plantset.h"
#include "util.h"
#include "testutil.h"

static char g_dir[256];

static void plugin_path(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/tests/plugins/%s.so", tu_build_dir(), name);
}

/* Load name expecting a refusal whose message contains both the path and want. */
static void expect_refusal(const char *path, int kind, const char *want)
{
    ldr_plugin p;
    char err[UTIL_ERRLEN] = "";
    assert_int_equal(ldr_open(&p, path, kind, err, sizeof err), -1);
    if (!strstr(err, path) || !strstr(err, want))
        fail_msg("message '%s' lacks '%s' or '%s'", err, path, want);
    assert_null(p.handle);
}

static void refuse_named(const char *name, int kind, const char *want)
{
    char path[512];
    plugin_path(path, sizeof path, name);
    expect_refusal(path, kind, want);
}

static void test_good(void **state)
{
    char path[512], err[UTIL_ERRLEN] = "";
    ldr_plugin a, b;
    plugin_path(path, sizeof path, "tp_good");
    assert_int_equal(ldr_open(&a, path, SAREC_KIND_PLANT, err, sizeof err), 0);
    assert_int_equal(ldr_open(&b, path, 0, err, sizeof err), 0);
    assert_string_equal(a.hdr->name, "tp_good");
    assert_int_equal(strlen(a.sha256), 64);
    const sarec_plant_api *api = (const sarec_plant_api *)a.hdr;
    void *i1, *i2;
    assert_int_equal(api->create(ldr_host(&a), "", &i1, err, sizeof err), SAREC_OK);
    assert_int_equal(api->create(ldr_host(&b), "", &i2, err, sizeof err), SAREC_OK);
    assert_ptr_not_equal(i1, i2);
    api->destroy(i1);
    api->destroy(i2);
    ldr_close(&b);
    ldr_close(&a);
}

static void test_other_major(void **state) { refuse_named("tp_major", SAREC_KIND_PLANT, "ABI 2.0"); }
static void test_newer_minor(void **state) { refuse_named("tp_minor", SAREC_KIND_PLANT, "newer than"); }
static void test_no_entry(void **state) { refuse_named("tp_noentry", SAREC_KIND_PLANT, "no entry symbol 'sarec_plugin_entry'"); }
static void test_wrong_kind(void **state) { refuse_named("tp_law", SAREC_KIND_PLANT, "wrong kind: it is a control law plugin, expected a plant set plugin"); }
static void test_null_function(void **state) { refuse_named("tp_nullfn", SAREC_KIND_PLANT, "function 'info' is missing"); }
static void test_small_size(void **state) { refuse_named("tp_small", SAREC_KIND_PLANT, "descriptor size"); }

/* Copy the good plugin and patch bytes of its ELF header. */
static void patched_copy(char *out, size_t len, const char *tag, long off, const unsigned char *bytes,
                         size_t n)
{
    char src[512];
    plugin_path(src, sizeof src, "tp_good");
    snprintf(out, len, "%s/%s.so", g_dir, tag);
    FILE *in = fopen(src, "rb"), *o = fopen(out, "wb");
    assert_non_null(in);
    assert_non_null(o);
    char buf[8192];
    size_t k;
    while ((k = fread(buf, 1, sizeof buf, in)) > 0)
        assert_int_equal(fwrite(buf, 1, k, o), k);
    fclose(in);
    assert_int_equal(fseek(o, off, SEEK_SET), 0);
    assert_int_equal(fwrite(bytes, 1, n, o), n);
    fclose(o);
}

static void test_other_architecture(void **state)
{
    char path[512];
    const unsigned char aarch64[2] = {183, 0}; /* e_machine = EM_AARCH64, little endian */
    patched_copy(path, sizeof path, "arm64", 18, aarch64, 2);
    expect_refusal(path, SAREC_KIND_PLANT, "another architecture (aarch64");
    const unsigned char riscv[2] = {243, 0};
    patched_copy(path, sizeof path, "riscv", 18, riscv, 2);
    expect_refusal(path, SAREC_KIND_PLANT, "another architecture (riscv");
}

static void test_other_class(void **state)
{
    char path[512];
    const unsigned char c32[1] = {1}; /* EI_CLASS = ELFCLASS32 */
    patched_copy(path, sizeof path, "elf32", 4, c32, 1);
    expect_refusal(path, SAREC_KIND_PLANT, "32-bit");
}

static void test_not_shared_object(void **state)
{
    char path[512];
    snprintf(path, sizeof path, "%s/text.so", g_dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("this is not a shared object\n", f);
    fclose(f);
    expect_refusal(path, SAREC_KIND_PLANT, "not a shared object (no ELF header)");
    /* a relocatable object file is ELF but not a shared object */
    tu_build_path(path, sizeof path, "obj/app/engine/util.o");
    expect_refusal(path, SAREC_KIND_PLANT, "not a shared object (ELF type relocatable object)");
    snprintf(path, sizeof path, "%s/missing.so", g_dir);
    expect_refusal(path, SAREC_KIND_PLANT, "cannot open");
}

static void test_create_failed(void **state)
{
    char path[512], err[UTIL_ERRLEN] = "";
    ps_set s;
    plugin_path(path, sizeof path, "tp_createfail");
    assert_int_equal(ps_open(&s, path, "", err, sizeof err), -1);
    if (!strstr(err, path) || !strstr(err, "create failed: licence file tp.lic not found"))
        fail_msg("message '%s'", err);
}

static int setup(void **state)
{
    return tu_tmpdir_make(g_dir, sizeof g_dir, "loader");
}

static int teardown(void **state)
{
    return tu_tmpdir_remove(g_dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_good),
        cmocka_unit_test(test_other_major),
        cmocka_unit_test(test_newer_minor),
        cmocka_unit_test(test_no_entry),
        cmocka_unit_test(test_wrong_kind),
        cmocka_unit_test(test_null_function),
        cmocka_unit_test(test_small_size),
        cmocka_unit_test(test_other_architecture),
        cmocka_unit_test(test_other_class),
        cmocka_unit_test(test_not_shared_object),
        cmocka_unit_test(test_create_failed),
    };
    return cmocka_run_group_tests_name("loader", tests, setup, teardown);
}
