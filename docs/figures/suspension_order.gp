# A suspension of swimmers period by period (examples/suspension; the columns
# are described in docs/suspension.md). One or more runs overlaid:
#   gnuplot -e "csv='a.csv b.csv'; labels='dilute dense'; png='out.png'" \
#     docs/figures/suspension_order.gp
# csv: space-separated CSV files; labels: one word per file (underscores
# print as spaces); title: the chart's heading; swirl, swirl_labels: the
# files (and labels) of panel (i), the turn about x (default csv, labels).
if (!exists("csv")) csv = 'suspension.csv'
if (!exists("labels")) labels = ''
if (!exists("png")) png = 'suspension_order.png'
if (!exists("title")) title = 'Suspension of magnetic swimmers (Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a)'
n = words(csv)
if (!exists("swirl")) swirl = csv
if (!exists("swirl_labels")) swirl_labels = labels
label(i) = (words(labels) >= i) ? system("echo '" . word(labels, i) . "' | tr _ ' '") : word(csv, i)
set datafile separator ','
set datafile columnheaders
set datafile missing 'nan'
colour(i) = word('#1f77b4 #d62728 #2ca02c #9467bd #ff7f0e #17becf', (i - 1) % 6 + 1)
t = '(column("t_over_T"))'
r2d = 180 / pi

set terminal pngcairo size 1300,1850 font ',11'
set output png
set multiplot layout 5,2 title title
set grid
set key bottom right
set xlabel 't / T (field periods)'
set xrange [0:*]

set title '(a) orientational order of the mean body axes'
set ylabel 'order parameter'
set yrange [*:1.002]
plot for [i=1:n] word(csv, i) using @t:"polar" w lp pt 7 ps 0.5 lc rgb colour(i) t label(i) . ': polar |<b>|', \
     for [i=1:n] word(csv, i) using @t:"nematic" w l dt 2 lw 1.5 lc rgb colour(i) t label(i) . ': nematic S'

set title '(b) tilt of the suspension''s mean axis from the field axis -x'
set ylabel 'tilt (degrees)'
set yrange [0:*]
set key top right
plot for [i=1:n] word(csv, i) using @t:"tilt_deg" w lp pt 7 ps 0.5 lc rgb colour(i) t label(i)

set title '(c) speed along the own axis, over the isolated swimmer''s'
set ylabel 'U / U_{isolated}'
set yrange [*:*]
set key bottom right
plot for [i=1:n] word(csv, i) using @t:(column("U_mean") / column("U_iso")) w lp pt 7 ps 0.5 lc rgb colour(i) t label(i) . ': mean', \
     for [i=1:n] word(csv, i) using @t:(column("U_min") / column("U_iso")) w l dt 3 lc rgb colour(i) t label(i) . ': slowest, fastest', \
     for [i=1:n] word(csv, i) using @t:(column("U_max") / column("U_iso")) w l dt 3 lc rgb colour(i) notitle, \
     1 lc rgb '#888888' dt 2 t 'isolated swimmer'

set title '(d) spread of the speeds and sideways drift, over U_{isolated}'
set ylabel 'speed / U_{isolated}'
set logscale y
set format y '10^{%T}'
# the isolated swimmer's drift decays to rounding: the axis stops at 1e-4;
# the decades above 10 hold the key
set yrange [1e-4:1e7]
set key top right
plot for [i=1:n] word(csv, i) using @t:(column("U_std") / column("U_iso")) w lp pt 7 ps 0.5 lc rgb colour(i) t label(i) . ': std of U', \
     for [i=1:n] word(csv, i) using @t:(column("drift_mean") / column("U_iso")) w l dt 2 lw 1.5 lc rgb colour(i) t label(i) . ': mean sideways drift', \
     for [i=1:n] word(csv, i) using @t:(sqrt(column("centroid_vy")**2 + column("centroid_vz")**2) / column("U_iso")) w l dt 3 lw 1.5 lc rgb colour(i) t label(i) . ': drift of the centroid', \
     word(csv, 1) using @t:(column("drift_iso") / column("U_iso")) w l lc rgb '#888888' dt 2 t 'isolated swimmer''s drift'
unset logscale y
unset format y
set yrange [*:*]
set key noopaque

set title '(e) tail beat amplitude over the isolated swimmer''s'
set ylabel 'A / A_{isolated}'
set key bottom right
plot for [i=1:n] word(csv, i) using @t:"beat_ratio_mean" w lp pt 7 ps 0.5 lc rgb colour(i) t label(i) . ': mean', \
     for [i=1:n] word(csv, i) using @t:"beat_ratio_min" w l dt 3 lc rgb colour(i) t label(i) . ': smallest, largest', \
     for [i=1:n] word(csv, i) using @t:"beat_ratio_max" w l dt 3 lc rgb colour(i) notitle, \
     1 lc rgb '#888888' dt 2 t 'isolated swimmer'

set title '(f) spread of the beat phases (rms phase difference)'
set ylabel 'degrees'
set logscale y
set key top right
# for small differences 1 - <cos dphi> = <dphi^2> / 2
plot for [i=1:n] word(csv, i) using @t:(column("dphi_rms") * r2d) w lp pt 7 ps 0.5 lc rgb colour(i) t label(i) . ': against the isolated swimmer', \
     for [i=1:n] word(csv, i) using @t:(sqrt(2 * (1 - column("lock_nb"))) * r2d) w l dt 2 lw 1.5 lc rgb colour(i) t label(i) . ': neighbour pairs', \
     for [i=1:n] word(csv, i) using @t:(sqrt(2 * (1 - column("lock_all"))) * r2d) w l dt 3 lw 1.5 lc rgb colour(i) t label(i) . ': all pairs'
unset logscale y

set title '(g) structure: mean nearest-neighbour distance and radius of gyration'
set ylabel 'distance / L'
set key center right
plot for [i=1:n] word(csv, i) using @t:"nn_mean" w lp pt 7 ps 0.5 lc rgb colour(i) t label(i) . ': nearest neighbour', \
     for [i=1:n] word(csv, i) using @t:"rg" w l dt 2 lw 1.5 lc rgb colour(i) t label(i) . ': radius of gyration'

set title '(h) closest approach: smallest surface gap between two swimmers'
set ylabel 'gap / a'
set yrange [0:*]
plot for [i=1:n] word(csv, i) using @t:"min_gap" w lp pt 7 ps 0.5 lc rgb colour(i) t label(i)

set title '(i) turn of the suspension about the field axis x in each period' . (swirl ne csv ? ' (repeat runs)' : '')
set ylabel 'degrees per period (+: from +y to +z)'
set yrange [*:*]
set key top right
slabel(i) = (words(swirl_labels) >= i) ? system("echo '" . word(swirl_labels, i) . "' | tr _ ' '") : word(swirl, i)
plot for [i=1:words(swirl)] word(swirl, i) using @t:"swirl_deg" w lp pt 7 ps 0.5 lc rgb colour(i + n - words(swirl)) t slabel(i), \
     0 lc rgb '#888888' dt 2 notitle

set title '(j) cost: CPU seconds of each period'
set ylabel 'CPU s'
set yrange [0:*]
plot for [i=1:n] word(csv, i) using @t:(column("period") > 0 ? column("cpu_s") : NaN) w lp pt 7 ps 0.5 lc rgb colour(i) t label(i)
unset multiplot
