/* dva benchmarks: one line per metric, "name value unit".
 *
 * Run with `meson test -C build --benchmark -v` or build/bench/dva_bench.
 * Figures are wall-clock medians of several repeats on one core. Every heap
 * allocation of the process (libdva, GSL, libc) is counted by interposing
 * malloc, calloc and realloc over glibc's own entry points. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_errno.h>

#include "dva/absorber.h"
#include "dva/beam.h"
#include "dva/objective.h"
#include "dva/optimise.h"
#include "dva/problem.h"
#include "dva/random.h"
#include "dva/response.h"
#include "dva/specfatigue.h"
#include "dva/strength.h"
#include "dva/study.h"
#include "dva/timedomain.h"

#ifndef DVA_SOURCE_ROOT
#define DVA_SOURCE_ROOT "."
#endif

static long n_alloc;
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t m);
extern void *__libc_realloc(void *p, size_t n);
void *malloc(size_t n) { n_alloc++; return __libc_malloc(n); }
void *calloc(size_t n, size_t m) { n_alloc++; return __libc_calloc(n, m); }
void *realloc(void *p, size_t n) { n_alloc++; return __libc_realloc(p, n); }

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Full evaluations of sys per second (name_evals_per_s) and allocations
 * per evaluation: the absorber parameters change every call, so M, K, C
 * are reassembled, the response solved, peaks and reductions formed. */
static int eval_rate(const dva_system *sys, long n, const char *name)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_eval *ev = dva_eval_create(sys, &ctx);
    if (!ev) {
        fprintf(stderr, "bench: %s\n", ctx.msg);
        return 1;
    }
    dva_system *s = dva_eval_system(ev);
    dva_response r;
    double rates[7], sink = 0.0;
    long allocs = 0;
    for (int rep = 0; rep < 7; rep++) {
        long a0 = n_alloc;
        double t0 = now();
        for (long i = 0; i < n; i++) {
            s->pend[0].stiffness = 0.3184 * (1.0 + 1e-7 * (i & 1023));
            s->pend[1].arm = 0.0531 * (1.0 + 1e-7 * (i & 511));
            if (dva_eval_run(ev, &r, &ctx)) {
                fprintf(stderr, "bench: %s\n", ctx.msg);
                dva_eval_destroy(ev);
                return 1;
            }
            sink += r.reduction[2];
        }
        rates[rep] = n / (now() - t0);
        allocs += n_alloc - a0;
    }
    printf("%s_evals_per_s %.0f evals/s\n", name, median(rates, 7));
    printf("%s_allocs_per_eval %.3g allocs\n", name, (double)allocs / (7.0 * n));
    if (sink == 0.0)
        printf("# (unreachable)\n");
    dva_eval_destroy(ev);
    return 0;
}

/* The dual problem's system, its harmonics made bands of bw_hz (0: the
 * tones of the paper). */
static int dual_system(double bw_hz, dva_system *sys)
{
    static dva_problem p;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load(DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg", &p, &ctx)) {
        fprintf(stderr, "bench: %s\n", ctx.msg);
        return 1;
    }
    for (int i = 0; bw_hz > 0 && i < p.n_exc; i++) {
        p.exc[i].shape = DVA_SHAPE_GAUSSIAN;
        p.exc[i].bandwidth_hz = bw_hz;
    }
    if (dva_problem_system(&p, sys, &ctx)) {
        fprintf(stderr, "bench: %s\n", ctx.msg);
        return 1;
    }
    return 0;
}

static int bench_analyze(void)
{
    static dva_system sys;
    return dual_system(0.0, &sys) || eval_rate(&sys, 400000, "analyze_dual");
}

/* The random dual problem (0.5 Hz Gaussian bands on both processes) at
 * full accuracy; a 2 Hz band also needs quadrature below 0 Hz. The
 * quadrature route (the tests' reference, GSL QAGP of dense solves) is
 * timed beside it at 1e-6, with its integrand evaluations. */
static int bench_analyze_random(void)
{
    static dva_system sys, wide;
    if (dual_system(0.5, &sys) || eval_rate(&sys, 20000, "analyze_random_dual")
        || dual_system(2.0, &wide) || eval_rate(&wide, 2000, "analyze_random_dual_2hz"))
        return 1;
    int n = sys.arm.n_segments + sys.n_abs;
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF], mom[DVA_MAX_DOF][4], t[3];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_model_assemble(&sys.arm, &sys.device, sys.pend, sys.n_abs, M, K, C);
    for (int rep = 0; rep < 3; rep++) {
        double t0 = now();
        if (dva_random_moments_quadrature(n, M, K, C, &sys.exc, NULL, n, 1e-6,
                                          mom, &ctx)) {
            fprintf(stderr, "bench: %s\n", ctx.msg);
            return 1;
        }
        t[rep] = now() - t0;
    }
    printf("random_closed_form_faddeeva_per_eval %d evals\n", 2 * n * sys.exc.n_freq);
    printf("random_quadrature_route_seconds_per_eval %.4g s\n", median(t, 3));
    dva_random *rw = dva_random_create(n, &wide.exc, &ctx);
    dva_model_assemble(&wide.arm, &wide.device, wide.pend, wide.n_abs, M, K, C);
    if (!rw || dva_random_moments(rw, M, K, C, NULL, n, mom, &ctx)) {
        fprintf(stderr, "bench: %s\n", ctx.msg);
        dva_random_destroy(rw);
        return 1;
    }
    printf("random_2hz_tail_integrand_points_per_eval %ld points\n",
           dva_random_last_quadrature_points(rw));
    dva_random_destroy(rw);
    return 0;
}

static int load_problem(const char *file, dva_problem *p)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load(file, p, &ctx)) {
        fprintf(stderr, "bench: %s\n", ctx.msg);
        return 1;
    }
    return 0;
}

static int load_design(dva_problem *p)
{
    return load_problem(DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg", p);
}

/* `dva optimize` on a design problem (8 variables, 32 starts) with the
 * machine's threads, reps times: the multistart and the analysis of its
 * best design, each run's seconds in t, the best reduction in *best. */
static int optimize_times(const char *file, int startup, int reps, double *t,
                          double *best)
{
    static dva_problem p, bp;
    static dva_analysis a;
    double c[DVA_MAX_CONSTRAINTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (load_problem(file, &p))
        return 1;
    if (!startup) /* what the start-up limit costs: the problem without it */
        p.opt.limits.has_transient_yield_sf_min = 0;
    for (int rep = 0; rep < reps; rep++) {
        dva_opt_result r;
        double t0 = now();
        if (dva_optimise_run(&p, NULL, &r, &ctx)
            || dva_optimise_best(&p, &r, &bp, &a, c, &ctx)) {
            fprintf(stderr, "bench: %s\n", ctx.msg);
            return 1;
        }
        t[rep] = now() - t0;
        *best = r.starts[r.best].objective;
        dva_opt_result_clear(&r);
    }
    return 0;
}

/* name_seconds (the median of reps runs) and name_wrist_reduction. */
static int bench_optimize_file(const char *file, const char *name, int reps,
                               int startup)
{
    double t[7], best = 0;
    if (optimize_times(file, startup, reps, t, &best))
        return 1;
    printf("%s_seconds %.4f s\n", name, median(t, reps));
    printf("%s_wrist_reduction %.10f %%\n", name, best);
    return 0;
}

static int bench_optimize(void)
{
    return bench_optimize_file(DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg",
                               "optimize_design", 7, 1)
        || bench_optimize_file(DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg",
                               "optimize_design_notransient", 7, 0)
        || bench_optimize_file(DVA_SOURCE_ROOT "/problems/gebai2016-random.cfg",
                               "optimize_random", 5, 1);
}

/* The design problem without the start-up limit (the SciPy peer's), its
 * first and second runs in this process: run alone (DVA_BENCH=first) in a
 * fresh process, the first is what `dva optimize` pays, with every page of
 * its workspaces and code still to fault in, and the second the warm cost
 * that optimize_design_notransient_seconds reports (bench/e2e.sh). */
static int bench_first(void)
{
    double t[2], best;
    if (optimize_times(DVA_SOURCE_ROOT "/problems/gebai2016-design.cfg", 0, 2,
                       t, &best))
        return 1;
    printf("optimize_design_notransient_first_seconds %.4f s\n", t[0]);
    printf("optimize_design_notransient_second_seconds %.4f s\n", t[1]);
    return 0;
}

/* `dva pareto` on the design problem: the 21-level fatigue front, with
 * and without the start-up limit. */
static int bench_pareto_one(int startup)
{
    static dva_problem p;
    double t[5];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (load_design(&p))
        return 1;
    p.opt.limits.has_transient_yield_sf_min = startup;
    dva_pareto_row *rows = calloc(p.pareto.points, sizeof *rows);
    for (int rep = 0; rows && rep < 5; rep++) {
        memset(rows, 0, sizeof *rows * p.pareto.points);
        dva_pareto_levels(&p, rows);
        double t0 = now();
        if (dva_pareto_run(&p, rows, NULL, &ctx)) {
            fprintf(stderr, "bench: %s\n", ctx.msg);
            free(rows);
            return 1;
        }
        t[rep] = now() - t0;
    }
    free(rows);
    printf("pareto_design%s_seconds %.4f s\n", startup ? "" : "_notransient",
           median(t, 5));
    return 0;
}

static int bench_pareto(void)
{
    return bench_pareto_one(1) || bench_pareto_one(0);
}

/* One Dirlik damage rate plus one stress-factor solve (with the endurance
 * cutoff, so the root finder runs) for a broad two-peak stress: the cost
 * the random-excitation evaluator adds per absorber. */
static int bench_specfatigue(void)
{
    const double pi = 3.14159265358979323846;
    dva_fatigue_curve c = {{2746e6, -0.1375, 410.7e6}, 1, 0.0, 1379e6};
    double t[7], sink = 0.0;
    long allocs = 0;
    const long n = 20000;
    for (int rep = 0; rep < 7; rep++) {
        long a0 = n_alloc;
        double t0 = now();
        for (long i = 0; i < n; i++) {
            double s2 = 150e6 * 150e6 * (1.0 + 1e-4 * (i & 255));
            double w1 = 2 * pi, w2 = 10 * pi;
            dva_moments mo = {s2, s2 * (0.6 * w1 + 0.4 * w2),
                              s2 * (0.6 * w1 * w1 + 0.4 * w2 * w2) * 1.01,
                              s2 * (0.6 * pow(w1, 4) + 0.4 * pow(w2, 4)) * 1.06};
            double d, lam;
            if (dva_specfatigue_damage_rate(DVA_SPECTRAL_DIRLIK, &mo, &c, &d) ||
                dva_specfatigue_stress_factor(DVA_SPECTRAL_DIRLIK, &mo, &c,
                                              3.6e7, &lam)) {
                fprintf(stderr, "bench: specfatigue failed\n");
                return 1;
            }
            sink += d + lam;
        }
        t[rep] = (now() - t0) / n;
        allocs += n_alloc - a0;
    }
    printf("specfatigue_dirlik_damage_and_factor_us %.3f us\n", 1e6 * median(t, 7));
    printf("specfatigue_allocs_per_call %.3g allocs\n", (double)allocs / (7.0 * n));
    if (sink == 0.0)
        printf("# (unreachable)\n");
    return 0;
}

/* `dva simulate` of the dual problem without its files: 20 s from rest at
 * 1 kHz, the arm alone and with the absorbers, by the exact method. */
static int bench_simulate_bw(double bw_hz, const char *name)
{
    static dva_system sys;
    double t[5];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dual_system(bw_hz, &sys))
        return 1;
    dva_td_options o = dva_td_options_default();
    o.duration_s = 20.0;
    o.rate_hz = 1000.0;
    for (int rep = 0; rep < 5; rep++) {
        dva_td_run run;
        double t0 = now();
        if (dva_timedomain_simulate(&sys, &o, &run, &ctx)) {
            fprintf(stderr, "bench: %s\n", ctx.msg);
            return 1;
        }
        t[rep] = now() - t0;
        dva_td_run_free(&run);
    }
    printf("%s %.5f s\n", name, median(t, 5));
    return 0;
}

/* The same under 0.5 Hz bands: one realisation, 4096 lines a band. */
static int bench_simulate(void)
{
    return bench_simulate_bw(0.0, "simulate_dual_20s_seconds")
        || bench_simulate_bw(0.5, "simulate_random_dual_20s_seconds");
}

/* The start-up peaks of both absorbers of the dual problem per second, the
 * design quantity of the transient_yield_sf_min constraint: parameters
 * change every call, so every call assembles, decomposes and scans. */
static int bench_transient_peak(void)
{
    static dva_system sys;
    double rates[5], sink = 0.0, pk[DVA_MAX_ABSORBERS], tm[DVA_MAX_ABSORBERS];
    long allocs = 0;
    const long n = 20000;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dual_system(0.0, &sys))
        return 1;
    dva_timedomain *td = dva_timedomain_create(sys.arm.n_segments + sys.n_abs, &ctx);
    if (!td) {
        fprintf(stderr, "bench: %s\n", ctx.msg);
        return 1;
    }
    const double k0 = sys.pend[0].stiffness, a0 = sys.pend[1].arm;
    for (int rep = 0; rep < 5; rep++) {
        long before = n_alloc;
        double t0 = now();
        for (long i = 0; i < n; i++) {
            sys.pend[0].stiffness = k0 * (1.0 + 1e-7 * (i & 1023));
            sys.pend[1].arm = a0 * (1.0 + 1e-7 * (i & 511));
            if (dva_timedomain_absorber_peaks(td, &sys, pk, tm, &ctx)) {
                fprintf(stderr, "bench: %s\n", ctx.msg);
                dva_timedomain_destroy(td);
                return 1;
            }
            sink += pk[0];
        }
        rates[rep] = n / (now() - t0);
        allocs += n_alloc - before;
    }
    printf("transient_peak_evals_per_s %.0f evals/s\n", median(rates, 5));
    printf("transient_peak_allocs_per_eval %.3g allocs\n", (double)allocs / (5.0 * n));
    if (sink == 0.0)
        printf("# (unreachable)\n");
    dva_timedomain_destroy(td);
    return 0;
}

/* Median microseconds per call of fn(arg, i) over n calls, 7 repeats;
 * nonzero from fn stops (and flags) the run. */
static double per_call_us(int (*fn)(void *, long), void *arg, long n, int *bad)
{
    double t[7];
    for (int rep = 0; rep < 7; rep++) {
        double t0 = now();
        for (long i = 0; i < n && !*bad; i++)
            *bad = fn(arg, i);
        t[rep] = (now() - t0) / n * 1e6;
    }
    return median(t, 7);
}

typedef struct {
    dva_beam_workspace *ws;
    dva_beam_spec sp;
    dva_absorber abs;
    const dva_material *mat;
    dva_ctx ctx;
    double sink;
} beam_job;

/* the mass position varies call to call, as in an optimiser */
static int fe_banded(void *arg, long i)
{
    beam_job *j = arg;
    dva_beam_modes m;
    j->sp.mass_position = 0.0776 * (1.0 + 1e-4 * (i & 63));
    int st = dva_beam_solve(j->ws, &j->sp, &m, &j->ctx);
    j->sink += m.freq_hz[0];
    return st;
}

static int fe_dense(void *arg, long i)
{
    beam_job *j = arg;
    dva_beam_modes m;
    j->sp.mass_position = 0.0776 * (1.0 + 1e-4 * (i & 63));
    int st = dva_beam_solve_dense(j->ws, &j->sp, &m, &j->ctx);
    j->sink += m.freq_hz[0];
    return st;
}

static int fe_equivalent(void *arg, long i)
{
    beam_job *j = arg;
    dva_pendulum p;
    j->abs.mass_position = 0.0776 * (1.0 + 1e-4 * (i & 63));
    int st = dva_absorber_equivalent(&j->abs, j->mat, j->ws, &p, &j->ctx);
    j->sink += p.stiffness;
    return st;
}

static int swing_table(void *arg, long i)
{
    beam_job *j = arg;
    dva_elastica_swing s;
    int st = dva_beam_elastica_swing(j->ws, 0.3 + 1e-4 * (i & 63), 0.144, &s,
                                     &j->ctx);
    j->sink += s.linearity_error_pct;
    return st;
}

static int swing_ode(void *arg, long i)
{
    beam_job *j = arg;
    dva_elastica_swing s;
    int st = dva_beam_elastica_swing_ode(j->ws, 0.3 + 1e-4 * (i & 63), 0.144,
                                         &s, &j->ctx);
    j->sink += s.linearity_error_pct;
    return st;
}

/* The beam as built of the physical dual's absorber 1, as the optimiser
 * calls it: the FE modes (mass position varying) by the banded route and
 * by the dense gensymmv reference, the whole "fe" pendulum equivalent, and
 * the elastica at a design swing from the table and by the ODE route;
 * microseconds per call, and heap allocations per call of the three routes
 * an optimiser takes (banded FE, equivalent, table). */
static int bench_beam(void)
{
    static dva_problem p;
    static beam_job j;
    dva_ctx_init(&j.ctx);
    if (dva_problem_load(DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg",
                         &p, &j.ctx)) {
        fprintf(stderr, "bench: %s\n", j.ctx.msg);
        return 1;
    }
    j.ws = dva_beam_alloc(DVA_BEAM_ELEMENTS, DVA_BEAM_OVERHANG_ELEMENTS);
    dva_absorber_beam_spec(&p.abs[0], p.mat, &j.sp);
    j.abs = p.abs[0];
    j.mat = p.mat;
    int bad = !j.ws
           || dva_strength_stiffness_find("fe", &j.abs.stiffness_model) != 0;
    const long n = 20000, nd = 2000, ne = 200000, no = 1000;
    long a0 = n_alloc;
    double fe = bad ? 0 : per_call_us(fe_banded, &j, n, &bad);
    double eq = bad ? 0 : per_call_us(fe_equivalent, &j, n, &bad);
    double el = bad ? 0 : per_call_us(swing_table, &j, ne, &bad);
    long allocs = n_alloc - a0;
    double fd = bad ? 0 : per_call_us(fe_dense, &j, nd, &bad);
    double eo = bad ? 0 : per_call_us(swing_ode, &j, no, &bad);
    dva_beam_free(j.ws);
    if (bad) {
        fprintf(stderr, "bench: %s\n", j.ws ? j.ctx.msg : "out of memory");
        return 1;
    }
    printf("beam_fe_modes_us %.2f us\n", fe);
    printf("beam_fe_modes_dense_us %.2f us\n", fd);
    printf("beam_fe_equivalent_us %.2f us\n", eq);
    printf("beam_elastica_swing_us %.3f us\n", el);
    printf("beam_elastica_swing_ode_us %.2f us\n", eo);
    printf("beam_allocs_per_call %.3g allocs\n",
           (double)allocs / (7.0 * (2 * n + ne)));
    if (j.sink == 42.0)
        printf("# (unreachable)\n");
    return 0;
}

/* One value of the design problem's objective with every constraint
 * (value_dual_seconds), and one full gradient of them all in the 8
 * variables (gradient_dual_seconds: the value plus its gradient), at
 * designs that change every call, for both gradient routes. */
static int bench_gradient_one(int startup)
{
    static dva_problem p;
    if (load_design(&p))
        return 1;
    p.opt.limits.has_transient_yield_sf_min = startup;
    const char *names[2] = {startup ? "" : "_notransient",
                            startup ? "_fd" : "_fd_notransient"};
    for (int route = 0; route < 2; route++) {
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        p.opt.gradient = route ? DVA_GRADIENT_FD : DVA_GRADIENT_ANALYTIC;
        dva_objective *w = dva_objective_create(&p, &ctx);
        if (!w) {
            fprintf(stderr, "bench: %s\n", ctx.msg);
            return 1;
        }
        double tv[7], tg[7], u[DVA_MAX_VARIABLES], sink = 0.0;
        const long n = route ? 2000 : 20000;
        for (int rep = 0; rep < 7; rep++)
            for (int grad = 0; grad < 2; grad++) {
                double t0 = now();
                for (long i = 0; i < n; i++) {
                    for (int k = 0; k < w->n; k++)
                        u[k] = 0.3 + 0.4 * (double)((i * (k + 3)) & 1023) / 1024;
                    if (dva_objective_compute(w, u, grad)) {
                        fprintf(stderr, "bench: %s\n", w->ctx.msg);
                        dva_objective_destroy(w);
                        return 1;
                    }
                    sink += w->cf + w->cg[0];
                }
                (grad ? tg : tv)[rep] = (now() - t0) / n;
            }
        double v = median(tv, 7), g = median(tg, 7);
        if (!route)
            printf("value%s_dual_seconds %.4g s\n", names[0], v);
        printf("gradient%s_dual_seconds %.4g s\n", names[route], g);
        printf("gradient%s_dual_over_value %.3g x\n", names[route], g / v);
        if (sink == 0.0)
            printf("# (unreachable)\n");
        dva_objective_destroy(w);
    }
    p.opt.gradient = DVA_GRADIENT_ANALYTIC;
    return 0;
}

static int bench_gradient(void)
{
    return bench_gradient_one(1) || bench_gradient_one(0);
}

/* Growth: one evaluation (dva_eval_run) of a rigid-body arm of n_seg
 * equal segments (1-10) with n_abs pendulum absorbers (1-6) spread over
 * them, two tones: growth_s<n>_a<m>_us. */
static int bench_growth(void)
{
    static dva_system sys;
    for (int ns = 1; ns <= 10; ns++)
        for (int na = 1; na <= 6; na++) {
            if (ns + na > DVA_MAX_DOF || (ns != 3 && na != 2 && ns != 10
                                          && na != 6 && ns != 1 && na != 1))
                continue;
            memset(&sys, 0, sizeof sys);
            dva_arm *a = &sys.arm;
            a->form = &dva_formulation_rigid_body;
            a->n_segments = ns;
            for (int i = 0; i < ns; i++) {
                a->seg[i] = (dva_segment){.mass = 1.0, .inertia = 0.01,
                                          .length = 0.3, .com = 0.15};
                a->posture[i] = 0.3 * i;
                a->mus[i] = (dva_muscle){.first = i, .count = 1,
                                         .stiffness = 100.0, .damping = 0.2};
            }
            a->n_muscles = ns;
            sys.n_abs = na;
            for (int i = 0; i < na; i++)
                sys.pend[i] = (dva_pendulum){i % ns, 0.2, 0.05, 0.05, 1e-5,
                                             0.3 + 0.01 * i, 0.001};
            sys.exc.n_freq = 2;
            sys.exc.omega[0] = 2 * 3.14159265358979 * 3.5;
            sys.exc.omega[1] = 2 * 3.14159265358979 * 5.3;
            sys.exc.force[0][0] = sys.exc.force[1][0] = 1.0;
            dva_ctx ctx;
            dva_ctx_init(&ctx);
            dva_eval *ev = dva_eval_create(&sys, &ctx);
            if (!ev) {
                fprintf(stderr, "bench: %s\n", ctx.msg);
                return 1;
            }
            dva_system *s = dva_eval_system(ev);
            static dva_response r;
            double t[5], sink = 0.0;
            const long n = 20000;
            for (int rep = 0; rep < 5; rep++) {
                double t0 = now();
                for (long i = 0; i < n; i++) {
                    s->pend[0].stiffness = 0.3 * (1.0 + 1e-7 * (i & 1023));
                    if (dva_eval_run(ev, &r, &ctx)) {
                        fprintf(stderr, "bench: %s\n", ctx.msg);
                        dva_eval_destroy(ev);
                        return 1;
                    }
                    sink += r.peak[0];
                }
                t[rep] = (now() - t0) / n;
            }
            printf("growth_s%d_a%d_us %.4g us\n", ns, na, 1e6 * median(t, 5));
            if (sink == 0.0)
                printf("# (unreachable)\n");
            dva_eval_destroy(ev);
        }
    return 0;
}

/* 1 when name is one of the comma-separated entries of list. */
static int listed(const char *list, const char *name)
{
    size_t len = strlen(name);
    for (const char *q = list; q; q = strchr(q, ',') ? strchr(q, ',') + 1 : NULL)
        if (strncmp(q, name, len) == 0 && (q[len] == ',' || q[len] == '\0'))
            return 1;
    return 0;
}

int main(void)
{
    static const struct {
        const char *name;
        int (*fn)(void);
    } benches[] = {
        {"analyze", bench_analyze},   {"analyze_random", bench_analyze_random},
        {"specfatigue", bench_specfatigue}, {"simulate", bench_simulate},
        {"transient_peak", bench_transient_peak}, {"beam", bench_beam},
        {"gradient", bench_gradient}, {"growth", bench_growth},
        {"optimize", bench_optimize}, {"pareto", bench_pareto},
        {"first", bench_first}, /* only when named: see bench_first */
    };
    /* DVA_BENCH=name[,name...] runs those alone */
    const char *only = getenv("DVA_BENCH");
    gsl_set_error_handler_off();
    for (size_t i = 0; i < sizeof benches / sizeof *benches; i++)
        if ((only ? listed(only, benches[i].name)
                  : benches[i].fn != bench_first)
            && benches[i].fn())
            return 1;
    return 0;
}
