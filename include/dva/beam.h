/* The absorber beam as built: a finite-element cantilever with its own mass
 * carrying a rigid block, its modes, its reduction to the arm model's
 * pendulum, and the large-deflection elastica.
 *
 * Physics layer: plain numbers in, plain numbers out; absorber.c fills the
 * spec from a problem's absorber. All work happens in a workspace made once
 * (dva_beam_alloc), so that an optimiser can call dva_beam_modes and
 * dva_beam_elastica_swing repeatedly without touching the allocator.
 *
 * Geometry (SI): the beam runs from the clamp (x = 0) to x = length; the
 * block's centre is at x = mass_position and it is bonded to the beam over
 * [mass_position - block_length/2, mass_position + block_length/2]. The
 * beam is flexible from the clamp to the block's near face, beam and block
 * move as one rigid body over the block's length, and any beam beyond the
 * block is a flexible overhang (a block running past the free end
 * overhangs it instead: all of it is rigid, the beam under it shorter). */
#ifndef DVA_BEAM_H
#define DVA_BEAM_H

#include "dva/context.h"
#include "dva/model.h"

/* Hermite elements on the flexible part from the clamp to the block, and on
 * an overhang beyond it (when there is one). 8 + 2 converge the first two
 * frequencies of the bundled absorbers to better than 1e-6 (tests/test_beam.c
 * measures it against 64 + 2; a bare beam, its mass all along, needs 16 for
 * 1e-6 in mode 1). */
#define DVA_BEAM_ELEMENTS 8
#define DVA_BEAM_OVERHANG_ELEMENTS 2
#define DVA_BEAM_MAX_ELEMENTS 64
#define DVA_BEAM_MAX_NODES (2 * DVA_BEAM_MAX_ELEMENTS + 2)

typedef struct {
    double E;          /* beam's Young's modulus, Pa */
    double density;    /* beam's density, kg/m^3 */
    double length, width, thickness; /* beam, m (thickness in bending) */
    double block_mass;     /* kg */
    double block_length;   /* bonded length along the beam, m (0: a point) */
    double block_inertia;  /* about its centroid, bending plane, kg m^2 */
    double block_offset;   /* centroid off the beam's axis, m (0: centred) */
    double mass_position;  /* clamp to the block's centre, m */
} dva_beam_spec;

/* Rotary inertia of a rectangular block about its centroid for bending in
 * the plane of its length l and height h: m (l^2 + h^2) / 12. */
double dva_beam_block_inertia(double mass, double length, double height);

/* Modes of the absorber on a fixed base, and what the host sees of mode 1.
 * Shapes are sampled at the mesh nodes (clamp first; the block's two faces
 * both appear), scaled to unit modal mass, positive block displacement. */
typedef struct {
    double freq_hz[2];
    int n_nodes;
    double x[DVA_BEAM_MAX_NODES];           /* node positions, m */
    double w[2][DVA_BEAM_MAX_NODES];        /* transverse displacement */
    double slope[2][DVA_BEAM_MAX_NODES];    /* rotation, rad */
    /* rigid-body mass of the whole absorber about the clamp */
    double mass_total;     /* kg */
    double first_moment;   /* kg m */
    double inertia_clamp;  /* kg m^2 */
    /* mode 1 (unit modal mass): participation in base translation and in
     * base rotation about the clamp, int phi dm and int (x phi + z^2 phi') dm */
    double part_translation, part_rotation;
} dva_beam_modes;

typedef struct dva_beam_workspace dva_beam_workspace;

/* A workspace for `elements` elements on the flexible part (1 to
 * DVA_BEAM_MAX_ELEMENTS) and `overhang` on an overhang (1 to
 * DVA_BEAM_MAX_ELEMENTS). NULL when out of memory or the counts are out of
 * range. */
dva_beam_workspace *dva_beam_alloc(int elements, int overhang);
/* Accepts NULL. */
void dva_beam_free(dva_beam_workspace *ws);

/* First two natural frequencies and mode shapes of the beam and block on a
 * fixed base (Euler-Bernoulli beam, Hermite cubic elements with consistent
 * mass, the block a rigid body condensed onto the node at its near face).
 * K and M are banded (half-bandwidth 3 in node order): inverse iteration
 * on a banded LDL^T of K, Rayleigh-quotient iteration for the two lowest
 * eigenpairs and a Sturm count that proves them the lowest (about 2-3 us
 * for 8 + 2 elements; should a check fail, dva_beam_solve_dense's route). DVA_EINPUT when the
 * spec is not physical (the block's near face not strictly between the
 * clamp and the free end); DVA_ECOMPUTE when both routes fail. No heap
 * allocation. */
dva_status dva_beam_solve(dva_beam_workspace *ws, const dva_beam_spec *spec,
                          dva_beam_modes *out, dva_ctx *ctx);

/* The same by GSL's gensymmv on the dense free-DOF matrices (about 20 us):
 * the reference dva_beam_solve is tested against. */
dva_status dva_beam_solve_dense(dva_beam_workspace *ws,
                                const dva_beam_spec *spec,
                                dva_beam_modes *out, dva_ctx *ctx);

/* The pendulum of the arm model equivalent to mode 1 (mass, arm, inertia,
 * stiffness; segment, position and damping untouched). With phi(x) the
 * first mode at unit modal mass, L_u = int phi dm and L_r its rotation
 * participation, the pendulum angle is the mode's coordinate scaled so that
 * its rotation participation equals its modal mass:
 *   J_O = L_r^2, m = total mass, m a = L_u L_r, J = J_O - m a^2,
 *   k = omega_1^2 J_O.
 * So the pendulum's own frequency is the FE first frequency, its coupling to
 * the host's rotation (J_O) and translation (m a) are mode 1's, and the host
 * carries the whole absorber mass. What one mode cannot hold: the rest of
 * the absorber's first moment and inertia (higher modes, which the arm sees
 * as moving with the host), and an offset block's coupling to translation
 * along the beam. J >= 0 by Cauchy-Schwarz. Cannot fail. */
void dva_beam_pendulum(const dva_beam_modes *modes, dva_pendulum *out);

/* ---- Large deflection ------------------------------------------------- */

/* The planar elastica (inextensible Euler-Bernoulli, exact curvature) of a
 * cantilever of flexible length L carrying a rigid extension of length e
 * along its end tangent, under a dead load P at the extension's end,
 * perpendicular to the unloaded beam. Lengths and moments are given over
 * L and EI/L: load = P L^2 / EI. */
typedef struct {
    double load;         /* P L^2 / EI */
    double tip_x, tip_y; /* load point along and across the unloaded axis, / L */
    double tip_rotation; /* end of the flexible part (and the extension), rad */
    double root_moment;  /* M_root L / EI */
} dva_elastica;

/* Elastica and linear theory at one design swing, and how far apart. */
typedef struct {
    dva_elastica exact;  /* the load that gives the swing */
    dva_elastica linear; /* linear theory at its own load for the swing */
    double load_ratio;   /* exact.load / linear.load */
    double moment_error_pct;   /* 100 (M_exact / M_linear - 1) */
    double rotation_error_pct; /* 100 (theta_exact / theta_linear - 1) */
    double linearity_error_pct; /* the larger in magnitude of the two */
} dva_elastica_swing;

/* The elastica under load P L^2 / EI = load (>= 0) with extension ratio
 * ext = e / L (>= 0): shooting from the free end on its rotation (GSL's
 * Brent over [0, pi/2]) with GSL's rk8pd driver, to about 1e-10.
 * DVA_EINPUT for a negative or non-finite argument; DVA_ECOMPUTE when GSL
 * fails. No heap allocation. */
dva_status dva_beam_elastica(dva_beam_workspace *ws, double load, double ext,
                             dva_elastica *out, dva_ctx *ctx);

/* The design swing phi (rad) maps to the load as in the linear pendulum
 * model: the load point moves by (L + e) phi across the unloaded axis (the
 * linear model's x = a theta, eq. 36). The exact load is the one whose
 * elastica moves it that far. The linear load is (L + e) phi / (L^3 (1/3 +
 * ext + ext^2)) EI. Up to DVA_ELASTICA_PHI_MAX, at any extension ratio,
 * the answer is a function of (phi^2, ext) tabulated once from
 * dva_beam_elastica_swing_ode (two Chebyshev series, in ext up to
 * DVA_ELASTICA_EXT_MAX and in 1 / ext beyond, src/elastica_table.h, to
 * about 1e-11 in the ratios to linear theory; under a microsecond);
 * beyond that swing, that route. DVA_EINPUT when phi <= 0 or phi >= 1 rad, where no
 * dead load reaches that deflection (the beam would have to be longer than
 * it is); DVA_ECOMPUTE when GSL fails (so near 1 rad, above 55 deg, the
 * load exceeds 70 times linear and the search gives up). */
dva_status dva_beam_elastica_swing(dva_beam_workspace *ws, double phi,
                                   double ext, dva_elastica_swing *out,
                                   dva_ctx *ctx);

/* dva_beam_elastica_swing for the bend alone: the tip's rotation, the
 * root moment and their errors (and tip_y, the swing's own); the exact
 * load, tip_x and load_ratio are NaN on the table's route. Half the
 * table's sums: the optimiser's linearity and envelope need no more. */
dva_status dva_beam_elastica_swing_bend(dva_beam_workspace *ws, double phi,
                                        double ext, dva_elastica_swing *out,
                                        dva_ctx *ctx);

/* The same solved afresh, the reference the table is built from and
 * tested against: Newton on (root curvature, load) over the variational
 * equations from the linear solution (about 30-100 us up to 47 deg), else
 * Brent over the load around dva_beam_elastica (milliseconds). */
dva_status dva_beam_elastica_swing_ode(dva_beam_workspace *ws, double phi,
                                       double ext, dva_elastica_swing *out,
                                       dva_ctx *ctx);

/* The table's domain: swings up to 0.8 rad (45.8 deg; the linearity error
 * reaches 5 % near 18 deg); its two series meet at the extension ratio 1
 * (a block longer than twice the beam's flexible length, common on short
 * beams, takes the second). */
#define DVA_ELASTICA_PHI_MAX 0.8
#define DVA_ELASTICA_EXT_MAX 1.0
#define DVA_ELASTICA_NPHI 24
#define DVA_ELASTICA_NEXT 24

/* For gradients by central differences through the table: with set, the
 * next table swing on ws is evaluated with the table's partial derivatives
 * (the Chebyshev series differentiated term by term) and becomes anchor
 * slot's centre; without, table swings within 1e-4 of that centre (in the
 * table's coordinates) take its first-order expansion, whose central
 * differences are the table's exact slope there, at no table cost. Any
 * other swing is evaluated in full. slot < 0 (or >= DVA_ELASTICA_ANCHORS)
 * ends it and forgets every anchor. */
#define DVA_ELASTICA_ANCHORS 8
void dva_beam_elastica_anchor(dva_beam_workspace *ws, int slot, int set);

/* The slopes of the linearity error (percent) of the table's swing at
 * (phi, ext) in phi and in ext, from anchor slot's partial derivatives
 * (the Chebyshev series differentiated term by term), when that anchor is
 * at exactly this swing and holds the bend; DVA_EINPUT otherwise (no
 * anchor there, or beyond the table). The slope of whichever error the
 * swing reports, the larger (a kink where they cross). */
dva_status dva_beam_elastica_error_slopes(const dva_beam_workspace *ws,
                                          int slot, double phi, double ext,
                                          double *d_phi, double *d_ext);

/* Linear theory of the same cantilever at load P L^2 / EI (closed form).
 * Cannot fail. */
void dva_beam_elastica_linear(double load, double ext, dva_elastica *out);

#endif
