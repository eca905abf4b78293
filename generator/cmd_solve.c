/* cmd_solve.c -- saw-gen solve (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_gen_cmd_solve(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-gen solve: not built yet\n");
    return 2;
}
