# Snapshots of a suspension (examples/suspension, PREFIX_snapshots.csv): every
# swimmer at the start and at the last snapshot, seen from above (the xy
# plane, the planar field's plane), from the side (the xz plane) and end-on
# (the yz plane seen from +x, behind the swimmers, where the rotating field
# turns counterclockwise). Beads are
# drawn as a line, the tethered sphere as a circle of its radius; the field's
# axis is x and the swimmers swim towards -x, free end first.
#   gnuplot -e "csv='suspension_snapshots.csv'; png='out.png'" docs/figures/suspension_snapshots.gp
if (!exists("csv")) csv = 'suspension_snapshots.csv'
if (!exists("png")) png = 'suspension_snapshots.png'
if (!exists("title")) title = 'Suspension of magnetic swimmers'
if (!exists("L")) L = 32.8
set datafile separator ','
set datafile columnheaders
stats csv using 1 nooutput
first = int(STATS_min)
last = int(STATS_max)
stats csv using 4 nooutput
xlo = STATS_min / L
xhi = STATS_max / L
stats csv using 5 nooutput
ylo = STATS_min / L
yhi = STATS_max / L
stats csv using 6 nooutput
zlo = STATS_min / L
zhi = STATS_max / L
lo = (ylo < zlo ? ylo : zlo) - 0.3
hi = (yhi > zhi ? yhi : zhi) + 0.3
xlo = xlo - 0.3
xhi = xhi + 0.3
colour(s) = int(s) % 6 == 0 ? 0x1f77b4 : int(s) % 6 == 1 ? 0xd62728 : int(s) % 6 == 2 ? 0x2ca02c : \
            int(s) % 6 == 3 ? 0x9467bd : int(s) % 6 == 4 ? 0xff7f0e : 0x17becf
at(p, v) = (int(column(1)) == p) ? v : NaN
bead(p, v) = (int(column(1)) == p && column(7) < 1.5) ? v : NaN
sphere(p, v) = (int(column(1)) == p && column(7) >= 1.5) ? v : NaN

set terminal pngcairo size 1300,1750 font ',11'
set output png
set multiplot layout 3,2 title title . sprintf("\nlengths in L = %.1fa; each swimmer one colour, its filament a line, its sphere a circle to scale; swimming towards -x", L)
set size ratio -1
set xrange [xlo:xhi]
set yrange [lo:hi]
set grid
unset key
do for [view=1:3] {
  c1 = view == 3 ? 5 : 4
  c2 = view == 1 ? 5 : 6
  v1 = view == 3 ? 'y / L' : 'x / L'
  v2 = view == 1 ? 'y / L' : 'z / L'
  name = view == 1 ? 'top view (xy)' : view == 2 ? 'side view (xz)' : 'end-on view (yz, seen from +x)'
  if (view == 3) { set xrange [lo:hi] } else { set xrange [xlo:xhi] }
  do for [k=1:2] {
    p = k == 1 ? first : last
    set title sprintf('%s, t = %d T', name, p)
    set xlabel v1
    set ylabel v2
    plot csv using (at(p, column(c1) / L)):(column(c2) / L):(colour(column(2))) w l lw 1.5 lc rgb variable, \
         csv using (sphere(p, column(c1) / L)):(column(c2) / L):(column(7) / L):(colour(column(2))) \
             w circles fs transparent solid 0.35 lc rgb variable
  }
}
unset multiplot
