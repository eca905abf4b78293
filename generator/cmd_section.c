/*
 * cmd_section.c -- saw-gen section: the 2-D panel method for one section with its LE/TE
 * surfaces (docs/theory.md §2). One row per angle of attack: alpha, Cl, Cm about c/4, Cm about
 * --moment-xc; --cp writes the panel pressures, --json one JSON document.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "saw/cli.h"
#include "saw/io.h"
#include "saw/section.h"

#define PI 3.14159265358979323846
#define MAX_ALPHAS 100001

static void help(FILE *f)
{
    fprintf(f,
            "usage: saw-gen section [options]\n"
            "2-D inviscid linear-vorticity panel method (Kutta condition) for a section with\n"
            "seamless (smooth) or hinged LE/TE control surfaces; coefficients per unit chord,\n"
            "Cl + up, Cm + nose up, moments about points on the chord line.\n\n"
            "  --airfoil SPEC       NACAxxxx, NACAxxxxx (add -blunt for the open TE) or a Selig\n"
            "                       .dat file (default NACA0012)\n"
            "  --panels N           nodes after re-panelling (N - 1 panels), clustered at LE and\n"
            "                       TE; 0 keeps a file's points (default 160)\n"
            "  --frame file|chord   frame of a .dat file: its own x-axis, translated and scaled\n"
            "                       (file, default, as XFOIL takes it), or its chord line from\n"
            "                       the spline LE to the TE rotated onto the x-axis (chord);\n"
            "                       NACA sections always use their defining chord frame\n"
            "  --alpha-deg A|A0:STEP:A1  [deg] angle(s) of attack (default 0)\n"
            "  --tef-deg D          [deg] TE surface deflection, > 0 trailing edge down (default 0)\n"
            "  --lef-deg D          [deg] LE surface deflection, > 0 leading edge down (default 0)\n"
            "  --te-hinge-xc X      [-] TE hinge, chord fraction (default 0.75)\n"
            "  --le-hinge-xc X      [-] LE hinge, chord fraction (default 0.15)\n"
            "  --shape smooth|hinged  both surfaces' shape (default smooth)\n"
            "  --moment-xc X        [-] moment reference on the chord line (default 0.25)\n"
            "  --cp FILE.csv        write alpha_deg,x,y,cp per panel mid-point and angle\n"
            "  --json               one JSON document instead of the table\n"
            "  --help               this text\n");
}

static int fail(int code, const char *msg)
{
    fprintf(stderr, "saw-gen section: %s\n", msg);
    return code;
}

/* "A" or "A0:STEP:A1" into count angles a0 + k step. */
static int parse_alpha(const char *s, double *a0, double *step, int *count, saw_error *err)
{
    char buf[256], *p1, *p2;
    if (strlen(s) >= sizeof buf)
        return saw_error_set(err, SAW_E_INVAL, "--alpha-deg: too long");
    strcpy(buf, s);
    p1 = strchr(buf, ':');
    if (!p1) {
        *step = 0.0, *count = 1;
        return saw_cli_double("--alpha-deg", buf, a0, err);
    }
    *p1++ = '\0';
    p2 = strchr(p1, ':');
    if (!p2)
        return saw_error_set(err, SAW_E_INVAL, "--alpha-deg: expected A or A0:STEP:A1, got '%s'", s);
    *p2++ = '\0';
    double a1;
    if (saw_cli_double("--alpha-deg A0", buf, a0, err) ||
        saw_cli_double("--alpha-deg STEP", p1, step, err) ||
        saw_cli_double("--alpha-deg A1", p2, &a1, err))
        return SAW_E_INVAL;
    if (*step == 0.0 || (a1 - *a0) / *step < 0)
        return saw_error_set(err, SAW_E_INVAL,
                             "--alpha-deg: STEP must be nonzero and lead from A0 to A1, got '%s'", s);
    double n = floor((a1 - *a0) / *step + 1e-9) + 1;
    if (n > MAX_ALPHAS)
        return saw_error_set(err, SAW_E_INVAL, "--alpha-deg: %.0f angles, at most %d", n, MAX_ALPHAS);
    *count = (int)n;
    return SAW_OK;
}

int saw_gen_cmd_section(int argc, char **argv)
{
    enum { O_AIRFOIL = 256, O_PANELS, O_ALPHA, O_TEF, O_LEF, O_TEH, O_LEH, O_SHAPE, O_MOM, O_CP,
           O_JSON, O_HELP, O_FRAME };
    static const struct option longopts[] = {
        {"airfoil", required_argument, 0, O_AIRFOIL}, {"panels", required_argument, 0, O_PANELS},
        {"alpha-deg", required_argument, 0, O_ALPHA}, {"tef-deg", required_argument, 0, O_TEF},
        {"lef-deg", required_argument, 0, O_LEF},     {"te-hinge-xc", required_argument, 0, O_TEH},
        {"le-hinge-xc", required_argument, 0, O_LEH}, {"shape", required_argument, 0, O_SHAPE},
        {"moment-xc", required_argument, 0, O_MOM},   {"cp", required_argument, 0, O_CP},
        {"json", no_argument, 0, O_JSON},             {"help", no_argument, 0, O_HELP},
        {"frame", required_argument, 0, O_FRAME},     {0, 0, 0, 0}};
    const char *spec = "NACA0012", *cp_path = NULL, *shape = "smooth", *frame = "file";
    double a0 = 0.0, astep = 0.0, xref = 0.25;
    int nalpha = 1, json = 0, c, rc = SAW_OK;
    saw_section_options o;
    saw_section_options_default(&o);
    saw_error err;
    saw_error_clear(&err);
    optind = 1;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1 && rc == SAW_OK) {
        switch (c) {
        case O_AIRFOIL: spec = optarg; break;
        case O_PANELS: rc = saw_cli_int("--panels", optarg, &o.panels, &err); break;
        case O_ALPHA: rc = parse_alpha(optarg, &a0, &astep, &nalpha, &err); break;
        case O_TEF: rc = saw_cli_double("--tef-deg", optarg, &o.tef_deg, &err); break;
        case O_LEF: rc = saw_cli_double("--lef-deg", optarg, &o.lef_deg, &err); break;
        case O_TEH: rc = saw_cli_double("--te-hinge-xc", optarg, &o.te_hinge_xc, &err); break;
        case O_LEH: rc = saw_cli_double("--le-hinge-xc", optarg, &o.le_hinge_xc, &err); break;
        case O_SHAPE: shape = optarg; break;
        case O_FRAME: frame = optarg; break;
        case O_MOM: rc = saw_cli_double("--moment-xc", optarg, &xref, &err); break;
        case O_CP: cp_path = optarg; break;
        case O_JSON: json = 1; break;
        case O_HELP: help(stdout); return 0;
        default:
            if (optopt)
                saw_error_set(&err, SAW_E_INVAL, "option needs a value or is unknown: %s (try --help)",
                              argv[optind - 1]);
            else
                saw_error_set(&err, SAW_E_INVAL, "unknown option %s (try --help)", argv[optind - 1]);
            rc = SAW_E_INVAL;
        }
    }
    if (rc)
        return fail(2, err.msg);
    if (optind < argc) {
        saw_error_set(&err, SAW_E_INVAL, "unexpected argument '%s' (try --help)", argv[optind]);
        return fail(2, err.msg);
    }
    if (!strcmp(shape, "smooth"))
        o.te_shape = o.le_shape = SAW_SECTION_SMOOTH;
    else if (!strcmp(shape, "hinged"))
        o.te_shape = o.le_shape = SAW_SECTION_HINGED;
    else {
        saw_error_set(&err, SAW_E_INVAL, "--shape: must be smooth or hinged, got '%s'", shape);
        return fail(2, err.msg);
    }
    int frame_id = SAW_AIRFOIL_FRAME_FILE;
    if (!strcmp(frame, "chord"))
        frame_id = SAW_AIRFOIL_FRAME_CHORD;
    else if (strcmp(frame, "file")) {
        saw_error_set(&err, SAW_E_INVAL, "--frame: must be file or chord, got '%s'", frame);
        return fail(2, err.msg);
    }
    if (!(xref >= -1.0 && xref <= 2.0)) {
        saw_error_set(&err, SAW_E_INVAL, "--moment-xc: must be in [-1, 2], got %g", xref);
        return fail(2, err.msg);
    }
    if (cp_path && saw_io_check_output("--cp", cp_path, &spec, 1, &err))
        return fail(2, err.msg);
    saw_airfoil af;
    rc = saw_airfoil_load_frame(&af, spec, frame_id, &err);
    if (rc)
        return fail(rc == SAW_E_NOMEM ? 1 : 2, err.msg);
    saw_section *s = NULL;
    rc = saw_section_create(&s, &af, &o, &err);
    if (rc) {
        saw_airfoil_free(&af);
        return fail(rc == SAW_E_INVAL || rc == SAW_E_DOMAIN ? 2 : 1, err.msg);
    }
    int np = saw_section_npanels(s);
    if (cp_path) {
        saw_io_out out;
        double *buf = malloc((size_t)3 * np * sizeof *buf);
        rc = buf ? saw_io_out_begin(&out, cp_path, 1, &err)
                 : saw_error_set(&err, SAW_E_NOMEM, "out of memory");
        if (rc == SAW_OK) {
            fprintf(out.fp, "alpha_deg,x,y,cp\n");
            for (int k = 0; k < nalpha; k++) {
                double a = a0 + k * astep;
                saw_section_cp(s, a * PI / 180.0, buf, buf + np, buf + 2 * np);
                for (int j = 0; j < np; j++)
                    fprintf(out.fp, "%.10g,%.10g,%.10g,%.10g\n", a, buf[j], buf[np + j], buf[2 * np + j]);
            }
            rc = saw_io_out_commit(&out, &err);
        }
        free(buf);
        if (rc) { /* a path that cannot be created is bad input; a failed write is not */
            saw_section_free(s);
            saw_airfoil_free(&af);
            return fail(rc == SAW_E_IO && strstr(err.msg, "cannot create") ? 2 : 1, err.msg);
        }
    }
    double ac = saw_section_ac(s);
    if (json) {
        printf("{\"airfoil\": ");
        saw_cli_json_str(stdout, af.name);
        printf(", \"frame\": ");
        saw_cli_json_str(stdout, af.frame);
        printf(", \"nodes_requested\": %d, \"nodes\": %d, \"panels\": %d, \"tef_deg\": %.10g, "
               "\"lef_deg\": %.10g, \"te_hinge_xc\": %.10g, "
               "\"le_hinge_xc\": %.10g, \"shape\": \"%s\", \"moment_xc\": %.10g, \"ac_xc\": %.10g,\n"
               " \"rows\": [",
               o.panels, np + 1, np, o.tef_deg, o.lef_deg, o.te_hinge_xc, o.le_hinge_xc, shape, xref,
               ac);
    } else {
        printf("# %s: %d nodes, %d panels, TE %g deg at x/c %g, LE %g deg at x/c %g, %s; a.c. x/c = "
               "%.5f\n# frame: %s\n",
               af.name, np + 1, np, o.tef_deg, o.te_hinge_xc, o.lef_deg, o.le_hinge_xc, shape, ac,
               af.frame);
        printf("# %10s %12s %12s %12s\n", "alpha_deg", "cl", "cm_c4", "cm_ref");
    }
    for (int k = 0; k < nalpha; k++) {
        double a = a0 + k * astep;
        saw_section_coef cf;
        saw_section_eval(s, a * PI / 180.0, xref, &cf);
        if (json)
            printf("%s\n  {\"alpha_deg\": %.10g, \"cl\": %.10g, \"cl_alpha_per_rad\": %.10g, "
                   "\"cm_c4\": %.10g, \"cm_ref\": %.10g, \"cm_ref_alpha_per_rad\": %.10g}",
                   k ? "," : "", a, cf.cl, cf.cl_a, cf.cm_c4, cf.cm_ref, cf.cm_ref_a);
        else
            printf("  %10.4f %12.6f %12.6f %12.6f\n", a, cf.cl, cf.cm_c4, cf.cm_ref);
    }
    if (json)
        printf("\n ]}\n");
    saw_section_free(s);
    saw_airfoil_free(&af);
    return fflush(stdout) == 0 ? 0 : 1;
}
