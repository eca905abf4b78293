/* cmd_lookup.c -- saw-sim lookup (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_sim_cmd_lookup(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-sim lookup: not built yet\n");
    return 2;
}
