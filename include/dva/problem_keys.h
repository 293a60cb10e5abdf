/* The problem file's keys as one table: what the parser accepts in each
 * group (its unknown-key check reads this table) and the reference built
 * from it (`dva help problem`, docs/problem-format.md, dva-problem(5), the
 * shell completion of --set). A new group is one block of rows. */
#ifndef DVA_PROBLEM_KEYS_H
#define DVA_PROBLEM_KEYS_H

#include <stddef.h>
#include <stdio.h>

#include "dva/problem.h"

typedef enum {
    DVA_KEY_REAL,    /* a number; integers are accepted */
    DVA_KEY_INT,     /* an integer literal */
    DVA_KEY_STRING,  /* free text */
    DVA_KEY_CHOICE,  /* one name of a fixed set */
    DVA_KEY_REF,     /* the name of an entry given elsewhere in the file */
    DVA_KEY_FREQ,    /* a number of Hz or "modeN" */
    DVA_KEY_PSD,     /* a CSV file name or a group */
    DVA_KEY_ARRAY,   /* [ ... ] */
    DVA_KEY_GROUP,   /* { ... } */
    DVA_KEY_LIST     /* ( { ... }, ... ) */
} dva_key_type;

enum {
    DVA_KEY_REQUIRED = 1,  /* the group needs it */
    DVA_KEY_WORDS = 2,     /* def is prose ("the last joint"), not a value */
    DVA_KEY_OPEN_LO = 4,   /* lo itself is outside the range */
    DVA_KEY_OPEN_HI = 8,
    DVA_KEY_RANGED = 16    /* lo and hi bound a number (REAL, INT) or the
                              count of entries (LIST, ARRAY) */
};

/* One key of one group. group is the path of the group holding the key,
 * list entries written "[]" ("absorbers[].tip"; "" is the file's top).
 * variant: the form of the group that takes the key (absorbers[] is
 * "pendulum" or "beam", absorbers[].tip "material" or "mass"), NULL in
 * every form. */
typedef struct {
    const char *group, *name;
    dva_key_type type;
    const char *unit;    /* "" when the key has none */
    const char *def;     /* as written in a file; NULL: none (absent = off) */
    unsigned flags;
    double lo, hi;       /* with DVA_KEY_RANGED */
    const char *range;   /* the allowed values in words, "" when the type
                            says it all */
    /* choices into buf, ", "-separated, from the library table that owns
     * them (NULL: range lists them) */
    void (*choices)(char *buf, size_t n);
    const char *variant;
    const char *doc;
} dva_key;

/* The table: *n rows, groups before their keys. Cannot fail. */
const dva_key *dva_problem_keys(size_t *n);

/* The row of key `name` in the group at `group` (list indices allowed:
 * "absorbers[0].tip" is "absorbers[].tip") taken by form `variant` (NULL:
 * any form), or NULL. */
const dva_key *dva_problem_key_find(const char *group, const char *name,
                                    const char *variant);

/* The names a group takes in form variant (NULL: every form),
 * ", "-separated, into buf (cut at n - 1 characters). Returns how many. */
int dva_problem_key_names(const char *group, const char *variant, char *buf,
                          size_t n);

/* The allowed values of k in words ("> 0", "[0.5, 1)", "one of peak, rms,
 * band"), into buf; "" when any value of its type is allowed. */
void dva_problem_key_range(const dva_key *k, char *buf, size_t n);

/* k's type in words ("real", "integer", "list of groups"). */
const char *dva_problem_key_type_name(const dva_key *k);

/* k's full path ("absorbers[].tip.mount"), into buf. */
void dva_problem_key_path(const dva_key *k, char *buf, size_t n);

typedef enum {
    DVA_KEYS_TEXT,      /* `dva help problem` */
    DVA_KEYS_MARKDOWN,  /* docs/problem-format.md */
    DVA_KEYS_MAN        /* dva-problem(5), groff man */
} dva_keys_format;

/* The reference of every key, in format f, onto out. Write errors are
 * out's (ferror). */
void dva_problem_keys_print(FILE *out, dva_keys_format f);

/* Every key --set can reach in p, one dotted path a line onto out, list
 * entries by name where they have one (absorbers.absorber1.pendulum.beta),
 * else by index; an absorber's keys are those of its form. p NULL: each
 * list as one entry, 0, in every form. For shell completion. */
void dva_problem_keys_print_paths(FILE *out, const dva_problem *p);

#endif
