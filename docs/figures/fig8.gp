# Fig. 8 of Keaveny & Maxey (2008): planar pairs with and without the
# magnetic forces between the swimmers. Written by examples/fig8_no_magnetic;
# to redraw:
#   gnuplot -e "csv='docs/figures/fig8.csv'; csv2='docs/figures/fig2.csv'; csv7='docs/figures/fig7.csv'; outdir='docs/figures'" docs/figures/fig8.gp
# (a) side-by-side repulsion / U_inf against h / L; (b) the front and rear
# speeds / U_inf one behind the other against d / L. Solid lines and circles:
# with the inter-swimmer magnetic forces (fig2.csv, fig7.csv); dashed lines and
# triangles: without them (fig8.csv), as in the paper.
if (!exists("csv")) csv = 'docs/figures/fig8.csv'
if (!exists("csv2")) csv2 = 'docs/figures/fig2.csv'
if (!exists("csv7")) csv7 = 'docs/figures/fig7.csv'
if (!exists("outdir")) outdir = 'docs/figures'
if (!exists("L")) L = 32.8
set datafile separator ','
set datafile columnheaders
sel(lay, cpl, x) = (strcol("status") eq "ok" && strcol("layout") eq lay && strcol("field") eq "planar" \
                    && strcol("coupling") eq cpl) ? x : NaN
s_of = 'column("sep_mid") / L'

set terminal pngcairo size 1200,500 font ',11'
set output outdir . '/fig8.png'
set multiplot layout 1,2 title 'Planar pairs with (solid) and without (dashed) the magnetic forces between the swimmers'
set grid
set title '(a) side by side: repulsion'
set xlabel 'h / L'
set ylabel 'U_{/Symbol \174\174} / U_{/Symbol \245}'
set key top right
set xrange [0.3:2.5]
set yrange [0:*]
plot csv2 using (sel("side", "on", @s_of)):(sel("side", "on", column("U_par") / column("U_inf"))) w lp pt 7 ps 1.0 lc rgb '#1f77b4' t 'with', \
     csv using (sel("side", "off", @s_of)):(sel("side", "off", column("U_par") / column("U_inf"))) w lp pt 9 ps 1.2 dt 2 lc rgb '#d62728' t 'without'
set title '(b) one behind the other: speeds'
set xlabel 'd / L'
set ylabel 'U / U_{/Symbol \245}'
set xrange [1:*]
set yrange [*:*]
plot csv7 using (sel("consecutive", "on", @s_of)):(sel("consecutive", "on", column("U1") / column("U_inf"))) w lp pt 7 ps 1.0 lc rgb '#1f77b4' t 'rear, with', \
     csv7 using (sel("consecutive", "on", @s_of)):(sel("consecutive", "on", column("U0") / column("U_inf"))) w lp pt 7 ps 1.0 lc rgb '#2ca02c' t 'front, with', \
     csv using (sel("consecutive", "off", @s_of)):(sel("consecutive", "off", column("U1") / column("U_inf"))) w lp pt 9 ps 1.2 dt 2 lc rgb '#d62728' t 'rear, without', \
     csv using (sel("consecutive", "off", @s_of)):(sel("consecutive", "off", column("U0") / column("U_inf"))) w lp pt 9 ps 1.2 dt 2 lc rgb '#ff7f0e' t 'front, without', \
     1 lc rgb '#888888' dt 3 t 'isolated'
unset multiplot
