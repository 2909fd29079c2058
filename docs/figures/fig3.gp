# Fig. 3 of Keaveny & Maxey (2008): end-on view of two side-by-side swimmers
# in the rotating field (26) over one field period. Written by
# examples/fig3_side_rotating_snapshots; to redraw:
#   gnuplot -e "csv='docs/figures/fig3.csv'; outdir='docs/figures'" docs/figures/fig3.gp
# The yz plane seen from +x (the swimmers move away from the viewer, into the
# page), y to the right, z up: the field turns counterclockwise. Beads and
# tethered spheres at their true radii, positions relative to the midpoint of
# the two spheres at the first snapshot; the arrow is the yz part of H(t).
if (!exists("csv")) csv = 'docs/figures/fig3.csv'
if (!exists("outdir")) outdir = 'docs/figures'
if (!exists("phase0")) phase0 = 0
set datafile separator ','
set datafile columnheaders
stats csv using (column("k")) nooutput
nk = int(STATS_max)                    # snapshots k = 0 .. nk - 1 (nk is the period's end)
stats csv using (column("ya")) nooutput
ylo = STATS_min - 7; yhi = STATS_max + 7
stats csv using (column("za")) nooutput
zlo = STATS_min - 7; zhi = STATS_max + 7
span = (yhi - ylo > zhi - zlo) ? yhi - ylo : zhi - zlo
yc = 0.5 * (ylo + yhi); zc = 0.5 * (zlo + zhi)
set terminal pngcairo size 1400,760 font ',10'
set output outdir . '/fig3.png'
cols = (nk + 1) / 2
set multiplot layout 2,cols title 'End-on view (yz plane, seen from +x) of two side-by-side swimmers over one period of the rotating field'
set size ratio -1
unset key
set xrange [yc - span / 2:yc + span / 2]
set yrange [zc - span / 2:zc + span / 2]
set xlabel 'y / a'
set ylabel 'z / a'
set style fill transparent solid 0.55 noborder
sel(k, s, bead, x) = (column("k") == k && column("swimmer") == s && \
                      ((bead && column("radius") < 1.5) || (!bead && column("radius") >= 1.5))) ? x : NaN
do for [k = 0:nk - 1] {
  ph = phase0 + 2 * pi * k / nk
  set title sprintf('t = %d T / %d', k, nk)
  set arrow 1 from yc, zc to yc - 0.3 * span / 2 * cos(ph), zc - 0.3 * span / 2 * sin(ph) \
      head filled lw 2 lc rgb '#444444' front
  plot csv using (sel(k, 0, 0, column("ya"))):(column("za")):(column("radius")) w circles fs empty border lc rgb '#1f77b4', \
       csv using (sel(k, 1, 0, column("ya"))):(column("za")):(column("radius")) w circles fs empty border lc rgb '#d62728', \
       csv using (sel(k, 0, 1, column("ya"))):(column("za")):(column("radius")) w circles lc rgb '#1f77b4', \
       csv using (sel(k, 1, 1, column("ya"))):(column("za")):(column("radius")) w circles lc rgb '#d62728'
}
unset multiplot
