/* The trajectory writer's state, shared by its units (trajectory.c: handle,
 * schedule and frame data; trajectory_xyz.c and trajectory_vtk.c: the file
 * formats). */
#ifndef MS_TRAJECTORY_INTERNAL_H
#define MS_TRAJECTORY_INTERNAL_H

#include "internal.h"

#include <magswim/trajectory.h>

#include <stdint.h>
#include <stdio.h>

struct ms_trajectory {
  ms_trajectory_params p;
  char msg[MS_MSG_LEN];
  ms_stepper *s; /* borrowed */
  size_t np;
  /* schedule: frame k at t0 + k interval; next is the first not yet passed */
  double t0;
  uint64_t k_next;
  uint64_t frames;
  double t_last; /* time of the last frame written */
  /* periodic box (Lattice of the XYZ), or periodic = 0 */
  int periodic;
  double box[3];
  /* per-particle constants, from the scene */
  const double *radius; /* the stepper's, np */
  int *swimmer, *index;  /* np each: swimmer, index within it */
  int *sphere;          /* np: 1 for a tethered sphere */
  size_t nlinks;
  size_t *link_i, *link_j; /* nlinks */
  /* the frame being written, sized at create: time, state and optional data */
  double t;
  double *pos, *axes;           /* 3np, 9np */
  double *moment, *f_mag, *f_elas, *f_hydro, *vel, *rot; /* 3np each, NULL if not asked */
  double *torque;               /* 3np scratch */
  /* file names: the prefix and room for the longest suffix */
  char *name;      /* prefix + suffix, rewritten per file */
  size_t prefix_len;
  char *base_xml;  /* the prefix's last component, escaped for an XML attribute */
  /* a frame's text is composed here, then written with one call */
  char *text;
  size_t text_cap, text_len;
  int text_over; /* the text did not fit (a bug of the size bound) */
  FILE *xyz;       /* unbuffered: a failed write leaves nothing behind in stdio */
  long xyz_end;    /* length of the complete frames */
  FILE *pvd;       /* unbuffered */
  long pvd_footer; /* where the closing tags start */
};

/* Bytes of text one frame may need, for np particles and nlinks links, with
 * every optional field: 31 numbers of at most 24 characters and the integer
 * columns per particle, plus the fixed XML and comment lines. */
size_t ms__traj_text_bound(size_t np, size_t nlinks);

/* Appends to w->text (printf-style); sets text_over instead of overflowing. */
void ms__traj_printf(ms_trajectory *w, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Append to w->text without printf (which dominated a frame's cost): the
 * n bytes of s; a double as printf's "%.17g" writes it (so a reader gets
 * the same double back); an integer in decimal. A nonzero lead character
 * goes before the number. Each sets text_over instead of overflowing. */
void ms__traj_put(ms_trajectory *w, const char *s, size_t n);
void ms__traj_g17(ms_trajectory *w, char lead, double x);
void ms__traj_int(ms_trajectory *w, char lead, int64_t v);

/* Writes len bytes of buf to descriptor fd from offset off (pwrite, again
 * until all are written); returns 0 or the errno of the failure. */
int ms__traj_pwrite(const char *buf, size_t len, int fd, long off);

/* Writes w->text to f at offset off with one call and empties it; on
 * failure cuts f back to off and fails with MS_ERR_IO naming the file. */
ms_status ms__traj_put_text(ms_trajectory *w, FILE *f, long off, const char *name);

/* The longest suffix appended to the prefix: "_" + a 64-bit frame number
 * (20 digits) + ".vtp", with room. */
#define MS_TRAJ_SUFFIX_MAX 32

/* Writes the name prefix + suffix into w->name and returns it. */
const char *ms__traj_name(ms_trajectory *w, const char *suffix);

/* The formats: open their files at create, append the frame in w (time,
 * state, optional data). Each fails with MS_ERR_IO and a message naming the
 * file; a failed frame leaves the files as after the previous one. */
ms_status ms__traj_xyz_open(ms_trajectory *w);
ms_status ms__traj_xyz_frame(ms_trajectory *w);
ms_status ms__traj_vtk_open(ms_trajectory *w);
ms_status ms__traj_vtk_frame(ms_trajectory *w);

/* The optional per-particle 3-vectors asked for, with their names in the
 * files, in file order; returns how many were written into out. */
typedef struct ms__traj_array {
  const char *name;
  const double *data; /* 3np */
} ms__traj_array;
size_t ms__traj_arrays(const ms_trajectory *w, ms__traj_array out[6]);

#endif
