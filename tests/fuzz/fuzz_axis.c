/*
 * fuzz_axis.c -- libFuzzer target: the grid/axis syntax (saw_config_parse_axis),
 * "start:step:stop" or a strictly increasing list. An accepted axis must satisfy the
 * header's contract: 1..SAW_CONFIG_MAX_AXIS finite, strictly increasing breakpoints.
 */
#include "fuzz_common.h"

#include <math.h>

#include "saw/config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *spec = fuzz_text(data, size);
    static saw_axis ax; /* 4 kB; static is fine: libFuzzer runs one input at a time */
    saw_error err = {0};
    if (saw_config_parse_axis(&ax, spec, "fuzz_axis", &err) == SAW_OK) {
        if (ax.n < 1 || ax.n > SAW_CONFIG_MAX_AXIS)
            abort();
        for (int i = 0; i < ax.n; i++)
            if (!isfinite(ax.v[i]) || (i > 0 && !(ax.v[i] > ax.v[i - 1])))
                abort();
    } else if (err.msg[0] == '\0') {
        abort(); /* (the message quotes the spec, so a spec with a newline -- impossible
                    from an INI value -- may make it two lines: not checked here) */
    }
    free(spec);
    return 0;
}
