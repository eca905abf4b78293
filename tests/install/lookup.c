/* lookup.c -- a program outside saw's tree, built against the installed runtime library
 * with `pkg-config --cflags --libs saw-runtime` only (tools/test-install.sh): loads a
 * table, interpolates the points given on the command line in one batch call and prints
 * every output with 17 significant digits, as `saw-sim lookup` does. */
#include <stdio.h>
#include <stdlib.h>

#include <saw/table.h>

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: lookup TABLE.h5 TEF LEF ALPHA V\n");
        return 2;
    }
    saw_error err;
    saw_error_clear(&err);
    saw_table *t = NULL;
    if (saw_table_load(&t, argv[1], NULL, &err) != SAW_OK) {
        fprintf(stderr, "lookup: %s\n", err.msg);
        return 2;
    }
    double x[SAW_TABLE_NAXES], y[SAW_TABLE_NOUT], *out[SAW_TABLE_NOUT];
    const double *xp[SAW_TABLE_NAXES];
    size_t stride[SAW_TABLE_NAXES] = {0};
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        x[a] = strtod(argv[2 + a], NULL);
        xp[a] = &x[a];
    }
    for (int k = 0; k < SAW_TABLE_NOUT; k++)
        out[k] = &y[k];
    int32_t flags;
    saw_table_cursor c;
    saw_table_cursor_init(&c, 0);
    int rc = saw_table_interp_batch(t, &c, 1, xp, stride, out, &flags, NULL, &err);
    if (rc == SAW_OK) {
        printf("%.17g,%.17g,%.17g,%.17g", x[0], x[1], x[2], x[3]);
        for (int k = 0; k < SAW_TABLE_NOUT; k++)
            printf(",%.17g", y[k]);
        printf(",%d\n", flags);
    } else {
        fprintf(stderr, "lookup: %s\n", err.msg);
    }
    saw_table_free(t);
    return rc == SAW_OK ? 0 : 1;
}
