# Fig. 7 of Keaveny & Maxey (2008): two swimmers one behind the other
# (separation (d, 0, 0); the pair swims towards -x, so the swimmer at smaller x
# is in front). Written by examples/fig7_consecutive; to redraw:
#   gnuplot -e "csv='docs/figures/fig7.csv'; outdir='docs/figures'" docs/figures/fig7.gp
# (a) front and rear speeds / U_inf against d / L, planar (23) and rotating (26)
# field; (b) U_rear - U_front on log-log axes with twice |(30)| (dashed).
if (!exists("csv")) csv = 'docs/figures/fig7.csv'
if (!exists("outdir")) outdir = 'docs/figures'
if (!exists("L")) L = 32.8
set datafile separator ','
set datafile columnheaders
selp(x) = (strcol("status") eq "ok" && strcol("layout") eq "consecutive" && strcol("field") eq "planar" \
           && strcol("coupling") eq "on") ? x : NaN
selr(x) = (strcol("status") eq "ok" && strcol("layout") eq "consecutive" && strcol("field") eq "rotating" \
           && strcol("coupling") eq "on") ? x : NaN
stats csv using (selp(column("pred_diff") * column("sep_mid")**2 / column("U_inf"))) nooutput
C30p = STATS_mean
stats csv using (selr(column("pred_diff") * column("sep_mid")**2 / column("U_inf"))) nooutput
C30r = STATS_mean
d_of = 'column("sep_mid") / L'
diff = '(column("U1") - column("U0")) / column("U_inf")'

set terminal pngcairo size 1200,500 font ',11'
set output outdir . '/fig7.png'
set multiplot layout 1,2 title 'Two swimmers one behind the other (Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a; full FCM)'
set grid
set xlabel 'd / L'
set title '(a) speeds'
set ylabel 'U / U_{/Symbol \245}'
set key top right
set xrange [1:*]
plot csv using (selp(@d_of)):(selp(column("U1") / column("U_inf"))) w lp pt 7 ps 0.9 lc rgb '#d62728' t 'planar, rear', \
     csv using (selp(@d_of)):(selp(column("U0") / column("U_inf"))) w lp pt 5 ps 0.9 lc rgb '#1f77b4' t 'planar, front', \
     csv using (selp(@d_of)):(selp(0.5 * (column("U0") + column("U1")) / column("U_inf"))) w l dt 2 lw 1.5 lc rgb '#444444' t 'planar, mean', \
     csv using (selr(@d_of)):(selr(column("U1") / column("U_inf"))) w lp pt 6 ps 1.1 lc rgb '#ff7f0e' t 'rotating, rear', \
     csv using (selr(@d_of)):(selr(column("U0") / column("U_inf"))) w lp pt 4 ps 1.1 lc rgb '#2ca02c' t 'rotating, front', \
     csv using (selr(@d_of)):(selr(0.5 * (column("U0") + column("U1")) / column("U_inf"))) w l dt 4 lc rgb '#888800' t 'rotating, mean', \
     1 lc rgb '#888888' dt 3 t 'isolated'
set title '(b) speed difference, log-log'
set ylabel '(U_{rear} - U_{front}) / U_{/Symbol \245}'
set logscale xy
set xrange [1:10]
set format y '10^{%T}'
set key bottom left
set arrow 1 from 2.5, graph 0 to 2.5, graph 1 nohead dt 3 lc rgb '#888888'
plot csv using (selp(@d_of)):(selp(@diff)) w lp pt 7 ps 0.9 lc rgb '#d62728' t 'planar', \
     csv using (selr(@d_of)):(selr(@diff)) w lp pt 6 ps 1.1 lc rgb '#ff7f0e' t 'rotating', \
     [x=1:10] C30p / (x * L)**2 lc rgb '#d62728' dt 2 lw 1.5 t 'planar, 2|(30)|', \
     [x=1:10] C30r / (x * L)**2 lc rgb '#ff7f0e' dt 2 lw 1.5 t 'rotating, 2|(30)|'
unset multiplot
