/* The examples' command-line parser; see options.h. */
#include "options.h"

#include <magswim/status.h>

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

/* Longest list value (--sp=..., --sep=...) and most list elements. */
#define LIST_TEXT_MAX 1024
#define LIST_MAX 256

int ex_parse_double(const char *s, double *out) {
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end != '\0' || !isfinite(v)) return 0;
  *out = v;
  return 1;
}

int ex_parse_int(const char *s, int *out) {
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno == ERANGE || v < -1000000000L || v > 1000000000L) return 0;
  *out = (int)v;
  return 1;
}

int ex_cli_error(const ex_cli *cli, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "%s: ", cli->prog);
  vfprintf(stderr, fmt, ap);
  fprintf(stderr, " (see --help)\n");
  va_end(ap);
  return EX_CLI_BAD;
}

/* "--name" or, for a positional argument, its name. */
static const char *shown_name(const ex_opt *o, char *buf, size_t len) {
  snprintf(buf, len, "%s%s", o->positional ? "" : "--", o->name);
  return buf;
}

static int refuse(const ex_cli *cli, const ex_opt *o, const char *val, const char *why) {
  char nm[128];
  return ex_cli_error(cli, "invalid value '%s' for %s: %s", val, shown_name(o, nm, sizeof nm), why);
}

/* The bounds as text: "> 0", "in [1, 256]", "in (0, 1)". */
static void bounds_text(const ex_opt *o, char *buf, size_t len) {
  unsigned lo = o->bounds & (EX_GE_MIN | EX_GT_MIN), hi = o->bounds & (EX_LE_MAX | EX_LT_MAX);
  if (lo && hi)
    snprintf(buf, len, "must be in %c%g, %g%c", lo == EX_GE_MIN ? '[' : '(', o->min, o->max,
             hi == EX_LE_MAX ? ']' : ')');
  else if (lo)
    snprintf(buf, len, "must be %s %g", lo == EX_GE_MIN ? ">=" : ">", o->min);
  else
    snprintf(buf, len, "must be %s %g", hi == EX_LE_MAX ? "<=" : "<", o->max);
}

static int in_bounds(const ex_opt *o, double v) {
  if ((o->bounds & EX_GE_MIN) && !(v >= o->min)) return 0;
  if ((o->bounds & EX_GT_MIN) && !(v > o->min)) return 0;
  if ((o->bounds & EX_LE_MAX) && !(v <= o->max)) return 0;
  if ((o->bounds & EX_LT_MAX) && !(v < o->max)) return 0;
  return 1;
}

/* A number of the option's type in its bounds; 0 after a message. */
static int number(const ex_cli *cli, const ex_opt *o, const char *text, const char *whole,
                  double *v) {
  char why[160];
  if (o->type == EX_INT) {
    int k;
    if (!ex_parse_int(text, &k)) return !refuse(cli, o, whole, "not an integer");
    *v = k;
  } else if (!ex_parse_double(text, v)) {
    return !refuse(cli, o, whole, "not a finite number");
  }
  if (!in_bounds(o, *v)) {
    bounds_text(o, why, sizeof why);
    if (text != whole) {
      size_t n = strlen(why);
      snprintf(why + n, sizeof why - n, " (%s is not)", text);
    }
    return !refuse(cli, o, whole, why);
  }
  if (o->type == EX_INT && o->multiple_of > 1 && (int)*v % o->multiple_of != 0) {
    snprintf(why, sizeof why, "must be a multiple of %d", o->multiple_of);
    return !refuse(cli, o, whole, why);
  }
  return 1;
}

/* "a|b|c" */
static void choice_list(const ex_choice *c, char *buf, size_t len) {
  buf[0] = '\0';
  for (size_t k = 0, n = 0; c[k].name && n < len; k++)
    n += (size_t)snprintf(buf + n, len - n, "%s%s", k ? "|" : "", c[k].name);
}

static const ex_choice *find_choice(const ex_choice *c, const char *name) {
  for (; c->name; c++)
    if (!strcmp(c->name, name)) return c;
  return NULL;
}

static const char *choice_name(const ex_choice *c, int value) {
  for (; c->name; c++)
    if (c->value == value) return c->name;
  return "?";
}

/* A comma-separated list: every element present, valid and distinct. */
static int list(const ex_cli *cli, const ex_opt *o, const char *val) {
  char buf[LIST_TEXT_MAX], why[LIST_TEXT_MAX + 320];
  double nums[LIST_MAX];
  int picks[LIST_MAX];
  size_t n = 0, len = strlen(val);
  if (len >= sizeof buf) return !refuse(cli, o, val, "too long");
  memcpy(buf, val, len + 1);
  for (char *t = buf;;) {
    char *comma = strchr(t, ',');
    if (comma) *comma = '\0';
    if (!*t) return !refuse(cli, o, val, "an empty element");
    if (n == o->max_count || n == LIST_MAX) {
      snprintf(why, sizeof why, "too many elements (at most %zu)", n);
      return !refuse(cli, o, val, why);
    }
    if (o->type == EX_DOUBLES) {
      if (!number(cli, o, t, val, &nums[n])) return 0;
      for (size_t j = 0; j < n && o->distinct; j++)
        if (nums[j] == nums[n]) return !refuse(cli, o, val, "an element given twice");
    } else {
      const ex_choice *c = find_choice(o->choices, t);
      if (!c) {
        char names[256];
        choice_list(o->choices, names, sizeof names);
        snprintf(why, sizeof why, "'%s' is not one of %s", t, names);
        return !refuse(cli, o, val, why);
      }
      picks[n] = c->value;
      for (size_t j = 0; j < n && o->distinct; j++)
        if (picks[j] == picks[n]) return !refuse(cli, o, val, "an element given twice");
    }
    n++;
    if (!comma) break;
    t = comma + 1;
  }
  if (o->type == EX_DOUBLES && o->sorted) /* insertion sort: a few dozen values */
    for (size_t i = 1; i < n; i++)
      for (size_t j = i; j > 0 && nums[j - 1] > nums[j]; j--) {
        double t = nums[j];
        nums[j] = nums[j - 1];
        nums[j - 1] = t;
      }
  if (o->type == EX_DOUBLES)
    memcpy(o->dest, nums, n * sizeof(double));
  else
    memcpy(o->dest, picks, n * sizeof(int));
  *o->count = n;
  return 1;
}

/* Stores val into o's destination; 0 after a message. */
static int store(const ex_cli *cli, const ex_opt *o, const char *val) {
  double v;
  switch (o->type) {
    case EX_FLAG:
      *(int *)o->dest = 1;
      break;
    case EX_INT:
      if (!number(cli, o, val, val, &v)) return 0;
      *(int *)o->dest = (int)v;
      break;
    case EX_DOUBLE:
      if (!number(cli, o, val, val, &v)) return 0;
      *(double *)o->dest = v;
      break;
    case EX_STRING:
      if (!val[0]) return !refuse(cli, o, val, "empty");
      *(const char **)o->dest = val;
      break;
    case EX_CHOICE: {
      const ex_choice *c = find_choice(o->choices, val);
      if (!c) {
        char names[256], why[300];
        choice_list(o->choices, names, sizeof names);
        snprintf(why, sizeof why, "must be one of %s", names);
        return !refuse(cli, o, val, why);
      }
      *(int *)o->dest = c->value;
      break;
    }
    case EX_DOUBLES:
    case EX_CHOICES:
      if (!list(cli, o, val)) return 0;
      break;
  }
  if (o->given) *o->given = 1;
  return 1;
}

static const ex_opt *find_option(const ex_cli *cli, const char *name, size_t len) {
  for (const ex_opt *o = cli->opts; o->name; o++)
    if (!o->positional && strlen(o->name) == len && !strncmp(o->name, name, len)) return o;
  return NULL;
}

static const ex_opt *next_positional(const ex_cli *cli, int taken) {
  for (const ex_opt *o = cli->opts; o->name; o++)
    if (o->positional && taken-- == 0) return o;
  return NULL;
}

int ex_cli_parse(const ex_cli *cli, int argc, char **argv) {
  int positionals = 0, options_end = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (options_end || a[0] != '-' || !a[1]) {
      const ex_opt *o = next_positional(cli, positionals++);
      if (!o) return ex_cli_error(cli, "unexpected argument '%s'", a);
      if (!store(cli, o, a)) return EX_CLI_BAD;
      continue;
    }
    if (!strcmp(a, "--")) {
      options_end = 1;
      continue;
    }
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      ex_cli_usage(cli, stdout);
      return EX_CLI_DONE;
    }
    if (!strcmp(a, "--version")) {
      printf("%s (libmagswim %s)\n", cli->prog, ms_version_string());
      return EX_CLI_DONE;
    }
    const char *eq = strchr(a, '=');
    const ex_opt *o =
        a[1] == '-' ? find_option(cli, a + 2, eq ? (size_t)(eq - a - 2) : strlen(a + 2)) : NULL;
    if (!o) {
      char shown[128];
      snprintf(shown, sizeof shown, "%.*s", eq ? (int)(eq - a) : (int)strlen(a), a);
      return ex_cli_error(cli, "unknown option '%s'", shown);
    }
    const char *val = eq ? eq + 1 : NULL;
    if (o->type == EX_FLAG) {
      if (val) return ex_cli_error(cli, "--%s takes no value (given '%s')", o->name, val);
    } else if (!val) {
      if (i + 1 >= argc) return ex_cli_error(cli, "--%s needs a value", o->name);
      val = argv[++i];
    }
    if (!store(cli, o, val ? val : "")) return EX_CLI_BAD;
  }
  return EX_CLI_RUN;
}

/* The default as shown in --help: from deflt, else from the destination. */
static void default_text(const ex_opt *o, char *buf, size_t len) {
  buf[0] = '\0';
  if (o->deflt) {
    snprintf(buf, len, "%s", o->deflt);
    return;
  }
  size_t n = 0;
  switch (o->type) {
    case EX_FLAG:
      break;
    case EX_INT:
      snprintf(buf, len, "%d", *(const int *)o->dest);
      break;
    case EX_DOUBLE:
      snprintf(buf, len, "%g", *(const double *)o->dest);
      break;
    case EX_STRING:
      if (*(const char *const *)o->dest) snprintf(buf, len, "%s", *(const char *const *)o->dest);
      break;
    case EX_CHOICE:
      snprintf(buf, len, "%s", choice_name(o->choices, *(const int *)o->dest));
      break;
    case EX_DOUBLES:
    case EX_CHOICES:
      for (size_t k = 0; k < *o->count && n < len; k++) {
        if (o->type == EX_DOUBLES)
          n += (size_t)snprintf(buf + n, len - n, "%s%g", k ? "," : "",
                                ((const double *)o->dest)[k]);
        else
          n += (size_t)snprintf(buf + n, len - n, "%s%s", k ? "," : "",
                                choice_name(o->choices, ((const int *)o->dest)[k]));
      }
      break;
  }
}

/* The left column: "--name=ARG" (choices spelled out unless arg is set). */
static void left_text(const ex_opt *o, char *buf, size_t len) {
  char names[256];
  const char *arg = o->arg;
  if (!arg) {
    switch (o->type) {
      case EX_INT:
        arg = "K";
        break;
      case EX_DOUBLE:
        arg = "X";
        break;
      case EX_STRING:
        arg = "FILE";
        break;
      case EX_CHOICE:
        choice_list(o->choices, names, sizeof names);
        arg = names;
        break;
      case EX_DOUBLES:
        arg = "X[,X...]";
        break;
      case EX_CHOICES:
        choice_list(o->choices, names, sizeof names);
        snprintf(names + strlen(names), sizeof names - strlen(names), "[,...]");
        arg = names;
        break;
      case EX_FLAG:
        break;
    }
  }
  if (o->positional)
    snprintf(buf, len, "%s", o->name);
  else if (o->type == EX_FLAG)
    snprintf(buf, len, "--%s", o->name);
  else
    snprintf(buf, len, "--%s=%s", o->name, arg);
}

/* "  left   help [default]", help lines after the first indented to the column. */
static void option_line(FILE *to, const char *left, const char *help, const char *dflt, int width) {
  fprintf(to, "  %-*s ", width, left);
  if ((int)strlen(left) > width) fprintf(to, "\n  %-*s ", width, "");
  for (const char *c = help ? help : ""; *c; c++) {
    fputc(*c, to);
    if (*c == '\n') fprintf(to, "  %-*s ", width, "");
  }
  if (dflt && dflt[0]) fprintf(to, " [%s]", dflt);
  fputc('\n', to);
}

void ex_cli_usage(const ex_cli *cli, FILE *to) {
  char left[512], dflt[LIST_TEXT_MAX];
  int width = 16;
  fprintf(to, "usage: %s [options]", cli->prog);
  for (const ex_opt *o = cli->opts; o->name; o++) {
    if (o->positional) fprintf(to, " [%s]", o->name);
    left_text(o, left, sizeof left);
    int w = (int)strlen(left);
    if (w > width && w <= 30) width = w;
  }
  fprintf(to, "\n");
  if (cli->summary) fprintf(to, "%s\n", cli->summary);
  for (const ex_opt *o = cli->opts; o->name; o++) {
    left_text(o, left, sizeof left);
    default_text(o, dflt, sizeof dflt);
    option_line(to, left, o->help, dflt, width);
  }
  option_line(to, "-h, --help", "this text", NULL, width);
  option_line(to, "--version", "the library's version", NULL, width);
  if (cli->epilog) fprintf(to, "%s\n", cli->epilog);
}
