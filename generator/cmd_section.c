/* cmd_section.c -- saw-gen section (under construction). */
#include <stdio.h>

#include "cmd.h"

int saw_gen_cmd_section(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "saw-gen section: not built yet\n");
    return 2;
}
