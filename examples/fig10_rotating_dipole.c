/* Fig. 10 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): the force
 * dipole of the rotating (spiral) swimmer over one period of the field (26).
 * The program is fig9_planar_dipole.c with the rotating field; see there for
 * the method, and for why G^A_23 (half the field's torque about x) is the
 * constant component. */
#define FIG_ROTATING 1
#include "fig9_planar_dipole.c"
