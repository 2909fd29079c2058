# CPU time per field period and peak memory against the number of swimmers,
# for the dense coupled path and the clustered path (examples/bench_swarm:
# jittered lattice 1.5 L apart, forces + torques, default adaptive tol,
# magnetic coupling on; each point measured over the second quarter of the
# first period, --warmup=0.25 --periods=0.25, past the straight start's
# initial layer). The 1000-swimmer point (path clusters_estimate; lattice
# 1.6 L) is an extrapolation from far-field samples measured at 1000 swimmers and the
# 100-swimmer run's samples per period and cluster steps (docs/performance.md).
# From scaling.csv: swimmers,path,cpu_s_per_period,peak_mb.
# Usage: gnuplot -e "dir='docs/figures'" docs/figures/scaling.gp
if (!exists("dir")) dir = "docs/figures"
f = dir."/scaling.csv"
set terminal pngcairo size 1200,520 font ",11"
set output dir."/scaling.png"
set datafile separator ","
set multiplot layout 1,2 title "Many swimmers past the start's initial layer: dense coupled path against the clustered path (one core, shared machine)"
set logscale xy
set grid
set xlabel "swimmers S (16 particles each)"
set xrange [0.8:1500]
fd = "< grep ',dense,' ".f
fc = "< grep ',clusters,' ".f
fe = "< grep ',clusters_estimate,' ".f
set ylabel "CPU seconds per field period"
set yrange [0.03:20000]
set title "(a) time per period"
set key top left Left reverse
plot fd using 1:3 with linespoints pt 7 lw 2 title "dense", \
     fc using 1:3 with linespoints pt 5 lw 2 title "clusters", \
     fe using 1:3 with points pt 4 ps 2 lw 2 lc rgb "dark-green" title "clusters, 1000: extrapolated", \
     fc using 1:3:(sprintf("%.3g", $3)) with labels offset 2.5,-0.8 notitle, \
     fd using 1:3:(sprintf("%.3g", $3)) with labels offset -2.5,0.8 notitle, \
     fe using 1:3:(sprintf("%.0f (extrapolated)", $3)) with labels offset -8,0 notitle, \
     (x * 0.074) with lines dt 3 lc rgb "black" title "S x isolated swimmer (0.074 s)", \
     "+" using (100):(60) with points pt 9 ps 2 lc rgb "red" title "target at 100: 60 s", \
     "+" using (1000):(3600) with points pt 8 ps 2 lc rgb "red" title "target at 1000: 1 h (two cores)"
set ylabel "peak resident memory (MB)"
set yrange [3:5000]
set title "(b) peak memory of the process"
set key top left Left reverse
plot fd using 1:4 with linespoints pt 7 lw 2 title "dense", \
     fc using 1:4 with linespoints pt 5 lw 2 title "clusters", \
     fe using 1:4 with points pt 4 ps 2 lw 2 lc rgb "dark-green" title "clusters, 1000: measured at the start", \
     fc using 1:4:(sprintf("%.3g", $4)) with labels offset 2.5,-0.8 notitle, \
     fd using 1:4:(sprintf("%.3g", $4)) with labels offset -2.5,0.8 notitle, \
     fe using 1:4:(sprintf("%.0f", $4)) with labels offset -3,0 notitle, \
     "+" using (100):(256) with points pt 9 ps 2 lc rgb "red" title "target at 100: 256 MB", \
     "+" using (1000):(2048) with points pt 8 ps 2 lc rgb "red" title "target at 1000: 2 GB"
unset multiplot
