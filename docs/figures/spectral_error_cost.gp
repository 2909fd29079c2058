# Error against cost of the periodic spectral FCM backend.
#   build/examples/bench_spectral build/spectral.csv   (build/ is not tracked)
#   gnuplot -e "csv='build/spectral.csv'" docs/figures/spectral_error_cost.gp
# Rows "rule,level,tol,sigma_dx,support,grid,err,err_over_tol,n,t_solve,
# t_spread,t_fft,t_interp,cpu_solve" (one per requested grid_tol): worst
# grand-mobility entry error against exact lattice sums, and the CPU time of
# one solve of an N-particle suspension (column 14; wall time in column 10).
if (!exists("csv")) csv = 'build/spectral.csv'
if (!exists("out")) out = 'docs/figures/spectral_error_cost.png'
set terminal pngcairo size 900,620 font ",11"
set output out
set datafile separator ','
set logscale xy
set format y "10^{%L}"
set grid
set key top right
set xlabel "CPU time per solve, N = 1000 particles of radius a at volume fraction 0.1 (s, one core)"
set ylabel "worst entry error / self term of its block"
set title "Periodic FCM: error against cost as grid\\_tol goes from 1e-2 to 1e-10"
sel(lev, col) = (strcol(1) eq 'rule' && strcol(2) eq lev) ? column(col) : NaN
plot csv using (sel('forces', 14)):(sel('forces', 7)) with linespoints pt 7 lw 2 title "measured, forces level", \
     csv using (sel('forces', 14)):(sel('forces', 3)) with lines dt 2 lw 1 lc 1 title "requested grid\\_tol, forces", \
     csv using (sel('torques', 14)):(sel('torques', 7)) with linespoints pt 5 lw 2 title "measured, torques level (all blocks incl. stresslets)", \
     csv using (sel('torques', 14)):(sel('torques', 3)) with lines dt 2 lw 1 lc 2 title "requested grid\\_tol, torques"
