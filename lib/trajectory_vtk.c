/* ParaView's XML formats: one VTK PolyData file (.vtp, ASCII) per frame and
 * a Collection (.pvd) that lists them with their times. The particles are
 * points with one vertex cell each, so they show without a filter; the
 * links are line cells; radius and the rest are point data. The .pvd is
 * kept well-formed after every frame: each new entry is written over the
 * closing tags, which are then written again after it. */
#include "trajectory_internal.h"

#include "number_text.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

static const char pvd_footer[] = "  </Collection>\n</VTKFile>\n";

ms_status ms__traj_vtk_open(ms_trajectory *w) {
  const char *name = ms__traj_name(w, ".pvd");
  w->pvd = fopen(name, "w");
  if (!w->pvd) return ms__fail(w->msg, MS_ERR_IO, "cannot create %s: %s", name, strerror(errno));
  setvbuf(w->pvd, NULL, _IONBF, 0);
  ms__traj_printf(w, "<?xml version=\"1.0\"?>\n"
                     "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                     "  <Collection>\n");
  w->pvd_footer = (long)w->text_len;
  ms__traj_printf(w, "%s", pvd_footer);
  return ms__traj_put_text(w, w->pvd, 0, name);
}

static void open_array(ms_trajectory *w, const char *type, const char *name, int ncomp) {
  ms__traj_printf(w, "<DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" "
                     "format=\"ascii\">\n",
                  type, name, ncomp);
}

static void vec_array(ms_trajectory *w, const char *name, const double *v, size_t stride) {
  open_array(w, "Float64", name, 3);
  for (size_t i = 0; i < w->np; i++) {
    const double *x = v + stride * i;
    ms__traj_g17(w, 0, x[0]);
    ms__traj_g17(w, ' ', x[1]);
    ms__traj_g17(w, ' ', x[2]);
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n");
}

static void int_array(ms_trajectory *w, const char *name, const int *v) {
  open_array(w, "Int32", name, 1);
  for (size_t i = 0; i < w->np; i++) {
    ms__traj_int(w, 0, v[i]);
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n");
}

/* The frame's PolyData document into w->text. */
static void compose_vtp(ms_trajectory *w) {
  const size_t np = w->np, nl = w->nlinks;
  char time[MS__G17_LEN]; /* through ms__g17: '.' in every locale */
  ms__g17(w->t, time);
  ms__traj_printf(w, "<?xml version=\"1.0\"?>\n"
                     "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                     "<PolyData>\n"
                     "<FieldData>\n"
                     "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
                     "format=\"ascii\">%s</DataArray>\n"
                     "</FieldData>\n",
                  time);
  ms__traj_printf(w, "<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"%zu\" "
                     "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
                     "<PointData Scalars=\"radius\" Vectors=\"axis_t\">\n",
                  np, np, nl);
  open_array(w, "Float64", "radius", 1);
  for (size_t i = 0; i < np; i++) {
    ms__traj_g17(w, 0, w->radius[i]);
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n");
  int_array(w, "swimmer", w->swimmer);
  int_array(w, "particle", w->index);
  int_array(w, "kind", w->sphere);
  const char *axis[3] = {"axis_t", "axis_p", "axis_q"};
  for (int r = 0; r < 3; r++) vec_array(w, axis[r], w->axes + 3 * r, 9);
  ms__traj_array extra[6];
  size_t nextra = ms__traj_arrays(w, extra);
  for (size_t k = 0; k < nextra; k++) vec_array(w, extra[k].name, extra[k].data, 3);
  ms__traj_printf(w, "</PointData>\n<Points>\n");
  vec_array(w, "Points", w->pos, 3);
  ms__traj_printf(w, "</Points>\n<Verts>\n");
  open_array(w, "Int64", "connectivity", 1);
  for (size_t i = 0; i < np; i++) {
    ms__traj_int(w, 0, (int64_t)i);
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n");
  open_array(w, "Int64", "offsets", 1);
  for (size_t i = 0; i < np; i++) {
    ms__traj_int(w, 0, (int64_t)i + 1);
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n</Verts>\n<Lines>\n");
  open_array(w, "Int64", "connectivity", 1);
  for (size_t l = 0; l < nl; l++) {
    ms__traj_int(w, 0, (int64_t)w->link_i[l]);
    ms__traj_int(w, ' ', (int64_t)w->link_j[l]);
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n");
  open_array(w, "Int64", "offsets", 1);
  for (size_t l = 0; l < nl; l++) {
    ms__traj_int(w, 0, 2 * ((int64_t)l + 1));
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n");
}

ms_status ms__traj_vtk_frame(ms_trajectory *w) {
  /* the frame's file is written under a temporary name and renamed, so a
   * .vtp of the final name is always whole */
  char suffix[26]; /* "_" + up to 20 digits + ".vtp" */
  snprintf(suffix, sizeof suffix, "_%06" PRIu64 ".vtp", w->frames);
  const char *final = ms__traj_name(w, suffix);
  char *part = w->name_part;
  snprintf(part + w->prefix_len, MS_TRAJ_SUFFIX_MAX, "%s.part", suffix);
  compose_vtp(w);
  FILE *f = fopen(part, "w");
  if (!f) {
    w->text_len = 0;
    w->text_over = 0;
    return ms__fail(w->msg, MS_ERR_IO, "cannot create %s: %s", part, strerror(errno));
  }
  ms_status st = ms__traj_put_text(w, f, 0, part);
  if (fclose(f) != 0 && st == MS_OK)
    st = ms__fail(w->msg, MS_ERR_IO, "cannot write %s: %s", part, strerror(errno));
  /* a file of the final name from an earlier run is removed first: ext4
   * writes a file renamed over another out at once (its protection of
   * replace-by-rename), which made overwriting runs several times slower */
  if (st == MS_OK) remove(final);
  if (st == MS_OK && rename(part, final) != 0)
    st = ms__fail(w->msg, MS_ERR_IO, "cannot rename %s to %s: %s", part, final, strerror(errno));
  if (st != MS_OK) {
    remove(part);
    return st;
  }
  /* the index entry goes where the closing tags were, and they follow it */
  char time[MS__G17_LEN];
  ms__g17(w->t, time);
  ms__traj_printf(w, "    <DataSet timestep=\"%s\" group=\"\" part=\"0\" file=\"%s%s\"/>\n",
                  time, w->base_xml, suffix);
  long entry_end = w->pvd_footer + (long)w->text_len;
  ms__traj_printf(w, "%s", pvd_footer);
  const char *pvd = ms__traj_name(w, ".pvd");
  st = ms__traj_put_text(w, w->pvd, w->pvd_footer, pvd);
  if (st != MS_OK) {
    /* put back the closing tags the failed write may have cut off */
    ms__traj_printf(w, "%s", pvd_footer);
    char keep[MS_MSG_LEN];
    memcpy(keep, w->msg, sizeof keep);
    ms__traj_put_text(w, w->pvd, w->pvd_footer, pvd);
    memcpy(w->msg, keep, sizeof keep);
    return st;
  }
  w->pvd_footer = entry_end;
  return MS_OK;
}
