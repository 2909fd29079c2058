# Error against cost of the periodic FCM solvers, the spectral grid and the
# Ewald split, from the "rule" and "ewald_rule" rows that
# examples/bench_ewald writes (both solvers in one run, alternated):
#   build/examples/bench_ewald --only rule docs/figures/spectral_error_cost.csv
#   gnuplot docs/figures/spectral_error_cost.gp
# (examples/bench_spectral --only rule writes the "rule" rows alone.)
# (csv='FILE' and out='FILE.png' with -e redraw another run). Rows
# "rule,level,tol,sigma_dx,support,grid,err,err_over_tol,n,t_solve,t_spread,
# t_fft,t_interp,cpu_solve", one per requested grid_tol and level: the worst
# grand-mobility entry error over random pairs and triples against exact
# lattice sums (column 7), and the CPU time of one solve of an N = 1000
# suspension (column 14; wall time in column 10). The "forces" rows use the
# forces level's grid and check the V <- F and Omega <- F blocks; the
# "torques" rows use the grid of the torques level, which the full level
# shares, and check every block of the grand mobility, the stresslet
# couplings included.
if (!exists("csv")) csv = 'docs/figures/spectral_error_cost.csv'
if (!exists("out")) out = 'docs/figures/spectral_error_cost.png'
set terminal pngcairo size 1000,700 font ",11"
set output out
set datafile separator ','
set logscale xy
set format y "10^{%T}"
set format x "%g"
set grid
set key top right box opaque font ",10"
set xrange [0.002:0.6]
set yrange [1e-12:10]
set xlabel "CPU time of one solve, N = 1000 particles of radius a, volume fraction 0.1 (s, one core)"
set ylabel "worst grand-mobility entry error / self term of its block"
set title "Periodic FCM, spectral grid (filled) and Ewald split (open): error against cost as grid\\_tol goes from 10^{-2} to 10^{-10}\n(labels: grid\\_tol; dashed: the requested tolerance at the same cost)"
sel(lev, col) = (strcol(1) eq 'rule' && strcol(2) eq lev) ? column(col) : NaN
tl(lev) = (strcol(1) eq 'rule' && strcol(2) eq lev) ? sprintf("10^{%d}", floor(log10(column(3)) - 0.5) + 1) : ""
esel(lev, col) = (strcol(1) eq 'ewald_rule' && strcol(2) eq lev) ? column(col) : NaN
etl(lev) = (strcol(1) eq 'ewald_rule' && strcol(2) eq lev) ? sprintf("10^{%d}", floor(log10(column(3)) - 0.5) + 1) : ""
cF = "#1f77b4"
cT = "#d62728"
plot csv using (sel('forces', 14)):(sel('forces', 7)) with linespoints pt 7 ps 1.2 lw 2 lc rgb cF title "spectral grid, forces level: V and {/Symbol W} from F", \
     csv using (sel('forces', 14)):(sel('forces', 3)) with lines dt 2 lw 1.5 lc rgb cF title "requested grid\\_tol, forces-level grid", \
     csv using (sel('forces', 14)):(sel('forces', 7)):(tl('forces')) with labels offset -2.2,-0.6 font ",9" tc rgb cF notitle, \
     csv using (sel('torques', 14)):(sel('torques', 7)) with linespoints pt 5 ps 1.2 lw 2 lc rgb cT title "spectral grid, torques and full levels (one grid): every block, stresslet couplings included", \
     csv using (sel('torques', 14)):(sel('torques', 3)) with lines dt 2 lw 1.5 lc rgb cT title "requested grid\\_tol, torques/full grid", \
     csv using (sel('torques', 14)):(sel('torques', 7)):(tl('torques')) with labels offset 2.4,0.3 font ",9" tc rgb cT notitle, \
     csv using (esel('forces', 14)):(esel('forces', 7)) with linespoints pt 6 ps 1.2 lw 2 lc rgb cF title "Ewald split, forces level", \
     csv using (esel('forces', 14)):(esel('forces', 7)):(etl('forces')) with labels offset -2.2,-0.6 font ",9" tc rgb cF notitle, \
     csv using (esel('torques', 14)):(esel('torques', 7)) with linespoints pt 4 ps 1.2 lw 2 lc rgb cT title "Ewald split, torques and full levels: every block", \
     csv using (esel('torques', 14)):(esel('torques', 7)):(etl('torques')) with labels offset 2.4,0.3 font ",9" tc rgb cT notitle
