#include "dva/problem.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <libconfig.h>

#include "dva/io.h"
#include "dva/problem_keys.h"
#include "dva/random.h"
#include "dva/specfatigue.h"

/* ---- messages ---------------------------------------------------------- */

typedef struct {
    const char *file;
    dva_ctx *ctx;
    dva_problem *p;
} parser;

typedef config_setting_t node;

static int line_of(const node *s)
{
    int line = 0;
    for (; s && line == 0; s = config_setting_parent(s))
        line = config_setting_source_line(s);
    return line;
}

/* What a setting holds, in words, for "found ..." */
static const char *describe(const node *s, char *buf, size_t n)
{
    if (!s)
        return "nothing (the key is missing)";
    switch (config_setting_type(s)) {
    case CONFIG_TYPE_INT:
    case CONFIG_TYPE_INT64:
        snprintf(buf, n, "%lld", config_setting_get_int64(s));
        return buf;
    case CONFIG_TYPE_FLOAT: /* as written: 20000.0 is not the integer 20000 */
        if (!isfinite(config_setting_get_float(s))) {
            snprintf(buf, n, "%g (too large: non-finite numbers are not "
                     "allowed)", config_setting_get_float(s));
            return buf;
        }
        return n >= DVA_REAL_TEXT_MAX
            ? dva_format_double(buf, config_setting_get_float(s), 1) : "a real";
    case CONFIG_TYPE_STRING:
        snprintf(buf, n, "\"%s\"", config_setting_get_string(s));
        return buf;
    case CONFIG_TYPE_BOOL:
        return config_setting_get_bool(s) ? "true" : "false";
    case CONFIG_TYPE_GROUP:
        return "a group { ... }";
    case CONFIG_TYPE_ARRAY:
        return "an array [ ... ]";
    case CONFIG_TYPE_LIST:
        return "a list ( ... )";
    default:
        return "an unknown value";
    }
}

/* "FILE:LINE: PATH: MESSAGE" with the line of `at`. */
__attribute__((format(printf, 4, 5)))
static dva_status fail_at(parser *P, const node *at, const char *path,
                          const char *fmt, ...)
{
    char msg[DVA_MSG_MAX / 2];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* a value given by --set is the command line's, not a line's of the
     * file (apply_override hooks the override onto the setting it made) */
    const dva_override *ov = at ? config_setting_get_hook(at) : NULL;
    if (ov && config_setting_type(at) == CONFIG_TYPE_GROUP) /* one it made */
        return dva_fail(P->ctx, DVA_EINPUT, "--set %s=%s: %s: %s", ov->key,
                        ov->value, path, msg);
    if (ov)
        return dva_fail(P->ctx, DVA_EINPUT, "--set %s=%s: %s", ov->key,
                        ov->value, msg);
    int line = line_of(at);
    /* a setting from an @include file is that file's */
    const char *file = at && config_setting_source_file(at)
        ? config_setting_source_file(at) : P->file;
    if (line == 0) /* the root group has no line of its own */
        return dva_fail(P->ctx, DVA_EINPUT, "%s: %s: %s", file, path, msg);
    return dva_fail(P->ctx, DVA_EINPUT, "%s:%d: %s: %s", file, line, path,
                    msg);
}

/* "expected WHAT, found ..." */
static dva_status expected(parser *P, const node *at, const node *found,
                           const char *path, const char *what)
{
    char buf[128];
    return fail_at(P, found ? found : at, path, "expected %s, found %s", what,
                   describe(found, buf, sizeof buf));
}

/* Key paths are short; an over-long one is cut, never overrun. */
static void join(char *out, size_t n, const char *base, const char *key)
{
    if (snprintf(out, n, "%s%s%s", base, *base ? "." : "", key) >= (int)n)
        out[n - 1] = '\0';
}

static void join_index(char *out, size_t n, const char *base, int i)
{
    if (snprintf(out, n, "%s[%d]", base, i) >= (int)n)
        out[n - 1] = '\0';
}

/* ---- typed getters ----------------------------------------------------- */

/* A closed or open interval for a number, with its wording. */
typedef struct {
    double lo, hi;
    int lo_open, hi_open;
} range;

static const range R_POSITIVE = {0, INFINITY, 1, 0};
static const range R_NONNEG = {0, INFINITY, 0, 0};
static const range R_FINITE = {-INFINITY, INFINITY, 0, 0};

static void range_words(range r, char *buf, size_t n)
{
    if (isinf(r.lo) && isinf(r.hi))
        snprintf(buf, n, "a finite number");
    else if (isinf(r.hi))
        snprintf(buf, n, "a number %s %.10g", r.lo_open ? ">" : ">=", r.lo);
    else
        snprintf(buf, n, "a number in %s%.10g, %.10g%s", r.lo_open ? "(" : "[",
                 r.lo, r.hi, r.hi_open ? ")" : "]");
}

static int in_range(double v, range r)
{
    return isfinite(v) && (r.lo_open ? v > r.lo : v >= r.lo)
        && (r.hi_open ? v < r.hi : v <= r.hi);
}

static int is_number(const node *s)
{
    int t = config_setting_type(s);
    return t == CONFIG_TYPE_INT || t == CONFIG_TYPE_INT64
        || t == CONFIG_TYPE_FLOAT;
}

static double number_of(const node *s)
{
    return config_setting_type(s) == CONFIG_TYPE_FLOAT
        ? config_setting_get_float(s) : (double)config_setting_get_int64(s);
}

/* A number in r from a setting (integers accepted). */
static dva_status num_value(parser *P, const node *s, const char *path,
                            range r, double *out)
{
    char words[160];
    range_words(r, words, sizeof words);
    if (!is_number(s) || !in_range(number_of(s), r))
        return expected(P, s, s, path, words);
    *out = number_of(s);
    return DVA_OK;
}

/* Member `key` of group g as a number in r. Optional keys: *present = 0
 * when absent (present NULL means required). */
static dva_status get_num(parser *P, const node *g, const char *base,
                          const char *key, range r, double *out, int *present)
{
    char path[256];
    join(path, sizeof path, base, key);
    node *s = config_setting_get_member(g, key);
    if (present)
        *present = s != NULL;
    if (!s) {
        if (present)
            return DVA_OK;
        char words[160];
        range_words(r, words, sizeof words);
        return expected(P, g, NULL, path, words);
    }
    return num_value(P, s, path, r, out);
}

static dva_status get_str(parser *P, const node *g, const char *base,
                          const char *key, char *out, size_t n, int *present)
{
    char path[256];
    join(path, sizeof path, base, key);
    node *s = config_setting_get_member(g, key);
    if (present)
        *present = s != NULL;
    if (!s && present)
        return DVA_OK;
    if (!s || config_setting_type(s) != CONFIG_TYPE_STRING)
        return expected(P, g, s, path, "a string");
    const char *v = config_setting_get_string(s);
    if (strlen(v) == 0 || strlen(v) >= n)
        return fail_at(P, s, path, "expected a non-empty string of at most "
                       "%zu characters, found \"%s\"", n - 1, v);
    strcpy(out, v);
    return DVA_OK;
}

/* Member `key` of g that must be of type `type` ("a group", "a list"). */
static dva_status get_node(parser *P, const node *g, const char *base,
                           const char *key, int type, const char *what,
                           node **out, int required)
{
    char path[256];
    join(path, sizeof path, base, key);
    node *s = config_setting_get_member(g, key);
    *out = NULL;
    if (!s && !required)
        return DVA_OK;
    if (!s || config_setting_type(s) != type)
        return expected(P, g, s, path, what);
    *out = s;
    return DVA_OK;
}

/* Every member of group g (at path base) must be a key of the key table
 * (problem_keys.c) for that group in form variant (NULL: any form). */
static dva_status check_keys(parser *P, const node *g, const char *base,
                             const char *variant)
{
    for (int i = 0; i < config_setting_length(g); i++) {
        const node *s = config_setting_get_elem(g, i);
        const char *name = config_setting_name(s);
        if (dva_problem_key_find(base, name, variant))
            continue;
        char path[256], list[512];
        join(path, sizeof path, base, name);
        dva_problem_key_names(base, variant, list, sizeof list);
        return fail_at(P, s, path, "unknown key (expected one of: %s)", list);
    }
    return DVA_OK;
}

/* Element i of list l must be a group; its path is base[i]. */
static dva_status list_group(parser *P, const node *l, const char *base, int i,
                             node **out, char *path, size_t n)
{
    join_index(path, n, base, i);
    *out = config_setting_get_elem(l, i);
    if (config_setting_type(*out) != CONFIG_TYPE_GROUP)
        return expected(P, l, *out, path, "a group { ... }");
    return DVA_OK;
}

/* Exactly one of `damping` and `beta` in g (N m s/rad or s). */
static dva_status get_damping(parser *P, const node *g, const char *base,
                              int *use_beta, double *beta, double *damping)
{
    int has_d, has_b;
    dva_status st = get_num(P, g, base, "damping", R_NONNEG, damping, &has_d);
    if (!st)
        st = get_num(P, g, base, "beta", R_NONNEG, beta, &has_b);
    if (st)
        return st;
    if (has_d == has_b) {
        char path[256];
        join(path, sizeof path, base, has_d ? "beta" : "damping");
        return fail_at(P, g, path, "expected exactly one of damping (N m s/rad)"
                       " and beta (s), found %s", has_d ? "both" : "neither");
    }
    *use_beta = has_b;
    return DVA_OK;
}

/* A list of groups with lo to hi entries, each parsed by elem(P, group,
 * "base[i]", i): the shape every list of the format shares. */
typedef dva_status (*elem_fn)(parser *P, const node *g, const char *path,
                              int i);

static dva_status parse_list(parser *P, const node *l, const char *base,
                             int lo, int hi, const char *what, elem_fn elem)
{
    int n = config_setting_length(l);
    if (n < lo || n > hi)
        return fail_at(P, l, base, "expected %d to %d %s, found %d", lo, hi,
                       what, n);
    for (int i = 0; i < n; i++) {
        char path[256];
        node *g;
        dva_status st = list_group(P, l, base, i, &g, path, sizeof path);
        if (!st)
            st = elem(P, g, path, i);
        if (st)
            return st;
    }
    return DVA_OK;
}

/* ---- name lookups ------------------------------------------------------ */

int dva_problem_joint(const dva_problem *p, const char *name)
{
    for (int i = 0; i < p->arm.n_segments; i++)
        if (strcmp(p->arm.seg[i].joint, name) == 0)
            return i;
    return -1;
}

int dva_problem_segment(const dva_problem *p, const char *name)
{
    for (int i = 0; i < p->arm.n_segments; i++)
        if (strcmp(p->arm.seg[i].name, name) == 0)
            return i;
    return -1;
}

int dva_problem_absorber(const dva_problem *p, const char *name)
{
    for (int i = 0; i < p->n_abs; i++)
        if (strcmp(p->abs[i].name, name) == 0)
            return i;
    return -1;
}

static int material_index(const dva_problem *p, const char *name)
{
    for (int i = 0; i < p->n_mat; i++)
        if (strcmp(p->mat[i].name, name) == 0)
            return i;
    return -1;
}

/* A string member naming an existing thing, resolved by lookup(). */
static dva_status get_ref(parser *P, const node *g, const char *base,
                          const char *key, const char *kind,
                          int (*lookup)(const dva_problem *, const char *),
                          int *out)
{
    char name[DVA_NAME_MAX], path[256];
    dva_status st = get_str(P, g, base, key, name, sizeof name, NULL);
    if (st)
        return st;
    *out = lookup(P->p, name);
    if (*out < 0) {
        join(path, sizeof path, base, key);
        return fail_at(P, config_setting_get_member(g, key), path,
                       "expected the name of %s %s, found \"%s\" (no such %s)",
                       strchr("aeiou", kind[0]) ? "an" : "a", kind, name, kind);
    }
    return DVA_OK;
}

/* ---- arm --------------------------------------------------------------- */

static dva_status parse_segment(parser *P, const node *g, const char *path,
                                dva_segment *sg)
{
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_str(P, g, path, "name", sg->name, sizeof sg->name, NULL);
    if (!st) st = get_str(P, g, path, "joint", sg->joint, sizeof sg->joint, NULL);
    if (!st) st = get_num(P, g, path, "mass", R_POSITIVE, &sg->mass, NULL);
    if (!st) st = get_num(P, g, path, "inertia", R_POSITIVE, &sg->inertia, NULL);
    if (!st) st = get_num(P, g, path, "length", R_POSITIVE, &sg->length, NULL);
    if (!st) {
        range inside = {0, sg->length, 0, 0}; /* the centre of mass lies on it */
        st = get_num(P, g, path, "com", inside, &sg->com, NULL);
    }
    return st;
}

static dva_status segment_elem(parser *P, const node *g, const char *path,
                               int i)
{
    dva_arm *arm = &P->p->arm;
    dva_status st = parse_segment(P, g, path, &arm->seg[i]);
    for (int j = 0; !st && j < i; j++)
        if (strcmp(arm->seg[j].name, arm->seg[i].name) == 0
            || strcmp(arm->seg[j].joint, arm->seg[i].joint) == 0)
            return fail_at(P, g, path, "expected unique segment and joint "
                           "names, found \"%s\"/\"%s\" twice",
                           arm->seg[i].name, arm->seg[i].joint);
    if (!st)
        arm->n_segments = i + 1;
    return st;
}

/* spans: consecutive joints, proximal to distal (eq. 13: biceps spans
 * shoulder and elbow). */
static dva_status parse_spans(parser *P, const node *g, const char *base,
                              dva_muscle *mu)
{
    char path[256];
    join(path, sizeof path, base, "spans");
    node *a = config_setting_get_member(g, "spans");
    if (!a || config_setting_type(a) != CONFIG_TYPE_ARRAY
        || config_setting_length(a) < 1)
        return expected(P, g, a, path, "a non-empty array of joint names");
    for (int i = 0; i < config_setting_length(a); i++) {
        const node *e = config_setting_get_elem(a, i);
        char epath[300];
        join_index(epath, sizeof epath, path, i);
        if (config_setting_type(e) != CONFIG_TYPE_STRING)
            return expected(P, a, e, epath, "a joint name (string)");
        int j = dva_problem_joint(P->p, config_setting_get_string(e));
        if (j < 0)
            return fail_at(P, e, epath, "expected the name of a joint, found "
                           "\"%s\" (no such joint)", config_setting_get_string(e));
        if (i == 0)
            mu->first = j;
        else if (j != mu->first + i)
            return fail_at(P, e, epath, "expected consecutive joints from "
                           "proximal to distal, found \"%s\" after \"%s\"",
                           config_setting_get_string(e),
                           P->p->arm.seg[mu->first + i - 1].joint);
    }
    mu->count = config_setting_length(a);
    return DVA_OK;
}

static dva_status parse_muscle(parser *P, const node *g, const char *path,
                               dva_muscle *mu)
{
    double damping = 0;
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_str(P, g, path, "name", mu->name, sizeof mu->name, NULL);
    if (!st) st = parse_spans(P, g, path, mu);
    if (!st) st = get_num(P, g, path, "stiffness", R_POSITIVE, &mu->stiffness, NULL);
    if (!st) st = get_damping(P, g, path, &mu->use_beta, &mu->beta, &damping);
    if (!st) /* Table 1: c = beta k */
        mu->damping = mu->use_beta ? mu->beta * mu->stiffness : damping;
    return st;
}

static dva_status muscle_elem(parser *P, const node *g, const char *path,
                              int i)
{
    dva_arm *arm = &P->p->arm;
    dva_status st = parse_muscle(P, g, path, &arm->mus[i]);
    for (int j = 0; !st && j < i; j++)
        if (strcmp(arm->mus[j].name, arm->mus[i].name) == 0)
            return fail_at(P, g, path, "expected unique muscle names, "
                           "found \"%s\" twice", arm->mus[i].name);
    if (!st)
        arm->n_muscles = i + 1;
    return st;
}

static dva_status parse_posture(parser *P, const node *g, const char *base)
{
    dva_arm *arm = &P->p->arm;
    char path[256];
    join(path, sizeof path, base, "posture_deg");
    node *a = config_setting_get_member(g, "posture_deg");
    dva_model_default_posture(arm->n_segments, arm->posture);
    if (!a)
        return DVA_OK;
    char what[96];
    snprintf(what, sizeof what, "an array of %d angles in degrees",
             arm->n_segments);
    if (config_setting_type(a) != CONFIG_TYPE_ARRAY)
        return expected(P, g, a, path, what);
    if (config_setting_length(a) != arm->n_segments)
        return fail_at(P, a, path, "expected %s, found %d", what,
                       config_setting_length(a));
    for (int i = 0; i < arm->n_segments; i++) {
        char epath[300];
        double deg = 0;
        join_index(epath, sizeof epath, path, i);
        if (num_value(P, config_setting_get_elem(a, i), epath, R_FINITE, &deg))
            return P->ctx->status;
        arm->posture[i] = deg * M_PI / 180.0;
    }
    return DVA_OK;
}

static dva_status parse_arm(parser *P, const node *g)
{
    dva_problem *p = P->p;
    node *segs, *mus;
    int has_form;
    dva_status st = check_keys(P, g, "arm", NULL);
    if (!st)
        st = get_str(P, g, "arm", "formulation", p->formulation,
                     sizeof p->formulation, &has_form);
    if (st)
        return st;
    if (!has_form)
        strcpy(p->formulation, "rigid-body");
    p->arm.form = dva_formulation_find(p->formulation);
    if (!p->arm.form) {
        char what[128];
        snprintf(what, sizeof what, "%s", dva_formulation_names());
        return expected(P, g, config_setting_get_member(g, "formulation"),
                        "arm.formulation", what);
    }
    st = get_node(P, g, "arm", "segments", CONFIG_TYPE_LIST,
                  "a list ( { ... }, ... ) of segments", &segs, 1);
    if (!st) st = parse_list(P, segs, "arm.segments", 1, DVA_MAX_SEGMENTS,
                             "segments", segment_elem);
    if (!st) st = parse_posture(P, g, "arm");
    if (!st) st = get_node(P, g, "arm", "muscles", CONFIG_TYPE_LIST,
                           "a list ( { ... }, ... ) of muscles", &mus, 1);
    if (!st) st = parse_list(P, mus, "arm.muscles", 1, DVA_MAX_MUSCLES,
                             "muscles", muscle_elem);
    return st;
}

/* ---- excitation and device --------------------------------------------- */

/* frequency: a number of Hz, or "modeN" (N-th arm mode, 1-based). */
static dva_status parse_frequency(parser *P, const node *g, const char *base,
                                  dva_harmonic *h)
{
    char path[256];
    join(path, sizeof path, base, "frequency");
    node *s = config_setting_get_member(g, "frequency");
    char what[128];
    snprintf(what, sizeof what, "a frequency in Hz (> 0) or \"modeN\" with N "
             "from 1 to %d (a band's centre, with bandwidth_hz)",
             P->p->arm.n_segments);
    h->mode = 0;
    if (s && is_number(s) && number_of(s) > 0 && isfinite(number_of(s))) {
        h->freq_hz = number_of(s);
        return DVA_OK;
    }
    if (s && config_setting_type(s) == CONFIG_TYPE_STRING) {
        const char *v = config_setting_get_string(s);
        long mode;
        if (strncmp(v, "mode", 4) == 0 && v[4] >= '1' && v[4] <= '9'
            && strspn(v + 4, "0123456789") == strlen(v + 4)
            && dva_parse_int(v + 4, 1, P->p->arm.n_segments, &mode) == 0) {
            h->mode = (int)mode;
            return DVA_OK;
        }
    }
    return expected(P, g, s, path, what);
}

/* Element i of array a as a number in r (path "base[i]"). */
static dva_status array_num(parser *P, const node *a, const char *base, int i,
                            range r, double *out)
{
    char path[256];
    join_index(path, sizeof path, base, i);
    return num_value(P, config_setting_get_elem(a, i), path, r, out);
}

/* Rows that dva_read_psd_csv would accept: increasing frequencies >= 0,
 * PSD >= 0, some of it positive. */
static dva_status check_psd_rows(parser *P, const node *at, const char *path,
                                 const dva_psd_table *t)
{
    int any = 0;
    for (int i = 0; i < t->n; i++) {
        if (i > 0 && !(t->f_hz[i] > t->f_hz[i - 1]))
            return fail_at(P, at, path, "expected increasing frequencies, "
                           "found %.10g after %.10g", t->f_hz[i], t->f_hz[i - 1]);
        any |= t->psd[i] > 0;
    }
    if (t->n < 2 || !any)
        return fail_at(P, at, path, "expected at least 2 points with some "
                       "psd > 0, found %d point%s%s", t->n, t->n == 1 ? "" : "s",
                       t->n >= 2 ? " all zero" : "");
    return DVA_OK;
}

/* psd = { frequency_hz = [...]; psd = [...]; } (how the writer keeps a
 * measured spectrum with the problem). */
static dva_status parse_psd_inline(parser *P, const node *g, const char *path,
                                   dva_psd_table *t)
{
    node *f, *v;
    char fp[256], vp[256];
    join(fp, sizeof fp, path, "frequency_hz");
    join(vp, sizeof vp, path, "psd");
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_node(P, g, path, "frequency_hz", CONFIG_TYPE_ARRAY,
                           "an array [ ... ] of frequencies in Hz", &f, 1);
    if (!st) st = get_node(P, g, path, "psd", CONFIG_TYPE_ARRAY,
                           "an array [ ... ] of PSD values", &v, 1);
    if (st)
        return st;
    int n = config_setting_length(f);
    if (n != config_setting_length(v) || n > DVA_PSD_MAX_POINTS)
        return fail_at(P, v, vp, "expected as many values as frequency_hz "
                       "has (at most %d), found %d and %d", DVA_PSD_MAX_POINTS,
                       n, config_setting_length(v));
    t->n = n;
    for (int i = 0; !st && i < n; i++) {
        st = array_num(P, f, fp, i, R_NONNEG, &t->f_hz[i]);
        if (!st)
            st = array_num(P, v, vp, i, R_NONNEG, &t->psd[i]);
    }
    return st ? st : check_psd_rows(P, g, path, t);
}

/* Index of the table equal to the one just read into p->psd[p->n_psd]
 * (the same measured shape is one process, however it was given: the
 * writer repeats a shared table inline), adding it when it is new. */
static int same_psd(dva_problem *p, const dva_psd_table *t)
{
    for (int i = 0; i < p->n_psd; i++)
        if (p->psd[i].n == t->n
            && memcmp(p->psd[i].f_hz, t->f_hz, sizeof(double) * t->n) == 0
            && memcmp(p->psd[i].psd, t->psd, sizeof(double) * t->n) == 0)
            return i;
    return p->n_psd++;
}

/* psd = "file.csv" (relative to the problem file's folder): read once per
 * file, shared by the harmonics that name it. */
static dva_status parse_psd_file(parser *P, const node *s, const char *path,
                                 int *index)
{
    const char *v = config_setting_get_string(s);
    const char *slash = strrchr(P->file, '/');
    char full[DVA_PATH_MAX];
    if (v[0] == '/' || !slash)
        snprintf(full, sizeof full, "%s", v);
    else
        snprintf(full, sizeof full, "%.*s/%s", (int)(slash - P->file), P->file, v);
    dva_problem *p = P->p;
    for (int i = 0; i < p->n_psd; i++)
        if (strcmp(p->psd[i].source, full) == 0) {
            *index = i;
            return DVA_OK;
        }
    if (p->n_psd == DVA_MAX_PSD_TABLES)
        return fail_at(P, s, path, "expected at most %d measured spectra in one "
                       "problem, found another (\"%s\")", DVA_MAX_PSD_TABLES, v);
    dva_psd_table *t = &p->psd[p->n_psd];
    dva_ctx inner;
    dva_ctx_init(&inner);
    if (dva_read_psd_csv(full, t->f_hz, t->psd, DVA_PSD_MAX_POINTS, &t->n, &inner))
        return fail_at(P, s, path, "expected a usable PSD file (CSV "
                       "frequency_hz,psd), found: %s", inner.msg);
    snprintf(t->source, sizeof t->source, "%s", full);
    *index = same_psd(p, t);
    return DVA_OK;
}

static dva_status parse_psd(parser *P, const node *g, const char *base,
                            dva_harmonic *h)
{
    char path[256];
    join(path, sizeof path, base, "psd");
    node *s = config_setting_get_member(g, "psd");
    static const char *const exclusive[] = {"frequency", "bandwidth_hz",
                                            "spectrum", NULL};
    for (const char *const *k = exclusive; *k; k++)
        if (config_setting_get_member(g, *k))
            return fail_at(P, config_setting_get_member(g, *k), path,
                           "expected psd alone, found %s beside it (a measured "
                           "spectrum sets its own frequencies and shape)", *k);
    h->shape = DVA_SHAPE_TABLE;
    if (config_setting_type(s) == CONFIG_TYPE_STRING && config_setting_get_string(s)[0])
        return parse_psd_file(P, s, path, &h->psd);
    if (config_setting_type(s) != CONFIG_TYPE_GROUP)
        return expected(P, g, s, path, "a PSD file name (\"spectrum.csv\") or "
                        "a group { frequency_hz = [...]; psd = [...]; }");
    if (P->p->n_psd == DVA_MAX_PSD_TABLES)
        return fail_at(P, s, path, "expected at most %d measured spectra in one "
                       "problem, found another", DVA_MAX_PSD_TABLES);
    dva_psd_table *t = &P->p->psd[P->p->n_psd];
    t->source[0] = '\0'; /* inline; parse_config leaves the tables as found */
    dva_status st = parse_psd_inline(P, s, path, t);
    if (!st)
        h->psd = same_psd(P->p, t);
    return st;
}

/* bandwidth_hz and spectrum: a band around the harmonic's frequency. */
static dva_status parse_band_shape(parser *P, const node *g, const char *path,
                                   dva_harmonic *h)
{
    char shape[DVA_NAME_MAX] = "gaussian", sp[256];
    int has_bw, has_shape;
    dva_status st = get_num(P, g, path, "bandwidth_hz", R_NONNEG,
                            &h->bandwidth_hz, &has_bw);
    if (!st) st = get_str(P, g, path, "spectrum", shape, sizeof shape, &has_shape);
    if (st)
        return st;
    if (!has_shape)
        strcpy(shape, "gaussian");
    int band = dva_shape_find(shape);
    if (band != DVA_SHAPE_GAUSSIAN && band != DVA_SHAPE_LORENTZIAN) {
        join(sp, sizeof sp, path, "spectrum");
        return expected(P, g, config_setting_get_member(g, "spectrum"), sp,
                        "\"gaussian\" or \"lorentzian\"");
    }
    if (!has_bw)
        h->bandwidth_hz = 0.0;
    h->shape = h->bandwidth_hz == 0 ? DVA_SHAPE_TONE : (dva_shape)band;
    return DVA_OK;
}

static dva_status parse_harmonic(parser *P, const node *g, const char *path,
                                 dva_harmonic *h)
{
    int has_phase;
    double phase_deg = 0;
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_ref(P, g, path, "joint", "joint", dva_problem_joint, &h->joint);
    if (!st) st = get_num(P, g, path, "amplitude", R_NONNEG, &h->amplitude, NULL);
    if (!st && config_setting_get_member(g, "psd"))
        st = parse_psd(P, g, path, h);
    else if (!st) {
        st = parse_frequency(P, g, path, h);
        if (!st) st = parse_band_shape(P, g, path, h);
    }
    if (!st) st = get_num(P, g, path, "phase_deg", R_FINITE, &phase_deg, &has_phase);
    h->phase = phase_deg * M_PI / 180.0;
    return st;
}

static dva_status harmonic_elem(parser *P, const node *g, const char *path,
                                int i)
{
    dva_status st = parse_harmonic(P, g, path, &P->p->exc[i]);
    if (!st)
        P->p->n_exc = i + 1;
    return st;
}

/* position along segment seg: inside it, [0, length]. */
static dva_status get_position(parser *P, const node *g, const char *base,
                               int seg, double *out)
{
    range inside = {0, P->p->arm.seg[seg].length, 0, 0};
    return get_num(P, g, base, "position", inside, out, NULL);
}

static dva_status parse_device(parser *P, const node *g)
{
    dva_device *d = &P->p->device;
    dva_status st = check_keys(P, g, "device", NULL);
    if (!st) st = get_ref(P, g, "device", "segment", "segment",
                          dva_problem_segment, &d->segment);
    if (!st) st = get_position(P, g, "device", d->segment, &d->position);
    if (!st) st = get_num(P, g, "device", "mass", R_POSITIVE, &d->mass, NULL);
    d->present = st == DVA_OK;
    return st;
}

/* gravity = { direction_deg; g; } (gravity.h): the model's plane vertical,
 * gravity along direction_deg in it; absent, the horizontal plane. */
static dva_status parse_gravity(parser *P, const node *g)
{
    static const range R_DIRECTION = {-180, 180, 0, 0};
    dva_gravity *gr = &P->p->arm.gravity;
    double deg = 0;
    int has_g = 0;
    dva_status st = check_keys(P, g, "gravity", NULL);
    if (!st) st = get_num(P, g, "gravity", "direction_deg", R_DIRECTION, &deg,
                          NULL);
    if (!st) st = get_num(P, g, "gravity", "g", R_NONNEG, &gr->g, &has_g);
    if (!has_g)
        gr->g = DVA_GRAVITY_DEFAULT_G;
    gr->direction = deg * M_PI / 180.0;
    gr->present = st == DVA_OK;
    return st;
}

/* ---- materials and fatigue --------------------------------------------- */

static dva_status parse_surface(parser *P, const node *g, const char *path,
                                dva_material *m)
{
    int has;
    dva_status st = get_str(P, g, path, "surface", m->surface,
                            sizeof m->surface, &has);
    if (st)
        return st;
    if (!has)
        strcpy(m->surface, "machined");
    const dva_strength_surface *sf;
    if (dva_strength_surface_find(m->surface, &sf) != DVA_STRENGTH_OK) {
        char names[256], what[300], spath[256];
        dva_strength_surface_names(names, sizeof names);
        snprintf(what, sizeof what, "one of %s", names);
        join(spath, sizeof spath, path, "surface");
        return expected(P, g, config_setting_get_member(g, "surface"), spath,
                        what);
    }
    return DVA_OK;
}

static dva_status parse_material(parser *P, const node *g, const char *path,
                                 dva_material *m)
{
    static const range R_RELIABILITY = {0.5, 1.0, 0, 1};
    static const range R_TEMPERATURE = {-50, 537, 0, 0};
    int has_sut, has_sy, has, has_rel, has_t;
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_str(P, g, path, "name", m->name, sizeof m->name, NULL);
    if (!st) st = get_num(P, g, path, "E", R_POSITIVE, &m->E, &m->has_E);
    if (!st) st = get_num(P, g, path, "density", R_POSITIVE, &m->density,
                          &m->has_density);
    if (!st) st = get_num(P, g, path, "Sut", R_POSITIVE, &m->Sut, &has_sut);
    if (!st) st = get_num(P, g, path, "Sy", R_POSITIVE, &m->Sy, &has_sy);
    if (!st) st = parse_surface(P, g, path, m);
    if (!st) st = get_num(P, g, path, "reliability", R_RELIABILITY,
                          &m->reliability, &has_rel);
    if (!st) st = get_num(P, g, path, "temperature_c", R_TEMPERATURE,
                          &m->temperature_c, &has_t);
    if (!st) st = get_num(P, g, path, "endurance_limit", R_POSITIVE,
                          &m->endurance_limit, &has);
    if (st)
        return st;
    if (!has_rel)
        m->reliability = 0.5;
    if (!has_t)
        m->temperature_c = 20.0;
    if (has_sut != has_sy) {
        char kpath[256];
        join(kpath, sizeof kpath, path, has_sut ? "Sy" : "Sut");
        return expected(P, g, NULL, kpath, "Sut and Sy together (Pa)");
    }
    m->has_strength = has_sut;
    if (m->endurance_limit > 0 && (!has_sut || m->endurance_limit >= m->Sut)) {
        char kpath[256];
        join(kpath, sizeof kpath, path, "endurance_limit");
        return fail_at(P, config_setting_get_member(g, "endurance_limit"), kpath,
                       "expected an endurance limit below Sut (given with Sut "
                       "and Sy), found %.6g Pa", m->endurance_limit);
    }
    if (m->has_strength && m->Sy > m->Sut) {
        char kpath[256];
        join(kpath, sizeof kpath, path, "Sy");
        return fail_at(P, config_setting_get_member(g, "Sy"), kpath,
                       "expected Sy <= Sut (%.6g Pa), found %.6g Pa", m->Sut,
                       m->Sy);
    }
    return DVA_OK;
}

static dva_status material_elem(parser *P, const node *g, const char *path,
                                int i)
{
    dva_status st = parse_material(P, g, path, &P->p->mat[i]);
    if (!st && material_index(P->p, P->p->mat[i].name) >= 0)
        return fail_at(P, g, path, "expected unique material names, found "
                       "\"%s\" twice", P->p->mat[i].name);
    if (!st)
        P->p->n_mat = i + 1;
    return st;
}

int dva_problem_is_random(const dva_problem *p)
{
    for (int i = 0; i < p->n_exc; i++)
        if (p->exc[i].shape != DVA_SHAPE_TONE)
            return 1;
    return 0;
}

int dva_problem_is_rainflow(const dva_problem *p)
{
    return strcmp(p->fatigue_method, "rainflow") == 0;
}

/* Spectral fatigue methods (specfatigue.h), which judge a random stress by
 * its PSD. */
static int spectral_method(const char *name)
{
    dva_spectral_method m;
    return dva_specfatigue_method_find(name, &m) == 0;
}

/* limits = { small_angle_deg; } (g may be NULL: the default): where the
 * model's own assumptions stop, for analysis's warnings (the optimiser's
 * limits are optimize.constraints). */
static dva_status parse_limits(parser *P, const node *g)
{
    static const range R_SMALL = {0, 90, 1, 0};
    double deg = DVA_DEFAULT_SMALL_ANGLE_DEG;
    dva_status st = g ? check_keys(P, g, "limits", NULL) : DVA_OK;
    int has; /* optional: absent, the default */
    if (!st && g) st = get_num(P, g, "limits", "small_angle_deg", R_SMALL, &deg,
                               &has);
    P->p->small_angle = deg * M_PI / 180.0;
    return st;
}

/* fatigue = { method; design_life_hours; duration_s; } (g may be NULL:
 * defaults). Random excitation defaults to Dirlik, tones to fully
 * reversed; rainflow (a synthesised history counted) takes either. */
static dva_status parse_fatigue(parser *P, const node *g)
{
    dva_problem *p = P->p;
    int has = 0, has_life = 0, has_dur = 0, random = dva_problem_is_random(p);
    dva_status st = g ? check_keys(P, g, "fatigue", NULL) : DVA_OK;
    if (!st && g) st = get_str(P, g, "fatigue", "method", p->fatigue_method,
                               sizeof p->fatigue_method, &has);
    if (!st && g) st = get_num(P, g, "fatigue", "design_life_hours", R_POSITIVE,
                               &p->design_life_hours, &has_life);
    if (!st && g) st = get_num(P, g, "fatigue", "duration_s", R_POSITIVE,
                               &p->fatigue_duration_s, &has_dur);
    if (st)
        return st;
    if (!has_dur)
        p->fatigue_duration_s = DVA_DEFAULT_FATIGUE_DURATION_S;
    if (!has)
        strcpy(p->fatigue_method, random ? "dirlik" : "fully-reversed");
    if (!has_life)
        p->design_life_hours = DVA_DEFAULT_DESIGN_LIFE_HOURS;
    const dva_strength_method *m;
    node *at = g ? config_setting_get_member(g, "method") : NULL;
    if (dva_problem_is_rainflow(p))
        return DVA_OK;
    if (spectral_method(p->fatigue_method)) {
        if (!random)
            return fail_at(P, at, "fatigue.method", "expected a tone method "
                           "(fully-reversed, gebai2016) for pure-tone "
                           "excitation, found \"%s\" (it needs a band: "
                           "bandwidth_hz > 0 or psd on a harmonic)",
                           p->fatigue_method);
        return DVA_OK;
    }
    if (dva_strength_method_find(p->fatigue_method, &m) != DVA_STRENGTH_OK) {
        char names[256], what[300];
        dva_strength_method_names(names, sizeof names);
        snprintf(what, sizeof what, "one of %s, dirlik, narrow-band, rainflow",
                 names);
        return expected(P, g, at, "fatigue.method", what);
    }
    return DVA_OK;
}

/* random = { duration_s; }: the time over which expected maxima are. */
static dva_status parse_random(parser *P, const node *g)
{
    int has = 0;
    dva_status st = g ? check_keys(P, g, "random", NULL) : DVA_OK;
    if (!st && g)
        st = get_num(P, g, "random", "duration_s", R_POSITIVE,
                     &P->p->random_duration, &has);
    if (!has)
        P->p->random_duration = DVA_DEFAULT_RANDOM_DURATION_S;
    return st;
}

/* ---- absorbers --------------------------------------------------------- */

static dva_status parse_pendulum(parser *P, const node *g, const char *path,
                                 dva_absorber *a)
{
    int has_inertia;
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_num(P, g, path, "mass", R_POSITIVE, &a->mass, NULL);
    if (!st) st = get_num(P, g, path, "arm", R_POSITIVE, &a->arm, NULL);
    if (!st) st = get_num(P, g, path, "stiffness", R_POSITIVE, &a->stiffness, NULL);
    if (!st) st = get_num(P, g, path, "inertia", R_NONNEG, &a->inertia, &has_inertia);
    if (!st) st = get_damping(P, g, path, &a->use_beta, &a->beta, &a->damping);
    if (st)
        return st;
    if (a->inertia != 0.0 && P->p->arm.form == &dva_formulation_gebai2016) {
        char ipath[256];
        join(ipath, sizeof ipath, path, "inertia");
        return fail_at(P, config_setting_get_member(g, "inertia"), ipath,
                       "expected 0 with formulation \"gebai2016\" (eq. 12 has "
                       "no absorber inertia; use \"rigid-body\"), found %.17g",
                       a->inertia);
    }
    a->form = DVA_ABSORBER_PENDULUM;
    return DVA_OK;
}

/* A material reference that has what `need` says (E, density, strength). */
static dva_status get_material(parser *P, const node *g, const char *base,
                               int need_beam, int *out)
{
    char path[256];
    join(path, sizeof path, base, "material");
    dva_status st = get_ref(P, g, base, "material", "material", material_index,
                            out);
    if (st)
        return st;
    const dva_material *m = &P->p->mat[*out];
    const char *lack = !m->has_density ? "density"
                     : need_beam && !m->has_E ? "E"
                     : need_beam && !m->has_strength ? "Sut and Sy" : NULL;
    if (lack)
        return fail_at(P, config_setting_get_member(g, "material"), path,
                       "expected a material with %s, found \"%s\" without %s",
                       need_beam ? "E, density, Sut and Sy" : "density",
                       m->name, lack);
    return DVA_OK;
}

static dva_status parse_beam(parser *P, const node *g, const char *path,
                             dva_absorber *a)
{
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_material(P, g, path, 1, &a->beam_material);
    if (!st) st = get_num(P, g, path, "length", R_POSITIVE, &a->beam_length, NULL);
    if (!st) st = get_num(P, g, path, "width", R_POSITIVE, &a->beam_width, NULL);
    if (!st) st = get_num(P, g, path, "thickness", R_POSITIVE, &a->beam_thickness,
                          NULL);
    return st;
}

/* tip.mount = "centred" (default) or "face": where the block sits. */
static dva_status get_mount(parser *P, const node *g, const char *path,
                            dva_absorber *a)
{
    char v[DVA_NAME_MAX], mpath[256];
    int has;
    dva_status st = get_str(P, g, path, "mount", v, sizeof v, &has);
    a->tip_on_face = has && strcmp(v, "face") == 0;
    if (st || !has || a->tip_on_face || strcmp(v, "centred") == 0)
        return st;
    join(mpath, sizeof mpath, path, "mount");
    return expected(P, g, config_setting_get_member(g, "mount"), mpath,
                    "\"centred\" or \"face\"");
}

/* tip = { material; length; width; height; mount; } or { mass; length; } */
static dva_status parse_tip(parser *P, const node *g, const char *path,
                            dva_absorber *a)
{
    int by_mass = config_setting_get_member(g, "mass") != NULL;
    if (by_mass && config_setting_get_member(g, "material")) {
        char mpath[256];
        join(mpath, sizeof mpath, path, "material");
        return fail_at(P, config_setting_get_member(g, "material"), mpath,
                       "expected either mass + length or material + length + "
                       "width + height, found both mass and material");
    }
    dva_status st = check_keys(P, g, path, by_mass ? "mass" : "material");
    if (!st) st = get_num(P, g, path, "length", R_POSITIVE, &a->tip_length, NULL);
    if (st)
        return st;
    a->tip_material = -1;
    if (by_mass)
        return get_num(P, g, path, "mass", R_POSITIVE, &a->tip_mass, NULL);
    st = get_material(P, g, path, 0, &a->tip_material);
    if (!st) st = get_num(P, g, path, "width", R_POSITIVE, &a->tip_width, NULL);
    if (!st) st = get_num(P, g, path, "height", R_POSITIVE, &a->tip_height, NULL);
    if (!st) st = get_mount(P, g, path, a);
    return st;
}

/* The block lies on the beam and the beam on its host. */
static dva_status check_beam_geometry(parser *P, const node *g,
                                      const char *path, const dva_absorber *a)
{
    char kpath[256];
    double half = a->tip_length / 2, host = P->p->arm.seg[a->segment].length;
    double c[3];
    dva_absorber_geometry(a, host, c);
    join(kpath, sizeof kpath, path, "mass_position");
    if (c[0] > 0 || c[1] > 0)
        return fail_at(P, config_setting_get_member(g, "mass_position"), kpath,
                       "expected the block on the beam, a number in [%.10g, "
                       "%.10g] (tip.length/2 to beam.length - tip.length/2), "
                       "found %.10g", half, a->beam_length - half,
                       a->mass_position);
    join(kpath, sizeof kpath, path, "beam.length");
    if (c[2] > 0)
        return fail_at(P, config_setting_get_member(g, "beam"), kpath,
                       "expected the beam to fit on its host (position + "
                       "beam.length <= %.10g m), found %.10g + %.10g", host,
                       a->position, a->beam_length);
    return DVA_OK;
}

static dva_status parse_beam_form(parser *P, const node *g, const char *path,
                                  dva_absorber *a)
{
    node *beam = NULL, *tip = NULL;
    char sub[256];
    int has_model, has_clearance;
    char model[DVA_NAME_MAX];
    dva_status st = get_node(P, g, path, "beam", CONFIG_TYPE_GROUP,
                             "a group { ... }", &beam, 1);
    join(sub, sizeof sub, path, "beam");
    if (!st) st = parse_beam(P, beam, sub, a);
    if (!st) st = get_node(P, g, path, "tip", CONFIG_TYPE_GROUP,
                           "a group { ... }", &tip, 1);
    join(sub, sizeof sub, path, "tip");
    if (!st) st = parse_tip(P, tip, sub, a);
    if (!st) st = get_num(P, g, path, "mass_position", R_POSITIVE,
                          &a->mass_position, NULL);
    if (!st) st = get_damping(P, g, path, &a->use_beta, &a->beta, &a->damping);
    if (!st) st = get_num(P, g, path, "clearance_m", R_POSITIVE, &a->clearance,
                          &has_clearance);
    if (!st) st = get_str(P, g, path, "stiffness_model", model, sizeof model,
                          &has_model);
    if (st)
        return st;
    if (!has_model) /* the beam as built (issue 10 sec. 1) */
        strcpy(model, DVA_DEFAULT_STIFFNESS_MODEL);
    if (dva_strength_stiffness_find(model, &a->stiffness_model)) {
        char names[256], what[300];
        dva_strength_stiffness_names(names, sizeof names);
        snprintf(what, sizeof what, "one of %s", names);
        join(sub, sizeof sub, path, "stiffness_model");
        return expected(P, g, config_setting_get_member(g, "stiffness_model"),
                        sub, what);
    }
    a->form = DVA_ABSORBER_BEAM;
    return check_beam_geometry(P, g, path, a);
}

static dva_status parse_absorber(parser *P, const node *g, const char *path,
                                 dva_absorber *a)
{
    node *pend = config_setting_get_member(g, "pendulum");
    int physical = config_setting_get_member(g, "beam") != NULL;
    if (pend && physical) {
        char bpath[256];
        join(bpath, sizeof bpath, path, "beam");
        return fail_at(P, config_setting_get_member(g, "beam"), bpath,
                       "expected either pendulum = { ... } or beam + tip + "
                       "mass_position, found both");
    }
    dva_status st = check_keys(P, g, path, pend || !physical ? "pendulum"
                                                             : "beam");
    if (!st) st = get_str(P, g, path, "name", a->name, sizeof a->name, NULL);
    if (!st) st = get_ref(P, g, path, "segment", "segment", dva_problem_segment,
                          &a->segment);
    if (!st) st = get_position(P, g, path, a->segment, &a->position);
    if (st)
        return st;
    if (!physical) {
        char ppath[256];
        st = get_node(P, g, path, "pendulum", CONFIG_TYPE_GROUP,
                      "a group { ... } (or beam + tip + mass_position)", &pend, 1);
        join(ppath, sizeof ppath, path, "pendulum");
        return st ? st : parse_pendulum(P, pend, ppath, a);
    }
    return parse_beam_form(P, g, path, a);
}

static dva_status absorber_elem(parser *P, const node *g, const char *path,
                                int i)
{
    dva_status st = parse_absorber(P, g, path, &P->p->abs[i]);
    if (!st && dva_problem_absorber(P->p, P->p->abs[i].name) >= 0)
        return fail_at(P, g, path, "expected unique absorber names, found "
                       "\"%s\" twice", P->p->abs[i].name);
    if (!st)
        P->p->n_abs = i + 1;
    return st;
}

/* ---- optimize and pareto ---------------------------------------------- */

static const char *const measure_names[] = {"peak", "rms", "band"};
static const char *const limit_names[] = {"fatigue_sf_min", "yield_sf_min",
                                          "max_angle_deg", "max_added_mass"};

/* Index of name in a table of n names, or -1. */
static int name_index(const char *const *names, int n, const char *name)
{
    for (int i = 0; i < n; i++)
        if (strcmp(names[i], name) == 0)
            return i;
    return -1;
}

const char *dva_measure_name(dva_measure m) { return measure_names[m]; }
const char *dva_limit_name(dva_limit l) { return limit_names[l]; }

int dva_measure_find(const char *name)
{
    return name_index(measure_names, 3, name);
}

int dva_limit_find(const char *name)
{
    return name_index(limit_names, 4, name);
}

/* NLopt algorithms that take bound and inequality constraints and work
 * with this problem's callbacks (NLopt 2.7's AUGLAG family crashes or
 * refuses them). */
static const char *const algorithms[] = {"auto", "LD_SLSQP", "LD_MMA",
    "LD_CCSAQ", "LN_COBYLA", "GN_ISRES", "GN_ORIG_DIRECT", "GN_ORIG_DIRECT_L"};
#define N_ALGORITHMS (int)(sizeof algorithms / sizeof *algorithms)

const char *dva_algorithm_name(int i)
{
    return i >= 0 && i < N_ALGORITHMS ? algorithms[i] : NULL;
}

/* An integer member in [lo, hi]; optional when present is non-NULL. */
static dva_status get_int(parser *P, const node *g, const char *base,
                          const char *key, long lo, long hi, long *out,
                          int *present)
{
    char path[256], what[96];
    join(path, sizeof path, base, key);
    snprintf(what, sizeof what, "an integer in [%ld, %ld]", lo, hi);
    node *s = config_setting_get_member(g, key);
    if (present)
        *present = s != NULL;
    if (!s && present)
        return DVA_OK;
    int t = s ? config_setting_type(s) : -1;
    if (t != CONFIG_TYPE_INT && t != CONFIG_TYPE_INT64)
        return expected(P, g, s, path, what);
    long long v = config_setting_get_int64(s);
    if (v < lo || v > hi)
        return expected(P, g, s, path, what);
    *out = (long)v;
    return DVA_OK;
}

static dva_status parse_objective(parser *P, const node *g, dva_optimize_spec *o)
{
    char m[DVA_NAME_MAX] = "peak";
    int has;
    dva_status st = check_keys(P, g, "optimize.objective", NULL);
    if (!st) st = get_ref(P, g, "optimize.objective", "joint", "joint",
                          dva_problem_joint, &o->joint);
    if (!st) st = get_str(P, g, "optimize.objective", "measure", m, sizeof m, &has);
    if (st)
        return st;
    if (dva_measure_find(m) >= 0) {
        o->measure = (dva_measure)dva_measure_find(m);
        return DVA_OK;
    }
    return expected(P, g, config_setting_get_member(g, "measure"),
                    "optimize.objective.measure", "\"peak\", \"rms\" or \"band\"");
}

static dva_status parse_band(parser *P, const node *g, dva_optimize_spec *o)
{
    long pts = o->band_points;
    int has;
    dva_status st = check_keys(P, g, "optimize.band", NULL);
    if (!st) st = get_num(P, g, "optimize.band", "half_width_hz", R_POSITIVE,
                          &o->band_half_width_hz, &has);
    if (!st) st = get_int(P, g, "optimize.band", "points", 2, 64, &pts, &has);
    o->band_points = (int)pts;
    return st;
}

static dva_status parse_variable(parser *P, const node *g, const char *path,
                                 dva_variable *v)
{
    dva_status st = check_keys(P, g, path, NULL);
    if (!st) st = get_ref(P, g, path, "absorber", "absorber",
                          dva_problem_absorber, &v->absorber);
    if (!st) st = get_str(P, g, path, "key", v->key, sizeof v->key, NULL);
    if (!st) st = get_num(P, g, path, "min", R_POSITIVE, &v->min, NULL);
    if (!st) st = get_num(P, g, path, "max", R_POSITIVE, &v->max, NULL);
    if (st)
        return st;
    char kpath[256];
    dva_absorber *a = &P->p->abs[v->absorber];
    if (!dva_absorber_field(a, v->key)) {
        join(kpath, sizeof kpath, path, "key");
        return fail_at(P, config_setting_get_member(g, "key"), kpath,
                       "expected a numeric key that absorber \"%s\" has (%s; "
                       "beta or damping as the absorber gives it), found \"%s\"",
                       a->name, dva_absorber_field_names(a->form), v->key);
    }
    if (!(v->min < v->max)) {
        join(kpath, sizeof kpath, path, "max");
        return fail_at(P, config_setting_get_member(g, "max"), kpath,
                       "expected max > min (%.17g), found %.17g", v->min, v->max);
    }
    return DVA_OK;
}

static dva_status variable_elem(parser *P, const node *g, const char *path,
                                int i)
{
    dva_optimize_spec *o = &P->p->opt;
    dva_status st = parse_variable(P, g, path, &o->var[i]);
    for (int j = 0; !st && j < i; j++)
        if (o->var[j].absorber == o->var[i].absorber
            && strcmp(o->var[j].key, o->var[i].key) == 0)
            return fail_at(P, g, path, "expected each variable once, found "
                           "%s of \"%s\" twice", o->var[i].key,
                           P->p->abs[o->var[i].absorber].name);
    if (!st)
        o->n_var = i + 1;
    return st;
}

static dva_status parse_constraints(parser *P, const node *g, dva_limits *c)
{
    static const range R_ANGLE = {0, 180, 1, 0};
    const char *b = "optimize.constraints";
    double deg = 0;
    dva_status st = check_keys(P, g, b, NULL);
    if (!st) st = get_num(P, g, b, "fatigue_sf_min", R_POSITIVE,
                          &c->fatigue_sf_min, &c->has_fatigue_sf_min);
    if (!st) st = get_num(P, g, b, "yield_sf_min", R_POSITIVE, &c->yield_sf_min,
                          &c->has_yield_sf_min);
    if (!st) st = get_num(P, g, b, "max_angle_deg", R_ANGLE, &deg,
                          &c->has_max_angle);
    if (!st) st = get_num(P, g, b, "max_added_mass", R_POSITIVE,
                          &c->max_added_mass, &c->has_max_added_mass);
    if (!st) st = get_num(P, g, b, "beam_mode_ratio_min", R_POSITIVE,
                          &c->beam_mode_ratio_min, &c->has_beam_mode_ratio_min);
    if (!st) st = get_num(P, g, b, "transient_yield_sf_min", R_POSITIVE,
                          &c->transient_yield_sf_min,
                          &c->has_transient_yield_sf_min);

    if (!st) st = get_num(P, g, b, "linearity_error_max_pct", R_POSITIVE,
                          &c->linearity_error_max_pct,
                          &c->has_linearity_error_max_pct);
    c->max_angle = deg * M_PI / 180.0;
    return st;
}

/* optimize.gradient: "analytic" (the default) or "fd". */
static dva_status parse_gradient(parser *P, const node *g, dva_optimize_spec *o)
{
    static const char *const names[] = {"analytic", "fd"};
    char name[DVA_NAME_MAX] = "analytic";
    int has;
    dva_status st = get_str(P, g, "optimize", "gradient", name, sizeof name, &has);
    int k = name_index(names, 2, name);
    if (!st && k < 0)
        return expected(P, g, config_setting_get_member(g, "gradient"),
                        "optimize.gradient", "\"analytic\" or \"fd\"");
    o->gradient = k == 1 ? DVA_GRADIENT_FD : DVA_GRADIENT_ANALYTIC;
    return st;
}

/* The optimiser's settings: algorithm, starts and stopping rules. */
static dva_status parse_search(parser *P, const node *g, dva_optimize_spec *o)
{
    const char *b = "optimize";
    long starts = o->starts, seed = (long)o->seed;
    int has;
    dva_status st = get_str(P, g, b, "algorithm", o->algorithm,
                            sizeof o->algorithm, &has);
    if (!st) st = get_int(P, g, b, "starts", 1, 100000, &starts, &has);
    if (!st) st = get_int(P, g, b, "seed", 1, 2147483647L, &seed, &has);
    if (!st) st = get_int(P, g, b, "max_evaluations", 1, 2000000000L,
                          &o->max_evaluations, &has);
    if (!st) st = get_num(P, g, b, "xtol_rel", R_POSITIVE, &o->xtol_rel, &has);
    if (!st) st = parse_gradient(P, g, o);
    o->starts = (int)starts;
    o->seed = (unsigned long)seed;
    if (!st && name_index(algorithms, N_ALGORITHMS, o->algorithm) < 0) {
        char what[400];
        dva_problem_key_range(dva_problem_key_find(b, "algorithm", NULL), what,
                              sizeof what);
        return expected(P, g, config_setting_get_member(g, "algorithm"),
                        "optimize.algorithm", what);
    }
    return st;
}

static dva_status parse_optimize(parser *P, const node *g)
{
    dva_optimize_spec *o = &P->p->opt;
    node *obj, *band, *vars, *cons;
    *o = (dva_optimize_spec){.present = 1, .joint = P->p->arm.n_segments - 1,
        .band_half_width_hz = 0.3, .band_points = 13, .algorithm = "auto",
        .starts = 32, .seed = 1, .max_evaluations = 200000, .xtol_rel = 1e-8};
    dva_status st = check_keys(P, g, "optimize", NULL);
    if (!st) st = get_node(P, g, "optimize", "objective", CONFIG_TYPE_GROUP,
                           "a group { ... }", &obj, 0);
    if (!st && obj) st = parse_objective(P, obj, o);
    if (!st) st = get_node(P, g, "optimize", "band", CONFIG_TYPE_GROUP,
                           "a group { ... }", &band, 0);
    if (!st && band) st = parse_band(P, band, o);
    if (!st) st = get_node(P, g, "optimize", "variables", CONFIG_TYPE_LIST,
                           "a list ( { ... }, ... ) of variables", &vars, 1);
    if (!st) st = parse_list(P, vars, "optimize.variables", 1,
                             DVA_MAX_VARIABLES, "variables", variable_elem);
    if (!st) st = get_node(P, g, "optimize", "constraints", CONFIG_TYPE_GROUP,
                           "a group { ... }", &cons, 0);
    if (!st && cons) st = parse_constraints(P, cons, &o->limits);
    if (!st) st = parse_search(P, g, o);
    return st;
}

static dva_status parse_pareto(parser *P, const node *g)
{
    dva_pareto_spec *s = &P->p->pareto;
    long pts = 21;
    dva_status st = check_keys(P, g, "pareto", NULL);
    if (!st) st = get_str(P, g, "pareto", "constraint", s->constraint,
                          sizeof s->constraint, NULL);
    if (!st) st = get_num(P, g, "pareto", "from", R_POSITIVE, &s->from, NULL);
    if (!st) st = get_num(P, g, "pareto", "to", R_POSITIVE, &s->to, NULL);
    if (!st) st = get_int(P, g, "pareto", "points", 2, 10000, &pts, NULL);
    if (st)
        return st;
    s->points = (int)pts;
    s->present = 1;
    if (dva_limit_find(s->constraint) >= 0) {
        s->limit = (dva_limit)dva_limit_find(s->constraint);
        return DVA_OK;
    }
    return expected(P, g, config_setting_get_member(g, "constraint"),
                    "pareto.constraint", "one of fatigue_sf_min, yield_sf_min, "
                    "max_angle_deg, max_added_mass");
}

/* ---- the whole file ---------------------------------------------------- */

/* The formulation's topology rules, each reported at the key it concerns:
 * the segment list, the device's segment, each absorber's segment. */
static dva_status check_topology(parser *P, const node *root)
{
    dva_problem *p = P->p;
    dva_ctx inner;
    dva_ctx_init(&inner);
    node *arm = config_setting_get_member(root, "arm");
    if (dva_model_check(&p->arm, NULL, NULL, 0, &inner))
        return fail_at(P, config_setting_get_member(arm, "segments"),
                       "arm.segments", "%s", inner.msg);
    if (p->device.present
        && dva_model_check(&p->arm, &p->device, NULL, 0, &inner)) {
        node *d = config_setting_get_member(root, "device");
        return fail_at(P, config_setting_get_member(d, "segment"),
                       "device.segment", "%s", inner.msg);
    }
    for (int i = 0; i < p->n_abs; i++) {
        dva_pendulum pend;
        /* eq. (12) has no place for the block's inertia: "fe" keeps a point
         * mass there */
        p->abs[i].point_mass = p->arm.form == &dva_formulation_gebai2016;
        dva_absorber_pendulum(&p->abs[i], p->mat, &pend);
        if (dva_model_check(&p->arm, NULL, &pend, 1, &inner) == DVA_OK)
            continue;
        char path[64];
        node *a = config_setting_get_elem(config_setting_get_member(root,
                                                                    "absorbers"), i);
        snprintf(path, sizeof path, "absorbers[%d].segment", i);
        return fail_at(P, config_setting_get_member(a, "segment"), path, "%s",
                       inner.msg);
    }
    return DVA_OK;
}

static dva_status parse_root(parser *P, const node *root)
{
    dva_problem *p = P->p;
    node *arm, *exc, *rnd, *dev, *abs, *mats, *fat, *opt, *par, *grav, *lim;
    int has;
    dva_status st = check_keys(P, root, "", NULL);
    if (!st) st = get_str(P, root, "", "name", p->name, sizeof p->name, NULL);
    /* the name is the default output directory results/<name>/ */
    if (!st && (strchr(p->name, '/') || p->name[0] == '.'))
        st = fail_at(P, config_setting_get_member(root, "name"), "name",
                     "expected a name without '/' that does not start with "
                     "'.' (it names the output directory), found \"%s\"",
                     p->name);
    if (!st) st = get_str(P, root, "", "description", p->description,
                          sizeof p->description, &has);
    if (!st) st = get_node(P, root, "", "arm", CONFIG_TYPE_GROUP,
                           "a group { ... }", &arm, 1);
    if (!st) st = parse_arm(P, arm);
    if (!st) st = get_node(P, root, "", "excitation", CONFIG_TYPE_LIST,
                           "a list ( { ... }, ... ) of harmonics", &exc, 1);
    if (!st) st = parse_list(P, exc, "excitation", 1, DVA_MAX_HARMONICS,
                             "harmonics", harmonic_elem);
    if (!st) st = get_node(P, root, "", "random", CONFIG_TYPE_GROUP,
                           "a group { ... }", &rnd, 0);
    if (!st) st = parse_random(P, rnd);
    if (!st) st = get_node(P, root, "", "device", CONFIG_TYPE_GROUP,
                           "a group { ... }", &dev, 0);
    if (!st && dev) st = parse_device(P, dev);
    if (!st) st = get_node(P, root, "", "gravity", CONFIG_TYPE_GROUP,
                           "a group { ... }", &grav, 0);
    if (!st && grav) st = parse_gravity(P, grav);
    if (!st) st = get_node(P, root, "", "materials", CONFIG_TYPE_LIST,
                           "a list ( { ... }, ... ) of materials", &mats, 0);
    if (!st && mats) st = parse_list(P, mats, "materials", 0,
                                     DVA_MAX_MATERIALS, "materials",
                                     material_elem);
    if (!st) st = get_node(P, root, "", "fatigue", CONFIG_TYPE_GROUP,
                           "a group { ... }", &fat, 0);
    if (!st) st = parse_fatigue(P, fat);
    if (!st) st = get_node(P, root, "", "limits", CONFIG_TYPE_GROUP,
                           "a group { ... }", &lim, 0);
    if (!st) st = parse_limits(P, lim);
    if (!st) st = get_node(P, root, "", "absorbers", CONFIG_TYPE_LIST,
                           "a list ( { ... }, ... ) of absorbers", &abs, 0);
    if (!st && abs) st = parse_list(P, abs, "absorbers", 0, DVA_MAX_ABSORBERS,
                                    "absorbers", absorber_elem);
    if (!st) st = check_topology(P, root);
    if (!st) st = get_node(P, root, "", "optimize", CONFIG_TYPE_GROUP,
                           "a group { ... }", &opt, 0);
    if (!st && opt) st = parse_optimize(P, opt);
    if (!st) st = get_node(P, root, "", "pareto", CONFIG_TYPE_GROUP,
                           "a group { ... }", &par, 0);
    if (!st && par) st = parse_pareto(P, par);
    if (!st && par && !opt)
        st = fail_at(P, par, "pareto", "expected an optimize = { ... } block "
                     "beside pareto (the sweep optimises at every level)");
    return st;
}

/* Every string of the file (names, --set values included) is UTF-8: the
 * JSON outputs carry them, and jansson refuses anything else. The format
 * nests five deep; deeper input is refused before it can exhaust the
 * stack of this walk. */
static dva_status check_text(parser *P, const node *s, const char *path,
                             int depth)
{
    if (depth > 32)
        return fail_at(P, s, path, "expected groups and lists nested at most "
                       "32 deep, found deeper");
    if (config_setting_type(s) == CONFIG_TYPE_STRING) {
        const char *v = config_setting_get_string(s);
        long bad = dva_utf8_invalid(v);
        if (bad >= 0)
            return fail_at(P, s, path, "expected UTF-8 text, found the byte "
                           "0x%02X at offset %ld, which is not UTF-8",
                           (unsigned char)v[bad], bad);
        return DVA_OK;
    }
    int group = config_setting_type(s) == CONFIG_TYPE_GROUP;
    for (int i = 0; i < config_setting_length(s); i++) {
        const node *e = config_setting_get_elem(s, i);
        char sub[256];
        if (group)
            join(sub, sizeof sub, path, config_setting_name(e));
        else
            join_index(sub, sizeof sub, path, i);
        dva_status st = check_text(P, e, sub, depth + 1);
        if (st)
            return st;
    }
    return DVA_OK;
}

/* Joint moments within a human range: tremor moments are of the order of
 * 1 N m, and the largest joint moments a person makes are a few hundred. */
#define DVA_MAX_AMPLITUDE 1000.0

/* The excitation, after parsing: something to reduce, and a moment a body
 * makes (all-zero amplitudes give 0 % reductions and infinite safety
 * factors that look like results). */
static dva_status check_excitation(parser *P, const node *root)
{
    const node *exc = config_setting_get_member(root, "excitation");
    int any = 0;
    for (int i = 0; i < P->p->n_exc; i++) {
        double a = P->p->exc[i].amplitude;
        any |= a > 0;
        if (a > DVA_MAX_AMPLITUDE) {
            char path[64];
            snprintf(path, sizeof path, "excitation[%d].amplitude", i);
            return fail_at(P, config_setting_get_member(
                               config_setting_get_elem(exc, i), "amplitude"),
                           path, "expected a joint moment of at most %g N m, "
                           "found %g N m", DVA_MAX_AMPLITUDE, a);
        }
    }
    if (!any)
        return fail_at(P, exc, "excitation", "expected at least one harmonic "
                       "with a non-zero amplitude, found %d, all zero (there "
                       "is no tremor to reduce)", P->p->n_exc);
    return DVA_OK;
}

static dva_status parse_config(config_t *cfg, const char *path,
                               dva_problem *out, dva_ctx *ctx)
{
    parser P = {path, ctx, out};
    /* the PSD tables are filled as read (n_psd of them): the rest of
     * their 32 kB stays untouched (dva_problem_copy) */
    memset(out, 0, offsetof(dva_problem, psd));
    snprintf(out->path, sizeof out->path, "%s", path);
    const node *root = config_root_setting(cfg);
    dva_status st = check_text(&P, root, "", 0);
    if (!st)
        st = parse_root(&P, root);
    if (!st)
        st = check_excitation(&P, root);
    return st;
}

/* ---- the text, before and after libconfig reads it --------------------- */

/* A light tokenizer of libconfig 1.5's grammar (comments, strings, names,
 * numbers, brackets) that knows the key path at each point of the text. It
 * serves the checks libconfig does not make (wide integer literals, which it
 * wraps silently) and its errors that carry a line only (a duplicate key,
 * nan or inf, an unterminated string), so that each names its key. */
#define SCAN_DEPTH 32

typedef struct {
    int line;
    char *path;
} scan_key;

typedef struct {
    int line, depth, pending; /* pending: a key waits for its value */
    char path[256];
    size_t len[SCAN_DEPTH];   /* path length at each depth */
    char kind[SCAN_DEPTH];    /* '{', '(' or '[' */
    int index[SCAN_DEPTH];    /* entry index in a list or an array */
    scan_key *keys;
    int n_keys, cap_keys;
    int string_line;          /* a string left open at a line end, or 0 */
    int wide_line;            /* the first wrapping integer literal, or 0 */
    const char *wide;
    int wide_len;
    char wide_path[256];
    int nonfinite_line;       /* the first nan/inf word, or 0 */
    char nonfinite[16], nonfinite_path[256];
} scanner;

static void scan_free(scanner *S)
{
    for (int i = 0; i < S->n_keys; i++)
        free(S->keys[i].path);
    free(S->keys);
}

static void scan_cut(scanner *S, size_t n)
{
    S->path[n < sizeof S->path ? n : sizeof S->path - 1] = '\0';
}

/* The path of the value at the current point: the pending key, or the
 * current entry of the list or array. */
static void scan_value_path(const scanner *S, char *out, size_t n)
{
    if (!S->pending && S->depth > 0 && S->kind[S->depth] != '{')
        join_index(out, n, S->path, S->index[S->depth]);
    else
        snprintf(out, n, "%s", S->path);
}

static void scan_open(scanner *S, char kind)
{
    char entry[256];
    scan_value_path(S, entry, sizeof entry);
    S->pending = 0;
    if (S->depth + 1 >= SCAN_DEPTH)
        return;
    S->depth++;
    snprintf(S->path, sizeof S->path, "%s", entry);
    S->len[S->depth] = strlen(S->path);
    S->kind[S->depth] = kind;
    S->index[S->depth] = 0;
}

static void scan_close(scanner *S)
{
    if (S->depth > 0)
        S->depth--;
    scan_cut(S, S->len[S->depth]);
}

static void scan_key_name(scanner *S, const char *name, int n)
{
    scan_cut(S, S->len[S->depth]);
    size_t at = strlen(S->path);
    snprintf(S->path + at, sizeof S->path - at, "%s%.*s", at ? "." : "", n,
             name);
    S->pending = 1;
    if (S->n_keys == S->cap_keys) {
        int cap = S->cap_keys ? 2 * S->cap_keys : 64;
        scan_key *k = realloc(S->keys, sizeof *k * (size_t)cap);
        if (!k)
            return; /* messages only lose their key */
        S->keys = k;
        S->cap_keys = cap;
    }
    char *copy = strdup(S->path);
    if (copy)
        S->keys[S->n_keys++] = (scan_key){S->line, copy};
}

/* Is the digit string d[0..n) (leading zeros allowed) above limit? */
static int digits_exceed(const char *d, int n, const char *limit)
{
    while (n > 1 && *d == '0') {
        d++;
        n--;
    }
    int ln = (int)strlen(limit);
    if (n != ln)
        return n > ln;
    for (int i = 0; i < n; i++)
        if (tolower((unsigned char)d[i]) != limit[i])
            return tolower((unsigned char)d[i]) > limit[i];
    return 0;
}

/* The number at c (sign included); *end past it. 1 when it is an integer
 * libconfig 1.5 would wrap: more than 32 bits without the L suffix
 * (decimal through atoi, hex through strtoul into an int), more than 64
 * bits with it. */
static int scan_number(const char *c, const char **end)
{
    int neg = *c == '-';
    c += *c == '-' || *c == '+';
    int hex = c[0] == '0' && (c[1] == 'x' || c[1] == 'X');
    const char *d = c += hex ? 2 : 0;
    while (hex ? isxdigit((unsigned char)*c) : isdigit((unsigned char)*c))
        c++;
    int n = (int)(c - d);
    if (!hex && (*c == '.' || *c == 'e' || *c == 'E')) { /* a real */
        for (c += *c == '.'; isdigit((unsigned char)*c); c++)
            ;
        if (*c == 'e' || *c == 'E') {
            c += 1 + (c[1] == '-' || c[1] == '+');
            while (isdigit((unsigned char)*c))
                c++;
        }
        *end = c;
        return 0;
    }
    int wide = *c == 'L';
    c += wide;
    c += wide && *c == 'L';
    *end = c;
    const char *limit = hex ? (wide ? "7fffffffffffffff" : "7fffffff")
        : wide ? (neg ? "9223372036854775808" : "9223372036854775807")
        : neg ? "2147483648" : "2147483647";
    return n > 0 && digits_exceed(d, n, limit);
}

static int is_name_char(char c, int first)
{
    return isalpha((unsigned char)c) || c == '*'
        || (!first && (isdigit((unsigned char)c) || c == '-' || c == '_'));
}

/* A name: a key when "=" or ":" follows, else a word value (true, nan). */
static const char *scan_word(scanner *S, const char *c)
{
    const char *e = c + 1;
    while (is_name_char(*e, 0))
        e++;
    const char *after = e;
    while (*after == ' ' || *after == '\t' || *after == '\r')
        after++;
    int n = (int)(e - c);
    if (*after == '=' || *after == ':') {
        scan_key_name(S, c, n);
        return e;
    }
    static const char *const nonfinite[] = {"nan", "inf", "infinity"};
    for (int i = 0; i < 3 && !S->nonfinite_line; i++)
        if ((int)strlen(nonfinite[i]) == n && strncasecmp(c, nonfinite[i], n) == 0) {
            S->nonfinite_line = S->line;
            snprintf(S->nonfinite, sizeof S->nonfinite, "%.*s", n, c);
            scan_value_path(S, S->nonfinite_path, sizeof S->nonfinite_path);
        }
    S->pending = 0;
    return e;
}

static const char *scan_string(scanner *S, const char *c)
{
    int start = S->line;
    for (c++; *c && *c != '"'; c++) {
        if (*c == '\\' && c[1])
            c++;
        S->line += *c == '\n';
    }
    if ((S->line != start || !*c) && !S->string_line)
        S->string_line = start;
    S->pending = 0;
    return *c ? c + 1 : c;
}

static const char *scan_comment(scanner *S, const char *c)
{
    if (c[0] == '/' && c[1] == '*') {
        for (c += 2; *c && !(c[0] == '*' && c[1] == '/'); c++)
            S->line += *c == '\n';
        return *c ? c + 2 : c;
    }
    while (*c && *c != '\n')
        c++;
    return c;
}

static void scan_text(scanner *S, const char *text)
{
    memset(S, 0, sizeof *S);
    S->line = 1;
    for (const char *c = text; *c;) {
        if (*c == '\n') {
            S->line++;
            c++;
        } else if (*c == '#' || (c[0] == '/' && (c[1] == '/' || c[1] == '*')))
            c = scan_comment(S, c);
        else if (*c == '"')
            c = scan_string(S, c);
        else if (*c == '{' || *c == '(' || *c == '[')
            scan_open(S, *c++);
        else if (*c == '}' || *c == ')' || *c == ']') {
            scan_close(S);
            c++;
        } else if (*c == ',' || *c == ';') {
            if (*c == ',' && S->depth > 0)
                S->index[S->depth]++;
            scan_cut(S, S->len[S->depth]);
            S->pending = 0;
            c++;
        } else if (isdigit((unsigned char)*c) || ((*c == '-' || *c == '+'
                   || *c == '.') && (isdigit((unsigned char)c[1])
                   || (c[1] == '.' && isdigit((unsigned char)c[2]))))) {
            const char *e;
            if (scan_number(c, &e) && !S->wide_line) {
                S->wide_line = S->line;
                S->wide = c;
                S->wide_len = (int)(e - c);
                scan_value_path(S, S->wide_path, sizeof S->wide_path);
            }
            S->pending = 0;
            c = e > c ? e : c + 1;
        } else if (is_name_char(*c, 1))
            c = scan_word(S, c);
        else
            c++;
    }
}

/* libconfig 1.5 keeps integer literals in 32 bits without the L suffix and
 * wraps them silently (E = 189600000000 reads as 621438976, starts =
 * 0x100000020 as 32): refuse every decimal or hex literal that would wrap. */
static dva_status check_wide_integers(const char *text, const char *path,
                                      dva_ctx *ctx)
{
    scanner S;
    scan_text(&S, text);
    dva_status st = DVA_OK;
    if (S.wide_line) {
        int wide = memchr(S.wide, 'L', (size_t)S.wide_len) != NULL;
        int hex = memchr(S.wide, 'x', (size_t)S.wide_len)
               || memchr(S.wide, 'X', (size_t)S.wide_len);
        char want[128];
        if (hex)
            snprintf(want, sizeof want, "at most %s", wide
                     ? "0x7FFFFFFFFFFFFFFFL" : "0x7FFFFFFF (or the L suffix)");
        else
            snprintf(want, sizeof want, "a real such as %.*s.0", S.wide_len
                     - wide, S.wide);
        st = dva_fail(ctx, DVA_EINPUT, "%s:%d: %s%sinteger literal %.*s does "
                      "not fit libconfig's %s integers (it would be read "
                      "wrapped): expected %s", path, S.wide_line, S.wide_path,
                      S.wide_path[0] ? ": " : "", S.wide_len, S.wide,
                      wide ? "64-bit" : "32-bit", want);
    }
    scan_free(&S);
    return st;
}

/* The key at line `line`, found in a scan: one set twice in the same group
 * (for a duplicate), else the last key at or before it. */
static const char *key_near(const scanner *S, int line, int duplicate,
                            int *first_line)
{
    const char *last = NULL;
    *first_line = 0;
    for (int i = 0; i < S->n_keys && S->keys[i].line <= line; i++) {
        last = S->keys[i].path;
        if (!duplicate || S->keys[i].line != line)
            continue;
        for (int j = 0; j < i; j++)
            if (strcmp(S->keys[j].path, S->keys[i].path) == 0) {
                *first_line = S->keys[j].line;
                return S->keys[i].path;
            }
    }
    return last;
}

/* The file of an @include on line `line` of text, into out. */
static void include_on_line(const char *text, int line, char *out, size_t n)
{
    out[0] = '\0';
    for (int l = 1; *text && l < line; text++)
        l += *text == '\n';
    const char *inc = strstr(text, "@include");
    const char *eol = strchr(text, '\n');
    if (!inc || (eol && inc > eol) || !(inc = strchr(inc, '"')))
        return;
    size_t len = strcspn(inc + 1, "\"\n");
    snprintf(out, n, "%.*s", (int)len, inc + 1);
}

static const char *string_key(const scanner *S)
{
    int first;
    const char *key = key_near(S, S->string_line, 0, &first);
    return key ? key : "?";
}

/* libconfig's error, with the file it happened in (an included one too)
 * and, where the text tells, the key. */
static dva_status syntax_error(const config_t *cfg, const char *text,
                               const char *path, dva_ctx *ctx)
{
    if (config_error_type(cfg) == CONFIG_ERR_FILE_IO)
        return dva_fail(ctx, DVA_EINPUT, "%s: cannot read the file (%s)",
                        path, config_error_text(cfg));
    const char *what = config_error_text(cfg), *in = config_error_file(cfg);
    int line = config_error_line(cfg);
    const char *dir = config_get_include_dir(cfg);
    if (in && strcmp(in, path) != 0)
        return dva_fail(ctx, DVA_EINPUT, "%s%s%s:%d: syntax error%s%s (in a "
                        "file included by %s)", in[0] != '/' && dir ? dir : "",
                        in[0] != '/' && dir ? "/" : "", in, line,
                        strcmp(what, "syntax error") ? ": " : "",
                        strcmp(what, "syntax error") ? what : "", path);
    if (strcmp(what, "cannot open include file") == 0) {
        char inc[DVA_PATH_MAX], full[2 * DVA_PATH_MAX];
        include_on_line(text, line, inc, sizeof inc);
        /* libconfig keeps the reason to itself: ask the file system */
        snprintf(full, sizeof full, "%s%s%s", inc[0] != '/' && dir ? dir : "",
                 inc[0] != '/' && dir ? "/" : "", inc);
        FILE *f = fopen(full, "r");
        const char *why = f ? "unreadable" : strerror(errno);
        if (f)
            fclose(f);
        return dva_fail(ctx, DVA_EINPUT, "%s:%d: @include \"%s\": cannot open "
                        "the file (%s; a path is taken relative to the "
                        "including file's directory)", path, line, inc, why);
    }
    scanner S;
    scan_text(&S, text);
    int dup = strcmp(what, "duplicate setting name") == 0, first;
    const char *key = key_near(&S, line, dup, &first);
    dva_status st;
    if (dup && first)
        st = dva_fail(ctx, DVA_EINPUT, "%s:%d: syntax error: %s: duplicate key "
                      "(first set on line %d)", path, line, key, first);
    else if (S.nonfinite_line && S.nonfinite_line <= line)
        st = dva_fail(ctx, DVA_EINPUT, "%s:%d: syntax error: %s: expected a "
                      "finite number, found %s (non-finite numbers are not "
                      "allowed)", path, S.nonfinite_line,
                      S.nonfinite_path[0] ? S.nonfinite_path : "?",
                      S.nonfinite);
    else if (S.string_line && S.string_line <= line)
        st = dva_fail(ctx, DVA_EINPUT, "%s:%d: syntax error: %s: unterminated "
                      "string? (the string opened here runs past its line)",
                      path, S.string_line, string_key(&S));
    else if (key)
        st = dva_fail(ctx, DVA_EINPUT, "%s:%d: syntax error%s%s (near key %s)",
                      path, line, strcmp(what, "syntax error") ? ": " : "",
                      strcmp(what, "syntax error") ? what : "", key);
    else
        st = dva_fail(ctx, DVA_EINPUT, "%s:%d: syntax error%s%s", path, line,
                      strcmp(what, "syntax error") ? ": " : "",
                      strcmp(what, "syntax error") ? what : "");
    scan_free(&S);
    return st;
}

/* @include paths are the including file's business: relative to its
 * directory, not to wherever dva runs (libconfig copies the string). */
static void set_include_dir(config_t *cfg, const char *path)
{
    const char *slash = strrchr(path, '/');
    char dir[DVA_PATH_MAX];
    if (!slash || slash - path >= (long)sizeof dir)
        return;
    snprintf(dir, sizeof dir, "%.*s", slash == path ? 1 : (int)(slash - path),
             path);
    config_set_include_dir(cfg, dir);
}

/* The whole file as a string (NULL when it cannot be read). */
/* The whole file, or NULL with errno saying why. */
static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    char *buf = NULL;
    struct stat sb;
    errno = 0;
    long n = fstat(fileno(f), &sb) != 0 ? -1
        : S_ISDIR(sb.st_mode) ? (errno = EISDIR, -1) /* glibc opens those */
        : fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
    if (n >= 0 && fseek(f, 0, SEEK_SET) == 0 && (buf = malloc((size_t)n + 1))) {
        if (fread(buf, 1, (size_t)n, f) != (size_t)n) {
            free(buf);
            buf = NULL;
        } else
            buf[n] = '\0';
    }
    int err = buf ? 0 : errno ? errno : EIO;
    fclose(f);
    errno = err;
    return buf;
}

/* Child of s named by one path component: a member, a list index, or the
 * list entry whose `name` is comp. NULL when there is none. */
static node *child(node *s, const char *comp)
{
    int t = config_setting_type(s);
    if (t == CONFIG_TYPE_GROUP)
        return config_setting_get_member(s, comp);
    long idx;
    if (dva_parse_int(comp, 0, config_setting_length(s) - 1, &idx) == 0)
        return config_setting_get_elem(s, (unsigned)idx);
    for (int i = 0; t == CONFIG_TYPE_LIST && i < config_setting_length(s); i++) {
        node *e = config_setting_get_elem(s, i);
        const char *name;
        if (config_setting_lookup_string(e, "name", &name)
            && strcmp(name, comp) == 0)
            return e;
    }
    return NULL;
}

/* A group the grammar has at comp of the group at gpath (its pattern:
 * "absorbers[].tip"), made empty in s for an override to fill; NULL when
 * the grammar has none there (a list entry is never made). */
static node *add_group(node *s, const char *gpath, const char *comp,
                       const dva_override *ov)
{
    const dva_key *k = dva_problem_key_find(gpath, comp, NULL);
    if (!k || k->type != DVA_KEY_GROUP
        || config_setting_type(s) != CONFIG_TYPE_GROUP)
        return NULL;
    node *c = config_setting_add(s, comp, CONFIG_TYPE_GROUP);
    if (c) /* its messages name the override, not a line of the file */
        config_setting_set_hook(c, (void *)ov);
    return c;
}

/* "no COMP in the problem file", with the groups the grammar has there
 * when s is a group. */
static dva_status no_group(const dva_override *ov, node *s, const char *gpath,
                           const char *comp, dva_ctx *ctx)
{
    char names[DVA_MSG_MAX / 2] = "";
    size_t n = 0, total;
    const dva_key *k = dva_problem_keys(&total);
    for (size_t i = 0; config_setting_type(s) == CONFIG_TYPE_GROUP && i < total;
         i++)
        if (k[i].type == DVA_KEY_GROUP && dva_problem_key_find(gpath, k[i].name,
                                                               NULL) == &k[i])
            n += (size_t)snprintf(names + n, n < sizeof names ? sizeof names - n : 0,
                                  "%s%s", n ? ", " : "", k[i].name);
    if (!names[0])
        return dva_fail(ctx, DVA_EINPUT, "--set %s: no \"%s\" in the problem "
                        "file", ov->key, comp);
    return dva_fail(ctx, DVA_EINPUT, "--set %s: no \"%s\" in the problem "
                    "file, and no such group (a group here is one of: %s)",
                    ov->key, comp, names);
}

/* Replace (or add) the setting at ov->key with ov->value; a missing group
 * on the way that the grammar knows is made (--set gravity.g=9.81 on a
 * file without gravity). */
static dva_status apply_override(config_t *cfg, const dva_override *ov,
                                 dva_ctx *ctx)
{
    char buf[512], gpath[512] = "", *save, *comp, *next;
    double v;
    int numeric = dva_parse_double(ov->value, &v) == 0;
    snprintf(buf, sizeof buf, "%s", ov->key);
    node *s = config_root_setting(cfg);
    for (comp = strtok_r(buf, ".", &save); comp; comp = next) {
        next = strtok_r(NULL, ".", &save);
        node *c = child(s, comp);
        if (next && !c && !(c = add_group(s, gpath, comp, ov)))
            return no_group(ov, s, gpath, comp, ctx);
        if (next) {
            size_t at = strlen(gpath);
            if (config_setting_type(s) == CONFIG_TYPE_LIST)
                snprintf(gpath + at, sizeof gpath - at, "[]");
            else
                snprintf(gpath + at, sizeof gpath - at, "%s%s", at ? "." : "",
                         comp);
            s = c;
            continue;
        }
        if (config_setting_type(s) == CONFIG_TYPE_ARRAY && c && numeric) {
            if (config_setting_set_float(c, v) != CONFIG_TRUE)
                return dva_fail(ctx, DVA_EINPUT, "--set %s: cannot set", ov->key);
            config_setting_set_hook(c, (void *)ov);
            return DVA_OK;
        }
        if (config_setting_type(s) != CONFIG_TYPE_GROUP)
            return dva_fail(ctx, DVA_EINPUT, "--set %s: \"%s\" is not a key "
                            "of a group", ov->key, comp);
        /* an integer literal stays an integer (starts, points, seed) */
        long iv;
        int integer = numeric && dva_parse_int(ov->value, -2147483647L,
                                               2147483647L, &iv) == 0;
        if (c)
            config_setting_remove(s, comp);
        c = config_setting_add(s, comp, integer ? CONFIG_TYPE_INT
                               : numeric ? CONFIG_TYPE_FLOAT : CONFIG_TYPE_STRING);
        int ok = !c ? CONFIG_FALSE
               : integer ? config_setting_set_int(c, (int)iv)
               : numeric ? config_setting_set_float(c, v)
               : config_setting_set_string(c, ov->value);
        if (ok != CONFIG_TRUE)
            return dva_fail(ctx, DVA_EINPUT, "--set %s: cannot set", ov->key);
        config_setting_set_hook(c, (void *)ov);
        return DVA_OK;
    }
    return dva_fail(ctx, DVA_EINPUT, "--set: empty key");
}

dva_status dva_problem_load_with(const char *path, const dva_override *ov,
                                 int n_ov, dva_problem *out, dva_ctx *ctx)
{
    config_t cfg;
    config_init(&cfg);
    char *text = read_text(path);
    dva_status st = !text ? dva_fail(ctx, DVA_EINPUT, "%s: cannot read the file "
                                     "(%s)", path, strerror(errno))
        : check_wide_integers(text, path, ctx);
    if (!st)
        set_include_dir(&cfg, path);
    if (!st && config_read_string(&cfg, text) != CONFIG_TRUE)
        st = syntax_error(&cfg, text, path, ctx);
    free(text);
    for (int i = 0; !st && i < n_ov; i++)
        st = apply_override(&cfg, &ov[i], ctx);
    if (!st)
        st = parse_config(&cfg, path, out, ctx);
    config_destroy(&cfg);
    return st;
}

/* ---- editing a problem file's text in place ---------------------------- */

/* How many settings named like t share t's line before it in document
 * order (libconfig keeps settings in the order written); 1 once t is met. */
static int same_line_before(const node *s, const node *t, int *count)
{
    if (s == t)
        return 1;
    if (config_setting_name(s) && config_setting_name(t)
        && config_setting_source_line(s) == config_setting_source_line(t)
        && strcmp(config_setting_name(s), config_setting_name(t)) == 0)
        (*count)++;
    int n = config_setting_is_aggregate(s) ? config_setting_length(s) : 0;
    for (int i = 0; i < n; i++)
        if (same_line_before(config_setting_get_elem(s, (unsigned)i), t, count))
            return 1;
    return 0;
}

/* The value text of setting t, read from text, as [*b, *e): the nth
 * "name =" (or "name:") on its line outside comments and strings. 0 when
 * found. */
static int value_span(const node *root, const node *t, const char *text,
                      size_t *b, size_t *e)
{
    int nth = 0, line = config_setting_source_line(t);
    const char *name = config_setting_name(t);
    if (!name || line < 1 || !same_line_before(root, t, &nth))
        return -1;
    const char *c = text;
    for (int l = 1; l < line && c; l++)
        if ((c = strchr(c, '\n')))
            c++;
    size_t len = strlen(name);
    for (; c && *c && *c != '\n'; c++) {
        if (*c == '#' || (c[0] == '/' && c[1] == '/'))
            return -1;
        if (*c == '"') {
            for (c++; *c && *c != '"' && *c != '\n'; c += *c == '\\' ? 2 : 1)
                ;
            if (*c != '"')
                return -1;
            continue;
        }
        int word = strncmp(c, name, len) == 0 && (c == text
            || !(isalnum((unsigned char)c[-1]) || c[-1] == '_' || c[-1] == '-'));
        const char *v = c + len;
        while (word && (*v == ' ' || *v == '\t'))
            v++;
        if (!word || (*v != '=' && *v != ':') || nth-- > 0)
            continue;
        for (v++; *v == ' ' || *v == '\t'; v++)
            ;
        const char *end = v;
        if (*v == '"')
            end = strchr(v + 1, '"') ? strchr(v + 1, '"') + 1 : v;
        else
            end = v + strcspn(v, " \t;,}\n#/");
        if (end == v)
            return -1;
        *b = (size_t)(v - text);
        *e = (size_t)(end - text);
        return 0;
    }
    return -1;
}

/* text with the value of ov->key replaced (a new string), or NULL with a
 * message when the key is not a scalar written in text itself. */
static char *edit_one(const char *text, const char *path,
                      const dva_override *ov, dva_ctx *ctx)
{
    config_t cfg;
    config_init(&cfg);
    set_include_dir(&cfg, path);
    char buf[512], *save, *out = NULL;
    snprintf(buf, sizeof buf, "%s", ov->key);
    node *s = config_read_string(&cfg, text) == CONFIG_TRUE
        ? config_root_setting(&cfg) : NULL;
    for (char *comp = strtok_r(buf, ".", &save); s && comp;
         comp = strtok_r(NULL, ".", &save))
        s = child(s, comp);
    size_t b, e;
    if (!s || config_setting_is_aggregate(s) || config_setting_source_file(s)
        || value_span(config_root_setting(&cfg), s, text, &b, &e)) {
        dva_fail(ctx, DVA_EINPUT, "%s: %s is not a value written in the file "
                 "itself", path, ov->key);
        goto done;
    }
    int quote = text[b] == '"';
    size_t nv = strlen(ov->value), n = b + nv + 2 * quote + strlen(text + e);
    if (!(out = malloc(n + 1))) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        goto done;
    }
    snprintf(out, n + 1, "%.*s%s%s%s%s", (int)b, text, quote ? "\"" : "",
             ov->value, quote ? "\"" : "", text + e);
done:
    config_destroy(&cfg);
    return out;
}

dva_status dva_problem_edit(const char *path, const dva_override *ov,
                            int n_ov, char **out, dva_ctx *ctx)
{
    char *cur = read_text(path);
    *out = NULL;
    if (!cur)
        return dva_fail(ctx, DVA_EINPUT, "%s: cannot read the file (%s)", path,
                        strerror(errno));
    for (int i = 0; cur && i < n_ov; i++) {
        char *next = edit_one(cur, path, &ov[i], ctx);
        free(cur);
        cur = next;
    }
    *out = cur;
    return cur ? DVA_OK : ctx->status;
}

dva_status dva_problem_load(const char *path, dva_problem *out, dva_ctx *ctx)
{
    return dva_problem_load_with(path, NULL, 0, out, ctx);
}

dva_status dva_problem_parse(const char *text, const char *path,
                             dva_problem *out, dva_ctx *ctx)
{
    config_t cfg;
    config_init(&cfg);
    dva_status st = check_wide_integers(text, path, ctx);
    if (!st)
        st = config_read_string(&cfg, text) == CONFIG_TRUE
            ? parse_config(&cfg, path, out, ctx)
            : syntax_error(&cfg, text, path, ctx);
    config_destroy(&cfg);
    return st;
}

/* ---- the system -------------------------------------------------------- */

dva_status dva_problem_arm_frequencies(const dva_problem *p, double *freq_hz,
                                       dva_ctx *ctx)
{
    int n = p->arm.n_segments;
    double M[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS],
        K[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS],
        C[DVA_MAX_SEGMENTS * DVA_MAX_SEGMENTS];
    dva_model_arm_matrices(&p->arm, M, K, C, n);
    return dva_model_natural_frequencies(M, K, n, freq_hz, NULL, ctx);
}

/* A measured PSD (Hz, any unit) as a unit-area shape in w (rad/s), with
 * the frequency of its maximum: the trapezoid rule is exact for the
 * piecewise-linear density random.c integrates. */
static void psd_shape(const dva_psd_table *t, dva_psd_shape *s, double *peak_w)
{
    double area = 0.0, top = -1.0;
    s->n = t->n;
    for (int i = 0; i < t->n; i++) {
        s->w[i] = 2 * M_PI * t->f_hz[i];
        s->g[i] = t->psd[i];
        if (i > 0)
            area += 0.5 * (s->g[i] + s->g[i - 1]) * (s->w[i] - s->w[i - 1]);
        if (t->psd[i] > top) {
            top = t->psd[i];
            *peak_w = s->w[i];
        }
    }
    for (int i = 0; i < t->n; i++)
        s->g[i] /= area;
}

/* Harmonics that share frequency, shape, bandwidth (and table) are one
 * process (order of first appearance): one complex moment vector
 * F_k = sum A e^{j phase} per process. */
static dva_status group_excitation(const dva_problem *p, const double *arm_hz,
                                   dva_excitation *e, dva_ctx *ctx)
{
    double table_w[DVA_MAX_PSD_TABLES];
    memset(e, 0, offsetof(dva_excitation, tables)); /* the tables: below */
    e->n_tables = p->n_psd;
    for (int i = 0; i < p->n_psd; i++)
        psd_shape(&p->psd[i], &e->tables[i], &table_w[i]);
    e->duration = p->random_duration > 0 ? p->random_duration
                                         : DVA_DEFAULT_RANDOM_DURATION_S;
    for (int i = 0; i < p->n_exc; i++) {
        const dva_harmonic *h = &p->exc[i];
        int table = h->shape == DVA_SHAPE_TABLE ? h->psd : 0;
        double w = h->shape == DVA_SHAPE_TABLE ? table_w[table]
                 : 2 * M_PI * (h->mode ? arm_hz[h->mode - 1] : h->freq_hz);
        double bw = h->shape == DVA_SHAPE_TONE || h->shape == DVA_SHAPE_TABLE
                  ? 0.0 : 2 * M_PI * h->bandwidth_hz;
        int k = 0;
        while (k < e->n_freq && !(e->omega[k] == w && e->shape[k] == h->shape
                                  && e->bandwidth[k] == bw && e->table[k] == table))
            k++;
        if (k == e->n_freq) {
            if (k == DVA_MAX_FREQ)
                return dva_fail(ctx, DVA_EINPUT, "%s: at most %d distinct "
                                "excitation processes (frequency, band)",
                                p->path, DVA_MAX_FREQ);
            e->omega[k] = w;
            e->shape[k] = h->shape;
            e->bandwidth[k] = bw;
            e->table[k] = table;
            e->random |= h->shape != DVA_SHAPE_TONE;
            e->n_freq++;
        }
        e->force[k][h->joint] += h->amplitude * cexp(I * h->phase);
    }
    return DVA_OK;
}

dva_status dva_problem_system(const dva_problem *p, dva_system *sys,
                              dva_ctx *ctx)
{
    double arm_hz[DVA_MAX_SEGMENTS];
    dva_status st = dva_problem_arm_frequencies(p, arm_hz, ctx);
    if (st)
        return st;
    memset(sys, 0, offsetof(dva_system, exc)); /* group_excitation: exc */
    sys->arm = p->arm;
    sys->device = p->device;
    sys->n_abs = p->n_abs;
    for (int i = 0; i < p->n_abs; i++)
        dva_absorber_pendulum(&p->abs[i], p->mat, &sys->pend[i]);
    return group_excitation(p, arm_hz, &sys->exc, ctx);
}

void dva_problem_copy(dva_problem *dst, const dva_problem *src)
{
    int n = src->n_psd < 0 ? 0 : src->n_psd;
    memcpy(dst, src, offsetof(dva_problem, psd)
                         + (size_t)(n < DVA_MAX_PSD_TABLES ? n : DVA_MAX_PSD_TABLES)
                               * sizeof src->psd[0]);
}

dva_problem *dva_problem_create(void)
{
    dva_problem *p = malloc(sizeof *p);
    if (p) /* the PSD tables stay untouched: see problem.h */
        memset(p, 0, offsetof(dva_problem, psd));
    return p;
}

void dva_problem_destroy(dva_problem *p)
{
    free(p);
}

dva_eval *dva_problem_evaluator(const dva_problem *p, dva_ctx *ctx)
{
    dva_system *sys = malloc(sizeof *sys); /* ~100 kB: not on the stack */
    dva_eval *ev = NULL;
    if (!sys)
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
    else if (!dva_problem_system(p, sys, ctx))
        ev = dva_eval_create(sys, ctx);
    free(sys);
    return ev;
}

void dva_problem_unit_inputs(const dva_problem *p, double complex *F)
{
    for (int j = 0; j < p->arm.n_segments; j++)
        F[j] = 0.0;
    for (int i = 0; i < p->n_exc; i++)
        F[p->exc[i].joint] = 1.0;
}
