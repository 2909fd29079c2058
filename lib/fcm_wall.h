/* A no-slip plane wall at z = 0 (fluid above) for the FCM couplings at the
 * forces and torques levels (docs/wall.md): the image system of the
 * Stokeslet (Blake) and of the rotlet, regularised for finite particles by
 * the FCM envelopes' Faxen forms, added to the unbounded couplings of
 * fcm_kernels.h. Internal; never installed.
 *
 * Blocks are 6 x 6, row-major: rows (V, Omega) of the receiver, columns
 * (F, tau) of the source, the ordering of fcm_unbounded.h's generalised
 * vectors. Reciprocity: image(x <- y) = image(y <- x)^T, also for the self
 * term (x = y). Every particle must be at least its radius above the wall
 * (z >= a); the functions do not check it (ms__wall_check_heights). */
#ifndef MS_FCM_WALL_H
#define MS_FCM_WALL_H

#include "internal.h"

#include <magswim/fluid.h>

/* The image part of the coupling of a receiver of radius ax at x to a
 * source of radius ay at y, both above the wall, in a fluid of viscosity
 * eta. ax = 0 gives the point value of the image flow and of half its
 * vorticity at x (for flow fields). B: 36 doubles, row-major. */
void ms__wall_image_block(const double x[3], double ax, const double y[3], double ay, double eta,
                          double B[36]);

/* The first particle whose centre is less than its radius above the wall
 * (z_i < a_i, or not finite), or n if there is none. */
size_t ms__wall_check_heights(size_t n, const double *pos, const double *radii);

/* Adds the images to a dense 6n x 6n mobility M (column-major, ld 6n) at
 * level (FORCES or TORQUES): TORQUES every block; FORCES the velocity and
 * rotation from forces, and the rotation of each particle from its own
 * torque (the wall's correction of its self-mobility). */
void ms__wall_add_mobility(size_t n, const double *pos, const double *radii, double eta,
                           ms_fcm_level level, double *M);

/* vel, rot (3n each) += the image flows' velocities and rotation rates from
 * force and torque (3n, torque may be NULL) at level, as the matrix of
 * ms__wall_add_mobility would give them. */
void ms__wall_add_velocities(size_t n, const double *pos, const double *radii, double eta,
                             ms_fcm_level level, const double *force, const double *torque,
                             double *vel, double *rot);

/* out (3m) += the image flow at m points (z >= 0) of the forces and, at
 * TORQUES, the torques (torque may be NULL) on the particles at pos. */
void ms__wall_add_flow(size_t n, const double *pos, const double *radii, double eta,
                       ms_fcm_level level, const double *force, const double *torque, size_t m,
                       const double *points, double *out);

#endif
