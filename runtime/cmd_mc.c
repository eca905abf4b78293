/* cmd_mc.c -- saw-sim mc (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_sim_cmd_mc(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-sim mc: not built yet\n");
    return 2;
}
