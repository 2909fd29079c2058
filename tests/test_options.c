/* The examples' command-line parser (examples/options.c) and swim's table
 * on it (examples/swim_options.c), called directly: every kind of bad
 * argument is refused with EX_CLI_BAD and a message that names the option
 * and the value, good ones land where the table says, and --help shows
 * every option with the value it defaults to. tests/cli_check.py runs the
 * programs themselves with bad command lines. */
#include "ms_test.h"

#include "options.h"
#include "swim_options.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Output of one parse: its result and what it printed on stdout and stderr. */
typedef struct captured {
  int rc;
  char out[8192], err[1024];
} captured;

/* Reads and empties the temporary file behind fd into buf. */
static void drain(FILE *f, char *buf, size_t len) {
  fflush(f);
  rewind(f);
  size_t n = fread(buf, 1, len - 1, f);
  buf[n] = '\0';
}

/* Runs parse(argv) with stdout and stderr sent to temporary files. */
typedef int (*parse_fn)(int argc, char **argv, void *user);

static captured run_captured(parse_fn parse, void *user, int argc, char **argv) {
  captured c;
  FILE *o = tmpfile(), *e = tmpfile();
  assert_non_null(o);
  assert_non_null(e);
  fflush(stdout);
  fflush(stderr);
  int saved_out = dup(1), saved_err = dup(2);
  dup2(fileno(o), 1);
  dup2(fileno(e), 2);
  c.rc = parse(argc, argv, user);
  fflush(stdout);
  fflush(stderr);
  dup2(saved_out, 1);
  dup2(saved_err, 2);
  close(saved_out);
  close(saved_err);
  drain(o, c.out, sizeof c.out);
  drain(e, c.err, sizeof c.err);
  fclose(o);
  fclose(e);
  return c;
}

/* A table with one option of every type. */
typedef struct values {
  int flag, k, pick, picks[3];
  double x, y, list[4], ordered[4];
  size_t n_list, n_picks, n_ordered;
  const char *file, *pos;
  int k_given;
} values;

static const ex_choice colours[] = {{"red", 10}, {"green", 20}, {"blue", 30}, {NULL, 0}};

static int parse_values(int argc, char **argv, void *user) {
  values *v = user;
  const ex_opt opts[] = {
      {"flag", EX_FLAG, &v->flag, .help = "a flag"},
      {"k", EX_INT, &v->k, .help = "an even count", .given = &v->k_given, .min = 2, .max = 64,
       .bounds = EX_GE_MIN | EX_LE_MAX, .multiple_of = 2},
      {"x", EX_DOUBLE, &v->x, .help = "a positive number", EX_POSITIVE},
      {"y", EX_DOUBLE, &v->y, .help = "a fraction", .min = 0, .max = 1,
       .bounds = EX_GE_MIN | EX_LT_MAX},
      {"colour", EX_CHOICE, &v->pick, .choices = colours, .help = "one colour"},
      {"colours", EX_CHOICES, v->picks, .choices = colours, .count = &v->n_picks, .max_count = 3,
       .distinct = 1, .help = "some colours"},
      {"list", EX_DOUBLES, v->list, .count = &v->n_list, .max_count = 4, .distinct = 1,
       .help = "numbers", EX_POSITIVE},
      {"ordered", EX_DOUBLES, v->ordered, .count = &v->n_ordered, .max_count = 4, .sorted = 1,
       .help = "numbers, stored in increasing order"},
      {"file", EX_STRING, &v->file, .help = "a file"},
      {"input", EX_STRING, &v->pos, .positional = 1, .help = "a positional argument"},
      EX_OPT_END};
  const ex_cli cli = {"prog", "A test table.", opts, NULL};
  return ex_cli_parse(&cli, argc, argv);
}

static values defaults(void) {
  values v = {.k = 8,
              .x = 2.385,
              .y = 0.5,
              .pick = 20,
              .list = {1.5, 2.5},
              .n_list = 2,
              .picks = {10},
              .n_picks = 1,
              .file = "in.txt"};
  return v;
}

#define ARGS(...)             \
  (char *[]) {                \
    "prog", __VA_ARGS__, NULL \
  }
#define NARGS(...) (int)(sizeof((char *[]){"prog", __VA_ARGS__}) / sizeof(char *))

/* Parses the arguments against the test table from its defaults. */
#define PARSE(v, ...) run_captured(parse_values, &(v), NARGS(__VA_ARGS__), ARGS(__VA_ARGS__))

/* Refused: EX_CLI_BAD, nothing on stdout, a message naming both strings. */
static void assert_refused(const captured *c, const char *option, const char *value) {
  if (c->rc != EX_CLI_BAD || strstr(c->err, option) == NULL ||
      (value && strstr(c->err, value) == NULL) || c->out[0]) {
    print_error("rc %d, stderr '%s', stdout '%s'; expected a refusal naming '%s' and '%s'\n", c->rc,
                c->err, c->out, option, value ? value : "");
    fail();
  }
}

static void test_values_land(void **state) {
  (void)state;
  values v = defaults();
  captured c =
      PARSE(v, "--flag", "--k=12", "--x", "1e-300", "--y=0", "--colour=blue", "--colours=green,red",
            "--list=3,1,2", "--ordered=2.5,-1,2.5,0", "--file", "-", "data");
  assert_int_equal(c.rc, EX_CLI_RUN);
  assert_string_equal(c.err, "");
  assert_int_equal(v.flag, 1);
  assert_int_equal(v.k, 12);
  assert_int_equal(v.k_given, 1);
  assert_true(v.x == 1e-300); /* the bound is > 0: the smallest normal passes */
  assert_true(v.y == 0);      /* and >= 0 includes 0 */
  assert_int_equal(v.pick, 30);
  assert_int_equal(v.n_picks, 2);
  assert_int_equal(v.picks[0], 20);
  assert_int_equal(v.picks[1], 10);
  assert_int_equal(v.n_list, 3);
  assert_true(v.list[0] == 3 && v.list[1] == 1 && v.list[2] == 2); /* in the given order */
  /* sorted, repeats allowed (not distinct), no bounds */
  assert_int_equal(v.n_ordered, 4);
  assert_true(v.ordered[0] == -1 && v.ordered[1] == 0 && v.ordered[2] == 2.5 &&
              v.ordered[3] == 2.5);
  assert_string_equal(v.file, "-"); /* a value may start with a dash */
  assert_string_equal(v.pos, "data");
}

static void test_defaults_kept(void **state) {
  (void)state;
  values v = defaults(), d = defaults();
  captured c = PARSE(v, "--");
  assert_int_equal(c.rc, EX_CLI_RUN);
  assert_int_equal(v.k, d.k);
  assert_int_equal(v.k_given, 0);
  assert_true(v.x == d.x && v.y == d.y && v.n_list == 2 && v.list[1] == 2.5);
  assert_int_equal(v.pick, 20);
  assert_null(v.pos);
  /* after "--" a dash is an argument */
  c = PARSE(v, "--", "--flag");
  assert_int_equal(c.rc, EX_CLI_RUN);
  assert_int_equal(v.flag, 0);
  assert_string_equal(v.pos, "--flag");
}

static void test_unknown_and_stray(void **state) {
  (void)state;
  values v = defaults();
  captured c = PARSE(v, "-xyz");
  assert_refused(&c, "'-xyz'", NULL);
  c = PARSE(v, "--nope=3");
  assert_refused(&c, "'--nope'", NULL);
  c = PARSE(v, "--fla"); /* no abbreviations */
  assert_refused(&c, "'--fla'", NULL);
  c = PARSE(v, "one", "two"); /* one positional slot */
  assert_refused(&c, "'two'", NULL);
  c = PARSE(v, "--flag=1");
  assert_refused(&c, "--flag", "'1'");
  c = PARSE(v, "--x");
  assert_refused(&c, "--x", NULL);
  assert_non_null(strstr(c.err, "needs a value"));
}

static void test_numbers_refused(void **state) {
  (void)state;
  static const char *const bad_ints[][2] = {
      {"--k=abc", "'abc'"}, {"--k=1.5", "'1.5'"},
      {"--k=", "''"},       {"--k=0", "'0'"},
      {"--k=66", "'66'"},   {"--k=7", "'7'"},
      {"--k=12x", "'12x'"}, {"--k=99999999999", "'99999999999'"}};
  for (size_t i = 0; i < sizeof bad_ints / sizeof bad_ints[0]; i++) {
    values v = defaults();
    captured c = PARSE(v, (char *)bad_ints[i][0]);
    assert_refused(&c, "--k", bad_ints[i][1]);
    assert_int_equal(v.k, 8); /* a refused value is not stored */
  }
  static const char *const bad_doubles[][2] = {
      {"--x=0", "'0'"},         {"--x=-1", "'-1'"}, {"--x=nan", "'nan'"},   {"--x=inf", "'inf'"},
      {"--x=1e999", "'1e999'"}, {"--y=1", "'1'"},   {"--y=-0.1", "'-0.1'"}, {"--x= ", "' '"}};
  for (size_t i = 0; i < sizeof bad_doubles / sizeof bad_doubles[0]; i++) {
    values v = defaults();
    captured c = PARSE(v, (char *)bad_doubles[i][0]);
    assert_refused(&c, bad_doubles[i][0][2] == 'x' ? "--x" : "--y", bad_doubles[i][1]);
    assert_true(v.x == 2.385 && v.y == 0.5);
  }
  /* the message gives the bound */
  values v = defaults();
  captured c = PARSE(v, "--y=1");
  assert_non_null(strstr(c.err, "in [0, 1)"));
}

static void test_lists_refused(void **state) {
  (void)state;
  static const char *const bad[] = {
      "--list=1,,2",       "--list=1,",          "--list=,1",    "--list=",
      "--list=1,2,1",      "--list=1,2,3,4,5",   "--list=1,-2",  "--colours=red,,blue",
      "--colours=red,red", "--colours=red,pink", "--colour=pink"};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    values v = defaults();
    captured c = PARSE(v, (char *)bad[i]);
    const char *eq = strchr(bad[i], '=');
    char opt[32], val[32];
    snprintf(opt, sizeof opt, "%.*s", (int)(eq - bad[i]), bad[i]);
    snprintf(val, sizeof val, "'%s'", eq + 1);
    assert_refused(&c, opt, val);
    assert_int_equal(v.n_list, 2); /* the default list is kept whole */
    assert_int_equal(v.n_picks, 1);
  }
}

static void test_help_shows_defaults(void **state) {
  (void)state;
  values v = defaults();
  captured c = PARSE(v, "--help");
  assert_int_equal(c.rc, EX_CLI_DONE);
  assert_int_equal(ex_cli_exit(c.rc), 0);
  static const char *const shown[] = {
      "--flag ", "--k=K", "[8]",       "--x=X",    "[2.385]", "[0.5]",    "--colour=red|green|blue",
      "[green]", "[red]", "[1.5,2.5]", "[in.txt]", "input",   "--version"};
  for (size_t i = 0; i < sizeof shown / sizeof shown[0]; i++)
    if (!strstr(c.out, shown[i])) {
      print_error("--help lacks '%s':\n%s\n", shown[i], c.out);
      fail();
    }
  c = PARSE(v, "-h");
  assert_int_equal(c.rc, EX_CLI_DONE);
  assert_non_null(strstr(c.out, "usage: prog"));
  c = PARSE(v, "--version");
  assert_int_equal(c.rc, EX_CLI_DONE);
  assert_non_null(strstr(c.out, MS_VERSION_STRING));
}

static int parse_swim(int argc, char **argv, void *user) {
  return swim_parse(argc, argv, user);
}

#define SWIM(o, ...) run_captured(parse_swim, &(o), NARGS(__VA_ARGS__), ARGS(__VA_ARGS__))

static void test_swim_line(void **state) {
  (void)state;
  swim_options o;
  /* the defaults: adaptive steps at 3e-5, fixed steps when --dt is given */
  captured c = run_captured(parse_swim, &o, 1, (char *[]){"swim", NULL});
  assert_int_equal(c.rc, EX_CLI_RUN);
  assert_true(o.c.tol == SWIM_DEFAULT_TOL && o.c.dt == 0);
  c = SWIM(o, "--dt=0.01");
  assert_int_equal(c.rc, EX_CLI_RUN);
  assert_true(o.c.tol == 0 && o.c.dt == 0.01);
  c = SWIM(o, "--dt=0.01", "--tol=1e-4");
  assert_true(o.c.tol == 1e-4 && o.c.dt == 0.01);
  c = SWIM(o, "--field=rotating", "--level=torques", "--backend=periodic");
  assert_int_equal(o.c.field, MS_FIELD_ROTATING);
  assert_int_equal(o.c.level, MS_FCM_TORQUES);
  assert_int_equal(o.c.backend, MS_FLUID_PERIODIC);
  c = SWIM(o, "--backend=ewald");
  assert_int_equal(c.rc, EX_CLI_RUN);
  assert_int_equal(o.c.backend, MS_FLUID_PERIODIC_EWALD);
  /* the refusals: the bad option named, not the program */
  c = SWIM(o, "-xyz");
  assert_refused(&c, "'-xyz'", NULL);
  c = SWIM(o, "--N=0");
  assert_refused(&c, "--N", "'0'");
  c = SWIM(o, "--tol=0.5");
  assert_refused(&c, "--tol", "'0.5'");
  c = SWIM(o, "--stepper=explicit");
  assert_refused(&c, "--dt", NULL);
  c = SWIM(o, "--stepper=explicit", "--dt=1e-7", "--tol=1e-5");
  assert_refused(&c, "--tol", NULL);
  /* --help names every option swim has, with the true defaults */
  c = SWIM(o, "--help");
  assert_int_equal(c.rc, EX_CLI_DONE);
  static const char *const shown[] = {
      "--field=",  "--level=",        "--backend=",  "--stepper=", "--Mn=",
      "--Sp=",     "--h0=",           "--N=",        "--R=",       "--tol=X",
      "[3e-5",     "--dt=",           "adaptive",    "--penalty=", "--periods=",
      "[12]",      "--min-periods=",  "--converge=", "--box=",     "--grid-tol=",
      "--output=FILE", "--output-format=", "--frames-per-period=", "[20]",   "--output-fields=",
      "--quiet",     "--version"};
  for (size_t i = 0; i < sizeof shown / sizeof shown[0]; i++)
    if (!strstr(c.out, shown[i])) {
      print_error("swim --help lacks '%s':\n%s\n", shown[i], c.out);
      fail();
    }
  assert_null(strstr(c.out, "T/1000"));
  assert_null(strstr(c.out, "--output-every")); /* frames at fixed times, not step counts */
}

/* --output picks the trajectory's formats from FILE's ending or
 * --output-format; the format options alone, or contradicting FILE, are
 * refused before anything runs. */
static void test_swim_output(void **state) {
  (void)state;
  swim_options o;
  captured c = run_captured(parse_swim, &o, 1, (char *[]){"swim", NULL});
  assert_null(o.output);
  assert_int_equal(o.frames_per_period, 20);
  assert_int_equal(o.output_formats, 0);
  static const struct {
    const char *arg[3];
    unsigned formats;
  } picks[] = {
      {{"--output=run.xyz"}, MS_TRAJ_XYZ},
      {{"--output=out/run.pvd"}, MS_TRAJ_VTP},
      {{"--output=run.vtp"}, MS_TRAJ_VTP},
      {{"--output=run"}, MS_TRAJ_XYZ | MS_TRAJ_VTP},
      {{"--output=run.dat"}, MS_TRAJ_XYZ | MS_TRAJ_VTP},
      {{"--output=run", "--output-format=xyz"}, MS_TRAJ_XYZ},
      {{"--output=run", "--output-format=vtp"}, MS_TRAJ_VTP},
      {{"--output=run.xyz", "--output-format=xyz"}, MS_TRAJ_XYZ},
      {{"--output=run.pvd", "--output-format=auto"}, MS_TRAJ_VTP},
  };
  for (size_t i = 0; i < sizeof picks / sizeof picks[0]; i++) {
    char *argv[4] = {"swim", (char *)picks[i].arg[0], (char *)picks[i].arg[1], NULL};
    c = run_captured(parse_swim, &o, picks[i].arg[1] ? 3 : 2, argv);
    assert_int_equal(c.rc, EX_CLI_RUN);
    if (o.output_formats != picks[i].formats) {
      print_error("%s %s: formats %u, want %u\n", argv[1], argv[2] ? argv[2] : "",
                  o.output_formats, picks[i].formats);
      fail();
    }
    assert_int_equal(o.output_fields, 0);
  }
  c = SWIM(o, "--output=run", "--frames-per-period=7", "--output-fields=velocities,moments");
  assert_int_equal(c.rc, EX_CLI_RUN);
  assert_int_equal(o.frames_per_period, 7);
  assert_int_equal(o.output_fields, MS_TRAJ_VELOCITIES | MS_TRAJ_MOMENTS);
  c = SWIM(o, "--output=run", "--output-fields=forces");
  assert_int_equal(o.output_fields, MS_TRAJ_FORCES);
  c = SWIM(o, "--output=run.xyz", "--output-format=vtp");
  assert_refused(&c, "--output-format=vtp", "run.xyz");
  c = SWIM(o, "--output=run.pvd", "--output-format=both");
  assert_refused(&c, "--output-format=both", "run.pvd");
  c = SWIM(o, "--frames-per-period=5");
  assert_refused(&c, "--frames-per-period", "--output");
  c = SWIM(o, "--output-format=xyz");
  assert_refused(&c, "--output-format", "--output");
  c = SWIM(o, "--output-fields=forces");
  assert_refused(&c, "--output-fields", "--output");
  c = SWIM(o, "--output=run", "--frames-per-period=0");
  assert_refused(&c, "--frames-per-period", "'0'");
  c = SWIM(o, "--output=run", "--output-format=pdb");
  assert_refused(&c, "--output-format", "'pdb'");
  c = SWIM(o, "--output=run", "--output-fields=moments,moments");
  assert_refused(&c, "--output-fields", "moments");
  c = SWIM(o, "--output=run", "--output-every=3");
  assert_refused(&c, "'--output-every'", NULL);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_values_land),       cmocka_unit_test(test_defaults_kept),
      cmocka_unit_test(test_unknown_and_stray), cmocka_unit_test(test_numbers_refused),
      cmocka_unit_test(test_lists_refused),     cmocka_unit_test(test_help_shows_defaults),
      cmocka_unit_test(test_swim_line),         cmocka_unit_test(test_swim_output),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
