/* cmd_sweep.c -- saw-gen sweep (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_gen_cmd_sweep(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-gen sweep: not built yet\n");
    return 2;
}
