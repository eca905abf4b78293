/*
 * cmd_lookup.c -- saw-sim lookup: interpolate a table at points read as CSV from stdin
 * (tef_deg,lef_deg,alpha_deg,speed_m_s per row) and write every output per row as CSV.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "saw/table.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: saw-sim lookup TABLE.h5 [--config FILE] [--refuse] [--json] < points.csv\n"
            "\n"
            "Read rows 'tef_deg,lef_deg,alpha_deg,speed_m_s' ([deg],[deg],[deg],[m/s]) from\n"
            "stdin (an optional header line, blank lines and lines starting with '#' are\n"
            "skipped) and write, per row, the four inputs, every output of the table\n"
            "(multilinear interpolation; names and units: saw-sim info TABLE) and a 'flags'\n"
            "column: bits 0-3 clamped on tef/lef/alpha/speed, bit 8 a non-converged corner\n"
            "(outputs NaN). Numbers are written with 17 significant digits.\n"
            "\n"
            "  -c, --config FILE  refuse a stale table (generated from another config)\n"
            "      --refuse       a point outside the grid is an error (default: clamp it to\n"
            "                     the grid, flag the row and report the count on stderr)\n"
            "      --json         write a JSON array of objects instead of CSV\n"
            "  -h, --help         this help\n"
            "\n"
            "Exit status: 0 ok, 1 a point refused (--refuse), 2 bad usage, table or row.\n");
}

/* Parse "a,b,c,d" (spaces allowed) into x; returns 1 on success. */
static int parse_row(char *line, double x[SAW_TABLE_NAXES])
{
    char *p = line;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        char *end;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(v))
            return 0;
        while (*end == ' ' || *end == '\t')
            end++;
        if (a < SAW_TABLE_NAXES - 1) {
            if (*end != ',')
                return 0;
            end++;
        }
        x[a] = v;
        p = end;
    }
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')
        p++;
    return *p == '\0';
}

int saw_sim_cmd_lookup(int argc, char **argv)
{
    static const struct option longopts[] = {{"config", required_argument, NULL, 'c'},
                                             {"refuse", no_argument, NULL, 'r'},
                                             {"json", no_argument, NULL, 'j'},
                                             {"help", no_argument, NULL, 'h'},
                                             {NULL, 0, NULL, 0}};
    const char *config = NULL;
    int refuse = 0, json = 0, ch;
    optind = 1;
    while ((ch = getopt_long(argc, argv, "c:h", longopts, NULL)) != -1) {
        switch (ch) {
        case 'c':
            config = optarg;
            break;
        case 'r':
            refuse = 1;
            break;
        case 'j':
            json = 1;
            break;
        case 'h':
            usage(stdout);
            return 0;
        default:
            fprintf(stderr, "saw-sim lookup: bad option (try saw-sim lookup --help)\n");
            return 2;
        }
    }
    if (optind != argc - 1) {
        fprintf(stderr, "saw-sim lookup: expected one TABLE.h5 argument (try --help)\n");
        return 2;
    }
    const char *path = argv[optind];
    saw_error err;
    saw_error_clear(&err);
    saw_table *t = NULL;
    int rc = saw_table_load_for_config(&t, path, config, &err);
    if (rc != SAW_OK) {
        fprintf(stderr, "saw-sim lookup: %s\n", err.msg);
        return rc == SAW_E_NOMEM ? 1 : 2; /* a table that cannot be used is bad input */
    }
    const saw_table_column *cols = saw_table_columns();
    if (!json) {
        printf("tef_deg,lef_deg,alpha_deg,speed_m_s");
        for (int k = 0; k < SAW_TABLE_NOUT; k++)
            printf(",%s", cols[k].name);
        printf(",flags\n");
    } else {
        printf("[");
    }

    saw_table_cursor cur;
    saw_table_cursor_init(&cur, refuse);
    char buf[4096];
    long lineno = 0, rows = 0, clamped_rows = 0;
    int status = 0, first_data = 1;
    while (fgets(buf, sizeof buf, stdin)) {
        lineno++;
        size_t len = strlen(buf);
        if (len == sizeof buf - 1 && buf[len - 1] != '\n') {
            fprintf(stderr, "saw-sim lookup: <stdin>:%ld: line too long\n", lineno);
            status = 2;
            break;
        }
        char *s = buf;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == '\0' || *s == '\n' || *s == '\r' || *s == '#')
            continue;
        double x[SAW_TABLE_NAXES];
        if (!parse_row(s, x)) {
            /* A header is allowed as the first non-blank line only. */
            if (first_data && strncmp(s, "tef_deg", 7) == 0) {
                first_data = 0;
                continue;
            }
            s[strcspn(s, "\r\n")] = '\0';
            fprintf(stderr,
                    "saw-sim lookup: <stdin>:%ld: expected 4 numbers "
                    "tef_deg,lef_deg,alpha_deg,speed_m_s, got '%s'\n",
                    lineno, s);
            status = 2;
            break;
        }
        first_data = 0;
        double out[SAW_TABLE_NOUT];
        int f = saw_table_interp(t, &cur, x, out);
        if (f < 0) {
            fprintf(stderr,
                    "saw-sim lookup: <stdin>:%ld: point (%g, %g, %g, %g) %s the grid "
                    "(tef %g..%g, lef %g..%g, alpha %g..%g deg, V %g..%g m/s)\n",
                    lineno, x[0], x[1], x[2], x[3], isnan(x[0] + x[1] + x[2] + x[3]) ? "is not in" : "is outside",
                    saw_table_axis(t, 0)[0], saw_table_axis(t, 0)[saw_table_axis_len(t, 0) - 1],
                    saw_table_axis(t, 1)[0], saw_table_axis(t, 1)[saw_table_axis_len(t, 1) - 1],
                    saw_table_axis(t, 2)[0], saw_table_axis(t, 2)[saw_table_axis_len(t, 2) - 1],
                    saw_table_axis(t, 3)[0], saw_table_axis(t, 3)[saw_table_axis_len(t, 3) - 1]);
            status = 1;
            break;
        }
        if (f & 0xf)
            clamped_rows++;
        if (json) {
            printf("%s\n {\"tef_deg\": %.17g, \"lef_deg\": %.17g, \"alpha_deg\": %.17g, "
                   "\"speed_m_s\": %.17g",
                   rows ? "," : "", x[0], x[1], x[2], x[3]);
            for (int k = 0; k < SAW_TABLE_NOUT; k++) {
                if (isfinite(out[k]))
                    printf(", \"%s\": %.17g", cols[k].name, out[k]);
                else
                    printf(", \"%s\": null", cols[k].name);
            }
            printf(", \"flags\": %d}", f);
        } else {
            printf("%.17g,%.17g,%.17g,%.17g", x[0], x[1], x[2], x[3]);
            for (int k = 0; k < SAW_TABLE_NOUT; k++)
                printf(",%.17g", out[k]);
            printf(",%d\n", f);
        }
        rows++;
    }
    if (json)
        printf("\n]\n");
    if (status == 0 && ferror(stdin)) {
        fprintf(stderr, "saw-sim lookup: <stdin>: read error: %s\n", strerror(errno));
        status = 2;
    }
    if (status == 0 && (clamped_rows || cur.bad_cells))
        fprintf(stderr,
                "saw-sim lookup: %ld of %ld rows clamped to the grid (tef %llu, lef %llu, "
                "alpha %llu, speed %llu); %llu rows touched a non-converged node (NaN)\n",
                clamped_rows, rows, (unsigned long long)cur.clamped[0],
                (unsigned long long)cur.clamped[1], (unsigned long long)cur.clamped[2],
                (unsigned long long)cur.clamped[3], (unsigned long long)cur.bad_cells);
    if (fflush(stdout) != 0 && status == 0) {
        fprintf(stderr, "saw-sim lookup: <stdout>: write error: %s\n", strerror(errno));
        status = 1;
    }
    saw_table_free(t);
    return status;
}
