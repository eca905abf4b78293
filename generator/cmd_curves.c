/* cmd_curves.c -- saw-gen curves (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_gen_cmd_curves(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-gen curves: not built yet\n");
    return 2;
}
