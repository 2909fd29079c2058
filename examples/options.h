/* The one command-line parser of the example programs: each program
 * describes its options in a table (name, type, where the value goes, the
 * range it must lie in, a line of help) and ex_cli_parse reads argv against
 * it. The parser refuses, with a message that names the option and the
 * value, anything the table does not accept: an unknown option, a value out
 * of range or not a number, an empty element of a list, a stray argument.
 * --help (-h) prints the table with each option's default, read from where
 * its value goes before parsing, so the help cannot disagree with the
 * program; --version prints the library's version.
 *
 * Options are --name=value or --name value; a flag takes no value; "--"
 * ends the options. Only whole names match (no abbreviations). No global
 * state: the parser can run any number of times in one process. */
#ifndef EXAMPLES_OPTIONS_H
#define EXAMPLES_OPTIONS_H

#include <stddef.h>
#include <stdio.h>

typedef enum ex_opt_type {
  EX_FLAG,    /* no value: sets the int at dest to 1 */
  EX_INT,     /* an int */
  EX_DOUBLE,  /* a finite double */
  EX_STRING,  /* a non-empty string: dest is a const char * */
  EX_CHOICE,  /* one of choices: the int at dest gets its value */
  EX_DOUBLES, /* comma-separated doubles: dest is double[max_count] */
  EX_CHOICES  /* comma-separated choices: dest is int[max_count] */
} ex_opt_type;

/* The bounds a number must keep (EX_INT, EX_DOUBLE, EX_DOUBLES): none
 * unless set; combine one lower and one upper. */
enum {
  EX_GE_MIN = 1, /* >= min */
  EX_GT_MIN = 2, /* > min */
  EX_LE_MAX = 4, /* <= max */
  EX_LT_MAX = 8  /* < max */
};

typedef struct ex_choice {
  const char *name;
  int value;
} ex_choice;

typedef struct ex_opt {
  const char *name; /* without "--"; for a positional argument, its name in --help */
  ex_opt_type type;
  void *dest;        /* where the value goes; holds the default before parsing */
  const char *arg;   /* the value's name in --help ("X", "K", "FILE"); NULL: type's */
  const char *help;  /* one line */
  const char *deflt; /* shown as the default instead of dest's value; "" shows none */
  double min, max;   /* bounds (see above) */
  unsigned bounds;
  int multiple_of;          /* EX_INT: the value must be a multiple (e.g. 2: even); 0: any */
  const ex_choice *choices; /* EX_CHOICE, EX_CHOICES: ended by {NULL, 0} */
  size_t *count;            /* lists: number of elements parsed (holds the default's) */
  size_t max_count;         /* lists: most elements */
  int distinct;             /* lists: 1 refuses an element given twice */
  int sorted;               /* EX_DOUBLES: 1 stores the list in increasing order */
  int *given;               /* if set: 1 when the option was on the command line */
  int positional;           /* 1: a positional argument, taken in table order */
} ex_opt;

typedef struct ex_cli {
  const char *prog;    /* name in messages and --help */
  const char *summary; /* lines printed under the usage line (may be NULL) */
  const ex_opt *opts;  /* the table, ended by an entry whose name is NULL */
  const char *epilog;  /* lines printed after the options (may be NULL) */
} ex_cli;

/* Shorthands for table entries. */
#define EX_POSITIVE .min = 0, .bounds = EX_GT_MIN
#define EX_OPT_END \
  { .name = NULL }

/* Return codes of ex_cli_parse. */
enum {
  EX_CLI_RUN = 0,  /* parsed: run */
  EX_CLI_DONE = 1, /* --help or --version printed: exit 0 */
  EX_CLI_BAD = 2   /* refused (message on stderr): exit 2 */
};

/* Parses argv[1..argc-1] into the table's destinations. On EX_CLI_BAD the
 * destinations parsed before the bad argument keep their new values. */
int ex_cli_parse(const ex_cli *cli, int argc, char **argv);

/* The exit status for a parse result other than EX_CLI_RUN. */
static inline int ex_cli_exit(int parsed) {
  return parsed == EX_CLI_DONE ? 0 : 2;
}

/* Prints the usage and the table with defaults. */
void ex_cli_usage(const ex_cli *cli, FILE *to);

/* A refusal found after parsing (options that do not go together):
 * prints "prog: <message> (see --help)" and returns EX_CLI_BAD. */
int ex_cli_error(const ex_cli *cli, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* The value parsers the table uses: the whole string must be a number,
 * doubles finite, ints within +-1e9. 1 on success; *out untouched on
 * failure. */
int ex_parse_double(const char *s, double *out);
int ex_parse_int(const char *s, int *out);

#endif
