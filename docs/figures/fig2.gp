# Fig. 2 of Keaveny & Maxey (2008): two planar swimmers side by side repel.
# Written by examples/fig2_side_planar; to redraw from the CSV alone:
#   gnuplot -e "csv='docs/figures/fig2.csv'; outdir='docs/figures'" docs/figures/fig2.gp
# (a) repulsion U_par / U_inf against h / L, with (27); (b) the same on log-log
# axes; (c) the two swimmers' speeds / U_inf. h is the sphere-sphere distance
# at the middle of each averaging window.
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

set terminal pngcairo size 1500,480 font ',11'
set output outdir . '/fig2.png'
set multiplot layout 1,3 title 'Two planar swimmers side by side (Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a; full FCM)'
set key top right
set grid
set xlabel 'h / L'

set title '(a) repulsion'
set ylabel 'U_{/Symbol \174\174} / U_{/Symbol \245}'
set arrow 1 from far, graph 0 to far, graph 1 nohead dt 3 lc rgb '#888888'
set xrange [0:*]
set yrange [0:ymax]
plot csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'simulation', \
     [x=0.3:*] C27 / (x * L)**2 lc rgb '#d62728' dt 2 lw 1.5 t '(27)'

set title '(b) log-log'
set key bottom left
set logscale xy
set xrange [*:*]
set yrange [*:*]
set format y '10^{%T}'
set arrow 1 from far, graph 0 to far, graph 1 nohead dt 3 lc rgb '#888888'
plot csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'simulation', \
     [x=0.3:8] C27 / (x * L)**2 lc rgb '#d62728' dt 2 lw 1.5 t '(27): h^{-2}'
unset logscale
unset format
unset arrow 1

set title '(c) speeds'
set key bottom right
set ylabel 'U / U_{/Symbol \245}'
set xrange [0:*]
set yrange [*:1.005]
set format y '%.3f'
plot csv using (sel(@h_of)):(sel(column("U0") / column("U_inf"))) w lp pt 7 ps 1.1 lc rgb '#2ca02c' t 'swimmer at -h/2', \
     csv using (sel(@h_of)):(sel(column("U1") / column("U_inf"))) w p pt 6 ps 1.6 lc rgb '#9467bd' t 'swimmer at +h/2', \
     1 lc rgb '#888888' dt 3 t 'isolated'
unset multiplot
