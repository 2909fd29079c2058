# Error in the isolated planar swimmer's U against CPU time per period.
# Usage: gnuplot -e "dir='docs/figures'" docs/figures/accuracy_chart.gp
if (!exists("dir")) dir = "docs/figures"
set terminal pngcairo size 1000,820 font ",12"
set output dir."/accuracy_chart.png"
set datafile separator ","
set logscale xy
set grid
set key below font ",10"
set xlabel "CPU time per field period (s, one core)"
set ylabel "|U - U_{ref}| / U_{ref}   (U_{ref}: full level, converged)"
set title "Speed against accuracy: the isolated planar swimmer (Mn = 10, Sp = 3, N = 15)"
f = dir."/accuracy_chart.csv"
sel(l, m) = (strcol(1) eq l && strcol(2) eq m)
# periodic points (accuracy_chart --periodic), when they have been computed
fp = dir."/accuracy_chart_periodic.csv"
has_p = system("test -f ".fp." && echo 1 || echo 0") eq "1"
periodic = has_p ? ", fp using 5:($2 >= 2 && $3 > 5e-3 ? $7 : 1/0):(sprintf('%gL, %g', $2, $3)) every ::1 with labels point pt 13 ps 2 lc 4 offset 0,-1.1 font ',10' title 'forces + torques, periodic, adaptive tol 1e-4, 2 to 8 periods (labels: box side, grid tol)', fp using 5:($3 < 5e-3 ? $7 : 1/0):(sprintf('%gL, %g', $2, $3)) every ::1 with labels point pt 13 ps 2 lc 4 offset 0,1.1 font ',10' notitle, fp using 5:($2 < 2 ? $7 : 1/0):(sprintf('%gL, %g', $2, $3)) every ::1 with labels right point pt 13 ps 2 lc 4 offset -1,0 font ',10' notitle" : ""
plot f using (sel("forces","implicit") ? $5 : 1/0):7 with linespoints pt 5 ps 1.4 lc 1 title "forces only, implicit", \
     f using (sel("torques","implicit") ? $5 : 1/0):7 with linespoints pt 7 ps 1.4 lc 2 title "forces + torques, implicit", \
     f using (sel("full","implicit") ? $5 : 1/0):7 with linespoints pt 9 ps 1.6 lc 3 title "full, implicit (adaptive tol 1e-4 .. 3e-6, fixed T/500, T/1000)", \
     f using (sel("forces","explicit") ? $5 : 1/0):7 with points pt 4 ps 2 lc 1 title "forces only, explicit (time scaled from 5000 steps)", \
     f using (sel("torques","explicit") ? $5 : 1/0):7 with points pt 6 ps 2 lc 2 title "forces + torques, explicit (scaled)", \
     f using (sel("full","explicit") ? $5 : 1/0):7 with points pt 8 ps 2 lc 3 title "full, explicit (scaled; error bound: the reference uncertainty)", \
     1e-3 with lines dt 2 lc rgb "gray" title "0.1 %" @periodic
