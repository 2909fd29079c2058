/* The clustered path (docs/swarm.md#stepping): the scene split into
 * clusters of close swimmers, each stepped by its own dense implicit
 * stepper, and coupled to the rest of the scene through the flow and the
 * magnetic field of the other clusters, sampled every coupling interval
 * (lib/fcm_far.c, lib/mag_far.c) and extrapolated in time in between.
 * Internal; stepper_path.c chooses it and drives it. */
#ifndef MS_SWARM_H
#define MS_SWARM_H

#include "internal.h"

#include <magswim/stepper.h>

typedef struct ms__swarm ms__swarm;

/* The clusters of the scene at its current positions: their number and the
 * particles of the largest, and the bytes the path would reserve (the
 * clusters' dense methods and fluids, the far fields, the samples).
 * MS_ERR_NONFINITE for a position that is not finite, MS_ERR_NOMEM. */
ms_status ms__swarm_plan(const ms_stepper_params *sp, const ms_path_params *wp,
                         const ms_fluid_params *fp, ms_swimmer *const *swimmers, size_t nswim,
                         size_t *ncl, size_t *largest, double *bytes, char *msg);

/* The path for the swimmers (borrowed) in the field (borrowed) and an
 * unbounded fluid of parameters fp (each cluster gets a fluid of its own).
 * Implicit method only. */
ms_status ms__swarm_create(const ms_stepper_params *sp, const ms_path_params *wp,
                           ms_swimmer *const *swimmers, size_t nswim, const ms_field *field,
                           const ms_fluid_params *fp, ms__swarm **out, char *msg);
void ms__swarm_destroy(ms__swarm *w);

/* One coupling interval (shorter ones at the start, while the history
 * builds up), ending at most at t_limit. On failure every cluster is back
 * at the start of the interval, bit for bit, and so is the path. */
ms_status ms__swarm_step(ms__swarm *w, double t_limit);
/* The next interval's length. */
double ms__swarm_next(const ms__swarm *w);

double ms__swarm_time(const ms__swarm *w);
const char *ms__swarm_error(const ms__swarm *w);
size_t ms__swarm_n_clusters(const ms__swarm *w);
ms_path_profile ms__swarm_get_profile(const ms__swarm *w);

/* The path's state after the whole scene's in a checkpoint (stepper.h):
 * its size, written into b, read from b (MS_ERR_FORMAT for another
 * clustering or an impossible state; nothing changes on failure). */
size_t ms__swarm_state_bytes(const ms__swarm *w);
void ms__swarm_save(const ms__swarm *w, unsigned char *b);
ms_status ms__swarm_load(ms__swarm *w, const unsigned char *b, char *msg);

/* The whole scene's handle (a shell, stepper_internal.h) brought up to
 * date: time, counters and diagnostics summed or maximised over the
 * clusters, the state and the last velocities gathered, the clusters'
 * profiles summed. */
void ms__swarm_sync(const ms__swarm *w, ms_stepper *top);

/* Distribution over processes (lib/mpi_stepper.c): this process advances
 * and evaluates clusters [c0, c1) only. share() is called with this
 * process's status and message (agreed ones are returned, the message in
 * msg) after the clusters' advance (sample NULL: it then brings the other
 * clusters' swimmers to their positions) and after their evaluation
 * (sample: the scene's force, torque, moment and s5 arrays, whose other
 * clusters' entries it fills). Serial: all clusters, no share. */
typedef ms_status (*ms__swarm_share_fn)(void *ctx, ms_status st, char *msg,
                                        double *const sample[4]);
void ms__swarm_distribute(ms__swarm *w, size_t c0, size_t c1, ms__swarm_share_fn share, void *ctx);
const int *ms__swarm_labels(const ms__swarm *w); /* the cluster of each swimmer */
ms_stepper *ms__swarm_cluster(const ms__swarm *w, size_t c);

#endif
