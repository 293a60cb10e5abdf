/* Helpers shared by the cmocka test programs (tests/testutil.c is compiled
 * into each of them). Include after <cmocka.h>. Every helper that can go
 * wrong fails the running test with a message instead of returning an
 * error. None of them computes an expected value: each test still derives
 * its own. */
#ifndef DVA_TESTS_TESTUTIL_H
#define DVA_TESTS_TESTUTIL_H

#include <stdio.h>

#include "dva/analysis.h"
#include "dva/problem.h"
#include "dva/response.h"

/* The arm of problems/gebai2016-dual.cfg as problem-file text, for tests
 * that build a problem inline around it. */
#define TU_GEBAI2016_ARM \
    "arm = {\n" \
    "  formulation = \"gebai2016\";\n" \
    "  posture_deg = [0.0, 90.0, 0.0];\n" \
    "  segments = (\n" \
    "    { name = \"upper_arm\"; joint = \"shoulder\"; mass = 2.070; inertia = 0.0228; length = 0.34280; com = 0.14946; },\n" \
    "    { name = \"forearm\";   joint = \"elbow\";    mass = 1.160; inertia = 0.0082; length = 0.31113; com = 0.13379; },\n" \
    "    { name = \"palm\";      joint = \"wrist\";    mass = 0.540; inertia = 0.0012; length = 0.16559; com = 0.08379; }\n" \
    "  );\n" \
    "  muscles = (\n" \
    "    { name = \"shoulder\"; spans = [\"shoulder\"];          stiffness = 180.0; beta = 0.002; },\n" \
    "    { name = \"elbow\";    spans = [\"elbow\"];             stiffness = 70.0;  beta = 0.002; },\n" \
    "    { name = \"biceps\";   spans = [\"shoulder\", \"elbow\"]; stiffness = 40.0;  beta = 0.002; },\n" \
    "    { name = \"wrist\";    spans = [\"wrist\"];             stiffness = 10.0;  beta = 0.001; }\n" \
    "  );\n" \
    "};\n"

/* ---- allocations -------------------------------------------------------- */

/* Heap allocations of the process so far (malloc, calloc and realloc are
 * interposed over glibc's in every test program): an unchanged count
 * across a call means it allocated nothing. */
long tu_allocations(void);

/* ---- closeness --------------------------------------------------------- */

/* |got - want| <= tol (NaN fails); what names the figure in the message. */
void tu_assert_close(double got, double want, double tol, const char *what);
/* |got - want| <= |want| rel. */
void tu_assert_rel(double got, double want, double rel, const char *what);

/* ---- the library's objects, malloc'd (caller frees) -------------------- */

/* A problem file loaded (dva_problem_load). */
dva_problem *tu_load_problem(const char *path);
/* tu_load_problem with every beam-form absorber on stiffness_model
 * "euler-bernoulli" (3EI/a^3 on a point mass): the closed form that tests
 * of the physical problems written before "fe" became the default (issue
 * 10) check against. */
dva_problem *tu_load_problem_eb(const char *path);
/* Problem text parsed as if read from a file called name. */
dva_problem *tu_parse_problem(const char *text, const char *name);
/* The problem's system (dva_problem_system). */
dva_system *tu_problem_system(const dva_problem *p);
/* An evaluator of s (dva_eval_create; free with dva_eval_destroy). */
dva_eval *tu_make_eval(const dva_system *s);
/* ev's response (dva_eval_run, which must succeed), on the heap: free. */
dva_response *tu_run(dva_eval *ev);
/* x = A^-1 b by GSL's complex LU (A: n x n, row-major): the reference
 * dense solve. */
void tu_gsl_solve(const double complex *A, const double complex *b, int n,
                  double complex *x);
/* x = A^-1 F (F: arm moments, the absorbers' entries 0) by GSL's complex
 * LU, A = K - w^2 M + j w C of s assembled about its sags
 * (dva_gravity_assemble; dva_model_assemble without gravity): the dense
 * reference for the evaluator's routes. */
void tu_full_solve(const dva_system *s, double w, const double complex *F,
                   double complex *x);
/* The analysis of p (dva_analysis_run). */
dva_analysis *tu_analyse(const dva_problem *p);

/* Every field of problem b equals a's (== on doubles, NaN equal to NaN;
 * strings, counts, flags, table pointers), path excepted: b is a read
 * back from a file dva_problem_write made of a. Fails naming the first
 * field that differs. */
void tu_assert_same_problem(const dva_problem *a, const dva_problem *b);

/* a written by dva_problem_write to a temporary file and loaded back into
 * b (the file removed); a failure fails the test. */
void tu_read_back(const dva_problem *a, dva_problem *b);

/* ---- files ------------------------------------------------------------- */

/* The whole file, NUL-terminated (caller frees); its length in *size when
 * size is not NULL. An unreadable file fails the test. */
char *tu_read_file(const char *path, long *size);
/* needle occurs in text. */
void tu_assert_contains(const char *text, const char *needle);
/* No "*.tmp.*" file (an unfinished atomic write) left in dir. */
void tu_assert_no_temporaries(const char *dir);
/* A fresh file from the template path ("...XXXXXX", rewritten in place by
 * mkstemp), open for writing. */
FILE *tu_temp_file(char *path);
/* Remove dir and everything below it; 0 on success. */
int tu_remove_tree(const char *dir);

#endif
