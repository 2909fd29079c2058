/* Fig. 3 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): an end-on view
 * (the yz plane, seen from +x, so the field (26) turns counterclockwise) of
 * two side-by-side swimmers in the rotating field over one field period.
 * After the pre-run the pair is sampled at --snapshots equally spaced true
 * states; writes <out-dir>/fig3.csv (every particle's centre and radius)
 * and fig3.png. */
#include "pair_fig.h"

int main(int argc, char **argv) {
  /* sphere surfaces 2a apart at the start, as near contact as Figs. 4-5 begin */
  return pair_snapshot_main(argc, argv, "fig3_side_rotating_snapshots", "fig3",
                            "Fig. 3 of Keaveny & Maxey (2008): end-on view of two side-by-side\n"
                            "swimmers in the rotating field over one period.",
                            PAIR_SIDE, MS_FIELD_ROTATING, 14.0);
}
