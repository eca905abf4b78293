/*
 * cmd.h -- the saw-sim subcommands (private to the program). Each takes the arguments after
 * the subcommand name (argv[0] = "saw-sim <name>") and returns the process exit status:
 * 0 success, 1 a failed computation, 2 bad usage or input.
 */
#ifndef SAW_SIM_CMD_H
#define SAW_SIM_CMD_H


int saw_sim_cmd_info(int argc, char **argv);
int saw_sim_cmd_lookup(int argc, char **argv);
int saw_sim_cmd_run(int argc, char **argv);
int saw_sim_cmd_mc(int argc, char **argv);
int saw_sim_cmd_validate(int argc, char **argv);
int saw_sim_cmd_tune(int argc, char **argv);

#endif
