/* The accumulation along accepted steps; see pair_track.h. */
#include "pair_track.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

double pair_dist3(const double a[3], const double b[3]) {
  double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

double pair_sep_of(const pair_track *a) {
  return pair_dist3(a->c[0], a->c[1]);
}

void pair_tracker_log(pair_tracker *k) {
  if (k->nlog == k->caplog) {
    size_t cap = k->caplog ? 2 * k->caplog : 4096;
    pair_track *t = realloc(k->log, cap * sizeof *t);
    if (!t) {
      k->err = MS_ERR_NOMEM;
      return;
    }
    k->log = t;
    k->caplog = cap;
  }
  k->log[k->nlog++] = k->now;
}

static void tracker_gap(pair_tracker *k) {
  for (int s = 0; s < 2; s++)
    if (ms_swimmer_get_positions(k->sw[s], k->pos[s], 3 * k->np) != MS_OK) k->err = MS_ERR_STATE;
  const size_t n = k->np;
  for (size_t i = 0; i < n; i++) {
    double ri = i + 1 == n ? k->radius_sphere : k->radius_bead;
    for (size_t j = 0; j < n; j++) {
      double rj = j + 1 == n ? k->radius_sphere : k->radius_bead;
      double g = pair_dist3(k->pos[0] + 3 * i, k->pos[1] + 3 * j) - ri - rj;
      if (g < k->min_gap) k->min_gap = g;
    }
  }
}

void pair_tracker_start(pair_tracker *k) {
  for (int s = 0; s < 2; s++) ms_swimmer_sphere_centre(k->sw[s], k->now.c[s]);
  const double *a = k->now.c[0], *b = k->now.c[1];
  k->now.theta = atan2(b[2] - a[2], b[1] - a[1]);
  k->now.arc = 0;
  k->now.away[0] = k->now.away[1] = k->now.tan[0] = k->now.tan[1] = 0;
  k->min_gap = INFINITY;
  k->err = MS_OK;
  tracker_gap(k);
}

/* One accepted step: the increments of theta, h dtheta and each swimmer's
 * displacement, resolved along the separation at the middle of the step. */
static void tracker_step(pair_tracker *k) {
  double c[2][3], r0[3], r1[3];
  for (int s = 0; s < 2; s++) ms_swimmer_sphere_centre(k->sw[s], c[s]);
  for (int i = 0; i < 3; i++) {
    r0[i] = k->now.c[1][i] - k->now.c[0][i];
    r1[i] = c[1][i] - c[0][i];
  }
  double h0 = sqrt(r0[0] * r0[0] + r0[1] * r0[1] + r0[2] * r0[2]);
  double h1 = sqrt(r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2]);
  double dth = atan2(r1[2], r1[1]) - atan2(r0[2], r0[1]);
  while (dth > M_PI) dth -= 2 * M_PI;
  while (dth <= -M_PI) dth += 2 * M_PI;
  k->now.theta += dth;
  k->now.arc += 0.5 * (h0 + h1) * dth;
  double e[3] = {r0[0] + r1[0], r0[1] + r1[1], r0[2] + r1[2]};
  double ne = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  double tau[3] = {0, -e[2], e[1]}; /* x x e: the direction of increasing theta */
  double nt = sqrt(tau[1] * tau[1] + tau[2] * tau[2]);
  for (int s = 0; s < 2; s++) {
    double d[3] = {c[s][0] - k->now.c[s][0], c[s][1] - k->now.c[s][1], c[s][2] - k->now.c[s][2]};
    double sgn = s == 1 ? 1.0 : -1.0; /* away from the other swimmer; theta grows */
    if (ne > 0) k->now.away[s] += sgn * (d[0] * e[0] + d[1] * e[1] + d[2] * e[2]) / ne;
    if (nt > 0) k->now.tan[s] += sgn * (d[1] * tau[1] + d[2] * tau[2]) / nt;
    memcpy(k->now.c[s], c[s], sizeof c[s]);
  }
  tracker_gap(k);
}

ms_status pair_tracker_on_step(double t, double t_end, uint64_t steps, void *user) {
  (void)t_end;
  (void)steps;
  pair_tracker *k = user;
  tracker_step(k);
  k->now.t = t;
  if (k->logging) pair_tracker_log(k);
  return MS_OK;
}
