/*
 * fuzz_table.c -- libFuzzer target: the HDF5 table loader (saw_table_load) on mutated
 * copies of a real small table (corpus/table/, made by `saw-gen sweep`; see README). A
 * table that loads is then queried inside, at the edges of and outside its grid, and its
 * attributes read: everything the loader accepted must be safe to use. The input goes to a
 * tmpfs file (HDF5 cannot open a memfd, see fuzz_common.h).
 */
#include "fuzz_common.h"

#include <math.h>

#include "saw/table.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_tmpfs_file(data, size);
    saw_table *t = NULL;
    saw_error err = {0};
    if (saw_table_load(&t, path, NULL, &err) != SAW_OK) {
        if (t != NULL || err.msg[0] == '\0' || strchr(err.msg, '\n'))
            abort();
        return 0;
    }
    double lo[SAW_TABLE_NAXES], hi[SAW_TABLE_NAXES];
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        int n = saw_table_axis_len(t, a);
        const double *v = saw_table_axis(t, a);
        if (n < 1)
            abort();
        lo[a] = v[0], hi[a] = v[n - 1];
    }
    saw_table_cursor c;
    saw_table_cursor_init(&c, 0);
    double x[SAW_TABLE_NAXES], out[SAW_TABLE_NOUT];
    for (int k = 0; k < 7; k++) { /* below, at, inside (3), at and above the grid */
        static const double f[7] = {-0.5, 0.0, 0.25, 0.5, 0.75, 1.0, 1.5};
        for (int a = 0; a < SAW_TABLE_NAXES; a++)
            x[a] = lo[a] + f[(k + a) % 7] * (hi[a] - lo[a]);
        if (saw_table_interp(t, &c, x, out) < 0)
            abort(); /* clamping cursor: never refuses a finite query */
    }
    saw_table_cursor_init(&c, 1);
    x[0] = NAN;
    if (saw_table_interp(t, &c, x, out) != SAW_E_DOMAIN)
        abort();
    for (int i = 0; i < saw_table_attr_count(t); i++) {
        const char *name = saw_table_attr_name(t, i);
        if (!name)
            abort();
        (void)saw_table_attr(t, name);
        (void)saw_table_attr_num(t, name);
    }
    saw_table_free(t);
    return 0;
}
