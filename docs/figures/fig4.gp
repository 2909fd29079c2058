# Figs. 4 and 5 of Keaveny & Maxey (2008): two swimmers side by side in the
# rotating field. Written by examples/fig4_side_rotating; to redraw:
#   gnuplot -e "csv='docs/figures/fig4.csv'; outdir='docs/figures'" docs/figures/fig4.gp
# fig4.png: (a) the speed / U_inf against h / L: the mean of the two swimmers
# over whole relative periods (what pairs.md reports) and each swimmer's
# Hann-weighted speed (the boxcar means of the single swimmers carry the leak
# of the drifting separation, 2 % apart near contact; pairs.md explains it);
# (b) precession U_perp and repulsion U_par / U_inf with (29) (dotted) and
# (28) (dashed). fig5.png: (b) on log-log axes. h is the sphere-sphere
# distance at the middle of each window of whole periods of the motion
# relative to the pair.
if (!exists("csv")) csv = 'docs/figures/fig4.csv'
if (!exists("outdir")) outdir = 'docs/figures'
if (!exists("L")) L = 32.8
if (!exists("R")) R = 6.0
set datafile separator ','
set datafile columnheaders
sel(x) = (strcol("status") eq "ok" && strcol("layout") eq "side" && strcol("field") eq "rotating" \
          && strcol("coupling") eq "on") ? x : NaN
h_of = 'column("sep_mid") / L'
mean2(a, b) = (column(a) + column(b)) / 2 / column("U_inf")
stats csv using (sel(column("pred_par") * column("sep_mid")**2 / column("U_inf"))) nooutput
C28 = STATS_mean
stats csv using (sel(column("pred_perp") * column("sep_mid")**2 / column("U_inf"))) nooutput
C29 = STATS_mean
stats csv using (sel(column("U_perp") / column("U_inf"))) nooutput
ymax = 1.2 * STATS_max
stats csv using (sel(column("U_inf"))) nooutput
U_inf = STATS_mean
# the nearest point (h grows down the CSV)
stats csv using (sel(@h_of)):(sel(mean2("U0", "U1"))) nooutput
near_h = STATS_min_x
near_U = STATS_min_y
stats csv using (sel(column("U_perp") / column("U_inf"))) nooutput
near_perp = STATS_max
stats csv using (sel(column("U_par") / column("U_inf"))) nooutput
near_par = STATS_max
# largest relative difference of the two swimmers' speeds, Hann and boxcar
stats csv using (sel(abs(column("U1_hann") - column("U0_hann")) * 2 / (column("U0_hann") + column("U1_hann")))) nooutput
gap_hann = STATS_max
stats csv using (sel(abs(column("U1") - column("U0")) * 2 / (column("U0") + column("U1")))) nooutput
gap_box = STATS_max
far = 1.5 * (2 * R + L + 0.2) / L

set terminal pngcairo size 1250,520 font ',11'
set output outdir . '/fig4.png'
set multiplot layout 1,2 title 'Two swimmers side by side, rotating field (26) (Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a; full FCM)'
set grid
set xlabel 'h / L (h: sphere-sphere distance at mid-window, L = 32.8a)'
set xrange [0:*]

set title sprintf("(a) speed along -x; isolated swimmer U_{/Symbol \\245} = %.5f L{/Symbol w}", U_inf)
set ylabel 'U / U_{/Symbol \245}'
set yrange [0.75:1.01]
set key at graph 0.97, graph 0.55 right bottom box opaque font ',10'
set label 1 sprintf("%.3f at h = %.2f L", near_U, near_h) at near_h, near_U offset 1.2,0.5 font ',10'
set label 2 sprintf("The two swimmers' speeds are equal by symmetry: Hann-weighted\nthey differ by at most %.2f %%, plain whole-period means by %.1f %%\n(the drift of h leaks into the plain means of each swimmer)", 100 * gap_hann, 100 * gap_box) \
    at graph 0.97, graph 0.12 right font ',9'
plot csv using (sel(@h_of)):(sel(mean2("U0", "U1"))) w lp pt 7 ps 0.8 lw 2 lc rgb '#1f77b4' t 'mean of the two, whole periods', \
     csv using (sel(@h_of)):(sel(column("U0_hann") / column("U_inf"))) w p pt 2 ps 1.3 lc rgb '#2ca02c' t 'swimmer at -h/2, Hann window', \
     csv using (sel(@h_of)):(sel(column("U1_hann") / column("U_inf"))) w p pt 6 ps 1.5 lc rgb '#9467bd' t 'swimmer at +h/2, Hann window', \
     1 lc rgb '#888888' dt 3 t 'isolated swimmer'
unset label

set title '(b) precession U_{/Symbol \136} and repulsion U_{/Symbol \174\174} of the pair'
set ylabel 'U_{/Symbol \136}, U_{/Symbol \174\174} / U_{/Symbol \245}'
set key default
set key top right box opaque font ',10'
set yrange [0:ymax]
set arrow 1 from far, graph 0 to far, graph 1 nohead dt 3 lc rgb '#888888'
set label 3 '1.5 (2R + L + l)' at far, graph 0.93 offset 0.5,0 font ',9' tc rgb '#555555'
set label 4 sprintf("%.2f", near_perp) at near_h, near_perp offset 1.2,0 font ',10' tc rgb '#ff7f0e'
set label 5 sprintf("%.3f", near_par) at near_h, near_par offset 2.5,0.4 font ',10' tc rgb '#1f77b4'
plot csv using (sel(@h_of)):(sel(column("U_perp") / column("U_inf"))) w lp pt 5 ps 0.9 lc rgb '#ff7f0e' t 'U_{/Symbol \136}, precession (measured)', \
     csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'U_{/Symbol \174\174}, repulsion (measured)', \
     [x=0.3:*] C29 / (x * L)**2 lc rgb '#ff7f0e' dt 3 lw 2 t 'far field (29)', \
     [x=0.3:*] C28 / (x * L)**2 lc rgb '#1f77b4' dt 2 lw 1.5 t 'far field (28)'
unset multiplot
unset label
unset arrow

set output outdir . '/fig5.png'
set terminal pngcairo size 700,520 font ',11'
set title "Fig. 5: precession and repulsion, side by side, rotating field (26)\n(Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a; full FCM)"
set logscale xy
set xrange [0.3:10]
set yrange [*:*]
set format y '10^{%T}'
set xtics (0.3, 0.5, 1, 2, 3, 5, 10)
set key default
set key bottom left box opaque
plot csv using (sel(@h_of)):(sel(column("U_perp") / column("U_inf"))) w lp pt 5 ps 0.9 lc rgb '#ff7f0e' t 'U_{/Symbol \136}, precession (measured)', \
     csv using (sel(@h_of)):(sel(column("U_par") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#1f77b4' t 'U_{/Symbol \174\174}, repulsion (measured)', \
     [x=0.3:8] C29 / (x * L)**2 lc rgb '#ff7f0e' dt 3 lw 2 t 'far field (29): h^{-2}', \
     [x=0.3:8] C28 / (x * L)**2 lc rgb '#1f77b4' dt 2 lw 1.5 t 'far field (28): h^{-2}'
