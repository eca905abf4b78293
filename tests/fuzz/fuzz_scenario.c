/*
 * fuzz_scenario.c -- libFuzzer target: the scenario parser (saw_scenario_parse) on
 * arbitrary text; an accepted scenario's time functions are then evaluated across its
 * duration (they index the parsed pieces) and must be finite.
 */
#include "fuzz_common.h"

#include <math.h>

#include "saw/scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    saw_scenario *s = calloc(1, sizeof *s);
    saw_error err = {0};
    if (!s)
        abort();
    if (saw_scenario_parse(s, text, "fuzz.ini", &err) == SAW_OK) {
        double vmin, vmax;
        saw_scenario_speed_range(s, &vmin, &vmax);
        if (!isfinite(vmin) || !isfinite(vmax) || vmin > vmax)
            abort();
        for (int k = 0; k <= 64; k++) {
            double t = s->duration_s * k / 64.0;
            if (!isfinite(saw_scenario_speed(s, t)) || !isfinite(saw_scenario_ref(s, t)))
                abort();
        }
        saw_scenario_free(s);
    } else if (err.msg[0] == '\0' || strchr(err.msg, '\n')) {
        abort();
    }
    saw_scenario_free(s);
    free(s);
    free(text);
    return 0;
}
