/* dva analyze FILE [--json] */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dva/analysis.h"
#include "dva/report.h"

void help_analyze(FILE *out)
{
    fprintf(out,
        "usage: dva analyze FILE [--json] [--set KEY=VALUE]...\n"
        "                   [--angles NAME=PEAK_DEG:MIN_DEG]...\n\n"
        "Evaluates the design in FILE: natural frequencies of the arm alone and\n"
        "with the absorbers, the steady-state tremor at every joint with and\n"
        "without them (peak = sum of harmonic amplitudes) and the reduction\n"
        "(Gebai 2016 eq. 39), and per absorber its parameters, own frequency,\n"
        "angle, beam stresses, fatigue and yield safety factors and life.\n\n"
        "Random tremor (a harmonic with bandwidth_hz > 0 or psd): the figures\n"
        "are spectral, exact (closed form over the complex modes): rms is the\n"
        "standard deviation, peak the expected maximum over random.duration_s\n"
        "(Davenport), with the zero up-crossing rate; reductions are given on\n"
        "both. Beams are judged by fatigue.method (dirlik by default, or\n"
        "narrow-band): fatigue SF is the factor on the stress that brings the\n"
        "life to fatigue.design_life_hours, yield SF is Sy over the expected\n"
        "maximum stress over that life.\n\n"
        "fatigue.method = rainflow (tones or bands): each beam's steady clamp\n"
        "stress over fatigue.duration_s (600 s; under bands a seed-1\n"
        "realisation) counted by rainflow, Miner with Goodman per cycle: life,\n"
        "damage per hour, and fatigue SF the factor on the stress for the\n"
        "design life. Slow (seconds under bands); --angles judges a given\n"
        "swing fully reversed.\n\n"
        "  --json            print one JSON document on stdout instead of the report;\n"
        "                    an infinite figure (life at or below the endurance\n"
        "                    limit) is the string \"infinite\", null means not\n"
        "                    applicable (no beam, no S-N line)\n"
        "  --set KEY=VALUE   override a key of FILE (dotted path, list entries by\n"
        "                    index or name:\n"
        "                    absorbers.absorber1.pendulum.beta=0.002; a group\n"
        "                    the file lacks is made: gravity.direction_deg=0)\n"
        "  --angles NAME=P:M judge absorber NAME's beam at a swing of peak P and\n"
        "                    envelope minimum M degrees (a published or measured\n"
        "                    swing) instead of the computed one\n");
}

typedef struct {
    char name[DVA_NAME_MAX];
    double peak_deg, min_deg;
} given_angles;

/* "absorber1=61.45:42.97": 0 on success, -1 when malformed. */
static int parse_angles(const char *arg, given_angles *g)
{
    const char *eq = strchr(arg, '=');
    const char *colon = eq ? strchr(eq, ':') : NULL;
    char peak[64], low[64];
    if (!eq || !colon || eq == arg || (size_t)(eq - arg) >= sizeof g->name
        || (size_t)(colon - eq - 1) >= sizeof peak || strlen(colon + 1) >= sizeof low)
        return -1;
    memcpy(g->name, arg, eq - arg);
    g->name[eq - arg] = '\0';
    memcpy(peak, eq + 1, colon - eq - 1);
    peak[colon - eq - 1] = '\0';
    strcpy(low, colon + 1);
    if (dva_parse_double(peak, &g->peak_deg) || dva_parse_double(low, &g->min_deg)
        || g->min_deg < 0 || g->peak_deg < g->min_deg)
        return -1;
    return 0;
}

/* Re-judge the absorbers named in --angles at the given swing. */
static int apply_angles(const dva_problem *p, dva_analysis *a,
                        const given_angles *g, int n)
{
    const double rad = M_PI / 180.0;
    double top = 0.0;
    for (int k = 0; k < a->resp.n_freq; k++)
        top = fmax(top, a->exc_hz[k]);
    for (int k = 0; k < n; k++) {
        int i = dva_problem_absorber(p, g[k].name);
        if (i < 0) {
            cli_error("analyze: --angles: no absorber \"%s\" in %s", g[k].name,
                      p->path);
            return CLI_USAGE;
        }
        dva_absorber_result *r = &a->abs[i];
        double start_up = r->transient_peak; /* judge resets the figures */
        dva_analysis_judge(p, i, &r->pend, g[k].peak_deg * rad,
                           g[k].min_deg * rad, r->dominant_hz, top, r);
        dva_analysis_transient(p, i, start_up, r);
    }
    return CLI_OK;
}

int cmd_analyze(int argc, char **argv)
{
    const char *file = NULL;
    int json = 0, rc, n_set = 0, n_ang = 0, took;
    dva_override set[CLI_MAX_SET];
    given_angles ang[DVA_MAX_ABSORBERS];
    for (int i = 1; i < argc; i++) {
        if ((took = cli_take_set(argc, argv, &i, set, &n_set)) != 0) {
            if (took < 0)
                return CLI_USAGE;
        } else if (strcmp(argv[i], "--angles") == 0) {
            const char *v = cli_optarg(argc, argv, &i);
            if (!v || n_ang >= DVA_MAX_ABSORBERS || parse_angles(v, &ang[n_ang++])) {
                cli_error("analyze: --angles: expected NAME=PEAK_DEG:MIN_DEG with "
                          "0 <= MIN <= PEAK, found \"%s\"", v ? v : "");
                return CLI_USAGE;
            }
        } else if (strcmp(argv[i], "--json") == 0)
            json = 1;
        else if (argv[i][0] == '-' || file) {
            cli_error("analyze: unexpected argument \"%s\" (see dva analyze "
                      "--help)", argv[i]);
            return CLI_USAGE;
        } else
            file = argv[i];
    }
    if (!file) {
        cli_error("analyze: no problem file given (see dva analyze --help)");
        return CLI_USAGE;
    }
    dva_problem *p = dva_problem_create();
    dva_analysis *a = dva_analysis_create();
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!p || !a) {
        rc = CLI_FAIL;
        cli_error("out of memory");
        goto done;
    }
    if ((rc = cli_load_with(file, set, n_set, p)))
        goto done;
    if (dva_analysis_run(p, a, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    if ((rc = apply_angles(p, a, ang, n_ang)))
        goto done;
    for (int k = 0; k < a->n_warn; k++)
        cli_warn("%s", a->warn[k]);
    for (int i = 0; i < a->sys.n_abs; i++)
        for (int k = 0; k < a->abs[i].n_warn; k++)
            cli_warn("%s: %s", p->abs[i].name, a->abs[i].warn[k]);
    if (json) {
        char *text = dva_report_analysis_string(p, a);
        rc = text && fputs(text, stdout) != EOF ? CLI_OK : CLI_FAIL;
        if (rc)
            cli_error("analyze: cannot write the JSON document");
        free(text);
    } else {
        dva_report_analysis_text(p, a, stdout);
    }
done:
    dva_analysis_destroy(a);
    dva_problem_destroy(p);
    return rc;
}
