/* The key table (problem_keys.h) against the parser: every table key is
 * accepted (fixtures that use them all parse) and every group refuses a
 * misspelt one; each documented default is what the parser fills in for an
 * absent key; each documented numeric range is where the parser starts
 * refusing. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <libconfig.h>

#include "dva/problem.h"
#include "dva/problem_keys.h"
#include "testutil.h"

#define DATA DVA_SOURCE_ROOT "/tests/data/"
static const char *const full[] = {DATA "keys-full-pendulum.cfg",
                                   DATA "keys-full-beam.cfg"};
#define MINIMAL DATA "keys-minimal.cfg"

/* One setting of a fixture: its table path ("absorbers[].tip.mass"), the
 * --set path of its group ("absorbers.1.tip") and the parser's path of the
 * setting ("absorbers[1].tip.mass"). */
typedef struct {
    char table[256], set_group[256], where[256];
    int file;
} seen;

/* One group of a fixture: its table path and its --set path. */
typedef struct {
    char table[256], set[256];
} instance;

typedef struct {
    seen s[512];
    int n;
    instance g[128];
    int n_g;
} seen_list;

/* Record every member of group g (paths as above) and walk into groups and
 * lists of groups; arrays hold values, not keys. */
static void walk(config_setting_t *g, const char *table, const char *set,
                 const char *where, int file, seen_list *out)
{
    assert_true(out->n_g < 128);
    snprintf(out->g[out->n_g].table, sizeof out->g[0].table, "%s", table);
    snprintf(out->g[out->n_g++].set, sizeof out->g[0].set, "%s", set);
    for (int i = 0; i < config_setting_length(g); i++) {
        config_setting_t *m = config_setting_get_elem(g, i);
        const char *name = config_setting_name(m);
        assert_true(out->n < 512);
        seen *s = &out->s[out->n++];
        snprintf(s->table, sizeof s->table, "%s%s%s", table, *table ? "." : "",
                 name);
        snprintf(s->set_group, sizeof s->set_group, "%s", set);
        snprintf(s->where, sizeof s->where, "%s%s%s", where, *where ? "." : "",
                 name);
        s->file = file;
        char t2[256], s2[256], w2[256];
        snprintf(s2, sizeof s2, "%s%s%s", set, *set ? "." : "", name);
        if (config_setting_type(m) == CONFIG_TYPE_GROUP)
            walk(m, s->table, s2, s->where, file, out);
        if (config_setting_type(m) != CONFIG_TYPE_LIST)
            continue;
        for (int j = 0; j < config_setting_length(m); j++) {
            char s3[300];
            snprintf(t2, sizeof t2, "%s[]", s->table);
            snprintf(s3, sizeof s3, "%s.%d", s2, j);
            snprintf(w2, sizeof w2, "%s[%d]", s->where, j);
            walk(config_setting_get_elem(m, j), t2, s3, w2, file, out);
        }
    }
}

static void read_fixture(const char *path, int file, seen_list *out)
{
    config_t cfg;
    config_init(&cfg);
    if (config_read_file(&cfg, path) != CONFIG_TRUE)
        fail_msg("%s:%d: %s", path, config_error_line(&cfg),
                 config_error_text(&cfg));
    walk(config_root_setting(&cfg), "", "", "", file, out);
    config_destroy(&cfg);
}

static seen_list *read_full(void)
{
    seen_list *l = calloc(1, sizeof *l);
    assert_non_null(l);
    for (int f = 0; f < 2; f++)
        read_fixture(full[f], f, l);
    return l;
}

/* What the tests share: the full fixtures' settings and a problem. */
typedef struct {
    seen_list *l;
    dva_problem *p;
} shared;

static int setup(void **state)
{
    shared *sh = calloc(1, sizeof *sh);
    if (!sh)
        return -1;
    sh->l = read_full();
    sh->p = dva_problem_create();
    *state = sh;
    return sh->p ? 0 : -1;
}

static int teardown(void **state)
{
    shared *sh = *state;
    dva_problem_destroy(sh->p);
    free(sh->l);
    free(sh);
    return 0;
}

static const seen *find_seen(const seen_list *l, const char *table)
{
    for (int i = 0; i < l->n; i++)
        if (strcmp(l->s[i].table, table) == 0)
            return &l->s[i];
    return NULL;
}

/* Load path with one --set; the status, the message into msg. */
static dva_status load_set(const char *path, const char *key,
                           const char *value, dva_problem *p, char *msg,
                           size_t n)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_override ov = {key, value};
    dva_status st = dva_problem_load_with(path, &ov, key ? 1 : 0, p, &ctx);
    snprintf(msg, n, "%s", st ? dva_ctx_message(&ctx) : "");
    return st;
}

/* The fixtures parse, use every table key, and hold no key the table
 * lacks. */
static void test_table_equals_fixtures(void **state)
{
    seen_list *l = ((shared *)*state)->l;
    dva_problem *p = ((shared *)*state)->p;
    char msg[DVA_MSG_MAX];
    for (int f = 0; f < 2; f++)
        if (load_set(full[f], NULL, NULL, p, msg, sizeof msg))
            fail_msg("%s", msg);
    size_t n;
    const dva_key *k = dva_problem_keys(&n);
    assert_true(n > 50);
    for (size_t i = 0; i < n; i++) {
        char path[256];
        dva_problem_key_path(&k[i], path, sizeof path);
        if (!find_seen(l, path))
            fail_msg("table key %s is in no fixture", path);
    }
    for (int i = 0; i < l->n; i++) {
        const char *dot = strrchr(l->s[i].table, '.');
        char group[256] = "";
        if (dot)
            snprintf(group, sizeof group, "%.*s",
                     (int)(dot - l->s[i].table), l->s[i].table);
        if (!dva_problem_key_find(group, dot ? dot + 1 : l->s[i].table, NULL))
            fail_msg("fixture key %s is not in the table", l->s[i].table);
    }
}

/* Every group refuses a misspelt key, naming it. */
static void test_misspelt_keys(void **state)
{
    seen_list *l = ((shared *)*state)->l;
    dva_problem *p = ((shared *)*state)->p;
    size_t n;
    const dva_key *k = dva_problem_keys(&n);
    int tried = 0;
    for (size_t i = 0; i < n; i++) {
        char path[256], typos[2][64], key[400], msg[DVA_MSG_MAX];
        dva_problem_key_path(&k[i], path, sizeof path);
        const seen *s = find_seen(l, path);
        snprintf(typos[0], sizeof typos[0], "%sx", k[i].name);
        snprintf(typos[1], sizeof typos[1], "%.*s",
                 (int)strlen(k[i].name) - 1, k[i].name);
        for (int t = 0; t < 2; t++) {
            if (!typos[t][0]
                || dva_problem_key_find(k[i].group, typos[t], NULL))
                continue; /* "" or another key */
            snprintf(key, sizeof key, "%s%s%s", s->set_group,
                     *s->set_group ? "." : "", typos[t]);
            if (load_set(full[s->file], key, "1", p, msg, sizeof msg) == DVA_OK)
                fail_msg("--set %s=1 accepted", key);
            char want[400];
            const char *dot = strrchr(s->where, '.');
            snprintf(want, sizeof want, "%.*s%s%s: unknown key",
                     dot ? (int)(dot - s->where) : 0, s->where, dot ? "." : "",
                     typos[t]);
            tu_assert_contains(msg, want);
            tried++;
        }
    }
    assert_true(tried > (int)n);
}

/* Each key with a documented default, set to it where the minimal fixture
 * leaves it out, parses to the same problem as leaving it out. */
static void test_defaults(void **state)
{
    (void)state;
    seen_list *l = calloc(1, sizeof *l);
    assert_non_null(l);
    read_fixture(MINIMAL, 0, l);
    dva_problem *base = dva_problem_create(), *p = dva_problem_create();
    char msg[DVA_MSG_MAX];
    if (load_set(MINIMAL, NULL, NULL, base, msg, sizeof msg))
        fail_msg("%s", msg);
    size_t n;
    const dva_key *k = dva_problem_keys(&n);
    int checked = 0;
    for (size_t i = 0; i < n; i++) {
        if (!k[i].def || (k[i].flags & DVA_KEY_WORDS))
            continue;
        int places = 0;
        /* every instance of the key's group in which the key is absent */
        for (int j = 0; j < l->n_g; j++) {
            const instance *g = &l->g[j];
            char key[600];
            snprintf(key, sizeof key, "%s%s%s", g->set, *g->set ? "." : "",
                     k[i].name);
            int has = 0;
            const char *form = NULL; /* the instance's form, from its keys */
            for (int m = 0; m < l->n; m++) {
                if (strcmp(l->s[m].set_group, g->set) != 0)
                    continue;
                const char *name = strrchr(l->s[m].table, '.')
                    ? strrchr(l->s[m].table, '.') + 1 : l->s[m].table;
                const dva_key *r = dva_problem_key_find(g->table, name, NULL);
                has |= strcmp(name, k[i].name) == 0;
                if (r && r->variant)
                    form = r->variant;
            }
            if (strcmp(g->table, k[i].group) != 0 || has
                || (form && k[i].variant && strcmp(form, k[i].variant) != 0))
                continue;
            if (load_set(MINIMAL, key, k[i].def, p, msg, sizeof msg))
                fail_msg("--set %s=%s: %s", key, k[i].def, msg);
            print_message("%s = %s\n", key, k[i].def);
            tu_assert_same_problem(base, p);
            if (memcmp(base, p, sizeof *p) != 0)
                fail_msg("--set %s=%s changed the problem", key, k[i].def);
            places++;
        }
        if (!places)
            fail_msg("%s.%s: no group without it in %s", k[i].group, k[i].name,
                     MINIMAL);
        checked++;
    }
    assert_true(checked >= 15);
    dva_problem_destroy(base);
    dva_problem_destroy(p);
    free(l);
}

/* Just outside each documented numeric range the parser refuses, naming
 * the key, and at a closed end it accepts; an integer key refuses a
 * real. */
static void test_ranges(void **state)
{
    seen_list *l = ((shared *)*state)->l;
    dva_problem *p = ((shared *)*state)->p;
    size_t n;
    const dva_key *k = dva_problem_keys(&n);
    int tried = 0;
    for (size_t i = 0; i < n; i++) {
        if (!(k[i].flags & DVA_KEY_RANGED) || (k[i].type != DVA_KEY_REAL
                                                && k[i].type != DVA_KEY_INT))
            continue;
        char path[256], key[320], msg[DVA_MSG_MAX], v[4][64];
        int nv = 0;
        double step = k[i].type == DVA_KEY_INT ? 1 : fmax(1, fabs(k[i].lo));
        snprintf(v[nv++], 64, "%.17g",
                 k[i].flags & DVA_KEY_OPEN_LO ? k[i].lo : k[i].lo - step);
        if (isfinite(k[i].hi))
            snprintf(v[nv++], 64, "%.17g", k[i].flags & DVA_KEY_OPEN_HI
                     ? k[i].hi : k[i].hi + (k[i].type == DVA_KEY_INT ? 1 : 1e-6
                                                * fmax(1, fabs(k[i].hi))));
        if (k[i].type == DVA_KEY_INT)
            snprintf(v[nv++], 64, "%.17g", k[i].lo + 0.5);
        dva_problem_key_path(&k[i], path, sizeof path);
        const seen *s = find_seen(l, path);
        snprintf(key, sizeof key, "%s%s%s", s->set_group,
                 *s->set_group ? "." : "", k[i].name);
        for (int j = 0; j < nv; j++) {
            if (!load_set(full[s->file], key, v[j], p, msg, sizeof msg))
                fail_msg("--set %s=%s accepted (documented: %s)", key, v[j],
                         path);
            tu_assert_contains(msg, s->where);
            tried++;
        }
        /* and a closed end is inside */
        double ends[2] = {k[i].lo, k[i].hi};
        for (int j = 0; j < 2; j++) {
            if (!isfinite(ends[j]) || (k[i].flags & (j ? DVA_KEY_OPEN_HI
                                                      : DVA_KEY_OPEN_LO)))
                continue;
            snprintf(v[0], 64, "%.17g", ends[j]);
            if (load_set(full[s->file], key, v[0], p, msg, sizeof msg))
                fail_msg("--set %s=%s refused (documented: %s): %s", key,
                         v[0], path, msg);
            tried++;
        }
    }
    assert_true(tried > 40);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_table_equals_fixtures, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_misspelt_keys, setup, teardown),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test_setup_teardown(test_ranges, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
