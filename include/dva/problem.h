/* Problem files (libconfig): parsing, validation and the system they
 * describe. The keys are problem_keys.h's table (the reference
 * docs/problem-format.md is generated from it). Every key is validated;
 * an error names the file, line and key path, what was expected and what
 * was found. */
#ifndef DVA_PROBLEM_H
#define DVA_PROBLEM_H

#include <stdio.h>

#include "dva/absorber.h"
#include "dva/context.h"
#include "dva/model.h"
#include "dva/response.h"

#define DVA_MAX_HARMONICS 32
/* random.duration_s when absent: a minute of tremor, a typical clinical
 * recording's length. */
#define DVA_DEFAULT_RANDOM_DURATION_S 60.0
/* fatigue.duration_s when absent: the rainflow method's history, s */
#define DVA_DEFAULT_FATIGUE_DURATION_S 600.0

/* fatigue.design_life_hours when absent: 16 waking hours a day for about
 * 3.4 years (20,000 h), the service life asked of a worn orthosis, with
 * tremor assumed present whenever it is worn. */
#define DVA_DEFAULT_DESIGN_LIFE_HOURS 20000.0

/* limits.small_angle_deg when absent: the swing beyond which analysis
 * warns that the linear model (sin theta ~ theta, cos theta ~ 1) no longer
 * holds; at 10 deg sin theta is 0.5 % below theta. */
#define DVA_DEFAULT_SMALL_ANGLE_DEG 10.0
#define DVA_PATH_MAX 1024
/* stiffness_model of a beam-form absorber when absent: the FE beam and
 * block as built (beam.h); "euler-bernoulli" and "gebai2016" are the
 * closed forms. */
#define DVA_DEFAULT_STIFFNESS_MODEL "fe"

/* One harmonic joint moment. mode > 0 means "the mode-th natural frequency
 * of the arm alone"; otherwise freq_hz is used. */
typedef struct {
    int joint;
    double amplitude; /* N m; a band has the variance A^2/2 of this tone */
    double freq_hz;
    int mode;
    double phase;     /* rad */
    dva_shape shape;  /* DVA_SHAPE_TONE unless bandwidth_hz > 0 or psd */
    double bandwidth_hz; /* FWHM of the band's PSD; 0: a pure tone */
    int psd;          /* DVA_SHAPE_TABLE: index into dva_problem.psd */
} dva_harmonic;

/* A measured PSD shape as read (Hz, any unit): `psd = "file.csv"` or an
 * inline `psd = { frequency_hz = [...]; psd = [...]; }`. */
typedef struct {
    char source[DVA_PATH_MAX]; /* the file it came from, or "" (inline) */
    int n;
    double f_hz[DVA_PSD_MAX_POINTS], psd[DVA_PSD_MAX_POINTS];
} dva_psd_table;

#define DVA_MAX_VARIABLES 32

typedef enum { DVA_MEASURE_PEAK, DVA_MEASURE_RMS, DVA_MEASURE_BAND } dva_measure;

/* "peak", "rms", "band"; and the measure of a name, or -1. */
const char *dva_measure_name(dva_measure m);
int dva_measure_find(const char *name);

/* The i-th NLopt algorithm optimize.algorithm accepts ("auto" first), NULL
 * past the last. */
const char *dva_algorithm_name(int i);

/* The limits a Pareto sweep can move, by their problem-file keys. */
typedef enum {
    DVA_LIMIT_FATIGUE_SF, /* fatigue_sf_min: larger is safer */
    DVA_LIMIT_YIELD_SF,   /* yield_sf_min: larger is safer */
    DVA_LIMIT_MAX_ANGLE,  /* max_angle_deg: smaller is safer */
    DVA_LIMIT_MAX_MASS    /* max_added_mass: smaller is lighter */
} dva_limit;

/* The key of a limit; the limit of a key, or -1. */
const char *dva_limit_name(dva_limit l);
int dva_limit_find(const char *name);

/* One design variable: a numeric key of an absorber, within bounds. */
typedef struct {
    int absorber;
    char key[DVA_NAME_MAX];
    double min, max;
} dva_variable;

/* Constraints on every absorber; a limit applies when its has_ flag is set.
 * Geometry (block on beam, beam on host) is always enforced. */
typedef struct {
    int has_fatigue_sf_min, has_yield_sf_min, has_max_angle, has_max_added_mass,
        has_beam_mode_ratio_min;
    double fatigue_sf_min, yield_sf_min;
    /* yield at the start-up peak from rest (timedomain.h) */
    int has_transient_yield_sf_min;
    double transient_yield_sf_min;
    double max_angle;       /* rad (max_angle_deg in the file) */
    double max_added_mass;  /* kg: absorbers + device */
    double beam_mode_ratio_min;
    /* linearity_error_max_pct: the elastica's root moment and tip rotation
     * within this of linear theory at the peak swing (beam.h) */
    int has_linearity_error_max_pct;
    double linearity_error_max_pct;
} dva_limits;

/* How the optimiser's gradients are formed (optimize.gradient): through
 * the receptance (dva_eval_derivative) or by central differences of whole
 * evaluations ("fd", the slower reference). */
typedef enum { DVA_GRADIENT_ANALYTIC = 0, DVA_GRADIENT_FD } dva_gradient;

/* The optimize = { ... } block: what to maximise, over what, under what. */
typedef struct {
    int present;
    int joint;                 /* objective joint */
    dva_measure measure;
    double band_half_width_hz;
    int band_points;
    int n_var;
    dva_variable var[DVA_MAX_VARIABLES];
    dva_limits limits;
    char algorithm[DVA_NAME_MAX];
    int starts;
    unsigned long seed;
    long max_evaluations;
    double xtol_rel;
    dva_gradient gradient;
} dva_optimize_spec;

/* The pareto = { ... } block: an epsilon-constraint sweep of one limit. */
typedef struct {
    int present;
    dva_limit limit;
    char constraint[DVA_NAME_MAX]; /* its key: fatigue_sf_min, ... */
    double from, to;               /* in the file's units (deg for angles) */
    int points;
} dva_pareto_spec;

typedef struct {
    char path[DVA_PATH_MAX];
    char name[128];
    char description[512];
    char formulation[DVA_NAME_MAX];
    dva_arm arm;
    int n_exc;
    dva_harmonic exc[DVA_MAX_HARMONICS];
    double random_duration; /* s: random.duration_s, expected maxima */
    dva_device device;
    int n_abs;
    dva_absorber abs[DVA_MAX_ABSORBERS];
    int n_mat;
    dva_material mat[DVA_MAX_MATERIALS];
    char fatigue_method[DVA_NAME_MAX];
    double design_life_hours; /* fatigue.design_life_hours (random) */
    double fatigue_duration_s; /* fatigue.duration_s: rainflow history */
    double small_angle; /* rad: limits.small_angle_deg, the model's range */
    dva_optimize_spec opt;
    dva_pareto_spec pareto;
    int n_psd;
    /* last: dva_problem_copy stops after the n_psd in use, 32 kB of a
     * problem's 52 kB when there are none */
    dva_psd_table psd[DVA_MAX_PSD_TABLES];
} dva_problem;

/* A zeroed problem on the heap (dva_problem is large: about 50 kB) but
 * for its PSD tables, which n_psd = 0 leaves unused (left untouched, they
 * never fault in), to fill with dva_problem_load*; NULL when out of
 * memory. Free with dva_problem_destroy, which accepts NULL. */
dva_problem *dva_problem_create(void);
void dva_problem_destroy(dva_problem *p);

/* *dst = *src, except the PSD tables beyond src's n_psd, which dst keeps
 * as they were (a copy into fresh memory then faults in only the pages a
 * reader needs). */
void dva_problem_copy(dva_problem *dst, const dva_problem *src);

/* Parse and validate the problem file at path into *out. DVA_EINPUT with
 * "FILE:LINE: KEY: expected ..., found ..." on ctx for bad input, an
 * unreadable file included (the CLI exits 2). */
dva_status dva_problem_load(const char *path, dva_problem *out, dva_ctx *ctx);

/* A command-line override KEY=VALUE (`--set`): KEY is a dotted path into
 * the file, list entries named by index or by their `name` (for example
 * absorbers.absorber1.beta, arm.muscles.elbow.stiffness,
 * excitation.0.frequency); VALUE a number or, failing that, a string. */
typedef struct {
    const char *key;
    const char *value;
} dva_override;

/* dva_problem_load with overrides applied before validation, so a bad
 * override is reported like a bad file value. */
dva_status dva_problem_load_with(const char *path, const dva_override *ov,
                                 int n_ov, dva_problem *out, dva_ctx *ctx);

/* Parse problem text held in memory; `path` names it in messages. */
dva_status dva_problem_parse(const char *text, const char *path,
                             dva_problem *out, dva_ctx *ctx);

/* The system of a problem: arm, device, pendulum equivalents of the
 * absorbers, and the excitation grouped by frequency (modeN resolved
 * against the arm alone). DVA_ECOMPUTE if the eigen-analysis fails. */
dva_status dva_problem_system(const dva_problem *p, dva_system *sys,
                              dva_ctx *ctx);

/* An evaluator (response.h) of p's system: dva_problem_system then
 * dva_eval_create. NULL with a message on ctx on failure. */
dva_eval *dva_problem_evaluator(const dva_problem *p, dva_ctx *ctx);

/* F[j] = 1 for every joint j some harmonic excites, 0 for the others
 * (n_segments entries): the unit inputs of `dva frf`. Cannot fail. */
void dva_problem_unit_inputs(const dva_problem *p, double complex *F);

/* Natural frequencies of the arm alone, Hz ascending (n_segments values). */
dva_status dva_problem_arm_frequencies(const dva_problem *p, double *freq_hz,
                                       dva_ctx *ctx);

/* The text of the problem file at path with the values of ov's keys (as
 * --set names them) replaced in place, every other byte (comments, layout)
 * kept: *out is a new string for the caller to free (NULL on failure). A
 * string value keeps its quotes. DVA_EINPUT when the file cannot be read or
 * a key is not a scalar written in the file itself (missing, a group, or in
 * an @include file). */
dva_status dva_problem_edit(const char *path, const dva_override *ov,
                            int n_ov, char **out, dva_ctx *ctx);

/* Write p as a problem file that loads back to the same numbers. */
dva_status dva_problem_write(const dva_problem *p, FILE *f, dva_ctx *ctx);

/* 1 when some harmonic of p is a band (bandwidth_hz > 0 or psd). */
int dva_problem_is_random(const dva_problem *p);

/* 1 when p's beams are judged by rainflow counting of a synthesised
 * history (fatigue.method = "rainflow"). */
int dva_problem_is_rainflow(const dva_problem *p);

/* Index of the joint / segment named name, or -1. */
int dva_problem_joint(const dva_problem *p, const char *name);
int dva_problem_segment(const dva_problem *p, const char *name);
int dva_problem_absorber(const dva_problem *p, const char *name);

#endif
