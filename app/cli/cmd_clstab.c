/* cmd_clstab.c -- `sarec stability` and `sarec sigma`: closed-loop linear analysis of a
 * plant set with one control law, as `sarec run` flies it (app/analysis/clstab.h does the work). */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "sarec_analysis.h"
#include "sarec_engine.h"

/* Everything one analysis holds open. */
typedef struct cl_open {
    ps_set set;
    law_std ls;
    law_set law;
    act_table acts;
    cls_plan plan;
    ps_model md;
    int have_set, have_law, have_acts, have_plan, have_md;
} cl_open;

static void cl_close(cl_open *o)
{
    if (o->have_md)
        ps_model_free(&o->md);
    if (o->have_plan)
        cls_plan_free(&o->plan);
    if (o->have_law)
        law_free(&o->law);
    if (o->have_acts)
        act_table_free(&o->acts);
    if (o->have_set)
        ps_close(&o->set);
}

/* Plant set, law (at step h), actuators, plan.  0, or -1 with the message in err. */
static int cl_setup(cl_open *o, const char *plant, const char *popts, const char *law, double h,
                    char *err, size_t errlen)
{
    memset(o, 0, sizeof *o);
    char why[UTIL_ERRLEN];
    if (ps_open(&o->set, plant, popts, err, errlen))
        return -1;
    o->have_set = 1;
    if (ps_model_alloc(&o->md, &o->set, err, errlen))
        return -1;
    o->have_md = 1;
    if (law_std_make(&o->ls, &o->set.std, err, errlen) ||
        law_open(&o->law, law, &o->ls, h, err, errlen))
        return -1;
    o->have_law = 1;
    /* the actuator table is needed only if a surface has the host's actuator */
    o->have_acts = act_table_load_named(&o->acts, o->set.std.name, why, sizeof why) == 0;
    if (cls_plan_make(&o->plan, &o->set, &o->law, o->have_acts ? &o->acts : NULL, h, err, errlen)) {
        if (!o->have_acts && strstr(err, "no actuator"))
            util_err(err, errlen, "actuators for the %s standard: %s", o->set.std.name, why);
        return -1;
    }
    o->have_plan = 1;
    return 0;
}

/* Roots of the closed loop (plant alone if law is 0) at (mach, q). */
static int roots_at(cl_open *o, double mach, double q, int law, cls_roots *r, cls_sys *keep,
                    char *err, size_t errlen)
{
    if (ps_model_at(&o->set, mach, q, &o->md, err, errlen))
        return -1;
    if (!law)
        return cls_plant_roots(&o->md, o->plan.h, r, err, errlen);
    cls_sys sys;
    if (cls_build(&o->plan, &o->md, &sys, err, errlen))
        return -1;
    double *z = malloc(2 * sys.N * sizeof *z);
    int rc = -1;
    if (!z)
        util_err(err, errlen, "out of memory");
    else if (!cls_eig(sys.N, sys.Acl, z, z + sys.N, err, errlen)) {
        cls_summarize(sys.N, z, z + sys.N, sys.h, r);
        rc = 0;
    }
    free(z);
    if (rc == 0 && keep)
        *keep = sys;
    else
        cls_sys_free(&sys);
    return rc;
}

/* The q in [a, b] (stable at a, unstable at b) where stability is lost, by bisection to
 * tol psf. */
static int bisect_q(cl_open *o, double mach, int law, double a, double b, double tol, double *q,
                    char *err, size_t errlen)
{
    while (b - a > tol) {
        double c = 0.5 * (a + b);
        cls_roots r;
        if (roots_at(o, mach, c, law, &r, NULL, err, errlen))
            return -1;
        if (r.stable)
            a = c;
        else
            b = c;
    }
    *q = 0.5 * (a + b);
    return 0;
}

static int check_rate(const char *prog, const char *s, double *rate)
{
    if (util_parse_double(s, rate) || *rate <= 0) {
        fprintf(stderr, "%s: --rate wants a positive number, got '%s'\n", prog, s);
        return -1;
    }
    return 0;
}

/* ---------------------------------------------------------------- sarec stability */

static void stability_usage(FILE *f)
{
    fprintf(f,
            "usage: sarec stability PLANT --law FILE --mach M [--q-from Q0 --q-to Q1\n"
            "                       --q-step DQ] [--rate HZ] [--csv] [--roots] [--no-refine]\n"
            "                       [--plant-options STR]\n"
            "\n"
            "Closed-loop eigenvalues over q of what `sarec run` flies: the plant's RK4 map at\n"
            "the run rate, the actuators' linear part (RK4 substeps) with their delay as a\n"
            "shift register, the Tustin-discretized law and the one-sample computation delay\n"
            "of the junction (CMD = -CLO of the previous sample).  z -> s = ln(z) / h.\n"
            "  --law FILE            the control law (.law or law plugin)\n"
            "  --mach M              Mach number (off the grid: interpolated)\n"
            "  --q-from, --q-to, --q-step   q range in psf (default: the plant's q grid)\n"
            "  --rate HZ             run rate (default 1000)\n"
            "  --csv                 CSV: q_psf,stable,min_damping,freq_hz,gain_margin_db,\n"
            "                        phase_margin_deg,gm_freq_hz,pm_freq_hz,ol_stable,\n"
            "                        ol_min_damping,ol_freq_hz,rho (margins of a SISO law,\n"
            "                        empty for MIMO; ol_: the plant alone); the summary goes\n"
            "                        to stderr\n"
            "  --roots               instead of the table, every closed-loop root as CSV:\n"
            "                        q_psf,index,z_re,z_im,s_re,s_im,freq_hz,zeta\n"
            "  --no-refine           boundaries interpolated on the damping between the q\n"
            "                        points only (default: bisection to 0.01 psf)\n"
            "  --plant-options STR   option string for a plant plugin\n");
}

/* One CSV field: v, or empty when the value does not exist (a margin of a MIMO law). */
static void csv_opt(int have, double v)
{
    if (have)
        printf("%.12g,", v);
    else
        printf(",");
}

/* --roots: every closed-loop root at each q; frees q and closes o. */
static int print_roots(cl_open *o, double mach, double *q, size_t nq, const char *prog,
                       const char *law)
{
    char err[UTIL_ERRLEN];
    int rc = 0;
    (void)law;
    printf("q_psf,index,z_re,z_im,s_re,s_im,freq_hz,zeta\n");
    for (size_t k = 0; k < nq && !rc; k++) {
        cls_sys sys;
        double *z = NULL;
        rc = -1;
        if (ps_model_at(&o->set, mach, q[k], &o->md, err, sizeof err) ||
            cls_build(&o->plan, &o->md, &sys, err, sizeof err))
            break;
        z = malloc(2 * sys.N * sizeof *z);
        if (z && !cls_eig(sys.N, sys.Acl, z, z + sys.N, err, sizeof err)) {
            for (size_t i = 0; i < sys.N; i++) {
                double mag = hypot(z[i], z[sys.N + i]);
                double re = mag > 0 ? log(mag) / sys.h : -HUGE_VAL;
                double im = atan2(z[sys.N + i], z[i]) / sys.h, w = hypot(re, im);
                printf("%.10g,%zu,%.17g,%.17g,%.17g,%.17g,%.12g,%.12g\n", q[k], i, z[i],
                       z[sys.N + i], re, im, w / 6.28318530717958647692,
                       mag > 0 && w > 0 ? -re / w : 1.0);
            }
            rc = 0;
        } else if (!z) {
            util_err(err, sizeof err, "out of memory");
        }
        free(z);
        cls_sys_free(&sys);
    }
    if (rc) {
        fflush(stdout);
        fprintf(stderr, "%s: %s\n", prog, err);
    }
    free(q);
    cl_close(o);
    return rc ? 1 : 0;
}

int cmd_stability(int argc, char **argv)
{
    static const struct option opts[] = {
        {"law", required_argument, 0, 'l'},    {"mach", required_argument, 0, 'm'},
        {"q-from", required_argument, 0, 'a'}, {"q-to", required_argument, 0, 'b'},
        {"q-step", required_argument, 0, 's'}, {"rate", required_argument, 0, 'r'},
        {"csv", no_argument, 0, 'c'},          {"no-refine", no_argument, 0, 'n'},
        {"roots", no_argument, 0, 'R'},
        {"plant-options", required_argument, 0, 'P'}, {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    const char *prog = "sarec stability", *law = NULL, *popts = NULL;
    double mach = 0, q0 = 0, q1 = 0, dq = 0, rate = 1000;
    int have_mach = 0, have_q0 = 0, have_q1 = 0, have_dq = 0, csv = 0, refine = 1, roots = 0, c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        double *dst = c == 'm' ? &mach : c == 'a' ? &q0 : c == 'b' ? &q1 : c == 's' ? &dq : NULL;
        switch (c) {
        case 'l': law = optarg; break;
        case 'm': case 'a': case 'b': case 's':
            if (util_parse_double(optarg, dst) || (c == 'm' && mach <= 0) || (c == 's' && dq <= 0) ||
                ((c == 'a' || c == 'b') && *dst < 0)) {
                fprintf(stderr, "%s: invalid value '%s' for --%s\n", prog, optarg,
                        c == 'm' ? "mach" : c == 'a' ? "q-from" : c == 'b' ? "q-to" : "q-step");
                return 2;
            }
            have_mach |= c == 'm';
            have_q0 |= c == 'a';
            have_q1 |= c == 'b';
            have_dq |= c == 's';
            break;
        case 'r':
            if (check_rate(prog, optarg, &rate))
                return 2;
            break;
        case 'c': csv = 1; break;
        case 'n': refine = 0; break;
        case 'R': roots = 1; break;
        case 'P': popts = optarg; break;
        case 'h': stability_usage(stdout); return 0;
        default:
            fprintf(stderr, "%s: unknown or incomplete option '%s' (see --help)\n", prog,
                    argv[optind - 1]);
            return 2;
        }
    }
    if (argc - optind != 1 || !law || !have_mach) {
        fprintf(stderr, "%s: %s (see --help)\n", prog,
                argc - optind > 1 ? "one plant set at a time"
                : argc - optind   ? (!law ? "--law FILE is required" : "--mach M is required")
                                  : "no plant set given");
        return 2;
    }
    if ((have_q0 || have_q1 || have_dq) && !(have_q0 && have_q1 && have_dq)) {
        fprintf(stderr, "%s: give --q-from, --q-to and --q-step together\n", prog);
        return 2;
    }
    if (have_q0 && q1 < q0) {
        fprintf(stderr, "%s: --q-to %g is below --q-from %g\n", prog, q1, q0);
        return 2;
    }
    cl_open o;
    char err[UTIL_ERRLEN];
    double h = 1.0 / rate;
    if (cl_setup(&o, argv[optind], popts, law, h, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", prog, err);
        cl_close(&o);
        return 1;
    }
    /* the q points */
    size_t nq;
    double *q;
    if (have_q0) {
        nq = (size_t)floor((q1 - q0) / dq + 1e-9) + 1;
        q = malloc(nq * sizeof *q);
        for (size_t k = 0; q && k < nq; k++)
            q[k] = q0 + (double)k * dq;
    } else {
        nq = o.set.info.n_q;
        q = malloc(nq * sizeof *q);
        if (q)
            memcpy(q, o.set.info.q_psf, nq * sizeof *q);
    }
    if (!q) {
        fprintf(stderr, "%s: out of memory\n", prog);
        cl_close(&o);
        return 1;
    }
    int siso = o.plan.nu == 1, rc = 1;
    const char *lname = o.law.info.name ? o.law.info.name : law;
    if (roots)
        return print_roots(&o, mach, q, nq, prog, law);
    if (csv)
        printf("q_psf,stable,min_damping,freq_hz,gain_margin_db,phase_margin_deg,gm_freq_hz,"
               "pm_freq_hz,ol_stable,ol_min_damping,ol_freq_hz,rho\n");
    else {
        printf("plant set  %s (%s), Mach %g\n", o.set.info.name ? o.set.info.name : "",
               o.set.source, mach);
        printf("law        %s (%s): %zu sensors, %zu controls, %zu states; rate %g Hz\n", lname,
               o.law.source, o.plan.ny, o.plan.nu, o.plan.nz, rate);
        printf("\n%9s %6s %11s %9s %9s %9s %9s %9s   %6s %11s %9s\n", "q psf", "stable",
               "min zeta", "freq Hz", "GM dB", "PM deg", "GM Hz", "PM Hz", "open", "min zeta",
               "freq Hz");
    }
    /* boundaries: [0] closed loop, [1] open loop */
    double bq[2] = {NAN, NAN}, prev_z[2] = {0, 0};
    int prev_st[2] = {-1, -1}, ever[2] = {0, 0};
    for (size_t k = 0; k < nq; k++) {
        cls_roots r, ro;
        cls_sys sys;
        if (roots_at(&o, mach, q[k], 1, &r, &sys, err, sizeof err))
            goto fail;
        cls_margins mg = {0};
        if (siso) {
            cls_frf f;
            if (cls_frf_make(&f, &sys, CLS_AT_CONTROLS, err, sizeof err)) {
                cls_sys_free(&sys);
                goto fail;
            }
            cls_margins_compute(&f, 0.1, 0.4999 / h, 1500, &mg);
            cls_frf_free(&f);
        }
        cls_sys_free(&sys);
        if (roots_at(&o, mach, q[k], 0, &ro, NULL, err, sizeof err))
            goto fail;
        const cls_roots *rr[2] = {&r, &ro};
        for (int l = 0; l < 2; l++) {
            if (isnan(bq[l]) && prev_st[l] == 1 && !rr[l]->stable) {
                bq[l] = q[k - 1] + (q[k] - q[k - 1]) * prev_z[l] / (prev_z[l] - rr[l]->min_zeta);
                if (!(bq[l] >= q[k - 1] && bq[l] <= q[k]))
                    bq[l] = q[k];
                if (refine && bisect_q(&o, mach, l == 0, q[k - 1], q[k], 0.01, &bq[l], err,
                                       sizeof err))
                    goto fail;
            }
            prev_st[l] = rr[l]->stable;
            ever[l] |= rr[l]->stable;
            prev_z[l] = rr[l]->min_zeta;
        }
        if (csv) {
            printf("%.10g,%d,%.12g,%.12g,", q[k], r.stable, r.min_zeta, r.freq_hz);
            csv_opt(mg.have_gm, mg.gm_db);
            csv_opt(mg.have_pm, mg.pm_deg);
            csv_opt(mg.have_gm, mg.gm_hz);
            csv_opt(mg.have_pm, mg.pm_hz);
            printf("%d,%.12g,%.12g,%.15g\n", ro.stable, ro.min_zeta, ro.freq_hz, r.rho);
        } else {
            char gm[4][16] = {"-", "-", "-", "-"};
            if (mg.have_gm) {
                snprintf(gm[0], sizeof gm[0], "%.2f", mg.gm_db);
                snprintf(gm[2], sizeof gm[2], "%.3f", mg.gm_hz);
            }
            if (mg.have_pm) {
                snprintf(gm[1], sizeof gm[1], "%.1f", mg.pm_deg);
                snprintf(gm[3], sizeof gm[3], "%.3f", mg.pm_hz);
            }
            printf("%9.3f %6s %11.5f %9.3f %9s %9s %9s %9s   %6s %11.5f %9.3f\n", q[k],
                   r.stable ? "yes" : "NO", r.min_zeta, r.freq_hz, gm[0], gm[1], gm[2], gm[3],
                   ro.stable ? "yes" : "NO", ro.min_zeta, ro.freq_hz);
        }
    }
    FILE *sf = csv ? stderr : stdout;
    if (!csv)
        printf("\n");
    const char *how = refine ? "bisection to 0.01 psf" : "interpolated on the damping";
    for (int l = 0; l < 2; l++) {
        const char *what = l ? "open-loop  " : "closed-loop";
        if (!isnan(bq[l]))
            fprintf(sf, "%s: %s flutter q %.3f psf (%s)\n", prog, what, bq[l], how);
        else if (!ever[l])
            fprintf(sf, "%s: %s unstable at every q in %g..%g psf\n", prog, what, q[0],
                    q[nq - 1]);
        else
            fprintf(sf, "%s: %s no loss of stability in q %g..%g psf\n", prog, what, q[0],
                    q[nq - 1]);
    }
    if (!isnan(bq[0]) && !isnan(bq[1]))
        fprintf(sf, "%s: closed/open flutter q ratio %.4f\n", prog, bq[0] / bq[1]);
    rc = 0;
    goto done;
fail:
    fflush(stdout);
    fprintf(stderr, "%s: %s\n", prog, err);
done:
    free(q);
    cl_close(&o);
    return rc;
}

/* ---------------------------------------------------------------- sarec sigma */

static void sigma_usage(FILE *f)
{
    fprintf(f,
            "usage: sarec sigma PLANT --law FILE --mach M --q Q [--at controls|sensors]\n"
            "                   [--fmin F] [--fmax F] [--points N] [--rate HZ] [--csv]\n"
            "                   [--plant-options STR]\n"
            "\n"
            "Smallest and largest singular value of the return difference I + L(e^{jwh}) of\n"
            "the discrete loop `sarec stability` builds, broken at the controls (nu x nu,\n"
            "L = z^-1 K G) or at the sensors (ny x ny, L = G z^-1 K); log-spaced frequencies.\n"
            "  --law FILE            the control law (.law or law plugin)\n"
            "  --mach M              Mach number (off the grid: interpolated)\n"
            "  --q Q                 dynamic pressure, psf >= 0 (off the grid: interpolated)\n"
            "  --at controls|sensors\n"
            "                        where the loop is broken (default controls)\n"
            "  --fmin, --fmax F      frequency range in Hz (default 0.1 .. 100; --fmax below\n"
            "                        the Nyquist frequency)\n"
            "  --points N            frequencies (default 400)\n"
            "  --rate HZ             run rate (default 1000)\n"
            "  --csv                 CSV: freq_hz,sigma_min,sigma_max; the summary to stderr\n"
            "  --plant-options STR   option string for a plant plugin\n");
}

int cmd_sigma(int argc, char **argv)
{
    static const struct option opts[] = {
        {"law", required_argument, 0, 'l'},   {"mach", required_argument, 0, 'm'},
        {"q", required_argument, 0, 'q'},     {"at", required_argument, 0, 'A'},
        {"fmin", required_argument, 0, 'a'},  {"fmax", required_argument, 0, 'b'},
        {"points", required_argument, 0, 'N'}, {"rate", required_argument, 0, 'r'},
        {"csv", no_argument, 0, 'c'},         {"plant-options", required_argument, 0, 'P'},
        {"help", no_argument, 0, 'h'},        {0, 0, 0, 0}};
    const char *prog = "sarec sigma", *law = NULL, *popts = NULL;
    double mach = 0, qq = 0, fmin = 0.1, fmax = 100, rate = 1000, np = 400;
    int have_mach = 0, have_q = 0, csv = 0, at = CLS_AT_CONTROLS, c;
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        double *dst = c == 'm' ? &mach : c == 'q' ? &qq : c == 'a' ? &fmin : c == 'b' ? &fmax
                    : c == 'N' ? &np : NULL;
        switch (c) {
        case 'l': law = optarg; break;
        case 'm': case 'q': case 'a': case 'b': case 'N':
            if (util_parse_double(optarg, dst) || (c == 'q' ? *dst < 0 : *dst <= 0) ||
                (c == 'N' && (np < 2 || np > 1e6 || np != floor(np)))) {
                fprintf(stderr, "%s: invalid value '%s' for --%s\n", prog, optarg,
                        c == 'm' ? "mach" : c == 'q' ? "q" : c == 'a' ? "fmin" : c == 'b' ? "fmax"
                                                                                        : "points");
                return 2;
            }
            have_mach |= c == 'm';
            have_q |= c == 'q';
            break;
        case 'A':
            if (!strcmp(optarg, "controls"))
                at = CLS_AT_CONTROLS;
            else if (!strcmp(optarg, "sensors"))
                at = CLS_AT_SENSORS;
            else {
                fprintf(stderr, "%s: --at is controls or sensors, got '%s'\n", prog, optarg);
                return 2;
            }
            break;
        case 'r':
            if (check_rate(prog, optarg, &rate))
                return 2;
            break;
        case 'c': csv = 1; break;
        case 'P': popts = optarg; break;
        case 'h': sigma_usage(stdout); return 0;
        default:
            fprintf(stderr, "%s: unknown or incomplete option '%s' (see --help)\n", prog,
                    argv[optind - 1]);
            return 2;
        }
    }
    if (argc - optind != 1 || !law || !have_mach || !have_q) {
        fprintf(stderr, "%s: %s (see --help)\n", prog,
                argc - optind > 1 ? "one plant set at a time"
                : !(argc - optind) ? "no plant set given"
                : !law             ? "--law FILE is required"
                                   : "--mach M and --q Q are required");
        return 2;
    }
    double h = 1.0 / rate;
    if (!(fmax > fmin) || fmax >= 0.5 / h) {
        fprintf(stderr, "%s: want 0 < --fmin < --fmax < the Nyquist frequency %g Hz\n", prog,
                0.5 / h);
        return 2;
    }
    cl_open o;
    char err[UTIL_ERRLEN];
    if (cl_setup(&o, argv[optind], popts, law, h, err, sizeof err)) {
        fprintf(stderr, "%s: %s\n", prog, err);
        cl_close(&o);
        return 1;
    }
    int rc = 1;
    cls_sys sys = {0};
    cls_frf f = {0};
    size_t k = at == CLS_AT_SENSORS ? o.plan.ny : o.plan.nu, n = (size_t)np;
    double complex *L = malloc(k * k * sizeof *L);
    if (!L) {
        util_err(err, sizeof err, "out of memory");
        goto fail;
    }
    if (ps_model_at(&o.set, mach, qq, &o.md, err, sizeof err) ||
        cls_build(&o.plan, &o.md, &sys, err, sizeof err) ||
        cls_frf_make(&f, &sys, at, err, sizeof err))
        goto fail;
    if (csv)
        printf("freq_hz,sigma_min,sigma_max\n");
    else
        printf("%s at Mach %g, q %g psf; loop broken at the %s (%zu x %zu)\n\n%12s %14s %14s\n",
               o.law.info.name ? o.law.info.name : law, mach, qq,
               at == CLS_AT_SENSORS ? "sensors" : "controls", k, k, "freq Hz", "sigma_min",
               "sigma_max");
    double best = HUGE_VAL, best_f = 0;
    for (size_t i = 0; i < n; i++) {
        double fr = fmin * pow(fmax / fmin, (double)i / (double)(n - 1)), smin, smax;
        cls_frf_eval(&f, fr, L);
        if (cls_sigma(k, L, &smin, &smax, err, sizeof err))
            goto fail;
        if (smin < best) {
            best = smin;
            best_f = fr;
        }
        if (csv)
            printf("%.12g,%.15g,%.15g\n", fr, smin, smax);
        else
            printf("%12.4f %14.6g %14.6g\n", fr, smin, smax);
    }
    fprintf(csv ? stderr : stdout, "%s%s: smallest sigma_min %.6g at %.4f Hz\n", csv ? "" : "\n",
            prog, best, best_f);
    rc = 0;
    goto done;
fail:
    fflush(stdout);
    fprintf(stderr, "%s: %s\n", prog, err);
done:
    free(L);
    cls_frf_free(&f);
    cls_sys_free(&sys);
    cl_close(&o);
    return rc;
}
