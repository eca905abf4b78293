/* cmd_speeds.c -- saw-gen speeds (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_gen_cmd_speeds(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-gen speeds: not built yet\n");
    return 2;
}
