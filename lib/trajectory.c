/* The trajectory writer: parameters, the handle, the output schedule and
 * the frame's data. The file formats are in trajectory_xyz.c and
 * trajectory_vtk.c. */
#include "trajectory_internal.h"

#include "elastica.h"
#include "fluid_internal.h"
#include "stepper_internal.h"

#include <stdlib.h>
#include <string.h>

/* A frame time this close beyond a target, relative to the interval, is
 * round-off of the time sums (t0 + k interval against a caller's t_end). */
#define MS_TRAJ_TIME_SLACK 1e-9

ms_status ms_trajectory_params_default(ms_trajectory_params *p) {
  if (!p) return MS_ERR_NULL;
  memset(p, 0, sizeof *p);
  p->formats = MS_TRAJ_XYZ | MS_TRAJ_VTP;
  p->fields = 0;
  p->interval = 0.0;
  return MS_OK;
}

static ms_status check_params(const ms_trajectory_params *p, char *msg) {
  const unsigned all_formats = MS_TRAJ_XYZ | MS_TRAJ_VTP | MS_TRAJ_VTP_ASCII;
  const unsigned all_fields = MS_TRAJ_MOMENTS | MS_TRAJ_FORCES | MS_TRAJ_VELOCITIES;
  if ((p->formats & (MS_TRAJ_XYZ | MS_TRAJ_VTP)) == 0 || (p->formats & ~all_formats))
    return ms__fail(msg, MS_ERR_INVALID,
                    "trajectory formats = %u must be a nonzero combination of MS_TRAJ_XYZ (1) "
                    "and MS_TRAJ_VTP (2), with MS_TRAJ_VTP_ASCII (4)",
                    p->formats);
  if ((p->formats & MS_TRAJ_VTP_ASCII) && !(p->formats & MS_TRAJ_VTP))
    return ms__fail(msg, MS_ERR_INVALID,
                    "trajectory formats = %u: MS_TRAJ_VTP_ASCII (4) needs MS_TRAJ_VTP (2)",
                    p->formats);
  if (p->fields & ~all_fields)
    return ms__fail(msg, MS_ERR_INVALID,
                    "trajectory fields = %u has bits beyond MS_TRAJ_MOMENTS | MS_TRAJ_FORCES | "
                    "MS_TRAJ_VELOCITIES (7)",
                    p->fields);
  if (!isfinite(p->interval))
    return ms__fail(msg, MS_ERR_NONFINITE, "trajectory interval is not finite");
  if (!(p->interval > 0))
    return ms__fail(msg, MS_ERR_INVALID,
                    "trajectory interval = %g must be > 0 (the time between frames)", p->interval);
  return MS_OK;
}

ms_status ms_trajectory_params_check(const ms_trajectory_params *p, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  ms_status st =
      p ? check_params(p, buf) : ms__fail(buf, MS_ERR_NULL, "trajectory params are NULL");
  ms__copy_msg(msg, msglen, buf);
  return st;
}

void ms_trajectory_destroy(ms_trajectory *w) {
  if (!w) return;
  if (w->xyz) fclose(w->xyz);
  if (w->pvd) fclose(w->pvd);
  double *bufs[] = {w->pos,     w->axes, w->moment, w->f_mag, w->f_elas,
                    w->f_hydro, w->vel,  w->rot,    w->torque};
  for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++) free(bufs[i]);
  free(w->swimmer);
  free(w->index);
  free(w->sphere);
  free(w->link_i);
  free(w->link_j);
  free(w->name);
  free(w->base_xml);
  free(w->text);
  free(w);
}

/* Length of the prefix once a trailing .xyz, .pvd or .vtp is dropped. */
static size_t prefix_length(const char *path) {
  size_t n = strlen(path);
  const char *ext[3] = {".xyz", ".pvd", ".vtp"};
  for (int k = 0; k < 3; k++)
    if (n >= 4 && strcmp(path + n - 4, ext[k]) == 0) return n - 4;
  return n;
}

/* The prefix's last path component with &, <, > and " escaped, so that the
 * .pvd can name the .vtp files relative to its own directory. */
static char *xml_base(const char *path, size_t len) {
  size_t b = len;
  while (b > 0 && path[b - 1] != '/') b--;
  char *out = malloc(6 * (len - b) + 1);
  if (!out) return NULL;
  size_t k = 0;
  for (size_t i = b; i < len; i++) {
    const char *e = path[i] == '&'   ? "&amp;"
                    : path[i] == '<' ? "&lt;"
                    : path[i] == '>' ? "&gt;"
                    : path[i] == '"' ? "&quot;"
                                     : NULL;
    if (e) {
      memcpy(out + k, e, strlen(e));
      k += strlen(e);
    } else {
      out[k++] = path[i];
    }
  }
  out[k] = '\0';
  return out;
}

static double *alloc3(size_t np, int want, int *fail) {
  if (!want) return NULL;
  double *p = calloc(3 * np, sizeof(double));
  if (!p) *fail = 1;
  return p;
}

/* Fills the frame's time, state and optional data from the stepper. */
static ms_status gather(ms_trajectory *w) {
  ms_stepper *s = w->s;
  w->t = s->st.t;
  memcpy(w->pos, s->st.pos, 3 * w->np * sizeof(double));
  memcpy(w->axes, s->st.axes, 9 * w->np * sizeof(double));
  if (!w->p.fields) return MS_OK;
  /* one evaluation at the state: the stepper's total force goes into
   * f_hydro (negated below), its magnetic part is copied out by the hook
   * (NULL members of ev and a NULL hook are skipped) */
  ms_evaluation ev = {.force = w->f_hydro, .moment = w->moment, .vel = w->vel, .rot = w->rot};
  s->rhs.mag_copy = w->f_mag;
  ms_status st = ms_stepper_evaluate(s, &ev, w->np);
  s->rhs.mag_copy = NULL;
  if (st != MS_OK)
    return ms__fail(w->msg, st, "evaluation for the frame at t = %.17g: %s", w->t,
                    ms_stepper_last_error(s));
  if (w->p.fields & MS_TRAJ_FORCES) {
    /* the links alone, evaluated apart rather than as a difference of the
     * total and the magnetic part, which would cancel where they balance */
    double len_err;
    memset(w->f_elas, 0, 3 * w->np * sizeof(double));
    memset(w->torque, 0, 3 * w->np * sizeof(double));
    ms__elastica_forces(s->scene.sc.nlinks, s->scene.sc.links, s->scene.penalty, s->st.pos,
                        s->st.axes, s->scene.sc.radius, w->f_elas, w->torque, &len_err);
    for (size_t i = 0; i < 3 * w->np; i++) w->f_hydro[i] = 0.0 - w->f_hydro[i]; /* no -0 */
  }
  return MS_OK;
}

/* Writes the state now as the next frame, in every format asked for. */
static ms_status write_frame(ms_trajectory *w) {
  ms_status st = gather(w);
  if (st == MS_OK && (w->p.formats & MS_TRAJ_VTP)) st = ms__traj_vtk_frame(w);
  if (st == MS_OK && (w->p.formats & MS_TRAJ_XYZ)) st = ms__traj_xyz_frame(w);
  if (st != MS_OK) return st;
  w->frames++;
  w->t_last = w->t;
  /* the next frame is the first scheduled one after this: from the
   * quotient, then corrected for its round-off either way */
  const double slack = MS_TRAJ_TIME_SLACK * w->p.interval, iv = w->p.interval;
  double q = floor((w->t + slack - w->t0) / iv) + 1.0;
  uint64_t k = q > 0 ? (uint64_t)q : 0;
  if (k < w->k_next) k = w->k_next;
  while (k > w->k_next && w->t0 + (double)(k - 1) * iv > w->t + slack) k--;
  while (w->t0 + (double)k * iv <= w->t + slack) k++;
  w->k_next = k;
  return MS_OK;
}

ms_status ms_trajectory_create(const ms_trajectory_params *p, ms_stepper *stepper, const char *path,
                               ms_trajectory **out, char *msg, size_t msglen) {
  char buf[MS_MSG_LEN] = "";
  if (out) *out = NULL;
  if (!p || !stepper || !path || !out) {
    ms__copy_msg(msg, msglen,
                 !p         ? "trajectory params are NULL"
                 : !stepper ? "trajectory stepper is NULL"
                 : !path    ? "trajectory path is NULL"
                            : "trajectory out-handle is NULL");
    return MS_ERR_NULL;
  }
  ms_status st = check_params(p, buf);
  size_t plen = prefix_length(path);
  if (st == MS_OK && plen == 0)
    st = ms__fail(buf, MS_ERR_INVALID, "trajectory path \"%s\" leaves an empty file prefix", path);
  if (st == MS_OK && path[plen - 1] == '/')
    st = ms__fail(buf, MS_ERR_INVALID,
                  "trajectory path \"%s\" is a directory: give a file prefix such as %srun", path,
                  path);
  if (st != MS_OK) {
    ms__copy_msg(msg, msglen, buf);
    return st;
  }
  ms_trajectory *w = calloc(1, sizeof *w);
  if (!w) {
    ms__copy_msg(msg, msglen, "trajectory: out of memory");
    return MS_ERR_NOMEM;
  }
  w->p = *p;
  w->s = stepper;
  w->np = stepper->scene.np;
  w->t0 = stepper->st.t;
  w->radius = stepper->scene.sc.radius;
  const size_t np = w->np;
  const unsigned f = p->fields;
  int fail = 0;
  w->pos = alloc3(np, 1, &fail);
  w->axes = alloc3(3 * np, 1, &fail);
  w->moment = alloc3(np, (f & MS_TRAJ_MOMENTS) != 0, &fail);
  w->f_mag = alloc3(np, (f & MS_TRAJ_FORCES) != 0, &fail);
  w->f_elas = alloc3(np, (f & MS_TRAJ_FORCES) != 0, &fail);
  w->f_hydro = alloc3(np, (f & MS_TRAJ_FORCES) != 0, &fail);
  w->torque = alloc3(np, (f & MS_TRAJ_FORCES) != 0, &fail);
  w->vel = alloc3(np, (f & MS_TRAJ_VELOCITIES) != 0, &fail);
  w->rot = alloc3(np, (f & MS_TRAJ_VELOCITIES) != 0, &fail);
  w->swimmer = malloc(np * sizeof(int));
  w->index = malloc(np * sizeof(int));
  w->sphere = malloc(np * sizeof(int));
  w->nlinks = stepper->scene.sc.nlinks;
  w->link_i = malloc((w->nlinks ? w->nlinks : 1) * sizeof(size_t));
  w->link_j = malloc((w->nlinks ? w->nlinks : 1) * sizeof(size_t));
  w->prefix_len = plen;
  w->name = malloc(plen + MS_TRAJ_SUFFIX_MAX);
  w->base_xml = xml_base(path, plen);
  w->text_cap = ms__traj_text_bound(np, w->nlinks);
  w->text = malloc(w->text_cap);
  if (!w->text) fail = 1;
  if (fail || !w->swimmer || !w->index || !w->sphere || !w->link_i || !w->link_j || !w->name ||
      !w->base_xml) {
    ms_trajectory_destroy(w);
    ms__copy_msg(msg, msglen, "trajectory: out of memory");
    return MS_ERR_NOMEM;
  }
  memcpy(w->name, path, plen);
  w->name[plen] = '\0';
  const ms__scene *sc = &stepper->scene.sc;
  for (size_t k = 0; k < sc->nswim; k++)
    for (size_t i = sc->first[k]; i < sc->first[k + 1]; i++) {
      w->swimmer[i] = (int)k;
      w->index[i] = (int)(i - sc->first[k]);
      w->sphere[i] = i + 1 == sc->first[k + 1]; /* each swimmer ends with its sphere */
    }
  for (size_t l = 0; l < w->nlinks; l++) {
    w->link_i[l] = sc->links[l].i;
    w->link_j[l] = sc->links[l].j;
  }
  if (ms__fluid_backend(stepper->scene.fluid) == MS_FLUID_PERIODIC) {
    ms_fluid_params fp;
    ms_fluid_get_params(stepper->scene.fluid, &fp);
    w->periodic = 1;
    memcpy(w->box, fp.box, sizeof w->box);
  }
  if (p->formats & MS_TRAJ_XYZ) st = ms__traj_xyz_open(w);
  if (st == MS_OK && (p->formats & MS_TRAJ_VTP)) st = ms__traj_vtk_open(w);
  if (st == MS_OK) st = write_frame(w);
  if (st != MS_OK) {
    ms__copy_msg(msg, msglen, w->msg);
    ms_trajectory_destroy(w);
    return st;
  }
  ms__copy_msg(msg, msglen, "");
  *out = w;
  return MS_OK;
}

ms_status ms_trajectory_write(ms_trajectory *w) {
  if (!w) return MS_ERR_NULL;
  w->msg[0] = '\0';
  if (!(w->s->st.t > w->t_last))
    return ms__fail(w->msg, MS_ERR_STATE,
                    "frame at t = %.17g is not after the last frame (t = %.17g)", w->s->st.t,
                    w->t_last);
  return write_frame(w);
}

ms_status ms_trajectory_advance(ms_trajectory *w, double t_end) {
  if (!w) return MS_ERR_NULL;
  w->msg[0] = '\0';
  ms_stepper *s = w->s;
  if (!isfinite(t_end)) return ms__fail(w->msg, MS_ERR_NONFINITE, "t_end is not finite");
  if (t_end < ms_stepper_time(s))
    return ms__fail(w->msg, MS_ERR_INVALID, "t_end = %.17g is before the stepper's time %.17g",
                    t_end, ms_stepper_time(s));
  const double slack = MS_TRAJ_TIME_SLACK * w->p.interval;
  for (;;) {
    double tk = w->t0 + (double)w->k_next * w->p.interval;
    if (tk > t_end + slack) break;
    if (ms_stepper_time(s) > tk + slack)
      return ms__fail(w->msg, MS_ERR_STATE,
                      "the stepper is at t = %.17g, past the next frame's time %.17g: advance "
                      "it through ms_trajectory_advance(), or write with ms_trajectory_write()",
                      ms_stepper_time(s), tk);
    double now = ms_stepper_time(s);
    ms_status st = ms_stepper_advance(s, tk > now ? tk : now);
    if (st != MS_OK)
      return ms__fail(w->msg, st, "stepping to the frame at t = %.17g: %s", tk,
                      ms_stepper_last_error(s));
    st = write_frame(w);
    if (st != MS_OK) return st;
  }
  double now = ms_stepper_time(s);
  ms_status st = ms_stepper_advance(s, t_end > now ? t_end : now);
  if (st != MS_OK)
    return ms__fail(w->msg, st, "stepping to t_end = %.17g: %s", t_end, ms_stepper_last_error(s));
  return MS_OK;
}

uint64_t ms_trajectory_frames(const ms_trajectory *w) {
  return w ? w->frames : 0;
}

double ms_trajectory_next_time(const ms_trajectory *w) {
  return w ? w->t0 + (double)w->k_next * w->p.interval : NAN;
}

const char *ms_trajectory_last_error(const ms_trajectory *w) {
  return w ? w->msg : "NULL trajectory";
}
