#include "dva/model.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>

/* Rigid body: segment seg turns at qdot_0 + ... + qdot_seg. */
static void rate_absolute(int seg, int n, double *w)
{
    for (int k = 0; k < n; k++)
        w[k] = k <= seg ? 1.0 : 0.0;
}

/* Eq. (12): I1 th1', I2 (th1' + th2'), but I4 th4' alone for the palm. */
static void rate_gebai2016(int seg, int n, double *w)
{
    rate_absolute(seg, n, w);
    if (seg == 2)
        w[0] = w[1] = 0.0;
}

static dva_status check_gebai2016(const dva_arm *arm, const dva_device *dev,
                                  const dva_pendulum *pend, int n_abs,
                                  dva_ctx *ctx)
{
    if (arm->n_segments != 3)
        return dva_fail(ctx, DVA_EINPUT,
                        "expected the paper's three segments for formulation "
                        "\"gebai2016\", found %d (use \"rigid-body\")",
                        arm->n_segments);
    if (dev && dev->present && dev->segment != 1)
        return dva_fail(ctx, DVA_EINPUT,
                        "expected the second segment (\"%s\") for formulation "
                        "\"gebai2016\", found \"%s\"",
                        arm->seg[1].name, arm->seg[dev->segment].name);
    for (int i = 0; i < n_abs; i++) {
        if (pend[i].segment != 1)
            return dva_fail(ctx, DVA_EINPUT,
                            "expected the second segment (\"%s\") for "
                            "formulation \"gebai2016\", found \"%s\"",
                            arm->seg[1].name, arm->seg[pend[i].segment].name);
        if (pend[i].inertia != 0.0)
            return dva_fail(ctx, DVA_EINPUT,
                            "expected no absorber rotary inertia with "
                            "formulation \"gebai2016\" (eq. 12), found %g "
                            "kg m^2", pend[i].inertia);
    }
    return DVA_OK;
}

const dva_formulation dva_formulation_rigid_body = {
    "rigid-body", rate_absolute, NULL};
const dva_formulation dva_formulation_gebai2016 = {
    "gebai2016", rate_gebai2016, check_gebai2016};

static const dva_formulation *const formulations[] = {
    &dva_formulation_gebai2016, &dva_formulation_rigid_body};

const dva_formulation *dva_formulation_find(const char *name)
{
    for (size_t i = 0; i < sizeof formulations / sizeof *formulations; i++)
        if (strcmp(formulations[i]->name, name) == 0)
            return formulations[i];
    return NULL;
}

const char *dva_formulation_names(void)
{
    return "\"gebai2016\" or \"rigid-body\"";
}

void dva_model_default_posture(int n, double *posture)
{
    for (int i = 0; i < n; i++)
        posture[i] = i == 1 ? M_PI / 2 : 0.0;
}

/* The posture's cumulative angles phi_j = sum_{i<=j} posture_i and their
 * sines and cosines, the last posture's kept per thread: an evaluation and
 * its gradient assemble every pendulum at one posture dozens of times, and
 * these sincos were 1.3-1.8 % of a one-thread Pareto front (perf). */
typedef struct {
    int n;
    double posture[DVA_MAX_SEGMENTS], phi[DVA_MAX_SEGMENTS],
        sin[DVA_MAX_SEGMENTS], cos[DVA_MAX_SEGMENTS];
} posture_trig;

static const posture_trig *trig_of(const dva_arm *arm)
{
    static _Thread_local posture_trig t;
    int n = arm->n_segments;
    if (t.n == n && memcmp(t.posture, arm->posture, sizeof(double) * n) == 0)
        return &t;
    double acc = 0.0;
    for (int j = 0; j < n; j++) {
        t.posture[j] = arm->posture[j];
        t.phi[j] = acc += arm->posture[j];
        t.sin[j] = sin(t.phi[j]);
        t.cos[j] = cos(t.phi[j]);
    }
    t.n = n;
    return &t;
}

void dva_model_point_jacobian(const dva_arm *arm, int seg, double s,
                              double *jx, double *jy)
{
    int n = arm->n_segments;
    const posture_trig *t = trig_of(arm);
    /* r = sum_{j<seg} l_j e(phi_j) + s e(phi_seg); dphi_j/dq_k = [k <= j],
     * so dr/dq_k = sum_{j=k}^{seg} len_j e'(phi_j), e' = (-sin, cos). */
    double sx = 0.0, sy = 0.0;
    for (int k = n - 1; k >= 0; k--) {
        if (k <= seg) {
            double len = k == seg ? s : arm->seg[k].length;
            sx -= len * t->sin[k];
            sy += len * t->cos[k];
        }
        jx[k] = k <= seg ? sx : 0.0;
        jy[k] = k <= seg ? sy : 0.0;
    }
}

/* M += m (jx jx^T + jy jy^T) over the first n coordinates. */
static void add_outer(double *M, int ld, int n, double m, const double *jx,
                      const double *jy)
{
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            M[r * ld + c] += m * (jx[r] * jx[c] + jy[r] * jy[c]);
}

void dva_model_add_point_mass(const dva_arm *arm, int seg, double s, double m,
                              double *M, int ld)
{
    double jx[DVA_MAX_SEGMENTS], jy[DVA_MAX_SEGMENTS];
    dva_model_point_jacobian(arm, seg, s, jx, jy);
    add_outer(M, ld, arm->n_segments, m, jx, jy);
}

void dva_model_arm_matrices(const dva_arm *arm, double *M, double *K,
                            double *C, int ld)
{
    int n = arm->n_segments;
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++)
            M[r * ld + c] = K[r * ld + c] = C[r * ld + c] = 0.0;
    double w[DVA_MAX_SEGMENTS], zero[DVA_MAX_SEGMENTS] = {0};
    for (int i = 0; i < n; i++) {
        const dva_segment *sg = &arm->seg[i];
        dva_model_add_point_mass(arm, i, sg->com, sg->mass, M, ld);
        arm->form->segment_rate(i, n, w);
        add_outer(M, ld, n, sg->inertia, w, zero);
        dva_model_add_gravity_point(arm, i, sg->com, sg->mass, K, ld);
    }
    /* eq. (13), (14), (17), (18): K += k s s^T with s the spanned joints */
    for (int m = 0; m < arm->n_muscles; m++) {
        const dva_muscle *mu = &arm->mus[m];
        for (int r = mu->first; r < mu->first + mu->count; r++)
            for (int c = mu->first; c < mu->first + mu->count; c++) {
                K[r * ld + c] += mu->stiffness;
                C[r * ld + c] += mu->damping;
            }
    }
}

/* The gravity stiffness of one link: m g len cos(Phi - direction) on every
 * pair of the coordinates that turn it (0..last, and dof when >= 0), the
 * second derivative of -m g len cos(Phi - direction) since dPhi/dq = 1
 * for each of them. */
static void gravity_link(const dva_arm *arm, double m, double len, double Phi,
                         int last, int dof, double *K, int ld)
{
    const dva_gravity *g = &arm->gravity;
    double w = m * g->g * len * cos(dva_gravity_theta0(g, Phi));
    for (int r = 0; r <= (dof >= 0 ? dof : last); r++)
        for (int c = 0; c <= (dof >= 0 ? dof : last); c++)
            if ((r <= last || r == dof) && (c <= last || c == dof))
                K[r * ld + c] += w;
}

double dva_model_segment_angle(const dva_arm *arm, int seg)
{
    double phi = 0.0;
    for (int j = 0; j <= seg; j++)
        phi += arm->posture[j];
    return phi;
}

void dva_model_add_gravity_point(const dva_arm *arm, int seg, double s,
                                 double m, double *K, int ld)
{
    if (!dva_gravity_acts(&arm->gravity))
        return;
    for (int j = 0; j <= seg; j++)
        gravity_link(arm, m, j == seg ? s : arm->seg[j].length,
                     dva_model_segment_angle(arm, j), j, -1, K, ld);
}

void dva_model_add_device(const dva_arm *arm, const dva_device *dev, double *M,
                          double *K, int ld)
{
    dva_model_add_point_mass(arm, dev->segment, dev->position, dev->mass, M,
                             ld);
    dva_model_add_gravity_point(arm, dev->segment, dev->position, dev->mass,
                                K, ld);
}

void dva_model_add_pendulum_at(const dva_arm *arm, const dva_pendulum *p,
                               double rest, int dof, double *M, double *K,
                               double *C, int ld)
{
    int n = arm->n_segments;
    double jx[DVA_MAX_DOF], jy[DVA_MAX_DOF], w[DVA_MAX_DOF];
    /* the host's angle phi_seg from the posture memo (the sum that
     * dva_model_segment_angle forms); at rest 0 its sine and cosine too */
    const posture_trig *t = trig_of(arm);
    double psi = t->phi[p->segment] + rest;
    double spsi = rest == 0 ? t->sin[p->segment] : sin(psi),
           cpsi = rest == 0 ? t->cos[p->segment] : cos(psi);
    if (rest == 0) {
        /* The mass sits at position + arm along the host at rest: its arm
         * Jacobian is the host point's, its own one is arm * e'(phi_host). */
        dva_model_point_jacobian(arm, p->segment, p->position + p->arm, jx, jy);
    } else {
        /* clamp point, plus the arm turned by rest: arm * e'(phi + rest) */
        dva_model_point_jacobian(arm, p->segment, p->position, jx, jy);
        for (int k = 0; k <= p->segment; k++) {
            jx[k] -= p->arm * spsi;
            jy[k] += p->arm * cpsi;
        }
    }
    for (int k = n; k <= dof; k++)
        jx[k] = jy[k] = w[k] = 0.0;
    jx[dof] = -p->arm * spsi;
    jy[dof] = p->arm * cpsi;
    rate_absolute(p->segment, n, w);
    w[dof] = 1.0;
    /* only rows/columns 0..n-1 and dof are non-zero */
    for (int a = 0; a <= dof; a++) {
        if (a >= n && a != dof)
            continue;
        for (int b = 0; b <= dof; b++) {
            if (b >= n && b != dof)
                continue;
            M[a * ld + b] += p->mass * (jx[a] * jx[b] + jy[a] * jy[b])
                           + p->inertia * w[a] * w[b];
        }
    }
    K[dof * ld + dof] += p->stiffness;
    C[dof * ld + dof] += p->damping;
    if (dva_gravity_acts(&arm->gravity)) {
        /* the clamp rides the chain; the arm turns with the host and dof */
        dva_model_add_gravity_point(arm, p->segment, p->position, p->mass, K,
                                    ld);
        gravity_link(arm, p->mass, p->arm, psi, p->segment, dof, K, ld);
    }
}

void dva_model_add_pendulum(const dva_arm *arm, const dva_pendulum *p, int dof,
                            double *M, double *K, double *C, int ld)
{
    dva_model_add_pendulum_at(arm, p, 0.0, dof, M, K, C, ld);
}

dva_status dva_model_check(const dva_arm *arm, const dva_device *dev,
                           const dva_pendulum *pend, int n_abs, dva_ctx *ctx)
{
    int n = arm->n_segments;
    if (n < 1 || n > DVA_MAX_SEGMENTS)
        return dva_fail(ctx, DVA_EINPUT, "an arm needs 1 to %d segments, found %d",
                        DVA_MAX_SEGMENTS, n);
    if (n_abs < 0 || n_abs > DVA_MAX_ABSORBERS)
        return dva_fail(ctx, DVA_EINPUT, "at most %d absorbers, found %d",
                        DVA_MAX_ABSORBERS, n_abs);
    for (int i = 0; i < n_abs; i++) {
        const dva_pendulum *p = &pend[i];
        if (p->segment < 0 || p->segment >= n)
            return dva_fail(ctx, DVA_EINPUT, "absorber %d: no segment %d",
                            i + 1, p->segment);
        if (!(p->mass > 0 && p->arm > 0 && p->stiffness > 0 &&
              p->damping >= 0 && p->inertia >= 0))
            return dva_fail(ctx, DVA_EINPUT,
                            "absorber %d: mass, arm and stiffness must be > 0, "
                            "damping and inertia >= 0", i + 1);
    }
    if (dev && dev->present && (dev->segment < 0 || dev->segment >= n))
        return dva_fail(ctx, DVA_EINPUT, "device: no segment %d", dev->segment);
    return arm->form->check ? arm->form->check(arm, dev, pend, n_abs, ctx)
                            : DVA_OK;
}

void dva_model_assemble_at(const dva_arm *arm, const dva_device *dev,
                           const dva_pendulum *pend, const double *rest,
                           int n_abs, double *M, double *K, double *C)
{
    int n = arm->n_segments, ld = n + n_abs;
    for (int i = 0; i < ld * ld; i++)
        M[i] = K[i] = C[i] = 0.0;
    dva_model_arm_matrices(arm, M, K, C, ld);
    if (n_abs > 0 && dev && dev->present)
        dva_model_add_device(arm, dev, M, K, ld);
    for (int i = 0; i < n_abs; i++)
        dva_model_add_pendulum_at(arm, &pend[i], rest ? rest[i] : 0.0, n + i,
                                  M, K, C, ld);
}

void dva_model_assemble(const dva_arm *arm, const dva_device *dev,
                        const dva_pendulum *pend, int n_abs,
                        double *M, double *K, double *C)
{
    dva_model_assemble_at(arm, dev, pend, NULL, n_abs, M, K, C);
}

dva_status dva_model_natural_frequencies(const double *M, const double *K,
                                         int n, double *freq_hz, double *modes,
                                         dva_ctx *ctx)
{
    dva_status st = DVA_OK;
    gsl_matrix *A = gsl_matrix_alloc(n, n), *B = gsl_matrix_alloc(n, n);
    gsl_matrix *V = gsl_matrix_alloc(n, n);
    gsl_vector *eval = gsl_vector_alloc(n);
    gsl_eigen_gensymmv_workspace *w = gsl_eigen_gensymmv_alloc(n);
    if (!A || !B || !V || !eval || !w) {
        st = dva_fail(ctx, DVA_ENOMEM, "out of memory in eigen-analysis");
        goto done;
    }
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) {
            gsl_matrix_set(A, r, c, K[r * n + c]);
            gsl_matrix_set(B, r, c, M[r * n + c]);
        }
    int gs = gsl_eigen_gensymmv(A, B, eval, V, w);
    if (gs == GSL_SUCCESS)
        gs = gsl_eigen_gensymmv_sort(eval, V, GSL_EIGEN_SORT_VAL_ASC);
    if (gs != GSL_SUCCESS) {
        st = dva_fail(ctx, DVA_ECOMPUTE,
                      "eigen-analysis failed (%s): is the mass matrix positive "
                      "definite?", gsl_strerror(gs));
        goto done;
    }
    for (int j = 0; j < n; j++) {
        double lam = gsl_vector_get(eval, j), vmv = 0.0;
        freq_hz[j] = lam > 0 ? sqrt(lam) / (2 * M_PI) : 0.0;
        /* GSL returns unit vectors; scale to v^T M v = 1 */
        for (int r = 0; modes && r < n; r++)
            for (int c = 0; c < n; c++)
                vmv += gsl_matrix_get(V, r, j) * M[r * n + c]
                     * gsl_matrix_get(V, c, j);
        /* and sign it so that its largest component is positive */
        double big = 0.0;
        for (int r = 0; modes && r < n; r++)
            if (fabs(gsl_matrix_get(V, r, j)) > fabs(big))
                big = gsl_matrix_get(V, r, j);
        for (int r = 0; modes && r < n; r++)
            modes[r * n + j] = gsl_matrix_get(V, r, j) / sqrt(vmv)
                             * (big < 0 ? -1.0 : 1.0);
    }
done:
    gsl_eigen_gensymmv_free(w);
    gsl_vector_free(eval);
    gsl_matrix_free(V);
    gsl_matrix_free(B);
    gsl_matrix_free(A);
    return st;
}
