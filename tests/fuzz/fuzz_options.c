/* Fuzz target: the option parsing of the examples. swim_parse() of the
 * examples' support library (examples/swim_options.c) is the parser swim
 * runs, on the table parser of examples/options.c. The input is split at
 * NUL bytes into argv[1..] (at most 32 arguments). The first byte picks the
 * mode: even runs swim_parse(); odd feeds one string to the shared value
 * parsers ex_parse_double() and ex_parse_int().
 *
 * Invariants: swim_parse() returns 0, 1 or 2; when it accepts, the values
 * it accepted are in the ranges its --help states (so they reach the
 * library only as valid parameters or a clean refusal); the value parsers
 * accept only finite numbers and ints within +-1e9. */
#include "fuzz.h"

#include "swim_options.h"

#include <fcntl.h>
#include <unistd.h>

/* swim_parse() prints usage and complaints: they go to /dev/null while it runs
 * (unless MS_FUZZ_VERBOSE=1, e.g. to read a crash report of a replayed
 * input), and the fuzzer's and sanitizers' own reports stay visible. */
static int devnull = -1;

int LLVMFuzzerInitialize(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  const char *v = getenv("MS_FUZZ_VERBOSE");
  if (!(v && v[0] == '1')) devnull = open("/dev/null", O_WRONLY);
  return 0;
}

static int quiet_parse(int argc, char **argv, swim_options *o) {
  int saved[2] = {-1, -1};
  if (devnull >= 0) {
    fflush(stdout);
    fflush(stderr);
    saved[0] = dup(1);
    saved[1] = dup(2);
    dup2(devnull, 1);
    dup2(devnull, 2);
  }
  int r = swim_parse(argc, argv, o);
  if (devnull >= 0) {
    fflush(stdout);
    fflush(stderr);
    for (int k = 0; k < 2; k++)
      if (saved[k] >= 0) {
        dup2(saved[k], k + 1);
        close(saved[k]);
      }
  }
  return r;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size == 0 || size > 4096) return 0;
  char *text = malloc(size);
  if (!text) return 0;
  memcpy(text, data + 1, size - 1);
  text[size - 1] = '\0'; /* the last argument ends at the input's end */
  if (data[0] & 1) {
    double d = 2.385;
    int i = 7;
    if (ex_parse_double(text, &d)) FZ_REQUIRE(isfinite(d), "ex_parse_double('%s') = %g", text, d);
    else FZ_REQUIRE(d == 2.385, "ex_parse_double wrote on failure");
    if (ex_parse_int(text, &i)) FZ_REQUIRE(i >= -1000000000 && i <= 1000000000, "ex_parse_int");
    else FZ_REQUIRE(i == 7, "ex_parse_int wrote on failure");
    free(text);
    return 0;
  }
  char *argv[34];
  int argc = 0;
  static char arg0[] = "swim";
  argv[argc++] = arg0;
  for (size_t k = 0; k < size - 1 && argc < 33;) {
    argv[argc++] = text + k;
    k += strlen(text + k) + 1;
  }
  argv[argc] = NULL;
  swim_options o;
  int r = quiet_parse(argc, argv, &o);
  FZ_REQUIRE(r == 0 || r == 1 || r == 2, "parse returned %d", r);
  if (r == 0) {
    const ex_config *c = &o.c;
    FZ_REQUIRE(c->Mn > 0 && c->Sp > 0 && c->h0 >= 0 && c->R > 0 && c->dt >= 0 &&
                   c->penalty_scale > 0 && c->grid_tol > 0 && c->box >= 0,
               "parse accepted an out-of-range value");
    FZ_REQUIRE(isfinite(c->Mn) && isfinite(c->Sp) && isfinite(c->h0) && isfinite(c->R) &&
                   isfinite(c->dt) && isfinite(c->box) && isfinite(o.converge),
               "parse accepted a non-finite value");
    FZ_REQUIRE(c->N >= 1 && c->N <= MS_MAX_BEADS, "N = %d", c->N);
    FZ_REQUIRE(o.periods >= 1 && o.min_periods >= 2, "counts");
    /* the writer's parameters swim would pass: valid, or no output at all */
    FZ_REQUIRE(o.frames_per_period >= 1 && o.frames_per_period <= 10000, "frames %d",
               o.frames_per_period);
    if (o.output) {
      ms_trajectory_params tp;
      ms_trajectory_params_default(&tp);
      tp.formats = o.output_formats;
      tp.fields = o.output_fields;
      tp.interval = 2 * M_PI / o.frames_per_period;
      FZ_REQUIRE(ms_trajectory_params_check(&tp, NULL, 0) == MS_OK, "trajectory params %u %u",
                 o.output_formats, o.output_fields);
    } else {
      FZ_REQUIRE(o.output_formats == 0 && o.output_fields == 0, "formats without --output");
    }
    FZ_REQUIRE(c->level >= MS_FCM_FORCES && c->level <= MS_FCM_FULL, "level");
    FZ_REQUIRE(c->method != MS_METHOD_EXPLICIT || c->dt > 0, "explicit without dt");
    /* what ex_sim_create() does first: the dimensionless mapping must
     * accept the parsed numbers or refuse them with a status */
    ms_dimensionless d;
    ms_dimensionless_default(&d);
    d.Mn = c->Mn;
    d.Sp = c->Sp;
    d.h0 = c->h0;
    d.n_beads = c->N;
    double L = c->N * (2 * d.bead_radius + d.link_length) - d.link_length;
    d.R_over_L = c->R * d.bead_radius / L;
    ms_swimmer_params sp;
    ms_field_params fp;
    ms_field_params_default(&fp);
    ms_status st = ms_dimensionless_to_params(&d, &sp, &fp);
    FZ_REQUIRE(st == MS_OK || st == MS_ERR_INVALID || st == MS_ERR_NONFINITE, "to_params: %s",
               ms_status_name(st));
  }
  free(text);
  return 0;
}
