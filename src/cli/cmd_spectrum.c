/* dva spectrum RECORDING: a tremor spectrum from a wrist recording. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dva/calibrate.h"
#include "dva/specfatigue.h"
#include "dva/io.h"
#include "dva/recording.h"
#include "dva/report.h"
#include "dva/spectrum.h"

void help_spectrum(FILE *out)
{
    fprintf(out,
        "usage: dva spectrum RECORDING [--columns LIST] [--time-column COL]\n"
        "                    [--rate HZ] [--from S] [--to S] [--band LO:HI]\n"
        "                    [--welch-seconds S] [--fit gaussian|lorentzian]\n"
        "                    [--calibrate PROBLEM --segment NAME]\n"
        "                    [--units deg/s|rad/s] [--json] [-o DIR]\n\n"
        "Estimates the tremor spectrum of a recording (a wrist gyroscope or\n"
        "accelerometer): the one-sided Welch PSD (Hann, 50 %% overlap) of the\n"
        "chosen columns, summed (the sensor's orientation does not matter), its\n"
        "peaks in the band with their half-power bandwidth, band rms and\n"
        "prominence (height over its floor: the higher of the median PSD within\n"
        "3 Hz and the lowest point before higher ground), and a verdict: \"clear\",\n"
        "\"weak\" (a significant peak, but voluntary movement dominates or the\n"
        "band's power sits at its edge) or \"none\" (no peak stands out of noise),\n"
        "with the reasons.\n\n"
        "RECORDING: CSV or whitespace-separated columns, with or without a\n"
        "header line; '#' lines are comments.\n"
        "  --columns LIST     names or 1-based indices, comma-separated\n"
        "                     (default: every column but the time column)\n"
        "  --time-column COL  the time column, seconds (default: the header's t\n"
        "                     or time...; \"none\" for none)\n"
        "  --rate HZ          sampling rate (default: from the time stamps, which\n"
        "                     must stay within 0.35 steps of a\n"
        "                     uniform grid)\n"
        "  --from S, --to S   keep from <= t < to, seconds of the time column\n"
        "  --band LO:HI       the tremor band, Hz (default 3:12)\n"
        "  --welch-seconds S  segment length (default: the shortest power of two\n"
        "                     resolving 0.1 Hz, halved until 8 averages or more)\n"
        "  --fit SHAPE        fit a Gaussian or Lorentzian to the tremor peak; its\n"
        "                     FWHM is bandwidth_hz of a problem-file excitation\n"
        "                     (an excitation line is printed; psd = \"spectrum.csv\";\n"
        "                     is the measured-shape alternative)\n"
        "  --calibrate PROBLEM  scale every excitation amplitude of PROBLEM by\n"
        "                     one factor so that the uncontrolled arm's segment\n"
        "                     --segment NAME turns with the recording's band rms\n"
        "                     (absolute angular velocity: a gyroscope's); writes\n"
        "                     DIR/calibrated.cfg. With --fit, every harmonic first\n"
        "                     becomes a band of the fitted shape and FWHM around\n"
        "                     its own frequency (random tremor, Dirlik fatigue)\n"
        "  --units U          the recording's unit for --calibrate: deg/s (default)\n"
        "                     or rad/s (angular velocity)\n"
        "  --json             print the JSON document (spectrum.json) on stdout\n"
        "  -o DIR             output directory (default results/<RECORDING without\n"
        "                     directory and extension>)\n\n"
        "Writes DIR/spectrum.csv (frequency_hz,psd: the PSD in unit^2/Hz, usable\n"
        "as psd = \"spectrum.csv\"; in a problem file), DIR/spectrum.json and\n"
        "DIR/spectrum.gp (rendered to .svg and .png when gnuplot is installed).\n");
}

typedef struct {
    const char *file, *dir, *calibrate, *segment;
    dva_recording_options rec;
    double lo, hi, welch_s, unit; /* unit: rad/s per recording unit */
    const char *units;
    int json, fit; /* fit: -1 none, else a dva_shape */
} spec_args;

/* "LO:HI" with 0 <= LO < HI. */
static int parse_band(const char *v, double *lo, double *hi)
{
    char a[64], b[64];
    const char *colon = v ? strchr(v, ':') : NULL;
    if (!colon || (size_t)(colon - v) >= sizeof a || strlen(colon + 1) >= sizeof b)
        return -1;
    memcpy(a, v, colon - v);
    a[colon - v] = '\0';
    strcpy(b, colon + 1);
    return dva_parse_double(a, lo) || dva_parse_double(b, hi) || *lo < 0
        || *hi <= *lo ? -1 : 0;
}

/* A number option that must be positive (or >= 0 when zero_ok). */
static int number_opt(int argc, char **argv, int *i, double *out, int zero_ok)
{
    const char *name = argv[*i], *v = cli_optarg(argc, argv, i);
    if (!v)
        return -1;
    if (dva_parse_double(v, out) || *out < 0 || (!zero_ok && *out == 0)) {
        cli_error("spectrum: %s: expected a %s number, found \"%s\"", name,
                  zero_ok ? "non-negative" : "positive", v);
        return -1;
    }
    return 0;
}

static int text_opt(int argc, char **argv, int *i, const char **out)
{
    return (*out = cli_optarg(argc, argv, i)) ? 0 : -1;
}

/* One option at argv[*i]: 0 taken, -1 error. */
static int take_option(int argc, char **argv, int *i, spec_args *a)
{
    const char *o = argv[*i], *v;
    if (strcmp(o, "--columns") == 0)
        return text_opt(argc, argv, i, &a->rec.columns);
    if (strcmp(o, "--time-column") == 0)
        return text_opt(argc, argv, i, &a->rec.time_column);
    if (strcmp(o, "--rate") == 0)
        return number_opt(argc, argv, i, &a->rec.rate_hz, 0);
    if (strcmp(o, "--from") == 0)
        return number_opt(argc, argv, i, &a->rec.from_s, 1);
    if (strcmp(o, "--to") == 0)
        return number_opt(argc, argv, i, &a->rec.to_s, 0);
    if (strcmp(o, "--welch-seconds") == 0)
        return number_opt(argc, argv, i, &a->welch_s, 0);
    if (strcmp(o, "-o") == 0)
        return text_opt(argc, argv, i, &a->dir);
    if (strcmp(o, "--calibrate") == 0)
        return text_opt(argc, argv, i, &a->calibrate);
    if (strcmp(o, "--segment") == 0)
        return text_opt(argc, argv, i, &a->segment);
    if (strcmp(o, "--band") == 0) {
        if (!(v = cli_optarg(argc, argv, i)))
            return -1;
        if (parse_band(v, &a->lo, &a->hi) == 0)
            return 0;
        cli_error("spectrum: --band: expected LO:HI in Hz with 0 <= LO < HI, "
                  "found \"%s\"", v);
        return -1;
    }
    if (strcmp(o, "--fit") == 0) {
        if (!(v = cli_optarg(argc, argv, i)))
            return -1;
        a->fit = dva_shape_find(v);
        if (a->fit == DVA_SHAPE_GAUSSIAN || a->fit == DVA_SHAPE_LORENTZIAN)
            return 0;
        cli_error("spectrum: --fit: expected gaussian or lorentzian, found "
                  "\"%s\"", v);
        return -1;
    }
    if (strcmp(o, "--units") == 0) {
        if (!(v = cli_optarg(argc, argv, i)))
            return -1;
        a->units = v;
        if (strcmp(v, "deg/s") == 0 || strcmp(v, "rad/s") == 0) {
            a->unit = strcmp(v, "deg/s") == 0 ? M_PI / 180.0 : 1.0;
            return 0;
        }
        cli_error("spectrum: --units: expected deg/s or rad/s, found \"%s\"", v);
        return -1;
    }
    cli_error("spectrum: unexpected argument \"%s\" (see dva spectrum --help)",
              o);
    return -1;
}

static int parse_args(int argc, char **argv, spec_args *a)
{
    memset(a, 0, sizeof *a);
    a->rec = dva_recording_defaults();
    a->lo = 3.0;
    a->hi = 12.0;
    a->unit = M_PI / 180.0;
    a->units = "deg/s";
    a->fit = -1;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0)
            a->json = 1;
        else if (argv[i][0] != '-' && !a->file)
            a->file = argv[i];
        else if (take_option(argc, argv, &i, a))
            return CLI_USAGE;
    }
    if (!a->file) {
        cli_error("spectrum: no recording given (see dva spectrum --help)");
        return CLI_USAGE;
    }
    if (!a->calibrate != !a->segment) {
        cli_error("spectrum: --calibrate and --segment go together");
        return CLI_USAGE;
    }
    return CLI_OK;
}

/* -o DIR, or results/<file without directory and extension>; created. */
static int output_dir(const spec_args *a, char *out, size_t n)
{
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (a->dir)
        snprintf(out, n, "%s", a->dir);
    else {
        const char *slash = strrchr(a->file, '/');
        const char *base = slash ? slash + 1 : a->file;
        const char *dot = strrchr(base, '.');
        int len = dot && dot != base ? (int)(dot - base) : (int)strlen(base);
        snprintf(out, n, "results/%.*s", len, base);
    }
    return dva_mkdirs(out, &ctx) ? cli_fail(&ctx) : CLI_OK;
}

/* All that one run holds; freed by run_free. */
typedef struct {
    dva_recording *rec;
    dva_psd *psd;
    dva_peaks peaks;
    dva_fit fit;
    dva_problem *prob;
    dva_spectrum_summary sum;
    char dir[DVA_PATH_MAX];
} spec_run;

static void run_free(spec_run *r)
{
    dva_recording_destroy(r->rec);
    dva_psd_destroy(r->psd);
    free(r->prob);
}

static dva_status estimate(const spec_args *a, spec_run *r, dva_ctx *ctx)
{
    dva_status st = dva_recording_read(a->file, &a->rec, &r->rec, ctx);
    if (st)
        return st;
    size_t seg = a->welch_s > 0
        ? (size_t)lround(a->welch_s * r->rec->rate_hz) : DVA_SPECTRUM_AUTO;
    if ((st = dva_spectrum_welch(r->rec->data, r->rec->n_columns,
                                 r->rec->n_samples, r->rec->rate_hz, seg,
                                 &r->psd, ctx)))
        return st;
    return dva_spectrum_peaks(r->psd, a->lo, a->hi, &r->peaks, ctx);
}

/* --fit: on the tremor peak only; a failed fit is a warning, not an end. */
static void fit_peak(const spec_args *a, spec_run *r)
{
    dva_spectrum_summary *s = &r->sum;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (a->fit < 0)
        return;
    if (r->peaks.tremor < 0) {
        dva_report_spectrum_warn(s, "--fit: no significant tremor peak to fit "
                                 "(verdict \"none\"); no excitation line");
        return;
    }
    if (dva_spectrum_fit(r->psd, &r->peaks.peak[r->peaks.tremor], a->fit,
                         &r->fit, &ctx)) {
        dva_report_spectrum_warn(s, "--fit: %s", dva_ctx_message(&ctx));
        return;
    }
    s->fit = &r->fit;
    if (r->peaks.verdict != DVA_TREMOR_CLEAR)
        dva_report_spectrum_warn(s, "--fit: the verdict is \"%s\": the fitted "
                                 "peak is real but the record mixes other "
                                 "motion (see the reasons)",
                                 dva_tremor_verdict_name(r->peaks.verdict));
}

static dva_status write_problem(FILE *f, void *arg, dva_ctx *ctx)
{
    return dva_problem_write(arg, f, ctx);
}

/* With --fit, the problem's tremor takes the fitted shape and width around
 * each of its own excitation frequencies (the arm's modes in the bundled
 * problems: the model's resonances stay where the tremor is driven) before
 * the amplitudes are calibrated; a measured-table harmonic keeps its table.
 * Beams are then judged by Dirlik, the method for random tremor. */
static void apply_fit(const dva_fit *fit, dva_problem *p)
{
    for (int i = 0; i < p->n_exc; i++)
        if (p->exc[i].shape != DVA_SHAPE_TABLE) {
            p->exc[i].shape = fit->shape;
            p->exc[i].bandwidth_hz = fit->fwhm_hz;
        }
    dva_spectral_method spectral;
    if (dva_specfatigue_method_find(p->fatigue_method, &spectral) != 0) {
        cli_note("spectrum: --calibrate: the fitted %.3g Hz %s band replaces the "
                 "problem's tones; its beams are judged by dirlik instead of %s",
                 fit->fwhm_hz, dva_shape_name(fit->shape), p->fatigue_method);
        dva_copy_text(p->fatigue_method, sizeof p->fatigue_method, "dirlik");
    }
}

/* --calibrate: the factor, the scaled problem written to DIR. */
static int calibrate(const spec_args *a, spec_run *r)
{
    dva_report_calibration *c = &r->sum.cal;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    int rc;
    if (!a->calibrate)
        return CLI_OK;
    if (!(r->prob = malloc(sizeof *r->prob))) {
        cli_error("out of memory");
        return CLI_FAIL;
    }
    if ((rc = cli_load(a->calibrate, r->prob)))
        return rc;
    int seg = dva_problem_segment(r->prob, a->segment);
    if (seg < 0) {
        cli_error("spectrum: --segment: no segment \"%s\" in %s", a->segment,
                  a->calibrate);
        return CLI_USAGE;
    }
    c->present = 1;
    c->units = a->units;
    dva_copy_text(c->problem, sizeof c->problem, a->calibrate);
    dva_copy_text(c->segment, sizeof c->segment, a->segment);
    cli_path(c->file, sizeof c->file, r->dir, "calibrated.cfg");
    if (r->sum.fit)
        apply_fit(r->sum.fit, r->prob);
    c->target_rad_s = r->peaks.band_rms * a->unit;
    if (dva_calibrate_factor(r->prob, seg, c->target_rad_s, &c->factor,
                             &c->model_rad_s, &ctx))
        return cli_fail(&ctx);
    dva_calibrate_scale(r->prob, c->factor);
    return dva_write_atomic(c->file, write_problem, r->prob, &ctx)
        ? cli_fail(&ctx) : CLI_OK;
}

static dva_status write_json(FILE *f, void *arg, dva_ctx *ctx)
{
    return dva_report_dump_json(arg, f, ctx);
}

/* spectrum.csv, spectrum.json, the plot; the report on stdout. */
static int report(const spec_args *a, spec_run *r)
{
    char csv[DVA_PATH_MAX + 16], js[DVA_PATH_MAX + 16], title[DVA_PATH_MAX + 32];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_plot_files plot;
    snprintf(title, sizeof title, "Tremor spectrum: %s", r->rec->path);
    cli_path(csv, sizeof csv, r->dir, "spectrum.csv");
    cli_path(js, sizeof js, r->dir, "spectrum.json");
    json_t *doc = dva_report_spectrum_json(&r->sum);
    int rc = CLI_OK;
    if (dva_write_atomic(csv, dva_report_psd_csv, r->psd, &ctx)
        || dva_write_atomic(js, write_json, doc, &ctx)
        || dva_plot_spectrum(csv, &r->peaks, r->sum.fit, title, &plot,
                             &ctx))
        rc = cli_fail(&ctx);
    for (int i = 0; i < r->sum.n_warn; i++)
        cli_warn("spectrum: %s", r->sum.warn[i]);
    if (!rc && a->json)
        rc = dva_report_dump_json(doc, stdout, &ctx) ? cli_fail(&ctx) : CLI_OK;
    else if (!rc)
        dva_report_spectrum_text(&r->sum, stdout);
    if (!rc) {
        cli_note("spectrum: wrote %s, %s", csv, js);
        cli_plot_note("spectrum", &plot);
    }
    json_decref(doc);
    return rc;
}

int cmd_spectrum(int argc, char **argv)
{
    spec_args a;
    spec_run r;
    memset(&r, 0, sizeof r);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    int rc = parse_args(argc, argv, &a);
    if (rc)
        return rc;
    if (estimate(&a, &r, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    r.sum.rec = r.rec;
    r.sum.psd = r.psd;
    r.sum.peaks = &r.peaks;
    r.sum.auto_segment = a.welch_s <= 0;
    fit_peak(&a, &r);
    dva_report_spectrum_check(&r.sum);
    if ((rc = output_dir(&a, r.dir, sizeof r.dir)) || (rc = calibrate(&a, &r)))
        goto done;
    int seg = r.prob ? dva_problem_segment(r.prob, a.segment) : -1;
    dva_report_spectrum_excitation(&r.sum, seg >= 0
                                   ? r.prob->arm.seg[seg].joint : "wrist");
    rc = report(&a, &r);
done:
    run_free(&r);
    return rc;
}
