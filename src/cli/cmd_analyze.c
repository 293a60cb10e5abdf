/* dva analyze FILE [--json] */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "dva/analysis.h"
#include "dva/report.h"

void help_analyze(FILE *out)
{
    fprintf(out,
        "usage: dva analyze FILE [--json]\n\n"
        "Evaluates the design in FILE: natural frequencies of the arm alone and\n"
        "with the absorbers, the steady-state tremor at every joint with and\n"
        "without them (peak = sum of harmonic amplitudes) and the reduction\n"
        "(Gebai 2016 eq. 39), and per absorber its parameters, own frequency,\n"
        "angle, beam stresses, fatigue and yield safety factors and life.\n\n"
        "  --json   print one JSON document on stdout instead of the report\n");
}

int cmd_analyze(int argc, char **argv)
{
    const char *file = NULL;
    int json = 0, rc;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0)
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
    dva_problem *p = malloc(sizeof *p);
    dva_analysis *a = malloc(sizeof *a);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (!p || !a) {
        rc = CLI_FAIL;
        cli_error("out of memory");
        goto done;
    }
    if ((rc = cli_load(file, p)))
        goto done;
    if (dva_analysis_run(p, a, &ctx)) {
        rc = cli_fail(&ctx);
        goto done;
    }
    for (int i = 0; i < a->sys.n_abs; i++)
        for (int k = 0; k < a->abs[i].n_warn; k++)
            cli_warn("%s: %s", p->abs[i].name, a->abs[i].warn[k]);
    if (json) {
        json_t *doc = dva_report_analysis_json(p, a);
        rc = dva_report_dump_json(doc, stdout, &ctx) ? cli_fail(&ctx) : CLI_OK;
        json_decref(doc);
    } else {
        dva_report_analysis_text(p, a, stdout);
    }
done:
    free(a);
    free(p);
    return rc;
}
