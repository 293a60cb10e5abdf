/* The optimiser's objective: the analytic gradients (the receptance's
 * derivative and the chain through absorber conversion and strength)
 * against central differences of whole evaluations, the reference route
 * (optimize.gradient = "fd"), at random designs. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dva/objective.h"
#include "testutil.h"

#define DESIGN DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg"

/* Four rigid-body segments, pendulum absorbers with rotary inertia on the
 * first and third segments and one of each also on the last: every term
 * dva_eval_derivative differentiates (position, mass, arm, inertia,
 * stiffness, damping) is a design variable. */
static const char RIGID[] =
    "name = \"rigid4\";\n"
    "arm = { formulation = \"rigid-body\"; posture_deg = [10.0, 70.0, -20.0, 15.0];\n"
    "  segments = (\n"
    "    { name = \"s0\"; joint = \"j0\"; mass = 2.0; inertia = 0.02; length = 0.34; com = 0.15; },\n"
    "    { name = \"s1\"; joint = \"j1\"; mass = 1.2; inertia = 0.008; length = 0.31; com = 0.13; },\n"
    "    { name = \"s2\"; joint = \"j2\"; mass = 0.5; inertia = 0.0012; length = 0.17; com = 0.08; },\n"
    "    { name = \"s3\"; joint = \"j3\"; mass = 0.1; inertia = 0.0002; length = 0.05; com = 0.02; } );\n"
    "  muscles = (\n"
    "    { name = \"m0\"; spans = [\"j0\"]; stiffness = 180.0; damping = 0.4; },\n"
    "    { name = \"m1\"; spans = [\"j1\"]; stiffness = 70.0; damping = 0.15; },\n"
    "    { name = \"m01\"; spans = [\"j0\", \"j1\"]; stiffness = 40.0; damping = 0.1; },\n"
    "    { name = \"m2\"; spans = [\"j2\"]; stiffness = 10.0; damping = 0.02; },\n"
    "    { name = \"m3\"; spans = [\"j3\"]; stiffness = 3.0; damping = 0.01; } ); };\n"
    "excitation = ( { joint = \"j0\"; amplitude = 1.0; frequency = 3.5; },\n"
    "  { joint = \"j1\"; amplitude = 0.7; frequency = 5.3; } );\n"
    "absorbers = (\n"
    "  { name = \"a0\"; segment = \"s0\"; position = 0.2;\n"
    "    pendulum = { mass = 0.1; arm = 0.07; inertia = 2e-5; stiffness = 0.5; damping = 0.002; }; },\n"
    "  { name = \"a2\"; segment = \"s2\"; position = 0.1;\n"
    "    pendulum = { mass = 0.08; arm = 0.05; inertia = 1e-5; stiffness = 0.3; damping = 0.001; }; },\n"
    "  { name = \"a3\"; segment = \"s3\"; position = 0.03;\n"
    "    pendulum = { mass = 0.02; arm = 0.03; inertia = 1e-6; stiffness = 0.05; damping = 0.0005; }; } );\n"
    "optimize = { objective = { joint = \"j2\"; measure = \"rms\"; };\n"
    "  variables = (\n"
    "    { absorber = \"a0\"; key = \"position\"; min = 0.05; max = 0.3; },\n"
    "    { absorber = \"a0\"; key = \"pendulum.mass\"; min = 0.02; max = 0.2; },\n"
    "    { absorber = \"a0\"; key = \"pendulum.arm\"; min = 0.02; max = 0.1; },\n"
    "    { absorber = \"a0\"; key = \"pendulum.inertia\"; min = 1e-6; max = 1e-4; },\n"
    "    { absorber = \"a2\"; key = \"pendulum.stiffness\"; min = 0.05; max = 1.0; },\n"
    "    { absorber = \"a2\"; key = \"pendulum.damping\"; min = 1e-4; max = 0.01; },\n"
    "    { absorber = \"a3\"; key = \"pendulum.arm\"; min = 0.01; max = 0.04; } );\n"
    "  constraints = { max_angle_deg = 20.0; max_added_mass = 0.3; }; };\n";

/* Uniform in [0.05, 0.95) from a fixed LCG: the same designs every run,
 * away from the bounds (where both routes go one-sided). */
static double next_unit(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return 0.05 + 0.9 * (double)(*s >> 11) / 9007199254740992.0;
}

/* |a - b| within rel of the larger of |b| and the vector's scale. */
static void assert_grad(const double *ga, const double *gf, int n,
                        double rel, const char *what)
{
    double scale = 0.0;
    for (int i = 0; i < n; i++)
        scale = fmax(scale, fabs(gf[i]));
    for (int i = 0; i < n; i++)
        if (!(fabs(ga[i] - gf[i]) <= rel * fmax(fabs(gf[i]), scale)))
            fail_msg("%s: d/du%d analytic %.12g, central differences %.12g",
                     what, i, ga[i], gf[i]);
}

static void compare_routes(dva_problem *p, int designs)
{
    dva_problem *q = malloc(sizeof *q);
    *q = *p;
    p->opt.gradient = DVA_GRADIENT_ANALYTIC;
    q->opt.gradient = DVA_GRADIENT_FD;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_objective *wa = dva_objective_create(p, &ctx);
    dva_objective *wf = dva_objective_create(q, &ctx);
    assert_non_null(wa);
    assert_non_null(wf);
    assert_true(wa->analytic);
    assert_false(wf->analytic);
    assert_true(wa->n_con > 0);
    unsigned long seed = 12345;
    for (int d = 0; d < designs; d++) {
        double u[DVA_MAX_VARIABLES];
        for (int i = 0; i < p->opt.n_var; i++)
            u[i] = next_unit(&seed);
        long e0 = wa->evals;
        assert_int_equal(dva_objective_compute(wa, u, 1), DVA_OK);
        assert_int_equal(dva_objective_compute(wf, u, 1), DVA_OK);
        /* one evaluation for the analytic gradient, 2n + 1 for differences */
        assert_int_equal(wa->evals - e0, 1);
        tu_assert_rel(wa->cf, wf->cf, 1e-14, "objective value");
        assert_grad(wa->cg, wf->cg, p->opt.n_var, 1e-6, "objective");
        for (int k = 0; k < wa->n_con; k++) {
            char what[128];
            dva_objective_constraint_name(p, wa->cons[k], what, sizeof what);
            tu_assert_close(wa->cc[k], wf->cc[k], 1e-14 * fmax(1, fabs(wf->cc[k])),
                            what);
            assert_grad(wa->ccg + k * wa->n, wf->ccg + k * wf->n, p->opt.n_var,
                        1e-6, what);
        }
    }
    dva_objective_destroy(wa);
    dva_objective_destroy(wf);
    free(q);
}

/* The design problem: beams (Euler-Bernoulli stiffness, block mass and
 * inertia from the geometry), fatigue, yield, start-up yield, beam mode
 * and geometry constraints, the peak measure. */
static void test_design_gradients_match_fd(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_objective *w = dva_objective_create(p, &ctx);
    assert_non_null(w);
    /* the closed-form chain, and fully reversed fatigue reads no minimum */
    assert_true(w->chain[0] && w->chain[1] && !w->envmin_read);
    dva_objective_destroy(w);
    compare_routes(p, 8);
    free(p);
}

/* SLSQP asks for the gradient at the point its line search just valued:
 * the start-up peaks are that value's, bit for bit (not solved again from
 * their own warm start), and the gradient is a fresh workspace's to 1e-9.
 * After dva_objective_forget the peaks are solved afresh: bit for bit a
 * fresh workspace's, whatever was kept. */
static void test_startup_peaks_kept(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_objective *w = dva_objective_create(p, &ctx), *f;
    assert_non_null(w);
    assert_non_null(w->td);
    int n = w->n, m = w->n_con;
    double u[DVA_MAX_VARIABLES], v[DVA_MAX_VARIABLES], c[DVA_MAX_CONSTRAINTS];
    unsigned long seed = 777;
    for (int i = 0; i < n; i++) {
        u[i] = next_unit(&seed);
        v[i] = next_unit(&seed);
    }
    assert_int_equal(dva_objective_compute(w, v, 1), DVA_OK); /* a warm start */
    assert_int_equal(dva_objective_compute(w, u, 0), DVA_OK);
    memcpy(c, w->cc, sizeof(double) * m);
    assert_int_equal(dva_objective_compute(w, u, 1), DVA_OK);
    assert_memory_equal(c, w->cc, sizeof(double) * m);
    f = dva_objective_create(p, &ctx);
    assert_non_null(f);
    assert_int_equal(dva_objective_compute(f, u, 1), DVA_OK);
    for (int k = 0; k < m; k++)
        assert_grad(w->ccg + k * n, f->ccg + k * n, n, 1e-9, "constraint");
    dva_objective_forget(w);
    assert_int_equal(dva_objective_compute(w, u, 1), DVA_OK);
    assert_memory_equal(f->cc, w->cc, sizeof(double) * m);
    dva_objective_destroy(f);
    dva_objective_destroy(w);
    free(p);
}

/* One occurrence of `from` in text replaced by `to`, into a new string. */
static char *replaced(const char *text, const char *from, const char *to)
{
    const char *at = strstr(text, from);
    assert_non_null(at);
    size_t n = strlen(text) + strlen(to) + 1;
    char *out = malloc(n);
    snprintf(out, n, "%.*s%s%s", (int)(at - text), text, to, at + strlen(from));
    return out;
}

/* The design problem with absorber 2 under the finite-element beam
 * ("fe", its pendulum from dva_absorber_equivalent's FE reduction),
 * absorber 1 under gebai2016's closed form, a clearance on absorber 1 and
 * the elastica's linearity limit: the chain's central differences of the
 * per-absorber mapping and the swing constraints read through the beam as
 * built, besides the start-up limit. */
static void test_fe_linearity_clearance_gradients_match_fd(void **state)
{
    (void)state;
    long size;
    char *text = tu_read_file(DESIGN, &size);
    char *a = replaced(text, "mass_position = 0.0531; beta = 0.0002; "
                       "stiffness_model = \"euler-bernoulli\"",
                       "mass_position = 0.0531; beta = 0.0002; "
                       "stiffness_model = \"fe\"");
    char *b = replaced(a, "mass_position = 0.0776; beta = 0.0002; "
                       "stiffness_model = \"euler-bernoulli\"",
                       "mass_position = 0.0776; beta = 0.0002; "
                       "stiffness_model = \"gebai2016\"; clearance_m = 0.03");
    /* the bundled design problem carries linearity_error_max_pct = 5 */
    char *c = b;
    dva_problem *p = tu_parse_problem(c, "design-fe.cfg");
    assert_true(dva_absorber_is_fe(&p->abs[1]));
    assert_true(p->opt.limits.has_linearity_error_max_pct);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_objective *w = dva_objective_create(p, &ctx);
    assert_non_null(w);
    int seen = 0;
    for (int k = 0; k < w->n_con; k++)
        seen |= 1 << w->cons[k].kind;
    assert_true(seen & (1 << DVA_CON_LINEARITY));
    assert_true(seen & (1 << DVA_CON_CLEARANCE));
    assert_true(seen & (1 << DVA_CON_TRANSIENT_YIELD));
    /* neither absorber's chain has a closed form: differences */
    assert_false(w->chain[0] || w->chain[1]);
    dva_objective_destroy(w);
    compare_routes(p, 3);
    free(p);
    free(b);
    free(a);
    free(text);
}

/* The closed-form chain's other branches: the gebai2016 fatigue method
 * (its mean stress from the envelope minimum), an added-mass limit, the
 * beam's thickness (3 mm: an equivalent diameter above 7.62 mm, where the
 * size factor moves), the block's length and the clamp's position as
 * variables; both absorbers take the closed form, without the linearity
 * limit. */
static void test_closed_chain_branches_match_fd(void **state)
{
    (void)state;
    static const char *const edits[][2] = {
        {"method = \"fully-reversed\"", "method = \"gebai2016\""},
        {"beam_mode_ratio_min = 5.0;", "beam_mode_ratio_min = 5.0; max_added_mass = 0.35;"},
        /* a 3 mm beam barely swings: its linearity error, 100 (ratio - 1)
         * near 1e-4 %, is below what differences of whole evaluations
         * resolve (test_design_gradients_match_fd holds that branch) */
        {"linearity_error_max_pct = 5.0;", ""},
        {"{ absorber = \"absorber1\"; key = \"beam.width\";    min = 0.002;  max = 0.04; }",
         "{ absorber = \"absorber1\"; key = \"beam.thickness\"; min = 0.0025; max = 0.0035; }"},
        {"length = 0.090; width = 0.024; thickness = 0.0003;",
         "length = 0.090; width = 0.040; thickness = 0.003;"},
        {"{ absorber = \"absorber2\"; key = \"beam.width\";    min = 0.002;  max = 0.04; }",
         "{ absorber = \"absorber2\"; key = \"tip.length\"; min = 0.015; max = 0.03; }"},
        {"{ absorber = \"absorber2\"; key = \"beta\";          min = 0.0002; max = 0.05; }",
         "{ absorber = \"absorber2\"; key = \"position\"; min = 0.15; max = 0.2; }"},
    };
    long size;
    char *text = tu_read_file(DESIGN, &size);
    for (size_t e = 0; e < sizeof edits / sizeof *edits; e++) {
        char *next = replaced(text, edits[e][0], edits[e][1]);
        free(text);
        text = next;
    }
    dva_problem *p = tu_parse_problem(text, "design-branches.cfg");
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_objective *w = dva_objective_create(p, &ctx);
    assert_non_null(w);
    assert_true(w->chain[0] && w->chain[1] && w->envmin_read);
    dva_objective_destroy(w);
    compare_routes(p, 6);
    free(p);
    free(text);
}

/* Absorbers on three segments of a rigid-body arm, with inertia, every
 * pendulum parameter a variable, the rms measure. */
static void test_rigid_body_gradients_match_fd(void **state)
{
    (void)state;
    dva_problem *p = tu_parse_problem(RIGID, "rigid4.cfg");
    compare_routes(p, 8);
    p->opt.measure = DVA_MEASURE_PEAK;
    compare_routes(p, 4);
    free(p);
}

/* The design problem changed by change takes central differences though
 * analytic gradients are asked, and without it analytic ones. */
static void assert_falls_back(void (*change)(dva_problem *))
{
    dva_problem *p = tu_load_problem(DESIGN);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    for (int changed = 0; changed < 2; changed++) {
        if (changed)
            change(p);
        dva_objective *w = dva_objective_create(p, &ctx);
        assert_non_null(w);
        assert_int_equal(w->analytic, !changed);
        dva_objective_destroy(w);
    }
    free(p);
}

static void band_measure(dva_problem *p) { p->opt.measure = DVA_MEASURE_BAND; }

/* Under gravity dva_eval_derivative holds no sag terms. */
static void vertical_plane(dva_problem *p)
{
    p->arm.gravity = (dva_gravity){1, 0.0, 9.81};
}

/* The band measure and random problems take central differences. */
static void test_band_falls_back_to_fd(void **state)
{
    (void)state;
    assert_falls_back(band_measure);
}

static void test_gravity_falls_back_to_fd(void **state)
{
    (void)state;
    assert_falls_back(vertical_plane);
}

/* optimize.gradient: parsed, refused when unknown, written back when it is
 * not the default, and the default (absent key) analytic. */
static void test_gradient_key(void **state)
{
    (void)state;
    char *text = malloc(sizeof RIGID + 64), *bad = malloc(sizeof RIGID + 64);
    const char *tail = "  constraints = {";
    const char *at = strstr(RIGID, tail);
    assert_non_null(at);
    int head = (int)(at - RIGID);
    snprintf(text, sizeof RIGID + 64, "%.*s  gradient = \"fd\";\n%s", head,
             RIGID, at);
    snprintf(bad, sizeof RIGID + 64, "%.*s  gradient = \"exact\";\n%s", head,
             RIGID, at);
    dva_problem *p = tu_parse_problem(RIGID, "rigid4.cfg");
    assert_int_equal(p->opt.gradient, DVA_GRADIENT_ANALYTIC);
    free(p);
    p = tu_parse_problem(text, "rigid4-fd.cfg");
    assert_int_equal(p->opt.gradient, DVA_GRADIENT_FD);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    char buf[16384];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    assert_non_null(f);
    assert_int_equal(dva_problem_write(p, f, &ctx), DVA_OK);
    fclose(f);
    dva_problem *q = tu_parse_problem(buf, "written.cfg");
    assert_int_equal(q->opt.gradient, DVA_GRADIENT_FD);
    assert_int_equal(dva_problem_parse(bad, "bad.cfg", q, &ctx), DVA_EINPUT);
    tu_assert_contains(dva_ctx_message(&ctx), "optimize.gradient");
    tu_assert_contains(dva_ctx_message(&ctx), "\"fd\"");
    free(q);
    free(p);
    free(bad);
    free(text);
}

/* Which constraints the search is given: the design problem's bounds keep
 * each block on its beam at the clamp end (mass_position's minimum is half
 * the block) and each beam on the forearm (beam.length's maximum is the
 * forearm beyond the clamp), so those four are left out; the block at the
 * free end is not kept by the bounds and stays. A second method: at 4000
 * designs of the box (its faces included) every left-out limit is met.
 * With a bound moved past the geometry, its limit is given again. */
static int in_search(const dva_objective *w, int k)
{
    for (int s = 0; s < w->n_search; s++)
        if (w->search[s] == k)
            return 1;
    return 0;
}

static void test_search_leaves_out_what_the_box_keeps(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DESIGN), *q = malloc(sizeof *q);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_objective *w = dva_objective_create(p, &ctx);
    assert_non_null(w);
    assert_int_equal(w->n_search, w->n_con - 4);
    for (int k = 0; k < w->n_con; k++) {
        dva_con_kind kind = w->cons[k].kind;
        assert_int_equal(in_search(w, k), kind != DVA_CON_BLOCK_IN
                                          && kind != DVA_CON_BEAM_HOST);
    }
    unsigned long seed = 99;
    double worst_out = -INFINITY, worst_free_end = -INFINITY;
    for (int d = 0; d < 4000; d++) {
        double u[DVA_MAX_VARIABLES], x[DVA_MAX_VARIABLES], g[3];
        for (int i = 0; i < w->n; i++) {
            double r = next_unit(&seed);
            u[i] = d % 4 == 0 ? (r < 0.5 ? 0.0 : 1.0) : (r - 0.05) / 0.9;
        }
        dva_objective_to_design(p, u, x);
        dva_optimise_apply(p, x, q);
        for (int b = 0; b < q->n_abs; b++) {
            const dva_absorber *a = &q->abs[b];
            dva_absorber_geometry(a, q->arm.seg[a->segment].length, g);
            worst_out = fmax(worst_out, fmax(g[0], g[2]));
            worst_free_end = fmax(worst_free_end, g[1]);
        }
    }
    assert_true(worst_out <= 0.0);
    assert_true(worst_free_end > 0.0);
    dva_objective_destroy(w);
    p->opt.var[2].min = 0.010;  /* absorber1's block may overhang the clamp */
    p->opt.var[4].max = 0.1105; /* absorber2's beam may overhang the wrist */
    w = dva_objective_create(p, &ctx);
    assert_non_null(w);
    assert_int_equal(w->n_search, w->n_con - 2);
    for (int k = 0; k < w->n_con; k++)
        if (!in_search(w, k))
            assert_true((w->cons[k].kind == DVA_CON_BLOCK_IN
                         && w->cons[k].absorber == 1)
                        || (w->cons[k].kind == DVA_CON_BEAM_HOST
                            && w->cons[k].absorber == 0));
    dva_objective_destroy(w);
    free(q);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_design_gradients_match_fd),
        cmocka_unit_test(test_startup_peaks_kept),
        cmocka_unit_test(test_fe_linearity_clearance_gradients_match_fd),
        cmocka_unit_test(test_closed_chain_branches_match_fd),
        cmocka_unit_test(test_rigid_body_gradients_match_fd),
        cmocka_unit_test(test_band_falls_back_to_fd),
        cmocka_unit_test(test_gravity_falls_back_to_fd),
        cmocka_unit_test(test_gradient_key),
        cmocka_unit_test(test_search_leaves_out_what_the_box_keeps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
