# The explicit scheme's largest stable step (points: the geometric mean of
# the stable/unstable bracket) against the prediction (4/3)/lambda_max from
# the stiffest rate (lines), in three sweeps.
# Usage: gnuplot -e "dir='docs/figures'" docs/figures/stability_map.gp
if (!exists("dir")) dir = "docs/figures"
set terminal pngcairo size 1500,480 font ",11"
set output dir."/stability_map.png"
set datafile separator ","
set multiplot layout 1,3 title "Explicit scheme: largest stable step (points) and (4/3)/{/Symbol l}_{max} of M K (line)"
set logscale xy
set grid
set key bottom left
set ylabel "dt_{max} ({/Symbol w}^{-1})"
set format y "10^{%T}"
f = dir."/stability_map.csv"
m(c) = sqrt(column(8) * column(9))
set xlabel "sperm number Sp (N = 15)"
plot f using (strcol(1) eq "Sp" ? $2 : 1/0):7 smooth unique with lines lw 2 title "prediction", \
     f using (strcol(1) eq "Sp" ? $2 : 1/0):(m(0)) with points pt 7 ps 1.5 title "measured"
set xlabel "filament length L/a (Sp = 3)"
isN(s, sp) = (s eq "N" || (s eq "Sp" && sp == 3))
plot f using (isN(strcol(1), $2) ? $5 : 1/0):7 smooth unique with lines lw 2 title "prediction", \
     f using (isN(strcol(1), $2) ? $5 : 1/0):(m(0)) with points pt 7 ps 1.5 title "measured", \
     f using (isN(strcol(1), $2) ? $5 : 1/0):(3.208e-7 * (32.8 / $5)**4) with lines dt 2 title "(L/a)^{-4} through N = 15"
set xlabel "tension penalty / default (N = 15, Sp = 3)"
isP(s, sp) = (s eq "penalty" || (s eq "Sp" && sp == 3))
plot f using (isP(strcol(1), $2) ? $4 : 1/0):7 smooth unique with lines lw 2 title "prediction", \
     f using (isP(strcol(1), $2) ? $4 : 1/0):(m(0)) with points pt 7 ps 1.5 title "measured"
unset multiplot
