/*
 * fuzz_config.c -- libFuzzer target: the wing config parser (saw_config_parse) on arbitrary
 * text. A config that parses must also yield its canonical text and hash (what tables
 * record), and a refused one must leave the struct zeroed with a one-line message.
 */
#include "fuzz_common.h"

#include "saw/config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = fuzz_text(data, size);
    saw_wing *w = calloc(1, sizeof *w); /* ~50 kB: keep it off the stack */
    saw_error err = {0};
    if (!w)
        abort();
    int rc = saw_config_parse(w, text, "fuzz.ini", &err);
    if (rc == SAW_OK) {
        char *canon = saw_config_canonical(w);
        char hex[65];
        if (!canon || saw_config_hash(w, hex, &err) != SAW_OK || strlen(hex) != 64)
            abort();
        free(canon);
        saw_config_free(w);
    } else {
        if (w->text != NULL || err.msg[0] == '\0' || strchr(err.msg, '\n'))
            abort(); /* contract: zeroed on failure, one-line message */
    }
    saw_config_free(w); /* idempotent */
    free(w);
    free(text);
    return 0;
}
