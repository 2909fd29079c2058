/* Each swimmer's motion alone, from its straight start: what the placement
 * judges contacts by; see suspension.h. */
#include "suspension.h"

#include <stdlib.h>
#include <string.h>

static int fail(const char *what, ms_status st, const char *detail) {
  fprintf(stderr, "suspension: lone path: %s: %s%s%s\n", what, ms_strerror(st),
          detail[0] ? ": " : "", detail);
  return 1;
}

/* One swimmer on axis b, its midpoint at the origin at t = 0. */
static int one_path(const ms_swimmer_params *sp, const ms_field *field, const ms_fluid_params *qp,
                    const ms_stepper_params *tp, const double *along, const double b[3],
                    const double *times, size_t nsamp, double *x) {
  const size_t np = (size_t)sp->n_beads + 1;
  ms_swimmer *sw = NULL;
  ms_fluid *fl = NULL;
  ms_stepper *st = NULL;
  char msg[512] = "";
  int rc = 1;
  ms_status s = ms_swimmer_create(sp, &sw);
  if (s != MS_OK) {
    fail("swimmer", s, "");
    goto done;
  }
  double F[9], centre[3];
  susp_frame_for_axis(b, F);
  for (int k = 0; k < 3; k++) centre[k] = along[np - 1] * b[k];
  if ((s = ms_swimmer_place(sw, centre, F)) != MS_OK) {
    fail("placing", s, ms_swimmer_last_error(sw));
    goto done;
  }
  if ((s = ms_fluid_create_for_swimmers(qp, &sw, 1, &fl)) != MS_OK) {
    fail("fluid", s, "");
    goto done;
  }
  if ((s = ms_stepper_create_ex(tp, &sw, 1, field, fl, &st, msg, sizeof msg)) != MS_OK) {
    fail("stepper", s, msg);
    goto done;
  }
  for (size_t q = 0; q < nsamp; q++) {
    if (q > 0 && (s = ms_stepper_advance(st, times[q])) != MS_OK) {
      fail("step", s, ms_stepper_last_error(st));
      goto done;
    }
    ms_swimmer_get_positions(sw, x + 3 * np * q, 3 * np);
  }
  rc = 0;
done:
  ms_stepper_destroy(st);
  ms_fluid_destroy(fl);
  ms_swimmer_destroy(sw);
  return rc;
}

/* The straight start's fold is fast: 512 samples in the first period and
 * 128 in each later one keep every particle's move between two samples
 * below the default gap's half (tests/test_suspension.c). */
enum { FIRST_SAMPLES = 512, LATER_SAMPLES = 128 };

size_t susp_check_samples(int periods) {
  return FIRST_SAMPLES + (size_t)(periods - 1) * LATER_SAMPLES + 1;
}

void susp_check_times(double T, int periods, double *times) {
  const size_t n = susp_check_samples(periods);
  for (size_t q = 0; q < n; q++)
    times[q] = q <= FIRST_SAMPLES ? (double)q * (T / FIRST_SAMPLES)
                                  : T + (double)(q - FIRST_SAMPLES) * (T / LATER_SAMPLES);
}

int susp_lone_paths(const ms_swimmer_params *sp, const ms_field *field, const ms_fluid_params *qp,
                    const ms_stepper_params *tp, const double *along, const double *axes,
                    size_t n, int same, const double *times, size_t nsamp, int quiet,
                    double *x) {
  const size_t per = 3 * ((size_t)sp->n_beads + 1) * nsamp; /* doubles per swimmer */
  double w = ex_now();
  for (size_t i = 0; i < n; i++) {
    if (same && i > 0) {
      memcpy(x + per * i, x, per * sizeof(double));
      continue;
    }
    if (one_path(sp, field, qp, tp, along, axes + 3 * i, times, nsamp, x + per * i)) return 1;
    if (!quiet && (ex_now() - w > 2 || i + 1 == n)) {
      w = ex_now();
      fprintf(stderr, "\r  lone paths for the placement: %zu of %zu   ", i + 1, n);
      fflush(stderr);
    }
  }
  if (!quiet && !same) fputc('\n', stderr);
  return 0;
}
