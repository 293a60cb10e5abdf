#include "dva/gravity.h"

#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "dva/model.h"

struct dva_gravity_solver {
    gsl_root_fsolver *brent;
};

dva_gravity_solver *dva_gravity_solver_alloc(void)
{
    dva_gravity_solver *s = malloc(sizeof *s);
    if (s && !(s->brent = gsl_root_fsolver_alloc(gsl_root_fsolver_brent))) {
        free(s);
        s = NULL;
    }
    return s;
}

void dva_gravity_solver_free(dva_gravity_solver *s)
{
    if (!s)
        return;
    gsl_root_fsolver_free(s->brent);
    free(s);
}

int dva_gravity_acts(const dva_gravity *g)
{
    return g->present && g->g > 0;
}

double dva_gravity_theta0(const dva_gravity *g, double phi)
{
    return phi - g->direction;
}

double dva_gravity_pendulum_theta0(const dva_arm *arm, const dva_pendulum *p)
{
    return dva_gravity_theta0(&arm->gravity,
                              dva_model_segment_angle(arm, p->segment));
}

void dva_gravity_pendulum_potential(double k, double mga, double theta0,
                                    double psi, double *V, double *dV,
                                    double *d2V)
{
    *V = 0.5 * k * psi * psi - mga * cos(theta0 + psi);
    *dV = k * psi + mga * sin(theta0 + psi);
    *d2V = k + mga * cos(theta0 + psi);
}

typedef struct {
    double k, mga, theta0;
    double s0, c0; /* sin and cos of theta0 */
} pendulum;

/* dV/dpsi = k psi + mga sin(theta0 + psi), the sine expanded: theta0 +
 * psi rounded would drop psi's low bits near theta0 = pi, where an
 * inverted pendulum's residual is a small difference, and its rounding
 * noise made false roots beside the upright. */
static double residual(double psi, void *arg)
{
    const pendulum *p = arg;
    return p->k * psi + p->mga * (p->s0 * cos(psi) + p->c0 * sin(psi));
}

/* Brent on [lo, hi], where residual changes sign. */
static int brent(gsl_root_fsolver *s, pendulum *p, double lo, double hi,
                 double *root)
{
    gsl_function F = {residual, p};
    int gs = gsl_root_fsolver_set(s, &F, lo, hi), done = 0;
    for (int iter = 0; gs == GSL_SUCCESS && !done && iter < 200; iter++) {
        gs = gsl_root_fsolver_iterate(s);
        done = gs == GSL_SUCCESS
            && gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
                                      gsl_root_fsolver_x_upper(s), 1e-14, 0)
                   == GSL_SUCCESS;
    }
    *root = gsl_root_fsolver_root(s);
    return gs == GSL_SUCCESS && !done ? GSL_EMAXITER : gs;
}

/* The static deflection on the branch that grows from psi = 0 as gravity
 * does: the residual's first root from 0 towards hanging. Between 0 and
 * that root the residual keeps f0's sign, which more gravity only
 * strengthens (its sine term has that sign there), so the root moves on
 * continuously as gravity grows. With mga < k the residual is monotone
 * and |k psi0| <= mga: one bracket [0, -sign(f0) mga/k]. An inverted
 * pendulum heavier than its spring falls over, and the residual may have
 * further roots, winding the spring past hanging: its first sign change
 * is found on a grid of BRANCH_STEPS steps from 0 to hanging, where the
 * residual is k times the angle to it, of f0's opposite sign. */
#define BRANCH_STEPS 64
static void bracket_branch(const pendulum *p, double f0, double *lo,
                           double *hi)
{
    double end = -copysign(p->mga / p->k, f0), prev = 0;
    if (p->mga >= p->k) {
        end = -copysign(fabs(remainder(p->theta0, 2 * M_PI)), f0);
        for (int j = 1; j < BRANCH_STEPS; j++) {
            double psi = end * j / BRANCH_STEPS;
            if ((residual(psi, (void *)p) > 0) != (f0 > 0)) {
                end = psi;
                break;
            }
            prev = psi;
        }
    }
    *lo = fmin(prev, end);
    *hi = fmax(prev, end);
}

dva_status dva_gravity_pendulum_equilibrium(dva_gravity_solver *s, double k,
                                            double mga, double theta0,
                                            double *psi0, double *k_lin,
                                            dva_ctx *ctx)
{
    if (!(k > 0 && isfinite(k) && mga >= 0 && isfinite(mga)
          && isfinite(theta0)))
        return dva_fail(ctx, DVA_EINPUT, "gravity: expected a stiffness > 0 "
                        "and a gravity moment >= 0, found %g N m/rad and %g "
                        "N m", k, mga);
    pendulum p = {k, mga, theta0, sin(theta0), cos(theta0)};
    double f0 = residual(0, &p), psi = 0, lo = 0, hi = 0;
    if (f0 != 0) {
        bracket_branch(&p, f0, &lo, &hi);
        int gs = brent(s->brent, &p, lo, hi, &psi);
        if (gs != GSL_SUCCESS)
            return dva_fail(ctx, DVA_ECOMPUTE, "gravity: the static "
                            "deflection was not found (%s)", gsl_strerror(gs));
    }
    double V, dV, d2V;
    dva_gravity_pendulum_potential(k, mga, theta0, psi, &V, &dV, &d2V);
    if (!(d2V > 0))
        return dva_fail(ctx, DVA_ECOMPUTE, "gravity: the absorber's static "
                        "equilibrium is unstable (its stiffness %g N m/rad "
                        "does not hold its gravity moment %g N m at %.4g deg "
                        "from hanging)", k, mga, theta0 * 180 / M_PI);
    *psi0 = psi;
    *k_lin = d2V;
    return DVA_OK;
}

dva_status dva_gravity_rest_angles(const dva_arm *arm, const dva_pendulum *pend,
                                   int n_abs, dva_gravity_solver *s,
                                   double *rest, dva_ctx *ctx)
{
    const dva_gravity *g = &arm->gravity;
    for (int i = 0; i < n_abs; i++)
        rest[i] = 0.0;
    if (!dva_gravity_acts(g) || n_abs == 0)
        return DVA_OK;
    dva_gravity_solver *own = s ? NULL : dva_gravity_solver_alloc();
    dva_status st = s || own ? DVA_OK
                             : dva_fail(ctx, DVA_ENOMEM, "out of memory");
    for (int i = 0; !st && i < n_abs; i++) {
        const dva_pendulum *p = &pend[i];
        double k_lin;
        dva_ctx local;
        dva_ctx_init(&local);
        st = dva_gravity_pendulum_equilibrium(s ? s : own, p->stiffness,
                                              p->mass * g->g * p->arm,
                                              dva_gravity_pendulum_theta0(arm, p),
                                              &rest[i], &k_lin, &local);
        if (st)
            dva_fail(ctx, st, "absorber %d: %s", i + 1, local.msg);
    }
    dva_gravity_solver_free(own);
    return st;
}

dva_status dva_gravity_assemble(const dva_arm *arm, const dva_device *dev,
                                const dva_pendulum *pend, int n_abs,
                                dva_gravity_solver *s, double *rest, double *M,
                                double *K, double *C, dva_ctx *ctx)
{
    double own[DVA_MAX_ABSORBERS];
    double *r = rest ? rest : own;
    dva_status st = dva_gravity_rest_angles(arm, pend, n_abs, s, r, ctx);
    if (!st)
        dva_model_assemble_at(arm, dev, pend, r, n_abs, M, K, C);
    return st;
}
