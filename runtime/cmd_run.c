/* cmd_run.c -- saw-sim run (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_sim_cmd_run(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-sim run: not built yet\n");
    return 2;
}
