#include "dva/problem_keys.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dva/model.h"
#include "dva/problem.h"
#include "dva/specfatigue.h"
#include "dva/strength.h"

/* ---- choices owned by other modules' tables ---------------------------- */

/* model.c's "\"gebai2016\" or \"rigid-body\"" as a plain list. */
static void formulations(char *buf, size_t n)
{
    size_t len = 0;
    for (const char *c = dva_formulation_names(); *c && len + 1 < n; c++) {
        if (strncmp(c, " or ", 4) == 0) {
            c += 3;
            buf[len++] = ',';
            if (len + 1 < n)
                buf[len++] = ' ';
        } else if (*c != '"')
            buf[len++] = *c;
    }
    buf[len] = '\0';
}

static void surfaces(char *buf, size_t n)
{
    dva_strength_surface_names(buf, n);
}

static void stiffness_models(char *buf, size_t n)
{
    dva_strength_stiffness_names(buf, n);
}

/* The tone methods (strength.h), the spectral ones (specfatigue.h) and
 * rainflow, which the parser accepts under either excitation. */
static void fatigue_methods(char *buf, size_t n)
{
    size_t len;
    dva_strength_method_names(buf, n);
    len = strlen(buf);
    if (len + 2 < n) {
        strcat(buf, ", ");
        dva_specfatigue_method_names(buf + len + 2, n - len - 2);
    }
    len = strlen(buf);
    snprintf(buf + len, n - len, ", rainflow");
}

/* Names from a getter of index i (NULL past the end). */
static void name_list(const char *(*at)(int), char *buf, size_t n)
{
    buf[0] = '\0';
    for (int i = 0; at(i); i++) {
        size_t len = strlen(buf);
        snprintf(buf + len, n - len, "%s%s", i ? ", " : "", at(i));
    }
}

static const char *measure_at(int i)
{
    return i < 3 ? dva_measure_name((dva_measure)i) : NULL;
}

static const char *limit_at(int i)
{
    return i < 4 ? dva_limit_name((dva_limit)i) : NULL;
}

static void measures(char *buf, size_t n) { name_list(measure_at, buf, n); }
static void limits(char *buf, size_t n) { name_list(limit_at, buf, n); }
static void algorithms(char *buf, size_t n)
{
    name_list(dva_algorithm_name, buf, n);
}

/* ---- the table ----------------------------------------------------------- */

#define REQ DVA_KEY_REQUIRED
#define POS (DVA_KEY_RANGED | DVA_KEY_OPEN_LO) /* > 0 */
#define NONNEG DVA_KEY_RANGED                  /* >= 0 */
#define INF INFINITY

/* One block per group: the row naming the group in its parent, then its
 * keys, in the order the parser reads them (its messages list them so). */
static const dva_key keys[] = {
    /* the top level */
    {"", "name", DVA_KEY_STRING, "", NULL, REQ, 0, 0,
     "no '/', not starting with '.'", NULL, NULL,
     "the problem's name: the default output directory results/<name>/"},
    {"", "description", DVA_KEY_STRING, "", NULL, 0, 0, 0, "", NULL, NULL,
     "one line for the reports"},

    /* arm */
    {"", "arm", DVA_KEY_GROUP, "", NULL, REQ, 0, 0, "", NULL, NULL,
     "the arm: segments, muscles, posture"},
    {"arm", "formulation", DVA_KEY_CHOICE, "", "rigid-body", 0, 0, 0, "",
     formulations, NULL,
     "equations of motion: rigid-body (exact linearisation) or gebai2016 "
     "(Gebai 2016 eq. 12, the palm's inertia sees only the wrist rate)"},
    {"arm", "posture_deg", DVA_KEY_ARRAY, "deg",
     "90 at the second joint, 0 elsewhere", DVA_KEY_WORDS, 0, 0,
     "one finite angle per segment", NULL, NULL,
     "each segment's angle to the one before it (the first: to the "
     "vertical)"},
    {"arm", "segments", DVA_KEY_LIST, "", NULL, REQ | NONNEG, 1,
     DVA_MAX_SEGMENTS, "proximal to distal", NULL, NULL,
     "the rigid segments, each hanging from its joint"},
    {"arm", "muscles", DVA_KEY_LIST, "", NULL, REQ | NONNEG, 1,
     DVA_MAX_MUSCLES, "", NULL, NULL,
     "the muscles: a rotational spring and damper each"},

    /* arm.segments[] */
    {"arm.segments[]", "name", DVA_KEY_STRING, "", NULL, REQ, 0, 0, "unique",
     NULL, NULL, "the segment's name (device.segment, absorbers[].segment)"},
    {"arm.segments[]", "joint", DVA_KEY_STRING, "", NULL, REQ, 0, 0, "unique",
     NULL, NULL, "the name of the joint it hangs from"},
    {"arm.segments[]", "mass", DVA_KEY_REAL, "kg", NULL, REQ | POS, 0, INF, "",
     NULL, NULL, "the segment's mass"},
    {"arm.segments[]", "inertia", DVA_KEY_REAL, "kg m^2", NULL, REQ | POS, 0,
     INF, "", NULL, NULL, "moment of inertia about the centre of mass"},
    {"arm.segments[]", "length", DVA_KEY_REAL, "m", NULL, REQ | POS, 0, INF,
     "", NULL, NULL, "joint to the next joint (or the tip)"},
    {"arm.segments[]", "com", DVA_KEY_REAL, "m", NULL, REQ, 0, 0,
     "[0, length]", NULL, NULL, "joint to the centre of mass"},

    /* arm.muscles[] */
    {"arm.muscles[]", "name", DVA_KEY_STRING, "", NULL, REQ, 0, 0, "unique",
     NULL, NULL, "the muscle's name"},
    {"arm.muscles[]", "spans", DVA_KEY_ARRAY, "", NULL, REQ, 0, 0,
     "consecutive joint names, proximal to distal", NULL, NULL,
     "the joints it crosses (Gebai 2016 eq. 13: the biceps spans shoulder "
     "and elbow)"},
    {"arm.muscles[]", "stiffness", DVA_KEY_REAL, "N m/rad", NULL, REQ | POS, 0,
     INF, "", NULL, NULL, "rotational stiffness k (Table 1)"},
    {"arm.muscles[]", "damping", DVA_KEY_REAL, "N m s/rad", NULL, NONNEG, 0,
     INF, "exactly one of damping and beta", NULL, NULL, "damping c"},
    {"arm.muscles[]", "beta", DVA_KEY_REAL, "s", NULL, NONNEG, 0, INF,
     "exactly one of damping and beta", NULL, NULL,
     "stiffness-proportional damping: c = beta k (Table 1)"},

    /* excitation[] */
    {"", "excitation", DVA_KEY_LIST, "", NULL, REQ | NONNEG, 1,
     DVA_MAX_HARMONICS, "", NULL, NULL,
     "the tremor: joint moments, tones or bands"},
    {"excitation[]", "joint", DVA_KEY_REF, "", NULL, REQ, 0, 0,
     "a joint of arm.segments", NULL, NULL, "the joint the moment acts at"},
    {"excitation[]", "amplitude", DVA_KEY_REAL, "N m", NULL,
     REQ | DVA_KEY_RANGED, 0, 1000, "some harmonic > 0", NULL, NULL,
     "the moment's amplitude (a band: the variance A^2/2 of this tone)"},
    {"excitation[]", "frequency", DVA_KEY_FREQ, "Hz", NULL, 0, 0, 0,
     "> 0, or \"modeN\" (N from 1 to the number of segments); required "
     "without psd", NULL, NULL,
     "the tone's frequency, or a band's centre; modeN is the N-th natural "
     "frequency of the arm alone"},
    {"excitation[]", "phase_deg", DVA_KEY_REAL, "deg", "0", 0, 0, 0,
     "finite", NULL, NULL, "the phase of the moment"},
    {"excitation[]", "bandwidth_hz", DVA_KEY_REAL, "Hz", "0", NONNEG, 0, INF,
     "", NULL, NULL,
     "full width at half maximum of a random band; 0: a pure tone"},
    {"excitation[]", "spectrum", DVA_KEY_CHOICE, "", "gaussian", 0, 0, 0,
     "one of gaussian, lorentzian", NULL, NULL, "the band's shape"},
    {"excitation[]", "psd", DVA_KEY_PSD, "", NULL, 0, 0, 0,
     "a CSV file (frequency_hz,psd; relative to the problem file) or a "
     "group; not with frequency, bandwidth_hz or spectrum", NULL, NULL,
     "a measured spectrum's shape, scaled to the amplitude's variance"},

    /* excitation[].psd, inline */
    {"excitation[].psd", "frequency_hz", DVA_KEY_ARRAY, "Hz", NULL,
     REQ | NONNEG, 2, DVA_PSD_MAX_POINTS, "increasing, >= 0", NULL, NULL,
     "the frequencies"},
    {"excitation[].psd", "psd", DVA_KEY_ARRAY, "", NULL, REQ, 0, 0,
     "as many as frequency_hz, >= 0, some > 0", NULL, NULL,
     "the density at each frequency (any unit: only its shape is used)"},

    /* random */
    {"", "random", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "settings of random (band) excitation"},
    {"random", "duration_s", DVA_KEY_REAL, "s", "60", POS, 0, INF, "", NULL,
     NULL, "the time over which expected maxima are taken (Davenport)"},

    /* device */
    {"", "device", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "the worn device's mass without absorbers"},
    {"device", "segment", DVA_KEY_REF, "", NULL, REQ, 0, 0,
     "a segment of arm.segments", NULL, NULL, "the segment it is worn on"},
    {"device", "position", DVA_KEY_REAL, "m", NULL, REQ, 0, 0,
     "[0, the segment's length]", NULL, NULL, "its distance from the joint"},
    {"device", "mass", DVA_KEY_REAL, "kg", NULL, REQ | POS, 0, INF, "", NULL,
     NULL, "its mass"},

    /* limits */
    {"", "limits", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "where the model's assumptions stop: analysis warns beyond them"},
    {"limits", "small_angle_deg", DVA_KEY_REAL, "deg", "10",
     DVA_KEY_RANGED | DVA_KEY_OPEN_LO, 0, 90, "", NULL, NULL,
     "the swing beyond which analysis warns that sin theta ~ theta no longer "
     "holds"},

    /* gravity */
    {"", "gravity", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "the model's plane vertical, with gravity in it (absent: the paper's "
     "horizontal plane)"},
    {"gravity", "direction_deg", DVA_KEY_REAL, "deg", NULL, REQ | NONNEG,
     -180, 180, "", NULL, NULL,
     "gravity's direction, measured like the absolute segment angles"},
    {"gravity", "g", DVA_KEY_REAL, "m/s^2", "9.81", NONNEG, 0, INF, "", NULL,
     NULL, "gravity's acceleration"},

    /* absorbers[] */
    {"", "absorbers", DVA_KEY_LIST, "", NULL, NONNEG, 0, DVA_MAX_ABSORBERS,
     "", NULL, NULL,
     "the absorbers: a pendulum each, or a beam with a tip block"},
    {"absorbers[]", "name", DVA_KEY_STRING, "", NULL, REQ, 0, 0, "unique",
     NULL, NULL, "the absorber's name (--set absorbers.NAME.KEY)"},
    {"absorbers[]", "segment", DVA_KEY_REF, "", NULL, REQ, 0, 0,
     "a segment of arm.segments", NULL, NULL, "the segment it is mounted on"},
    {"absorbers[]", "position", DVA_KEY_REAL, "m", NULL, REQ, 0, 0,
     "[0, the segment's length]", NULL, NULL,
     "its pivot's (or clamp's) distance from the joint"},
    {"absorbers[]", "pendulum", DVA_KEY_GROUP, "", NULL, REQ, 0, 0,
     "not with beam", NULL, "pendulum",
     "the absorber as an ideal pendulum"},
    {"absorbers[]", "beam", DVA_KEY_GROUP, "", NULL, REQ, 0, 0,
     "not with pendulum", NULL, "beam",
     "the absorber built: a cantilever beam clamped at position"},
    {"absorbers[]", "tip", DVA_KEY_GROUP, "", NULL, REQ, 0, 0, "", NULL,
     "beam", "the block on the beam"},
    {"absorbers[]", "mass_position", DVA_KEY_REAL, "m", NULL, REQ | POS, 0,
     INF, "the block on the beam: [tip.length/2, beam.length - "
     "tip.length/2]", NULL, "beam", "clamp to the block's centre"},
    {"absorbers[]", "beta", DVA_KEY_REAL, "s", NULL, NONNEG, 0, INF,
     "exactly one of damping and beta", NULL, "beam",
     "damping as c = beta k of the beam's stiffness at the block"},
    {"absorbers[]", "damping", DVA_KEY_REAL, "N m s/rad", NULL, NONNEG, 0, INF,
     "exactly one of damping and beta", NULL, "beam", "damping c"},
    {"absorbers[]", "stiffness_model", DVA_KEY_CHOICE, "", "fe",
     0, 0, 0, "", stiffness_models, "beam",
     "the beam's stiffness: fe (finite elements, the beam's mass and the "
     "block rigid), euler-bernoulli (3EI/a^3 at the block) or gebai2016 "
     "(eq. 23)"},
    {"absorbers[]", "clearance_m", DVA_KEY_REAL, "m", NULL, POS, 0, INF, "",
     NULL, "beam",
     "room for the block to swing: a warning (and a constraint) beyond it"},

    /* absorbers[].pendulum */
    {"absorbers[].pendulum", "mass", DVA_KEY_REAL, "kg", NULL, REQ | POS, 0,
     INF, "", NULL, NULL, "the swinging mass m_a"},
    {"absorbers[].pendulum", "arm", DVA_KEY_REAL, "m", NULL, REQ | POS, 0, INF,
     "", NULL, NULL, "pivot to the mass's centre, a"},
    {"absorbers[].pendulum", "stiffness", DVA_KEY_REAL, "N m/rad", NULL,
     REQ | POS, 0, INF, "", NULL, NULL, "the rotational stiffness k_a"},
    {"absorbers[].pendulum", "inertia", DVA_KEY_REAL, "kg m^2", "0", NONNEG, 0,
     INF, "0 with formulation gebai2016", NULL, NULL,
     "the mass's own moment of inertia"},
    {"absorbers[].pendulum", "damping", DVA_KEY_REAL, "N m s/rad", NULL,
     NONNEG, 0, INF, "exactly one of damping and beta", NULL, NULL,
     "the rotational damping c_a"},
    {"absorbers[].pendulum", "beta", DVA_KEY_REAL, "s", NULL, NONNEG, 0, INF,
     "exactly one of damping and beta", NULL, NULL, "c_a = beta k_a"},

    /* absorbers[].beam */
    {"absorbers[].beam", "material", DVA_KEY_REF, "", NULL, REQ, 0, 0,
     "a material with E, density, Sut and Sy", NULL, NULL, "its material"},
    {"absorbers[].beam", "length", DVA_KEY_REAL, "m", NULL, REQ | POS, 0, INF,
     "position + length within the segment", NULL, NULL, "free length"},
    {"absorbers[].beam", "width", DVA_KEY_REAL, "m", NULL, REQ | POS, 0, INF,
     "", NULL, NULL, "width b"},
    {"absorbers[].beam", "thickness", DVA_KEY_REAL, "m", NULL, REQ | POS, 0,
     INF, "", NULL, NULL, "thickness t (bending about its weak axis)"},

    /* absorbers[].tip: by material and size, or by mass */
    {"absorbers[].tip", "material", DVA_KEY_REF, "", NULL, REQ, 0, 0,
     "a material with density; not with mass", NULL, "material",
     "the block's material"},
    {"absorbers[].tip", "mass", DVA_KEY_REAL, "kg", NULL, REQ | POS, 0, INF,
     "not with material", NULL, "mass", "the block's mass"},
    {"absorbers[].tip", "length", DVA_KEY_REAL, "m", NULL, REQ | POS, 0, INF,
     "", NULL, NULL, "along the beam"},
    {"absorbers[].tip", "width", DVA_KEY_REAL, "m", NULL, REQ | POS, 0, INF,
     "", NULL, "material", "across the beam"},
    {"absorbers[].tip", "height", DVA_KEY_REAL, "m", NULL, REQ | POS, 0, INF,
     "", NULL, "material", "through the beam's thickness"},
    {"absorbers[].tip", "mount", DVA_KEY_CHOICE, "", "centred", 0, 0, 0,
     "one of centred, face", NULL, "material",
     "centred on the beam's axis, or on one face ((h + t)/2 off the axis)"},

    /* materials[] */
    {"", "materials", DVA_KEY_LIST, "", NULL, NONNEG, 0, DVA_MAX_MATERIALS,
     "", NULL, NULL, "materials the beams and blocks name"},
    {"materials[]", "name", DVA_KEY_STRING, "", NULL, REQ, 0, 0, "unique",
     NULL, NULL, "the material's name"},
    {"materials[]", "E", DVA_KEY_REAL, "Pa", NULL, POS, 0, INF,
     "needed by a beam", NULL, NULL, "Young's modulus"},
    {"materials[]", "density", DVA_KEY_REAL, "kg/m^3", NULL, POS, 0, INF,
     "needed by a beam or a block", NULL, NULL, "density"},
    {"materials[]", "Sut", DVA_KEY_REAL, "Pa", NULL, POS, 0, INF,
     "with Sy; needed by a beam", NULL, NULL, "ultimate tensile strength"},
    {"materials[]", "Sy", DVA_KEY_REAL, "Pa", NULL, POS, 0, INF,
     "<= Sut, with Sut", NULL, NULL, "yield strength"},
    {"materials[]", "surface", DVA_KEY_CHOICE, "", "machined", 0, 0, 0, "",
     surfaces, NULL, "surface finish: Marin's k_a (Shigley 9th ed. Table 6-2)"},
    {"materials[]", "reliability", DVA_KEY_REAL, "", "0.5",
     DVA_KEY_RANGED | DVA_KEY_OPEN_HI, 0.5, 1, "", NULL, NULL,
     "Marin's reliability factor k_e (Shigley Table 6-5)"},
    {"materials[]", "temperature_c", DVA_KEY_REAL, "degC", "20",
     DVA_KEY_RANGED, -50, 537, "", NULL, NULL,
     "operating temperature: Marin's k_d (Shigley eq. 6-27)"},
    {"materials[]", "endurance_limit", DVA_KEY_REAL, "Pa", NULL, POS, 0, INF,
     "< Sut, with Sut and Sy", NULL, NULL,
     "a measured endurance limit in place of the Marin estimate"},

    /* fatigue */
    {"", "fatigue", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "how beams are judged"},
    {"fatigue", "method", DVA_KEY_CHOICE, "",
     "dirlik under band excitation, else fully-reversed", DVA_KEY_WORDS, 0, 0,
     "dirlik and narrow-band need a band", fatigue_methods, NULL,
     "the fatigue method: tones (fully-reversed, gebai2016), spectral "
     "(dirlik, narrow-band) or rainflow counting of a synthesised history"},
    {"fatigue", "design_life_hours", DVA_KEY_REAL, "h", "20000", POS, 0, INF,
     "", NULL, NULL, "the life the fatigue safety factor refers to"},
    {"fatigue", "duration_s", DVA_KEY_REAL, "s", "600", POS, 0, INF, "", NULL,
     NULL, "the length of the rainflow method's history"},

    /* optimize */
    {"", "optimize", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "what dva optimize maximises, over what, under what"},
    {"optimize", "objective", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "the tremor measure to reduce (without it: the peak at the last "
     "joint)"},
    {"optimize", "band", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL, NULL,
     "the band of the band measure"},
    {"optimize", "variables", DVA_KEY_LIST, "", NULL, REQ | NONNEG, 1,
     DVA_MAX_VARIABLES, "", NULL, NULL, "the design variables"},
    {"optimize", "constraints", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "", NULL,
     NULL, "limits on every absorber"},
    {"optimize", "algorithm", DVA_KEY_CHOICE, "", "auto", 0, 0, 0, "",
     algorithms, NULL, "the NLopt algorithm (auto: chosen by dva)"},
    {"optimize", "starts", DVA_KEY_INT, "", "32", DVA_KEY_RANGED, 1, 100000,
     "", NULL, NULL, "multistart: local searches from spread starts"},
    {"optimize", "seed", DVA_KEY_INT, "", "1", DVA_KEY_RANGED, 1, 2147483647,
     "", NULL, NULL, "the starts' random seed"},
    {"optimize", "max_evaluations", DVA_KEY_INT, "", "200000", DVA_KEY_RANGED,
     1, 2000000000, "", NULL, NULL, "evaluations per start at most"},
    {"optimize", "xtol_rel", DVA_KEY_REAL, "", "1e-8", POS, 0, INF, "", NULL,
     NULL, "relative tolerance on the design variables"},
    {"optimize", "gradient", DVA_KEY_CHOICE, "", "analytic", 0, 0, 0,
     "one of analytic, fd", NULL, NULL,
     "the gradient-based algorithms' gradients: analytic (exact derivatives "
     "of the response, central differences where dva has none: band "
     "measure, random excitation, gravity) or fd (central differences "
     "throughout)"},

    /* optimize.objective */
    {"optimize.objective", "joint", DVA_KEY_REF, "", NULL, REQ, 0, 0,
     "a joint of arm.segments", NULL, NULL,
     "the joint whose tremor is reduced"},
    {"optimize.objective", "measure", DVA_KEY_CHOICE, "", "peak", 0, 0, 0, "",
     measures, NULL,
     "peak (sum of amplitudes, or the expected maximum of a band), rms, or "
     "band (the worst reduction over optimize.band)"},

    /* optimize.band */
    {"optimize.band", "half_width_hz", DVA_KEY_REAL, "Hz", "0.3", POS, 0, INF,
     "", NULL, NULL, "half the width of the band around each frequency"},
    {"optimize.band", "points", DVA_KEY_INT, "", "13", DVA_KEY_RANGED, 2, 64,
     "", NULL, NULL, "frequencies across the band"},

    /* optimize.variables[] */
    {"optimize.variables[]", "absorber", DVA_KEY_REF, "", NULL, REQ, 0, 0,
     "an absorber of absorbers", NULL, NULL, "the absorber"},
    {"optimize.variables[]", "key", DVA_KEY_STRING, "", NULL, REQ, 0, 0,
     "a numeric key the absorber has (pendulum.mass, mass_position, "
     "beam.width, ...); each once", NULL, NULL, "the key varied"},
    {"optimize.variables[]", "min", DVA_KEY_REAL, "", NULL, REQ | POS, 0, INF,
     "", NULL, NULL, "lower bound, in the key's unit"},
    {"optimize.variables[]", "max", DVA_KEY_REAL, "", NULL, REQ | POS, 0, INF,
     "> min", NULL, NULL, "upper bound, in the key's unit"},

    /* optimize.constraints: each applies when given */
    {"optimize.constraints", "fatigue_sf_min", DVA_KEY_REAL, "", NULL, POS, 0,
     INF, "", NULL, NULL, "least fatigue safety factor of every beam"},
    {"optimize.constraints", "yield_sf_min", DVA_KEY_REAL, "", NULL, POS, 0,
     INF, "", NULL, NULL, "least yield safety factor of every beam"},
    {"optimize.constraints", "max_angle_deg", DVA_KEY_REAL, "deg", NULL,
     DVA_KEY_RANGED | DVA_KEY_OPEN_LO, 0, 180, "", NULL, NULL,
     "largest swing of every absorber"},
    {"optimize.constraints", "max_added_mass", DVA_KEY_REAL, "kg", NULL, POS,
     0, INF, "", NULL, NULL, "absorbers and device together at most"},
    {"optimize.constraints", "beam_mode_ratio_min", DVA_KEY_REAL, "", NULL,
     POS, 0, INF, "", NULL, NULL,
     "the beam's second mode over its first at least this"},
    {"optimize.constraints", "transient_yield_sf_min", DVA_KEY_REAL, "", NULL,
     POS, 0, INF, "", NULL, NULL,
     "least yield safety factor at the start-up peak from rest"},
    {"optimize.constraints", "linearity_error_max_pct", DVA_KEY_REAL, "%",
     NULL, POS, 0, INF, "", NULL, NULL,
     "the elastica within this of linear beam theory at the peak swing"},

    /* pareto */
    {"", "pareto", DVA_KEY_GROUP, "", NULL, 0, 0, 0, "needs optimize", NULL,
     NULL, "dva pareto: a limit swept from `from` to `to`"},
    {"pareto", "constraint", DVA_KEY_CHOICE, "", NULL, REQ, 0, 0, "", limits,
     NULL, "the limit swept (an optimize.constraints key)"},
    {"pareto", "from", DVA_KEY_REAL, "", NULL, REQ | POS, 0, INF, "", NULL,
     NULL, "the first level"},
    {"pareto", "to", DVA_KEY_REAL, "", NULL, REQ | POS, 0, INF, "", NULL,
     NULL, "the last level"},
    {"pareto", "points", DVA_KEY_INT, "", NULL, REQ | DVA_KEY_RANGED, 2, 10000,
     "", NULL, NULL, "the number of levels"},
};
#define N_KEYS (sizeof keys / sizeof *keys)

const dva_key *dva_problem_keys(size_t *n)
{
    *n = N_KEYS;
    return keys;
}

/* Does path ("absorbers[0].tip") name the group pattern g
 * ("absorbers[].tip")? List indices are skipped. */
static int group_is(const char *path, const char *g)
{
    while (*path && *g) {
        if (*path == '[' && *g == '[') {
            path += strspn(path + 1, "0123456789") + 1;
            g++;
        }
        if (*path != *g)
            return 0;
        path++;
        g++;
    }
    return *path == *g;
}

static int takes(const dva_key *k, const char *group, const char *variant)
{
    return group_is(group, k->group)
        && (!variant || !k->variant || strcmp(variant, k->variant) == 0);
}

const dva_key *dva_problem_key_find(const char *group, const char *name,
                                    const char *variant)
{
    for (size_t i = 0; i < N_KEYS; i++)
        if (takes(&keys[i], group, variant) && strcmp(keys[i].name, name) == 0)
            return &keys[i];
    return NULL;
}

int dva_problem_key_names(const char *group, const char *variant, char *buf,
                          size_t n)
{
    int count = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < N_KEYS; i++)
        if (takes(&keys[i], group, variant)) {
            size_t len = strlen(buf);
            snprintf(buf + len, n - len, "%s%s", count++ ? ", " : "",
                     keys[i].name);
        }
    return count;
}

void dva_problem_key_range(const dva_key *k, char *buf, size_t n)
{
    char num[96] = "", choices[512] = "";
    int counted = k->type == DVA_KEY_LIST || k->type == DVA_KEY_ARRAY;
    if ((k->flags & DVA_KEY_RANGED) && counted)
        snprintf(num, sizeof num, "%.0f to %.0f %s", k->lo, k->hi,
                 k->type == DVA_KEY_LIST ? "entries" : "values");
    else if ((k->flags & DVA_KEY_RANGED) && isinf(k->hi))
        snprintf(num, sizeof num, "%s %.10g",
                 k->flags & DVA_KEY_OPEN_LO ? ">" : ">=", k->lo);
    else if (k->flags & DVA_KEY_RANGED)
        snprintf(num, sizeof num, "%s%.10g, %.10g%s",
                 k->flags & DVA_KEY_OPEN_LO ? "(" : "[", k->lo, k->hi,
                 k->flags & DVA_KEY_OPEN_HI ? ")" : "]");
    if (k->choices) {
        char names[400];
        k->choices(names, sizeof names);
        snprintf(choices, sizeof choices, "one of %s", names);
    }
    const char *parts[] = {num, choices, k->range};
    buf[0] = '\0';
    for (int i = 0; i < 3; i++)
        if (parts[i][0]) {
            size_t len = strlen(buf);
            snprintf(buf + len, n - len, "%s%s", len ? "; " : "", parts[i]);
        }
}

const char *dva_problem_key_type_name(const dva_key *k)
{
    static const char *const names[] = {
        [DVA_KEY_REAL] = "real", [DVA_KEY_INT] = "integer",
        [DVA_KEY_STRING] = "string", [DVA_KEY_CHOICE] = "string (choice)",
        [DVA_KEY_REF] = "string (a name)", [DVA_KEY_FREQ] = "real or string",
        [DVA_KEY_PSD] = "string or group", [DVA_KEY_ARRAY] = "array",
        [DVA_KEY_GROUP] = "group", [DVA_KEY_LIST] = "list of groups"};
    return names[k->type];
}

void dva_problem_key_path(const dva_key *k, char *buf, size_t n)
{
    snprintf(buf, n, "%s%s%s", k->group, k->group[0] ? "." : "", k->name);
}

/* ---- the reference ------------------------------------------------------ */

#ifndef DVA_VERSION
#define DVA_VERSION "unknown"
#endif

static const char *const intro[] = {
    "A problem file is libconfig text: `key = value;` settings, groups "
    "`{ ... }`, lists of groups `( { ... }, ... )` and arrays `[ ... ]`; "
    "`#` starts a comment and `@include \"file\"` reads another file "
    "(relative to the including one).",
    "Values are SI (m, kg, s, N m, Pa) except in keys that say their unit "
    "(`_deg`, `_hz`, `_hours`, `_pct`, `temperature_c`). Every key is "
    "checked: an unknown key, a missing one or a value out of range is an "
    "error naming the file, line and key path.",
    "`--set KEY=VALUE` on the command line overrides a key by its dotted "
    "path; a list entry is named by its index or its `name` "
    "(`absorbers.absorber1.pendulum.beta=0.002`). A group the file lacks "
    "is made (`gravity.direction_deg=0` on a file without gravity); a list "
    "entry is not.",
    "Below, `[]` stands for an entry of a list. A key marked with a form "
    "belongs to that form of its group only: an absorber is either a "
    "`pendulum` or a `beam` with a `tip`; a tip is given by `material` and "
    "size or by `mass`.",
};
#define N_INTRO (sizeof intro / sizeof *intro)

/* The row that names group g in its parent ("absorbers" for
 * "absorbers[]"), or NULL for the top level. */
static const dva_key *group_row(const char *g)
{
    for (size_t i = 0; i < N_KEYS; i++) {
        char path[256];
        dva_problem_key_path(&keys[i], path, sizeof path);
        size_t len = strlen(path);
        if (strncmp(path, g, len) == 0
            && (!g[len] || strcmp(g + len, "[]") == 0))
            return &keys[i];
    }
    return NULL;
}

/* Is row i the first of its group? */
static int first_of_group(size_t i)
{
    for (size_t j = 0; j < i; j++)
        if (strcmp(keys[j].group, keys[i].group) == 0)
            return 0;
    return 1;
}

/* "required", "default X", or "" (absent: not applied). */
static void default_words(const dva_key *k, char *buf, size_t n)
{
    if (k->flags & DVA_KEY_REQUIRED)
        snprintf(buf, n, "required");
    else if (k->def)
        snprintf(buf, n, "%s", k->def);
    else
        snprintf(buf, n, "-");
}

/* s with the characters a format treats specially escaped. */
static void put_escaped(FILE *out, const char *s, dva_keys_format f)
{
    for (; *s; s++) {
        if (f == DVA_KEYS_MARKDOWN && *s == '<')
            fputs("&lt;", out);
        else if (f == DVA_KEYS_MARKDOWN && *s == '>')
            fputs("&gt;", out);
        else if (f == DVA_KEYS_MARKDOWN && *s == '|')
            fputs("\\|", out);
        else if (f == DVA_KEYS_MAN && *s == '\\')
            fputs("\\e", out);
        else if (f == DVA_KEYS_MAN && *s == '-')
            fputs("\\-", out);
        else if (f == DVA_KEYS_MAN && *s == '`')
            continue; /* markdown's code quotes */
        else
            fputc(*s, out);
    }
}

static void print_head(FILE *out, dva_keys_format f)
{
    if (f == DVA_KEYS_MAN)
        fprintf(out, ".\\\" Generated by dva help problem --man from "
                "src/problem_keys.c; do not edit.\n"
                ".TH DVA\\-PROBLEM 5 \"\" \"dva %s\" \"File Formats\"\n"
                ".SH NAME\ndva\\-problem \\- the problem files of dva\n"
                ".SH DESCRIPTION\n", DVA_VERSION);
    else if (f == DVA_KEYS_MARKDOWN)
        fprintf(out, "<!-- Generated by `dva help problem --markdown` from "
                "src/problem_keys.c (scripts/gen-docs); do not edit. -->\n"
                "# Problem files\n\n");
    else
        fprintf(out, "dva problem files: every key\n\n");
    for (size_t i = 0; i < N_INTRO; i++) {
        if (f == DVA_KEYS_MAN && i > 0)
            fputs(".PP\n", out);
        put_escaped(out, intro[i], f);
        fputs(f == DVA_KEYS_MAN ? "\n" : "\n\n", out);
    }
    if (f == DVA_KEYS_MAN)
        fputs(".SH KEYS\n", out);
}

static void print_group_head(FILE *out, const char *g, dva_keys_format f)
{
    const dva_key *row = group_row(g);
    const char *title = g[0] ? g : "the top level";
    const char *doc = row ? row->doc : "the file itself";
    if (f == DVA_KEYS_MAN) {
        fprintf(out, ".SS ");
        put_escaped(out, title, f);
        fputc('\n', out);
        put_escaped(out, doc, f);
        fputs(".\n", out);
    } else if (f == DVA_KEYS_MARKDOWN) {
        fprintf(out, g[0] ? "## `%s`\n\n" : "## %s\n\n", title);
        put_escaped(out, doc, f);
        fputs(".\n\n| key | type | unit | default | allowed | description |\n"
              "|---|---|---|---|---|---|\n", out);
    } else
        fprintf(out, "%s: %s\n", title, doc);
}

static void print_key(FILE *out, const dva_key *k, dva_keys_format f)
{
    char range[1024], def[256], form[64] = "";
    dva_problem_key_range(k, range, sizeof range);
    default_words(k, def, sizeof def);
    if (k->variant)
        snprintf(form, sizeof form, " (%s form)", k->variant);
    const char *type = dva_problem_key_type_name(k);
    if (f == DVA_KEYS_MARKDOWN) {
        const char *cells[] = {type, k->unit, def, range};
        fprintf(out, "| `%s` ", k->name);
        for (int i = 0; i < 4; i++) {
            fputs("| ", out);
            put_escaped(out, cells[i], f);
            fputc(' ', out);
        }
        fputs("| ", out);
        put_escaped(out, k->doc, f);
        put_escaped(out, form, f);
        fputs(" |\n", out);
        return;
    }
    char line[2048];
    const char *def_head = k->flags & DVA_KEY_REQUIRED ? ", required"
                         : k->def ? ", default: " : "";
    const char *def_value = k->def && !(k->flags & DVA_KEY_REQUIRED)
                          ? k->def : "";
    snprintf(line, sizeof line, "%s%s%s%s%s%s%s%s", type,
             k->unit[0] ? ", " : "", k->unit, def_head, def_value,
             range[0] ? "; " : "", range, form);
    if (f == DVA_KEYS_MAN) {
        fputs(".TP\n.B ", out);
        put_escaped(out, k->name, f);
        fputc('\n', out);
        put_escaped(out, line, f);
        fputs(".\n.br\n", out);
        put_escaped(out, k->doc, f);
        fputs(".\n", out);
    } else
        fprintf(out, "  %-24s %s\n  %-24s %s\n", k->name, line, "", k->doc);
}

void dva_problem_keys_print(FILE *out, dva_keys_format f)
{
    print_head(out, f);
    for (size_t i = 0; i < N_KEYS; i++) {
        if (!first_of_group(i))
            continue;
        print_group_head(out, keys[i].group, f);
        for (size_t j = i; j < N_KEYS; j++)
            if (strcmp(keys[j].group, keys[i].group) == 0)
                print_key(out, &keys[j], f);
        if (f == DVA_KEYS_TEXT)
            fputc('\n', out);
        else if (f == DVA_KEYS_MARKDOWN)
            fputc('\n', out);
    }
    if (f == DVA_KEYS_MAN)
        fputs(".SH SEE ALSO\n.BR dva (1)\n", out);
}

/* ---- --set paths -------------------------------------------------------- */

/* Entry i of the list at pattern list ("absorbers"): its --set label (the
 * name, or the index) into buf; 0 when there is no entry i. */
static int list_entry(const dva_problem *p, const char *list, int i,
                      char *buf, size_t n)
{
    static const struct {
        const char *list;
        size_t count, name, stride; /* offsets into dva_problem */
    } lists[] = {
        {"arm.segments", offsetof(dva_problem, arm.n_segments),
         offsetof(dva_problem, arm.seg[0].name), sizeof(dva_segment)},
        {"arm.muscles", offsetof(dva_problem, arm.n_muscles),
         offsetof(dva_problem, arm.mus[0].name), sizeof(dva_muscle)},
        {"materials", offsetof(dva_problem, n_mat),
         offsetof(dva_problem, mat[0].name), sizeof(dva_material)},
        {"absorbers", offsetof(dva_problem, n_abs),
         offsetof(dva_problem, abs[0].name), sizeof(dva_absorber)},
        {"excitation", offsetof(dva_problem, n_exc), 0, 0},
        {"optimize.variables", offsetof(dva_problem, opt.n_var), 0, 0},
    };
    for (size_t l = 0; l < sizeof lists / sizeof *lists; l++) {
        if (strcmp(lists[l].list, list) != 0)
            continue;
        int count = p ? *(const int *)((const char *)p + lists[l].count) : 1;
        if (i >= count)
            return 0;
        if (p && lists[l].stride)
            snprintf(buf, n, "%s", (const char *)p + lists[l].name
                     + (size_t)i * lists[l].stride);
        else
            snprintf(buf, n, "%d", i);
        return 1;
    }
    return 0;
}

/* Does row k apply to absorber a (its form and its tip's)? */
static int absorber_takes(const dva_key *k, const dva_absorber *a)
{
    const char *form = a->form == DVA_ABSORBER_PENDULUM ? "pendulum" : "beam";
    const char *tip = a->tip_material < 0 ? "mass" : "material";
    const dva_key *g = group_row(k->group);
    return (!k->variant || strcmp(k->variant, form) == 0
            || strcmp(k->variant, tip) == 0)
        && (!g || !g->variant || strcmp(g->variant, form) == 0);
}

void dva_problem_keys_print_paths(FILE *out, const dva_problem *p)
{
    for (size_t i = 0; i < N_KEYS; i++) {
        const dva_key *k = &keys[i];
        if (k->type == DVA_KEY_GROUP || k->type == DVA_KEY_LIST
            || k->type == DVA_KEY_ARRAY)
            continue;
        const char *br = strstr(k->group, "[]");
        if (!br) {
            fprintf(out, "%s%s%s\n", k->group, k->group[0] ? "." : "",
                    k->name);
            continue;
        }
        char list[128], label[64];
        snprintf(list, sizeof list, "%.*s", (int)(br - k->group), k->group);
        for (int e = 0; list_entry(p, list, e, label, sizeof label); e++)
            if (!p || strcmp(list, "absorbers") != 0
                || absorber_takes(k, &p->abs[e]))
                fprintf(out, "%s.%s%s.%s\n", list, label, br + 2, k->name);
    }
}
