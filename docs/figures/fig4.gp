# Figs. 4 and 5 of Keaveny & Maxey (2008): two swimmers side by side in the
# rotating field. Written by examples/fig4_side_rotating; to redraw:
#   gnuplot -e "csv='docs/figures/fig4.csv'; outdir='docs/figures'" docs/figures/fig4.gp
# fig4.png: (a) the two speeds / U_inf against h / L; (b) precession U_perp and
# repulsion U_par / U_inf with (29) (dotted) and (28) (dashed).
# fig5.png: (b) on log-log axes. h is the sphere-sphere distance at the middle
# of each window of whole periods of the motion relative to the pair.
if (!exists("csv")) csv = 'docs/figures/fig4.csv'
if (!exists("outdir")) outdir = 'docs/figures'
if (!exists("L")) L = 32.8
if (!exists("R")) R = 6.0
set datafile separator ','
set datafile columnheaders
sel(x) = (strcol("status") eq "ok" && strcol("layout") eq "side" && strcol("field") eq "rotating" \
          && strcol("coupling") eq "on") ? x : NaN
stats csv using (sel(column("pred_par") * column("sep_mid")**2 / column("U_inf"))) nooutput
C28 = STATS_mean
stats csv using (sel(column("pred_perp") * column("sep_mid")**2 / column("U_inf"))) nooutput
C29 = STATS_mean
stats csv using (sel(column("U_perp") / column("U_inf"))) nooutput
ymax = 1.2 * STATS_max
far = 1.5 * (2 * R + L + 0.2) / L
h_of = 'column("sep_mid") / L'

set terminal pngcairo size 1200,480 font ',11'
set output outdir . '/fig4.png'
set multiplot layout 1,2 title 'Two swimmers side by side, rotating field (26) (Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a; full FCM)'
set grid
set xlabel 'h / L'
set key bottom right
set title '(a) speeds'
set ylabel 'U / U_{/Symbol \245}'
set xrange [0:*]
set yrange [*:1.01]
plot csv using (sel(@h_of)):(sel(column("U0") / column("U_inf"))) w lp pt 7 ps 1.0 lc rgb '#2ca02c' t 'swimmer at -h/2', \
     csv using (sel(@h_of)):(sel(column("U1") / column("U_inf"))) w lp pt 6 ps 1.5 lc rgb '#9467bd' t 'swimmer at +h/2', \
     1 lc rgb '#888888' dt 3 t 'isolated'
set title '(b) precession and repulsion'
set ylabel 'U / U_{/Symbol \245}'
set key top right
set yrange [0:ymax]
set arrow 1 from far, graph 0 to far, graph 1 nohead dt 3 lc rgb '#888888'
plot csv using (sel(@h_of)):(sel(column("U_perp") / column("U_inf"))) w lp pt 5 ps 0.9 lc rgb '#ff7f0e' t 'U_{/Symbol \136}', \
     csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'U_{/Symbol \174\174}', \
     [x=0.3:*] C29 / (x * L)**2 lc rgb '#ff7f0e' dt 3 lw 2 t '(29)', \
     [x=0.3:*] C28 / (x * L)**2 lc rgb '#1f77b4' dt 2 lw 1.5 t '(28)'
unset multiplot

set output outdir . '/fig5.png'
set terminal pngcairo size 700,520 font ',11'
set title 'Fig. 5: precession and repulsion, side by side, rotating field'
set logscale xy
set xrange [0.3:10]
set yrange [*:*]
set format y '10^{%T}'
set key bottom left
plot csv using (sel(@h_of)):(sel(column("U_perp") / column("U_inf"))) w lp pt 5 ps 0.9 lc rgb '#ff7f0e' t 'U_{/Symbol \136}', \
     csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'U_{/Symbol \174\174}', \
     [x=0.3:8] C29 / (x * L)**2 lc rgb '#ff7f0e' dt 3 lw 2 t '(29): h^{-2}', \
     [x=0.3:8] C28 / (x * L)**2 lc rgb '#1f77b4' dt 2 lw 1.5 t '(28): h^{-2}'
