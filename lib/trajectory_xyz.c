/* Extended XYZ frames (the format OVITO and ASE read): a line with the
 * particle count, a comment line of key=value pairs (Lattice and pbc for a
 * periodic box only, Time, Properties naming the columns), then one line
 * per particle. */
#include "trajectory_internal.h"

#include "number_text.h"

#include <errno.h>
#include <string.h>

ms_status ms__traj_xyz_open(ms_trajectory *w) {
  const char *name = ms__traj_name(w, ".xyz");
  w->xyz = fopen(name, "w");
  if (!w->xyz) return ms__fail(w->msg, MS_ERR_IO, "cannot create %s: %s", name, strerror(errno));
  setvbuf(w->xyz, NULL, _IONBF, 0);
  w->xyz_end = 0;
  return MS_OK;
}

static void put_vec(ms_trajectory *w, const double *v) {
  for (int c = 0; c < 3; c++) ms__traj_g17(w, ' ', v[c]);
}

ms_status ms__traj_xyz_frame(ms_trajectory *w) {
  ms__traj_array extra[6];
  size_t nextra = ms__traj_arrays(w, extra);
  ms__traj_printf(w, "%zu\n", w->np);
  char num[3][MS__G17_LEN]; /* numbers through ms__g17: '.' in every locale */
  if (w->periodic) {
    for (int k = 0; k < 3; k++) ms__g17(w->box[k], num[k]);
    ms__traj_printf(w, "Lattice=\"%s 0 0 0 %s 0 0 0 %s\" pbc=\"T T T\" ", num[0], num[1], num[2]);
  }
  ms__g17(w->t, num[0]);
  ms__traj_printf(w,
                  "Time=%s Properties=species:S:1:pos:R:3:radius:R:1:swimmer:I:1:particle:I:1"
                  ":axis_t:R:3:axis_p:R:3:axis_q:R:3",
                  num[0]);
  for (size_t k = 0; k < nextra; k++) ms__traj_printf(w, ":%s:R:3", extra[k].name);
  ms__traj_put(w, "\n", 1);
  /* the particle lines, most of the text, without printf */
  for (size_t i = 0; i < w->np; i++) {
    ms__traj_put(w, w->sphere[i] ? "S" : "B", 1);
    put_vec(w, w->pos + 3 * i);
    ms__traj_g17(w, ' ', w->radius[i]);
    ms__traj_int(w, ' ', w->swimmer[i]);
    ms__traj_int(w, ' ', w->index[i]);
    for (int r = 0; r < 3; r++) put_vec(w, w->axes + 9 * i + 3 * r);
    for (size_t k = 0; k < nextra; k++) put_vec(w, extra[k].data + 3 * i);
    ms__traj_put(w, "\n", 1);
  }
  const long len = (long)w->text_len;
  ms_status st = ms__traj_put_text(w, w->xyz, w->xyz_end, ms__traj_name(w, ".xyz"));
  if (st == MS_OK) w->xyz_end += len;
  return st;
}
