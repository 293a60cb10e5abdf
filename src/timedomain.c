#include "dva/timedomain.h"

#include "dva/modes.h"
#include "dva/synth.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_odeiv2.h>

#include "cmul.h"

#define TD_MAX_STATE (2 * DVA_MAX_DOF)
/* a ramped piece carries three harmonics per excitation frequency */
#define TD_MAX_HARM (3 * DVA_MAX_FREQ)
#define TD_MAX_TERMS (TD_MAX_HARM + TD_MAX_STATE)
/* the exponentials of a recurrence are recomputed this often (samples) */
#define REANCHOR 256
/* the start-up peak's interpolation error, relative to the steady peak */
#define PEAK_MARGIN 1e-3
/* the start-up is over once its bound is below this share of the steady peak */
#define SETTLED 1e-3
/* interval maxima kept for refinement, per DOF */
#define MAX_CAND 8
const char *dva_td_method_name(dva_td_method m)
{
    static const char *const names[] = {"exact", "ode", "rk4"};
    return names[m];
}

int dva_td_method_find(const char *name)
{
    for (int m = DVA_TD_EXACT; m <= DVA_TD_RK4; m++)
        if (strcmp(name, dva_td_method_name((dva_td_method)m)) == 0)
            return m;
    return -1;
}

/* One closed-form piece on [start, end): per DOF j
 * q_j(t) = Re[sum_k X[k][j] e^{j w_k t} + sum_r h[r][j] e^{lam_r (t - start)}]
 * over the reduced modes r (one of each conjugate pair, real modes alone). */
typedef struct {
    double start, end;
    int n_harm;
    double w[TD_MAX_HARM];
    double complex X[TD_MAX_HARM][DVA_MAX_DOF];
    double complex h[TD_MAX_STATE][DVA_MAX_DOF];
} piece;

struct dva_timedomain {
    int n, N;
    dva_modes *md;        /* the modes' solver and warm start (modes.h) */
    const dva_modal *mo;  /* its last solve's modes, which the closed form reads */
    int from_rest; /* q0 = v0 = 0 (dva_timedomain_peak_sensitivity) */
    dva_gravity_solver *grav; /* the absorbers' sag under gravity */
    int n_piece;
    double steady[DVA_MAX_DOF];
    /* From here on not cleared at creation (dva_timedomain_create): written
     * before they are read, and 100 kB at the largest sizes, of which a
     * small system touches a few pages (clearing them all was a tenth of
     * creating an optimiser's workspace). */
    piece pc[2];
    /* build_piece's scratch: harmonic forces, modal steady amplitudes */
    double complex G[TD_MAX_HARM][DVA_MAX_DOF], P[TD_MAX_STATE][TD_MAX_HARM];
};

dva_timedomain *dva_timedomain_create(int n, dva_ctx *ctx)
{
    if (n < 1 || n > DVA_MAX_DOF) {
        dva_fail(ctx, DVA_EINPUT, "time domain: expected 1 to %d DOFs, found %d",
                 DVA_MAX_DOF, n);
        return NULL;
    }
    dva_timedomain *td = malloc(sizeof *td);
    if (td) {
        memset(td, 0, offsetof(dva_timedomain, pc));
        for (int k = 0; k < 2; k++) { /* no harmonics until set */
            td->pc[k].n_harm = 0;
            td->pc[k].start = td->pc[k].end = 0.0;
        }
        td->n = n;
        td->N = 2 * n;
        td->md = dva_modes_create(n, "time domain", ctx);
        td->mo = td->md ? dva_modes_result(td->md) : NULL;
        td->grav = dva_gravity_solver_alloc();
    }
    if (!td || !td->md || !td->grav) {
        dva_timedomain_destroy(td);
        dva_fail(ctx, DVA_ENOMEM, "out of memory");
        return NULL;
    }
    return td;
}

void dva_timedomain_forget(dva_timedomain *td)
{
    dva_modes_forget(td->md);
}

void dva_timedomain_destroy(dva_timedomain *td)
{
    if (!td)
        return;
    dva_modes_destroy(td->md);
    dva_gravity_solver_free(td->grav);
    free(td);
}

/* ---- pieces ------------------------------------------------------------ */

/* The harmonics of a piece: every excitation frequency at full amplitude,
 * or (ramped) split into e^{jwt}/2 - e^{j(w +- pi/T)t}/4. */
static void piece_harmonics(piece *p, const dva_td_linear *s, int ramped,
                            double complex G[][DVA_MAX_DOF])
{
    static const double share[3] = {0.5, -0.25, -0.25};
    const dva_excitation *e = s->exc;
    int per = ramped ? 3 : 1;
    p->n_harm = e ? e->n_freq * per : 0;
    for (int k = 0; e && k < e->n_freq; k++)
        for (int r = 0; r < per; r++) {
            int i = k * per + r;
            double dw = r == 0 ? 0.0 : (r == 1 ? 1 : -1) * M_PI / s->ramp_s;
            p->w[i] = e->omega[k] + dw;
            for (int j = 0; j < s->n; j++)
                G[i][j] = j < s->n_force ? (ramped ? share[r] : 1.0) * e->force[k][j]
                                         : 0.0;
        }
}

/* Fill piece p from its modal state eta at p->start (on return, eta holds
 * the modal state at p->end). */
static void build_piece(dva_timedomain *td, piece *p, const dva_td_linear *s,
                        int ramped, double complex *eta)
{
    double complex (*G)[DVA_MAX_DOF] = td->G, (*P)[TD_MAX_HARM] = td->P;
    double complex d[TD_MAX_STATE];
    int n = td->n;
    piece_harmonics(p, s, ramped, G);
    for (int m = 0; m < td->N; m++) {
        d[m] = eta[m];
        for (int k = 0; k < p->n_harm; k++) {
            double complex g = 0;
            for (int j = 0; j < n; j++)
                g += td->mo->phi[m][j] * G[k][j];
            /* eta_m' = lam eta_m + g / a_m, steady part at w_k */
            P[m][k] = cmul(g, zinv(cmul(td->mo->a[m],
                                        I * p->w[k] - td->mo->lam[m])));
            d[m] -= p->start == 0 ? P[m][k] /* e^0: a start from t = 0 */
                                  : P[m][k] * cexp(I * p->w[k] * p->start);
        }
    }
    for (int k = 0; k < p->n_harm; k++)
        for (int j = 0; j < n; j++) {
            double complex x = 0;
            for (int m = 0; m < td->N; m++)
                x += td->mo->phi[m][j] * P[m][k];
            p->X[k][j] = x;
        }
    for (int r = 0; r < td->mo->n_red; r++) {
        int m = td->mo->red[r], q = td->mo->partner[r];
        for (int j = 0; j < n; j++)
            p->h[r][j] = d[m] * td->mo->phi[m][j]
                       + (q >= 0 ? conj(d[q] * td->mo->phi[q][j]) : 0.0);
    }
    if (!isfinite(p->end))
        return;
    for (int m = 0; m < td->N; m++) {
        eta[m] = d[m] * cexp(td->mo->lam[m] * (p->end - p->start));
        for (int k = 0; k < p->n_harm; k++)
            eta[m] += P[m][k] * cexp(I * p->w[k] * p->end);
    }
}

dva_status dva_timedomain_set(dva_timedomain *td, const dva_td_linear *s,
                              dva_ctx *ctx)
{
    if (s->n != td->n || s->n_force < 0 || s->n_force > s->n
        || s->n_force > DVA_MAX_SEGMENTS)
        return dva_fail(ctx, DVA_EINPUT, "time domain: a %d-DOF system (%d "
                        "forced) for a %d-DOF workspace", s->n, s->n_force, td->n);
    if (!(s->ramp_s >= 0) || !isfinite(s->ramp_s))
        return dva_fail(ctx, DVA_EINPUT, "time domain: expected a ramp >= 0 s, "
                        "found %g", s->ramp_s);
    if (s->exc && (s->exc->n_freq < 0 || s->exc->n_freq > DVA_MAX_FREQ))
        return dva_fail(ctx, DVA_EINPUT, "time domain: expected 0 to %d "
                        "frequencies, found %d", DVA_MAX_FREQ, s->exc->n_freq);
    int n = td->n;
    dva_status st = dva_modes_solve(td->md, s->M, s->K, s->C, ctx);
    if (st)
        return st;
    double complex eta[TD_MAX_STATE];
    td->from_rest = 1;
    for (int j = 0; j < n; j++)
        td->from_rest = td->from_rest && !(s->q0 && s->q0[j] != 0)
                     && !(s->v0 && s->v0[j] != 0);
    dva_modes_coordinates(td->md, s->q0, s->v0, eta);
    int ramped = s->ramp_s > 0 && s->exc && s->exc->n_freq > 0;
    td->n_piece = ramped ? 2 : 1;
    td->pc[0].start = 0.0;
    td->pc[0].end = ramped ? s->ramp_s : INFINITY;
    build_piece(td, &td->pc[0], s, ramped, eta);
    if (ramped) {
        td->pc[1].start = s->ramp_s;
        td->pc[1].end = INFINITY;
        build_piece(td, &td->pc[1], s, 0, eta);
    }
    const piece *last = &td->pc[td->n_piece - 1];
    for (int j = 0; j < n; j++) {
        td->steady[j] = 0.0;
        for (int k = 0; k < last->n_harm; k++)
            td->steady[j] += zabs(last->X[k][j]);
    }
    return DVA_OK;
}

double dva_timedomain_steady_peak(const dva_timedomain *td, int j)
{
    return td->steady[j];
}

double dva_timedomain_decay_time(const dva_timedomain *td)
{
    return td->mo->tau;
}

/* ---- evaluation --------------------------------------------------------- */

static const piece *piece_at(const dva_timedomain *td, double t)
{
    return td->n_piece > 1 && t >= td->pc[0].end ? &td->pc[1] : &td->pc[0];
}

/* The exponentials of piece p at t: z[k] = e^{j w_k t}, z[H + r] =
 * e^{lam_r (t - start)}, H = p->n_harm. */
static void exponentials(const dva_timedomain *td, const piece *p, double t,
                         double complex *z)
{
    for (int k = 0; k < p->n_harm; k++)
        z[k] = cexp(I * p->w[k] * t);
    for (int r = 0; r < td->mo->n_red; r++)
        z[p->n_harm + r] = cexp(td->mo->lam[td->mo->red[r]] * (t - p->start));
}

/* Each term's rate: j w_k, then lam_r. */
static double complex rate(const dva_timedomain *td, const piece *p, int i)
{
    return i < p->n_harm ? I * p->w[i] : td->mo->lam[td->mo->red[i - p->n_harm]];
}

static double complex coef(const piece *p, int i, int j)
{
    return i < p->n_harm ? p->X[i][j] : p->h[i - p->n_harm][j];
}

/* q_j and its first two derivatives from the exponentials z. */
static void dof_value(const dva_timedomain *td, const piece *p,
                      const double complex *z, int j, double *q, double *q1,
                      double *q2)
{
    double complex s1 = 0, s2 = 0;
    double s0 = 0;
    for (int i = 0; i < p->n_harm; i++) /* harmonics, then modes */
        s0 += creal(p->X[i][j]) * creal(z[i]) - cimag(p->X[i][j]) * cimag(z[i]);
    for (int r = 0; r < td->mo->n_red; r++) {
        double complex h = p->h[r][j], y = z[p->n_harm + r];
        s0 += creal(h) * creal(y) - cimag(h) * cimag(y);
    }
    *q = s0;
    if (!q1 && !q2)
        return;
    for (int i = 0; i < p->n_harm + td->mo->n_red; i++) {
        double complex c = cmul(coef(p, i, j), z[i]), l = rate(td, p, i),
                       lc = cmul(l, c);
        s1 += lc;
        s2 += cmul(l, lc);
    }
    if (q1)
        *q1 = creal(s1);
    if (q2)
        *q2 = creal(s2);
}

void dva_timedomain_state(const dva_timedomain *td, double t, double *q,
                          double *v)
{
    double complex z[TD_MAX_HARM + TD_MAX_STATE];
    const piece *p = piece_at(td, t);
    exponentials(td, p, t, z);
    for (int j = 0; j < td->n; j++)
        dof_value(td, p, z, j, &q[j], v ? &v[j] : NULL, NULL);
}

/* A uniform-grid recurrence over one piece: z <- z * step. */
typedef struct {
    const piece *p;
    int n_terms;
    double complex z[TD_MAX_HARM + TD_MAX_STATE], step[TD_MAX_HARM + TD_MAX_STATE];
} walker;

static void walker_start(walker *w, const dva_timedomain *td, const piece *p,
                         double t, double dt)
{
    w->p = p;
    w->n_terms = p->n_harm + td->mo->n_red;
    exponentials(td, p, t, w->z);
    for (int i = 0; i < w->n_terms; i++)
        w->step[i] = cexp(rate(td, p, i) * dt);
}

static void walker_next(walker *w)
{
    for (int i = 0; i < w->n_terms; i++)
        w->z[i] *= w->step[i];
}

void dva_timedomain_sample(const dva_timedomain *td, double t0, double dt,
                           int n_t, double *q, double *v, int ld)
{
    walker w;
    const piece *cur = NULL;
    for (int i = 0, since = 0; i < n_t; i++, since++) {
        double t = t0 + i * dt;
        const piece *p = piece_at(td, t);
        if (p != cur || since >= REANCHOR) {
            walker_start(&w, td, p, t, dt);
            cur = p;
            since = 0;
        }
        for (int j = 0; j < td->n; j++)
            dof_value(td, p, w.z, j, &q[i * ld + j], v ? &v[i * ld + j] : NULL,
                      NULL);
        walker_next(&w);
    }
}

/* ---- the start-up peak ------------------------------------------------ */

/* The homogeneous part of DOF j at the start of each piece, the largest:
 * sum |h_r| (it only decays from there; q4_from bounds the derivatives). */
static double dof_hom(const dva_timedomain *td, int j)
{
    double hom = 0.0;
    for (int k = 0; k < td->n_piece; k++) {
        const piece *p = &td->pc[k];
        double h = 0.0;
        for (int r = 0; r < td->mo->n_red; r++)
            h += zabs(p->h[r][j]);
        hom = fmax(hom, h);
    }
    return hom;
}

typedef struct {
    int n, last;
    double t[MAX_CAND], val[MAX_CAND];
    double best; /* the largest interpolated |q| so far */
    int done;
} cands;

/* Keep the MAX_CAND largest interval maxima; one within h of the last kept
 * is the same swing (the next interval's end of it): keep the larger. */
static void cand_add(cands *c, double t, double val, double h)
{
    int at;
    c->best = max2(c->best, val);
    if (c->n > 0 && fabs(t - c->t[c->last]) <= h) {
        at = c->last;
    } else if (c->n < MAX_CAND) {
        at = c->n++;
        c->val[at] = -1.0;
    } else {
        at = 0;
        for (int i = 1; i < MAX_CAND; i++)
            if (c->val[i] < c->val[at])
                at = i;
    }
    if (c->val[at] >= val)
        return;
    c->t[at] = t;
    c->val[at] = val;
    c->last = at;
}

/* The largest |p(s)| on [0, 1] of the cubic Hermite interpolant through
 * (q0, h m0) and (q1, h m1) (Burden & Faires, Numerical Analysis, sec. 3.4):
 * at the ends or where p'(s) = b + 2 c s + 3 d s^2 vanishes. */
static double hermite_max(double q0, double m0, double q1, double m1, double h,
                          double *s_at)
{
    double b = h * m0, c = 3 * (q1 - q0) - 2 * h * m0 - h * m1,
           d = 2 * (q0 - q1) + h * m0 + h * m1, r[2];
    double best = fabs(q0);
    int nr = 0;
    *s_at = 0.0;
    if (fabs(q1) > best) {
        best = fabs(q1);
        *s_at = 1.0;
    }
    if (d != 0) {
        double disc = c * c - 3 * d * b;
        if (disc >= 0) {
            double sq = sqrt(disc), inv = 1.0 / (3 * d);
            r[nr++] = (-c + sq) * inv;
            r[nr++] = (-c - sq) * inv;
        }
    } else if (c != 0)
        r[nr++] = -b / (2 * c);
    for (int k = 0; k < nr; k++)
        if (r[k] > 0 && r[k] < 1) {
            double v = fabs(q0 + r[k] * (b + r[k] * (c + r[k] * d)));
            if (v > best) {
                best = v;
                *s_at = r[k];
            }
        }
    return best;
}

/* A bound on hermite_max without its roots: the interpolant is
 * q0 H00 + q1 H01 + h m0 H10 + h m1 H11, H00 + H01 = 1 (both in [0, 1])
 * and |H10|, |H11| <= 4/27 on [0, 1]. Most intervals of a scan are far
 * below the best maximum met, and this rules them out. */
static double hermite_bound(double q0, double m0, double q1, double m1,
                            double h)
{
    return max2(fabs(q0), fabs(q1)) + 4.0 / 27.0 * h * (fabs(m0) + fabs(m1));
}

/* e^u for |u| <= 1/64 by its Taylor series to u^8 (the remainder below
 * 1e-21), cexp beyond. */
static double complex small_exp(double complex u)
{
    if (!(cabs2(u) <= 1.0 / 4096))
        return cexp(u);
    double complex e = 1.0;
    for (int k = 8; k >= 1; k--)
        e = 1.0 + cmul(e, u) / k;
    return e;
}

/* Newton on q'(t) = 0 from an interpolated maximum at t (step h): |q(t)|
 * at the best point met, its time in *t_out. The exponentials move with
 * the iterate (z e^{rate dx}: Newton's late steps are short, and their
 * series costs less than a cexp). */
static double refine(const dva_timedomain *td, int j, double t, double h,
                     double *t_out)
{
    double complex z[TD_MAX_HARM + TD_MAX_STATE];
    double best = 0.0, tb = t, x = t;
    const piece *p = piece_at(td, x);
    exponentials(td, p, x, z);
    for (int it = 0; it < 8; it++) {
        double q, q1, q2;
        dof_value(td, p, z, j, &q, &q1, &q2);
        if (fabs(q) > best) {
            best = fabs(q);
            tb = x;
        }
        if (!(q * q2 < 0))
            break; /* not at a maximum of |q| */
        double dx = -q1 / q2;
        if (fabs(dx) > h)
            dx = copysign(h, dx);
        if (fabs(dx) < 1e-13 * (1 + x)) {
            /* converged: this iterate, the stationary point, unless an
             * earlier one was higher by more than rounding (one higher by
             * rounding alone may lie 1e-10 s off, and the peak's slope
             * is taken at its time) */
            if (fabs(q) >= best * (1 - 1e-12)) {
                best = fmax(best, fabs(q));
                tb = x;
            }
            break;
        }
        double next = fmax(0.0, x + dx);
        if (piece_at(td, next) == p)
            for (int i = 0; i < p->n_harm + td->mo->n_red; i++)
                z[i] = cmul(z[i], small_exp(rate(td, p, i) * (next - x)));
        else
            exponentials(td, p = piece_at(td, next), next, z);
        x = next;
    }
    *t_out = tb;
    return best;
}

/* The largest of DOF j's candidate maxima by Newton, largest interpolated
 * first: a candidate whose interpolated value plus the interpolation error
 * err is below the best refined maximum cannot exceed it, and neither can
 * any smaller one. */
static void refine_candidates(const dva_timedomain *td, int j, cands *c,
                              double err, double h, double *peak,
                              double *time)
{
    *peak = *time = 0.0;
    for (int left = c->n; left > 0; left--) {
        int k = 0;
        for (int i = 1; i < c->n; i++)
            if (c->val[i] > c->val[k])
                k = i;
        if (c->val[k] < c->best - 2 * err || c->val[k] + err < *peak)
            break;
        double t, v = refine(td, j, c->t[k], h, &t);
        c->val[k] = -INFINITY; /* refined */
        if (v > *peak) {
            *peak = v;
            *time = t;
        }
    }
}

/* The scan's recurrence in real arithmetic, for the scanned DOFs only:
 * q_d = sum_i Re(c z), q_d' = sum_i Re(rate c z), z <- z * step. */
typedef struct {
    const piece *p;
    int n_terms;
    double zr[TD_MAX_TERMS], zi[TD_MAX_TERMS], sr[TD_MAX_TERMS], si[TD_MAX_TERMS];
    double cr[DVA_MAX_DOF][TD_MAX_TERMS], ci[DVA_MAX_DOF][TD_MAX_TERMS];
    double dr[DVA_MAX_DOF][TD_MAX_TERMS], di[DVA_MAX_DOF][TD_MAX_TERMS];
    double habs[DVA_MAX_DOF][TD_MAX_STATE]; /* |h_r| of each scanned DOF */
    /* |e^{lam_r (t - start)}| at the walker's time, kept every fourth step
     * by |step_r|^4 (settled's checks; no square roots a step) */
    double mag[TD_MAX_STATE], g4[TD_MAX_STATE];
} fast_walker;

static void fast_start(fast_walker *f, const dva_timedomain *td,
                       const piece *p, int first, int count, double t, double h)
{
    walker w;
    walker_start(&w, td, p, t, h);
    f->n_terms = w.n_terms;
    for (int i = 0; i < w.n_terms; i++) {
        f->zr[i] = creal(w.z[i]);
        f->zi[i] = cimag(w.z[i]);
        f->sr[i] = creal(w.step[i]);
        f->si[i] = cimag(w.step[i]);
        for (int d = f->p == p ? count : 0; d < count; d++) {
            double complex c = coef(p, i, first + d), dc = rate(td, p, i) * c;
            f->cr[d][i] = creal(c);
            f->ci[d][i] = cimag(c);
            f->dr[d][i] = creal(dc);
            f->di[d][i] = cimag(dc);
            if (i >= p->n_harm)
                f->habs[d][i - p->n_harm] = zabs(c);
        }
        if (i >= p->n_harm) {
            double g2 = cabs2(w.step[i]);
            f->mag[i - p->n_harm] = zabs(w.z[i]);
            f->g4[i - p->n_harm] = g2 * g2;
        }
    }
    f->p = p;
}

static void fast_value(const fast_walker *f, int d, double *q, double *q1)
{
    double a = 0.0, b = 0.0;
    for (int i = 0; i < f->n_terms; i++) {
        a += f->cr[d][i] * f->zr[i] - f->ci[d][i] * f->zi[i];
        b += f->dr[d][i] * f->zr[i] - f->di[d][i] * f->zi[i];
    }
    *q = a;
    *q1 = b;
}

static void fast_next(fast_walker *f)
{
    for (int i = 0; i < f->n_terms; i++) {
        double r = f->zr[i] * f->sr[i] - f->zi[i] * f->si[i];
        f->zi[i] = f->zr[i] * f->si[i] + f->zi[i] * f->sr[i];
        f->zr[i] = r;
    }
}

/* Four steps on for the decays of settled's checks. */
static void fast_decay_next(const dva_timedomain *td, fast_walker *f)
{
    for (int r = 0; r < td->mo->n_red; r++)
        f->mag[r] *= f->g4[r];
}

/* Is DOF j settled at the walker's time (every fourth step of a block):
 * the homogeneous bound can no longer lift the steady peak above the best
 * maximum less the interpolation error err, or is below SETTLED of the
 * scale? */
static int settled(const dva_timedomain *td, const fast_walker *f, int d,
                   int j, double scale, double err, double best)
{
    double hom = 0.0;
    for (int r = 0; r < td->mo->n_red; r++)
        hom += f->habs[d][r] * f->mag[r];
    return td->steady[j] + hom + err <= best || hom <= SETTLED * scale;
}

/* A bound on DOF j's fourth derivative from t on: sum |c| |rate|^4 over
 * each piece not yet over, its modes' terms at their size at t (they only
 * decay). */
static double q4_from(const dva_timedomain *td, int j, double t)
{
    double q4 = 0.0;
    for (int k = 0; k < td->n_piece; k++) {
        const piece *p = &td->pc[k];
        if (p->end <= t)
            continue;
        double b = 0.0, from = fmax(0.0, t - p->start);
        for (int i = 0; i < p->n_harm + td->mo->n_red; i++) {
            double complex l = rate(td, p, i);
            double a = zabs(l), c = zabs(coef(p, i, j));
            b += a * a * a * a * c * (i < p->n_harm ? 1.0 : exp(creal(l) * from));
        }
        q4 = max2(q4, b);
    }
    return q4;
}

/* The scan's step from t on: the cubic Hermite error h^4 / 384 max|q''''|
 * (Burden & Faires) within PEAK_MARGIN of each live DOF's scale. The
 * fast modes die first, so the step grows as the start-up settles; into
 * err[d] the largest error any step has had. */
static double scan_step(const dva_timedomain *td, int first, int count,
                        const double *scale, const cands *c, double t,
                        double *err)
{
    double h = INFINITY, q4[DVA_MAX_DOF];
    for (int d = 0; d < count; d++) {
        q4[d] = c[d].done || !(scale[d] > 0) ? 0.0 : q4_from(td, first + d, t);
        if (q4[d] > 0)
            h = fmin(h, sqrt(sqrt(384 * PEAK_MARGIN * scale[d] / q4[d])));
    }
    if (!isfinite(h)) /* nothing moves */
        return 1.0;
    for (int d = 0; d < count; d++)
        err[d] = max2(err[d], q4[d] * h * h * h * h / 384);
    return h;
}

/* Walk DOFs first.. on [0, t_max], keeping each interval's interpolated
 * maximum of |q|, until every DOF has settled; the step is set afresh
 * every SCAN_BLOCK steps (scan_step). The candidates' filter uses the
 * largest error so far: an interval it drops holds no maximum above the
 * best met. Returns 0, or 1 after SCAN_MAX_STEPS steps with a DOF still
 * live: the steps grow with the slowest decay over the fastest motion,
 * and the bundled problems and the tests take at most 7,513 (a forearm
 * 450 m long, 6e7, and a fuzzer's arm with undamped muscles, 8e8: tens of
 * seconds). */
#define SCAN_BLOCK 64
#define SCAN_MAX_STEPS 1000000L
static int scan(const dva_timedomain *td, int first, int count,
                const double *scale, double *err, double t_max, cands *c)
{
    double prev[DVA_MAX_DOF][2], t_prev = 0.0;
    fast_walker f;
    const piece *last = &td->pc[td->n_piece - 1];
    int live = count, have_prev = 0;
    long steps = 0;
    f.p = NULL;
    for (double t0 = 0.0; live > 0 && t0 <= t_max;) {
        if (steps > SCAN_MAX_STEPS)
            return 1;
        const piece *p = piece_at(td, t0);
        double h = scan_step(td, first, count, scale, c, t0, err);
        fast_start(&f, td, p, first, count, t0, h);
        int i = 0;
        for (double t = t0; live > 0 && i < SCAN_BLOCK && t <= t_max
             && piece_at(td, t) == p; t = t0 + ++i * h) {
            int check = (i & 3) == 0 && p == last;
            double hi = t - t_prev;
            for (int d = 0; d < count; d++) {
                double q, q1, s;
                if (c[d].done)
                    continue;
                fast_value(&f, d, &q, &q1);
                if (have_prev && hermite_bound(prev[d][0], prev[d][1], q, q1, hi)
                                 >= c[d].best - 2 * err[d]) {
                    double v = hermite_max(prev[d][0], prev[d][1], q, q1, hi, &s);
                    if (v >= c[d].best - 2 * err[d])
                        cand_add(&c[d], t_prev + s * hi, v, hi);
                }
                prev[d][0] = q;
                prev[d][1] = q1;
                if (check && settled(td, &f, d, first + d, scale[d], err[d],
                                     c[d].best)) {
                    c[d].done = 1;
                    live--;
                }
            }
            have_prev = 1;
            t_prev = t;
            fast_next(&f);
            if (check)
                fast_decay_next(td, &f);
        }
        t0 = t0 + i * h;
        steps += i;
    }
    return 0;
}

/* A start-up peak's DOF range, and a start-up that ends. */
static dva_status peak_args(const dva_timedomain *td, int first, int count,
                            dva_ctx *ctx)
{
    if (first < 0 || count < 1 || first + count > td->n)
        return dva_fail(ctx, DVA_EINPUT, "time domain: DOFs %d to %d of %d",
                        first, first + count - 1, td->n);
    if (!isfinite(td->mo->tau))
        return dva_fail(ctx, DVA_ECOMPUTE, "time domain: an undamped mode: "
                        "the start-up transient never decays");
    return DVA_OK;
}

dva_status dva_timedomain_transient_peak(const dva_timedomain *td, int first,
                                         int count, double *peak,
                                         double *time, dva_ctx *ctx)
{
    dva_status st = peak_args(td, first, count, ctx);
    if (st)
        return st;
    double scale[DVA_MAX_DOF] = {0}, err[DVA_MAX_DOF] = {0}, t_max = 0.0;
    cands c[DVA_MAX_DOF];
    memset(c, 0, sizeof(cands) * count);
    for (int d = 0; d < count; d++) {
        double hom = dof_hom(td, first + d);
        scale[d] = td->steady[first + d] > 0 ? td->steady[first + d] : hom;
        /* the bound falls below SETTLED of the scale by then */
        if (scale[d] > 0)
            t_max = fmax(t_max, td->pc[td->n_piece - 1].start
                         + td->mo->tau * log(fmax(1.0, hom / (SETTLED * scale[d]))));
    }
    /* Newton's step limit: the first (shortest) step */
    double h = scan_step(td, first, count, scale, c, 0.0, err);
    if (t_max == 0.0) /* nothing moves */
        t_max = 1.0;
    if (scan(td, first, count, scale, err, t_max + h, c))
        return dva_fail(ctx, DVA_ECOMPUTE, "time domain: the start-up "
                        "decays too slowly to scan (time constant %.3g s); "
                        "see dva simulate", td->mo->tau);
    for (int d = 0; d < count; d++)
        refine_candidates(td, first + d, &c[d], err[d], h, &peak[d], &time[d]);
    return DVA_OK;
}

/* ---- the start-up peak's slope ------------------------------------------ */

/* (e^{mu t} - e^{lam t}) / (mu - lam), the Duhamel integral from 0 to t of
 * e^{lam (t - s)} e^{mu s}; t e^{lam t} where mu = lam. Near there it is
 * e^{lam t} t (e^z - 1) / z, z = (mu - lam) t, with e^z - 1 from expm1
 * (no cancellation); far from it the difference, whose e^z alone could
 * overflow. emu, elam: e^{mu t}, e^{lam t}. */
static double complex duhamel(double complex mu, double complex lam,
                              double complex emu, double complex elam,
                              double t)
{
    double complex z = (mu - lam) * t;
    if (zabs(z) > 1.0)
        return cmul(emu - elam, zinv(mu - lam));
    if (z == 0)
        return elam * t;
    double x = creal(z), y = cimag(z), sy = sin(0.5 * y);
    double complex em1 = expm1(x) * cos(y) - 2 * sy * sy + I * exp(x) * sin(y);
    return cmul(elam * t, cmul(em1, zinv(z)));
}

/* W[i][r] = sum_m phi_m[j] duhamel(mu_i, lam_m, t) phi_m[r] / a_m: the
 * response of DOF j at t, from rest, to a unit force e^{mu_i t} on DOF r
 * (the modal expansion of the receptance, each mode's Duhamel integral),
 * for the rows r that row[r] asks for; z: the piece's exponentials at t. */
static void duhamel_kernel(const dva_timedomain *td, const piece *p, int j,
                           double t, const double complex *z,
                           const unsigned char *row,
                           double complex W[][DVA_MAX_DOF])
{
    int n = td->n, N = td->N, T = p->n_harm + td->mo->n_red;
    double complex el[TD_MAX_STATE], pj[TD_MAX_STATE];
    /* e^{lam_m t}: the piece's terms (it starts at 0), a pair's partner
     * the conjugate */
    for (int r = 0; r < td->mo->n_red; r++) {
        int m = td->mo->red[r], q = td->mo->partner[r];
        el[m] = z[p->n_harm + r];
        if (q >= 0)
            el[q] = conj(el[m]);
    }
    for (int m = 0; m < N; m++)
        pj[m] = td->mo->phi[m][j] * zinv(td->mo->a[m]);
    for (int i = 0; i < T; i++) {
        double complex mu = rate(td, p, i);
        for (int r = 0; r < n; r++)
            W[i][r] = 0;
        for (int m = 0; m < N; m++) {
            double complex k = pj[m] * duhamel(mu, td->mo->lam[m], z[i], el[m], t);
            for (int r = 0; r < n; r++) /* finite: the modes are checked */
                if (row[r])
                    W[i][r] += cmul(k, td->mo->phi[m][r]);
        }
    }
}

/* The entries of want (NULL: all) and the rows that hold any. */
static void wanted(const unsigned char *want, int n, unsigned char *w,
                   unsigned char *row)
{
    for (int r = 0; r < n; r++) {
        row[r] = 0;
        for (int c = 0; c < n; c++) {
            w[r * n + c] = want ? want[r * n + c]
                                : DVA_TD_WANT_M | DVA_TD_WANT_CK;
            row[r] |= w[r * n + c];
        }
    }
}

dva_status dva_timedomain_peak_sensitivity(const dva_timedomain *td,
                                           int first, int count,
                                           const double *t,
                                           const unsigned char *want,
                                           dva_td_sensitivity *out,
                                           dva_ctx *ctx)
{
    dva_status st = peak_args(td, first, count, ctx);
    if (st)
        return st;
    if (td->n_piece != 1 || !td->from_rest)
        return dva_fail(ctx, DVA_EINPUT, "time domain: a peak's slope needs "
                        "a start-up from rest without a ramp");
    const piece *p = &td->pc[0];
    int n = td->n, T = p->n_harm + td->mo->n_red;
    double complex mu[TD_MAX_TERMS], mu2[TD_MAX_TERMS];
    unsigned char w[DVA_MAX_DOF * DVA_MAX_DOF], row[DVA_MAX_DOF];
    wanted(want, n, w, row);
    for (int i = 0; i < T; i++) {
        mu[i] = rate(td, p, i);
        mu2[i] = mu[i] * mu[i];
    }
    for (int d = 0; d < count; d++) {
        int j = first + d;
        double complex W[TD_MAX_TERMS][DVA_MAX_DOF], z[TD_MAX_TERMS];
        double q;
        exponentials(td, p, t[d], z);
        dof_value(td, p, z, j, &q, NULL, NULL);
        duhamel_kernel(td, p, j, t[d], z, row, W);
        /* each term c_i e^{mu_i t} of q forces the sensitivity with
         * -dQ(mu_i) c_i e^{mu_i t}, dQ(mu) = mu^2 dM + mu dC + dK (Re
         * commutes with the real system): s_j = -Re sum_i sum_rc W[i][r]
         * dQ_rc(mu_i) c_i[c], linear in each entry */
        double sign = q < 0 ? 1.0 : -1.0;
        for (int e = 0; e < n * n; e++) {
            int r = e / n, c = e % n, ck = w[e] & DVA_TD_WANT_CK;
            /* only the real parts are summed: Re(mu wc) = Re mu Re wc
             * - Im mu Im wc, the same products a complex one forms */
            double gm = 0, gc = 0, gk = 0;
            for (int i = 0; w[e] && i < T; i++) {
                double complex wc = cmul(W[i][r], coef(p, i, c));
                double wr = creal(wc), wi = cimag(wc);
                gm += creal(mu2[i]) * wr - cimag(mu2[i]) * wi;
                if (ck) {
                    gk += wr;
                    gc += creal(mu[i]) * wr - cimag(mu[i]) * wi;
                }
            }
            out[d].M[e] = w[e] & DVA_TD_WANT_M ? sign * gm : 0.0;
            out[d].C[e] = sign * gc;
            out[d].K[e] = sign * gk;
        }
    }
    return DVA_OK;
}

double dva_td_sensitivity_dot(const dva_td_sensitivity *s, int n,
                              const double *dM, const double *dC,
                              const double *dK)
{
    double v = 0.0;
    for (int e = 0; e < n * n; e++)
        v += s->M[e] * dM[e] + s->C[e] * dC[e] + s->K[e] * dK[e];
    return v;
}

/* sys's full matrices into td (dva_timedomain_set). */
static dva_status set_system(dva_timedomain *td, const dva_system *sys,
                             dva_ctx *ctx)
{
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];
    int n = sys->arm.n_segments, nd = n + sys->n_abs;
    dva_status st = dva_gravity_assemble(&sys->arm, &sys->device, sys->pend,
                                         sys->n_abs, td->grav, NULL, M, K, C,
                                         ctx);
    if (st)
        return st;
    dva_td_linear s = {nd, M, K, C, &sys->exc, n, 0.0, NULL, NULL};
    return dva_timedomain_set(td, &s, ctx);
}

dva_status dva_timedomain_absorber_peaks(dva_timedomain *td,
                                         const dva_system *sys, double *peak,
                                         double *time, dva_ctx *ctx)
{
    if (sys->n_abs < 1)
        return DVA_OK;
    dva_status st = set_system(td, sys, ctx);
    return st ? st : dva_timedomain_transient_peak(td, sys->arm.n_segments,
                                                   sys->n_abs, peak, time, ctx);
}

/* ---- integration -------------------------------------------------------- */

typedef struct {
    const dva_td_linear *s;
    double A[DVA_MAX_DOF * DVA_MAX_DOF], B[DVA_MAX_DOF * DVA_MAX_DOF]; /* -M^-1 K, -M^-1 C */
    dva_modes *md; /* M's factor (dva_modes_state_blocks) */
} rhs_data;

/* The joint moments at t: every harmonic Re(F e^{jwt}) times the onset
 * r(t) = (1 - cos(pi t / T)) / 2 on [0, T]. The seam for other inputs. */
static void td_forcing(const dva_td_linear *s, double t, double *f)
{
    double r = s->ramp_s > 0 && t < s->ramp_s
             ? 0.5 * (1.0 - cos(M_PI * t / s->ramp_s)) : 1.0;
    for (int j = 0; j < s->n; j++)
        f[j] = 0.0;
    for (int k = 0; s->exc && k < s->exc->n_freq; k++) {
        double complex e = cexp(I * s->exc->omega[k] * t);
        for (int j = 0; j < s->n_force; j++)
            f[j] += r * creal(s->exc->force[k][j] * e);
    }
}

/* y = [q; v]: q' = v, v' = M^-1 (f - K q - C v). */
static int rhs(double t, const double y[], double dy[], void *params)
{
    rhs_data *d = params;
    int n = d->s->n;
    double f[DVA_MAX_DOF];
    td_forcing(d->s, t, f);
    if (dva_modes_mass_solve(d->md, f))
        return GSL_EBADFUNC;
    for (int r = 0; r < n; r++) {
        double a = f[r];
        for (int c = 0; c < n; c++)
            a += d->A[r * n + c] * y[c] + d->B[r * n + c] * y[n + c];
        dy[r] = y[n + r];
        dy[n + r] = a;
    }
    return GSL_SUCCESS;
}

static void store(const double *y, int n, int i, double *q, double *v, int ld)
{
    for (int j = 0; j < n; j++) {
        q[i * ld + j] = y[j];
        if (v)
            v[i * ld + j] = y[n + j];
    }
}

/* March y over the grid with the adaptive driver or fixed RK4 steps. */
static dva_status march(gsl_odeiv2_system *sys, dva_td_method method,
                        double tol, double dt, int n_t, double *y, double *q,
                        double *v, int ld, dva_ctx *ctx)
{
    int n = (int)sys->dimension / 2, status = GSL_SUCCESS;
    long sub = method == DVA_TD_RK4 ? (long)ceil(dt / tol - 1e-9) : 1;
    double h = dt / sub, t = 0.0, err[TD_MAX_STATE];
    gsl_odeiv2_driver *drv = method == DVA_TD_ODE
        ? gsl_odeiv2_driver_alloc_y_new(sys, gsl_odeiv2_step_rk8pd,
                                        fmin(dt, 1e-3), tol, tol) : NULL;
    gsl_odeiv2_step *stp = method == DVA_TD_RK4
        ? gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk4, sys->dimension) : NULL;
    if (!drv && !stp)
        return dva_fail(ctx, DVA_ENOMEM, "out of memory");
    store(y, n, 0, q, v, ld);
    for (int i = 1; status == GSL_SUCCESS && i < n_t; i++) {
        if (drv) {
            status = gsl_odeiv2_driver_apply(drv, &t, i * dt, y);
        } else {
            for (long k = 0; status == GSL_SUCCESS && k < sub; k++)
                status = gsl_odeiv2_step_apply(stp, (i - 1) * dt + k * h, h, y,
                                               err, NULL, NULL, sys);
        }
        store(y, n, i, q, v, ld);
    }
    if (drv) /* GSL's free functions here do not accept NULL */
        gsl_odeiv2_driver_free(drv);
    if (stp)
        gsl_odeiv2_step_free(stp);
    if (status != GSL_SUCCESS)
        return dva_fail(ctx, DVA_ECOMPUTE, "time domain: the %s integrator "
                        "failed (%s)", dva_td_method_name(method),
                        gsl_strerror(status));
    return DVA_OK;
}

dva_status dva_timedomain_integrate(const dva_td_linear *s,
                                    dva_td_method method, double tol,
                                    double dt, int n_t, double *q, double *v,
                                    int ld, dva_ctx *ctx)
{
    if (method == DVA_TD_EXACT || !(tol > 0) || !(dt > 0) || n_t < 1
        || s->n < 1 || s->n > DVA_MAX_DOF || s->n_force > s->n)
        return dva_fail(ctx, DVA_EINPUT, "time domain: integrate needs the ode "
                        "or rk4 method, tol > 0, dt > 0, samples >= 1 and 1 to "
                        "%d DOFs", DVA_MAX_DOF);
    int n = s->n;
    rhs_data *d = calloc(1, sizeof *d);
    dva_modes *md = d ? dva_modes_create(n, "time domain", ctx) : NULL;
    double y[TD_MAX_STATE];
    dva_status st = !d ? dva_fail(ctx, DVA_ENOMEM, "out of memory")
                  : !md ? ctx->status : DVA_OK;
    if (!st) {
        d->s = s;
        d->md = md;
        st = dva_modes_state_blocks(md, s->M, s->K, s->C, d->A, d->B, ctx);
    }
    if (!st) {
        for (int j = 0; j < n; j++) {
            y[j] = s->q0 ? s->q0[j] : 0.0;
            y[n + j] = s->v0 ? s->v0[j] : 0.0;
        }
        gsl_odeiv2_system sys = {rhs, NULL, (size_t)(2 * n), d};
        st = march(&sys, method, tol, dt, n_t, y, q, v, ld, ctx);
    }
    dva_modes_destroy(md);
    free(d);
    return st;
}

/* ---- simulation -------------------------------------------------------- */

dva_td_options dva_td_options_default(void)
{
    return (dva_td_options){DVA_TD_EXACT, 20.0, 1000.0, 0.0, 1e-10, 1};
}

void dva_td_run_free(dva_td_run *r)
{
    if (!r)
        return;
    free(r->q0);
    free(r->q);
    r->q0 = r->q = NULL;
}

/* One system over the run's grid by the chosen method. */
static dva_status run_system(const dva_td_linear *s, const dva_td_options *o,
                             double dt, int n_t, double *q, dva_ctx *ctx)
{
    if (o->method != DVA_TD_EXACT)
        return dva_timedomain_integrate(s, o->method, o->tol, dt, n_t, q, NULL,
                                        s->n, ctx);
    dva_timedomain *td = dva_timedomain_create(s->n, ctx);
    if (!td)
        return ctx->status;
    dva_status st = dva_timedomain_set(td, s, ctx);
    if (!st)
        dva_timedomain_sample(td, 0.0, dt, n_t, q, NULL, s->n);
    dva_timedomain_destroy(td);
    return st;
}

/* Line m's steady response c (n entries) to its band's force, and its
 * share of the initial state: q0 -= Re c, v0 -= Re(j w c). -1 when the
 * system is singular at the line. */
static int line_response(const dva_td_linear *s, const dva_synth_lines *l,
                         int m, double complex *c, double *q0, double *v0)
{
    double complex A[DVA_MAX_DOF * DVA_MAX_DOF];
    int n = s->n, k = l->group[m];
    double w = l->w[m];
    for (int i = 0; i < n * n; i++)
        A[i] = s->K[i] - w * w * s->M[i] + I * w * s->C[i];
    for (int j = 0; j < n; j++)
        c[j] = j < s->n_force ? s->exc->force[k][j] * l->a[m] : 0.0;
    if (dva_complex_solve(A, c, n, NULL))
        return -1;
    for (int j = 0; j < n; j++) {
        q0[j] -= creal(c[j]);
        v0[j] += w * cimag(c[j]);
    }
    return 0;
}

/* Random tremor: the bands' lines in steady state, and the tones' closed
 * form started from the state that cancels theirs at t = 0 (rest). */
static dva_status run_random(const dva_td_linear *s, const dva_td_options *o,
                             const dva_synth_lines *l, double dt, int n_t,
                             double *q, dva_ctx *ctx)
{
    int n = s->n;
    double q0[DVA_MAX_DOF] = {0}, v0[DVA_MAX_DOF] = {0};
    dva_excitation *tones = malloc(sizeof *tones);
    double complex *c = malloc(sizeof *c * (size_t)l->n * n);
    double *qb = malloc(sizeof *qb * (size_t)n_t * n);
    dva_status st = tones && c && qb ? DVA_OK
                                     : dva_fail(ctx, DVA_ENOMEM, "out of memory");
    for (int m = 0; !st && m < l->n; m++) {
        double complex *cm = c + (size_t)m * n;
        if (s->exc->shape[l->group[m]] == DVA_SHAPE_TONE)
            memset(cm, 0, sizeof *cm * n);
        else if (line_response(s, l, m, cm, q0, v0))
            st = dva_fail(ctx, DVA_ECOMPUTE, "simulate: the system is singular "
                          "at %g rad/s", l->w[m]);
    }
    if (!st) {
        *tones = *s->exc;
        tones->random = 0;
        for (int k = 0; k < tones->n_freq; k++)
            if (tones->shape[k] != DVA_SHAPE_TONE)
                memset(tones->force[k], 0, sizeof tones->force[k]);
        dva_td_linear t = *s;
        t.exc = tones;
        t.q0 = q0;
        t.v0 = v0;
        st = run_system(&t, o, dt, n_t, q, ctx);
    }
    if (!st) {
        dva_synth_sample(l->n, l->w, c, n, 0.0, dt, n_t, qb, NULL, n);
        for (long i = 0; i < (long)n_t * n; i++)
            q[i] += qb[i];
    }
    free(qb);
    free(c);
    free(tones);
    return st;
}

static dva_status check_options(const dva_td_options *o, dva_ctx *ctx)
{
    if (!(o->duration_s > 0) || !(o->rate_hz > 0) || !(o->ramp_s >= 0)
        || !isfinite(o->duration_s * o->rate_hz) || o->duration_s * o->rate_hz > 1e8)
        return dva_fail(ctx, DVA_EINPUT, "simulate: expected duration > 0 s, "
                        "rate > 0 Hz (at most 1e8 samples) and ramp >= 0 s, "
                        "found %g s, %g Hz, %g s", o->duration_s, o->rate_hz,
                        o->ramp_s);
    if (o->method != DVA_TD_EXACT && !(o->tol > 0))
        return dva_fail(ctx, DVA_EINPUT, "simulate: expected a tolerance > 0 "
                        "for %s, found %g", dva_td_method_name(o->method), o->tol);
    if (o->method == DVA_TD_RK4 && !(o->tol >= 1e-7 && o->tol <= 1.0 / o->rate_hz))
        return dva_fail(ctx, DVA_EINPUT, "simulate: expected an rk4 step between "
                        "1e-7 s and the sample interval %g s, found %g",
                        1.0 / o->rate_hz, o->tol);
    return DVA_OK;
}

dva_status dva_timedomain_simulate(const dva_system *sys,
                                   const dva_td_options *o, dva_td_run *out,
                                   dva_ctx *ctx)
{
    double M[DVA_MAX_DOF * DVA_MAX_DOF], K[DVA_MAX_DOF * DVA_MAX_DOF],
        C[DVA_MAX_DOF * DVA_MAX_DOF];
    memset(out, 0, sizeof *out);
    dva_status st = check_options(o, ctx);
    dva_synth_lines l = {0};
    int random = sys->exc.random;
    if (!st && random && (o->method != DVA_TD_EXACT || o->ramp_s > 0))
        st = dva_fail(ctx, DVA_EINPUT, "simulate: random tremor is simulated by "
                      "the exact method without a ramp (a realisation of "
                      "thousands of harmonics), found %s%s",
                      dva_td_method_name(o->method),
                      o->ramp_s > 0 ? " with a ramp" : "");
    if (!st && random)
        st = dva_synth_lines_make(&sys->exc, DVA_SYNTH_LINES_PER_BAND, o->seed,
                                  &l, ctx);
    if (st)
        return st;
    int n = sys->arm.n_segments, nd = n + sys->n_abs;
    out->n_arm = n;
    out->n_dof = nd;
    out->dt = 1.0 / o->rate_hz;
    out->n_t = (int)floor(o->duration_s * o->rate_hz + 1e-9) + 1;
    out->q0 = malloc(sizeof(double) * out->n_t * n);
    out->q = malloc(sizeof(double) * out->n_t * nd);
    if (!out->q0 || !out->q) {
        dva_td_run_free(out);
        dva_synth_lines_free(&l);
        return dva_fail(ctx, DVA_ENOMEM, "out of memory");
    }
    dva_model_arm_matrices(&sys->arm, M, K, C, n);
    dva_td_linear arm = {n, M, K, C, &sys->exc, n, o->ramp_s, NULL, NULL};
    st = random ? run_random(&arm, o, &l, out->dt, out->n_t, out->q0, ctx)
                : run_system(&arm, o, out->dt, out->n_t, out->q0, ctx);
    if (!st)
        st = dva_gravity_assemble(&sys->arm, &sys->device, sys->pend,
                                  sys->n_abs, NULL, NULL, M, K, C, ctx);
    dva_td_linear ctl = {nd, M, K, C, &sys->exc, n, o->ramp_s, NULL, NULL};
    if (!st)
        st = random ? run_random(&ctl, o, &l, out->dt, out->n_t, out->q, ctx)
                    : run_system(&ctl, o, out->dt, out->n_t, out->q, ctx);
    if (st)
        dva_td_run_free(out);
    dva_synth_lines_free(&l);
    return st;
}

/* ---- summaries ---------------------------------------------------------- */

/* The vertex of the parabola through (-1, a), (0, b), (1, c): its height. */
static double vertex(double a, double b, double c)
{
    double den = a - 2 * b + c;
    if (!(den < 0))
        return b;
    double p = 0.5 * (a - c) / den;
    return b - 0.25 * (a - c) * p;
}

static double vertex_offset(double a, double b, double c)
{
    double den = a - 2 * b + c;
    return den < 0 ? 0.5 * (a - c) / den : 0.0;
}

/* |q| of DOF j at sample i. */
static double mag(const double *q, int ld, int j, int i)
{
    return fabs(q[i * ld + j]);
}

/* Figures of DOF j (column of q, leading dimension ld) over samples
 * [i0, i1] and over the whole run. */
static void dof_summary(const double *q, int ld, int j, int n_t, double dt,
                        int i0, int i1, double steady, dva_td_dof_summary *s)
{
    s->peak = 0.0;
    s->lpk_min = INFINITY;
    s->lpk_max = -INFINITY;
    s->transient_peak = mag(q, ld, j, n_t - 1);
    s->transient_time = (n_t - 1) * dt;
    double sq = 0.0;
    /* every local peak refined: two swings may differ by less than the
     * samples miss */
    for (int i = 1; i + 1 < n_t; i++) {
        double a = mag(q, ld, j, i - 1), b = mag(q, ld, j, i),
               c = mag(q, ld, j, i + 1);
        if (b >= a && b > c && vertex(a, b, c) > s->transient_peak) {
            s->transient_peak = vertex(a, b, c);
            s->transient_time = (i + vertex_offset(a, b, c)) * dt;
        }
    }
    for (int i = i0; i <= i1; i++) {
        double b = mag(q, ld, j, i);
        sq += b * b;
        s->peak = fmax(s->peak, b);
        if (i == i0 || i == i1)
            continue;
        double a = mag(q, ld, j, i - 1), c = mag(q, ld, j, i + 1);
        if (b >= a && b > c) {
            double v = vertex(a, b, c);
            s->peak = fmax(s->peak, v);
            s->lpk_min = fmin(s->lpk_min, v);
            s->lpk_max = fmax(s->lpk_max, v);
        }
    }
    if (!isfinite(s->lpk_min))
        s->lpk_min = s->lpk_max = NAN;
    s->rms = sqrt(sq / (i1 - i0 + 1));
    s->steady_peak = steady;
    s->transient_ratio = steady > 0 ? s->transient_peak / steady : NAN;
}

dva_status dva_timedomain_summarise(const dva_td_run *run,
                                    const dva_response *ss, double t0,
                                    double t1, dva_td_summary *out,
                                    dva_ctx *ctx)
{
    double end = (run->n_t - 1) * run->dt;
    if (t1 < 0 || t1 > end)
        t1 = end;
    if (t0 < 0)
        t0 = 0;
    int i0 = (int)ceil(t0 / run->dt - 1e-9), i1 = (int)floor(t1 / run->dt + 1e-9);
    if (i1 - i0 < 2)
        return dva_fail(ctx, DVA_EINPUT, "simulate: the window %g:%g s holds "
                        "fewer than 3 samples of the %g s run", t0, t1, end);
    memset(out, 0, sizeof *out);
    out->n_arm = run->n_arm;
    out->n_dof = run->n_dof;
    out->t0 = i0 * run->dt;
    out->t1 = i1 * run->dt;
    for (int j = 0; j < run->n_arm; j++)
        dof_summary(run->q0, run->n_arm, j, run->n_t, run->dt, i0, i1,
                    ss->peak0[j], &out->arm[j]);
    for (int j = 0; j < run->n_dof; j++)
        dof_summary(run->q, run->n_dof, j, run->n_t, run->dt, i0, i1,
                    ss->peak[j], &out->ctl[j]);
    for (int j = 0; j < run->n_arm; j++)
        out->reduction[j] = out->arm[j].peak > 0
            ? 100.0 * (1.0 - out->ctl[j].peak / out->arm[j].peak) : 0.0;
    return DVA_OK;
}
