/* Mutually induced point dipoles and their forces (eqs. 3-5, docs/model.md#magnetics).
 * Internal interface called by the stepper; tests link it directly. */
#ifndef MS_MAGNETICS_H
#define MS_MAGNETICS_H

#include "internal.h"

#include <stddef.h>

typedef enum ms__mag_solver {
  MS__MAG_AUTO = 0,      /* dense up to dense_max magnetic beads, else iterative */
  MS__MAG_DENSE = 1,     /* LAPACK symmetric solve of the 3M x 3M system */
  MS__MAG_ITERATIVE = 2, /* conjugate gradient, warm-started from the last moments */
} ms__mag_solver;

typedef struct ms__mag_params {
  ms__mag_solver solver;
  size_t dense_max;   /* AUTO switches to iterative above this many magnetic beads */
  double iter_tol;    /* relative residual of the iterative solve */
  int iter_max;       /* iteration cap of the iterative solve */
  int cross_coupling; /* 1: beads of different groups induce each other and
                         exert forces on each other; 0: each group alone
                         (the paper's Sec. III C, Fig. 8) */
  double rcond_min;   /* dense solve refused (MS_ERR_LINALG) when LAPACK's estimate of
                         the reciprocal 1-norm condition number is below this */
} ms__mag_params;

void ms__mag_params_default(ms__mag_params *p);

typedef struct ms__mag ms__mag;

/* Workspace for np particles; those with chi[i] == 0 take no part. Arrays are
 * copied. group[i] labels the swimmer of particle i (used when
 * cross_coupling is 0). All allocation happens here. */
ms_status ms__mag_create(size_t np, const double *radius, const double *chi, const int *group,
                         const ms__mag_params *p, ms__mag **out);
void ms__mag_destroy(ms__mag *m);

/* Solves the induced moments for positions pos (3 np) in the uniform applied
 * field H with permeability mu0, then the force on every particle.
 * force (3 np) is overwritten (zero for non-magnetic particles).
 * Returns MS_ERR_OVERLAP (message names the pair) if two magnetic beads
 * touch or overlap, MS_ERR_LINALG / MS_ERR_NOCONV if the solve fails.
 * Does not allocate. */
ms_status ms__mag_forces(ms__mag *m, const double *pos, const double H[3], double mu0,
                         double *force);

/* ms__mag_forces in the field H plus a non-uniform external field: Hext
 * (3 np) adds to the field each bead sees in eq. (4), and Gext (9 np,
 * Gext[9i + 3a + b] = d_a Hext_b) adds mu0 (m . grad) Hext to its force.
 * Either may be NULL (zero). The field of other clusters' dipoles
 * (lib/mag_far.c) enters this way on the clustered path (lib/swarm.c). */
ms_status ms__mag_forces_ext(ms__mag *m, const double *pos, const double H[3], const double *Hext,
                             const double *Gext, double mu0, double *force);

/* Results of the last successful ms__mag_forces: moments m_n (3 np) and the
 * total field H_tot(Y_n) (3 np); zero for non-magnetic particles. */
const double *ms__mag_moments(const ms__mag *m);
const double *ms__mag_total_field(const ms__mag *m);

/* Magnetic energy of the linear induced dipoles, -(mu0/2) sum_n m_n . H,
 * of the last solve (the potential the forces derive from). */
double ms__mag_energy(const ms__mag *m, const double H[3], double mu0);

/* Which solver the last call used (DENSE or ITERATIVE) and its iterations. */
ms__mag_solver ms__mag_last_solver(const ms__mag *m);
int ms__mag_last_iterations(const ms__mag *m);

/* 1 if the last dense solve found the system indefinite and used the
 * Bunch-Kaufman factorisation instead of Cholesky, else 0. */
int ms__mag_last_indefinite(const ms__mag *m);

/* The state a solve starts from, which belongs to the state of whoever
 * steps the dipoles: the iterative solver's warm start (the last solution,
 * its field, whether there is one), as up to 3 (pointer, bytes) pieces
 * into ptr / bytes; 0 pieces when the dense solver is in use (its results
 * do not depend on them). ms__mag_warm_valid says whether the pieces hold
 * a possible warm start (finite, flag 0 or 1), after they were overwritten. */
size_t ms__mag_warm_pieces(ms__mag *m, void *ptr[3], size_t bytes[3]);
int ms__mag_warm_valid(const ms__mag *m);

/* Explanation of the last failure ("" if none). */
const char *ms__mag_error(const ms__mag *m);

#endif
