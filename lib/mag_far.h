/* The magnetic field between groups of particles without any matrix: at
 * every particle, the field H and its gradient that the induced point
 * dipoles of the particles of all OTHER groups give it (the sum of eq. 4,
 * docs/model.md#magnetics, over pairs in different groups), with distant
 * groups summarised by multipoles (docs/swarm.md#far-field). The field of
 * a dipole m is -grad of the harmonic potential m . grad_y (1/|x - y|) / 4 pi,
 * so a node of the group tree of radius rho seen from distance D with
 * rho < theta D is summed by its moments of order <= order, with an error
 * that falls as theta^(order+1); the others pair by pair, exactly.
 * Internal; never installed. */
#ifndef MS_MAG_FAR_H
#define MS_MAG_FAR_H

#include "group_tree.h"
#include "internal.h"

typedef struct ms__mag_far ms__mag_far;

/* Workspace for n particles in at most ngmax groups; order in
 * [0, MS__HARM_PMAX], theta in [0, 1) (0: every pair exact). */
ms_status ms__mag_far_create(size_t n, size_t ngmax, int order, double theta, ms__mag_far **out,
                             char *msg);
void ms__mag_far_destroy(ms__mag_far *m);

/* H (3n) and its gradient G (9n, G[9i + 3a + b] = d_a H_b, symmetric) at
 * every particle from the moments (3n, zero for non-magnetic particles) of
 * the other groups, with the tree t built at pos for the groups group[i].
 * Threads over targets: the result does not depend on their number. Does
 * not allocate. */
ms_status ms__mag_far_eval(ms__mag_far *m, const ms__gtree *t, const double *pos,
                           const int *group, const double *moment, double *H, double *G,
                           char *msg);

/* on != 0: a node whose particles are fewer than a multipole evaluation
 * costs in dipole pairs (fixed operation counts) is summed pair by pair,
 * exactly, instead of by its moments. Off at creation. */
void ms__mag_far_set_cheaper(ms__mag_far *m, int on);

/* (target, node) multipole evaluations and exact pairs of the last call. */
void ms__mag_far_last_counts(const ms__mag_far *m, size_t *multipoles, size_t *pairs);

#endif
