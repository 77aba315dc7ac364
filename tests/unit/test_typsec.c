/*
 * test_typsec.c -- the example plant plugin models/typsec, loaded as the host loads it
 * (dlopen of $SAREC_BUILD/lib/sarec/plugins/typsec.so), checked against results
 * computed here independently: the Hodges & Pierce flutter speed, the in-vacuo modes of
 * the 2-DOF structure, and thin-airfoil static flap and gust loads.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dlfcn.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sarec_plugin.h"
#include "testutil.h"
#include "stdchan.h"

enum { NX = 6, NU = 5, NY = 5 };
enum { IN_POS, IN_RAT, IN_ACC, IN_WG, IN_WGDOT };            /* input columns */
enum { OUT_LEZ, OUT_EAZ, OUT_TEZ, OUT_LIFT, OUT_MOM };       /* output rows */

static const double PI = 3.14159265358979323846;

/* The Hodges & Pierce section (also the plugin's defaults). */
static const double HP_A = -0.2, HP_E = -0.1, HP_MU = 20.0, HP_R2 = 0.24, HP_SIGMA = 0.4;

typedef struct fixture {
    void *dl;
    const sarec_plant_api *api;
} fixture;

typedef struct plant {
    double A[NX * NX], B[NX * NU], C[NY * NX], D[NY * NU];
} plant;

static int group_setup(void **state)
{
    char path[1024];
    tu_build_path(path, sizeof path, "lib/sarec/plugins/typsec.so");
    fixture *f = calloc(1, sizeof *f);
    if (!f)
        return -1;
    f->dl = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!f->dl) {
        fprintf(stderr, "cannot load %s: %s\n", path, dlerror());
        free(f);
        return -1;
    }
    sarec_plugin_entry_fn entry;
    void *sym = dlsym(f->dl, SAREC_PLUGIN_ENTRY_NAME);
    memcpy(&entry, &sym, sizeof entry);  /* object -> function pointer, as POSIX allows */
    if (!entry) {
        dlclose(f->dl);
        free(f);
        return -1;
    }
    f->api = (const sarec_plant_api *)entry();
    *state = f;
    return 0;
}

static int group_teardown(void **state)
{
    fixture *f = *state;
    if (f) {
        dlclose(f->dl);
        free(f);
    }
    return 0;
}

static void *make(const fixture *f, const char *config)
{
    void *inst = NULL;
    char err[256] = "";
    int rc = f->api->create(NULL, config, &inst, err, sizeof err);
    if (rc != SAREC_OK)
        fprintf(stderr, "create(\"%s\"): %s\n", config, err);
    assert_int_equal(rc, SAREC_OK);
    assert_non_null(inst);
    return inst;
}

static void at(const fixture *f, void *inst, double mach, double q, plant *p)
{
    char err[256] = "";
    int rc = f->api->at(inst, mach, q, p->A, p->B, p->C, p->D, err, sizeof err);
    if (rc != SAREC_OK)
        fprintf(stderr, "at(%g, %g): %s\n", mach, q, err);
    assert_int_equal(rc, SAREC_OK);
}

/* Eigenvalues of A (copied: dgeev overwrites its input). */
static void eig(const double *A, double *wr, double *wi)
{
    double a[NX * NX];
    memcpy(a, A, sizeof a);
    assert_int_equal(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', NX, a, NX, wr, wi, NULL, NX,
                                   NULL, NX), 0);
}

/* Largest real part among the oscillatory (structural) modes; *freq gets its |Im|. */
static double max_structural_re(const plant *p, double scale, double *freq)
{
    double wr[NX], wi[NX], best = -HUGE_VAL;
    eig(p->A, wr, wi);
    for (int i = 0; i < NX; i++)
        if (fabs(wi[i]) > 1e-8 * scale && wr[i] > best) {
            best = wr[i];
            if (freq)
                *freq = fabs(wi[i]);
        }
    return best;
}

/* Largest real part of all eigenvalues (flutter and divergence alike). */
static double max_re(const plant *p)
{
    double wr[NX], wi[NX], best = -HUGE_VAL;
    eig(p->A, wr, wi);
    for (int i = 0; i < NX; i++)
        best = fmax(best, wr[i]);
    return best;
}

/* ---------------------------------------------------------------------- tests */

static void test_header(void **state)
{
    const fixture *f = *state;
    const sarec_plugin_header *h = &f->api->hdr;
    assert_int_equal(h->abi_major, SAREC_ABI_MAJOR);
    assert_int_equal(h->abi_minor, SAREC_ABI_MINOR);
    assert_int_equal(h->size, sizeof(sarec_plant_api));
    assert_int_equal(h->kind, SAREC_KIND_PLANT);
    assert_string_equal(h->name, "typsec");
    assert_non_null(h->version);
    assert_non_null(h->description);
    assert_non_null(f->api->create);
    assert_non_null(f->api->destroy);
    assert_non_null(f->api->info);
    assert_non_null(f->api->point);
    assert_non_null(f->api->at);
}

/* Hodges & Pierce at fixed density (so mu = 20 exactly), incompressible, undamped:
 * U_F / (b w_theta) = 2.17 with Jones' C(k) (2.18 with the exact C(k)). */
static void test_hp_flutter(void **state)
{
    const fixture *f = *state;
    const double b = 1.0, ftheta = 20.0, asound = 1000.0, rho = 0.002;
    const double bw = b * 2.0 * PI * ftheta;
    void *inst = make(f, "pg=0,zeta=0,b=1,ftheta=20,asound=1000,rho_ref=0.002");
    plant p;
    /* Bracket the first crossing on a coarse sweep of V = U / (b w_theta). */
    double lo = 0.0, hi = 0.0;
    for (double V = 1.0; V <= 3.0 + 1e-9; V += 0.05) {
        double U = V * bw;
        at(f, inst, U / asound, 0.5 * rho * U * U, &p);
        if (max_structural_re(&p, bw, NULL) > 0.0) {
            hi = V;
            break;
        }
        lo = V;
    }
    assert_true(hi > 0.0);
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi), U = mid * bw;
        at(f, inst, U / asound, 0.5 * rho * U * U, &p);
        if (max_structural_re(&p, bw, NULL) > 0.0)
            hi = mid;
        else
            lo = mid;
    }
    double VF = 0.5 * (lo + hi), wf = 0.0, U = VF * bw;
    at(f, inst, U / asound, 0.5 * rho * U * U, &p);
    max_structural_re(&p, bw, &wf);
    printf("    H&P flutter: U/(b w_theta) = %.4f, w/w_theta = %.4f, k = %.4f\n", VF,
           wf / (2.0 * PI * ftheta), wf * b / U);
    assert_true(fabs(VF / 2.17 - 1.0) < 0.01);
    /* The flutter frequency from a k-method solution with the same C(k): 0.644 w_theta. */
    assert_true(fabs(wf / (2.0 * PI * ftheta) / 0.644 - 1.0) < 0.01);
    f->api->destroy(inst);
}

/* q = 0: the structure in vacuo.  Its frequencies from K v = w^2 M v (per unit m b^2,
 * coordinates h/b and theta), solved here with LAPACK; the lags at -b_i U / b. */
static void test_q0_in_vacuo(void **state)
{
    const fixture *f = *state;
    const double b = 0.75, ftheta = 12.0, asound = 1100.0, mach = 0.5;
    const double wt = 2.0 * PI * ftheta, xt = HP_E - HP_A;
    void *inst = make(f, "b=0.75,ftheta=12,zeta=0");
    plant p;
    at(f, inst, mach, 0.0, &p);

    double K[4] = {HP_SIGMA * HP_SIGMA * wt * wt, 0.0, 0.0, HP_R2 * wt * wt};
    double M[4] = {1.0, xt, xt, HP_R2}, lam[2];
    assert_int_equal(LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'N', 'U', 2, K, 2, M, 2, lam), 0);

    double wr[NX], wi[NX], osc[2] = {0, 0}, real[2] = {0, 0};
    int no = 0, nr = 0;
    eig(p.A, wr, wi);
    for (int i = 0; i < NX; i++) {
        if (wi[i] > 1e-8 * wt && no < 2) {
            osc[no++] = wi[i];
            /* undamped: Re 0 to LAPACK's rounding, a few ulps of |A| ~ wt^2, which is
             * ~1e-13 of wt in Re; 1e-9 of wt leaves margin */
            assert_close_s(wr[i], 0.0, 1e-9, wt);
        } else if (wi[i] == 0.0 && nr < 2) {
            real[nr++] = wr[i];
        }
    }
    assert_int_equal(no, 2);
    assert_int_equal(nr, 2);
    if (osc[0] > osc[1]) {
        double t = osc[0];
        osc[0] = osc[1];
        osc[1] = t;
    }
    if (real[0] < real[1]) {
        double t = real[0];
        real[0] = real[1];
        real[1] = t;
    }
    printf("    in vacuo: %.4f Hz and %.4f Hz (uncoupled %.1f and %.1f)\n", osc[0] / (2 * PI),
           osc[1] / (2 * PI), HP_SIGMA * ftheta, ftheta);
    /* dgeev of the plugin's A against dsygv of K, M here: two LAPACK routines, ~1e-14
     * relative apart on any kernel; 1e-10 leaves margin.  The lag roots are decoupled
     * (a diagonal block): a few ulps. */
    assert_close(osc[0], sqrt(lam[0]), 1e-10, 0);
    assert_close(osc[1], sqrt(lam[1]), 1e-10, 0);
    double U = mach * asound;
    assert_close(real[0], -0.0455 * U / b, 1e-12, 0);
    assert_close(real[1], -0.3 * U / b, 1e-12, 0);
    /* No air: the inputs move nothing, the loads are zero. */
    for (int j = 0; j < NX * NU; j++)
        if (j / NU < 4)
            assert_true(p.B[j] == 0.0);
    for (int j = 0; j < NY * NU; j++)
        assert_true(p.D[j] == 0.0);
    for (int j = OUT_LIFT * NX; j < NY * NX; j++)
        assert_true(p.C[j] == 0.0);
    f->api->destroy(inst);

    /* With structural damping every mode decays. */
    inst = make(f, "zeta=0.02");
    at(f, inst, mach, 0.0, &p);
    assert_true(max_re(&p) < 0.0);
    f->api->destroy(inst);
}

/* Static (DC) response to the flap and to a steady gust against thin-airfoil theory:
 * lift slope 2 pi, flap lift 2 (pi - th_h + sin th_h), flap moment about the quarter
 * chord -sin th_h (1 - cos th_h) / 2 per unit deflection, hinge at x_h/chord =
 * (1 - cos th_h)/2, balanced by the pitch spring; Prandtl-Glauert on the lift. */
static void test_static_flap_and_gust(void **state)
{
    const fixture *f = *state;
    const double mach = 0.5, q = 40.0, asound = 1100.0, b = 1.0, ftheta = 20.0;
    const double rho_ref = 0.0023769, span = 2.5, hinge = 0.8;  /* hinge at 80 % chord */
    void *inst = make(f, "span=2.5");
    plant p;
    at(f, inst, mach, q, &p);

    /* G = D - C A^-1 B. */
    double A[NX * NX], X[NX * NU], G[NY * NU], Gs[NY * NU];
    lapack_int ipiv[NX];
    memcpy(A, p.A, sizeof A);
    memcpy(X, p.B, sizeof X);
    assert_int_equal(LAPACKE_dgesv(LAPACK_ROW_MAJOR, NX, NU, A, NX, ipiv, X, NU), 0);
    for (int i = 0; i < NY; i++)
        for (int j = 0; j < NU; j++) {
            double s = p.D[i * NU + j], sa = fabs(s);
            for (int k = 0; k < NX; k++) {
                s -= p.C[i * NX + k] * X[k * NU + j];
                sa += fabs(p.C[i * NX + k] * X[k * NU + j]);
            }
            G[i * NU + j] = s;
            Gs[i * NU + j] = sa; /* the size of the terms that cancel */
        }

    double U = mach * asound, P = 1.0 / sqrt(1.0 - mach * mach);
    double thh = acos(1.0 - 2.0 * hinge);
    double clb = 2.0 * (PI - thh + sin(thh)), cmb = -0.5 * sin(thh) * (1.0 - cos(thh));
    double m = HP_MU * PI * rho_ref * b * b, wt = 2.0 * PI * ftheta;
    double kt = m * b * b * HP_R2 * wt * wt, arm = b * (HP_A + 0.5), qc = q * 2.0 * b;
    double kd = kt - arm * P * qc * 2.0 * PI;             /* spring less aero stiffness */
    double thb = (arm * P * qc * clb + q * 4.0 * b * b * cmb) / kd;   /* rad per rad */
    double Lb = P * qc * (2.0 * PI * thb + clb);                      /* lbf/ft per rad */
    double thw = arm * P * qc * 2.0 * PI / U / kd;                    /* rad per ft/s */
    double Lw = P * qc * 2.0 * PI * (thw + 1.0 / U);
    double deg = PI / 180.0;
    printf("    static: flap effectiveness %.4f; lift %.3f lbf/deg flap, %.3f lbf per ft/s "
           "gust\n", clb / (2.0 * PI), G[OUT_LIFT * NU + IN_POS], G[OUT_LIFT * NU + IN_WG]);
    assert_true(fabs(clb / (2.0 * PI) - 0.5498) < 1e-4);
    /* G from an LU solve (LAPACK) against the closed form: rounding times cond(A), ~1e-13
     * relative on any kernel; 1e-9 leaves margin */
    assert_close(G[OUT_LIFT * NU + IN_POS], span * Lb * deg, 1e-9, 0);
    assert_close(G[OUT_MOM * NU + IN_POS], span * kt * thb * deg, 1e-9, 0);
    assert_close(G[OUT_LIFT * NU + IN_WG], span * Lw, 1e-9, 0);
    assert_close(G[OUT_MOM * NU + IN_WG], span * kt * thw, 1e-9, 0);
    /* a steady state does not accelerate: D and C A^-1 B cancel, to the rounding of the
     * terms that cancel (1e-12 of their size) */
    for (int i = OUT_LEZ; i <= OUT_TEZ; i++)
        for (int j = 0; j < NU; j++)
            assert_close_s(G[i * NU + j], 0.0, 1e-12, Gs[i * NU + j]);
    /* But the accelerometers feel the flap and gust accelerations directly. */
    for (int i = OUT_LEZ; i <= OUT_TEZ; i++) {
        assert_true(p.D[i * NU + IN_ACC] != 0.0);
        assert_true(p.D[i * NU + IN_WGDOT] != 0.0);
    }
    f->api->destroy(inst);
}

/* Two instances with different options coexist and do not disturb each other. */
static void test_two_instances(void **state)
{
    const fixture *f = *state;
    void *i1 = make(f, "");
    plant p1, p1again, p2;
    at(f, i1, 0.6, 50.0, &p1);
    void *i2 = make(f, "mu=40,c=0.5,zeta=0.02");
    at(f, i2, 0.6, 50.0, &p2);
    at(f, i1, 0.6, 50.0, &p1again);
    assert_memory_equal(&p1, &p1again, sizeof p1);
    double diff = 0.0;
    for (int j = 0; j < NX * NX; j++)
        diff = fmax(diff, fabs(p1.A[j] - p2.A[j]));
    assert_true(diff > 1e-3);
    assert_true(memcmp(p1.D, p2.D, sizeof p1.D) != 0);
    sarec_plant_info n1, n2;
    char err[256];
    assert_int_equal(f->api->info(i1, &n1, err, sizeof err), SAREC_OK);
    assert_int_equal(f->api->info(i2, &n2, err, sizeof err), SAREC_OK);
    assert_string_not_equal(n1.configuration, n2.configuration);
    f->api->destroy(i2);
    at(f, i1, 0.6, 50.0, &p1again);
    assert_memory_equal(&p1, &p1again, sizeof p1);
    f->api->destroy(i1);
}

/* Bad option strings are refused with a one-line message naming the problem. */
static void test_bad_options(void **state)
{
    const fixture *f = *state;
    static const struct {
        const char *config, *needle;
    } bad[] = {
        {"foo=1", "unknown option 'foo'"},
        {"mu=abc", "option 'mu'"},
        {"mu=-1", "option 'mu'"},
        {"a=1", "option 'a'"},
        {"zeta=", "option 'zeta'"},
        {"pg=2", "option 'pg'"},
        {"mu", "bad option 'mu'"},
        {"=3", "bad option"},
        {"r2=0.005", "r2"},
        {"mach=0.5:1.2:4", "option 'mach'"},
        {"mach=0.3:0.8", "option 'mach'"},
        {"q=0:100:1", "option 'q'"},
        {"q=10/5", "option 'q'"},
        {"q=-5/10", "option 'q'"},
        {"mach=0.3/x", "option 'mach'"},
        {"mu=20,b=2ft", "option 'b'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        void *inst = (void *)&inst;
        char err[256] = "";
        int rc = f->api->create(NULL, bad[i].config, &inst, err, sizeof err);
        if (rc != SAREC_EINVAL || !strstr(err, bad[i].needle))
            fprintf(stderr, "config \"%s\": rc %d, message \"%s\"\n", bad[i].config, rc, err);
        assert_int_equal(rc, SAREC_EINVAL);
        assert_null(inst);
        assert_non_null(strstr(err, bad[i].needle));
        assert_true(strncmp(err, "typsec: ", 8) == 0);
        assert_true(err[strlen(err) - 1] != '.');
    }
    /* A good string with spaces and a trailing comma; the old pg=0 case goes past M 1. */
    void *inst = make(f, " mu = 20 , pg=0 ,");
    plant p;
    char err[256] = "";
    f->api->destroy(inst);
    inst = make(f, "mu=20,pg=0");
    at(f, inst, 1.2, 100.0, &p);
    f->api->destroy(inst);
    inst = make(f, "");
    assert_int_equal(f->api->at(inst, 1.2, 100.0, p.A, p.B, p.C, p.D, err, sizeof err),
                     SAREC_ERANGE);
    assert_non_null(strstr(err, "mach 1.2"));
    assert_int_equal(f->api->at(inst, 0.5, -1.0, p.A, p.B, p.C, p.D, err, sizeof err),
                     SAREC_ERANGE);
    assert_int_equal(f->api->at(inst, 0.0, 10.0, p.A, p.B, p.C, p.D, err, sizeof err),
                     SAREC_ERANGE);
    f->api->destroy(inst);
}

/* info(): channels as declared in typsec.std; the grid strictly increasing; point() is
 * at() at the grid values, bit for bit. */
static void test_info_and_grid(void **state)
{
    const fixture *f = *state;
    static const char *const cfgs[] = {"", "mach=0.2/0.45/0.9,q=0:100:11"};
    static const char *const in_names[NU] = {"FLAPPOS", "FLAPRAT", "FLAPACC", "WG", "WGDOT"};
    static const char *const out_names[NY] = {"TSLEZ", "TSEAZ", "TSTEZ", "TSLIFT", "TSMOM"};
    for (size_t c = 0; c < 2; c++) {
        void *inst = make(f, cfgs[c]);
        sarec_plant_info in;
        char err[256];
        assert_int_equal(f->api->info(inst, &in, err, sizeof err), SAREC_OK);
        assert_string_equal(in.standard, "typsec");
        assert_int_equal(in.n_states, NX);
        assert_int_equal(in.n_inputs, NU);
        assert_int_equal(in.n_outputs, NY);
        for (uint32_t i = 0; i < NX; i++)
            assert_non_null(in.state_names[i]);
        for (uint32_t i = 0; i < NU; i++)
            assert_string_equal(in.inputs[i].name, in_names[i]);
        for (uint32_t i = 0; i < NY; i++)
            assert_string_equal(in.outputs[i].name, out_names[i]);
        assert_int_equal(in.inputs[IN_POS].group, SAREC_GROUP_POS);
        assert_string_equal(in.inputs[IN_POS].sign, "ted");
        assert_int_equal(in.inputs[IN_WGDOT].group, SAREC_GROUP_WGDOT);
        assert_int_equal(in.outputs[OUT_TEZ].group, SAREC_GROUP_ACCEL);
        assert_string_equal(in.outputs[OUT_TEZ].unit, "g");
        assert_int_equal(in.outputs[OUT_LIFT].group, SAREC_GROUP_LOAD);
        assert_true(in.n_mach >= 1 && in.n_q >= 2);
        for (uint32_t i = 1; i < in.n_mach; i++)
            assert_true(in.mach[i] > in.mach[i - 1]);
        for (uint32_t i = 1; i < in.n_q; i++)
            assert_true(in.q_psf[i] > in.q_psf[i - 1]);
        if (c == 1) {
            assert_int_equal(in.n_mach, 3);
            assert_int_equal(in.n_q, 11);
            assert_true(in.mach[1] == 0.45 && in.q_psf[10] == 100.0);
        }
        for (uint32_t im = 0; im < in.n_mach; im++)
            for (uint32_t iq = 0; iq < in.n_q; iq++) {
                plant pp, pa;
                assert_int_equal(f->api->point(inst, im, iq, pp.A, pp.B, pp.C, pp.D, err,
                                               sizeof err), SAREC_OK);
                at(f, inst, in.mach[im], in.q_psf[iq], &pa);
                assert_memory_equal(&pp, &pa, sizeof pp);
            }
        plant pp;
        assert_int_equal(f->api->point(inst, in.n_mach, 0, pp.A, pp.B, pp.C, pp.D, err,
                                       sizeof err), SAREC_ERANGE);
        assert_int_equal(f->api->point(inst, 0, in.n_q, pp.A, pp.B, pp.C, pp.D, err,
                                       sizeof err), SAREC_ERANGE);
        f->api->destroy(inst);
    }
}

/* Every channel the plugin declares is in its standard, models/typsec/typsec.std, with
 * the same group, unit and sign (so the host maps them without conversion). */
static void test_standard_file(void **state)
{
    const fixture *f = *state;
    char alt[1024], err[512];
    tu_build_path(alt, sizeof alt, "share/sarec/standards/typsec.std");
    std_table t;
    if (std_load(&t, "models/typsec/typsec.std", err, sizeof err) != 0 &&
        std_load(&t, alt, err, sizeof err) != 0)
        fail_msg("%s", err);
    void *inst = make(f, "");
    sarec_plant_info in;
    assert_int_equal(f->api->info(inst, &in, err, sizeof err), SAREC_OK);
    assert_string_equal(t.name, in.standard);
    /* the standard also has the FLAP's command (FLAPCMD), which laws write; the plant,
     * with an external actuator, takes POS/RAT/ACC instead */
    size_t ncmd = 0;
    for (size_t i = 0; i < t.n; i++)
        ncmd += t.ch[i].group == SAREC_GROUP_CMD;
    assert_int_equal(t.n - ncmd, in.n_inputs + in.n_outputs);
    for (uint32_t i = 0; i < in.n_inputs + in.n_outputs; i++) {
        const sarec_channel *ch = i < in.n_inputs ? &in.inputs[i] : &in.outputs[i - in.n_inputs];
        const std_channel *sc = std_find(&t, ch->name);
        assert_non_null(sc);
        assert_int_equal(sc->group, ch->group);
        assert_string_equal(sc->unit, ch->unit);
        assert_string_equal(sc->sign, ch->sign);
        assert_string_equal(sc->description, ch->description);
        assert_int_equal(sc->feedback, ch->group == SAREC_GROUP_ACCEL);
    }
    std_free(&t);
    f->api->destroy(inst);
}

/* The defaults are a usable tunnel example: at M 0.5 the open-loop flutter boundary lies
 * inside the default q grid, with the model stable below it. */
static void test_default_flutter_in_grid(void **state)
{
    const fixture *f = *state;
    void *inst = make(f, "");
    sarec_plant_info in;
    char err[256];
    plant p;
    assert_int_equal(f->api->info(inst, &in, err, sizeof err), SAREC_OK);
    double lo = -1.0, hi = -1.0;
    for (uint32_t iq = 0; iq < in.n_q && hi < 0.0; iq++) {
        at(f, inst, 0.5, in.q_psf[iq], &p);
        if (max_re(&p) > 0.0)
            hi = in.q_psf[iq];
        else
            lo = in.q_psf[iq];
    }
    assert_true(lo >= in.q_psf[0] && hi > lo && hi <= in.q_psf[in.n_q - 1]);
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        at(f, inst, 0.5, mid, &p);
        if (max_re(&p) > 0.0)
            hi = mid;
        else
            lo = mid;
    }
    double wf = 0.0;
    at(f, inst, 0.5, hi, &p);
    assert_true(max_structural_re(&p, 1.0, &wf) > 0.0);   /* flutter, not divergence */
    printf("    defaults, M 0.5: flutter at q = %.2f psf, %.2f Hz (grid q %g..%g psf)\n",
           0.5 * (lo + hi), wf / (2.0 * PI), in.q_psf[0], in.q_psf[in.n_q - 1]);
    f->api->destroy(inst);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_header),
        cmocka_unit_test(test_hp_flutter),
        cmocka_unit_test(test_q0_in_vacuo),
        cmocka_unit_test(test_static_flap_and_gust),
        cmocka_unit_test(test_two_instances),
        cmocka_unit_test(test_bad_options),
        cmocka_unit_test(test_info_and_grid),
        cmocka_unit_test(test_standard_file),
        cmocka_unit_test(test_default_flutter_in_grid),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
