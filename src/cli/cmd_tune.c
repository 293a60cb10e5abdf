/* dva tune FILE --absorber NAME [--target modeN|HZ] [--vary KEY]
 *          [--frequency pendulum|dunkerley] [-o OUT.cfg] */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dva/io.h"

void help_tune(FILE *out)
{
    fprintf(out,
        "usage: dva tune FILE --absorber NAME [--target modeN|HZ]\n"
        "                [--vary KEY] [--frequency pendulum|dunkerley]\n"
        "                [--set KEY=VALUE]... [-o OUT.cfg]\n\n"
        "Solves (GSL Brent, bracketed by the geometry) for one dimension of a\n"
        "beam-form absorber that puts its frequency on a target, prints the\n"
        "value, and with -o writes the tuned problem file. Exit status 1 when\n"
        "the target cannot be reached within the geometry.\n\n"
        "  --absorber NAME   the absorber to tune (required)\n"
        "  --target T        modeN (N-th natural frequency of the arm alone) or a\n"
        "                    frequency in Hz (default: the arm mode nearest the\n"
        "                    absorber's present frequency)\n"
        "  --vary KEY        mass_position (default), beam.width, beam.length or\n"
        "                    beam.thickness\n"
        "  --frequency F     pendulum: sqrt(k_a/(m a^2)) (default, the frequency the\n"
        "                    dynamics uses); dunkerley: eq. (21) with the beam mode\n"
        "                    (the paper's way)\n"
        "  -o FILE           write the tuned problem (atomically): FILE's text\n"
        "                    with the tuned value and the --set values rewritten\n"
        "                    in place, comments and layout kept (the whole\n"
        "                    problem, without comments, when one of them is not\n"
        "                    written in FILE itself)\n\n"
        "Prints the tuned design's fatigue and yield factors of every beam and\n"
        "warns when one is below 1: tuning moves the frequency, not the stress.\n");
}

typedef struct {
    const char *file, *absorber, *target, *vary, *freq, *out;
    dva_override set[CLI_MAX_SET];
    int n_set;
} tune_args;

static int parse_args(int argc, char **argv, tune_args *a)
{
    memset(a, 0, sizeof *a);
    a->vary = "mass_position";
    a->freq = "pendulum";
    for (int i = 1; i < argc; i++) {
        const char **slot = NULL;
        int took = cli_take_set(argc, argv, &i, a->set, &a->n_set);
        if (took < 0)
            return CLI_USAGE;
        if (took)
            continue;
        if (strcmp(argv[i], "--absorber") == 0) slot = &a->absorber;
        else if (strcmp(argv[i], "--target") == 0) slot = &a->target;
        else if (strcmp(argv[i], "--vary") == 0) slot = &a->vary;
        else if (strcmp(argv[i], "--frequency") == 0) slot = &a->freq;
        else if (strcmp(argv[i], "-o") == 0) slot = &a->out;
        if (slot) {
            if (!(*slot = cli_optarg(argc, argv, &i)))
                return CLI_USAGE;
        } else if (argv[i][0] == '-' || a->file) {
            cli_error("tune: unexpected argument \"%s\" (see dva tune --help)",
                      argv[i]);
            return CLI_USAGE;
        } else
            a->file = argv[i];
    }
    if (!a->file || !a->absorber) {
        cli_error("tune: expected FILE and --absorber NAME (see dva tune --help)");
        return CLI_USAGE;
    }
    if (strcmp(a->freq, "pendulum") && strcmp(a->freq, "dunkerley")) {
        cli_error("tune: --frequency: expected pendulum or dunkerley, found \"%s\"",
                  a->freq);
        return CLI_USAGE;
    }
    return CLI_OK;
}

/* The target in Hz: "modeN", a number, or the nearest arm mode. */
static int target_hz(const dva_problem *p, const char *t, double now_hz,
                     double *hz, char *label, size_t n)
{
    double arm[DVA_MAX_SEGMENTS];
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_arm_frequencies(p, arm, &ctx))
        return cli_fail(&ctx);
    long mode = 0;
    if (!t) {
        for (int j = 1; j < p->arm.n_segments; j++)
            if (fabs(arm[j] - now_hz) < fabs(arm[mode] - now_hz))
                mode = j;
        mode++;
    } else if (strncmp(t, "mode", 4) == 0) {
        if (dva_parse_int(t + 4, 1, p->arm.n_segments, &mode)) {
            cli_error("tune: --target: expected mode1 to mode%d, found \"%s\"",
                      p->arm.n_segments, t);
            return CLI_USAGE;
        }
    } else if (dva_parse_double(t, hz) || !(*hz > 0)) {
        cli_error("tune: --target: expected modeN or a frequency in Hz > 0, "
                  "found \"%s\"", t);
        return CLI_USAGE;
    }
    if (mode)
        *hz = arm[mode - 1];
    if (mode)
        snprintf(label, n, "mode%ld", mode);
    else
        snprintf(label, n, "%.6g Hz", *hz);
    return CLI_OK;
}

/* Where the varied key may go: the block stays on the beam, the beam on
 * its host; widths and thicknesses within physical extremes. */
static void bracket(const dva_problem *p, const dva_absorber *a,
                    const char *key, double *lo, double *hi)
{
    double half = a->tip_length / 2;
    *lo = 1e-5;
    *hi = 1.0;
    if (strcmp(key, "mass_position") == 0) {
        *lo = half;
        *hi = a->beam_length - half;
    } else if (strcmp(key, "beam.length") == 0) {
        *lo = a->mass_position + half;
        *hi = p->arm.seg[a->segment].length - a->position;
    } else if (strcmp(key, "beam.thickness") == 0)
        *hi = 0.01;
}

static dva_status write_problem(FILE *f, void *arg, dva_ctx *ctx)
{
    return dva_problem_write(arg, f, ctx);
}

static dva_status write_text(FILE *f, void *arg, dva_ctx *ctx)
{
    return fputs(arg, f) < 0 ? dva_fail(ctx, DVA_EIO, "write error") : DVA_OK;
}

/* Write the tuned problem to a.out: the input file with the tuned value
 * and the --set values rewritten in place (its comments and layout kept),
 * or, when one of them is not written in the file itself, the whole
 * problem as dva_problem_write has it (with a note saying so). */
static int write_tuned(const tune_args *a, const dva_problem *p,
                       dva_absorber *ab)
{
    dva_override ov[CLI_MAX_SET + 1];
    char key[256], v[DVA_REAL_TEXT_MAX];
    memcpy(ov, a->set, sizeof a->set[0] * (size_t)a->n_set);
    snprintf(key, sizeof key, "absorbers.%s.%s", ab->name, a->vary);
    ov[a->n_set] = (dva_override){key,
        dva_format_double(v, *dva_absorber_field(ab, a->vary), 1)};
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    char *text = NULL;
    int rc = cli_output_file(a->out);
    if (rc)
        return rc;
    if (dva_problem_edit(a->file, ov, a->n_set + 1, &text, &ctx)) {
        cli_note("tune: %s; %s gets the whole problem, without the file's "
                 "comments", dva_ctx_message(&ctx), a->out);
        dva_ctx_init(&ctx);
    }
    if (text ? dva_write_atomic(a->out, write_text, text, &ctx)
             : dva_write_atomic(a->out, write_problem, (void *)p, &ctx))
        rc = cli_fail(&ctx);
    free(text);
    return rc;
}

/* The tuned design's fatigue and yield factors of every beam, warning
 * below 1 (tuning moves the frequency, not the stress). */
static int print_factors(const dva_problem *p)
{
    dva_analysis *an = dva_analysis_create();
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!an) {
        cli_error("out of memory");
        return CLI_FAIL;
    }
    int rc = dva_analysis_run(p, an, &ctx) ? cli_fail(&ctx) : CLI_OK;
    for (int i = 0; !rc && i < p->n_abs; i++) {
        const dva_absorber_result *r = &an->abs[i];
        if (!r->has_beam)
            continue;
        printf("# %s: fatigue SF %.3f (%s), yield SF %.3f\n", p->abs[i].name,
               r->fatigue_sf, p->fatigue_method, r->yield_sf);
        static const char *const kind[] = {"fatigue", "yield"};
        const double sf[] = {r->fatigue_sf, r->yield_sf};
        for (int k = 0; k < 2; k++)
            if (sf[k] < 1)
                cli_warn("tune: %s of the tuned design has a %s factor of %.3f "
                         "(below 1)", p->abs[i].name, kind[k], sf[k]);
    }
    dva_analysis_destroy(an);
    return rc;
}

int cmd_tune(int argc, char **argv)
{
    tune_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc)
        return rc;
    dva_problem *p = malloc(sizeof *p);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!p) {
        cli_error("out of memory");
        return CLI_FAIL;
    }
    if ((rc = cli_load_with(a.file, a.set, a.n_set, p)))
        goto done;
    int i = dva_problem_absorber(p, a.absorber);
    if (i < 0 || p->abs[i].form != DVA_ABSORBER_BEAM) {
        cli_error("tune: --absorber: expected a beam-form absorber of %s, found "
                  "\"%s\"", a.file, a.absorber);
        rc = CLI_USAGE;
        goto done;
    }
    dva_absorber *ab = &p->abs[i];
    dva_tune_frequency kind = a.freq[0] == 'd' ? DVA_TUNE_DUNKERLEY : DVA_TUNE_PENDULUM;
    double hz = 0, lo, hi;
    char label[64];
    if ((rc = target_hz(p, a.target, dva_absorber_frequency_hz(ab, p->mat, kind),
                        &hz, label, sizeof label)))
        goto done;
    bracket(p, ab, a.vary, &lo, &hi);
    if (dva_absorber_tune(ab, p->mat, a.vary, lo, hi, hz, kind, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    dva_pendulum q;
    dva_absorber_pendulum(ab, p->mat, &q);
    char v[DVA_REAL_TEXT_MAX];
    printf("%s %s = %s m\n", ab->name, a.vary,
           dva_format_double(v, *dva_absorber_field(ab, a.vary), 0));
    printf("# %s frequency %.10g Hz on target %s (%.10g Hz); pendulum: m = %.6g "
           "kg, a = %.6g m, k_a = %.6g N m/rad\n", a.freq,
           dva_absorber_frequency_hz(ab, p->mat, kind), label, hz, q.mass, q.arm,
           q.stiffness);
    rc = print_factors(p);
    if (!rc && a.out)
        rc = write_tuned(&a, p, ab);
done:
    free(p);
    return rc;
}
