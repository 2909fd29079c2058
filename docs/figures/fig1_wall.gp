# Fig. 1 near a no-slip wall (docs/figures/fig1_wall.md): U = V/(L omega) against Sp for the
# swimmer of Fig. 1 (planar field, Mn = 16, h0 = 1.16, R/L = 0.129, N = 15, forces + torques)
# in the unbounded fluid and with its sphere's centre at heights h/L above the wall; left the
# field's plane parallel to the wall, right perpendicular; below, U over the unbounded U.
# Run by examples/fig1_wall as gnuplot -e "dir='docs/figures'" docs/figures/fig1_wall.gp
# fig1_wall.csv: case,orientation,h_over_L,Sp,h_run_over_L,U,vy,vz,h_last_over_L,zmin_over_a,
#                periods,converged,wall_s,status
# fig1_wall_ratio.csv: case,orientation,h_over_L,h_run_over_L,Sp,U_over_unbounded,
#                h_last_over_L,vy,vz
if (!exists("dir")) dir = 'docs/figures'
csv = dir . '/fig1_wall.csv'
rat = dir . '/fig1_wall_ratio.csv'
set terminal pngcairo size 1400,1400 font ",12"
set output dir . '/fig1_wall.png'
set datafile separator ','
set datafile missing NaN  # the rows a filter leaves out do not break a curve

hs = "1 0.5 0.25 0.1"
colors = "#1f4e9c #2e8b57 #d2691e #b22222"
points = "5 7 9 11"
U(orient, h) = (strcol(1) eq 'fig1' && strcol(2) eq orient && abs(column(3) - h) < 1e-9 \
                && strcol(14) eq 'ok') ? column(6) : NaN
U0(dummy) = (strcol(1) eq 'fig1' && strcol(2) eq 'unbounded' && strcol(14) eq 'ok') ? column(6) : NaN
# the height each curve actually ran at (the lowest is raised so that the sphere fits)
do for [k = 1:4] {
  h = real(word(hs, k))
  stats csv using (strcol(1) eq 'fig1' && abs(column(3) - h) < 1e-9 ? column(5) : NaN) \
      every ::1 nooutput
  eval sprintf("hrun%d = %.4g", k, STATS_max)
}
lab(k) = (k == 4 && value(sprintf("hrun%d", k)) > 0.1001) ? \
         sprintf("h/L = %.3g (0.1 does not fit)", value(sprintf("hrun%d", k))) : \
         sprintf("h/L = %.3g", value(sprintf("hrun%d", k)))

set multiplot layout 3, 2 title "Fig. 1 swimmer near a no-slip wall: M_n = 16, h_0 = 1.16, R/L = 0.129, N = 15, forces + torques" font ",14"
set grid
set xlabel "S_p"
set xrange [0:12.5]
set key top right box opaque

do for [o = 1:2] {
  orient = o == 1 ? 'parallel' : 'perpendicular'
  set title (o == 1 ? "field plane parallel to the wall" : "field plane perpendicular to the wall")
  set ylabel "U = V / (L {/Symbol w})"
  set yrange [0:*]
  if (o == 2) { set label 1 "missing points: the beat reaches\nthe wall (MS\\_ERR\\_OVERLAP)" at graph 0.97, graph 0.5 right } else { unset label 1 }
  set format y "%.3f"
  plot csv using 4:(U0(0)) every ::1 with linespoints lw 3 pt 4 ps 1.3 \
           lc rgb 'black' title "unbounded", \
       for [k = 1:4] csv using 4:(U(orient, real(word(hs, k)))) every ::1 \
           with linespoints lw 2 pt int(word(points, k)) ps 1.3 lc rgb word(colors, k) \
           title lab(k)
}
do for [o = 1:2] {
  orient = o == 1 ? 'parallel' : 'perpendicular'
  set title (o == 1 ? "U near the wall / U unbounded (plane parallel)" : \
                      "U near the wall / U unbounded (plane perpendicular)")
  unset label 1
  set ylabel "U_{wall} / U_{unbounded}"
  set yrange [0.55:1.7]
  set format y "%.2f"
  plot 1 with lines dt 2 lw 2 lc rgb 'black' title "unbounded", \
       for [k = 1:4] rat using 5:((strcol(1) eq 'fig1' && strcol(2) eq orient && \
                                   abs(column(3) - real(word(hs, k))) < 1e-9) ? column(6) : NaN) \
           every ::1 with linespoints lw 2 pt int(word(points, k)) ps 1.3 \
           lc rgb word(colors, k) title lab(k)
}
# the drift away from the wall (vz > 0) over the last period, against the speed along the field
do for [o = 1:2] {
  orient = o == 1 ? 'parallel' : 'perpendicular'
  set title (o == 1 ? "drift normal to the wall (plane parallel): > 0 away from it" : \
                      "drift normal to the wall (plane perpendicular): > 0 away from it")
  set ylabel "v_z / U (sphere, last period)"
  set key bottom left box opaque
  set yrange [*:*]
  set format y "%.3f"
  plot 0 with lines dt 2 lw 2 lc rgb 'black' notitle, \
       for [k = 1:4] csv using 4:(U(orient, real(word(hs, k))) > 0 ? \
                                  column(8) / column(6) : NaN) \
           every ::1 with linespoints lw 2 pt int(word(points, k)) ps 1.3 \
           lc rgb word(colors, k) title lab(k)
}
unset multiplot
