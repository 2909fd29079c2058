/* The path a scene takes (stepper.h, ms_stepper_create_path): the dense
 * coupled method of stepper_handle.c over the whole scene, or the
 * clustered path of swarm.c driving a shell of the whole scene. The public
 * creation, stepping and destruction are here, above both. */
#include "stepper_internal.h"

#include "swarm.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Clusters the automatic choice needs: measured per period at the torques
 * level, 2 and 4 swimmers 1.5 L apart ran faster dense (0.95 s against
 * 1.33, 3.7 against 4.2), 8 faster clustered (10.9 s against 16.5);
 * docs/performance.md, "Many swimmers". */
#define MS__AUTO_CLUSTERS_MIN 8

ms_status ms_path_params_default(ms_path_params *p) {
  if (!p) return MS_ERR_NULL;
  memset(p, 0, sizeof *p);
  p->path = MS_PATH_AUTO;
  p->memory_limit = 4294967296.0;
  /* intervals adaptive below 1/64 period: at least 64 samples a beat,
   * whatever the coupling error estimate says (docs/swarm.md#stepping) */
  p->coupling_interval = 1.0 / 64.0;
  p->coupling_tol = 0.0;
  p->extrapolation = 2;
  p->order = 8;
  p->theta = 0.5;
  p->cluster_reach = 1.5;
  return MS_OK;
}

static ms_status check_path(const ms_path_params *p, char *msg) {
  if (p->path != MS_PATH_AUTO && p->path != MS_PATH_DENSE && p->path != MS_PATH_CLUSTERS)
    return ms__fail(msg, MS_ERR_INVALID, "path %d is not AUTO (0), DENSE (1) or CLUSTERS (2)",
                    (int)p->path);
  const double v[5] = {p->memory_limit, p->coupling_interval, p->coupling_tol, p->theta,
                       p->cluster_reach};
  const char *names[5] = {"memory_limit", "coupling_interval", "coupling_tol", "theta",
                          "cluster_reach"};
  for (int i = 0; i < 5; i++)
    if (!isfinite(v[i])) return ms__fail(msg, MS_ERR_NONFINITE, "path %s is not finite", names[i]);
  if (!(p->memory_limit > 0))
    return ms__fail(msg, MS_ERR_INVALID, "memory_limit = %g bytes must be > 0", p->memory_limit);
  if (!(p->coupling_interval >= 0 && p->coupling_interval <= 1))
    return ms__fail(msg, MS_ERR_INVALID,
                    "coupling_interval = %g periods must be in (0, 1], or 0 (no limit)",
                    p->coupling_interval);
  if (!(p->coupling_tol >= 0))
    return ms__fail(msg, MS_ERR_INVALID, "coupling_tol = %g must be >= 0 (0: the stepper's tol)",
                    p->coupling_tol);
  if (p->extrapolation < 0 || p->extrapolation > 3)
    return ms__fail(msg, MS_ERR_INVALID, "extrapolation = %d must be in [0, 3]", p->extrapolation);
  if (p->order < 0 || p->order > 12)
    return ms__fail(msg, MS_ERR_INVALID, "order = %d must be in [0, 12]", p->order);
  if (!(p->theta >= 0 && p->theta < 1))
    return ms__fail(msg, MS_ERR_INVALID, "theta = %g must be in [0, 1)", p->theta);
  if (!(p->cluster_reach >= 1))
    return ms__fail(msg, MS_ERR_INVALID, "cluster_reach = %g must be >= 1", p->cluster_reach);
  return MS_OK;
}

ms_status ms_path_params_check(const ms_path_params *p, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st = p ? check_path(p, buf) : ms__fail(buf, MS_ERR_NULL, "path params are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}

/* The refusal of a scene above the memory limit. */
static ms_status too_big(const char *path, double bytes, const ms_path_params *pp, size_t np,
                         char *msg) {
  return ms__fail(msg, MS_ERR_NOMEM,
                  "stepper create: the %s path needs an estimated %.4g MB for %zu particles, "
                  "above memory_limit = %.4g MB (ms_stepper_create_path)",
                  path, bytes / 1048576.0, np, pp->memory_limit / 1048576.0);
}

/* The clustered path's part of a checkpoint (ms__path_state). */
static size_t swarm_bytes(const ms_stepper *s) { return ms__swarm_state_bytes(s->swarm); }
static void swarm_save(const ms_stepper *s, unsigned char *b) { ms__swarm_save(s->swarm, b); }
static ms_status swarm_load(ms_stepper *s, const unsigned char *b) {
  ms_status st = ms__swarm_load(s->swarm, b, s->msg);
  if (st == MS_OK) ms__swarm_sync(s->swarm, s);
  return st;
}
static const ms__path_state swarm_state = {swarm_bytes, swarm_save, swarm_load};

static ms_status create_path(const ms_stepper_params *p, const ms_path_params *pp,
                             ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                             ms_fluid *fluid, ms_stepper **out, char *msg) {
  const ms__create_opts dense = {NULL, NULL, 0};
  if (out) *out = NULL;
  ms_status st = check_path(pp, msg);
  if (st != MS_OK) return st;
  int usable = p && swimmers && field && fluid && out && nswim > 0;
  for (size_t k = 0; usable && k < nswim; k++) usable = swimmers[k] != NULL;
  if (usable) usable = ms_stepper_params_check(p, NULL, 0) == MS_OK;
  if (!usable) /* the dense creation says what is wrong */
    return ms__stepper_create_dense(p, &dense, swimmers, nswim, field, fluid, out, msg);
  ms_fluid_params fp;
  ms_fluid_get_params(fluid, &fp);
  size_t np = 0;
  for (size_t k = 0; k < nswim; k++) np += ms_swimmer_n_particles(swimmers[k]);
  const int eligible = p->method == MS_METHOD_IMPLICIT && fp.backend == MS_FLUID_UNBOUNDED &&
                       nswim >= 2;
  if (pp->path == MS_PATH_CLUSTERS && !eligible)
    return ms__fail(msg, MS_ERR_INVALID,
                    "stepper create: the clustered path needs the implicit method, the unbounded "
                    "fluid and at least two swimmers");
  int clusters = 0;
  size_t ncl = 1, largest = np;
  double bytes_c = 0;
  if (eligible && pp->path != MS_PATH_DENSE) {
    st = ms__swarm_plan(p, pp, &fp, swimmers, nswim, &ncl, &largest, &bytes_c, msg);
    if (st != MS_OK) return st;
    /* automatic: clusters pay when the scene falls apart into at least
     * MS__AUTO_CLUSTERS_MIN, none holding more than half the particles
     * (below it the dense path was the faster, docs/choosing.md); at the
     * full level the clusters' stresslet coupling is not yet within the
     * agreement docs/swarm.md asks, so the dense path stays there */
    clusters = pp->path == MS_PATH_CLUSTERS ||
               (ncl >= MS__AUTO_CLUSTERS_MIN && 2 * largest <= np && fp.level != MS_FCM_FULL);
  }
  if (!clusters) {
    const double bytes = ms__stepper_dense_bytes(p, &fp, swimmers, nswim);
    if (bytes > pp->memory_limit) return too_big("dense", bytes, pp, np, msg);
    st = ms__stepper_create_dense(p, &dense, swimmers, nswim, field, fluid, out, msg);
    if (st == MS_OK) (*out)->mem_estimate = bytes;
    return st;
  }
  if (bytes_c > pp->memory_limit) return too_big("clustered", bytes_c, pp, np, msg);
  const ms__create_opts shell = {NULL, NULL, 1};
  ms_stepper *s = NULL;
  st = ms__stepper_create_dense(p, &shell, swimmers, nswim, field, fluid, &s, msg);
  if (st != MS_OK) return st;
  st = ms__swarm_create(&s->p, pp, swimmers, nswim, field, &fp, &s->swarm, msg);
  if (st != MS_OK) {
    ms__stepper_free(s);
    return st;
  }
  s->mem_estimate = bytes_c;
  s->path_state = &swarm_state;
  ms__swarm_sync(s->swarm, s);
  *out = s;
  return MS_OK;
}

ms_status ms_stepper_create_path(const ms_stepper_params *p, const ms_path_params *pp,
                                 ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                                 ms_fluid *fluid, ms_stepper **out, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_path_params def;
  ms_path_params_default(&def);
  ms_status st = create_path(p, pp ? pp : &def, swimmers, nswim, field, fluid, out, buf);
  ms__copy_msg(msg, msglen, st == MS_OK ? "" : buf);
  return st;
}

ms_status ms_stepper_create_ex(const ms_stepper_params *p, ms_swimmer *const *swimmers,
                               size_t nswim, const ms_field *field, ms_fluid *fluid,
                               ms_stepper **out, char *msg, size_t msglen) {
  return ms_stepper_create_path(p, NULL, swimmers, nswim, field, fluid, out, msg, msglen);
}

ms_status ms_stepper_create(const ms_stepper_params *p, ms_swimmer *const *swimmers,
                            size_t nswim, const ms_field *field, ms_fluid *fluid,
                            ms_stepper **out) {
  return ms_stepper_create_path(p, NULL, swimmers, nswim, field, fluid, out, NULL, 0);
}

void ms_stepper_destroy(ms_stepper *s) {
  if (!s) return;
  ms__swarm_destroy(s->swarm);
  ms__stepper_free(s);
}

/* One coupling interval ending at most at t_limit; the shell follows. */
static ms_status swarm_step(ms_stepper *s, double t_limit) {
  double c0 = ms__clock();
  ms_status st = ms__swarm_step(s->swarm, t_limit);
  if (st != MS_OK) ms__copy_msg(s->msg, MS_MSG_LEN, ms__swarm_error(s->swarm));
  ms__prof_add(&s->prof, MS__P_TOTAL, c0);
  ms__swarm_sync(s->swarm, s);
  return st;
}

ms_status ms_stepper_step(ms_stepper *s) {
  if (!s) return MS_ERR_NULL;
  if (!s->swarm) return ms__stepper_step_dense(s);
  s->msg[0] = '\0';
  return swarm_step(s, INFINITY);
}

ms_status ms_stepper_advance(ms_stepper *s, double t_end) {
  if (!s) return MS_ERR_NULL;
  if (!s->swarm) return ms__stepper_advance_dense(s, t_end);
  if (!isfinite(t_end)) return ms__fail(s->msg, MS_ERR_NONFINITE, "t_end is not finite");
  if (t_end < s->st.t)
    return ms__fail(s->msg, MS_ERR_INVALID, "t_end = %.17g is before the current time %.17g",
                    t_end, s->st.t);
  s->msg[0] = '\0';
  /* intervals as ms__swarm_next gives them; a remainder below twice the
   * interval is split in two, below 1e-9 of it is round-off. Only a
   * remainder within the interval is given as the limit: an interval stops
   * at its limit only when it reaches it (ms__swarm_step), so a remainder a
   * rounding above the interval would end an ulp short of t_end */
  while (1) {
    const double h = ms__swarm_next(s->swarm), rem = t_end - s->st.t;
    if (!(rem > 1e-9 * h)) break;
    const double lim = rem <= h ? t_end : rem < 2 * h ? s->st.t + 0.5 * rem : INFINITY;
    ms_status st = swarm_step(s, lim);
    if (st != MS_OK) return st;
    if (s->progress) {
      ms_status ps = s->progress(s->st.t, t_end, s->st.steps, s->progress_user);
      if (ps != MS_OK)
        return ms__fail(s->msg, MS_ERR_CALLBACK, "progress callback stopped the run at t = %.17g",
                        s->st.t);
    }
  }
  return MS_OK;
}

ms_stepper_path ms_stepper_get_path(const ms_stepper *s) {
  return !s ? MS_PATH_AUTO : s->swarm ? MS_PATH_CLUSTERS : MS_PATH_DENSE;
}

size_t ms_stepper_n_clusters(const ms_stepper *s) {
  return !s ? 0 : s->swarm ? ms__swarm_n_clusters(s->swarm) : 1;
}

double ms_stepper_memory_estimate(const ms_stepper *s) { return s ? s->mem_estimate : 0.0; }

ms_status ms_stepper_get_path_profile(const ms_stepper *s, ms_path_profile *out) {
  if (!s || !out) return MS_ERR_NULL;
  if (!s->swarm) return MS_ERR_STATE;
  *out = ms__swarm_get_profile(s->swarm);
  return MS_OK;
}
