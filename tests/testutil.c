/* Helpers shared by the cmocka test programs: see testutil.h. */
#define _XOPEN_SOURCE 700 /* nftw */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "testutil.h"

/* ---- closeness --------------------------------------------------------- */

void tu_assert_close(double got, double want, double tol, const char *what)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("%s: got %.15g, want %.15g (diff %.3g, tol %.3g)", what, got,
                 want, got - want, tol);
}

void tu_assert_rel(double got, double want, double rel, const char *what)
{
    tu_assert_close(got, want, fabs(want) * rel, what);
}

/* ---- the library's objects --------------------------------------------- */

dva_problem *tu_load_problem(const char *path)
{
    dva_problem *p = malloc(sizeof *p);
    assert_non_null(p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load(path, p, &ctx) != DVA_OK)
        fail_msg("loading %s: %s", path, dva_ctx_message(&ctx));
    return p;
}

dva_problem *tu_parse_problem(const char *text, const char *name)
{
    dva_problem *p = malloc(sizeof *p);
    assert_non_null(p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_parse(text, name, p, &ctx) != DVA_OK)
        fail_msg("parsing %s: %s", name, dva_ctx_message(&ctx));
    return p;
}

dva_system *tu_problem_system(const dva_problem *p)
{
    dva_system *s = malloc(sizeof *s);
    assert_non_null(s);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_system(p, s, &ctx) != DVA_OK)
        fail_msg("system: %s", dva_ctx_message(&ctx));
    return s;
}

dva_eval *tu_make_eval(const dva_system *s)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_eval *ev = dva_eval_create(s, &ctx);
    if (!ev)
        fail_msg("dva_eval_create: %s", dva_ctx_message(&ctx));
    return ev;
}

dva_analysis *tu_analyse(const dva_problem *p)
{
    dva_analysis *a = malloc(sizeof *a);
    assert_non_null(a);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_analysis_run(p, a, &ctx) != DVA_OK)
        fail_msg("dva_analysis_run: %s", dva_ctx_message(&ctx));
    return a;
}

/* ---- files ------------------------------------------------------------- */

char *tu_read_file(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("cannot read %s", path);
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    assert_non_null(buf);
    for (size_t r; (r = fread(buf + n, 1, cap - n - 1, f)) > 0;) {
        n += r;
        if (n + 1 == cap) {
            buf = realloc(buf, cap *= 2);
            assert_non_null(buf);
        }
    }
    fclose(f);
    buf[n] = '\0';
    if (size)
        *size = (long)n;
    return buf;
}

void tu_assert_contains(const char *text, const char *needle)
{
    if (!strstr(text, needle))
        fail_msg("\"%s\" not found in:\n%s", needle, text);
}

void tu_assert_no_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    for (struct dirent *e; (e = readdir(d));)
        if (strstr(e->d_name, ".tmp."))
            fail_msg("%s: temporary file %s left behind", dir, e->d_name);
    closedir(d);
}

FILE *tu_temp_file(char *path)
{
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    return f;
}

static int remove_entry(const char *path, const struct stat *sb, int flag,
                        struct FTW *ftw)
{
    (void)sb;
    (void)flag;
    (void)ftw;
    return remove(path);
}

int tu_remove_tree(const char *dir)
{
    return nftw(dir, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}
