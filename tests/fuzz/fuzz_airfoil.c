/*
 * fuzz_airfoil.c -- libFuzzer target: the Selig .dat reader (saw_airfoil_load on a file
 * holding the input, see fuzz_common.h), then the re-panelling the section module applies
 * to every accepted contour (with a node fixed at a hinge, as for a hinged surface).
 */
#include "fuzz_common.h"

#include <math.h>

#include "saw/airfoil.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    saw_airfoil af, out;
    saw_error err = {0};
    if (saw_airfoil_load(&af, path, &err) == SAW_OK) {
        double hinge = 0.75;
        if (saw_airfoil_repanel_fixed(&af, 80, &hinge, 1, &out, &err) == SAW_OK) {
            for (int i = 0; i < out.n; i++)
                if (!isfinite(out.x[i]) || !isfinite(out.y[i]))
                    abort();
            saw_airfoil_free(&out);
        }
        saw_airfoil_free(&af);
    } else if (err.msg[0] == '\0' || strchr(err.msg, '\n')) {
        abort();
    }
    return 0;
}
