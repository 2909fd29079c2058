/* The one way the example programs start gnuplot: a script with variables
 * set first (gnuplot -e "name='value'; ..." script), run as a child process
 * and waited for. A failed plot is reported and is never a failure of the
 * computation: the CSV is written before. */
#ifndef EXAMPLES_PLOT_H
#define EXAMPLES_PLOT_H

/* A variable set before the script: a string (quoted for gnuplot; a value
 * with a quote is refused) or, with number = 1, a number written as is. */
typedef struct ex_plot_var {
  const char *name, *value;
  int number;
} ex_plot_var;

/* Runs gnuplot on script with vars (ended by a NULL name). Returns 0 on
 * success; otherwise says why on stderr, prefixed by prog, and returns 1. */
int ex_plot(const char *prog, const char *script, const ex_plot_var *vars);

/* gnuplot on dir/script with the variable dir set: for the charts whose
 * script sits beside its CSV and writes the PNG there. As ex_plot. */
int ex_plot_dir(const char *prog, const char *dir, const char *script);

#endif
