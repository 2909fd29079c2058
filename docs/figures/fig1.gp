# Fig. 1 of Keaveny & Maxey (2008): scaled speed U = V/(L omega) of one swimmer
# against the sperm number Sp; planar field (23), Mn = 16, h0 = 1.16, R/L = 0.129,
# N = 15. Squares: FCM monopoles only; crosses: full FCM (as in the paper).
# Written by examples/fig1_speed_vs_sp, which runs
#   gnuplot -e "csv='docs/figures/fig1.csv'; out='docs/figures/fig1.png'" docs/figures/fig1.gp
# CSV columns: Sp,level,U,periods,converged,wall_s,steps_per_period,status
if (!exists("csv")) csv = 'docs/figures/fig1.csv'
if (!exists("out")) out = 'docs/figures/fig1.png'
set terminal pngcairo size 900,620 font ",12"
set output out
set datafile separator ','
set key top right box opaque
set grid
set xlabel "S_p"
set ylabel "U = V / (L {/Symbol w})"
set title "Single swimmer, planar field: M_n = 16, h_0 = 1.16, R/L = 0.129, N = 15"
set xrange [0:*]
set yrange [0:*]
set format y "%.3f"
# U of the converged points of one level; other rows give NaN (not drawn).
ok(lev) = (strcol(2) eq lev && strcol(8) eq 'ok' && column(5) == 1) ? column(3) : NaN
# Points that ran but did not converge within the period limit.
nc(lev) = (strcol(2) eq lev && strcol(8) eq 'ok' && column(5) != 1) ? column(3) : NaN
plot csv using 1:(ok('forces')) every ::1 with linespoints lw 2 pt 5 ps 1.3 lc rgb '#1f4e9c' \
         title "FCM monopoles only", \
     csv using 1:(ok('full')) every ::1 with linespoints lw 2 pt 2 ps 1.8 lc rgb '#b22222' \
         title "full FCM (forces, torques, stresslets)", \
     csv using 1:(nc('forces')) every ::1 with points pt 6 ps 2.2 lc rgb 'black' \
         title "not converged", \
     csv using 1:(nc('full')) every ::1 with points pt 6 ps 2.2 lc rgb 'black' notitle
