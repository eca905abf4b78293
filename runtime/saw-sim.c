/*
 * saw-sim -- the runtime program: table-driven roll simulation, Monte Carlo, validation.
 */
#include <stdio.h>
#include <string.h>

#include "cmd.h"
#include "saw/cli.h"

static const struct {
    const char *name;
    int (*fn)(int, char **);
    const char *help;
} cmds[] = {
    {"info", saw_sim_cmd_info, "describe a table: axes, outputs, units, provenance"},
    {"lookup", saw_sim_cmd_lookup, "interpolate a table at CSV points read from stdin"},
    {"run", saw_sim_cmd_run, "closed-loop roll simulation of a scenario"},
    {"mc", saw_sim_cmd_mc, "Monte Carlo gust runs of a scenario"},
    {"validate", saw_sim_cmd_validate, "table against direct solves"},
    {"tune", saw_sim_cmd_tune, "optimize the PID gains of a scenario"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: saw-sim <command> [options]   (saw-sim <command> --help)\n\ncommands:\n");
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        fprintf(f, "  %-8s %s\n", cmds[i].name, cmds[i].help);
}

int main(int argc, char **argv)
{
    saw_cli_init();
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        if (!strcmp(argv[1], cmds[i].name))
            return cmds[i].fn(argc - 1, argv + 1);
    fprintf(stderr, "saw-sim: unknown command '%s' (try saw-sim --help)\n", argv[1]);
    return 2;
}
