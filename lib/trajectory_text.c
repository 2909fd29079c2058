/* The text buffer a frame is composed in and the writes that put it into a
 * file, shared by the formats (trajectory_xyz.c, trajectory_vtk.c), below
 * them and below the handle (trajectory.c), so that no file calls one that
 * calls it back. */
#include "trajectory_internal.h"

#include "number_text.h"

#include <errno.h>
#include <stdarg.h>
#include <string.h>
#include <unistd.h>

const char *ms__traj_name(ms_trajectory *w, const char *suffix) {
  snprintf(w->name + w->prefix_len, MS_TRAJ_SUFFIX_MAX, "%s", suffix);
  return w->name;
}

size_t ms__traj_arrays(const ms_trajectory *w, ms__traj_array out[6]) {
  const ms__traj_array all[6] = {{"moment", w->moment}, {"f_mag", w->f_mag},
                                 {"f_elas", w->f_elas}, {"f_hydro", w->f_hydro},
                                 {"velo", w->vel},      {"omega", w->rot}};
  size_t n = 0;
  for (size_t k = 0; k < 6; k++)
    if (all[k].data) out[n++] = all[k];
  return n;
}

size_t ms__traj_text_bound(size_t np, size_t nlinks) {
  /* per particle: 31 doubles (pos, radius, axes, six optional vectors) and
   * 7 integers (swimmer, index, kind, connectivity, offset, the XYZ's two)
   * with a separator each; per link two indices and an offset */
  return np * (31 * 25 + 7 * 21 + 16) + nlinks * 3 * 21 + 8192;
}

void ms__traj_printf(ms_trajectory *w, const char *fmt, ...) {
  size_t room = w->text_cap - w->text_len;
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(w->text + w->text_len, room, fmt, ap);
  va_end(ap);
  if (n < 0 || (size_t)n >= room)
    w->text_over = 1;
  else
    w->text_len += (size_t)n;
}

void ms__traj_put(ms_trajectory *w, const char *s, size_t n) {
  if (w->text_cap - w->text_len <= n) {
    w->text_over = 1;
    return;
  }
  memcpy(w->text + w->text_len, s, n);
  w->text_len += n;
  w->text[w->text_len] = '\0';
}

void ms__traj_g17(ms_trajectory *w, char lead, double x) {
  /* room for the lead, the longest number and ms__g17's NUL */
  if (w->text_cap - w->text_len < MS__G17_LEN + 1) {
    w->text_over = 1;
    return;
  }
  char *out = w->text + w->text_len;
  if (lead) *out++ = lead;
  w->text_len = (size_t)(out - w->text) + ms__g17(x, out);
}

void ms__traj_int(ms_trajectory *w, char lead, int64_t v) {
  if (w->text_cap - w->text_len < 24) { /* lead, sign, 20 digits, NUL */
    w->text_over = 1;
    return;
  }
  char *out = w->text + w->text_len;
  if (lead) *out++ = lead;
  if (v < 0) *out++ = '-';
  out += ms__u64_text(v < 0 ? 0 - (uint64_t)v : (uint64_t)v, out);
  *out = '\0';
  w->text_len = (size_t)(out - w->text);
}

int ms__traj_pwrite(const char *buf, size_t len, int fd, long off) {
  size_t done = 0;
  while (done < len) {
    const ssize_t r = pwrite(fd, buf + done, len - done, (off_t)off + (off_t)done);
    if (r > 0)
      done += (size_t)r;
    else if (r == 0)
      return EIO;
    else if (errno != EINTR)
      return errno;
  }
  return 0;
}

ms_status ms__traj_put_text(ms_trajectory *w, FILE *f, long off, const char *name) {
  const size_t len = w->text_len;
  const int over = w->text_over;
  w->text_len = 0;
  w->text_over = 0;
  if (over)
    return ms__fail(w->msg, MS_ERR_IO, "cannot write %s: the frame outgrew its buffer", name);
  /* pwrite on the unbuffered stream's descriptor: one system call where
   * fseek + fwrite made two; stdio's own position is never used */
  const int fd = fileno(f);
  const int err = ms__traj_pwrite(w->text, len, fd, off);
  if (!err) return MS_OK;
  const int cut = ftruncate(fd, off); /* the message names the write's error */
  (void)cut;
  return ms__fail(w->msg, MS_ERR_IO, "cannot write %s: %s", name, strerror(err));
}
