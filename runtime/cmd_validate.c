/* cmd_validate.c -- saw-sim validate (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_sim_cmd_validate(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-sim validate: not built yet\n");
    return 2;
}
