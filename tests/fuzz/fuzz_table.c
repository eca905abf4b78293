/*
 * fuzz_table.c -- libFuzzer target: the table loader (saw_table_load) on mutated copies of a
 * real small table (corpus/table/, made by `saw-gen sweep`; see README). A table that loads
 * is then queried inside, at the edges of and outside its grid, and its attributes read:
 * everything the loader accepted must be safe to use. The input goes to a tmpfs file (the
 * loader takes a path; see fuzz_common.h).
 *
 * Two modes, by the input's length (docs/tables.md "Integrity"):
 *  - even: the input is stamped first (saw_table_stamp: the integrity header with a valid
 *    SHA-256 of the mutated bytes), as a deliberate editor could, so the fuzzer reaches
 *    what lies behind the digest: the superblock check, the object-header walk, HDF5's
 *    parser and the structural and value checks;
 *  - odd: the input is loaded as it is, which exercises the header parser and the digest
 *    (a mutation there is refused before HDF5 sees the file).
 */
#include "fuzz_common.h"

#include <math.h>

#include "saw/table.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t *copy = malloc(size ? size : 1);
    if (!copy)
        abort();
    memcpy(copy, data, size);
    saw_error err = {0};
    if (size % 2 == 0)
        (void)saw_table_stamp(copy, size, &err); /* refused when there is no HDF5 after 512 B */
    const char *path = fuzz_tmpfs_file(copy, size);
    free(copy);
    saw_table *t = NULL;
    saw_error_clear(&err);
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
