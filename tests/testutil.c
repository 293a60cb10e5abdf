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

#include <gsl/gsl_complex_math.h>
#include <gsl/gsl_linalg.h>

#include "testutil.h"

/* ---- allocation counter: tests/meson.build links every test program with
 * -Wl,--wrap=malloc (and calloc, realloc), so that each call from libdva
 * (linked statically) and the tests comes here first. Unlike replacing
 * malloc with glibc's __libc_malloc this leaves the real allocator in
 * charge, so it works under AddressSanitizer (the sanitizer pass of
 * scripts/test). Shared libraries' own calls (GSL's) are not seen here:
 * bench/bench.c counts those too. ---------------------------------------- */
void *__real_malloc(size_t);
void *__real_calloc(size_t, size_t);
void *__real_realloc(void *, size_t);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t a, size_t b);
void *__wrap_realloc(void *p, size_t n);
static volatile long n_alloc;
void *__wrap_malloc(size_t n)
{
    n_alloc++;
    return __real_malloc(n);
}
void *__wrap_calloc(size_t a, size_t b)
{
    n_alloc++;
    return __real_calloc(a, b);
}
void *__wrap_realloc(void *p, size_t n)
{
    n_alloc++;
    return __real_realloc(p, n);
}

long tu_allocations(void)
{
    return n_alloc;
}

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

dva_problem *tu_load_problem_eb(const char *path)
{
    dva_problem *p = tu_load_problem(path);
    const dva_strength_stiffness_model *eb = NULL;
    assert_int_equal(dva_strength_stiffness_find("euler-bernoulli", &eb), 0);
    for (int i = 0; i < p->n_abs; i++)
        if (p->abs[i].form == DVA_ABSORBER_BEAM)
            p->abs[i].stiffness_model = eb;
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

dva_response *tu_run(dva_eval *ev)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_response *r = malloc(sizeof *r);
    assert_non_null(r);
    if (dva_eval_run(ev, r, &ctx) != DVA_OK)
        fail_msg("dva_eval_run: %s", dva_ctx_message(&ctx));
    return r;
}

void tu_gsl_solve(const double complex *A, const double complex *b, int n,
                  double complex *x)
{
    gsl_matrix_complex *G = gsl_matrix_complex_alloc(n, n);
    gsl_vector_complex *gb = gsl_vector_complex_alloc(n),
                       *g = gsl_vector_complex_alloc(n);
    gsl_permutation *perm = gsl_permutation_alloc(n);
    int sig;
    assert_true(G && gb && g && perm);
    for (int r = 0; r < n; r++) {
        for (int c = 0; c < n; c++)
            gsl_matrix_complex_set(G, r, c, gsl_complex_rect(
                creal(A[r * n + c]), cimag(A[r * n + c])));
        gsl_vector_complex_set(gb, r, gsl_complex_rect(creal(b[r]), cimag(b[r])));
    }
    assert_int_equal(gsl_linalg_complex_LU_decomp(G, perm, &sig), GSL_SUCCESS);
    assert_int_equal(gsl_linalg_complex_LU_solve(G, perm, gb, g), GSL_SUCCESS);
    for (int r = 0; r < n; r++) {
        gsl_complex z = gsl_vector_complex_get(g, r);
        x[r] = GSL_REAL(z) + I * GSL_IMAG(z);
    }
    gsl_permutation_free(perm);
    gsl_vector_complex_free(g);
    gsl_vector_complex_free(gb);
    gsl_matrix_complex_free(G);
}

void tu_full_solve(const dva_system *s, double w, const double complex *F,
                   double complex *x)
{
    int n = s->arm.n_segments + s->n_abs;
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];
    double complex A[DVA_MAX_DOF * DVA_MAX_DOF], b[DVA_MAX_DOF];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_gravity_assemble(&s->arm, &s->device, s->pend, s->n_abs, NULL,
                             NULL, M, K, C, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    for (int r = 0; r < n; r++) {
        for (int c = 0; c < n; c++)
            A[r * n + c] = (K[r * n + c] - w * w * M[r * n + c])
                         + I * (w * C[r * n + c]);
        b[r] = r < s->arm.n_segments ? F[r] : 0;
    }
    tu_gsl_solve(A, b, n, x);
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

/* ---- problems field by field -------------------------------------------- */

static void same_d(double a, double b, const char *what, int i)
{
    if (!(a == b || (isnan(a) && isnan(b))))
        fail_msg("%s [i = %d]: written %.17g, read back %.17g", what, i, a, b);
}

static void same_i(long a, long b, const char *what, int i)
{
    if (a != b)
        fail_msg("%s [i = %d]: written %ld, read back %ld", what, i, a, b);
}

static void same_s(const char *a, const char *b, const char *what, int i)
{
    if (strcmp(a, b) != 0)
        fail_msg("%s [i = %d]: written \"%s\", read back \"%s\"", what, i,
                 a, b);
}

static void same_p(const void *a, const void *b, const char *what, int i)
{
    if (a != b)
        fail_msg("%s [i = %d]: written %p, read back %p", what, i, a, b);
}

#define SD(f) same_d(a->f, b->f, #f, i)
#define SI(f) same_i((long)(a->f), (long)(b->f), #f, i)
#define SS(f) same_s(a->f, b->f, #f, i)
#define SP(f) same_p((const void *)a->f, (const void *)b->f, #f, i)

void tu_assert_same_problem(const dva_problem *a, const dva_problem *b)
{
    int i = 0;
    SS(name); SS(description); SS(formulation); SS(fatigue_method);
    /* arm */
    SP(arm.form); SI(arm.n_segments); SI(arm.n_muscles);
    for (i = 0; i < a->arm.n_segments; i++) {
        SS(arm.seg[i].name); SS(arm.seg[i].joint); SD(arm.seg[i].mass);
        SD(arm.seg[i].inertia); SD(arm.seg[i].length); SD(arm.seg[i].com);
        SD(arm.posture[i]);
    }
    for (i = 0; i < a->arm.n_muscles; i++) {
        SS(arm.mus[i].name); SI(arm.mus[i].first); SI(arm.mus[i].count);
        SD(arm.mus[i].stiffness); SD(arm.mus[i].damping);
        SI(arm.mus[i].use_beta); SD(arm.mus[i].beta);
    }
    /* excitation, device */
    i = 0;
    SI(n_exc);
    for (i = 0; i < a->n_exc; i++) {
        SI(exc[i].joint); SD(exc[i].amplitude); SD(exc[i].freq_hz);
        SI(exc[i].mode); SD(exc[i].phase); SI(exc[i].shape);
        SD(exc[i].bandwidth_hz); SI(exc[i].psd);
    }
    i = 0;
    SI(n_psd); SD(random_duration); SD(design_life_hours); SD(small_angle);
    for (int t = 0; t < a->n_psd; t++)
        for (i = 0; i < a->psd[t].n; i++) {
            SD(psd[t].f_hz[i]);
            SD(psd[t].psd[i]);
        }
    i = 0;
    SI(arm.gravity.present); SD(arm.gravity.direction); SD(arm.gravity.g);
    SI(device.present); SI(device.segment); SD(device.position);
    SD(device.mass);
    /* materials */
    SI(n_mat);
    for (i = 0; i < a->n_mat; i++) {
        SS(mat[i].name); SI(mat[i].has_E); SI(mat[i].has_density);
        SI(mat[i].has_strength); SD(mat[i].E); SD(mat[i].density);
        SD(mat[i].Sut); SD(mat[i].Sy); SS(mat[i].surface);
        SD(mat[i].reliability); SD(mat[i].temperature_c);
        SD(mat[i].endurance_limit);
    }
    /* absorbers */
    i = 0;
    SI(n_abs);
    for (i = 0; i < a->n_abs; i++) {
        SS(abs[i].name); SI(abs[i].segment); SD(abs[i].position);
        SI(abs[i].form); SI(abs[i].use_beta); SD(abs[i].beta);
        SD(abs[i].damping); SD(abs[i].mass); SD(abs[i].arm);
        SD(abs[i].stiffness); SD(abs[i].inertia); SI(abs[i].beam_material);
        SD(abs[i].beam_length); SD(abs[i].beam_width);
        SD(abs[i].beam_thickness); SI(abs[i].tip_material);
        SD(abs[i].tip_mass); SD(abs[i].tip_length); SD(abs[i].tip_width);
        SD(abs[i].tip_height); SD(abs[i].mass_position);
        SI(abs[i].tip_on_face); SD(abs[i].clearance); SI(abs[i].point_mass);
        SP(abs[i].stiffness_model);
    }
    /* optimize */
    i = 0;
    SI(opt.present); SI(opt.joint); SI(opt.measure);
    SD(opt.band_half_width_hz); SI(opt.band_points); SI(opt.n_var);
    for (i = 0; i < a->opt.n_var; i++) {
        SI(opt.var[i].absorber); SS(opt.var[i].key); SD(opt.var[i].min);
        SD(opt.var[i].max);
    }
    i = 0;
    SI(opt.limits.has_fatigue_sf_min); SD(opt.limits.fatigue_sf_min);
    SI(opt.limits.has_yield_sf_min); SD(opt.limits.yield_sf_min);
    SI(opt.limits.has_max_angle); SD(opt.limits.max_angle);
    SI(opt.limits.has_max_added_mass); SD(opt.limits.max_added_mass);
    SI(opt.limits.has_beam_mode_ratio_min); SD(opt.limits.beam_mode_ratio_min);
    SI(opt.limits.has_transient_yield_sf_min);
    SD(opt.limits.transient_yield_sf_min);
    SI(opt.limits.has_linearity_error_max_pct);
    SD(opt.limits.linearity_error_max_pct);
    SS(opt.algorithm); SI(opt.starts); SI(opt.seed); SI(opt.max_evaluations);
    SD(opt.xtol_rel);
    /* pareto */
    SI(pareto.present); SI(pareto.limit); SS(pareto.constraint);
    SD(pareto.from); SD(pareto.to); SI(pareto.points);
}

#undef SD
#undef SI
#undef SS
#undef SP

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

void tu_read_back(const dva_problem *a, dva_problem *b)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    char path[] = "/tmp/dva-test-read-back-XXXXXX";
    FILE *f = tu_temp_file(path);
    assert_int_equal(dva_problem_write(a, f, &ctx), DVA_OK);
    assert_int_equal(fclose(f), 0);
    dva_status st = dva_problem_load(path, b, &ctx);
    unlink(path);
    if (st != DVA_OK)
        fail_msg("reload: %s", dva_ctx_message(&ctx));
}
