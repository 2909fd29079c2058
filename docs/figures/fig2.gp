# Fig. 2 of Keaveny & Maxey (2008): two planar swimmers side by side repel.
# Written by examples/fig2_side_planar; to redraw from the CSV alone:
#   gnuplot -e "csv='docs/figures/fig2.csv'; outdir='docs/figures'" docs/figures/fig2.gp
# (a) repulsion U_par / U_inf against h / L, with (27); (b) the same on log-log
# axes; (c) the two swimmers' speeds / U_inf; (d) their common sideways drift
# along -y / U_inf (log-log; the pair does not turn, theta = pi/2, so the
# direction of increasing theta is -y: swimmer 1 moves along -y at U_theta1,
# swimmer 0 along +y at U_theta0). h is the sphere-sphere distance at the
# middle of each averaging window.
if (!exists("csv")) csv = 'docs/figures/fig2.csv'
if (!exists("outdir")) outdir = 'docs/figures'
if (!exists("L")) L = 32.8           # filament length of the default swimmer, in a
if (!exists("R")) R = 6.0
set datafile separator ','
set datafile columnheaders
sel(x) = (strcol("status") eq "ok" && strcol("layout") eq "side" && strcol("field") eq "planar" \
          && strcol("coupling") eq "on") ? x : NaN
# (27) is U_par = C / h^2: C from the prediction the program wrote at each point
stats csv using (sel(column("pred_par") * column("sep_mid")**2 / column("U_inf"))) nooutput
C27 = STATS_mean
stats csv using (sel(column("U_par") / column("U_inf"))) nooutput
ymax = 1.25 * STATS_max
far = 1.5 * (2 * R + L + 0.2) / L    # the paper's h >= 1.5 (2R + L + l)
h_of = 'column("sep_mid") / L'
# velocity along -y of the pair, mean of the two swimmers, / U_inf
drift = '(column("U_theta1") - column("U_theta0")) / 2 / column("U_inf")'
stats csv using (sel(@h_of)):(sel(@drift)) nooutput
near_h = STATS_min_x
near_drift = STATS_max_y
stats csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) nooutput
near_par = STATS_max_y
stats csv using (sel(@h_of)):(sel(column("U0") / column("U_inf"))) nooutput
min_U = STATS_min_y
min_U_h = STATS_pos_min_y

set terminal pngcairo size 1300,960 font ',11'
set output outdir . '/fig2.png'
set multiplot layout 2,2 title 'Two planar swimmers side by side (Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a; full FCM)'
set key top right
set grid
set xlabel 'h / L (h: sphere-sphere distance at mid-window, L = 32.8a)'

set title '(a) repulsion U_{/Symbol \174\174} (half the rate at which h grows)'
set ylabel 'U_{/Symbol \174\174} / U_{/Symbol \245}'
set label 1 sprintf("%.3f", near_par) at near_h, near_par offset 1.2,0.3 font ',10' tc rgb '#1f77b4'
set label 2 '1.5 (2R + L + l)' at far, graph 0.93 offset 0.5,0 font ',9' tc rgb '#555555'
set arrow 1 from far, graph 0 to far, graph 1 nohead dt 3 lc rgb '#888888'
set xrange [0:*]
set yrange [0:ymax]
plot csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'measured', \
     [x=0.3:*] C27 / (x * L)**2 lc rgb '#d62728' dt 2 lw 1.5 t 'far field (27)'

unset label 1
set title '(b) repulsion, log-log'
set xtics (0.3, 0.5, 1, 2, 3, 5, 10)
set key bottom left
set logscale xy
set xrange [0.3:10]
set yrange [*:*]
set format y '10^{%T}'
set arrow 1 from far, graph 0 to far, graph 1 nohead dt 3 lc rgb '#888888'
plot csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'measured', \
     [x=0.3:8] C27 / (x * L)**2 lc rgb '#d62728' dt 2 lw 1.5 t 'far field (27): h^{-2}'
unset logscale
unset format
unset arrow 1
unset label
set xtics autofreq

set title '(c) speed along -x, each swimmer'
set label 4 sprintf("%.4f", min_U) at min_U_h, min_U offset 1,-0.3 font ',10' tc rgb '#2ca02c'
set key bottom right
set ylabel 'U / U_{/Symbol \245}'
set xrange [0:*]
set yrange [*:1.005]
set format y '%.3f'
plot csv using (sel(@h_of)):(sel(column("U0") / column("U_inf"))) w lp pt 7 ps 1.1 lc rgb '#2ca02c' t 'swimmer at -h/2', \
     csv using (sel(@h_of)):(sel(column("U1") / column("U_inf"))) w p pt 6 ps 1.6 lc rgb '#9467bd' t 'swimmer at +h/2', \
     1 lc rgb '#888888' dt 3 t 'isolated swimmer'

unset label 4
set title '(d) sideways drift of the pair along y (both swimmers alike)'
set ylabel 'drift speed / U_{/Symbol \245}'
set key top right
set logscale xy
set xrange [0.3:10]
set xtics (0.3, 0.5, 1, 2, 3, 5, 10)
set yrange [1e-7:0.1]
set format y '10^{%T}'
set label 3 sprintf("%.3f towards -y", near_drift) at near_h, near_drift offset 1.2,0.5 font ',10' tc rgb '#d62728'
set label 5 "beyond 3 L the drift tends to a constant 7e-6 U_{/Symbol \245}\ntowards +y, which does not depend on h" at graph 0.95, graph 0.1 right font ',9'
plot csv using (sel(@h_of)):(sel(@drift > 0 ? @drift : NaN)) w lp pt 7 ps 0.9 lc rgb '#d62728' t 'towards -y (measured)', \
     csv using (sel(@h_of)):(sel(@drift < 0 ? -(@drift) : NaN)) w p pt 6 ps 1.2 lc rgb '#17becf' t 'towards +y (measured)'
unset multiplot
