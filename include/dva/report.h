/* Reports: the readable text and the JSON document of an analysis. */
#ifndef DVA_REPORT_H
#define DVA_REPORT_H

#include <stdio.h>

#include <jansson.h>

#include "dva/analysis.h"
#include "dva/recording.h"
#include "dva/spectrum.h"
#include "dva/timedomain.h"

/* Checked JSON building: json_object_set_new / json_array_append_new that
 * set *bad on failure (a NULL container or value: out of memory, or
 * json_string refusing text that is not UTF-8), and the end of a build:
 * doc, or NULL (doc released) when anything failed. Every document libdva
 * builds goes through these, so none is written with a field missing. */
void dva_json_set(int *bad, json_t *obj, const char *key, json_t *value);
void dva_json_append(int *bad, json_t *arr, json_t *value);
json_t *dva_json_finish(json_t *doc, int bad);

/* A JSON real; the string "infinite" ("-infinite") for an infinite value
 * (a life at or below the endurance limit, the factor of an unstressed
 * beam); null for NaN, which means "not applicable" (no S-N line, no such
 * joint). Cannot fail but for memory (NULL). */
json_t *dva_report_real(double v);

/* The "absorbers" entry of analysis JSON for absorber i; NULL when it
 * cannot be built whole. */
json_t *dva_report_absorber_json(const dva_problem *p,
                                 const dva_absorber_result *r, int i);

/* The analysis as the JSON document of `dva analyze --json`; NULL when any
 * part of it cannot be built (out of memory, text jansson refuses). */
json_t *dva_report_analysis_json(const dva_problem *p, const dva_analysis *a);

/* The same document as text, exactly as dva_report_dump_json writes it
 * (final newline included). The caller free()s it; NULL on OOM. */
char *dva_report_analysis_string(const dva_problem *p, const dva_analysis *a);

/* The readable report of `dva analyze`. */
void dva_report_analysis_text(const dva_problem *p, const dva_analysis *a,
                              FILE *out);

struct dva_opt_result;

/* The optimum of `dva optimize` as JSON (optimum.json): best design bp
 * analysed as a, its constraint values c, the starts' summary; NULL when
 * any part of it cannot be built. */
json_t *dva_report_optimum_json(const dva_problem *p,
                                const struct dva_opt_result *r,
                                const dva_problem *bp, const dva_analysis *a,
                                const double *c);

/* optimum.json as text, like dva_report_analysis_string. */
char *dva_report_optimum_string(const dva_problem *p,
                                const struct dva_opt_result *r,
                                const dva_problem *bp, const dva_analysis *a,
                                const double *c);

/* Is constraint value c (limit/achieved - 1 <= 0 when met) active, that
 * is within 1e-5 of its limit? Reported as "active_constraints". */
int dva_report_active(double c);

/* The summary of `dva simulate` (run with options o) as JSON and as text. */
json_t *dva_report_simulate_json(const dva_problem *p, const dva_td_options *o,
                                 const dva_td_summary *s);
void dva_report_simulate_text(const dva_problem *p, const dva_td_options *o,
                              const dva_td_summary *s, FILE *out);
/* v as "%*.*f" (width, decimals) into buf, or in exponent form ("%*.*e")
 * when the fixed form would not fit width (width 0: no padding, exponent
 * form from 1e7 on): a wild design prints 1.2e+14, never three hundred
 * digits. Returns buf. Cannot fail. */
const char *dva_report_fixed(char *buf, size_t n, int width, int decimals,
                             double v);

/* Dump a JSON value to out with round-trip precision; DVA_EIO on failure. */
dva_status dva_report_dump_json(json_t *doc, FILE *out, dva_ctx *ctx);

/* ---- dva spectrum (src/report_spectrum.c) ------------------------------ */

#define DVA_REPORT_MAX_WARN 8
#define DVA_REPORT_TEXT_MAX 512

/* --calibrate: the problem scaled to the recording's band rms. */
typedef struct {
    int present;
    char problem[DVA_PATH_MAX], segment[DVA_NAME_MAX], file[DVA_PATH_MAX];
    const char *units;   /* of the recording: "deg/s" or "rad/s" */
    double target_rad_s; /* the recording's band rms */
    double model_rad_s;  /* the uncontrolled model's, before scaling */
    double factor;       /* target / model, on every excitation amplitude */
} dva_report_calibration;

/* Everything `dva spectrum` reports; fit NULL without --fit. */
typedef struct {
    const dva_recording *rec;
    const dva_psd *psd;
    const dva_peaks *peaks;
    int auto_segment;           /* the segment came from the rule */
    const dva_fit *fit;
    char excitation[DVA_REPORT_TEXT_MAX]; /* problem-file line, with fit */
    dva_report_calibration cal;
    int n_warn;
    char warn[DVA_REPORT_MAX_WARN][DVA_REPORT_TEXT_MAX];
} dva_spectrum_summary;

/* Add a warning to s (dropped past DVA_REPORT_MAX_WARN). */
void dva_report_spectrum_warn(dva_spectrum_summary *s, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* The warnings the recording and the estimate call for: uneven time
 * stamps, few averages, a resolution coarser than 0.1 Hz, a fit narrower
 * than the resolution. Cannot fail. */
void dva_report_spectrum_check(dva_spectrum_summary *s);

/* s->excitation: `{ joint = "JOINT"; amplitude = 1.0; frequency = F;
 * bandwidth_hz = W; spectrum = "SHAPE"; }` from the fit. */
void dva_report_spectrum_excitation(dva_spectrum_summary *s,
                                    const char *joint);

/* spectrum.csv (a dva_writer, arg the dva_psd): "frequency_hz,psd" and one
 * row per bin, %.17g, frequencies strictly increasing from 0. */
dva_status dva_report_psd_csv(FILE *out, void *psd, dva_ctx *ctx);

/* The JSON document of `dva spectrum --json` and spectrum.json. */
json_t *dva_report_spectrum_json(const dva_spectrum_summary *s);

/* The readable report of `dva spectrum`. */
void dva_report_spectrum_text(const dva_spectrum_summary *s, FILE *out);

#endif
