/* solve.c -- a program outside saw's tree, built against the installed generator library
 * with `pkg-config --cflags --libs saw-gen` only (tools/test-install.sh): one direct
 * aeroelastic solve, lift and rolling moment printed with 17 significant digits. */
#include <stdio.h>
#include <stdlib.h>

#include <saw/wingmodel.h>

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: solve CONFIG.ini TEF LEF ALPHA V\n");
        return 2;
    }
    saw_error err;
    saw_error_clear(&err);
    saw_wingmodel *w = NULL;
    if (saw_wingmodel_load(&w, argv[1], &err) != SAW_OK) {
        fprintf(stderr, "solve: %s\n", err.msg);
        return 2;
    }
    double x[SAW_WM_NIN] = {0}, y[SAW_WM_NOUT], *out[SAW_WM_NOUT];
    const double *xp[SAW_WM_NIN];
    size_t stride[SAW_WM_NIN] = {0};
    for (int a = 0; a < SAW_WM_NIN; a++) {
        if (a < 4)
            x[a] = strtod(argv[2 + a], NULL);
        xp[a] = &x[a];
    }
    for (int k = 0; k < SAW_WM_NOUT; k++)
        out[k] = &y[k];
    int32_t status;
    int rc = saw_wingmodel_solve(w, 1, xp, stride, out, &status, NULL, NULL, &err);
    if (rc == SAW_OK)
        printf("%s %.17g %.17g\n", saw_aero_status_name(status), y[SAW_WM_LIFT], y[SAW_WM_M]);
    else
        fprintf(stderr, "solve: %s\n", err.msg);
    saw_wingmodel_free(w);
    return rc == SAW_OK ? 0 : 1;
}
