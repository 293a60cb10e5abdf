/* The dva command: one function per subcommand, thin over libdva. */
#ifndef DVA_CLI_H
#define DVA_CLI_H

#include <stdio.h>

#include "dva/context.h"
#include "dva/optimise.h"
#include "dva/plot.h"
#include "dva/problem.h"

/* Exit statuses (README): 0 success, 1 failure while computing, 2 bad usage
 * or input. */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

typedef struct {
    const char *name;
    const char *summary;
    int (*run)(int argc, char **argv);
    void (*help)(FILE *out);
} cli_command;

/* All messages go through these: "dva: " prefix, stderr. cli_note is
 * silenced by cli_quiet. cli_cmd names the running command in messages
 * that are not a command's own (main sets it). */
extern int cli_quiet;
extern const char *cli_cmd;
void cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void cli_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void cli_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* A progress line on stderr, rewritten in place ("\r"); cli_progress_end
 * ends it with a newline when one is open. Every message ends it first, so
 * nothing is glued onto it. */
void cli_progress(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void cli_progress_end(void);

/* The joint and absorber names of p, for the plot functions' panels. */
void cli_plot_names(const dva_problem *p, const char **joints,
                    const char **absorbers);

/* The one-line note on what a plot function wrote (or how to render it). */
void cli_plot_note(const char *cmd, const dva_plot_files *files);

/* Exit status for a library status, printing ctx's message. */
int cli_fail(const dva_ctx *ctx);

/* Status-to-exit mapping without printing. */
int cli_exit_status(dva_status st);

/* Is argv[i] "-h"/"--help"? */
int cli_is_help(const char *arg);

/* Load the problem or print the error; returns 0 or an exit status. */
int cli_load(const char *path, dva_problem *p);
int cli_load_with(const char *path, const dva_override *ov, int n_ov,
                  dva_problem *p);

/* 0, or CLI_USAGE with a message when p's fatigue.method is rainflow: a
 * synthesised history per design allocates and takes seconds, too slow for
 * an optimiser's inner loop (cmd names the command). */
int cli_refuse_rainflow(const char *cmd, const dva_problem *p);

/* Value of option argv[*i] (advances *i), or NULL after an error. */
const char *cli_optarg(int argc, char **argv, int *i);

#define CLI_MAX_SET 32

/* Take "--set KEY=VALUE" at argv[*i] into ov[*n] (advances *i). Returns 1
 * when argv[*i] was --set, 0 when it was not, -1 after an error. */
int cli_take_set(int argc, char **argv, int *i, dva_override *ov, int *n);

/* Options shared by optimize, compare and pareto. */
typedef struct {
    const char *file, *dir;
    int json, quiet, resume, threads, max_rows;
    dva_override set[CLI_MAX_SET];
    int n_set;
} cli_opt_args;

dva_opt_options cli_opt_options(const cli_opt_args *a);
int cli_optimize_args(int argc, char **argv, cli_opt_args *a, const char *cmd);
/* out = dir/file (cut to n - 1 characters at worst). */
void cli_path(char *out, size_t n, const char *dir, const char *file);

/* -o DIR or results/<name>, created, locked for this run (a second run
 * into it gets exit 2) and cleared of a killed run's temporaries. */
int cli_output_dir(const dva_problem *p, const char *dir, char *out, size_t n);

/* The same lock and clearing for the directory of an output file (-o FILE
 * of frf and tune), which must exist. */
int cli_output_file(const char *file);
/* What one optimisation found, for compare (caller-owned). filled is 1
 * once the rest is set: an optimisation that failed leaves it 0. */
typedef struct {
    int filled, feasible;
    dva_problem *best;
    dva_analysis *analysis;
} cli_opt_outcome;

/* Optimise p, write DIR/best.cfg (when feasible), optimum.json, starts.csv,
 * print the report (print) and fill res (may be NULL). */
int cli_optimize_one(const dva_problem *p, const cli_opt_args *a,
                     const char *dir, int print, cli_opt_outcome *res);

/* The commands (name, summary, run, help), *n of them; cannot fail. */
const cli_command *cli_commands(size_t *n);
/* dva --help. */
void cli_help_main(FILE *out);

int cmd_help(int argc, char **argv);
void help_help(FILE *out);
int cmd_analyze(int argc, char **argv);
void help_analyze(FILE *out);
int cmd_frf(int argc, char **argv);
void help_frf(FILE *out);
int cmd_tune(int argc, char **argv);
void help_tune(FILE *out);
int cmd_optimize(int argc, char **argv);
void help_optimize(FILE *out);
int cmd_compare(int argc, char **argv);
void help_compare(FILE *out);
int cmd_pareto(int argc, char **argv);
void help_pareto(FILE *out);
int cmd_sweep(int argc, char **argv);
void help_sweep(FILE *out);
int cmd_spectrum(int argc, char **argv);
void help_spectrum(FILE *out);
int cmd_simulate(int argc, char **argv);
void help_simulate(FILE *out);

#endif
