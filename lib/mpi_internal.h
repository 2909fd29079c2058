/* The distributed periodic solver's handle (include/magswim/mpi_fluid.h), shared by
 * its creation (mpi_fluid.c) and its solve (mpi_solve.c). Never installed. */
#ifndef MS_MPI_INTERNAL_H
#define MS_MPI_INTERNAL_H

#include "spectral_grid.h"
#include "spectral_spread.h"
#include "workspace.h"

#include <fftw3-mpi.h>
#include <magswim/mpi_fluid.h>
#include <magswim/mpi_stepper.h>
#include <stdint.h>

/* Phases of a solve, timed (ms__mpi_fluid_timings). */
enum {
  MS__MPI_ROUTE,
  MS__MPI_SPREAD,
  MS__MPI_FFT,
  MS__MPI_GHOST,
  MS__MPI_INTERP,
  MS__MPI_RETURN,
  MS__MPI_PHASES
};

struct ms_mpi_fluid {
  MPI_Comm comm; /* the caller's, duplicated */
  int rank, size;
  ms_fluid_params p; /* with the grid and support chosen */
  ms__spectral_geom g;
  size_t n_local, n_total, first;
  double a_block;         /* radius of the scene's particle 0: the spreading order */
  int x0, nx;             /* this rank's x planes (FFTW's slab) */
  int y0, ny;             /* its y rows of the transposed spectrum */
  int halo;               /* planes a stencil reaches past its first: widest - 1 */
  size_t plane;           /* doubles per x plane, ng1 x 2 nzc */
  size_t md;              /* doubles between the field's components */
  double *field;          /* 3 md: own planes, then the ghost planes after them */
  fftw_plan fwd, inv;     /* in place, transposed spectrum */
  MPI_Datatype plane_t;   /* one x plane of one component */
  int *slab_x0, *slab_nx; /* every rank's slab */
  int *owner;             /* ng0: the rank holding each plane */
  size_t *firsts;         /* size + 1: global index of each rank's first particle */
  /* ghost planes: from rank r, gr_cnt[r] planes into own-plane slot gr_at[r];
   * to rank r, gs_cnt[r] planes from own-plane slot gs_at[r] */
  int *gs_cnt, *gs_at, *gr_cnt, *gr_at;
  double *radius; /* n_local */
  double *kv[3];  /* wavenumbers: ng0, ng1, nzc */
  unsigned char *nyq[3];
  ms__spreader *own; /* the owned particles' stencils */
  ms__wksp wk;
  double t_phase[MS__MPI_PHASES]; /* seconds per phase since create, this rank */
  char msg[MS_MSG_LEN];
};

/* Seconds this rank spent in each phase of its solves since create: the
 * particle exchange and halo set-up, spreading, transforms with the Stokes
 * multiply, the velocity planes' exchange, integration, the results'
 * return (for the benchmark). */
void ms__mpi_fluid_timings(const ms_mpi_fluid *f, double t[MS__MPI_PHASES]);

/* Collective agreement on a status: every rank passes its own (MS_OK or a
 * failure with its message in msg); all return the failure of the lowest
 * failing rank, its message prefixed with "rank R: " into msg, or MS_OK
 * when none failed. */
ms_status ms__mpi_agree(MPI_Comm comm, ms_status st, char *msg);

/* The start of a collective create: MPI initialised and comm not NULL
 * (else MS_ERR_STATE, this rank only), then a zeroed handle of `bytes` on
 * every rank (NULL and MS_ERR_NOMEM on every rank if one failed). */
void *ms__mpi_handle(MPI_Comm comm, size_t bytes, ms_status *st, char *msg);

/* A distributed stepper's counters on this rank since create (for the
 * benchmark): the path's profile (its clusters' advance, their evaluation,
 * the far fields), the seconds in the exchanges (the agreements, the waits
 * for the other ranks, the copies) and the bytes this rank put into them. */
typedef struct ms__mpi_stepper_stats {
  double clusters_s, sample_s, far_s;
  double share_s;
  double bytes_sent;
  uint64_t shares;
} ms__mpi_stepper_stats;
void ms__mpi_stepper_get_stats(const ms_mpi_stepper *m, ms__mpi_stepper_stats *out);

#endif
