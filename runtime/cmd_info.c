/*
 * cmd_info.c -- saw-sim info: describe a table (axes, outputs, units, provenance, status
 * counts), after the loader's full validation. Optionally checks it against a config.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cmd.h"
#include "saw/cli.h"
#include "saw/table.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: saw-sim info TABLE.h5 [--config FILE] [--json]\n"
            "\n"
            "Load and validate a table and describe it: axes (points, range, spacing, units),\n"
            "outputs (units, description), provenance attributes, aircraft constants, and how\n"
            "many points converged, did not converge, diverged or stalled.\n"
            "\n"
            "  -c, --config FILE  refuse the table if it was not generated from this config\n"
            "                     (its canonical SHA-256 differs: stale)\n"
            "      --json         one JSON object on stdout\n"
            "  -h, --help         this help\n"
            "\n"
            "Exit status: 0 ok, 2 bad usage, or a table/config that cannot be used.\n");
}

/* Length of the valid UTF-8 sequence at s that is printable (not a C1 control U+0080..
 * U+009F), or 0: overlong forms, surrogates and code points past U+10FFFF are invalid. */
static int utf8_printable(const unsigned char *s)
{
    unsigned c = s[0], cp;
    int n;
    if (c >= 0xc2 && c <= 0xdf)
        n = 2, cp = c & 0x1f;
    else if (c >= 0xe0 && c <= 0xef)
        n = 3, cp = c & 0x0f;
    else if (c >= 0xf0 && c <= 0xf4)
        n = 4, cp = c & 0x07;
    else
        return 0;
    for (int i = 1; i < n; i++) {
        if ((s[i] & 0xc0) != 0x80)
            return 0;
        cp = cp << 6 | (s[i] & 0x3f);
    }
    static const unsigned min[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < min[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff) || cp <= 0x9f)
        return 0;
    return n;
}

/* Print text read from the table so that it cannot drive the terminal (ANSI escape
 * sequences, title changes, erased lines): control characters, backslashes and bytes that
 * are not printable UTF-8 are written as \n, \t, \\ or \xNN. */
static void put_clean(FILE *f, const char *text)
{
    for (const unsigned char *s = (const unsigned char *)text; *s;) {
        int n = *s >= 0x80 ? utf8_printable(s) : 0;
        if (n > 0) {
            fwrite(s, 1, (size_t)n, f);
            s += n;
            continue;
        }
        if (*s == '\\')
            fputs("\\\\", f);
        else if (*s == '\n')
            fputs("\\n", f);
        else if (*s == '\t')
            fputs("\\t", f);
        else if (*s < 0x20 || *s >= 0x7f)
            fprintf(f, "\\x%02x", *s);
        else
            fputc(*s, f);
        s++;
    }
}

static const char *const status_names[4] = {"converged", "not_converged", "diverged", "stalled"};

/* The wing's flutter speed as the sweep recorded it (the runtime's envelope guard). */
static void flutter_text(const saw_table *t)
{
    double vf = saw_table_attr_num(t, "flutter_speed_m_s");
    double vmax = saw_table_attr_num(t, "flutter_v_max_m_s");
    printf("\nflutter (p-k, docs/flutter.md):\n");
    if (isnan(vf))
        printf("  unknown (the table records no flutter speed)\n");
    else if (isinf(vf))
        printf("  none below %.4g m/s\n", vmax);
    else
        printf("  flutter_speed_m_s  %.4f\n  flutter_frequency_hz %.4f (branch of mode %.0f, "
               "%.0f modes)\n",
               vf, saw_table_attr_num(t, "flutter_frequency_hz"),
               saw_table_attr_num(t, "flutter_mode"), saw_table_attr_num(t, "flutter_modes"));
}

int saw_sim_cmd_info(int argc, char **argv)
{
    static const struct option longopts[] = {{"config", required_argument, NULL, 'c'},
                                             {"json", no_argument, NULL, 'j'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *config = NULL;
    int json = 0, ch;
    optind = 1;
    while ((ch = getopt_long(argc, argv, "c:h", longopts, NULL)) != -1) {
        switch (ch) {
        case 'c':
            config = optarg;
            break;
        case 'j':
            json = 1;
            break;
        case 'h':
            usage(stdout);
            return 0;
        default:
            fprintf(stderr, "saw-sim info: bad option (try saw-sim info --help)\n");
            return 2;
        }
    }
    if (optind != argc - 1) {
        fprintf(stderr, "saw-sim info: expected one TABLE.h5 argument (try --help)\n");
        return 2;
    }
    const char *path = argv[optind];
    saw_error err;
    saw_error_clear(&err);
    saw_table *t = NULL;
    int rc = saw_table_load_for_config(&t, path, config, &err);
    if (rc != SAW_OK) {
        fprintf(stderr, "saw-sim info: %s\n", err.msg);
        return rc == SAW_E_NOMEM ? 1 : 2; /* a table that cannot be used is bad input */
    }

    long nn = saw_table_nodes(t), count[4] = {0, 0, 0, 0};
    long it_min = -1, it_max = 0;
    double it_sum = 0;
    const int32_t *st = saw_table_status(t), *its = saw_table_iterations(t);
    for (long i = 0; i < nn; i++) {
        count[st[i]]++; /* loader guarantees 0..3 */
        if (it_min < 0 || its[i] < it_min)
            it_min = its[i];
        if (its[i] > it_max)
            it_max = its[i];
        it_sum += its[i];
    }
    const saw_table_column *cols = saw_table_columns();
    const char *provenance[] = {"generator_version", "created_utc",  "config_sha256",
                                "solver_method",     "solver_tol",   "solver_max_iter",
                                "solver_panels",     "warm_start",   "threads",
                                "wall_time_s"};
    const char *aircraft[] = {"S_m2", "b_m", "Ixx_kgm2", "rho_kg_m3", "mass_kg"};
    const int nprov = (int)(sizeof provenance / sizeof provenance[0]);
    const int nair = (int)(sizeof aircraft / sizeof aircraft[0]);

    if (json) {
        printf("{\"path\": ");
        saw_cli_json_str(stdout, path);
        printf(", \"schema_version\": %d, \"nodes\": %ld, \"axes\": [", SAW_TABLE_SCHEMA_VERSION,
               nn);
        for (int a = 0; a < SAW_TABLE_NAXES; a++) {
            const double *v = saw_table_axis(t, a);
            int n = saw_table_axis_len(t, a);
            printf("%s{\"name\": \"%s\", \"units\": \"%s\", \"n\": %d, \"uniform\": %s, "
                   "\"values\": [",
                   a ? ", " : "", saw_table_axis_names[a], saw_table_axis_units[a], n,
                   saw_table_axis_uniform(t, a) ? "true" : "false");
            for (int i = 0; i < n; i++) {
                printf("%s", i ? ", " : "");
                saw_cli_json_num(stdout, v[i], 17);
            }
            printf("]}");
        }
        printf("], \"outputs\": [");
        for (int k = 0; k < SAW_TABLE_NOUT; k++) {
            printf("%s{\"name\": \"%s\", \"units\": ", k ? ", " : "", cols[k].name);
            saw_cli_json_str(stdout, cols[k].units);
            printf(", \"description\": ");
            saw_cli_json_str(stdout, cols[k].description);
            printf("}");
        }
        printf("], \"status\": {");
        for (int s = 0; s < 4; s++)
            printf("%s\"%s\": %ld", s ? ", " : "", status_names[s], count[s]);
        printf("}, \"iterations\": {\"min\": %ld, \"mean\": %.6g, \"max\": %ld}",
               it_min, nn ? it_sum / (double)nn : 0.0, it_max);
        printf(", \"attributes\": {");
        for (int i = 0; i < saw_table_attr_count(t); i++) {
            const char *nm = saw_table_attr_name(t, i);
            printf("%s", i ? ", " : "");
            saw_cli_json_str(stdout, nm); /* names come from the file: escaped too */
            printf(": ");
            const char *s = saw_table_attr(t, nm);
            if (s)
                saw_cli_json_str(stdout, s);
            else
                saw_cli_json_num(stdout, saw_table_attr_num(t, nm), 17);
        }
        double vf = saw_table_attr_num(t, "flutter_speed_m_s");
        printf("}, \"flutter\": {\"speed_m_s\": ");
        if (isinf(vf))
            printf("\"none\"");
        else
            saw_cli_json_num(stdout, vf, 10);
        printf(", \"frequency_hz\": ");
        saw_cli_json_num(stdout, saw_table_attr_num(t, "flutter_frequency_hz"), 10);
        printf(", \"mode\": ");
        saw_cli_json_num(stdout, saw_table_attr_num(t, "flutter_mode"), 10);
        printf(", \"v_max_m_s\": ");
        saw_cli_json_num(stdout, saw_table_attr_num(t, "flutter_v_max_m_s"), 10);
        printf("}}\n");
    } else {
        printf("table ");
        put_clean(stdout, path);
        printf(" (schema %d, %ld nodes)\n\naxes:\n", SAW_TABLE_SCHEMA_VERSION, nn);
        for (int a = 0; a < SAW_TABLE_NAXES; a++) {
            const double *v = saw_table_axis(t, a);
            int n = saw_table_axis_len(t, a);
            char name[32];
            snprintf(name, sizeof name, "grid_%s", saw_table_axis_names[a]);
            const char *spec = saw_table_attr(t, name);
            printf("  %-10s %4d points  %g .. %g %-4s %-12s ", saw_table_axis_names[a], n, v[0],
                   v[n - 1], saw_table_axis_units[a],
                   saw_table_axis_uniform(t, a) ? "uniform" : "non-uniform");
            put_clean(stdout, spec ? spec : "");
            putchar('\n');
        }
        printf("\noutputs (per node, in this order):\n");
        for (int k = 0; k < SAW_TABLE_NOUT; k++)
            printf("  %-16s [%s] %s\n", cols[k].name, cols[k].units, cols[k].description);
        printf("\nstatus: %ld converged, %ld not converged, %ld diverged, %ld stalled\n",
               count[0], count[1], count[2], count[3]);
        printf("iterations: min %ld, mean %.2f, max %ld\n", it_min,
               nn ? it_sum / (double)nn : 0.0, it_max);
        printf("\nprovenance:\n");
        for (int i = 0; i < nprov; i++) {
            const char *s = saw_table_attr(t, provenance[i]);
            double x = saw_table_attr_num(t, provenance[i]);
            if (s) {
                printf("  %-18s ", provenance[i]);
                put_clean(stdout, s);
                putchar('\n');
            } else if (!isnan(x))
                printf("  %-18s %.10g\n", provenance[i], x);
        }
        const char *text = saw_table_attr(t, "config_text");
        printf("  %-18s %zu bytes (saw-sim info --json shows it)\n", "config_text",
               text ? strlen(text) : 0);
        printf("\naircraft constants of the derived columns:\n");
        for (int i = 0; i < nair; i++)
            printf("  %-18s %.10g\n", aircraft[i], saw_table_attr_num(t, aircraft[i]));
        flutter_text(t);
    }
    saw_table_free(t);
    return 0;
}
