/* Fig. 6 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): a top view
 * (the xy plane) of two planar swimmers one behind the other over one field
 * period of (23). After the pre-run the pair is sampled at --snapshots
 * equally spaced true states; writes <out-dir>/fig6.csv (every particle's
 * centre and radius) and fig6.png. */
#include "pair_fig.h"

int main(int argc, char **argv) {
  /* the rear free end's surface 10a behind the front sphere's at the start
   * (d = 2R + L + l + 10), so the closing pair stays clear through the run */
  return pair_snapshot_main(argc, argv, "fig6_consecutive_snapshots", "fig6",
                            "Fig. 6 of Keaveny & Maxey (2008): top view of two planar swimmers one\n"
                            "behind the other over one period.",
                            PAIR_CONSECUTIVE, MS_FIELD_PLANAR, 55.0);
}
