# The MPI stepper's parallel efficiency and memory per rank against the
# number of ranks: the model of docs/scaling.md (scaling_mpi.py, from
# scaling_mpi.csv) for 1e4 and 1e5 swimmers in three designs, and the
# efficiency measured on two cores (scaling_mpi_measured.csv: the one-rank
# CPU seconds over twice the slowest rank's at two ranks).
# Usage: gnuplot -e "dir='docs/figures'" docs/figures/scaling_mpi.gp
if (!exists("dir")) dir = "docs/figures"
f = dir."/scaling_mpi.csv"
m = dir."/scaling_mpi_measured.eff"
set terminal pngcairo size 1300,760 font ",11"
set output dir."/scaling_mpi.png"
set datafile separator ","
set multiplot layout 1,2 title "MPI clustered stepper: model (lines, alpha = 2 us, beta = 5 GB/s) and two-core measurements (points)"
set logscale x 2
set grid
set xlabel "ranks P"
set xrange [1:1024]
sel(N, d) = sprintf("< grep ',%s,%s,' %s", N, d, f)
set ylabel "parallel efficiency T(1) / (P T(P))"
set yrange [0:1.05]
set title "(a) efficiency of one coupling interval"
set key below maxrows 4 box font ",10"
plot sel("10000", "allgather") using 1:5 with lines lw 2 lc 1 title "1e4 swimmers, as built (all-gather)", \
     sel("100000", "allgather") using 1:5 with lines lw 2 dt 2 lc 1 title "1e5, as built", \
     sel("10000", "own") using 1:5 with lines lw 2 lc 2 title "1e4, far field of own targets", \
     sel("100000", "own") using 1:5 with lines lw 2 dt 2 lc 2 title "1e5, own targets", \
     sel("10000", "halo") using 1:5 with lines lw 2 lc 3 title "1e4, halo + multipoles", \
     sel("100000", "halo") using 1:5 with lines lw 2 dt 2 lc 3 title "1e5, halo + multipoles", \
     m using 1:2 with points pt 7 ps 1.6 lc 4 title "measured (2 ranks, 2 shared cores)", \
     m using 1:2:3 with labels offset 5,0 font ",9" notitle, \
     0.7 with lines dt 2 lw 1.5 lc rgb "black" title "70 %"
set ylabel "memory per rank (MB)"
set logscale y
set yrange [1:2e5]
set title "(b) memory per rank"
set key default
set key below maxrows 4 box font ",10"
plot sel("10000", "allgather") using 1:6 with lines lw 2 lc 1 title "1e4, as built and own targets", \
     sel("100000", "allgather") using 1:6 with lines lw 2 dt 2 lc 1 title "1e5, as built", \
     sel("10000", "halo") using 1:6 with lines lw 2 lc 3 title "1e4, halo + multipoles", \
     sel("100000", "halo") using 1:6 with lines lw 2 dt 2 lc 3 title "1e5, halo + multipoles", \
     4096 with lines dt 2 lw 1.5 lc rgb "black" title "4 GB (a core's share of a node)"
unset multiplot
