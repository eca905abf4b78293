/* cmd_info.c -- saw-sim info (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_sim_cmd_info(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-sim info: not built yet\n");
    return 2;
}
