/* Unit tests for dva/problem.h: the problem-file parser.
 *
 * Table-driven. A valid base problem (the structure of
 * problems/gebai2016-dual.cfg, and a physical beam + tip variant) is mutated
 * by exact string edits, one rule per case; each rejected case checks the
 * status (DVA_EINPUT) and the message "t.cfg:LINE: KEY.PATH: ... expected
 * ..., found ...": the key path, the line (computed from the mutated text,
 * not hard-coded), the word "expected" and the value found. Accepted
 * mutations check the parsed values.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <dirent.h>

#include <gsl/gsl_errno.h>

#include "dva/problem.h"
#include "dva/response.h"

#include "testutil.h"

#ifndef DVA_SOURCE_ROOT
#define DVA_SOURCE_ROOT "."
#endif

#define PI 3.14159265358979323846

/* ---- the base problems ------------------------------------------------- */

#define L_NAME "name = \"base\";\n"
#define L_DESC "description = \"test problem\";\n"
#define L_FORM "  formulation = \"gebai2016\";\n"
#define L_POSTURE "  posture_deg = [0.0, 90.0, 0.0];\n"
#define SEG0 "    { name = \"upper_arm\"; joint = \"shoulder\"; mass = 2.070; inertia = 0.0228; length = 0.34280; com = 0.14946; },\n"
#define SEG1_BODY "    { name = \"forearm\";   joint = \"elbow\";    mass = 1.160; inertia = 0.0082; length = 0.31113; com = 0.13379; }"
#define SEG1 SEG1_BODY ",\n"
#define SEG2 "    { name = \"palm\";      joint = \"wrist\";    mass = 0.540; inertia = 0.0012; length = 0.16559; com = 0.08379; }\n"
#define SEGS "  segments = (\n" SEG0 SEG1 SEG2 "  );\n"
#define MUS0 "    { name = \"shoulder\"; spans = [\"shoulder\"];          stiffness = 180.0; beta = 0.002; },\n"
#define MUS1 "    { name = \"elbow\";    spans = [\"elbow\"];             stiffness = 70.0;  beta = 0.002; },\n"
#define MUS2_BODY "    { name = \"biceps\";   spans = [\"shoulder\", \"elbow\"]; stiffness = 40.0;  beta = 0.002; }"
#define MUS2 MUS2_BODY ",\n"
#define MUS3 "    { name = \"wrist\";    spans = [\"wrist\"];             stiffness = 10.0;  beta = 0.001; }\n"
#define MUSCLES "  muscles = (\n" MUS0 MUS1 MUS2 MUS3 "  );\n"
#define ARM "arm = {\n" L_FORM L_POSTURE SEGS MUSCLES "};\n"
#define EXC0 "  { joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode1\"; },\n"
#define EXC1 "  { joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\"; },\n"
#define EXC2 "  { joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\"; },\n"
#define EXC3 "  { joint = \"elbow\";    amplitude = 1.0; frequency = \"mode2\"; }\n"
#define EXC "excitation = (\n" EXC0 EXC1 EXC2 EXC3 ");\n"
#define DEVICE "device = { segment = \"forearm\"; position = 0.2007; mass = 0.052; };\n"
#define ABS0A "  { name = \"absorber1\"; segment = \"forearm\"; position = 0.2007;\n"
#define ABS0B "    pendulum = { mass = 0.105239; arm = 0.0776; stiffness = 0.3184; beta = 0.0002; }; },\n"
#define ABS1A "  { name = \"absorber2\"; segment = \"forearm\"; position = 0.2007;\n"
#define ABS1B "    pendulum = { mass = 0.085044; arm = 0.0531; stiffness = 0.2662; beta = 0.0002; }; }\n"
#define ABSORBERS "absorbers = (\n" ABS0A ABS0B ABS1A ABS1B ");\n"

/* Pendulum absorbers, as in problems/gebai2016-dual.cfg. */
static const char PEND[] = L_NAME L_DESC ARM EXC DEVICE ABSORBERS;

#define MAT0 "  { name = \"steel301\"; E = 189.6e9; density = 7800.0; Sut = 1379e6; Sy = 1138e6; surface = \"machined\"; reliability = 0.90; },\n"
#define MAT1 "  { name = \"copper\"; density = 8900.0; }\n"
#define MATERIALS "materials = (\n" MAT0 MAT1 ");\n"
#define FATIGUE "fatigue = { method = \"fully-reversed\"; };\n"
#define BEAM_A "  { name = \"beam1\"; segment = \"forearm\"; position = 0.2007;\n"
#define BEAM_B "    beam = { material = \"steel301\"; length = 0.090; width = 0.024; thickness = 0.0003; };\n"
#define BEAM_C "    tip = { material = \"copper\"; length = 0.0224; width = 0.023; height = 0.023; };\n"
#define BEAM_D "    mass_position = 0.0776;\n"
#define BEAM_E "    beta = 0.0002; }\n"
#define BEAM_ABS "absorbers = (\n" BEAM_A BEAM_B BEAM_C BEAM_D BEAM_E ");\n"

/* One physical absorber (steel beam, copper block). */
static const char BEAM[] = L_NAME L_DESC ARM EXC DEVICE MATERIALS FATIGUE
    BEAM_ABS;

/* A beam absorber and a pendulum one, with an optimize and a pareto block
 * using every key (each on a line of its own). */
#define OPT_ABS "absorbers = (\n" BEAM_A BEAM_B BEAM_C BEAM_D "    beta = 0.0002; },\n" \
    ABS1A ABS1B ");\n"
#define OPT_OBJ "  objective = { joint = \"wrist\"; measure = \"peak\"; };\n"
#define OPT_BAND "  band = { half_width_hz = 0.3; points = 13; };\n"
#define OPT_VAR0 "    { absorber = \"beam1\"; key = \"mass_position\"; min = 0.0112; max = 0.0788; },\n"
#define OPT_VAR1 "    { absorber = \"beam1\"; key = \"beta\"; min = 0.0002; max = 0.05; },\n"
#define OPT_VAR2 "    { absorber = \"absorber2\"; key = \"pendulum.stiffness\"; min = 0.1; max = 0.5; }\n"
#define OPT_VARS "  variables = (\n" OPT_VAR0 OPT_VAR1 OPT_VAR2 "  );\n"
#define OPT_CONS "  constraints = { fatigue_sf_min = 1.5; yield_sf_min = 1.25; max_angle_deg = 30.0; max_added_mass = 0.5; beam_mode_ratio_min = 5.0; transient_yield_sf_min = 2.0; };\n"
#define OPT_SEARCH "  algorithm = \"LN_COBYLA\";\n  starts = 8;\n  seed = 3;\n" \
    "  max_evaluations = 1000;\n  xtol_rel = 1e-6;\n"
#define OPTIMIZE "optimize = {\n" OPT_OBJ OPT_BAND OPT_VARS OPT_CONS OPT_SEARCH "};\n"
#define PARETO "pareto = { constraint = \"fatigue_sf_min\"; from = 1.0; to = 3.0; points = 5; };\n"

static const char OPT[] = L_NAME L_DESC ARM EXC DEVICE MATERIALS FATIGUE
    OPT_ABS OPTIMIZE PARETO;

/* ---- helpers ----------------------------------------------------------- */

typedef struct {
    const char *from, *to;
} edit;

#define MAX_EDITS 6

/* text with each edit applied in turn; every `from` must occur exactly
 * once (so the table cannot silently edit the wrong place). */
static int first_edit_line; /* line where ed[0] was applied */

static char *apply_edits(const char *base, const edit *ed)
{
    first_edit_line = 0;
    char *text = strdup(base);
    assert_non_null(text);
    for (int i = 0; i < MAX_EDITS && ed[i].from; i++) {
        char *at = strstr(text, ed[i].from);
        if (!at || strstr(at + 1, ed[i].from))
            fail_msg("table error: edit %d `%s` occurs %s", i, ed[i].from,
                     at ? "more than once" : "nowhere");
        size_t nf = strlen(ed[i].from), nt = strlen(ed[i].to);
        size_t pre = (size_t)(at - text), post = strlen(at + nf);
        if (i == 0) {
            first_edit_line = 1;
            for (const char *c = text; c < at; c++)
                first_edit_line += *c == '\n';
        }
        char *out = malloc(pre + nt + post + 1);
        assert_non_null(out);
        memcpy(out, text, pre);
        memcpy(out + pre, ed[i].to, nt);
        memcpy(out + pre + nt, at + nf, post + 1);
        free(text);
        text = out;
    }
    return text;
}

/* 1-based line of the nth (0-based) occurrence of needle; 0 if absent. */
static int line_of(const char *text, const char *needle, int nth)
{
    const char *at = strstr(text, needle);
    for (; at && nth > 0; nth--)
        at = strstr(at + 1, needle);
    if (!at)
        return 0;
    int line = 1;
    for (const char *c = text; c < at; c++)
        line += *c == '\n';
    return line;
}

static dva_problem prob; /* large: static */

static dva_status parse(const char *text, dva_ctx *ctx)
{
    dva_ctx_init(ctx);
    return dva_problem_parse(text, "t.cfg", &prob, ctx);
}

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("got %.17g, want %.17g (tol %.3g)", got, want, tol);
}

/* ---- rejected mutations ------------------------------------------------ */

/* Anchor meaning "the root group": a missing top-level key has no line of
 * its own and the parser reports line 0. */
#define AT_ROOT "\001root"

typedef struct {
    const char *name;
    const char *base;
    edit ed[MAX_EDITS];
    const char *path;   /* key path: the message reads "t.cfg:LINE: PATH: " */
    const char *anchor; /* text on the reported line; NULL: where ed[0]
                           was applied (later edits must not move it) */
    int nth;            /* which occurrence of anchor */
    const char *expect; /* substring after "expected" (NULL: not checked) */
    const char *found;  /* substring after "found" (NULL: not checked) */
} bad_case;

#define E1(f, t) {{f, t}}

static const bad_case bad_cases[] = {
    /* -- issue 13: text jansson would refuse, nothing to reduce, moments
     *    no body makes -- */
    {"non-UTF-8 byte in an absorber name", PEND,
     E1("name = \"absorber1\"", "name = \"abs\377\""), "absorbers[0].name",
     NULL, 0, "UTF-8", "0xFF"},
    {"overlong UTF-8 in the problem name", PEND,
     E1(L_NAME, "name = \"t\300\257\";\n"), "name", NULL, 0, "UTF-8", "0xC0"},
    {"UTF-16 surrogate in a joint name", PEND,
     E1("joint = \"wrist\"", "joint = \"wr\355\240\200\""),
     "arm.segments[2].joint", NULL, 0, "UTF-8", "0xED"},
    {"all excitation amplitudes zero", PEND,
     E1(EXC, "excitation = ( { joint = \"shoulder\"; amplitude = 0.0; "
        "frequency = \"mode1\"; }, { joint = \"elbow\"; amplitude = 0; "
        "frequency = 4.0; } );\n"),
     "excitation", NULL, 0, "non-zero amplitude", "all zero"},
    {"excitation amplitude beyond a body's moments", PEND,
     E1("\"elbow\";    amplitude = 1.0; frequency = \"mode1\";",
        "\"elbow\";    amplitude = 1e300; frequency = \"mode1\";"),
     "excitation[2].amplitude", NULL, 0, "at most 1000 N m", "1e+300"},
    /* -- unknown keys (typos) at every level -- */
    {"unknown key at root", PEND, E1(L_NAME, L_NAME "nmae = \"typo\";\n"),
     "nmae", "nmae", 0, "excitation", NULL},
    {"unknown key in arm", PEND,
     E1("formulation = \"gebai2016\";", "formulation = \"gebai2016\"; formulaton = 1;"),
     "arm.formulaton", NULL, 0, "posture_deg", NULL},
    {"unknown key in segment", PEND,
     E1("com = 0.13379;", "com = 0.13379; colour = 1;"),
     "arm.segments[1].colour", NULL, 0, "inertia", NULL},
    {"unknown key in muscle", PEND,
     E1("stiffness = 70.0;", "stiffness = 70.0; stifness = 1.0;"),
     "arm.muscles[1].stifness", NULL, 0, "spans", NULL},
    {"unknown key in excitation", PEND,
     E1("\"elbow\";    amplitude = 1.0; frequency = \"mode1\";",
        "\"elbow\";    amplitude = 1.0; frequency = \"mode1\"; phase = 0.0;"),
     "excitation[2].phase", NULL, 0, "phase_deg", NULL},
    {"unknown key in device", PEND,
     E1("mass = 0.052;", "mass = 0.052; mas = 1.0;"),
     "device.mas", NULL, 0, "position", NULL},
    {"unknown key in absorber", PEND,
     E1("name = \"absorber2\";", "name = \"absorber2\"; colour = \"red\";"),
     "absorbers[1].colour", NULL, 0, "pendulum", NULL},
    {"unknown key in pendulum", PEND,
     E1("mass = 0.085044;", "mass = 0.085044; length = 1.0;"),
     "absorbers[1].pendulum.length", NULL, 0, "stiffness", NULL},
    {"beam-form key in a pendulum absorber", PEND,
     E1("name = \"absorber2\";", "name = \"absorber2\"; mass_position = 0.05;"),
     "absorbers[1].mass_position", NULL, 0, "pendulum", NULL},
    {"unknown key in material", BEAM,
     E1("density = 8900.0;", "density = 8900.0; colour = 1;"),
     "materials[1].colour", NULL, 0, "endurance_limit", NULL},
    {"unknown key in beam", BEAM,
     E1("thickness = 0.0003;", "thickness = 0.0003; depth = 1.0;"),
     "absorbers[0].beam.depth", NULL, 0, "thickness", NULL},
    {"unknown key in tip", BEAM,
     E1("height = 0.023;", "height = 0.023; depth = 0.1;"),
     "absorbers[0].tip.depth", NULL, 0, "height", NULL},
    {"tip with both material and mass", BEAM,
     E1("height = 0.023;", "height = 0.023; mass = 0.1;"),
     "absorbers[0].tip.material", "tip = {", 0, "mass", NULL},
    {"unknown key in fatigue", BEAM,
     E1("method = \"fully-reversed\";", "method = \"fully-reversed\"; cycles = 1;"),
     "fatigue.cycles", NULL, 0, "method", NULL},

    /* -- wrong types -- */
    {"string where a number is expected", PEND,
     E1("mass = 2.070", "mass = \"heavy\""),
     "arm.segments[0].mass", NULL, 0, "number", "\"heavy\""},
    {"boolean where a number is expected", PEND,
     E1("stiffness = 180.0", "stiffness = true"),
     "arm.muscles[0].stiffness", NULL, 0, "number", "true"},
    {"number where a string is expected (root name)", PEND,
     E1("name = \"base\";", "name = 7;"), "name", NULL, 0, "string", "7"},
    {"number where a string is expected (segment name)", PEND,
     E1("name = \"forearm\";", "name = 2.5;"),
     "arm.segments[1].name", NULL, 0, "string", "2.5"},
    {"number where a string is expected (formulation)", PEND,
     E1("formulation = \"gebai2016\"", "formulation = 3"),
     "arm.formulation", NULL, 0, "string", "3"},
    {"empty string name", PEND, E1("name = \"base\";", "name = \"\";"),
     "name", NULL, 0, "non-empty string", "\"\""},
    {"group where an array is expected (spans)", PEND,
     E1("spans = [\"elbow\"]", "spans = { j = \"elbow\"; }"),
     "arm.muscles[1].spans", NULL, 0, "array", "a group"},
    {"string where an array is expected (spans)", PEND,
     E1("spans = [\"elbow\"]", "spans = \"elbow\""),
     "arm.muscles[1].spans", NULL, 0, "array", "\"elbow\""},
    {"group where a list is expected (excitation)", PEND,
     E1(EXC, "excitation = { joint = \"shoulder\"; };\n"),
     "excitation", NULL, 0, "list", "a group"},
    {"group where a list is expected (segments)", PEND,
     E1(SEGS, "  segments = { name = \"upper_arm\"; };\n"),
     "arm.segments", NULL, 0, "list", "a group"},
    {"array where a list is expected (absorbers)", PEND,
     E1(ABSORBERS, "absorbers = [1.0, 2.0];\n"),
     "absorbers", NULL, 0, "list", "an array"},
    {"list where a group is expected (device)", PEND,
     E1(DEVICE, "device = ( { segment = \"forearm\"; } );\n"),
     "device", NULL, 0, "group", "a list"},
    {"list where a group is expected (pendulum)", PEND,
     E1("pendulum = { mass = 0.085044; arm = 0.0531; stiffness = 0.2662; beta = 0.0002; };",
        "pendulum = ( 1.0 );"),
     "absorbers[1].pendulum", NULL, 0, "group", "a list"},
    {"number where a group is expected (beam)", BEAM,
     E1(BEAM_B, "    beam = 2.5;\n"),
     "absorbers[0].beam", NULL, 0, "group", "2.5"},
    {"list element that is not a group", PEND,
     E1(EXC, "excitation = ( 2.5 );\n"),
     "excitation[0]", NULL, 0, "group", "2.5"},
    {"number in spans", PEND, E1("spans = [\"elbow\"]", "spans = [1]"),
     "arm.muscles[1].spans[0]", NULL, 0, "joint name", "1"},
    {"string in posture_deg", PEND,
     E1("[0.0, 90.0, 0.0]", "[\"a\", \"b\", \"c\"]"),
     "arm.posture_deg[0]", "posture_deg", 0, "number", "\"a\""},
    {"scalar posture_deg", PEND,
     E1("[0.0, 90.0, 0.0]", "2.5"),
     "arm.posture_deg", "posture_deg", 0, "array of 3", "2.5"},

    /* -- missing required keys -- */
    {"missing root name", PEND, E1(L_NAME, ""),
     "name", AT_ROOT, 0, "string", "nothing"},
    {"missing arm", PEND, E1(ARM, ""), "arm", AT_ROOT, 0, "group", "nothing"},
    {"missing excitation", PEND, E1(EXC, ""), "excitation", AT_ROOT, 0, "list",
     "nothing"},
    {"missing arm.segments", PEND, E1(SEGS, ""),
     "arm.segments", "arm = {", 0, "list", "nothing"},
    {"missing arm.muscles", PEND, E1(MUSCLES, ""),
     "arm.muscles", "arm = {", 0, "list", "nothing"},
    {"missing segment name", PEND, E1("name = \"palm\";      ", ""),
     "arm.segments[2].name", "joint = \"wrist\"", 0, "string", "nothing"},
    {"missing segment joint", PEND, E1("joint = \"wrist\";    ", ""),
     "arm.segments[2].joint", "name = \"palm\"", 0, "string", "nothing"},
    {"missing segment mass", PEND, E1("mass = 1.160; ", ""),
     "arm.segments[1].mass", "name = \"forearm\"", 0, "number", "nothing"},
    {"missing segment inertia", PEND, E1("inertia = 0.0082; ", ""),
     "arm.segments[1].inertia", "name = \"forearm\"", 0, "number", "nothing"},
    {"missing segment length", PEND, E1("length = 0.31113; ", ""),
     "arm.segments[1].length", "name = \"forearm\"", 0, "number", "nothing"},
    {"missing segment com", PEND, E1("com = 0.13379; ", ""),
     "arm.segments[1].com", "name = \"forearm\"", 0, "number", "nothing"},
    {"missing muscle name", PEND, E1("name = \"elbow\";    ", ""),
     "arm.muscles[1].name", "spans = [\"elbow\"]", 0, "string", "nothing"},
    {"missing muscle spans", PEND, E1("spans = [\"elbow\"];", ""),
     "arm.muscles[1].spans", "name = \"elbow\"", 0, "array", "nothing"},
    {"missing muscle stiffness", PEND, E1("stiffness = 70.0;", ""),
     "arm.muscles[1].stiffness", "name = \"elbow\"", 0, "number", "nothing"},
    {"missing excitation joint", PEND, E1("{ joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\";",
                                          "{ amplitude = 1.0; frequency = \"mode1\";"),
     "excitation[2].joint", NULL, 0, "string", "nothing"},
    {"missing excitation amplitude", PEND,
     E1("{ joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\";",
        "{ joint = \"elbow\"; frequency = \"mode1\";"),
     "excitation[2].amplitude", NULL, 0, "number", "nothing"},
    {"missing excitation frequency", PEND,
     E1("{ joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\";",
        "{ joint = \"elbow\"; amplitude = 1.0;"),
     "excitation[2].frequency", NULL, 0, "modeN", "nothing"},
    {"missing device segment", PEND, E1("segment = \"forearm\"; position = 0.2007; mass",
                                        "position = 0.2007; mass"),
     "device.segment", "device = ", 0, "string", "nothing"},
    {"missing device position", PEND, E1("position = 0.2007; mass", "mass"),
     "device.position", "device = ", 0, "number", "nothing"},
    {"missing device mass", PEND, E1("mass = 0.052; ", ""),
     "device.mass", "device = ", 0, "number", "nothing"},
    {"missing absorber name", PEND, E1("name = \"absorber2\"; ", ""),
     "absorbers[1].name",
     "{ segment = \"forearm\"; position = 0.2007;\n    pendulum", 0, "string", "nothing"},
    {"missing absorber segment", PEND,
     E1("\"absorber2\"; segment = \"forearm\";", "\"absorber2\";"),
     "absorbers[1].segment", "\"absorber2\"", 0, "string", "nothing"},
    {"missing absorber position", PEND,
     E1("\"absorber2\"; segment = \"forearm\"; position = 0.2007;",
        "\"absorber2\"; segment = \"forearm\";"),
     "absorbers[1].position", "\"absorber2\"", 0, "number", "nothing"},
    {"missing absorber pendulum (and beam)", PEND, E1(ABS1B, "    }\n"),
     "absorbers[1].pendulum", "\"absorber2\"", 0, "group", "nothing"},
    {"missing pendulum mass", PEND, E1("mass = 0.085044; ", ""),
     "absorbers[1].pendulum.mass", "arm = 0.0531", 0, "number", "nothing"},
    {"missing pendulum arm", PEND, E1("arm = 0.0531; ", ""),
     "absorbers[1].pendulum.arm", "mass = 0.085044", 0, "number", "nothing"},
    {"missing pendulum stiffness", PEND, E1("stiffness = 0.2662; ", ""),
     "absorbers[1].pendulum.stiffness", "mass = 0.085044", 0, "number",
     "nothing"},
    {"missing material name", BEAM, E1("{ name = \"copper\"; ", "{ "),
     "materials[1].name", "density = 8900.0", 0, "string", "nothing"},
    {"missing beam material", BEAM, E1("material = \"steel301\"; ", ""),
     "absorbers[0].beam.material", "beam = {", 0, "string", "nothing"},
    {"missing beam length", BEAM, E1("length = 0.090; ", ""),
     "absorbers[0].beam.length", "beam = {", 0, "number", "nothing"},
    {"missing beam width", BEAM, E1("width = 0.024; ", ""),
     "absorbers[0].beam.width", "beam = {", 0, "number", "nothing"},
    {"missing beam thickness", BEAM, E1("thickness = 0.0003; ", ""),
     "absorbers[0].beam.thickness", "beam = {", 0, "number", "nothing"},
    {"missing tip", BEAM, E1(BEAM_C, ""),
     "absorbers[0].tip", "\"beam1\"", 0, "group", "nothing"},
    {"missing tip length", BEAM, E1("length = 0.0224; ", ""),
     "absorbers[0].tip.length", "tip = {", 0, "number", "nothing"},
    {"missing tip material", BEAM, E1("material = \"copper\"; ", ""),
     "absorbers[0].tip.material", "tip = {", 0, "string", "nothing"},
    {"missing tip width", BEAM, E1("width = 0.023; ", ""),
     "absorbers[0].tip.width", "tip = {", 0, "number", "nothing"},
    {"missing tip height", BEAM, E1("height = 0.023; ", ""),
     "absorbers[0].tip.height", "tip = {", 0, "number", "nothing"},
    {"missing mass_position", BEAM, E1(BEAM_D, ""),
     "absorbers[0].mass_position", "\"beam1\"", 0, "number", "nothing"},

    /* -- out-of-range and non-finite numbers -- */
    {"segment mass 0", PEND, E1("mass = 2.070", "mass = 0.0"),
     "arm.segments[0].mass", NULL, 0, "> 0", "0"},
    {"segment mass < 0", PEND, E1("mass = 2.070", "mass = -0.5"),
     "arm.segments[0].mass", NULL, 0, "> 0", "-0.5"},
    {"segment mass huge (1e400 reads as inf)", PEND,
     E1("mass = 2.070", "mass = 1e400"),
     "arm.segments[0].mass", NULL, 0, "> 0", "inf"},
    {"segment mass -1e400", PEND, E1("mass = 2.070", "mass = -1e400"),
     "arm.segments[0].mass", NULL, 0, "> 0", "-inf"},
    {"segment length 0 (integer)", PEND, E1("length = 0.31113", "length = 0"),
     "arm.segments[1].length", NULL, 0, "> 0", "0"},
    {"segment length < 0", PEND, E1("length = 0.31113", "length = -0.25"),
     "arm.segments[1].length", NULL, 0, "> 0", "-0.25"},
    {"segment inertia 0", PEND, E1("inertia = 0.0012", "inertia = 0.0"),
     "arm.segments[2].inertia", NULL, 0, "> 0", "0"},
    {"segment inertia < 0", PEND, E1("inertia = 0.0012", "inertia = -0.5"),
     "arm.segments[2].inertia", NULL, 0, "> 0", "-0.5"},
    {"com beyond the segment", PEND, E1("com = 0.14946", "com = 0.5"),
     "arm.segments[0].com", NULL, 0, "[0, 0.3428]", "0.5"},
    {"com < 0", PEND, E1("com = 0.14946", "com = -0.25"),
     "arm.segments[0].com", NULL, 0, "[0, 0.3428]", "-0.25"},
    {"muscle stiffness 0", PEND, E1("stiffness = 180.0", "stiffness = 0"),
     "arm.muscles[0].stiffness", NULL, 0, "> 0", "0"},
    {"muscle beta < 0", PEND,
     E1("stiffness = 180.0; beta = 0.002;", "stiffness = 180.0; beta = -0.5;"),
     "arm.muscles[0].beta", NULL, 0, ">= 0", "-0.5"},
    {"posture angle inf", PEND, E1("[0.0, 90.0, 0.0]", "[0.0, 1e400, 0.0]"),
     "arm.posture_deg[1]", "posture_deg", 0, "finite", "inf"},
    {"excitation amplitude < 0", PEND,
     E1("\"elbow\";    amplitude = 1.0; frequency = \"mode1\"",
        "\"elbow\"; amplitude = -0.5; frequency = \"mode1\""),
     "excitation[2].amplitude", NULL, 0, ">= 0", "-0.5"},
    {"excitation phase inf", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"elbow\"",
        "frequency = \"mode1\"; phase_deg = 1e400; },\n  { joint = \"elbow\""),
     "excitation[2].phase_deg", "phase_deg", 0, "finite", "inf"},
    {"device position beyond its segment", PEND,
     E1("position = 0.2007; mass = 0.052", "position = 0.5; mass = 0.052"),
     "device.position", NULL, 0, "[0, 0.3111", "0.5"},
    {"device position < 0", PEND,
     E1("position = 0.2007; mass = 0.052", "position = -0.25; mass = 0.052"),
     "device.position", NULL, 0, "[0, 0.3111", "-0.25"},
    {"device mass 0", PEND, E1("mass = 0.052", "mass = 0"),
     "device.mass", NULL, 0, "> 0", "0"},
    {"absorber position beyond its segment", PEND,
     E1("\"absorber1\"; segment = \"forearm\"; position = 0.2007;",
        "\"absorber1\"; segment = \"forearm\"; position = 0.5;"),
     "absorbers[0].position", NULL, 0, "[0, 0.3111", "0.5"},
    {"absorber position < 0", PEND,
     E1("\"absorber1\"; segment = \"forearm\"; position = 0.2007;",
        "\"absorber1\"; segment = \"forearm\"; position = -0.25;"),
     "absorbers[0].position", NULL, 0, "[0, 0.3111", "-0.25"},
    {"pendulum mass 0", PEND, E1("mass = 0.105239", "mass = 0.0"),
     "absorbers[0].pendulum.mass", NULL, 0, "> 0", "0"},
    {"pendulum arm < 0", PEND, E1("arm = 0.0776", "arm = -0.5"),
     "absorbers[0].pendulum.arm", NULL, 0, "> 0", "-0.5"},
    {"pendulum stiffness inf", PEND, E1("stiffness = 0.3184", "stiffness = 1e400"),
     "absorbers[0].pendulum.stiffness", NULL, 0, "> 0", "inf"},
    {"pendulum inertia < 0", PEND,
     E1("mass = 0.105239;", "mass = 0.105239; inertia = -0.5;"),
     "absorbers[0].pendulum.inertia", "inertia = -0.5", 0, ">= 0", "-0.5"},
    {"beam thickness 0", BEAM, E1("thickness = 0.0003", "thickness = 0"),
     "absorbers[0].beam.thickness", NULL, 0, "> 0", "0"},
    {"tip mass < 0", BEAM, E1(BEAM_C, "    tip = { mass = -0.5; length = 0.0224; };\n"),
     "absorbers[0].tip.mass", "tip = {", 0, "> 0", "-0.5"},
    {"material E < 0", BEAM, E1("E = 189.6e9", "E = -0.5"),
     "materials[0].E", NULL, 0, "> 0", "-0.5"},
    {"material reliability 1 (must be < 1)", BEAM,
     E1("reliability = 0.90", "reliability = 1.0"),
     "materials[0].reliability", NULL, 0, "[0.5, 1)", "1"},
    {"material temperature out of range", BEAM,
     E1("reliability = 0.90;", "reliability = 0.90; temperature_c = 600;"),
     "materials[0].temperature_c", "temperature_c", 0, "[-50, 537]", "600"},

    /* -- references: joints, segments -- */
    {"unknown joint in spans", PEND, E1("spans = [\"shoulder\"]", "spans = [\"knee\"]"),
     "arm.muscles[0].spans[0]", NULL, 0, "joint", "\"knee\""},
    {"non-consecutive spans", PEND,
     E1("spans = [\"shoulder\", \"elbow\"]", "spans = [\"shoulder\", \"wrist\"]"),
     "arm.muscles[2].spans[1]", NULL, 0, "consecutive", "\"wrist\" after \"shoulder\""},
    {"spans distal to proximal", PEND,
     E1("spans = [\"shoulder\", \"elbow\"]", "spans = [\"elbow\", \"shoulder\"]"),
     "arm.muscles[2].spans[1]", NULL, 0, "consecutive", "\"shoulder\" after \"elbow\""},
    {"repeated joint in spans", PEND,
     E1("spans = [\"shoulder\", \"elbow\"]", "spans = [\"shoulder\", \"shoulder\"]"),
     "arm.muscles[2].spans[1]", NULL, 0, "consecutive", "\"shoulder\" after"},
    {"empty spans", PEND, E1("spans = [\"shoulder\"]", "spans = []"),
     "arm.muscles[0].spans", NULL, 0, "non-empty array", "an array"},
    {"unknown joint in excitation", PEND,
     E1("{ joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\";",
        "{ joint = \"knee\"; amplitude = 1.0; frequency = \"mode1\";"),
     "excitation[2].joint", NULL, 0, "joint", "\"knee\""},
    {"segment name used as an excitation joint", PEND,
     E1("{ joint = \"elbow\";    amplitude = 1.0; frequency = \"mode1\";",
        "{ joint = \"forearm\"; amplitude = 1.0; frequency = \"mode1\";"),
     "excitation[2].joint", NULL, 0, "joint", "\"forearm\""},
    {"unknown device segment", PEND,
     E1("segment = \"forearm\"; position = 0.2007; mass", "segment = \"leg\"; position = 0.2007; mass"),
     "device.segment", NULL, 0, "segment", "\"leg\""},
    {"joint name used as a device segment", PEND,
     E1("segment = \"forearm\"; position = 0.2007; mass", "segment = \"elbow\"; position = 0.2007; mass"),
     "device.segment", NULL, 0, "segment", "\"elbow\""},
    {"unknown absorber segment", PEND,
     E1("\"absorber1\"; segment = \"forearm\";", "\"absorber1\"; segment = \"leg\";"),
     "absorbers[0].segment", NULL, 0, "segment", "\"leg\""},

    /* -- frequency -- */
    {"frequency mode0", PEND, E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
                                 "frequency = \"mode0\"; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "from 1 to 3", "\"mode0\""},
    {"frequency mode4 on 3 segments", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = \"mode4\"; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "from 1 to 3", "\"mode4\""},
    {"frequency modeX", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = \"modeX\"; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "modeN", "\"modeX\""},
    {"frequency mode without N", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = \"mode\"; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "modeN", "\"mode\""},
    {"frequency mode1x", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = \"mode1x\"; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "modeN", "\"mode1x\""},
    {"frequency \"mode 1\" (blank before N)", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = \"mode 1\"; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "modeN", "\"mode 1\""},
    {"frequency 0 Hz", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = 0.0; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "> 0", "0"},
    {"frequency < 0", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = -2.5; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "> 0", "-2.5"},
    {"frequency inf", PEND,
     E1("frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
        "frequency = 1e400; },\n  { joint = \"shoulder\""),
     "excitation[0].frequency", NULL, 0, "> 0", "inf"},
    {"empty excitation list", PEND, E1(EXC, "excitation = ();\n"),
     "excitation", NULL, 0, "1 to 32", "0"},

    /* -- damping: exactly one of damping / beta -- */
    {"muscle with damping and beta", PEND,
     E1("stiffness = 180.0; beta = 0.002;", "stiffness = 180.0; beta = 0.002; damping = 0.5;"),
     "arm.muscles[0].beta", NULL, 0, "exactly one", "both"},
    {"muscle with neither damping nor beta", PEND,
     E1("stiffness = 180.0; beta = 0.002;", "stiffness = 180.0;"),
     "arm.muscles[0].damping", NULL, 0, "exactly one", "neither"},
    {"pendulum with damping and beta", PEND,
     E1("stiffness = 0.3184; beta = 0.0002;", "stiffness = 0.3184; beta = 0.0002; damping = 0.5;"),
     "absorbers[0].pendulum.beta", "pendulum = { mass = 0.105239", 0, "exactly one",
     "both"},
    {"pendulum with neither damping nor beta", PEND,
     E1("stiffness = 0.3184; beta = 0.0002;", "stiffness = 0.3184;"),
     "absorbers[0].pendulum.damping", "pendulum = { mass = 0.105239", 0,
     "exactly one", "neither"},
    {"beam absorber with damping and beta", BEAM,
     E1(BEAM_E, "    beta = 0.0002; damping = 0.5; }\n"),
     "absorbers[0].beta", "\"beam1\"", 0, "exactly one", "both"},
    {"beam absorber with neither damping nor beta", BEAM,
     E1(BEAM_E, "    }\n"),
     "absorbers[0].damping", "\"beam1\"", 0, "exactly one", "neither"},

    /* -- formulation -- */
    {"unknown formulation", PEND,
     E1("formulation = \"gebai2016\"", "formulation = \"newton\""),
     "arm.formulation", NULL, 0, "rigid-body", "\"newton\""},
    {"pendulum inertia with gebai2016", PEND,
     E1("mass = 0.105239;", "mass = 0.105239; inertia = 0.5;"),
     "absorbers[0].pendulum.inertia", "inertia = 0.5", 0, "0 with formulation",
     "0.5"},
    {"gebai2016 with 2 segments", PEND,
     {{SEG1, SEG1_BODY "\n"}, {SEG2, ""}, {MUS2, MUS2_BODY "\n"}, {MUS3, ""},
      {"[0.0, 90.0, 0.0]", "[0.0, 90.0]"}},
     "arm.segments", "segments = (", 0, "three segments", "found 2"},
    {"absorber on the palm with gebai2016", PEND,
     E1("\"absorber1\"; segment = \"forearm\"; position = 0.2007;",
        "\"absorber1\"; segment = \"palm\"; position = 0.1;"),
     "absorbers[0].segment", NULL, 0, "\"forearm\"", "\"palm\""},
    {"device on the palm with gebai2016", PEND,
     E1("segment = \"forearm\"; position = 0.2007; mass", "segment = \"palm\"; position = 0.1; mass"),
     "device.segment", NULL, 0, "\"forearm\"", "\"palm\""},

    /* -- uniqueness, posture -- */
    {"duplicate absorber names", PEND,
     E1("name = \"absorber2\";", "name = \"absorber1\";"),
     "absorbers[1]", "name = \"absorber1\"", 1, "unique", "\"absorber1\" twice"},
    {"duplicate segment names", PEND,
     E1("{ name = \"palm\";      joint = \"wrist\";", "{ name = \"forearm\"; joint = \"wrist\";"),
     "arm.segments[2]", NULL, 0, "unique", "\"forearm\""},
    {"duplicate joint names", PEND,
     E1("{ name = \"palm\";      joint = \"wrist\";", "{ name = \"palm\"; joint = \"elbow\";"),
     "arm.segments[2]", NULL, 0, "unique", "\"elbow\""},
    {"duplicate material names", BEAM,
     E1("{ name = \"copper\";", "{ name = \"steel301\";"),
     "materials[1]", "density = 8900.0", 0, "unique", "\"steel301\" twice"},
    {"posture_deg too short", PEND, E1("[0.0, 90.0, 0.0]", "[0.0, 90.0]"),
     "arm.posture_deg", "posture_deg", 0, "array of 3 angles", "found 2"},
    {"posture_deg too long", PEND, E1("[0.0, 90.0, 0.0]", "[0.0, 90.0, 0.0, 0.0]"),
     "arm.posture_deg", "posture_deg", 0, "array of 3 angles", "found 4"},
    {"empty segments list", PEND, E1(SEGS, "  segments = ();\n"),
     "arm.segments", NULL, 0, "1 to 12", "0"},
    {"empty muscles list", PEND, E1(MUSCLES, "  muscles = ();\n"),
     "arm.muscles", NULL, 0, "1 to 24", "0"},

    /* -- physical (beam + tip) absorbers -- */
    {"block off the clamp end of the beam", BEAM,
     E1("mass_position = 0.0776", "mass_position = 0.005"),
     "absorbers[0].mass_position", NULL, 0, "on the beam", "0.005"},
    {"block off the free end of the beam", BEAM,
     E1("mass_position = 0.0776", "mass_position = 0.085"),
     "absorbers[0].mass_position", NULL, 0, "on the beam", "0.085"},
    {"mass_position 0", BEAM, E1("mass_position = 0.0776", "mass_position = 0"),
     "absorbers[0].mass_position", NULL, 0, "> 0", "0"},
    {"beam longer than the room on its host", BEAM,
     E1("\"beam1\"; segment = \"forearm\"; position = 0.2007;",
        "\"beam1\"; segment = \"forearm\"; position = 0.25;"),
     "absorbers[0].beam.length", "beam = {", 0, "fit on its host", "0.25 + 0.09"},
    {"unknown beam material", BEAM,
     E1("material = \"steel301\"", "material = \"steel302\""),
     "absorbers[0].beam.material", NULL, 0, "material", "\"steel302\""},
    {"unknown tip material", BEAM, E1("material = \"copper\"", "material = \"brass\""),
     "absorbers[0].tip.material", NULL, 0, "material", "\"brass\""},
    {"beam material lacking Sut and Sy", BEAM, E1("Sut = 1379e6; Sy = 1138e6; ", ""),
     "absorbers[0].beam.material", "material = \"steel301\"", 0, "Sut", "\"steel301\""},
    {"beam material lacking E", BEAM, E1("E = 189.6e9; ", ""),
     "absorbers[0].beam.material", "material = \"steel301\"", 0, "E, density",
     "\"steel301\""},
    {"tip material lacking density", BEAM,
     E1(MAT1, "  { name = \"copper\"; E = 110e9; }\n"),
     "absorbers[0].tip.material", "material = \"copper\"", 0, "density",
     "\"copper\""},
    {"material with Sut but no Sy", BEAM, E1("Sy = 1138e6; ", ""),
     "materials[0].Sy", "{ name = \"steel301\"", 0, "Sut and Sy", "nothing"},
    {"material with Sy > Sut", BEAM, E1("Sy = 1138e6", "Sy = 1500e6"),
     "materials[0].Sy", NULL, 0, "Sy <= Sut", "1.5e+09"},
    {"bad surface name", BEAM, E1("surface = \"machined\"", "surface = \"polished\""),
     "materials[0].surface", NULL, 0, "as-forged", "\"polished\""},
    {"pendulum mixed with beam", BEAM,
     E1(BEAM_D, "    mass_position = 0.0776; pendulum = { mass = 0.1; arm = 0.05; stiffness = 0.3; beta = 0.0002; };\n"),
     "absorbers[0].beam", "beam = {", 0, "either pendulum", "both"},
    {"unknown stiffness_model", BEAM,
     E1(BEAM_E, "    beta = 0.0002; stiffness_model = \"timoshenko\"; }\n"),
     "absorbers[0].stiffness_model", "stiffness_model", 0, "euler-bernoulli",
     "\"timoshenko\""},
    {"bad fatigue method", BEAM,
     E1("method = \"fully-reversed\"", "method = \"goodman\""),
     "fatigue.method", NULL, 0, "fully-reversed", "\"goodman\""},
    {"fatigue as a list", BEAM, E1(FATIGUE, "fatigue = ( 1.0 );\n"),
     "fatigue", NULL, 0, "group", "a list"},
    {"materials as a group", BEAM, E1(MATERIALS, "materials = { name = \"x\"; };\n"),
     "materials", NULL, 0, "list", "a group"},
    {"endurance_limit equal to Sut", BEAM,
     E1("reliability = 0.90;", "reliability = 0.90; endurance_limit = 1379e6;"),
     "materials[0].endurance_limit", "endurance_limit", 0, "below Sut",
     "1.379e+09"},
    {"endurance_limit above Sut", BEAM,
     E1("reliability = 0.90;", "reliability = 0.90; endurance_limit = 1500e6;"),
     "materials[0].endurance_limit", "endurance_limit", 0, "below Sut",
     "1.5e+09"},

    /* -- the problem's name names the output directory -- */
    {"name containing '/'", PEND, E1("name = \"base\";", "name = \"a/b\";"),
     "name", NULL, 0, "without '/'", "\"a/b\""},
    {"name starting with '.'", PEND, E1("name = \"base\";", "name = \".hidden\";"),
     "name", NULL, 0, "not start with '.'", "\".hidden\""},
    {"name \"..\"", PEND, E1("name = \"base\";", "name = \"..\";"),
     "name", NULL, 0, "not start with '.'", "\"..\""},

    /* -- optimize: unknown keys at every level -- */
    {"unknown key in optimize", OPT, E1("  starts = 8;\n", "  starts = 8; strats = 2;\n"),
     "optimize.strats", NULL, 0, "xtol_rel", NULL},
    {"unknown key in objective", OPT,
     E1("measure = \"peak\";", "measure = \"peak\"; weight = 1.0;"),
     "optimize.objective.weight", NULL, 0, "measure", NULL},
    {"unknown key in band", OPT, E1("points = 13;", "points = 13; width = 1.0;"),
     "optimize.band.width", NULL, 0, "half_width_hz", NULL},
    {"unknown key in constraints", OPT,
     E1("beam_mode_ratio_min = 5.0;", "beam_mode_ratio_min = 5.0; max_stress = 1.0;"),
     "optimize.constraints.max_stress", NULL, 0, "max_angle_deg", NULL},
    {"unknown key in a variables entry", OPT,
     E1("key = \"pendulum.stiffness\";", "key = \"pendulum.stiffness\"; step = 0.1;"),
     "optimize.variables[2].step", NULL, 0, "absorber", NULL},
    {"unknown key in pareto", OPT, E1("points = 5;", "points = 5; steps = 3;"),
     "pareto.steps", NULL, 0, "constraint", NULL},

    /* -- optimize: the variables -- */
    {"variable of an unknown absorber", OPT,
     E1("absorber = \"absorber2\"; key", "absorber = \"absorber3\"; key"),
     "optimize.variables[2].absorber", NULL, 0, "absorber", "\"absorber3\""},
    {"beam key on a pendulum absorber", OPT,
     E1("key = \"pendulum.stiffness\"", "key = \"beam.length\""),
     "optimize.variables[2].key", NULL, 0, "absorber \"absorber2\" has",
     "\"beam.length\""},
    {"pendulum key on a beam absorber", OPT,
     E1("key = \"mass_position\"", "key = \"pendulum.mass\""),
     "optimize.variables[0].key", NULL, 0, "absorber \"beam1\" has",
     "\"pendulum.mass\""},
    {"beta of an absorber that gives damping", OPT,
     {{"mass_position = 0.0776;\n    beta = 0.0002; },",
       "mass_position = 0.0776;\n    damping = 0.25; },"}},
     "optimize.variables[1].key", "key = \"beta\"", 0, "absorber \"beam1\" has",
     "\"beta\""},
    {"pendulum.damping of an absorber that gives beta", OPT,
     E1("key = \"pendulum.stiffness\"", "key = \"pendulum.damping\""),
     "optimize.variables[2].key", NULL, 0, "beta or damping as the absorber",
     "\"pendulum.damping\""},
    {"unknown variable key", OPT, E1("key = \"mass_position\"", "key = \"mass\""),
     "optimize.variables[0].key", NULL, 0, "numeric key", "\"mass\""},
    {"variable min == max", OPT, E1("min = 0.1; max = 0.5;", "min = 0.5; max = 0.5;"),
     "optimize.variables[2].max", NULL, 0, "max > min (0.5)", "0.5"},
    {"variable min > max", OPT, E1("min = 0.1; max = 0.5;", "min = 0.75; max = 0.5;"),
     "optimize.variables[2].max", NULL, 0, "max > min (0.75)", "0.5"},
    {"variable min 0", OPT, E1("min = 0.1; max = 0.5;", "min = 0.0; max = 0.5;"),
     "optimize.variables[2].min", NULL, 0, "> 0", "0"},
    {"duplicate variable", OPT, E1("key = \"beta\"", "key = \"mass_position\""),
     "optimize.variables[1]", NULL, 0, "each variable once",
     "mass_position of \"beam1\" twice"},
    {"variable of an unknown absorber (issue 12: \"an absorber\")", OPT,
     E1("absorber = \"absorber2\"; key", "absorber = \"nosuch\"; key"),
     "optimize.variables[2].absorber", NULL, 0, "the name of an absorber",
     "\"nosuch\" (no such absorber)"},
    {"optimize without variables", OPT, E1(OPT_VARS, ""),
     "optimize.variables", "optimize = {", 0, "list", "nothing"},
    {"empty variables list", OPT, E1(OPT_VARS, "  variables = ();\n"),
     "optimize.variables", NULL, 0, "1 to 32", "0"},

    /* -- optimize: objective and band -- */
    {"measure not peak, rms or band", OPT,
     E1("measure = \"peak\"", "measure = \"max\""),
     "optimize.objective.measure", NULL, 0, "\"peak\", \"rms\" or \"band\"",
     "\"max\""},
    {"objective on an unknown joint", OPT,
     E1("joint = \"wrist\"; measure", "joint = \"knee\"; measure"),
     "optimize.objective.joint", NULL, 0, "joint", "\"knee\""},
    {"band.points 1", OPT, E1("points = 13", "points = 1"),
     "optimize.band.points", NULL, 0, "[2, 64]", "1"},
    {"band.points 65", OPT, E1("points = 13", "points = 65"),
     "optimize.band.points", NULL, 0, "[2, 64]", "65"},
    {"band.points not an integer", OPT, E1("points = 13", "points = 13.0"),
     "optimize.band.points", NULL, 0, "integer", "13"},
    {"band.half_width_hz 0", OPT, E1("half_width_hz = 0.3", "half_width_hz = 0.0"),
     "optimize.band.half_width_hz", NULL, 0, "> 0", "0"},

    /* -- optimize: constraints and search -- */
    {"max_angle_deg 0", OPT, E1("max_angle_deg = 30.0", "max_angle_deg = 0.0"),
     "optimize.constraints.max_angle_deg", NULL, 0, "(0, 180]", "0"},
    {"max_angle_deg over 180", OPT, E1("max_angle_deg = 30.0", "max_angle_deg = 180.5"),
     "optimize.constraints.max_angle_deg", NULL, 0, "(0, 180]", "180.5"},
    {"max_angle_deg < 0", OPT, E1("max_angle_deg = 30.0", "max_angle_deg = -10.0"),
     "optimize.constraints.max_angle_deg", NULL, 0, "(0, 180]", "-10"},
    {"fatigue_sf_min 0", OPT, E1("fatigue_sf_min = 1.5", "fatigue_sf_min = 0.0"),
     "optimize.constraints.fatigue_sf_min", NULL, 0, "> 0", "0"},
    {"transient_yield_sf_min < 0", OPT,
     E1("transient_yield_sf_min = 2.0", "transient_yield_sf_min = -1.0"),
     "optimize.constraints.transient_yield_sf_min", NULL, 0, "> 0", "-1"},
    {"algorithm not in the supported list", OPT,
     E1("algorithm = \"LN_COBYLA\"", "algorithm = \"LD_AUGLAG\""),
     "optimize.algorithm", NULL, 0, "LD_SLSQP, LD_MMA", "\"LD_AUGLAG\""},
    {"starts 0", OPT, E1("starts = 8", "starts = 0"),
     "optimize.starts", NULL, 0, "[1, 100000]", "0"},
    {"seed 0", OPT, E1("seed = 3", "seed = 0"),
     "optimize.seed", NULL, 0, "[1, 2147483647]", "0"},
    {"max_evaluations 0", OPT, E1("max_evaluations = 1000", "max_evaluations = 0"),
     "optimize.max_evaluations", NULL, 0, "[1, 2000000000]", "0"},
    {"xtol_rel 0", OPT, E1("xtol_rel = 1e-6", "xtol_rel = 0.0"),
     "optimize.xtol_rel", NULL, 0, "> 0", "0"},

    /* -- pareto -- */
    {"pareto.constraint unknown", OPT,
     E1("constraint = \"fatigue_sf_min\"", "constraint = \"stress\""),
     "pareto.constraint", NULL, 0, "fatigue_sf_min", "\"stress\""},
    {"pareto.points 1", OPT, E1("points = 5", "points = 1"),
     "pareto.points", NULL, 0, "[2, 10000]", "1"},
    {"pareto.from 0", OPT, E1("from = 1.0", "from = 0.0"),
     "pareto.from", NULL, 0, "> 0", "0"},
    {"pareto without optimize", OPT, E1(OPTIMIZE, ""),
     "pareto", "pareto = {", 0, "optimize = { ... } block", NULL},

    /* -- random excitation (bands) -- */
    {"bandwidth negative", PEND, E1("joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";", "joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\"; bandwidth_hz = -0.5;"),
     "excitation[1].bandwidth_hz", NULL, 0, ">= 0", "-0.5"},
    {"spectrum unknown", PEND, E1("joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";", "joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\"; bandwidth_hz = 0.5; spectrum = \"cauchy\";"),
     "excitation[1].spectrum", NULL, 0, "\"gaussian\" or \"lorentzian\"", "\"cauchy\""},
    {"bandwidth without frequency", PEND,
     E1("joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";", "joint = \"shoulder\"; amplitude = 1.0; bandwidth_hz = 0.5;"),
     "excitation[1].frequency", NULL, 0, "a band's centre", "nothing"},
    {"psd beside frequency", PEND, E1("joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";", "joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\"; psd = \"x.csv\";"),
     "excitation[1].psd", NULL, 0, "psd alone", "frequency"},
    {"psd file missing", PEND,
     E1("joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";", "joint = \"shoulder\"; amplitude = 1.0; psd = \"no-such.csv\";"),
     "excitation[1].psd", NULL, 0, "usable PSD file", "no-such.csv"},
    {"psd inline lengths differ", PEND,
     E1("joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";", "joint = \"shoulder\"; amplitude = 1.0; psd = { frequency_hz = [3.0, 4.0]; psd = [1.0]; };"),
     "excitation[1].psd.psd", NULL, 0, "as many values", "2 and 1"},
    {"psd inline all zero", PEND,
     E1("joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";", "joint = \"shoulder\"; amplitude = 1.0; psd = { frequency_hz = [3.0, 4.0]; psd = [0.0, 0.0]; };"),
     "excitation[1].psd", NULL, 0, "some psd > 0", "all zero"},
    {"spectral fatigue with tones", OPT,
     E1("method = \"fully-reversed\"", "method = \"dirlik\""),
     "fatigue.method", NULL, 0, "a tone method", "\"dirlik\""},
    {"fatigue method unknown", OPT,
     E1("method = \"fully-reversed\"", "method = \"rayleigh\""),
     "fatigue.method", NULL, 0, "dirlik, narrow-band", "\"rayleigh\""},
    {"rainflow history zero", OPT,
     E1("method = \"fully-reversed\";", "method = \"rainflow\"; duration_s = 0.0;"),
     "fatigue.duration_s", NULL, 0, "> 0", "0"},
    {"design life zero", OPT,
     E1("method = \"fully-reversed\";", "method = \"fully-reversed\"; design_life_hours = 0.0;"),
     "fatigue.design_life_hours", NULL, 0, "> 0", "0"},
    {"random duration zero", PEND, E1(DEVICE, "random = { duration_s = 0.0; };\n" DEVICE),
     "random.duration_s", NULL, 0, "> 0", "0"},
    {"random unknown key", PEND, E1(DEVICE, "random = { seconds = 60.0; };\n" DEVICE),
     "random.seconds", NULL, 0, "duration_s", NULL},
    /* -- issue 10 sec. 4: gravity -- */
    {"gravity direction out of range", PEND,
     E1(DEVICE, "gravity = { direction_deg = 190.0; g = 9.81; };\n" DEVICE),
     "gravity.direction_deg", NULL, 0, "[-180, 180]", "190"},
    {"gravity negative g", PEND,
     E1(DEVICE, "gravity = { direction_deg = 0.0; g = -9.81; };\n" DEVICE),
     "gravity.g", NULL, 0, ">= 0", "-9.81"},
    {"gravity without a direction", PEND,
     E1(DEVICE, "gravity = { g = 9.81; };\n" DEVICE),
     "gravity.direction_deg", NULL, 0, "a number", NULL},
    {"gravity unknown key", PEND,
     E1(DEVICE, "gravity = { direction_deg = 0.0; gee = 9.81; };\n" DEVICE),
     "gravity.gee", NULL, 0, "direction_deg, g", NULL},
    {"gravity not a group", PEND,
     E1(DEVICE, "gravity = 9.81;\n" DEVICE),
     "gravity", NULL, 0, "a group", NULL},
};

#define N_BAD (sizeof bad_cases / sizeof bad_cases[0])

static void run_bad(void **state)
{
    const bad_case *c = *state;
    char *text = apply_edits(c->base, c->ed);
    dva_ctx ctx;
    dva_status st = parse(text, &ctx);
    const char *msg = dva_ctx_message(&ctx);

    int line;
    if (c->anchor && strcmp(c->anchor, AT_ROOT) == 0)
        line = 0; /* the root has no line: "t.cfg: KEY: " */
    else if (!c->anchor)
        line = first_edit_line;
    else {
        line = line_of(text, c->anchor, c->nth);
        if (line == 0)
            fail_msg("table error (%s): anchor `%s` not in the text", c->name,
                     c->anchor);
    }

    if (st == DVA_OK) {
        print_message("[%s] accepted, but should be rejected; text:\n%s\n",
                      c->name, text);
        free(text);
        fail_msg("%s: accepted", c->name);
    }

    /* Collect every mismatch with the contract. */
    char why[1024] = "";
    char prefix[512];
    if (line)
        snprintf(prefix, sizeof prefix, "t.cfg:%d: %s: ", line, c->path);
    else
        snprintf(prefix, sizeof prefix, "t.cfg: %s: ", c->path);
    if (st != DVA_EINPUT || ctx.status != DVA_EINPUT)
        snprintf(why + strlen(why), sizeof why - strlen(why),
                 "status %d, want DVA_EINPUT; ", (int)st);
    if (strncmp(msg, prefix, strlen(prefix)) != 0)
        snprintf(why + strlen(why), sizeof why - strlen(why),
                 "want prefix `%s`; ", prefix);
    const char *rest = strncmp(msg, prefix, strlen(prefix)) == 0
        ? msg + strlen(prefix) : msg;
    const char *exp = strstr(rest, "expected");
    if (!exp)
        snprintf(why + strlen(why), sizeof why - strlen(why),
                 "no \"expected\"; ");
    else if (c->expect && !strstr(exp, c->expect))
        snprintf(why + strlen(why), sizeof why - strlen(why),
                 "no `%s` after \"expected\"; ", c->expect);
    if (c->found) {
        const char *f = strstr(rest, "found");
        if (!f || !strstr(f, c->found))
            snprintf(why + strlen(why), sizeof why - strlen(why),
                     "no `%s` after \"found\"; ", c->found);
    }

    if (why[0]) {
        print_message("[%s]\n  message: %s\n  differs: %s\n", c->name, msg,
                      why);
        free(text);
        fail_msg("%s: %s", c->name, why);
    }
    if (getenv("DVA_TEST_VERBOSE"))
        print_message("[%s] %s\n", c->name, msg);
    free(text);
}

/* ---- accepted mutations ------------------------------------------------ */

typedef struct {
    const char *name;
    const char *base;
    edit ed[MAX_EDITS];
    void (*check)(const dva_problem *p);
} ok_case;

static void check_pend_base(const dva_problem *p)
{
    assert_string_equal(p->path, "t.cfg");
    assert_string_equal(p->name, "base");
    assert_string_equal(p->description, "test problem");
    assert_string_equal(p->formulation, "gebai2016");
    assert_ptr_equal(p->arm.form, &dva_formulation_gebai2016);
    assert_int_equal(p->arm.n_segments, 3);
    assert_string_equal(p->arm.seg[0].name, "upper_arm");
    assert_string_equal(p->arm.seg[1].joint, "elbow");
    assert_close(p->arm.seg[0].mass, 2.070, 1e-15);
    assert_close(p->arm.seg[1].length, 0.31113, 1e-15);
    assert_close(p->arm.seg[1].com, 0.13379, 1e-15);
    assert_close(p->arm.seg[2].inertia, 0.0012, 1e-15);
    assert_close(p->arm.posture[0], 0.0, 1e-15);
    assert_close(p->arm.posture[1], PI / 2, 1e-15);
    assert_close(p->arm.posture[2], 0.0, 1e-15);
    assert_int_equal(p->arm.n_muscles, 4);
    assert_string_equal(p->arm.mus[0].name, "shoulder");
    assert_close(p->arm.mus[0].stiffness, 180.0, 1e-12);
    assert_close(p->arm.mus[0].damping, 0.36, 1e-12); /* beta k */
    assert_close(p->arm.mus[3].damping, 0.01, 1e-12);
    assert_int_equal(p->arm.mus[0].first, 0);
    assert_int_equal(p->arm.mus[0].count, 1);
    assert_int_equal(p->arm.mus[2].first, 0); /* biceps: shoulder + elbow */
    assert_int_equal(p->arm.mus[2].count, 2);
    assert_int_equal(p->arm.mus[3].first, 2);
    assert_int_equal(p->arm.mus[3].count, 1);
    assert_int_equal(p->n_exc, 4);
    int want_joint[] = {0, 0, 1, 1}, want_mode[] = {1, 2, 1, 2};
    for (int i = 0; i < 4; i++) {
        assert_int_equal(p->exc[i].joint, want_joint[i]);
        assert_int_equal(p->exc[i].mode, want_mode[i]);
        assert_close(p->exc[i].amplitude, 1.0, 0);
        assert_close(p->exc[i].phase, 0.0, 0);
    }
    assert_true(p->device.present);
    assert_int_equal(p->device.segment, 1);
    assert_close(p->device.position, 0.2007, 1e-15);
    assert_close(p->device.mass, 0.052, 1e-15);
    assert_int_equal(p->n_abs, 2);
    assert_string_equal(p->abs[0].name, "absorber1");
    assert_string_equal(p->abs[1].name, "absorber2");
    assert_int_equal(p->abs[0].form, DVA_ABSORBER_PENDULUM);
    assert_int_equal(p->abs[0].segment, 1);
    assert_close(p->abs[0].position, 0.2007, 1e-15);
    assert_close(p->abs[0].mass, 0.105239, 1e-15);
    assert_close(p->abs[0].arm, 0.0776, 1e-15);
    assert_close(p->abs[0].stiffness, 0.3184, 1e-15);
    assert_close(p->abs[0].inertia, 0.0, 0);
    assert_true(p->abs[0].use_beta);
    assert_close(p->abs[0].beta, 0.0002, 1e-18);
    assert_close(p->abs[1].mass, 0.085044, 1e-15);
    assert_int_equal(p->n_mat, 0);
    assert_string_equal(p->fatigue_method, "fully-reversed");
    assert_int_equal(dva_problem_joint(p, "wrist"), 2);
    assert_int_equal(dva_problem_segment(p, "forearm"), 1);
    assert_int_equal(dva_problem_segment(p, "elbow"), -1);
    assert_int_equal(dva_problem_absorber(p, "absorber2"), 1);
    assert_int_equal(dva_problem_absorber(p, "absorber3"), -1);
}

static void check_beam_base(const dva_problem *p)
{
    assert_int_equal(p->n_mat, 2);
    const dva_material *s = &p->mat[0], *cu = &p->mat[1];
    assert_string_equal(s->name, "steel301");
    assert_true(s->has_E && s->has_density && s->has_strength);
    assert_close(s->E, 189.6e9, 1);
    assert_close(s->density, 7800.0, 0);
    assert_close(s->Sut, 1379e6, 0);
    assert_close(s->Sy, 1138e6, 0);
    assert_string_equal(s->surface, "machined");
    assert_close(s->reliability, 0.90, 1e-15);
    assert_close(s->temperature_c, 20.0, 0); /* default */
    assert_string_equal(cu->name, "copper");
    assert_true(cu->has_density);
    assert_false(cu->has_E);
    assert_false(cu->has_strength);
    assert_close(cu->reliability, 0.5, 0); /* default */
    assert_string_equal(cu->surface, "machined"); /* default */
    assert_string_equal(p->fatigue_method, "fully-reversed");
    assert_int_equal(p->n_abs, 1);
    const dva_absorber *a = &p->abs[0];
    assert_int_equal(a->form, DVA_ABSORBER_BEAM);
    assert_string_equal(a->name, "beam1");
    assert_int_equal(a->segment, 1);
    assert_close(a->position, 0.2007, 1e-15);
    assert_int_equal(a->beam_material, 0);
    assert_close(a->beam_length, 0.090, 1e-15);
    assert_close(a->beam_width, 0.024, 1e-15);
    assert_close(a->beam_thickness, 0.0003, 1e-18);
    assert_int_equal(a->tip_material, 1);
    assert_close(a->tip_length, 0.0224, 1e-15);
    assert_close(a->tip_width, 0.023, 1e-15);
    assert_close(a->tip_height, 0.023, 1e-15);
    assert_close(a->mass_position, 0.0776, 1e-15);
    assert_true(a->use_beta);
    assert_close(a->beta, 0.0002, 1e-18);
    assert_non_null(a->stiffness_model);
    assert_string_equal(a->stiffness_model->name, "fe"); /* the default */
    /* block mass = density x volume */
    assert_close(dva_absorber_tip_mass(a, p->mat), 8900.0 * 0.0224 * 0.023 * 0.023,
                 1e-12);
}

static void check_int_mass(const dva_problem *p)
{
    assert_close(p->arm.seg[0].mass, 2.0, 0);
    assert_close(p->arm.mus[0].stiffness, 180.0, 0);
    assert_close(p->arm.mus[0].damping, 0.36, 1e-12);
    assert_close(p->arm.posture[1], PI / 2, 1e-15);
    assert_close(p->device.mass, 1.0, 0);
}

static void check_rigid_inertia(const dva_problem *p)
{
    assert_ptr_equal(p->arm.form, &dva_formulation_rigid_body);
    assert_string_equal(p->formulation, "rigid-body");
    assert_close(p->abs[0].inertia, 0.5, 0);
    assert_close(p->abs[1].inertia, 0.0, 0);
}

static void check_zero_inertia(const dva_problem *p)
{
    assert_ptr_equal(p->arm.form, &dva_formulation_gebai2016);
    assert_close(p->abs[0].inertia, 0.0, 0);
}

static void check_no_device_absorbers(const dva_problem *p)
{
    assert_false(p->device.present);
    assert_int_equal(p->n_abs, 0);
    assert_int_equal(p->n_exc, 4);
}

static void check_default_posture(const dva_problem *p)
{
    assert_close(p->arm.posture[0], 0.0, 0);
    assert_close(p->arm.posture[1], PI / 2, 1e-15);
    assert_close(p->arm.posture[2], 0.0, 0);
}

static void check_default_formulation(const dva_problem *p)
{
    assert_string_equal(p->formulation, "rigid-body");
    assert_ptr_equal(p->arm.form, &dva_formulation_rigid_body);
}

static void check_no_description(const dva_problem *p)
{
    assert_string_equal(p->description, "");
}

static void check_freq_hz(const dva_problem *p)
{
    assert_int_equal(p->exc[0].mode, 0);
    assert_close(p->exc[0].freq_hz, 12.5, 0);
    assert_int_equal(p->exc[1].mode, 0);
    assert_close(p->exc[1].freq_hz, 3.0, 0);
    assert_close(p->exc[0].phase, PI / 2, 1e-15);
}

static void check_mode3(const dva_problem *p)
{
    assert_int_equal(p->exc[0].mode, 3);
}

static void check_damping_given(const dva_problem *p)
{
    assert_close(p->arm.mus[0].damping, 0.5, 0);
    assert_false(p->abs[0].use_beta);
    assert_close(p->abs[0].damping, 0.25, 0);
}

static void check_boundaries(const dva_problem *p)
{
    assert_close(p->arm.seg[0].com, 0.0, 0);
    assert_close(p->arm.seg[1].com, 0.31113, 0);
    assert_close(p->device.position, 0.0, 0);
    assert_close(p->abs[0].position, 0.31113, 0);
}

static void check_two_segments(const dva_problem *p)
{
    assert_int_equal(p->arm.n_segments, 2);
    assert_int_equal(p->arm.n_muscles, 3);
}

static void check_palm_rigid(const dva_problem *p)
{
    assert_int_equal(p->abs[0].segment, 2);
    assert_int_equal(p->device.segment, 2);
}

static void check_tip_mass(const dva_problem *p)
{
    assert_int_equal(p->abs[0].tip_material, -1);
    assert_close(p->abs[0].tip_mass, 0.105, 0);
    assert_close(dva_absorber_tip_mass(&p->abs[0], p->mat), 0.105, 0);
}

static void check_gebai_models(const dva_problem *p)
{
    assert_string_equal(p->abs[0].stiffness_model->name, "gebai2016");
    assert_string_equal(p->fatigue_method, "gebai2016");
}

static void check_fatigue_default(const dva_problem *p)
{
    assert_string_equal(p->fatigue_method, "fully-reversed");
    assert_true(p->fatigue_duration_s == DVA_DEFAULT_FATIGUE_DURATION_S);
}

/* rainflow under tones, its history length, and both written back */
static void check_rainflow(const dva_problem *p)
{
    assert_string_equal(p->fatigue_method, "rainflow");
    assert_true(p->fatigue_duration_s == 120.0);
    char buf[16384];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_non_null(f);
    assert_int_equal(dva_problem_write(p, f, &ctx), DVA_OK);
    fclose(f);
    assert_non_null(strstr(buf, "method = \"rainflow\""));
    assert_non_null(strstr(buf, "duration_s = 120"));
}

static void check_beam_ok(const dva_problem *p)
{
    assert_int_equal(p->n_abs, 1);
    assert_int_equal(p->abs[0].form, DVA_ABSORBER_BEAM);
}

static void check_beam_damping(const dva_problem *p)
{
    assert_false(p->abs[0].use_beta);
    assert_close(p->abs[0].damping, 0.25, 0);
}

static void check_material_options(const dva_problem *p)
{
    assert_close(p->mat[0].temperature_c, 100.0, 0);
    assert_close(p->mat[0].endurance_limit, 400e6, 0);
    assert_string_equal(p->mat[0].surface, "as-forged");
}

/* Every optimize and pareto value of OPT as written there. */
static void check_opt_base(const dva_problem *p)
{
    const dva_optimize_spec *o = &p->opt;
    assert_int_equal(p->n_abs, 2);
    assert_true(o->present);
    assert_int_equal(o->joint, 2);
    assert_int_equal(o->measure, DVA_MEASURE_PEAK);
    assert_close(o->band_half_width_hz, 0.3, 0);
    assert_int_equal(o->band_points, 13);
    assert_int_equal(o->n_var, 3);
    static const char *keys[] = {"mass_position", "beta", "pendulum.stiffness"};
    static const int absn[] = {0, 0, 1};
    static const double lo[] = {0.0112, 0.0002, 0.1}, hi[] = {0.0788, 0.05, 0.5};
    for (int i = 0; i < 3; i++) {
        assert_int_equal(o->var[i].absorber, absn[i]);
        assert_string_equal(o->var[i].key, keys[i]);
        assert_close(o->var[i].min, lo[i], 0);
        assert_close(o->var[i].max, hi[i], 0);
    }
    const dva_limits *L = &o->limits;
    assert_true(L->has_fatigue_sf_min && L->has_yield_sf_min && L->has_max_angle
                && L->has_max_added_mass && L->has_beam_mode_ratio_min);
    assert_close(L->fatigue_sf_min, 1.5, 0);
    assert_close(L->yield_sf_min, 1.25, 0);
    assert_close(L->max_angle, 30.0 * PI / 180.0, 1e-15);
    assert_close(L->max_added_mass, 0.5, 0);
    assert_close(L->beam_mode_ratio_min, 5.0, 0);
    assert_true(L->has_transient_yield_sf_min);
    assert_close(L->transient_yield_sf_min, 2.0, 0);
    assert_string_equal(o->algorithm, "LN_COBYLA");
    assert_int_equal(o->starts, 8);
    assert_int_equal(o->seed, 3);
    assert_int_equal(o->max_evaluations, 1000);
    assert_close(o->xtol_rel, 1e-6, 0);
    const dva_pareto_spec *ps = &p->pareto;
    assert_true(ps->present);
    assert_string_equal(ps->constraint, "fatigue_sf_min");
    assert_int_equal(ps->limit, DVA_LIMIT_FATIGUE_SF);
    assert_close(ps->from, 1.0, 0);
    assert_close(ps->to, 3.0, 0);
    assert_int_equal(ps->points, 5);
}

static void check_opt_edges(const dva_problem *p)
{
    const dva_optimize_spec *o = &p->opt;
    assert_close(o->limits.max_angle, PI, 1e-15);
    assert_int_equal(o->band_points, 64);
    assert_int_equal(o->measure, DVA_MEASURE_BAND);
    assert_int_equal(o->starts, 1);
    assert_int_equal(o->seed, 1);
    assert_int_equal(p->pareto.points, 2);
}

static void check_opt_damping_angle(const dva_problem *p)
{
    assert_string_equal(p->opt.var[1].key, "damping");
    assert_false(p->abs[0].use_beta);
    assert_close(p->abs[0].damping, 0.25, 0);
    assert_int_equal(p->pareto.limit, DVA_LIMIT_MAX_ANGLE);
    assert_string_equal(p->pareto.constraint, "max_angle_deg");
}

static void check_opt_no_pareto(const dva_problem *p)
{
    assert_true(p->opt.present);
    assert_false(p->pareto.present);
    assert_int_equal(p->opt.measure, DVA_MEASURE_RMS);
}

static const ok_case ok_cases[] = {
    {"valid optimize and pareto base", OPT, {{0}}, check_opt_base},
    {"optimize edges: max_angle_deg 180, band.points 64, starts 1, seed 1, "
     "pareto.points 2", OPT,
     {{"max_angle_deg = 30.0", "max_angle_deg = 180.0"},
      {"points = 13", "points = 64"}, {"measure = \"peak\"", "measure = \"band\""},
      {"starts = 8", "starts = 1"}, {"seed = 3", "seed = 1"},
      {"points = 5; };", "points = 2; };"}}, check_opt_edges},
    {"damping variable of a beam absorber that gives damping; angle sweep",
     OPT,
     {{"mass_position = 0.0776;\n    beta = 0.0002; },",
       "mass_position = 0.0776;\n    damping = 0.25; },"},
      {"key = \"beta\"", "key = \"damping\""},
      {"constraint = \"fatigue_sf_min\"", "constraint = \"max_angle_deg\""}},
     check_opt_damping_angle},
    {"optimize without pareto", OPT,
     {{PARETO, ""}, {"measure = \"peak\"", "measure = \"rms\""}},
     check_opt_no_pareto},
    {"valid pendulum base", PEND, {{0}}, check_pend_base},
    {"valid physical-absorber base", BEAM, {{0}}, check_beam_base},
    {"integer literals where reals are expected", PEND,
     {{"mass = 2.070", "mass = 2"}, {"stiffness = 180.0", "stiffness = 180"},
      {"[0.0, 90.0, 0.0]", "[0, 90, 0]"}, {"mass = 0.052", "mass = 1"}},
     check_int_mass},
    {"pendulum inertia with rigid-body", PEND,
     {{"formulation = \"gebai2016\"", "formulation = \"rigid-body\""},
      {"mass = 0.105239;", "mass = 0.105239; inertia = 0.5;"}},
     check_rigid_inertia},
    {"pendulum inertia 0 with gebai2016", PEND,
     {{"mass = 0.105239;", "mass = 0.105239; inertia = 0;"}}, check_zero_inertia},
    {"no device and no absorbers", PEND,
     {{DEVICE, ""}, {ABSORBERS, ""}}, check_no_device_absorbers},
    {"empty absorbers list", PEND,
     {{DEVICE, ""}, {ABSORBERS, "absorbers = ();\n"}}, check_no_device_absorbers},
    {"default posture", PEND, {{L_POSTURE, ""}}, check_default_posture},
    {"default formulation", PEND, {{L_FORM, ""}}, check_default_formulation},
    {"no description", PEND, {{L_DESC, ""}}, check_no_description},
    {"frequency in Hz (real and integer) and phase", PEND,
     {{"frequency = \"mode1\"; },\n  { joint = \"shoulder\"; amplitude = 1.0; frequency = \"mode2\";",
       "frequency = 12.5; phase_deg = 90; },\n  { joint = \"shoulder\"; amplitude = 1.0; frequency = 3;"}},
     check_freq_hz},
    {"frequency mode3 on 3 segments", PEND,
     {{"frequency = \"mode1\"; },\n  { joint = \"shoulder\"",
       "frequency = \"mode3\"; },\n  { joint = \"shoulder\""}},
     check_mode3},
    {"damping instead of beta", PEND,
     {{"stiffness = 180.0; beta = 0.002;", "stiffness = 180.0; damping = 0.5;"},
      {"stiffness = 0.3184; beta = 0.0002;", "stiffness = 0.3184; damping = 0.25;"}},
     check_damping_given},
    {"positions and com on the segment ends", PEND,
     {{"com = 0.14946", "com = 0"}, {"com = 0.13379", "com = 0.31113"},
      {"position = 0.2007; mass = 0.052", "position = 0; mass = 0.052"},
      {"\"absorber1\"; segment = \"forearm\"; position = 0.2007;",
       "\"absorber1\"; segment = \"forearm\"; position = 0.31113;"}},
     check_boundaries},
    {"rigid-body with 2 segments", PEND,
     {{"formulation = \"gebai2016\"", "formulation = \"rigid-body\""},
      {SEG1, SEG1_BODY "\n"}, {SEG2, ""}, {MUS2, MUS2_BODY "\n"}, {MUS3, ""},
      {"[0.0, 90.0, 0.0]", "[0.0, 90.0]"}},
     check_two_segments},
    {"rigid-body with device and absorber on the palm", PEND,
     {{"formulation = \"gebai2016\"", "formulation = \"rigid-body\""},
      {"\"absorber1\"; segment = \"forearm\"; position = 0.2007;",
       "\"absorber1\"; segment = \"palm\"; position = 0.1;"},
      {"segment = \"forearm\"; position = 0.2007; mass", "segment = \"palm\"; position = 0.1; mass"}},
     check_palm_rigid},
    {"tip given by mass", BEAM,
     {{BEAM_C, "    tip = { mass = 0.105; length = 0.0224; };\n"}}, check_tip_mass},
    {"stiffness_model and fatigue gebai2016", BEAM,
     {{BEAM_E, "    beta = 0.0002; stiffness_model = \"gebai2016\"; }\n"},
      {"method = \"fully-reversed\"", "method = \"gebai2016\""}},
     check_gebai_models},
    {"fatigue absent", BEAM, {{FATIGUE, ""}}, check_fatigue_default},
    {"rainflow for tones", BEAM,
     {{"method = \"fully-reversed\"", "method = \"rainflow\"; duration_s = 120.0"}},
     check_rainflow},
    {"fatigue without method", BEAM, {{FATIGUE, "fatigue = { };\n"}},
     check_fatigue_default},
    {"block at the clamp end of the beam", BEAM,
     {{"mass_position = 0.0776", "mass_position = 0.0112"}}, check_beam_ok},
    {"block at the free end of the beam", BEAM,
     {{"mass_position = 0.0776", "mass_position = 0.0788"}}, check_beam_ok},
    {"beam exactly filling its host", BEAM,
     {{"\"beam1\"; segment = \"forearm\"; position = 0.2007;",
       "\"beam1\"; segment = \"forearm\"; position = 0.22113;"}},
     check_beam_ok},
    {"beam absorber with damping", BEAM,
     {{BEAM_E, "    damping = 0.25; }\n"}}, check_beam_damping},
    {"material options", BEAM,
     {{"surface = \"machined\"", "surface = \"as-forged\"; temperature_c = 100; endurance_limit = 400e6"}},
     check_material_options},
    {"materials declared after absorbers", BEAM,
     {{MATERIALS, ""}, {BEAM_ABS, BEAM_ABS MATERIALS}}, check_beam_base},
};

#define N_OK (sizeof ok_cases / sizeof ok_cases[0])

static void run_ok(void **state)
{
    const ok_case *c = *state;
    char *text = apply_edits(c->base, c->ed);
    dva_ctx ctx;
    dva_status st = parse(text, &ctx);
    if (st != DVA_OK) {
        print_message("[%s] rejected: %s\n", c->name, dva_ctx_message(&ctx));
        free(text);
        fail_msg("%s: status %d", c->name, (int)st);
    }
    free(text);
    c->check(&prob);
}

/* ---- files, syntax ----------------------------------------------------- */

static void test_load_bundled(void **state)
{
    (void)state;
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    const char *path = DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg";
    dva_status st = dva_problem_load(path, &prob, &ctx);
    if (st)
        print_message("%s\n", dva_ctx_message(&ctx));
    assert_int_equal(st, DVA_OK);
    assert_string_equal(prob.path, path);
    assert_string_equal(prob.name, "gebai2016-dual");
    assert_ptr_equal(prob.arm.form, &dva_formulation_gebai2016);
    assert_int_equal(prob.arm.n_segments, 3);
    assert_close(prob.arm.seg[1].length, 0.31113, 1e-15);
    assert_close(prob.arm.mus[0].damping, 0.36, 1e-12);
    assert_close(prob.arm.mus[2].damping, 0.08, 1e-12);
    assert_int_equal(prob.n_exc, 4);
    assert_int_equal(prob.exc[1].mode, 2);
    assert_int_equal(prob.exc[2].joint, 1);
    assert_int_equal(prob.n_abs, 2);
    assert_true(prob.device.present);

    /* relative to the working directory (the project root) */
    dva_ctx_init(&ctx);
    assert_int_equal(dva_problem_load("problems/gebai2016-dual.cfg", &prob,
                                      &ctx), DVA_OK);

    /* every .cfg file in problems/ loads, and the ones README.md lists
     * are there */
    static const char *const listed[] = {
        "gebai2016-dual.cfg", "gebai2016-absorber1.cfg",
        "gebai2016-absorber2.cfg", "gebai2016-physical-dual.cfg",
        "gebai2016-physical-absorber1.cfg", "gebai2016-physical-absorber2.cfg",
        "gebai2016-design.cfg", "gebai2016-physical-dual-vertical.cfg"};
    enum { N_LISTED = sizeof listed / sizeof *listed };
    int seen[N_LISTED] = {0}, n_cfg = 0;
    const char *dir = DVA_SOURCE_ROOT "/problems";
    DIR *d = opendir(dir);
    if (!d)
        fail_msg("cannot open %s", dir);
    for (struct dirent *e; (e = readdir(d));) {
        size_t len = strlen(e->d_name);
        if (len < 4 || strcmp(e->d_name + len - 4, ".cfg") != 0)
            continue;
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        dva_ctx_init(&ctx);
        st = dva_problem_load(p, &prob, &ctx);
        if (st != DVA_OK) {
            closedir(d);
            fail_msg("%s does not load: %s", p, dva_ctx_message(&ctx));
        }
        n_cfg++;
        for (int i = 0; i < N_LISTED; i++)
            seen[i] |= strcmp(e->d_name, listed[i]) == 0;
    }
    closedir(d);
    for (int i = 0; i < N_LISTED; i++)
        if (!seen[i])
            fail_msg("problems/%s is missing", listed[i]);
    assert_true(n_cfg >= N_LISTED);
}

static void test_syntax_error_text(void **state)
{
    (void)state;
    char *text = apply_edits(PEND, (edit[MAX_EDITS]){
        {"mass = 0.052", "mass = = 0.052"}});
    int line = line_of(text, "mass = = 0.052", 0);
    dva_ctx ctx;
    dva_status st = parse(text, &ctx);
    char prefix[64];
    snprintf(prefix, sizeof prefix, "t.cfg:%d: syntax error", line);
    if (st != DVA_EINPUT || strncmp(dva_ctx_message(&ctx), prefix,
                                    strlen(prefix)) != 0)
        print_message("message: %s (want prefix %s)\n", dva_ctx_message(&ctx),
                      prefix);
    assert_int_equal(st, DVA_EINPUT);
    assert_true(strncmp(dva_ctx_message(&ctx), prefix, strlen(prefix)) == 0);
    free(text);

    /* a key given twice: libconfig's own error, still with file and line */
    text = apply_edits(PEND, (edit[MAX_EDITS]){
        {"mass = 1.160;", "mass = 1.160; mass = 1.2;"}});
    line = line_of(text, "mass = 1.2", 0);
    st = parse(text, &ctx);
    snprintf(prefix, sizeof prefix, "t.cfg:%d: syntax error", line);
    if (strncmp(dva_ctx_message(&ctx), prefix, strlen(prefix)) != 0)
        print_message("message: %s (want prefix %s)\n", dva_ctx_message(&ctx),
                      prefix);
    assert_int_equal(st, DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), "duplicate"));
    assert_true(strncmp(dva_ctx_message(&ctx), prefix, strlen(prefix)) == 0);
    free(text);
}

/* Issue 13: libconfig's errors carry a line only; the message adds the
 * key (the path the parser would report), and nan/inf say why. */
static void test_syntax_error_keys(void **state)
{
    (void)state;
    static const struct { edit ed; const char *want; } cases[] = {
        {{"mass = 1.160;", "mass = 1.160; mass = 1.2;"},
         "syntax error: arm.segments[1].mass: duplicate key (first set on line"},
        {{"stiffness = 0.3184", "stiffness = nan"},
         "syntax error: absorbers[0].pendulum.stiffness: expected a finite "
         "number, found nan (non-finite numbers are not allowed)"},
        {{"posture_deg = [0.0, 90.0, 0.0]", "posture_deg = [0.0, -inf, 0.0]"},
         "syntax error: arm.posture_deg[1]: expected a finite number, found inf"},
        {{"mass = 0.052", "mass = = 0.052"},
         "syntax error (near key device.mass)"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char *text = apply_edits(PEND, (edit[MAX_EDITS]){cases[i].ed});
        int line = line_of(text, cases[i].ed.to, 0);
        dva_ctx ctx;
        dva_status st = parse(text, &ctx);
        free(text);
        char want[256];
        snprintf(want, sizeof want, "t.cfg:%d: %s", line, cases[i].want);
        if (strncmp(dva_ctx_message(&ctx), want, strlen(want)) != 0)
            fail_msg("message: %s\nwant prefix: %s", dva_ctx_message(&ctx), want);
        assert_int_equal(st, DVA_EINPUT);
    }
}

/* Issue 13: an error inside an @include file is that file's, at its line;
 * a missing one names itself; includes are relative to the including
 * file. */
static void test_include_errors(void **state)
{
    (void)state;
    char dir[] = "/tmp/dva-test-include-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char top[512], inc[512];
    snprintf(top, sizeof top, "%s/top.cfg", dir);
    snprintf(inc, sizeof inc, "%s/part.cfg", dir);
    FILE *f = fopen(inc, "w");
    assert_non_null(f);
    fputs("# a fragment\ndescription = = \"x\";\n", f);
    fclose(f);
    f = fopen(top, "w");
    assert_non_null(f);
    fputs("name = \"t\";\n@include \"part.cfg\"\n", f);
    fclose(f);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    assert_int_equal(dva_problem_load(top, &prob, &ctx), DVA_EINPUT);
    char want[600];
    snprintf(want, sizeof want, "%s:2: syntax error", inc);
    if (strncmp(dva_ctx_message(&ctx), want, strlen(want)) != 0)
        fail_msg("message: %s\nwant prefix: %s", dva_ctx_message(&ctx), want);
    f = fopen(top, "w");
    assert_non_null(f);
    fputs("name = \"t\";\n@include \"missing.cfg\"\n", f);
    fclose(f);
    dva_ctx_init(&ctx);
    assert_int_equal(dva_problem_load(top, &prob, &ctx), DVA_EINPUT);
    snprintf(want, sizeof want, "%s:2: @include \"missing.cfg\": cannot open", top);
    if (strncmp(dva_ctx_message(&ctx), want, strlen(want)) != 0)
        fail_msg("message: %s\nwant prefix: %s", dva_ctx_message(&ctx), want);
    /* issue 12: with the reason (the file system's, for the same path) */
    tu_assert_contains(dva_ctx_message(&ctx), strerror(ENOENT));
    unlink(top);
    unlink(inc);
    rmdir(dir);
}

/* PEND with one edit, written to a file and loaded: the message starts
 * "PATH:LINE: want", LINE where the edit's text stands. */
static void check_file_error(edit ed, const char *want)
{
    char path[] = "/tmp/dva-test-problem-XXXXXX";
    FILE *f = tu_temp_file(path);
    char *text = apply_edits(PEND, (edit[MAX_EDITS]){ed});
    int line = line_of(text, ed.to, 0);
    fputs(text, f);
    fclose(f);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_status st = dva_problem_load(path, &prob, &ctx);
    unlink(path);
    free(text);
    char prefix[160];
    snprintf(prefix, sizeof prefix, "%s:%d: %s", path, line, want);
    if (strncmp(dva_ctx_message(&ctx), prefix, strlen(prefix)) != 0)
        print_message("message: %s (want prefix %s)\n", dva_ctx_message(&ctx),
                      prefix);
    assert_int_equal(st, DVA_EINPUT);
    assert_true(strncmp(dva_ctx_message(&ctx), prefix, strlen(prefix)) == 0);
}

static void test_syntax_error_file(void **state)
{
    (void)state;
    check_file_error((edit){"com = 0.13379; }", "com = 0.13379 } }"},
                     "syntax error");
}

/* A semantic error in a loaded file names that file. */
static void test_semantic_error_file(void **state)
{
    (void)state;
    check_file_error((edit){"mass = 0.105239", "mass = -0.5"},
                     "absorbers[0].pendulum.mass: expected");
}

static void test_missing_file(void **state)
{
    (void)state;
    const char *path = "/nonexistent-dir/no-such-problem.cfg";
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    dva_status st = dva_problem_load(path, &prob, &ctx);
    print_message("missing file: %s (status %d)\n", dva_ctx_message(&ctx),
                  (int)st);
    assert_int_not_equal(st, DVA_OK);
    assert_non_null(strstr(dva_ctx_message(&ctx), path));
    /* problem.h: an unreadable file is bad input (exit status 2) */
    assert_int_equal(st, DVA_EINPUT);
}

/* libconfig 1.5 keeps integer literals in 32 bits: an integer that does
 * not fit would be silently truncated, so `E = 189600000000;` is refused
 * with its line rather than read as 621438976 Pa. */
static void test_large_integer_literal(void **state)
{
    (void)state;
    char *text = apply_edits(BEAM, (edit[MAX_EDITS]){
        {"E = 189.6e9", "E = 189600000000"}});
    int line = line_of(text, "E = 189600000000", 0);
    char want[64];
    dva_ctx ctx;
    dva_status st = parse(text, &ctx);
    free(text);
    snprintf(want, sizeof want, "t.cfg:%d: materials[0].E: integer literal "
             "189600000000", line);
    assert_int_equal(st, DVA_EINPUT);
    assert_non_null(strstr(dva_ctx_message(&ctx), want));
    assert_non_null(strstr(dva_ctx_message(&ctx), "expected a real"));
    /* issue 13: hex literals wrap too (libconfig's strtoul into an int):
     * 0x100000020 would read as 32 and 0x80000000 as -2^31; the L suffix
     * and the extreme values that fit pass */
    static const struct { const char *lit; int ok; } hex[] = {
        {"0x100000020", 0}, {"0x80000000", 0}, {"0xFFFFFFFF", 0},
        {"0x8000000000000000L", 0}, {"-2147483649", 0}, {"2147483648", 0},
        {"99999999999999999999L", 0}, {"0x7FFFFFFF", 1}, {"-2147483648", 1},
        {"0x100000020L", 1}, {"2147483648L", 1}, {"2147483647", 1}};
    for (size_t i = 0; i < sizeof hex / sizeof *hex; i++) {
        char seed[64];
        snprintf(seed, sizeof seed, "  seed = %s;\n", hex[i].lit);
        text = apply_edits(OPT, (edit[MAX_EDITS]){{"  seed = 3;\n", seed}});
        st = parse(text, &ctx);
        free(text);
        /* a fitting literal reaches the range check of seed instead */
        if (hex[i].ok && st)
            assert_null(strstr(dva_ctx_message(&ctx), "integer literal"));
        if (!hex[i].ok) {
            if (!strstr(dva_ctx_message(&ctx), "optimize.seed: integer literal"))
                fail_msg("%s: %s", hex[i].lit, dva_ctx_message(&ctx));
            assert_int_equal(st, DVA_EINPUT);
        }
    }
    /* the same digits as a real are accepted */
    text = apply_edits(BEAM, (edit[MAX_EDITS]){{"E = 189.6e9", "E = 189600000000.0"}});
    assert_int_equal(parse(text, &ctx), DVA_OK);
    assert_true(prob.mat[0].E == 189.6e9);
    free(text);
}

/* tip.mount, clearance_m and stiffness_model "fe" read, write and read back;
 * a negative clearance is refused. */
static void test_beam_as_built_keys(void **state)
{
    (void)state;
    static const char *path = DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg";
    const dva_override ov[] = {
        {"absorbers.absorber2.tip.mount", "face"},
        {"absorbers.absorber2.clearance_m", "0.04"},
        {"absorbers.absorber2.stiffness_model", "fe"}};
    dva_problem *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    assert_true(a && b);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load_with(path, ov, 3, a, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    assert_int_equal(a->abs[1].tip_on_face, 1);
    assert_true(a->abs[1].clearance == 0.04);
    assert_string_equal(a->abs[1].stiffness_model->name, "fe");
    assert_int_equal(a->abs[0].tip_on_face, 0);
    assert_true(a->abs[0].clearance == 0);
    tu_read_back(a, b);
    tu_assert_same_problem(a, b);
    const dva_override neg = {"absorbers.absorber1.clearance_m", "-0.01"};
    assert_int_equal(dva_problem_load_with(path, &neg, 1, a, &ctx), DVA_EINPUT);
    tu_assert_contains(dva_ctx_message(&ctx), "clearance_m");
    free(a);
    free(b);
}

/* gravity = { ... } reads, writes and reads back (direction in exact
 * degrees); g defaults to DVA_GRAVITY_DEFAULT_G; absent, no gravity. */
static void test_gravity_keys(void **state)
{
    (void)state;
    static const char *path =
        DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual-vertical.cfg";
    const dva_override ov[] = {{"gravity.direction_deg", "-33.3"}};
    dva_problem *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    assert_true(a && b);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    if (dva_problem_load_with(path, ov, 1, a, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    assert_int_equal(a->arm.gravity.present, 1);
    assert_true(a->arm.gravity.direction == -33.3 * M_PI / 180.0);
    assert_true(a->arm.gravity.g == 9.81);
    tu_read_back(a, b);
    tu_assert_same_problem(a, b);
    char *text = apply_edits(PEND, (edit[MAX_EDITS]){
        {DEVICE, "gravity = { direction_deg = 180.0; };\n" DEVICE}});
    dva_status st = parse(text, &ctx);
    free(text);
    assert_int_equal(st, DVA_OK);
    assert_true(prob.arm.gravity.present && prob.arm.gravity.g == DVA_GRAVITY_DEFAULT_G);
    assert_true(prob.arm.gravity.direction == M_PI);
    assert_int_equal(parse(PEND, &ctx), DVA_OK);
    assert_int_equal(prob.arm.gravity.present, 0);
    free(a);
    free(b);
}

/* Issue 12: a bad --set value is blamed on the command-line argument, not
 * on the file line of the group it landed in; a bad value in the file itself
 * still names its line. */
static void test_set_blames_argument(void **state)
{
    (void)state;
    static const char *path = DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg";
    dva_problem *a = malloc(sizeof *a);
    assert_non_null(a);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    const dva_override bad[] = {
        {"absorbers.absorber1.pendulum.beta", "abc"},
        {"absorbers.absorber1.pendulum.mass", "-1"}};
    for (int i = 0; i < 2; i++) {
        assert_int_equal(dva_problem_load_with(path, &bad[i], 1, a, &ctx),
                         DVA_EINPUT);
        char want[160];
        snprintf(want, sizeof want, "--set %s=%s: expected a number",
                 bad[i].key, bad[i].value);
        tu_assert_contains(dva_ctx_message(&ctx), want);
        assert_null(strstr(dva_ctx_message(&ctx), ".cfg:"));
    }
    /* a good --set is taken, and is what the problem holds */
    const dva_override ok = {"absorbers.absorber2.pendulum.beta", "0.001"};
    assert_int_equal(dva_problem_load_with(path, &ok, 1, a, &ctx), DVA_OK);
    assert_true(a->abs[1].beta == 0.001);
    free(a);
}

/* --set into a group the file lacks makes the group when the grammar has
 * it there: the problem is the one whose file says the same in text. A
 * group made so still needs its required keys (the message names the
 * override and the key), and a name the grammar lacks lists the groups it
 * has there; list entries are never made. */
static void test_set_makes_group(void **state)
{
    (void)state;
    static const char *path =
        DVA_SOURCE_ROOT "/problems/gebai2016-physical-dual.cfg";
    dva_problem *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    char *text = tu_read_file(path, NULL), tmp[] = "/tmp/dva-test-grav-XXXXXX";
    assert_true(a && b && text);
    assert_null(strstr(text, "gravity ="));
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    const dva_override ov = {"gravity.direction_deg", "-33.3"};
    if (dva_problem_load_with(path, &ov, 1, a, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    FILE *f = tu_temp_file(tmp);
    fprintf(f, "%s\ngravity = { direction_deg = -33.3; };\n", text);
    fclose(f);
    if (dva_problem_load(tmp, b, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    unlink(tmp);
    assert_true(a->arm.gravity.present && a->arm.gravity.g == DVA_GRAVITY_DEFAULT_G);
    tu_assert_same_problem(a, b);
    static const struct { dva_override ov; const char *want; } bad[] = {
        {{"gravity.g", "9.81"},
         "--set gravity.g=9.81: gravity.direction_deg: expected a number"},
        {{"gravitty.g", "9.81"}, "no \"gravitty\" in the problem file, and "
         "no such group (a group here is one of: arm, random, device, limits, "
         "gravity, fatigue, optimize, pareto)"},
        {{"absorbers.absorber1.tipp.mass", "1"}, "one of: pendulum, beam, tip)"},
        {{"absorbers.absorber3.beta", "1"}, "no \"absorber3\" in the problem file"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        assert_int_equal(dva_problem_load_with(path, &bad[i].ov, 1, a, &ctx),
                         DVA_EINPUT);
        tu_assert_contains(dva_ctx_message(&ctx), bad[i].want);
    }
    free(text);
    free(a);
    free(b);
}

/* dva_problem_edit rewrites only the named values: the second "length" of
 * a line is the nested group's, a string keeps its quotes, a comment that
 * names the key is left alone, and a key not written is refused. The
 * expected text is the input edited by hand. */
static void test_edit_in_place(void **state)
{
    (void)state;
    static const char *in =
        "# length = 9 stays\n"
        "a = { length = 1.0; b = { length = 2.0; }; };  // length = 8\n"
        "s = \"x\";\n";
    static const char *want =
        "# length = 9 stays\n"
        "a = { length = 1.0; b = { length = 3.5e-05; }; };  // length = 8\n"
        "s = \"y z\";\n";
    char path[] = "/tmp/dva-test-edit-XXXXXX";
    FILE *f = tu_temp_file(path);
    fputs(in, f);
    fclose(f);
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    const dva_override ov[] = {{"a.b.length", "3.5e-05"}, {"s", "y z"}};
    char *out = NULL;
    if (dva_problem_edit(path, ov, 2, &out, &ctx))
        fail_msg("%s", dva_ctx_message(&ctx));
    assert_string_equal(out, want);
    free(out);
    const dva_override missing = {"a.width", "1"};
    assert_int_equal(dva_problem_edit(path, &missing, 1, &out, &ctx), DVA_EINPUT);
    assert_null(out);
    tu_assert_contains(dva_ctx_message(&ctx), "a.width is not a value written");
    const dva_override group = {"a.b", "1"};
    assert_int_equal(dva_problem_edit(path, &group, 1, &out, &ctx), DVA_EINPUT);
    unlink(path);
}

/* limits.small_angle_deg: read in degrees, kept in radians, written only
 * when not the default and read back the same; outside (0, 90] refused. */
/* Bytes of a past its first `used`, all equal to fill. */
static void assert_untouched(const void *a, size_t used, size_t size, int fill,
                             const char *what)
{
    const unsigned char *b = a;
    for (size_t i = used; i < size; i++)
        if (b[i] != (unsigned char)fill)
            fail_msg("%s: byte %zu of the unused PSD tables written", what, i);
}

/* dva_problem_copy and dva_problem_system stop at the PSD tables in use:
 * the bytes past them in memory that held a pattern are the pattern
 * still, and what is read is the same (a system from the copy, in other
 * garbage, evaluates to the same bits as one from the original). */
static void test_copy_leaves_unused_tables(void **state)
{
    (void)state;
    dva_problem *p = tu_load_problem(DVA_SOURCE_ROOT
                                     "/tests/data/keys-full-pendulum.cfg");
    dva_problem *q = malloc(sizeof *q);
    dva_system *sa = malloc(sizeof *sa), *sb = malloc(sizeof *sb);
    assert_non_null(q);
    assert_non_null(sa);
    assert_non_null(sb);
    assert_true(p->n_psd >= 1 && p->n_psd < DVA_MAX_PSD_TABLES);
    size_t used = offsetof(dva_problem, psd) + p->n_psd * sizeof p->psd[0];
    memset(q, 0xA5, sizeof *q);
    dva_problem_copy(q, p);
    assert_memory_equal(q, p, used);
    assert_untouched(q, used, sizeof *q, 0xA5, "dva_problem_copy");
    dva_ctx ctx;
    dva_ctx_init(&ctx);
    memset(sa, 0x5A, sizeof *sa);
    memset(sb, 0xC3, sizeof *sb);
    assert_int_equal(dva_problem_system(p, sa, &ctx), DVA_OK);
    assert_int_equal(dva_problem_system(q, sb, &ctx), DVA_OK);
    assert_int_equal(sa->exc.n_tables, p->n_psd);
    size_t sused = offsetof(dva_system, exc.tables)
                 + sa->exc.n_tables * sizeof sa->exc.tables[0];
    assert_untouched(sa, sused, sizeof *sa, 0x5A, "dva_problem_system");
    dva_system *sc = malloc(sizeof *sc);
    assert_non_null(sc);
    memset(sc, 0x3C, sizeof *sc);
    dva_system_copy(sc, sb);
    assert_untouched(sc, sused, sizeof *sc, 0x3C, "dva_system_copy");
    dva_eval *ea = dva_eval_create(sa, &ctx), *ec = dva_eval_create(sc, &ctx);
    assert_non_null(ea);
    assert_non_null(ec);
    dva_response *ra = calloc(2, sizeof *ra);
    assert_non_null(ra);
    assert_int_equal(dva_eval_run(ea, &ra[0], &ctx), DVA_OK);
    assert_int_equal(dva_eval_run(ec, &ra[1], &ctx), DVA_OK);
    assert_true(ra[0].peak[0] > 0);
    assert_memory_equal(ra[0].peak, ra[1].peak, sizeof ra[0].peak);
    assert_memory_equal(ra[0].rms, ra[1].rms, sizeof ra[0].rms);
    dva_eval_destroy(ea);
    dva_eval_destroy(ec);
    free(ra);
    free(sc);
    free(sb);
    free(sa);
    free(q);
    free(p);
}

static void test_limits_small_angle(void **state)
{
    (void)state;
    char *text = tu_read_file(DVA_SOURCE_ROOT "/problems/gebai2016-dual.cfg", NULL);
    assert_non_null(text);
    static const char *const add[] = {"\nlimits = { small_angle_deg = 15.0; };\n",
        "\nlimits = { small_angle_deg = 0.0; };\n",
        "\nlimits = { small_angle_deg = 91.0; };\n",
        "\nlimits = { small_angle = 5.0; };\n"};
    for (int k = 0; k < 4; k++) {
        size_t n = strlen(text) + strlen(add[k]) + 1;
        char *t = malloc(n);
        assert_non_null(t);
        snprintf(t, n, "%s%s", text, add[k]);
        dva_ctx ctx;
        dva_ctx_init(&ctx);
        dva_status st = dva_problem_parse(t, "limits.cfg", &prob, &ctx);
        free(t);
        if (k == 0) {
            assert_int_equal(st, DVA_OK);
            tu_assert_rel(prob.small_angle, 15 * M_PI / 180, 1e-15, "15 deg");
            dva_problem *b = malloc(sizeof *b);
            assert_non_null(b);
            tu_read_back(&prob, b);
            tu_assert_same_problem(&prob, b);
            free(b);
        } else {
            assert_int_equal(st, DVA_EINPUT);
            tu_assert_contains(dva_ctx_message(&ctx), "limits.small_angle");
        }
    }
    free(text);
}

int main(void)
{
    gsl_set_error_handler_off();
    static const struct {
        const char *name;
        CMUnitTestFunction f;
    } misc[] = {
        {"load bundled problem files", test_load_bundled},
        {"syntax error in text: file and line", test_syntax_error_text},
        {"syntax error in a file: path and line", test_syntax_error_file},
        {"syntax errors name the key (duplicate, nan, inf)", test_syntax_error_keys},
        {"@include errors name the included file", test_include_errors},
        {"semantic error in a file: path and line", test_semantic_error_file},
        {"missing file names its path", test_missing_file},
        {"integer literal beyond 32 bits", test_large_integer_literal},
        {"gravity: read, write, read back; defaults",
         test_gravity_keys},
        {"tip.mount, clearance_m, fe: read, write, read back",
         test_beam_as_built_keys},
        {"a bad --set value is blamed on the argument", test_set_blames_argument},
        {"--set makes a missing group the grammar has", test_set_makes_group},
        {"values edited in place, comments kept", test_edit_in_place},
        {"limits.small_angle_deg read, written, refused outside (0, 90]",
         test_limits_small_angle},
        {"copies and systems leave the unused PSD tables untouched",
         test_copy_leaves_unused_tables},
    };
    size_t n_misc = sizeof misc / sizeof misc[0];
    size_t n = N_BAD + N_OK + n_misc;
    struct CMUnitTest *tests = calloc(n, sizeof *tests);
    char (*names)[160] = calloc(n, sizeof *names);
    assert_non_null(tests);
    assert_non_null(names);
    size_t k = 0;
    for (size_t i = 0; i < N_OK; i++, k++) {
        snprintf(names[k], sizeof names[k], "accept: %s", ok_cases[i].name);
        tests[k] = (struct CMUnitTest){names[k], run_ok, NULL, NULL,
                                       (void *)&ok_cases[i]};
    }
    for (size_t i = 0; i < N_BAD; i++, k++) {
        snprintf(names[k], sizeof names[k], "reject: %s", bad_cases[i].name);
        tests[k] = (struct CMUnitTest){names[k], run_bad, NULL, NULL,
                                       (void *)&bad_cases[i]};
    }
    for (size_t i = 0; i < n_misc; i++, k++)
        tests[k] = (struct CMUnitTest){misc[i].name, misc[i].f, NULL, NULL,
                                       NULL};
    int failed = _cmocka_run_group_tests("problem", tests, n, NULL, NULL);
    free(tests);
    free(names);
    return failed;
}
