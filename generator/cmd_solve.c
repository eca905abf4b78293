/*
 * cmd_solve.c -- saw-gen solve: one nonlinear static aeroelastic solve of the right
 * semi-wing (docs/aeroelastic.md §1, generator/aero.c): lift, rolling and pitching moments, tip
 * deflection and streamwise twist, the tangent sensitivities, iterations and status;
 * optionally the per-station state as CSV.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "saw/aero.h"
#include "saw/cli.h"
#include "saw/io.h"
#include "saw/config.h"

#define DEFAULT_CONFIG "tables/default.ini"
#define NAME "saw-gen solve"

static void help(FILE *f)
{
    fprintf(f,
            "usage: " NAME " [--config F] --tef-deg D --lef-deg D --alpha-deg A --speed-m-s V\n"
            "                     [--p-rad-s P] [--wg-m-s W] [--stations FILE.csv] [--json [--digits N]]\n"
            "\n"
            "Nonlinear static aeroelastic solve of the right semi-wing (Newton with the analytic\n"
            "tangent, or the config's fixed-point method). Prints the semi-wing lift [N], rolling\n"
            "moment M about body x at the root [N m] (+ for upward lift), pitching moment about\n"
            "body y through the root EA point [N m] (+ nose up), tip deflection [m] (+ up), tip\n"
            "streamwise twist [deg] (+ nose up), the sensitivities d(lift, M)/d(tef, lef, p, alpha)\n"
            "from the converged tangent (per rad, per rad/s), iterations, residual and status.\n"
            "\n"
            "options:\n"
            "  --config F        wing configuration (INI)              [default " DEFAULT_CONFIG "]\n"
            "  --tef-deg D       [deg] TE surface deflection, + trailing edge down   (required)\n"
            "  --lef-deg D       [deg] LE surface deflection, + leading edge down    (required)\n"
            "  --alpha-deg A     [deg] rigid streamwise angle of attack              (required)\n"
            "  --speed-m-s V     [m/s] airspeed, > 0                                  (required)\n"
            "  --p-rad-s P       [rad/s] roll rate, + right wing down  [default 0]\n"
            "  --wg-m-s W        [m/s] vertical gust, + up             [default 0]\n"
            "  --stations FILE   write per-station s_m, y_m, w_m, theta_deg, alpha_n_deg, cl,\n"
            "                    lift_N_m (normal force per EA length) as CSV   [default: none]\n"
            "  --json            machine-readable output on stdout     [default: text]\n"
            "  --digits N        significant digits of the JSON numbers, 1..17 (17: every\n"
            "                    double exactly, as the bindings return it)  [default 12]\n"
            "  --help            this text\n"
            "\n"
            "exit status: 0 converged (or stalled: flagged), 1 not converged or diverged,\n"
            "             2 bad usage or input\n");
}

static int bad(const char *msg)
{
    fprintf(stderr, NAME ": %s\n", msg);
    return 2;
}

/* JSON has no NaN: print null. */
static void json_num(FILE *f, const char *key, double v, int digits, int last)
{
    if (isfinite(v))
        fprintf(f, "  \"%s\": %.*g%s\n", key, digits, v, last ? "" : ",");
    else
        fprintf(f, "  \"%s\": null%s\n", key, last ? "" : ",");
}

/* Returns the exit status: 0, 2 when the file cannot be created (bad input), 1 when
 * writing fails. */
static int write_stations(const char *path, const saw_aero_station *st, int n, saw_error *err)
{
    saw_io_out o;
    if (saw_io_out_begin(&o, path, 1, err))
        return 2;
    fprintf(o.fp, "s_m,y_m,w_m,theta_deg,alpha_n_deg,cl,lift_N_m\n");
    for (int e = 0; e < n; e++)
        fprintf(o.fp, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", st[e].s_m, st[e].y_m, st[e].w_m,
                st[e].theta_deg, st[e].alpha_n_deg, st[e].cl, st[e].lift_N_m);
    if (ferror(o.fp)) {
        saw_io_out_abort(&o);
        saw_error_set(err, SAW_E_IO, "%s: write failed", path);
        return 1;
    }
    return saw_io_out_commit(&o, err) ? 1 : 0;
}

int saw_gen_cmd_solve(int argc, char **argv)
{
    static const struct option opts[] = {
        {"config", required_argument, NULL, 'c'},   {"tef-deg", required_argument, NULL, 't'},
        {"lef-deg", required_argument, NULL, 'l'},  {"alpha-deg", required_argument, NULL, 'a'},
        {"speed-m-s", required_argument, NULL, 'v'}, {"p-rad-s", required_argument, NULL, 'p'},
        {"wg-m-s", required_argument, NULL, 'g'},   {"stations", required_argument, NULL, 's'},
        {"json", no_argument, NULL, 'j'},           {"help", no_argument, NULL, 'h'},
        {"digits", required_argument, NULL, 'd'},   {NULL, 0, NULL, 0},
    };
    const char *cfg = DEFAULT_CONFIG, *stations = NULL;
    saw_aero_point pt = {0};
    int have[4] = {0}, json = 0, digits = 12, c;
    saw_error err;
    saw_error_clear(&err);
    opterr = 0;
    optind = 1;
    while ((c = getopt_long(argc, argv, ":", opts, NULL)) != -1) {
        double *dst = NULL;
        const char *flag = NULL;
        switch (c) {
        case 'c': cfg = optarg; continue;
        case 's': stations = optarg; continue;
        case 'j': json = 1; continue;
        case 'h': help(stdout); return 0;
        case 'd':
            if (saw_cli_int_range("--digits", optarg, 1, 17, &digits, &err))
                return bad(err.msg);
            continue;
        case 't': dst = &pt.tef_deg, flag = "--tef-deg", have[0] = 1; break;
        case 'l': dst = &pt.lef_deg, flag = "--lef-deg", have[1] = 1; break;
        case 'a': dst = &pt.alpha_deg, flag = "--alpha-deg", have[2] = 1; break;
        case 'v': dst = &pt.speed_m_s, flag = "--speed-m-s", have[3] = 1; break;
        case 'p': dst = &pt.p_rad_s, flag = "--p-rad-s"; break;
        case 'g': dst = &pt.wg_m_s, flag = "--wg-m-s"; break;
        case ':':
            fprintf(stderr, NAME ": %s: needs a value (see " NAME " --help)\n", argv[optind - 1]);
            return 2;
        default:
            fprintf(stderr, NAME ": unknown option '%s' (see " NAME " --help)\n", argv[optind - 1]);
            return 2;
        }
        if (saw_cli_double(flag, optarg, dst, &err))
            return bad(err.msg);
    }
    if (optind < argc) {
        fprintf(stderr, NAME ": unexpected argument '%s' (see " NAME " --help)\n", argv[optind]);
        return 2;
    }
    static const char *const req[4] = {"--tef-deg", "--lef-deg", "--alpha-deg", "--speed-m-s"};
    for (int i = 0; i < 4; i++)
        if (!have[i]) {
            fprintf(stderr, NAME ": %s is required (see " NAME " --help)\n", req[i]);
            return 2;
        }
    if (!(pt.speed_m_s > 0)) {
        fprintf(stderr, NAME ": --speed-m-s: must be > 0, got %g\n", pt.speed_m_s);
        return 2;
    }

    saw_wing *w = calloc(1, sizeof *w);
    if (!w)
        return bad("out of memory");
    int rc = saw_config_load(w, cfg, &err);
    if (rc) {
        free(w);
        fprintf(stderr, NAME ": %s\n", err.msg);
        return rc == SAW_E_NOMEM ? 1 : 2;
    }
    const char *inputs[] = {cfg, w->airfoil};
    if (stations && saw_io_check_output("--stations", stations, inputs, 2, &err)) {
        fprintf(stderr, NAME ": %s\n", err.msg);
        saw_config_free(w);
        free(w);
        return 2;
    }
    saw_aero_model *m = NULL;
    saw_aero_solver *s = NULL;
    saw_aero_result r;
    int status = 0;
    rc = saw_aero_model_create(&m, w, &err);
    if (!rc)
        rc = saw_aero_solver_create(&s, m, &err);
    if (!rc)
        rc = saw_aero_solve(s, &pt, NULL, &r, &err);
    if (rc) {
        status = rc == SAW_E_NOMEM || rc == SAW_E_SINGULAR ? 1 : 2;
        goto done;
    }
    if (stations) {
        saw_aero_station st[SAW_CONFIG_MAX_SECTIONS];
        saw_aero_solver_stations(s, st);
        if ((status = write_stations(stations, st, w->n_sections, &err)))
            goto done;
    }
    const char *sname = saw_aero_status_name(r.status);
    if (json) {
        printf("{\n  \"command\": \"solve\",\n  \"config\": ");
        saw_cli_json_str(stdout, cfg);
        printf(",\n  \"tef_deg\": %.*g,\n  \"lef_deg\": %.*g,\n  \"alpha_deg\": %.*g,\n", digits,
               pt.tef_deg, digits, pt.lef_deg, digits, pt.alpha_deg);
        printf("  \"speed_m_s\": %.*g,\n  \"p_rad_s\": %.*g,\n  \"wg_m_s\": %.*g,\n", digits,
               pt.speed_m_s, digits, pt.p_rad_s, digits, pt.wg_m_s);
        printf("  \"status\": \"%s\",\n  \"iterations\": %d,\n", sname, r.iterations);
        json_num(stdout, "residual", r.residual, digits, 0);
        json_num(stdout, "lift_N", r.lift_N, digits, 0);
        json_num(stdout, "M_Nm", r.M_Nm, digits, 0);
        json_num(stdout, "pitch_Nm", r.pitch_Nm, digits, 0);
        json_num(stdout, "tip_w_m", r.tip_w_m, digits, 0);
        json_num(stdout, "tip_twist_deg", r.tip_twist_deg, digits, 0);
        json_num(stdout, "dlift_dtef_N_rad", r.dlift_dtef, digits, 0);
        json_num(stdout, "dM_dtef_Nm_rad", r.dM_dtef, digits, 0);
        json_num(stdout, "dlift_dlef_N_rad", r.dlift_dlef, digits, 0);
        json_num(stdout, "dM_dlef_Nm_rad", r.dM_dlef, digits, 0);
        json_num(stdout, "dlift_dp_Ns_rad", r.dlift_dp, digits, 0);
        json_num(stdout, "dM_dp_Nms_rad", r.dM_dp, digits, 0);
        json_num(stdout, "dlift_dalpha_N_rad", r.dlift_dalpha, digits, 0);
        json_num(stdout, "dM_dalpha_Nm_rad", r.dM_dalpha, digits, 1);
        printf("}\n");
    } else {
        printf("%s: tef %g deg, lef %g deg, alpha %g deg, V %g m/s, p %g rad/s, wg %g m/s\n", cfg, pt.tef_deg,
               pt.lef_deg, pt.alpha_deg, pt.speed_m_s, pt.p_rad_s, pt.wg_m_s);
        printf("status          %s (%d iterations, relative residual %.3e)\n", sname, r.iterations, r.residual);
        printf("lift            %12.6g N      (semi-wing)\n", r.lift_N);
        printf("M               %12.6g N m    (about body x at the root, + for upward lift)\n", r.M_Nm);
        printf("pitch           %12.6g N m    (about body y at the root EA point, + nose up)\n", r.pitch_Nm);
        printf("tip deflection  %12.6g m\n", r.tip_w_m);
        printf("tip twist       %12.6g deg    (streamwise, + nose up)\n", r.tip_twist_deg);
        printf("dlift/dtef      %12.6g N/rad       dM/dtef   %12.6g N m/rad\n", r.dlift_dtef, r.dM_dtef);
        printf("dlift/dlef      %12.6g N/rad       dM/dlef   %12.6g N m/rad\n", r.dlift_dlef, r.dM_dlef);
        printf("dlift/dp        %12.6g N s/rad     dM/dp     %12.6g N m s/rad\n", r.dlift_dp, r.dM_dp);
        printf("dlift/dalpha    %12.6g N/rad       dM/dalpha %12.6g N m/rad\n", r.dlift_dalpha, r.dM_dalpha);
    }
    if (fflush(stdout) != 0) {
        saw_error_set(&err, SAW_E_IO, "stdout: write failed");
        status = 1;
    } else if (r.status == SAW_AERO_DIVERGED || r.status == SAW_AERO_NOT_CONVERGED) {
        saw_error_set(&err, SAW_E_NOCONV, "%s at V = %g m/s (%d iterations, residual %.3g)", sname,
                      pt.speed_m_s, r.iterations, r.residual);
        status = 1;
    }

done:
    if (status)
        fprintf(stderr, NAME ": %s\n", err.msg);
    saw_aero_solver_free(s);
    saw_aero_model_free(m);
    saw_config_free(w);
    free(w);
    return status;
}
