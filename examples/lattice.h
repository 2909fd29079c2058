/* The benchmarks' many-swimmer scene: S swimmers on a cubic lattice
 * `spacing` filament lengths L apart, each moved by up to 0.1 L along every
 * axis and turned by up to 0.2 rad about z, from a seeded generator, so
 * every program (serial or on MPI ranks) builds the same scene. */
#ifndef EXAMPLES_LATTICE_H
#define EXAMPLES_LATTICE_H

#include <magswim/swimmer.h>

/* Creates and places sw[0..S) with parameters sp; L is the filament length
 * (ms_swimmer_params_derived()). Returns -1, or the index of the first
 * swimmer refused (sw[0..index) are created; the caller destroys them). */
int ex_lattice_swimmers(const ms_swimmer_params *sp, int S, double spacing, double L,
                        unsigned long long seed, ms_swimmer **sw);

#endif
