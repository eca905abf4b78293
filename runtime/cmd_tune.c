/* cmd_tune.c -- saw-sim tune (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_sim_cmd_tune(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-sim tune: not built yet\n");
    return 2;
}
