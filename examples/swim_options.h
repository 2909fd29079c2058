/* The command line of examples/swim, in the support library so that its
 * tests and fuzzer call the very parser swim runs. */
#ifndef EXAMPLES_SWIM_OPTIONS_H
#define EXAMPLES_SWIM_OPTIONS_H

#include "support.h"

typedef struct swim_options {
  ex_config c;        /* the swimmer, its fluid and its stepper */
  double converge;    /* relative change of U per period that ends the run */
  int periods;        /* most periods */
  int min_periods;    /* periods before convergence is judged */
  int quiet;          /* no progress on stderr */
  const char *output; /* trajectory file (prefix), or NULL */
  int frames_per_period;  /* trajectory frames per field period, at fixed times */
  unsigned output_formats; /* ms_trajectory_format flags, from --output-format or FILE */
  unsigned output_fields;  /* ms_trajectory_field flags */
} swim_options;

/* Parses swim's command line into o (defaults first): EX_CLI_RUN,
 * EX_CLI_DONE (help or version printed) or EX_CLI_BAD (message printed). */
int swim_parse(int argc, char **argv, swim_options *o);

/* The adaptive tolerance swim uses unless told otherwise. */
#define SWIM_DEFAULT_TOL 3e-5

#endif
