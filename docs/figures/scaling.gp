# CPU time per field period and peak memory against the number of swimmers,
# for the dense coupled path and the clustered path (examples/bench_swarm:
# jittered lattice 1.5 L apart, forces + torques, default adaptive tol,
# magnetic coupling on; each point from the first tenth of a period from the
# straight start, scaled to a period; the 100-swimmer point from the first
# 1/500 period). From scaling.csv: swimmers,path,cpu_s_per_period,peak_mb.
# Usage: gnuplot -e "dir='docs/figures'" docs/figures/scaling.gp
if (!exists("dir")) dir = "docs/figures"
f = dir."/scaling.csv"
set terminal pngcairo size 1200,520 font ",11"
set output dir."/scaling.png"
set datafile separator ","
set multiplot layout 1,2 title "Many swimmers: dense coupled path against the clustered path (one core, shared machine)"
set logscale xy
set grid
set key top left
set xlabel "swimmers S (16 particles each)"
set xrange [0.8:150]
fd = "< grep ',dense,' ".f
fc = "< grep ',clusters,' ".f
set ylabel "CPU seconds per field period"
set title "(a) time per period"
set key bottom right
plot fd using 1:3 with linespoints pt 7 lw 2 title "dense", \
     fc using 1:3 with linespoints pt 5 lw 2 title "clusters (100: from the first 1/500 period)", \
     fc using 1:3:(sprintf("%.3g", $3)) with labels offset 0,1 notitle, \
     60 with lines dt 2 lc rgb "gray" title "target at 100: 60 s"
set ylabel "peak resident memory (MB)"
set title "(b) peak memory of the process"
set key top left
plot fd using 1:4 with linespoints pt 7 lw 2 title "dense", \
     fc using 1:4 with linespoints pt 5 lw 2 title "clusters", \
     fc using 1:4:(sprintf("%.3g", $4)) with labels offset 0,1 notitle, \
     256 with lines dt 2 lc rgb "gray" title "target at 100: 256 MB"
unset multiplot
