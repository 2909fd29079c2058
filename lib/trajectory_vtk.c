/* ParaView's XML formats: one VTK PolyData file (.vtp) per frame and
 * a Collection (.pvd) that lists them with their times. The particles are
 * points with one vertex cell each, so they show without a filter; the
 * links are line cells; radius and the rest are point data. The .pvd is
 * kept well-formed after every frame: each new entry is written over the
 * closing tags, which are then written again after it. */
#include "trajectory_internal.h"

#include "number_text.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static const char pvd_footer[] = "  </Collection>\n</VTKFile>\n";

ms_status ms__traj_vtk_open(ms_trajectory *w) {
  const char *name = ms__traj_name(w, ".pvd");
  w->pvd = fopen(name, "w");
  if (!w->pvd) return ms__fail(w->msg, MS_ERR_IO, "cannot create %s: %s", name, strerror(errno));
  setvbuf(w->pvd, NULL, _IONBF, 0);
  ms__traj_printf(w,
                  "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                  "  <Collection>\n");
  w->pvd_footer = (long)w->text_len;
  ms__traj_printf(w, "%s", pvd_footer);
  return ms__traj_put_text(w, w->pvd, 0, name);
}

/* One DataArray of a frame: n tuples of ncomp numbers, read from a double
 * array with a stride, an int array, or made from the tuple index. */
typedef enum { A_F64, A_I32, A_SEQ, A_LINKS } array_kind;
typedef struct vtk_array {
  array_kind kind;
  const char *name;
  int ncomp;
  size_t n;
  const double *d; /* A_F64: tuple i at d + stride i */
  size_t stride;
  const int *iv;      /* A_I32 */
  int64_t step, base; /* A_SEQ: value i is base + step i */
} vtk_array;

static const char *array_type(array_kind k) {
  return k == A_F64 ? "Float64" : k == A_I32 ? "Int32" : "Int64";
}

static size_t array_bytes(const vtk_array *a) {
  const size_t size = a->kind == A_F64 ? 8 : a->kind == A_I32 ? 4 : 8;
  return a->n * (size_t)a->ncomp * size;
}

/* The frame's arrays in document order; the PointData ones first
 * (*n_point of them), then Points, the Verts' two and the Lines' two. */
static size_t frame_arrays(const ms_trajectory *w, vtk_array *a, size_t *n_point) {
  const size_t np = w->np;
  size_t k = 0;
  a[k++] = (vtk_array){A_F64, "radius", 1, np, w->radius, 1, NULL, 0, 0};
  a[k++] = (vtk_array){A_I32, "swimmer", 1, np, NULL, 0, w->swimmer, 0, 0};
  a[k++] = (vtk_array){A_I32, "particle", 1, np, NULL, 0, w->index, 0, 0};
  a[k++] = (vtk_array){A_I32, "kind", 1, np, NULL, 0, w->sphere, 0, 0};
  const char *axis[3] = {"axis_t", "axis_p", "axis_q"};
  for (int r = 0; r < 3; r++)
    a[k++] = (vtk_array){A_F64, axis[r], 3, np, w->axes + 3 * r, 9, NULL, 0, 0};
  ms__traj_array extra[6];
  size_t nextra = ms__traj_arrays(w, extra);
  for (size_t e = 0; e < nextra; e++)
    a[k++] = (vtk_array){A_F64, extra[e].name, 3, np, extra[e].data, 3, NULL, 0, 0};
  *n_point = k;
  a[k++] = (vtk_array){A_F64, "Points", 3, np, w->pos, 3, NULL, 0, 0};
  a[k++] = (vtk_array){A_SEQ, "connectivity", 1, np, NULL, 0, NULL, 1, 0};
  a[k++] = (vtk_array){A_SEQ, "offsets", 1, np, NULL, 0, NULL, 1, 1};
  a[k++] = (vtk_array){A_LINKS, "connectivity", 2, w->nlinks, NULL, 0, NULL, 0, 0};
  a[k++] = (vtk_array){A_SEQ, "offsets", 1, w->nlinks, NULL, 0, NULL, 2, 2};
  return k;
}
#define MS_VTK_ARRAYS 19 /* 13 point data + Points + 4 cell arrays, with room */

static void array_head(ms_trajectory *w, const vtk_array *a, int ascii, size_t offset) {
  /* a line's two point indices are two values of a one-component array */
  const int ncomp = a->kind == A_LINKS ? 1 : a->ncomp;
  if (ascii)
    ms__traj_printf(w,
                    "<DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" "
                    "format=\"ascii\">\n",
                    array_type(a->kind), a->name, ncomp);
  else
    ms__traj_printf(w,
                    "<DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" "
                    "format=\"appended\" offset=\"%zu\"/>\n",
                    array_type(a->kind), a->name, ncomp, offset);
}

/* The array's values as ASCII lines, a tuple a line, closing tag included. */
static void array_text(ms_trajectory *w, const vtk_array *a) {
  for (size_t i = 0; i < a->n; i++) {
    if (a->kind == A_F64) {
      const double *x = a->d + a->stride * i;
      for (int c = 0; c < a->ncomp; c++) ms__traj_g17(w, c ? ' ' : 0, x[c]);
    } else if (a->kind == A_I32) {
      ms__traj_int(w, 0, a->iv[i]);
    } else if (a->kind == A_SEQ) {
      ms__traj_int(w, 0, a->base + a->step * (int64_t)i);
    } else {
      ms__traj_int(w, 0, (int64_t)w->link_i[i]);
      ms__traj_int(w, ' ', (int64_t)w->link_j[i]);
    }
    ms__traj_put(w, "\n", 1);
  }
  ms__traj_printf(w, "</DataArray>\n");
}

/* The array as a raw appended block: its byte count (UInt64), then the
 * values in the machine's byte order. */
static void array_raw(ms_trajectory *w, const vtk_array *a) {
  const uint64_t nb = array_bytes(a);
  if (w->text_cap - w->text_len <= nb + sizeof nb) {
    w->text_over = 1;
    return;
  }
  char *out = w->text + w->text_len;
  memcpy(out, &nb, sizeof nb);
  out += sizeof nb;
  for (size_t i = 0; i < a->n; i++) {
    if (a->kind == A_F64) {
      memcpy(out, a->d + a->stride * i, (size_t)a->ncomp * sizeof(double));
      out += (size_t)a->ncomp * sizeof(double);
    } else if (a->kind == A_I32) {
      const int32_t v = a->iv[i];
      memcpy(out, &v, sizeof v);
      out += sizeof v;
    } else {
      const int64_t v[2] = {
          a->kind == A_SEQ ? a->base + a->step * (int64_t)i : (int64_t)w->link_i[i],
          a->kind == A_SEQ ? 0 : (int64_t)w->link_j[i]};
      memcpy(out, v, (size_t)a->ncomp * sizeof(int64_t));
      out += (size_t)a->ncomp * sizeof(int64_t);
    }
  }
  w->text_len = (size_t)(out - w->text);
}

static const char *byte_order(void) {
  const uint16_t one = 1;
  unsigned char b;
  memcpy(&b, &one, 1);
  return b ? "LittleEndian" : "BigEndian";
}

/* The frame's PolyData document into w->text: its arrays as ASCII text
 * inline, or as one raw appended block after the XML (smaller, and no
 * numbers to format: the default). */
static void compose_vtp(ms_trajectory *w) {
  const int ascii = (w->p.formats & MS_TRAJ_VTP_ASCII) != 0;
  vtk_array a[MS_VTK_ARRAYS];
  size_t n_point = 0;
  const size_t na = frame_arrays(w, a, &n_point);
  char time[MS__G17_LEN]; /* through ms__g17: '.' in every locale */
  ms__g17(w->t, time);
  ms__traj_printf(w,
                  "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"%s\"%s>\n"
                  "<PolyData>\n"
                  "<FieldData>\n"
                  "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
                  "format=\"ascii\">%s</DataArray>\n"
                  "</FieldData>\n",
                  byte_order(), ascii ? "" : " header_type=\"UInt64\"", time);
  ms__traj_printf(w,
                  "<Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"%zu\" "
                  "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
                  "<PointData Scalars=\"radius\" Vectors=\"axis_t\">\n",
                  w->np, w->np, w->nlinks);
  size_t offset = 0;
  for (size_t k = 0; k < na; k++) {
    if (k == n_point) ms__traj_printf(w, "</PointData>\n<Points>\n");
    if (k == n_point + 1) ms__traj_printf(w, "</Points>\n<Verts>\n");
    if (k == n_point + 3) ms__traj_printf(w, "</Verts>\n<Lines>\n");
    array_head(w, &a[k], ascii, offset);
    if (ascii) array_text(w, &a[k]);
    offset += sizeof(uint64_t) + array_bytes(&a[k]);
  }
  ms__traj_printf(w, "</Lines>\n</Piece>\n</PolyData>\n");
  if (!ascii) {
    ms__traj_printf(w, "<AppendedData encoding=\"raw\">\n_");
    for (size_t k = 0; k < na; k++) array_raw(w, &a[k]);
    ms__traj_printf(w, "\n</AppendedData>\n");
  }
  ms__traj_printf(w, "</VTKFile>\n");
}

/* Writes w->text into a new file of that name with one call and empties
 * the text. The file is created exclusively; an earlier run's file of the
 * name is removed first (ext4 writes a file truncated or renamed over
 * another out at once, which made overwriting runs several times slower).
 * Plain POSIX calls: stdio's buffer and its set-up cost a frame a third
 * more. A failed write removes the file. */
static ms_status put_new_file(ms_trajectory *w, const char *name) {
  const size_t len = w->text_len;
  const int over = w->text_over;
  w->text_len = 0;
  w->text_over = 0;
  if (over)
    return ms__fail(w->msg, MS_ERR_IO, "cannot write %s: the frame outgrew its buffer", name);
  const int flags = O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC;
  int fd = open(name, flags, 0666);
  if (fd < 0 && errno == EEXIST && unlink(name) == 0) fd = open(name, flags, 0666);
  if (fd < 0) return ms__fail(w->msg, MS_ERR_IO, "cannot create %s: %s", name, strerror(errno));
  int err = ms__traj_pwrite(w->text, len, fd, 0);
  if (close(fd) != 0 && !err) err = errno;
  if (!err) return MS_OK;
  unlink(name);
  return ms__fail(w->msg, MS_ERR_IO, "cannot write %s: %s", name, strerror(err));
}

ms_status ms__traj_vtk_frame(ms_trajectory *w) {
  /* the .pvd names the frame only once its file is whole: a run stopped
   * part-way leaves at most one partial .vtp, which the index does not name */
  char suffix[26]; /* "_" + up to 20 digits + ".vtp" */
  snprintf(suffix, sizeof suffix, "_%06" PRIu64 ".vtp", w->frames);
  compose_vtp(w);
  ms_status st = put_new_file(w, ms__traj_name(w, suffix));
  if (st != MS_OK) return st;
  /* the index entry goes where the closing tags were, and they follow it */
  char time[MS__G17_LEN];
  ms__g17(w->t, time);
  ms__traj_printf(w, "    <DataSet timestep=\"%s\" group=\"\" part=\"0\" file=\"%s%s\"/>\n", time,
                  w->base_xml, suffix);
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
