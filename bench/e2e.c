/* dva_e2e: wall time of whole processes, from spawn to exit.
 *
 *   dva_e2e RUNS NAME [VAR=VALUE...] COMMAND [ARG...] [-- NAME ...]...
 *
 * runs each COMMAND (PATH searched) RUNS times, the commands taking turns
 * (A B C A B C ...: a machine that slows down or speeds up part way
 * through moves every figure alike), their standard output and error to
 * /dev/null, VAR=VALUE added to the environment of that command alone.
 * For each it prints "NAME_ms median ms (min-max)". The clock starts before
 * posix_spawn and stops when waitpid returns: fork, exec, the dynamic
 * loader, the work and the kernel's teardown, what a user waits for. Exit
 * status 1 if a run could not start or did not exit 0, 2 on bad usage. */
#define _GNU_SOURCE
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define MAX_RUNS 1000
#define MAX_CMDS 16
#define MAX_ENV 512

typedef struct {
    const char *name;
    char **argv;          /* NULL-terminated, inside main's argv */
    char *envp[MAX_ENV];  /* its own VAR=VALUE first, then environ */
    double t[MAX_RUNS];
} command;

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One run; its wall time in ms, or -1. */
static double run_once(const command *c, const posix_spawn_file_actions_t *fa)
{
    pid_t pid;
    int status;
    double t0 = now_ms();
    if (posix_spawnp(&pid, c->argv[0], fa, NULL, c->argv, c->envp) != 0)
        return -1;
    if (waitpid(pid, &status, 0) != pid)
        return -1;
    double t = now_ms() - t0;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? t : -1;
}

/* The commands in argv[2..argc): "--" ends each; 0 on bad usage. */
static int parse(int argc, char **argv, command *cmd)
{
    int n = 0;
    for (int i = 2; i < argc; n++) {
        if (n == MAX_CMDS)
            return 0;
        command *c = &cmd[n];
        int ne = 0;
        c->name = argv[i++];
        while (i < argc && strchr(argv[i], '=') && argv[i][0] != '/'
               && ne < MAX_ENV - 1)
            c->envp[ne++] = argv[i++];
        c->argv = argv + i;
        while (i < argc && strcmp(argv[i], "--") != 0)
            i++;
        if (c->argv == argv + i) /* no command */
            return 0;
        if (i < argc)
            argv[i++] = NULL; /* the "--" ends this command's argv */
        for (char **e = environ; *e && ne < MAX_ENV - 1; e++)
            c->envp[ne++] = *e;
        c->envp[ne] = NULL;
    }
    return n;
}

int main(int argc, char **argv)
{
    static command cmd[MAX_CMDS];
    int runs = argc > 3 ? atoi(argv[1]) : 0, rc = 1;
    int n = runs >= 1 && runs <= MAX_RUNS ? parse(argc, argv, cmd) : 0;
    posix_spawn_file_actions_t fa;
    if (!n) {
        fprintf(stderr, "usage: dva_e2e RUNS(1-%d) NAME [VAR=VALUE...] "
                "COMMAND [ARG...] [-- NAME ...]... (at most %d commands)\n",
                MAX_RUNS, MAX_CMDS);
        return 2;
    }
    if (posix_spawn_file_actions_init(&fa) != 0)
        return 1;
    if (posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0)
        || posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0))
        goto done;
    for (int r = 0; r < runs; r++)
        for (int k = 0; k < n; k++)
            if ((cmd[k].t[r] = run_once(&cmd[k], &fa)) < 0) {
                fprintf(stderr, "dva_e2e: %s: run %d of %s failed (run it by "
                        "hand to see why)\n", cmd[k].name, r + 1,
                        cmd[k].argv[0]);
                goto done;
            }
    for (int k = 0; k < n; k++) {
        double *t = cmd[k].t;
        qsort(t, (size_t)runs, sizeof *t, cmp_double);
        double med = runs % 2 ? t[runs / 2]
                              : 0.5 * (t[runs / 2 - 1] + t[runs / 2]);
        printf("%s_ms %.2f ms (%.2f-%.2f)\n", cmd[k].name, med, t[0],
               t[runs - 1]);
    }
    rc = 0;
done:
    posix_spawn_file_actions_destroy(&fa);
    return rc;
}
