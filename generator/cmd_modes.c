/* cmd_modes.c -- saw-gen modes (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_gen_cmd_modes(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-gen modes: not built yet\n");
    return 2;
}
