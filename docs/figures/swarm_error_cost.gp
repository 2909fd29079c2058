# Error against cost of the clustered path's own parameters (docs/swarm_accuracy.md):
#   build/examples/swarm_accuracy --levels=torques --fields=planar --swimmers=16 \
#     --periods=0.25 --orders=2,4,6,10 --thetas=0.3,0.7 --coupling-tols=3e-7,3e-5,3e-4 \
#     --reaches=1.2,2,3 --csv=docs/figures/swarm_error_cost.csv
#   gnuplot docs/figures/swarm_error_cost.gp
# (csv='FILE' and out='FILE.png' with -e redraw another run). One scene, run
# dense once (the reference) and clustered at the defaults (varied = none) and
# with one parameter changed at a time (column 10 names it). Columns: 11 order,
# 12 theta, 13 coupling_tol, 14 cluster_reach, 19 dx_over_a (the largest
# particle deviation from the dense run at the end), 18 dv_over_U_inf,
# 20 cpu_dense_s, 21 cpu_clusters_s, 23 status.
if (!exists("csv")) csv = 'docs/figures/swarm_error_cost.csv'
if (!exists("out")) out = 'docs/figures/swarm_error_cost.png'
set terminal pngcairo size 1000,700 font ",11"
set output out
set datafile separator ','
set logscale xy
set format y "10^{%T}"
set format x "%g"
set grid
set key top left box opaque font ",10"
set xlabel "CPU seconds of the run (one core), clustered path"
set ylabel "largest particle position deviation from the dense path (bead radii a)"
set title "Clustered path, 16 random swimmers, forces + torques, planar field, a quarter period from the straight start:\nerror against cost as one parameter changes (labels: its value; star: the defaults; dashed: the dense path's CPU time)"
sel(p, col) = (strcol(10) eq p && strcol(23) eq 'ok') ? column(col) : NaN
lab(p, col) = (strcol(10) eq p && strcol(23) eq 'ok') ? sprintf("%g", column(col)) : ""
dense = 0
stats csv using (strcol(10) eq 'none' ? column(20) : NaN) nooutput
dense = STATS_max
set arrow 1 from dense, graph 0 to dense, graph 1 nohead dt 2 lw 2 lc rgb "#555555"
set label 1 "dense path" at dense, graph 0.5 offset 0.5,0 font ",10" tc rgb "#555555"
set xrange [1:40]
set yrange [1e-5:1]
set label 2 "order 6, 10 and theta 0.3, 0.7:\nthe defaults' result to the printed digits" at 1.15, 2e-5 font ",9"
cO = "#1f77b4"; cT = "#d62728"; cC = "#2ca02c"; cR = "#9467bd"
plot csv using (sel('order', 21)):(sel('order', 19)) with points pt 7 ps 1.5 lc rgb cO title "multipole order (default 8)", \
     csv using (sel('order', 21)):(sel('order', 19)):(lab('order', 11)) with labels offset -1.5,0.8 font ",9" tc rgb cO notitle, \
     csv using (sel('theta', 21)):(sel('theta', 19)) with points pt 5 ps 1.5 lc rgb cT title "opening angle theta (default 0.5)", \
     csv using (sel('theta', 21)):(sel('theta', 19)):(lab('theta', 12)) with labels offset 0,-1.2 font ",9" tc rgb cT notitle, \
     csv using (sel('coupling_tol', 21)):(sel('coupling_tol', 19)) with points pt 9 ps 1.5 lc rgb cC title "coupling\\_tol, bead radii (default: tol = 3e-6)", \
     csv using (sel('coupling_tol', 21)):(sel('coupling_tol', 19)):(lab('coupling_tol', 13)) with labels offset 3,0.4 font ",9" tc rgb cC notitle, \
     csv using (sel('cluster_reach', 21)):(sel('cluster_reach', 19)) with points pt 11 ps 1.5 lc rgb cR title "cluster\\_reach (default 1.5)", \
     csv using (sel('cluster_reach', 21)):(sel('cluster_reach', 19)):(lab('cluster_reach', 14)) with labels offset 2.2,-0.5 font ",9" tc rgb cR notitle, \
     csv using (sel('none', 21)):(sel('none', 19)) with points pt 3 ps 2.5 lw 2 lc rgb "black" title "the defaults"
