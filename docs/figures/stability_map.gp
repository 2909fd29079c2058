# The explicit scheme's largest stable step (points: the geometric mean of
# the stable/unstable bracket) against the prediction (4/3)/lambda_max from
# the stiffest rate (lines), in three sweeps. The paper's parameters
# (Sp = 3, N = 15, default penalty) are a row of the Sp sweep and appear in
# all three panels, ringed.
# Usage: gnuplot -e "dir='docs/figures'" docs/figures/stability_map.gp
if (!exists("dir")) dir = "docs/figures"
set terminal pngcairo size 1500,520 font ",11"
set output dir."/stability_map.png"
set datafile separator ","
f = dir."/stability_map.csv"

# Each panel's rows go into a datablock first: "smooth unique" splits a
# curve at rows a using-filter turns undefined, so filtering inside the plot
# command drops the line through any point that sits between filtered rows.
# (In a "with table if" filter strcol() reads the input row; $N does not.)
sweep(s) = (strcol(1) eq s)
paper = 'sweep("Sp") && real(strcol(2)) == 3'
# columns of each datablock: x, predicted dt, measured dt, measured/predicted
set table $SP
plot f using 2:7:(sqrt($8 * $9)):(sqrt($8 * $9) / $7) with table if (sweep("Sp"))
set table $NN
plot f using 5:7:(sqrt($8 * $9)):(sqrt($8 * $9) / $7) with table if (sweep("N") || @paper)
set table $PEN
plot f using 4:7:(sqrt($8 * $9)):(sqrt($8 * $9) / $7) with table if (sweep("penalty") || @paper)
set table $PAPER
plot f using 2:5:4:7:(sqrt($8 * $9)) with table if (@paper)
unset table
set datafile separator whitespace
# the paper's point: Sp, L, penalty, measured step
stats $PAPER using 1 nooutput
P_sp = STATS_min
stats $PAPER using 2 nooutput
P_L = STATS_min
stats $PAPER using 3 nooutput
P_pen = STATS_min
stats $PAPER using 5 nooutput
P_dt = STATS_min

set multiplot layout 1,3 title "Explicit scheme: largest stable step (points) against the prediction (4/3)/{/Symbol l}_{max} of the linearised dynamics (line);\nlabels: measured / predicted. Ringed: the paper's parameters (Sp = 3, N = 15, default penalty)"
set logscale xy
set grid
set key bottom left box opaque
set bmargin 5
set ylabel "largest stable step dt_{max} (units of 1/{/Symbol w})"
set format y "10^{%T}"
set format x "%g"
lab = 'sprintf("%.3f", $4)'
ring = "with points pt 6 ps 3.5 lw 2 lc rgb '#d62728' title \"paper's parameters\""

set xlabel "sperm number Sp (N = 15, default penalty)"
set xrange [1.5:12]
set xtics (1.5, 2, 3, 4.5, 6, 9, 12)
set yrange [1e-8:1e-4]
plot $SP using 1:2 smooth unique with lines lw 2 lc rgb '#9467bd' title "prediction", \
     $SP using 1:3 with points pt 7 ps 1.5 lc rgb '#2ca02c' title "measured", \
     $SP using 1:3:(@lab) with labels offset 0,1.2 font ",9" notitle, \
     '+' using (P_sp):(P_dt) every ::0::0 @ring

set xlabel "filament length L/a and number of beads N (Sp = 3, default penalty)" offset 0,-0.6
set xrange [8:60]
set xtics ("10.8\nN = 5" 10.8, "17.4\n8" 17.4, "24\n11" 24, "32.8\n15" 32.8, "43.8\n20" 43.8)
set yrange [3e-8:1e-4]
set key top right
plot $NN using 1:2 smooth unique with lines lw 2 lc rgb '#9467bd' title "prediction", \
     $NN using 1:3 with points pt 7 ps 1.5 lc rgb '#2ca02c' title "measured", \
     $NN using 1:3:(@lab) with labels offset 0,-1.2 font ",9" notitle, \
     $NN using 1:(P_dt * (P_L / $1)**4) smooth unique with lines dt 2 lc rgb '#1f77b4' title "(L/a)^{-4} through N = 15", \
     '+' using (P_L):(P_dt) every ::0::0 @ring

set xlabel offset 0,0
set xlabel "tension penalty / default (N = 15, Sp = 3)"
set xrange [0.15:120]
set xtics (0.25, 1, 4, 16, 64)
set yrange [1e-9:1e-5]
plot $PEN using 1:2 smooth unique with lines lw 2 lc rgb '#9467bd' title "prediction", \
     $PEN using 1:3 with points pt 7 ps 1.5 lc rgb '#2ca02c' title "measured", \
     $PEN using 1:3:(@lab) with labels offset 0,1.2 font ",9" notitle, \
     '+' using (P_pen):(P_dt) every ::0::0 @ring
unset multiplot
