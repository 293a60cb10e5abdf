#include "dva/objective.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "cmul.h"
#include "dva/timedomain.h"

/* the moved code keeps its short name for the workspace */
typedef dva_objective ws;
typedef dva_con con;

/* Central-difference step in the unit-scaled variables. */
#define FD_STEP 1e-6
/* Relative step on a swing summary (analytic route's strength partials). */
#define FD_REL 1e-6




/* ---- constraints ----------------------------------------------------- */

static int absorber_has_beam(const dva_problem *p, int i)
{
    return p->abs[i].form == DVA_ABSORBER_BEAM;
}

/* Which constraints apply: per absorber the limits set, and geometry for
 * beam-form absorbers; then the added mass. */
static void list_constraints(ws *w)
{
    const dva_limits *L = &w->p0->opt.limits;
    w->n_con = 0;
    for (int i = 0; i < w->p0->n_abs; i++) {
        int beam = absorber_has_beam(w->p0, i);
        if (beam && L->has_fatigue_sf_min)
            w->cons[w->n_con++] = (con){DVA_CON_FATIGUE, i};
        if (beam && L->has_yield_sf_min)
            w->cons[w->n_con++] = (con){DVA_CON_YIELD, i};
        if (beam && L->has_transient_yield_sf_min)
            w->cons[w->n_con++] = (con){DVA_CON_TRANSIENT_YIELD, i};
        if (L->has_max_angle)
            w->cons[w->n_con++] = (con){DVA_CON_ANGLE, i};
        if (beam && L->has_beam_mode_ratio_min)
            w->cons[w->n_con++] = (con){DVA_CON_BEAM_MODE, i};
        if (beam && L->has_linearity_error_max_pct)
            w->cons[w->n_con++] = (con){DVA_CON_LINEARITY, i};
        if (beam && w->p0->abs[i].clearance > 0)
            w->cons[w->n_con++] = (con){DVA_CON_CLEARANCE, i};
        w->as_built[i] = beam && (L->has_linearity_error_max_pct
                                  || w->p0->abs[i].clearance > 0
                                  || dva_absorber_is_fe(&w->p0->abs[i]));
        if (beam) {
            w->cons[w->n_con++] = (con){DVA_CON_BLOCK_IN, i};
            w->cons[w->n_con++] = (con){DVA_CON_BLOCK_OUT, i};
            w->cons[w->n_con++] = (con){DVA_CON_BEAM_HOST, i};
        }
    }
    if (L->has_max_added_mass)
        w->cons[w->n_con++] = (con){DVA_CON_MASS, -1};
}

/* Does every design in the variables' box meet geometry constraint c?
 * Each numerator of dva_absorber_geometry is a sum or difference of the
 * absorber's own fields, each rounded operation monotone in each field,
 * over a positive denominator: the largest value it takes, as computed,
 * is at a corner of the box, each variable at the value the design map
 * gives at u = 0 or 1 (itself monotone in u). */
static int box_keeps(const ws *w, dva_con c)
{
    const dva_problem *p = w->p0;
    int vars[DVA_MAX_VARIABLES], m = 0;
    if (c.kind != DVA_CON_BLOCK_IN && c.kind != DVA_CON_BLOCK_OUT
        && c.kind != DVA_CON_BEAM_HOST)
        return 0;
    for (int i = 0; i < p->opt.n_var; i++)
        if (p->opt.var[i].absorber == c.absorber)
            vars[m++] = i;
    if (m > 12) /* 4096 corners: not worth the proof */
        return 0;
    for (long corner = 0; corner < 1L << m; corner++) {
        double u[DVA_MAX_VARIABLES] = {0}, x[DVA_MAX_VARIABLES], g[3];
        dva_absorber a = p->abs[c.absorber];
        for (int j = 0; j < m; j++)
            u[vars[j]] = (double)((corner >> j) & 1);
        dva_objective_to_design(p, u, x);
        for (int j = 0; j < m; j++)
            *dva_absorber_field(&a, p->opt.var[vars[j]].key) = x[vars[j]];
        dva_absorber_geometry(&a, p->arm.seg[a.segment].length, g);
        if (!(g[c.kind - DVA_CON_BLOCK_IN] <= 0.0))
            return 0;
    }
    return 1;
}

/* The constraints the search is given: all but those the box keeps. */
static void list_search(ws *w)
{
    w->n_search = 0;
    for (int k = 0; k < w->n_con; k++)
        if (!box_keeps(w, w->cons[k]))
            w->search[w->n_search++] = k;
}

void dva_objective_constraint_name(const dva_problem *p, dva_con c, char *buf,
                                   size_t n)
{
    const dva_limits *L = &p->opt.limits;
    const char *a = c.absorber >= 0 ? p->abs[c.absorber].name : "";
    switch (c.kind) {
    case DVA_CON_FATIGUE: snprintf(buf, n, "%s fatigue_sf >= %g", a, L->fatigue_sf_min); break;
    case DVA_CON_YIELD: snprintf(buf, n, "%s yield_sf >= %g", a, L->yield_sf_min); break;
    case DVA_CON_ANGLE: snprintf(buf, n, "%s angle_peak_deg <= %g", a, L->max_angle * 180 / M_PI); break;
    case DVA_CON_BEAM_MODE: snprintf(buf, n, "%s beam mode >= %g x top excitation", a, L->beam_mode_ratio_min); break;
    case DVA_CON_BLOCK_IN: snprintf(buf, n, "%s block on beam (clamp end)", a); break;
    case DVA_CON_BLOCK_OUT: snprintf(buf, n, "%s block on beam (free end)", a); break;
    case DVA_CON_BEAM_HOST: snprintf(buf, n, "%s beam fits on its host", a); break;
    case DVA_CON_MASS: snprintf(buf, n, "added mass <= %g kg", L->max_added_mass); break;
    case DVA_CON_TRANSIENT_YIELD: snprintf(buf, n, "%s transient_yield_sf >= %g", a, L->transient_yield_sf_min); break;
    case DVA_CON_LINEARITY: snprintf(buf, n, "%s linearity error <= %g %%", a, L->linearity_error_max_pct); break;
    case DVA_CON_CLEARANCE: snprintf(buf, n, "%s block envelope <= %g mm", a, p->abs[c.absorber].clearance * 1e3); break;
    }
}

double dva_optimise_added_mass(const dva_problem *p)
{
    double m = p->n_abs > 0 && p->device.present ? p->device.mass : 0.0;
    for (int i = 0; i < p->n_abs; i++) {
        const dva_absorber *a = &p->abs[i];
        if (a->form == DVA_ABSORBER_PENDULUM) {
            m += a->mass;
            continue;
        }
        m += dva_absorber_tip_mass(a, p->mat) + dva_absorber_beam_mass(a, p->mat);
    }
    return m;
}

/* c <= 0 when met; limits on safety factors as limit/achieved - 1 (linear
 * in the stress, smooth where the stress vanishes). */
static double constraint_value(const ws *w, con c)
{
    const dva_limits *L = &w->p.opt.limits;
    const dva_absorber *a = c.absorber >= 0 ? &w->p.abs[c.absorber] : NULL;
    const dva_absorber_result *r = c.absorber >= 0 ? &w->ar[c.absorber] : NULL;
    switch (c.kind) {
    case DVA_CON_FATIGUE: return L->fatigue_sf_min / r->fatigue_sf - 1.0;
    case DVA_CON_YIELD: return L->yield_sf_min / r->yield_sf - 1.0;
    case DVA_CON_ANGLE: return r->angle_peak / L->max_angle - 1.0;
    case DVA_CON_BEAM_MODE:
        return L->beam_mode_ratio_min * w->top_hz / r->beam_frequency_hz - 1.0;
    case DVA_CON_BLOCK_IN:
    case DVA_CON_BLOCK_OUT:
    case DVA_CON_BEAM_HOST: {
        double g[3];
        dva_absorber_geometry(a, w->p.arm.seg[a->segment].length, g);
        return g[c.kind - DVA_CON_BLOCK_IN];
    }
    case DVA_CON_MASS: return dva_optimise_added_mass(&w->p) / L->max_added_mass - 1.0;
    case DVA_CON_TRANSIENT_YIELD:
        return L->transient_yield_sf_min / r->transient_yield_sf - 1.0;
    case DVA_CON_LINEARITY: /* beyond the elastica (NaN): far outside */
        return isfinite(r->linearity_error_pct)
            ? fabs(r->linearity_error_pct) / L->linearity_error_max_pct - 1.0
            : 100.0;
    case DVA_CON_CLEARANCE: return r->envelope / a->clearance - 1.0;
    }
    return 0.0;
}

/* ---- workspace ------------------------------------------------------- */

void dva_objective_forget(ws *w)
{
    w->cache_ok = 0;
    w->td_have = 0;
    for (int i = 0; i < w->p.n_abs; i++) /* the fatigue solve's start */
        w->ar[i].fatigue_sf = 0.0;
    dva_eval_forget(w->ev);
    if (w->td)
        dva_timedomain_forget(w->td);
}

void dva_objective_destroy(ws *w)
{
    if (!w)
        return;
    dva_eval_destroy(w->ev);
    dva_timedomain_destroy(w->td);
    free(w->td_sens);
    free(w->adj);
    free(w->ccg);
    free(w->band_w);
    free(w->band_x0);
    dva_beam_free(w->beam);
    free(w);
}

/* Uncontrolled |X| of the objective joint around each excitation frequency
 * (the band measure compares like with like at every offset). */
static dva_status band_setup(ws *w)
{
    const dva_optimize_spec *o = &w->p0->opt;
    int j = o->joint;
    w->n_band = o->measure == DVA_MEASURE_BAND ? o->band_points : 0; /* <= 64 */
    for (int k = 0; k < w->sys->exc.n_freq; k++)
        for (int m = 0; m < w->n_band; m++) {
            double d = -o->band_half_width_hz
                     + 2 * o->band_half_width_hz * m / (w->n_band - 1);
            double complex x0[DVA_MAX_SEGMENTS];
            w->band_w[k][m] = w->sys->exc.omega[k] + 2 * M_PI * d;
            if (w->band_w[k][m] <= 0)
                return dva_fail(&w->ctx, DVA_EINPUT, "optimize.band: the band "
                                "reaches 0 Hz or below");
            dva_status st = dva_eval_solve(w->ev, w->band_w[k][m],
                                           w->sys->exc.force[k], x0, NULL, &w->ctx);
            if (st)
                return st;
            w->band_x0[k][m] = cabs(x0[j]);
        }
    return DVA_OK;
}

/* The entries transient_slopes' steps can move: absorber a's pendulum
 * (dva_model_add_pendulum_at at rest, no gravity) adds to M over its host
 * chain's DOFs 0..segment and its own, to C and K on its own diagonal. */
static void transient_wants(ws *w)
{
    int na = w->sys->arm.n_segments, n = na + w->sys->n_abs;
    memset(w->td_want, 0, sizeof w->td_want);
    for (int a = 0; a < w->sys->n_abs; a++) {
        int dof = na + a, seg = w->sys->pend[a].segment;
        for (int r = 0; r < n; r++)
            for (int c = 0; c < n; c++)
                if ((r <= seg || r == dof) && (c <= seg || c == dof))
                    w->td_want[r * n + c] |= DVA_TD_WANT_M;
        w->td_want[dof * n + dof] |= DVA_TD_WANT_CK;
    }
}

/* Can absorber a's own constraints take their slopes in the design in
 * closed form (chain_slopes)? A beam on a closed-form stiffness (an "fe"
 * beam's mode is an eigenproblem's), without a clearance (the envelope's
 * slope is not built), judged by a tone method of dva_strength's, whose
 * stresses all scale with the clamp stress (a method added there must
 * too: test_closed_chain_branches_match_fd holds chain_slopes to
 * differences). */
static int chain_closed(const dva_problem *p, int a)
{
    const dva_absorber *ab = &p->abs[a];
    const dva_strength_method *m;
    return ab->form == DVA_ABSORBER_BEAM && !dva_absorber_is_fe(ab)
        && !(ab->clearance > 0) && !dva_problem_is_rainflow(p)
        && dva_strength_method_find(p->fatigue_method, &m) == 0;
}

/* Does a judgement read the swing's envelope minimum? Only a tone
 * method's fatigue can (dva_strength_method.ignores_envmin); a random
 * tremor's is its spectrum's. */
static int envmin_read(const dva_problem *p)
{
    const dva_strength_method *m;
    return dva_problem_is_rainflow(p)
        || dva_strength_method_find(p->fatigue_method, &m) != 0
        || !m->ignores_envmin;
}

ws *dva_objective_create(const dva_problem *p, dva_ctx *ctx)
{
    ws *w = malloc(sizeof *w);
    dva_system *sys = malloc(sizeof *sys);
    if (!w || !sys) {
        free(sys);
        free(w);
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        return NULL;
    }
    memset(w, 0, offsetof(ws, p));
    w->p0 = p;
    dva_problem_copy(&w->p, p);
    w->n = p->opt.n_var;
    for (int i = 0; i < w->n; i++) {
        w->field[i] = dva_absorber_field(&w->p.abs[p->opt.var[i].absorber],
                                         p->opt.var[i].key);
        w->damping_only[i] = dva_absorber_field_damping_only(p->opt.var[i].key);
    }
    dva_ctx_init(&w->ctx);
    dva_status st = dva_problem_system(p, sys, ctx);
    if (!st && !(w->ev = dva_eval_create(sys, ctx)))
        st = ctx->status;
    free(sys);
    if (st) {
        dva_objective_destroy(w);
        return NULL;
    }
    w->sys = dva_eval_system(w->ev);
    if (p->opt.limits.has_transient_yield_sf_min && p->n_abs > 0
        && (!(w->td = dva_timedomain_create(p->arm.n_segments + p->n_abs, ctx))
            || !(w->td_sens = malloc(sizeof *w->td_sens * p->n_abs)))) {
        if (w->td)
            dva_fail(ctx, DVA_ENOMEM, "out of memory");
        dva_objective_destroy(w);
        return NULL;
    }
    if (w->td)
        transient_wants(w);
    if (!(w->beam = dva_beam_alloc(DVA_BEAM_ELEMENTS,
                                   DVA_BEAM_OVERHANG_ELEMENTS))) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        dva_objective_destroy(w);
        return NULL;
    }
    for (int k = 0; k < w->sys->exc.n_freq; k++)
        w->top_hz = fmax(w->top_hz, w->sys->exc.omega[k] / (2 * M_PI));
    list_constraints(w);
    list_search(w);
    for (int a = 0; a < p->n_abs; a++)
        w->chain[a] = chain_closed(p, a);
    w->envmin_read = envmin_read(p);
    /* the band measure's worst case over offsets, the random response's
     * modal closed form and gravity's sag (dva_eval_derivative holds no
     * gravity terms; the sag stress is a mean stress the swing partials
     * omit) are differentiated by central differences */
    w->analytic = p->opt.gradient == DVA_GRADIENT_ANALYTIC
               && !w->sys->exc.random && p->opt.measure != DVA_MEASURE_BAND
               && !dva_gravity_acts(&w->sys->arm.gravity);
    /* sized to the problem (calloc clears, so faults in, every page of a
     * worker thread's workspace, at 10 us a page on a VM): the rows of
     * A^-1 the gradient reads (the objective joint's, then each
     * absorber's), the constraint Jacobian, the band measure's tables */
    int nd = w->sys->arm.n_segments + p->n_abs, nf = w->sys->exc.n_freq;
    int band = p->opt.measure == DVA_MEASURE_BAND;
    if ((w->analytic && !(w->adj = malloc(sizeof *w->adj * nf * (1 + p->n_abs)
                                          * nd)))
        || !(w->ccg = calloc((size_t)w->n_con * w->n + 1, sizeof *w->ccg))
        || (band && (!(w->band_w = calloc(nf, sizeof *w->band_w))
                     || !(w->band_x0 = calloc(nf, sizeof *w->band_x0))))) {
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        dva_objective_destroy(w);
        return NULL;
    }
    if (band_setup(w)) {
        dva_fail(ctx, w->ctx.status, "%s", w->ctx.msg);
        dva_objective_destroy(w);
        return NULL;
    }
    return w;
}

/* ---- one evaluation --------------------------------------------------- */

/* The design x into the workspace's own problem copy, through its cached places. */
static void ws_set_design(ws *w, const double *x)
{
    for (int i = 0; i < w->n; i++)
        *w->field[i] = x[i];
}

/* Worst reduction over the band around each excitation frequency. */
static dva_status band_objective(ws *w, double *f)
{
    int j = w->p.opt.joint;
    double worst = INFINITY;
    for (int k = 0; k < w->sys->exc.n_freq; k++)
        for (int m = 0; m < w->n_band; m++) {
            double complex x[DVA_MAX_DOF];
            dva_status st = dva_eval_solve_last(w->ev, w->band_w[k][m],
                                                w->sys->exc.force[k], x, &w->ctx);
            if (st)
                return st;
            worst = fmin(worst, 100.0 * (1.0 - cabs(x[j]) / w->band_x0[k][m]));
        }
    *f = worst;
    return DVA_OK;
}

/* Start-up peaks from rest at design x and their yield factors (only when
 * a limit asks: they cost about ten times the rest of an evaluation). At
 * the design solved last they are that solve's, whose modes the time
 * domain still holds: SLSQP asks for the gradient at the point its line
 * search just valued. */
static dva_status transient_figures(ws *w, const double *x)
{
    size_t xb = sizeof(double) * w->n;
    dva_status st = DVA_OK;
    if (!w->td_have || memcmp(x, w->td_x, xb) != 0) {
        w->td_have = 0;
        st = dva_timedomain_absorber_peaks(w->td, w->sys, w->td_peak,
                                           w->td_time, &w->ctx);
        if (st)
            return st;
        memcpy(w->td_x, x, xb);
        w->td_have = 1;
    }
    for (int i = 0; i < w->p.n_abs; i++)
        dva_analysis_transient(&w->p, i, w->td_peak[i], &w->ar[i]);
    return st;
}

/* Objective (percent) and constraints at design x; with anchor (a
 * gradient follows), each absorber's elastica anchor is made from its swing
 * here (the table's slopes come with its value, analytic_gradient reads
 * them). No allocation. */
static dva_status evaluate(ws *w, const double *x, double *f, double *c,
                           int anchor)
{
    dva_problem *p = &w->p;
    int j = p->opt.joint;
    ws_set_design(w, x);
    dva_status st = DVA_OK;
    for (int i = 0; !st && i < p->n_abs; i++)
        st = dva_absorber_equivalent(&p->abs[i], p->mat, w->beam,
                                     &w->sys->pend[i], &w->ctx);
    w->evals++;
    if (!st)
        st = dva_eval_run(w->ev, &w->r, &w->ctx);
    if (st)
        return st;
    for (int i = 0; !st && i < p->n_abs; i++) {
        dva_analysis_absorber_figures(p, i, &w->sys->pend[i], &w->r,
                                      &w->sys->exc, &w->ar[i]);
        if (w->as_built[i]) {
            if (anchor)
                dva_beam_elastica_anchor(w->beam, i, 1);
            st = dva_analysis_absorber_beam(p, i, w->beam, 0, w->top_hz,
                                            &w->ar[i], &w->ctx);
        }
    }
    if (st)
        return st;
    if (w->td && (st = transient_figures(w, x)))
        return st;
    if (p->opt.measure == DVA_MEASURE_BAND)
        st = band_objective(w, f);
    else
        *f = dva_analysis_reduction(&w->r, p->opt.measure, j);
    for (int k = 0; c && k < w->n_con; k++)
        c[k] = constraint_value(w, w->cons[k]);
    return st;
}

/* Objective (percent) and constraints at design x. No allocation. */
dva_status dva_objective_evaluate(ws *w, const double *x, double *f, double *c)
{
    return evaluate(w, x, f, c, 0);
}

/* Variable v's value at unit value u: the design map of every route, so
 * that a value set alone (set_unit_field) is the one the whole design's
 * map gives, bit for bit. */
static double unit_value(const dva_variable *v, double u)
{
    return v->min + u * (v->max - v->min);
}

/* Unit-scaled u in [0, 1] to design x. */
void dva_objective_to_design(const dva_problem *p, const double *u, double *x)
{
    for (int i = 0; i < p->opt.n_var; i++)
        x[i] = unit_value(&p->opt.var[i], u[i]);
}

/* The workspace's design at unit u. */
static void set_unit_design(ws *w, const double *u)
{
    double x[DVA_MAX_VARIABLES];
    dva_objective_to_design(&w->p, u, x);
    ws_set_design(w, x);
}

/* Variable i of the workspace's design at unit value at, the others as
 * they are. */
static void set_unit_field(ws *w, int i, double at)
{
    *w->field[i] = unit_value(&w->p.opt.var[i], at);
}

/* Absorber a's equivalent pendulum with its variable i at unit value at
 * (left there): the per-absorber mapping alone, whatever the stiffness
 * model; a variable that moves the damping alone (w->damping_only) gets
 * the evaluated pendulum p0 with that damping (an "fe" beam is not solved
 * again). */
static dva_status side_pendulum(ws *w, int a, int i, double at,
                                const dva_pendulum *p0, dva_pendulum *out)
{
    set_unit_field(w, i, at);
    if (!w->damping_only[i])
        return dva_absorber_equivalent(&w->p.abs[a], w->p.mat, w->beam, out,
                                       &w->ctx);
    *out = *p0;
    out->damping = dva_absorber_damping(&w->p.abs[a], p0->stiffness);
    return DVA_OK;
}

/* d(pendulum)/du from the two pendulums a step h apart. A parameter added
 * to dva_pendulum that the model reads (a gravity term, say) must be
 * differenced here too and differentiated in response.c's d_system_times,
 * or its slope is lost. */
static void pendulum_slope(const dva_pendulum *hi, const dva_pendulum *lo,
                           double h, dva_pendulum *d)
{
    *d = *hi;
    d->position = (hi->position - lo->position) / h;
    d->mass = (hi->mass - lo->mass) / h;
    d->arm = (hi->arm - lo->arm) / h;
    d->inertia = (hi->inertia - lo->inertia) / h;
    d->stiffness = (hi->stiffness - lo->stiffness) / h;
    d->damping = (hi->damping - lo->damping) / h;
}

/* DOF j's amplitudes |X_k| and the summaries' parts that no step moves
 * (summary_slopes), once a gradient: the sum, the largest (its first
 * index, -1 when all are 0) and the rms. */
typedef struct {
    double a[DVA_MAX_FREQ], sum, mx, rms;
    int kmax;
} row_abs;

static void row_abs_of(const dva_response *r, int j, row_abs *s)
{
    double sq = 0.0;
    s->sum = s->mx = 0.0;
    s->kmax = -1;
    for (int k = 0; k < r->n_freq; k++) {
        double a = zabs(r->X[k][j]);
        s->a[k] = a;
        s->sum += a;
        sq += a * a;
        if (a > s->mx) {
            s->mx = a;
            s->kmax = k;
        }
    }
    s->rms = sqrt(sq / 2);
}

/* Slopes of DOF j's summaries (dva_response_summary) along dx (its
 * amplitudes' derivatives, one per frequency), from
 * d|X_k| = Re(conj(X_k) dX_k) / |X_k|: peak, envelope minimum (0 where
 * it is clipped at 0) and rms. A zero amplitude gets slope 0, the mean of
 * its one-sided slopes, as central differences give. s: row_abs_of(r, j). */
static void summary_slopes(const dva_response *r, int j, const row_abs *s,
                           const double complex *dx, double *dpeak,
                           double *denv, double *drms)
{
    double dsum = 0.0, dmx = 0.0, dsq = 0.0;
    for (int k = 0; k < r->n_freq; k++) {
        double a = s->a[k];
        double da = a > 0 ? creal(conj(r->X[k][j]) * dx[k]) / a : 0.0;
        dsum += da;
        dsq += 2 * a * da;
        if (k == s->kmax)
            dmx = da;
    }
    *dpeak = dsum;
    *denv = 2 * s->mx - s->sum > 0 ? 2 * dmx - dsum : 0.0;
    *drms = s->rms > 0 ? dsq / (4 * s->rms) : 0.0;
}

/* Constraints read from the steady swing and the design alone (the
 * start-up peak is differentiated apart: it couples the absorbers). */
static int swing_constraint(dva_con c)
{
    return c.kind != DVA_CON_TRANSIENT_YIELD;
}

/* The swing constraints of absorber b (and, with design, the added mass)
 * into c from w->ar[b]. */
static void swing_constraints(ws *w, int b, int design, double *c)
{
    for (int k = 0; k < w->n_con; k++)
        if ((w->cons[k].absorber == b && swing_constraint(w->cons[k]))
            || (design && w->cons[k].absorber < 0))
            c[k] = constraint_value(w, w->cons[k]);
}

/* Absorber b's figures with its swing summaries set to (peak, envmin), at
 * the workspace's design and pendulums, into w->ar[b] (the beam as built
 * included where a constraint reads it); then the swing constraints that
 * read them and the added mass into c. */
static dva_status judge_design(ws *w, int b, double peak, double envmin,
                               double *c)
{
    int dof = w->r.n_arm + b;
    dva_status st = DVA_OK;
    /* the evaluated response with b's swing moved, in place (a copy of the
     * response was 6 % of a gradient), then restored */
    double peak0 = w->r.peak[dof], envmin0 = w->r.envmin[dof];
    w->r.peak[dof] = peak;
    w->r.envmin[dof] = envmin;
    dva_analysis_absorber_figures(&w->p, b, &w->sys->pend[b], &w->r,
                                  &w->sys->exc, &w->ar[b]);
    w->r.peak[dof] = peak0;
    w->r.envmin[dof] = envmin0;
    if (w->as_built[b])
        st = dva_analysis_absorber_beam(&w->p, b, w->beam, 0, w->top_hz,
                                        &w->ar[b], &w->ctx);
    swing_constraints(w, b, 1, c);
    return st;
}

/* judge_design at the evaluated design, whose own figures w->ar[b] holds:
 * only the swing's are redone (dva_analysis_absorber_swing; an "fe"
 * beam's modes, a fifth of its gradient, are not solved again), the beam
 * as built's (the elastica at the largest bend) only with bend. */
static void judge_swing(ws *w, int b, double peak, double envmin, int bend,
                        double *c)
{
    dva_analysis_absorber_swing(&w->p, b, peak, envmin,
                                bend && w->as_built[b] ? w->beam : NULL,
                                &w->ar[b]);
    swing_constraints(w, b, 0, c);
}

/* Partial derivatives of every swing constraint of absorber b in its
 * swing's peak (pp) and envelope minimum (pe), at the current design, by
 * central differences (the strength formulas and the elastica, not a
 * solve). The envelope minimum bends the beam no further: its sides keep
 * the elastica's figures of the evaluated design; under a method that
 * ignores it, pe is 0 without them. */
static void swing_partials(ws *w, int b, double *pp, double *pe)
{
    int dof = w->r.n_arm + b;
    double p0 = w->r.peak[dof], e0 = w->r.envmin[dof];
    double hp = FD_REL * fmax(p0, 1e-300), he = FD_REL * e0;
    double cp[DVA_MAX_CONSTRAINTS], cm[DVA_MAX_CONSTRAINTS];
    double lin = w->ar[b].linearity_error_pct, env = w->ar[b].envelope;
    judge_swing(w, b, p0 + hp, e0, 1, cp);
    judge_swing(w, b, p0 - hp, e0, 1, cm);
    for (int k = 0; k < w->n_con; k++)
        if (w->cons[k].absorber == b)
            pp[k] = (cp[k] - cm[k]) / (2 * hp);
    w->ar[b].linearity_error_pct = lin;
    w->ar[b].envelope = env;
    if (!w->envmin_read) /* every pe would be 0 / (2 he) */
        he = 0.0;
    if (he > 0) {
        judge_swing(w, b, p0, e0 + he, 0, cp);
        judge_swing(w, b, p0, e0 - he, 0, cm);
    }
    for (int k = 0; k < w->n_con; k++)
        if (w->cons[k].absorber == b)
            pe[k] = he > 0 ? (cp[k] - cm[k]) / (2 * he) : 0.0;
}

/* The start-up constraints into c at the workspace's design and pendulums
 * with the start-up peaks peak[] (the evaluated design's moved to first
 * order along the step). */
static void transient_at(ws *w, const double *peak, double *c)
{
    const dva_limits *L = &w->p.opt.limits;
    for (int k = 0; k < w->n_con; k++) {
        int b = w->cons[k].absorber;
        if (w->cons[k].kind != DVA_CON_TRANSIENT_YIELD)
            continue;
        dva_absorber_result t;
        t.pend = w->sys->pend[b];
        /* the sag's mean stress at the evaluated design (0 without
         * gravity, the only case the analytic route takes) */
        t.static_stress = w->ar[b].static_stress;
        dva_analysis_transient(&w->p, b, peak[b], &t);
        c[k] = L->transient_yield_sf_min / t.transient_yield_sf - 1.0;
    }
}

/* Every absorber's start-up peak slope along a step of absorber a's
 * pendulum from pminus to pplus (over du): the system's matrices moved by
 * the central difference of that pendulum's own terms (each adds its own,
 * dva_model_add_pendulum_at, about no sag: the analytic route runs
 * without gravity; no solve), dotted with the peaks' sensitivities at the
 * evaluated design (w->td_sens). */
static void transient_slopes(ws *w, int a, const dva_pendulum *pplus,
                             const dva_pendulum *pminus, double du,
                             double *slope)
{
    enum { NN = DVA_MAX_DOF * DVA_MAX_DOF };
    double dM[NN], dK[NN], dC[NN], M[NN], K[NN], C[NN];
    const dva_system *sys = w->sys;
    int na = sys->arm.n_segments, n = na + sys->n_abs;
    for (int e = 0; e < n * n; e++)
        dM[e] = dK[e] = dC[e] = M[e] = K[e] = C[e] = 0.0;
    dva_model_add_pendulum_at(&sys->arm, pplus, 0.0, na + a, dM, dK, dC, n);
    dva_model_add_pendulum_at(&sys->arm, pminus, 0.0, na + a, M, K, C, n);
    for (int e = 0; e < n * n; e++) {
        dM[e] = (dM[e] - M[e]) / du;
        dK[e] = (dK[e] - K[e]) / du;
        dC[e] = (dC[e] - C[e]) / du;
    }
    for (int b = 0; b < sys->n_abs; b++)
        slope[b] = dva_td_sensitivity_dot(&w->td_sens[b], n, dM, dC, dK);
}

/* One step's slopes in u of every absorber's swing peak and envelope
 * minimum and of its start-up peak. */
typedef struct {
    double dpk[DVA_MAX_ABSORBERS], den[DVA_MAX_ABSORBERS],
        dtp[DVA_MAX_ABSORBERS];
} step_slopes;

/* The start-up limits into c at a step du along the slopes sl: every
 * absorber's start-up peak moved to first order from the evaluated
 * design's (ar0). Nothing without a start-up limit. */
static void transient_side(ws *w, double du, const step_slopes *sl,
                           const dva_absorber_result *ar0, double *c)
{
    double tp[DVA_MAX_ABSORBERS];
    if (!w->td)
        return;
    for (int b = 0; b < w->p.n_abs; b++)
        tp[b] = ar0[b].transient_peak + du * sl->dtp[b];
    transient_at(w, tp, c);
}

/* One side of variable i's step, to unit value `at` from u_i (the rest of
 * the design at the evaluated one; left at `at`): absorber a's own constraints, the
 * added mass and the start-up limits into c, with a's pendulum pend and
 * every swing and start-up peak moved to first order along the step from
 * the evaluated design's (w->r, ar0). */
static dva_status judge_side(ws *w, int a, int i, double u_i, double at,
                             const dva_pendulum *pend, const step_slopes *sl,
                             const dva_absorber_result *ar0, double *c)
{
    int dof = w->r.n_arm + a;
    double du = at - u_i;
    set_unit_field(w, i, at);
    w->sys->pend[a] = *pend;
    dva_status st = judge_design(w, a, w->r.peak[dof] + du * sl->dpk[a],
                                 fmax(0.0, w->r.envmin[dof] + du * sl->den[a]),
                                 c);
    if (!st)
        transient_side(w, du, sl, ar0, c);
    return st;
}

/* judge_side for a variable that moves absorber a's damping alone: no
 * judgement reads the damping (dva_absorber_field_damping_only), so every
 * swing constraint moves through its swing's partials (the caller's), the
 * added mass not at all, and only the start-up limits need their sides:
 * the peaks moved to first order, at the evaluated stiffness. c holds the
 * evaluated constraints with those. */
static void damping_side(ws *w, double du, const step_slopes *sl,
                         const dva_absorber_result *ar0, double *c)
{
    memcpy(c, w->cc, sizeof(double) * w->n_con);
    transient_side(w, du, sl, ar0, c);
}

/* Variable i's step of its absorber's fields per unit u into d; 0 when it
 * moves no field chain_slopes knows. */
static int chain_step(const ws *w, int i, dva_absorber_step *d)
{
#define S(f) {offsetof(dva_absorber, f), offsetof(dva_absorber_step, f)}
    static const struct {
        size_t field, step;
    } map[] = {S(position), S(beam_length), S(beam_width), S(beam_thickness),
               S(tip_length), S(tip_width), S(tip_height), S(tip_mass),
               S(mass_position)};
#undef S
    const dva_variable *v = &w->p.opt.var[i];
    size_t at = (size_t)((const char *)w->field[i]
                         - (const char *)&w->p.abs[v->absorber]);
    memset(d, 0, sizeof *d);
    for (size_t k = 0; k < sizeof map / sizeof *map; k++)
        if (map[k].field == at) {
            *(double *)((char *)d + map[k].step) = v->max - v->min;
            return 1;
        }
    return 0;
}

/* The slope in u of the linearity error of absorber a at the evaluated
 * design along d, from its elastica anchor (made by evaluate): its swing
 * through the peak's partials, so here the extension ratio alone,
 * ext = half / (mass_position - half). 0 when the anchor cannot give it
 * (beyond the table, no anchor). */
static int linearity_slope(const ws *w, int a, const dva_absorber_result *r,
                           const dva_absorber_step *d, double *slope)
{
    const dva_absorber *ab = &w->p.abs[a];
    double half = ab->tip_length / 2, flex = ab->mass_position - half;
    double d_phi, d_ext;
    if (!isfinite(r->linearity_error_pct) || !(flex > 0)
        || dva_beam_elastica_error_slopes(w->beam, a, r->angle_peak,
                                          half / flex, &d_phi, &d_ext))
        return 0;
    double dhalf = d->tip_length / 2;
    *slope = d_ext * (dhalf * ab->mass_position - half * d->mass_position)
           / (flex * flex);
    return 1;
}

/* The slopes along direct variable i (of absorber a) of a's own
 * constraints, the added mass and every start-up limit into dc, in closed
 * form at the evaluated design (w->p there, w->cc its constraints, ar0 its
 * figures): each constraint's swing through its partials pp, pe (the
 * caller's), and at fixed swing its design. The clamp stress is
 * 6 k theta / (w t^2) (eq. 43), so stresses move by d ln s = d ln k -
 * d ln w - 2 d ln t; fatigue c + 1 = L (sa / Se + sm / Sut) (eq. 46) also
 * by Se's size factor; yield c + 1 = L smax / Sy (eq. 47); the beam mode,
 * the geometry and the mass by absorber.h's slopes. 0 when a's chain has
 * no closed form here (the caller differences it). */
static int chain_slopes(const ws *w, int a, int i, const dva_pendulum *dp,
                        const step_slopes *sl, const dva_absorber_result *ar0,
                        const double *pp, const double *pe, double *dc)
{
    const dva_limits *L = &w->p.opt.limits;
    const dva_absorber *ab = &w->p.abs[a];
    const dva_absorber_result *r = &ar0[a];
    dva_absorber_step d;
    double lin = 0.0, geo[3];
    if (!w->chain[a] || !chain_step(w, i, &d)
        || (w->as_built[a] && !linearity_slope(w, a, r, &d, &lin)))
        return 0;
    double dln_w = d.beam_width / ab->beam_width,
           dln_t = d.beam_thickness / ab->beam_thickness;
    double dln_s = dp->stiffness / w->sys->pend[a].stiffness - dln_w - 2 * dln_t;
    double dln_se = dva_analysis_endurance_log_slope(&w->p, a, dln_t, dln_w);
    dva_absorber_geometry_slope(ab, w->p.arm.seg[ab->segment].length, &d, geo);
    for (int k = 0; k < w->n_con; k++) {
        dva_con c = w->cons[k];
        double ck = w->cc[k];
        if (c.kind == DVA_CON_TRANSIENT_YIELD) {
            double P = ar0[c.absorber].transient_peak;
            dc[k] = P > 0 ? (ck + 1) * (sl->dtp[c.absorber] / P
                                        + (c.absorber == a ? dln_s : 0.0))
                          : 0.0;
            continue;
        }
        if (c.kind == DVA_CON_MASS) {
            dc[k] = dva_absorber_mass_slope(ab, w->p.mat, &d) / L->max_added_mass;
            continue;
        }
        if (c.absorber != a)
            continue;
        double design = 0.0;
        switch (c.kind) {
        case DVA_CON_FATIGUE:
            design = (ck + 1) * dln_s - L->fatigue_sf_min * r->stress_alt
                                          / r->endurance_limit * dln_se;
            break;
        case DVA_CON_YIELD: design = (ck + 1) * dln_s; break;
        case DVA_CON_BEAM_MODE:
            design = -(ck + 1) * dva_absorber_beam_mode_log_slope(ab, &d);
            break;
        case DVA_CON_LINEARITY: {
            double e = r->linearity_error_pct;
            design = (e > 0 ? lin : e < 0 ? -lin : 0.0) / L->linearity_error_max_pct;
            break;
        }
        case DVA_CON_BLOCK_IN:
        case DVA_CON_BLOCK_OUT:
        case DVA_CON_BEAM_HOST: design = geo[c.kind - DVA_CON_BLOCK_IN]; break;
        default: break; /* the angle: its swing alone */
        }
        dc[k] = pp[k] * sl->dpk[a] + pe[k] * sl->den[a] + design;
    }
    return 1;
}

/* Gradients in u at u, whose response w->r holds. The receptance's
 * derivative is exact, dX = -A^-1 (dA) X, at the rows the summaries read
 * from those rows of A^-1, once (dva_eval_adjoint: A is symmetric), with dA
 * from the moved absorber's equivalent-pendulum slope (central differences
 * of dva_absorber_equivalent alone, so any stiffness model); the
 * summaries' slopes follow from dX (summary_slopes), the objective's
 * directly. A swing constraint of another absorber b moves only through
 * b's swing: its partials in b's peak and envelope minimum (swing_partials,
 * once per gradient) times their slopes. The moved absorber's own
 * constraints and the added mass depend on the design too: central
 * differences of the solve-free chain (design -> pendulum -> strength,
 * geometry, elastica) along the step, its swing moved to first order with
 * it; the elastica table as its expansion at the evaluated design (the
 * anchors evaluate made; dva_objective_compute forgets them after). The
 * start-up limits couple every absorber through the time-domain solution:
 * each peak's sensitivity from the evaluated design's modes, once, dotted
 * with each step's matrices (transient_slopes), the peak moved to first
 * order along the step like the swings. */
static dva_status analytic_gradient(ws *w, const double *u)
{
    int n = w->n, n_abs = w->p.n_abs, na = w->r.n_arm, j = w->p.opt.joint;
    double cp[DVA_MAX_CONSTRAINTS], cm[DVA_MAX_CONSTRAINTS], dc[DVA_MAX_CONSTRAINTS];
    double pp[DVA_MAX_CONSTRAINTS] = {0}, pe[DVA_MAX_CONSTRAINTS] = {0};
    double complex dXr[1 + DVA_MAX_ABSORBERS][DVA_MAX_FREQ];
    int rows[1 + DVA_MAX_ABSORBERS] = {j};
    row_abs ra[1 + DVA_MAX_ABSORBERS];
    dva_absorber_result ar0[DVA_MAX_ABSORBERS];
    dva_status st = DVA_OK;
    memcpy(ar0, w->ar, sizeof ar0[0] * n_abs);
    /* each step moves one variable from the evaluated design (which
     * evaluate left in w->p) and puts it back */
    _Static_assert(DVA_MAX_ABSORBERS <= DVA_ELASTICA_ANCHORS,
                   "an elastica anchor per absorber");
    for (int b = 0; b < n_abs; b++) {
        dva_beam_elastica_anchor(w->beam, b, 0); /* made by evaluate */
        swing_partials(w, b, pp, pe);
    }
    for (int b = 0; b < n_abs; b++)
        rows[1 + b] = na + b;
    for (int q = 0; q < 1 + n_abs; q++)
        row_abs_of(&w->r, rows[q], &ra[q]);
    if (!st)
        st = dva_eval_adjoint(w->ev, rows, 1 + n_abs, w->adj);
    if (!st && w->td)
        st = dva_timedomain_peak_sensitivity(w->td, na, n_abs, w->td_time,
                                             w->td_want, w->td_sens, &w->ctx);
    for (int i = 0; !st && i < n; i++) {
        int a = w->p.opt.var[i].absorber;
        double hi = fmin(1.0, u[i] + FD_STEP), lo = fmax(0.0, u[i] - FD_STEP);
        step_slopes sl;
        double dj, dje, djr;
        dva_pendulum p0 = w->sys->pend[a], pplus, pminus, dp;
        int direct = !w->damping_only[i];
        st = side_pendulum(w, a, i, hi, &p0, &pplus);
        if (!st)
            st = side_pendulum(w, a, i, lo, &p0, &pminus);
        if (st)
            break;
        pendulum_slope(&pplus, &pminus, hi - lo, &dp);
        st = dva_eval_derivative_rows(w->ev, a, &dp, &w->r, w->adj,
                                      1 + n_abs, dXr);
        summary_slopes(&w->r, j, &ra[0], dXr[0], &dj, &dje, &djr);
        for (int b = 0; b < n_abs; b++) {
            double drms;
            summary_slopes(&w->r, na + b, &ra[1 + b], dXr[1 + b], &sl.dpk[b],
                           &sl.den[b], &drms);
        }
        /* the moved absorber's own constraints, the mass, the start-up */
        if (w->td)
            transient_slopes(w, a, &pplus, &pminus, hi - lo, sl.dtp);
        dva_beam_elastica_anchor(w->beam, a, 0);
        set_unit_field(w, i, u[i]); /* the evaluated design, for chain_slopes */
        int closed = !st && direct
                  && chain_slopes(w, a, i, &dp, &sl, ar0, pp, pe, dc);
        if (!st && !direct) {
            damping_side(w, hi - u[i], &sl, ar0, cp);
            damping_side(w, lo - u[i], &sl, ar0, cm);
        } else if (!st && !closed) {
            st = judge_side(w, a, i, u[i], hi, &pplus, &sl, ar0, cp);
            if (!st)
                st = judge_side(w, a, i, u[i], lo, &pminus, &sl, ar0, cm);
            set_unit_field(w, i, u[i]); /* judge_side left it at a side */
        }
        if (!closed)
            for (int k = 0; k < w->n_con; k++)
                dc[k] = (cp[k] - cm[k]) / (hi - lo);
        w->sys->pend[a] = p0;
        w->cg[i] = w->p.opt.measure == DVA_MEASURE_RMS
            ? (w->r.rms0[j] > 0 ? -100.0 * djr / w->r.rms0[j] : 0.0)
            : (w->r.peak0[j] > 0 ? -100.0 * dj / w->r.peak0[j] : 0.0);
        for (int k = 0; k < w->n_con; k++) {
            int b = w->cons[k].absorber;
            int swing = b >= 0 && swing_constraint(w->cons[k])
                     && (b != a || !direct);
            w->ccg[k * n + i] = swing ? pp[k] * sl.dpk[b] + pe[k] * sl.den[b]
                                      : dc[k];
        }
    }
    memcpy(w->ar, ar0, sizeof ar0[0] * n_abs);
    set_unit_design(w, u);
    return st;
}

/* Central differences in u of f and c, two evaluations per variable. */
static dva_status fd_gradient(ws *w, const double *u)
{
    int n = w->n;
    double x[DVA_MAX_VARIABLES], up[DVA_MAX_VARIABLES];
    double fp, fm, cp[DVA_MAX_CONSTRAINTS], cm[DVA_MAX_CONSTRAINTS];
    dva_status st = DVA_OK;
    memcpy(up, u, sizeof(double) * n);
    for (int i = 0; !st && i < n; i++) {
        double hi = fmin(1.0, u[i] + FD_STEP), lo = fmax(0.0, u[i] - FD_STEP);
        up[i] = hi;
        dva_objective_to_design(&w->p, up, x);
        st = dva_objective_evaluate(w, x, &fp, cp);
        up[i] = lo;
        dva_objective_to_design(&w->p, up, x);
        if (!st)
            st = dva_objective_evaluate(w, x, &fm, cm);
        up[i] = u[i];
        w->cg[i] = (fp - fm) / (hi - lo);
        for (int k = 0; k < w->n_con; k++)
            w->ccg[k * n + i] = (cp[k] - cm[k]) / (hi - lo);
    }
    return st;
}

/* f, c and (with grad) their gradients in u, cached per point. */
dva_status dva_objective_compute(ws *w, const double *u, int grad)
{
    int n = w->n;
    if (w->cache_ok && (w->cache_grad || !grad)
        && memcmp(u, w->cx, sizeof(double) * n) == 0)
        return DVA_OK;
    for (int i = 0; i < n; i++)
        if (!isfinite(u[i]))
            return dva_fail(&w->ctx, DVA_ECOMPUTE, "the local search proposed "
                            "a non-finite design");
    double x[DVA_MAX_VARIABLES];
    w->cache_ok = 0;
    dva_objective_to_design(&w->p, u, x);
    int anchor = grad && w->analytic;
    dva_status st = evaluate(w, x, &w->cf, w->cc, anchor);
    if (!st && grad)
        st = w->analytic ? analytic_gradient(w, u) : fd_gradient(w, u);
    if (anchor) /* whatever happened: no later value reads this design's */
        dva_beam_elastica_anchor(w->beam, -1, 0);
    if (st)
        return st;
    memcpy(w->cx, u, sizeof(double) * n);
    w->cache_ok = 1;
    w->cache_grad = grad;
    return DVA_OK;
}
