# Fig. 6 of Keaveny & Maxey (2008): top view of two planar swimmers one
# behind the other over one period of the field (23). Written by
# examples/fig6_consecutive_snapshots; to redraw:
#   gnuplot -e "csv='docs/figures/fig6.csv'; outdir='docs/figures'" docs/figures/fig6.gp
# The xy plane seen from +z; the pair swims to the left (-x), the front
# swimmer (blue) on the left. Beads and spheres at their true radii,
# positions relative to the midpoint of the two spheres at the first
# snapshot; the arrow is the direction of H(t).
if (!exists("csv")) csv = 'docs/figures/fig6.csv'
if (!exists("outdir")) outdir = 'docs/figures'
if (!exists("phase0")) phase0 = 0
set datafile separator ','
set datafile columnheaders
stats csv using (column("k")) nooutput
nk = int(STATS_max)
stats csv using (column("xa")) nooutput
xlo = STATS_min - 8; xhi = STATS_max + 8
stats csv using (column("ya")) nooutput
ylo = STATS_min - 8; yhi = STATS_max + 8
set terminal pngcairo size 1400,1000 font ',10'
set output outdir . '/fig6.png'
rows = (nk + 1) / 2
set multiplot layout rows,2 margins 0.04,0.99,0.05,0.95 spacing 0.04,0.02 title 'Top view (xy plane) of two planar swimmers one behind the other over one period of the field (23)'
set size ratio -1
unset key
set xrange [xlo:xhi]
set yrange [ylo:yhi]
set ylabel 'y / a'
set style fill transparent solid 0.55 noborder
sel(k, s, bead, x) = (column("k") == k && column("swimmer") == s && \
                      ((bead && column("radius") < 1.5) || (!bead && column("radius") >= 1.5))) ? x : NaN
do for [k = 0:nk - 1] {
  ph = phase0 + 2 * pi * k / nk
  set label 2 sprintf('t = %d T / %d', k, nk) at graph 0.02, graph 0.12 front
  if (k >= nk - 2) { set xlabel 'x / a' } else { unset xlabel }
  # H = -H0 (1, h0 cos(omega t), 0), h0 = 1: drawn from the panel's upper left
  ax = xlo + 0.12 * (xhi - xlo); ay = ylo + 0.7 * (yhi - ylo); len = 0.08 * (xhi - xlo)
  set arrow 1 from ax, ay to ax - len / sqrt(2) * 1, ay - len / sqrt(2) * cos(ph) head filled lw 2 lc rgb '#444444' front
  set label 1 'H' at ax + 1, ay + 3 front
  plot csv using (sel(k, 0, 0, column("xa"))):(column("ya")):(column("radius")) w circles fs empty border lc rgb '#1f77b4', \
       csv using (sel(k, 1, 0, column("xa"))):(column("ya")):(column("radius")) w circles fs empty border lc rgb '#d62728', \
       csv using (sel(k, 0, 1, column("xa"))):(column("ya")):(column("radius")) w circles lc rgb '#1f77b4', \
       csv using (sel(k, 1, 1, column("xa"))):(column("ya")):(column("radius")) w circles lc rgb '#d62728'
}
unset multiplot
