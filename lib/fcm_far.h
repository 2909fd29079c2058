/* The FCM flow between groups of particles (swimmers, or clusters of
 * swimmers), without any matrix: at every particle, the velocity, rotation
 * rate and (full level) minus the strain rate that the forces, torques and
 * stresslets of the particles of all OTHER groups give it, i.e. the pair
 * sums of ms__fcm_pair_block over pairs in different groups
 * (docs/model.md#closed-forms), with distant groups summarised by
 * multipoles (docs/swarm.md#far-field). Internal; never installed.
 *
 * Beyond a few envelope widths the FCM couplings are the point
 * singularities smoothed by (1 + s^2/2 lap), s^2 the two particles'
 * variances (the master function is -(r + s^2/r)/8pi up to erfc terms), so
 * the flow of a distant group is that of four harmonic potentials: with
 * the first moments Q_ab = -G_ab of the particles' FCM dipoles
 * G = S + eps.tau/2, and y the source position relative to a centre c,
 *   phi_a: charges F_a, dipoles Q_a.            (a = 1..3)
 *   phi_4: dipoles y.Q + sigma_D^2 F, quadrupoles sigma_X^2 Q
 *   8 pi eta u_i = phi_i - (x - c)_j d_i phi_j + d_i phi_4,
 * and the receiver's envelope adds (s_r^2/2) lap u = -s_r^2 d_i d_j phi_j.
 * A node of the group tree of radius rho at distance D from a target is
 * summed by its moments of order <= order when rho < theta D and all its
 * particles are beyond 8 combined widths (erfc(8/sqrt2) ~ 1e-15); others
 * pair by pair: by the point forms beyond 8 combined widths (below the full
 * level), by the exact pair blocks closer. The error falls as
 * theta^(order+1). */
#ifndef MS_FCM_FAR_H
#define MS_FCM_FAR_H

#include "group_tree.h"
#include "internal.h"

#include <magswim/fluid.h>

typedef struct ms__fcm_far ms__fcm_far;

/* Work counts of the last evaluation. */
typedef struct ms__fcm_far_stats {
  size_t multipoles; /* (target, node) multipole evaluations */
  size_t pairs;      /* exact pair blocks */
  size_t nodes;      /* tree nodes */
} ms__fcm_far_stats;

/* Workspace for n particles (radii copied) in at most ngmax groups, at a
 * level, viscosity eta, multipole order in [0, MS__HARM_PMAX], opening
 * angle theta in [0, 1) (0: every pair exact). */
ms_status ms__fcm_far_create(size_t n, const double *radii, size_t ngmax, ms_fcm_level level,
                             double eta, int order, double theta, ms__fcm_far **out, char *msg);
void ms__fcm_far_destroy(ms__fcm_far *f);

/* The flow at every particle from the particles of the other groups, with
 * the tree t built at pos for the groups group[i] (ms__gtree_build):
 * force (3n); torque (3n, read from TORQUES on, may be NULL); s5 (5n,
 * stresslets on the basis of fcm_kernels.h, read at FULL, may be NULL
 * below). Out: vel, rot (3n); e5 (5n, the -E rows, FULL only, may be NULL
 * below). Threads over targets: the result does not depend on their
 * number. Does not allocate. */
ms_status ms__fcm_far_eval(ms__fcm_far *f, const ms__gtree *t, const double *pos,
                           const int *group, const double *force, const double *torque,
                           const double *s5, double *vel, double *rot, double *e5, char *msg);

ms__fcm_far_stats ms__fcm_far_last_stats(const ms__fcm_far *f);

/* on != 0: a node whose particles are fewer than a multipole evaluation
 * costs in direct pairs (fixed operation counts: about 180 pairs at order
 * 8 and the torques level) is summed pair by pair, exactly, instead of by
 * its moments, so the moments serve only where they are cheaper (the
 * result is then at least as accurate). Off at creation: the pure
 * multipole sums whose error the order and theta set. */
void ms__fcm_far_set_cheaper(ms__fcm_far *f, int on);

#endif
