# Fig. 1 of Keaveny & Maxey (2008): scaled speed U = V/(L omega) of one swimmer
# against the sperm number Sp; planar field (23), Mn = 16, h0 = 1.16, R/L = 0.129,
# N = 15. Squares: FCM monopoles only; crosses: full FCM (as in the paper).
# The inset shows the same data on log-log axes against the powers Sp^4 and
# Sp^-8 that the ends of the curve should follow (docs/figures/fig1.md).
# Run by examples/fig1_speed_vs_sp as
#   gnuplot -e "csv='docs/figures/fig1.csv'; out='docs/figures/fig1.png'" docs/figures/fig1.gp
# CSV columns: Sp,level,U,periods,converged,wall_s,steps_per_period,status
if (!exists("csv")) csv = 'docs/figures/fig1.csv'
if (!exists("out")) out = 'docs/figures/fig1.png'
set terminal pngcairo size 960,640 font ",12"
set output out
set datafile separator ','

# U of the converged points of one level; other rows give NaN (not drawn).
ok(lev) = (strcol(2) eq lev && strcol(8) eq 'ok' && column(5) == 1) ? column(3) : NaN
# Points that ran but did not converge within the period limit.
nc(lev) = (strcol(2) eq lev && strcol(8) eq 'ok' && column(5) != 1) ? column(3) : NaN
ncany(dummy) = (strcol(8) eq 'ok' && column(5) != 1) ? 1 : 0
stats csv using (ncany(0)) every ::1 nooutput
n_nc = STATS_sum
# the reference powers run parallel to the curve, a factor 3 below its first
# and its last forces-only point
stats csv using 1:(ok('forces')) every ::1 nooutput
sp_lo = STATS_min_x
sp_hi = STATS_max_x
stats csv using (column(1) == sp_lo ? ok('forces') : NaN) every ::1 nooutput
u_lo = STATS_max
stats csv using (column(1) == sp_hi ? ok('forces') : NaN) every ::1 nooutput
u_hi = STATS_max

# the largest sample of each curve, labelled
stats csv using 1:(ok('forces')) every ::1 nooutput
pk_f = STATS_max_y
pk_f_sp = STATS_pos_max_y
stats csv using 1:(ok('full')) every ::1 nooutput
pk_u = STATS_max_y
pk_u_sp = STATS_pos_max_y

set multiplot
set label 1 sprintf("%.5f at S_p = %g", pk_f, pk_f_sp) at pk_f_sp, pk_f right offset -1.2,0.2 font ",10" tc rgb '#1f4e9c'
set label 2 sprintf("%.5f at S_p = %g", pk_u, pk_u_sp) at pk_u_sp + 0.55, pk_u left font ",10" tc rgb '#b22222'
set title "Single swimmer, planar field: M_n = 16, h_0 = 1.16, R/L = 0.129, N = 15"
set key at graph 0.98, graph 0.3 right top box opaque font ",11"
set grid
set xlabel "sperm number S_p (25)"
set ylabel "U = V / (L {/Symbol w}), sphere speed along -x"
set xrange [0:*]
set yrange [0:*]
set format y "%.3f"
plot csv using 1:(ok('forces')) every ::1 with linespoints lw 2 pt 5 ps 1.3 lc rgb '#1f4e9c' \
         title "FCM monopoles: V, {/Symbol W} from forces", \
     csv using 1:(ok('full')) every ::1 with linespoints lw 2 pt 2 ps 1.8 lc rgb '#b22222' \
         title "full FCM (forces, torques, stresslets)", \
     csv using 1:(nc('forces')) every ::1 with points pt 6 ps 2.2 lc rgb 'black' \
         title (n_nc > 0 ? "not converged" : ""), \
     csv using 1:(nc('full')) every ::1 with points pt 6 ps 2.2 lc rgb 'black' notitle

# inset: log-log
unset label
set origin 0.56, 0.36
set size 0.41, 0.5
unset title
set key default
set key inside bottom center nobox font ",10" samplen 3 spacing 1.3
set logscale xy
set xrange [sp_lo * 0.9 : sp_hi * 1.1]
set yrange [*:*]
set xlabel "S_p" offset 0, 0.8 font ",10"
set ylabel "U" offset 2.5, 0 font ",10"
set format y "10^{%L}"
set xtics (1, 2, 3, 5, 8, 12) font ",10"
set ytics font ",10"
set object 1 rectangle from graph 0, 0 to graph 1, 1 behind fc rgb 'white' fillstyle solid
plot csv using 1:(ok('forces')) every ::1 with linespoints lw 1.5 pt 5 ps 0.8 lc rgb '#1f4e9c' notitle, \
     csv using 1:(ok('full')) every ::1 with linespoints lw 1.5 pt 2 ps 1.0 lc rgb '#b22222' notitle, \
     [sp_lo:sp_lo * 2.2] u_lo / 3 * (x / sp_lo)**4 with lines dt 2 lw 2 lc rgb 'black' \
         title "{/:Italic S}_p^4", \
     [sp_hi / 2:sp_hi] u_hi / 3 * (x / sp_hi)**(-8) with lines dt 3 lw 2.5 lc rgb 'black' \
         title "{/:Italic S}_p^{-8}"
unset multiplot
