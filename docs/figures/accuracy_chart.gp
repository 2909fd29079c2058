# The isolated planar swimmer's speed U: (a) the numerical error of each FCM
# level, against that level's own converged reference, as a function of the
# CPU time per field period; (b) the differences of model and domain, signed:
# the forces and torques levels against the full level, and periodic boxes
# against the unbounded fluid. From accuracy_chart.csv (the runs),
# accuracy_chart_reference.csv (each level's reference at fixed T/4000 and
# its check at T/2000) and, when present, accuracy_chart_periodic.csv.
# Usage: gnuplot -e "dir='docs/figures'" docs/figures/accuracy_chart.gp
if (!exists("dir")) dir = "docs/figures"
f = dir."/accuracy_chart.csv"
fr = dir."/accuracy_chart_reference.csv"
if (system("test -f ".fr." && echo 1 || echo 0") ne "1") {
  print "accuracy_chart.gp: ".fr." is missing (accuracy_chart --reference-only writes it)"
  exit status 1
}
set terminal pngcairo size 1500,720 font ",11"
set output dir."/accuracy_chart.png"
set datafile separator ","
fp = dir."/accuracy_chart_periodic.csv"
has_p = system("test -f ".fp." && echo 1 || echo 0") eq "1"

# each level's reference (T/4000) and its check (T/2000)
refU(l, c) = (strcol(1) eq l && strcol(2) eq c) ? column(5) : NaN
stats fr using (refU("forces", "dt=T/4000")) every ::1 nooutput
R_forces = STATS_max
stats fr using (refU("torques", "dt=T/4000")) every ::1 nooutput
R_torques = STATS_max
stats fr using (refU("full", "dt=T/4000")) every ::1 nooutput
R_full = STATS_max
stats fr using (refU("full", "dt=T/2000")) every ::1 nooutput
C_full = STATS_max
stats fr using (refU("forces", "dt=T/2000")) every ::1 nooutput
C_forces = STATS_max
stats fr using (refU("torques", "dt=T/2000")) every ::1 nooutput
C_torques = STATS_max
# the references' own uncertainty: their change at twice the step
unc = abs(C_full - R_full) / R_full
unc = abs(C_forces - R_forces) / R_forces > unc ? abs(C_forces - R_forces) / R_forces : unc
unc = abs(C_torques - R_torques) / R_torques > unc ? abs(C_torques - R_torques) / R_torques : unc
Rof(l) = l eq "forces" ? R_forces : l eq "torques" ? R_torques : R_full

# (a): rows of one level, method and control kind ("tol" or "dt")
pick(l, m, k) = (strcol(1) eq l && strcol(2) eq m && strcol(3)[1:strlen(k)] eq k)
err(l) = (column(6) - Rof(l)) / Rof(l)
lab(s) = s[1:3] eq "tol" ? "tol ".(s[5:*] eq "0.0001" ? "1e-04" : s[5:*]) : s[4:*]
cF = "#1f77b4"
cT = "#2ca02c"
cU = "#d62728"

# (b): signed differences of model and domain, one bar each
set print $B
print sprintf("%d\t%.6f\tforces level\\nvs full\t0", 0, 100 * (R_forces / R_full - 1))
print sprintf("%d\t%.6f\tforces + torques\\nvs full\t0", 1, 100 * (R_torques / R_full - 1))
unset print
n_b = 2
if (has_p) {
  # box side, grid_tol, CPU s per period, U, U unbounded, last-period change
  stats fp using 2 every ::1 nooutput
  n_p = STATS_records
  do for [k = 1:n_p] {
    stats fp using 2 every ::k::k nooutput
    bx = STATS_max
    stats fp using 3 every ::k::k nooutput
    gt = STATS_max
    stats fp using 5 every ::k::k nooutput
    cpu = STATS_max
    stats fp using ($6 / $8 - 1) every ::k::k nooutput
    d = STATS_max
    stats fp using 10 every ::k::k nooutput
    ch = STATS_max
    set print $B append
    print sprintf("%d\t%.6f\tbox %g L,\\ngrid tol %g\\nvs unbounded\\n(%.0f s/T)\t%d", \
                  n_b, 100 * d, bx, gt, cpu, ch > 1e-3 ? 1 : 0)
    unset print
    if (ch > 1e-3) { unsettled_x = n_b; unsettled_ch = ch; unsettled_d = 100 * d }
    n_b = n_b + 1
  }
}

set multiplot title "Speed against accuracy: the isolated planar swimmer (Mn = 10, Sp = 3, h_0 = 1, N = 15, R = 6a; unbounded fluid unless a box is named)"

set origin 0, 0
set size 0.6, 0.95
set title "(a) numerical error of each level, against its own converged reference\n(fixed steps of T/4000; labels: adaptive tolerance or fixed step)"
set logscale xy
set grid
set format x "10^{%T}"
set format y "10^{%T}"
set xrange [0.05:2e4]
set yrange [1e-6:3e-3]
set xlabel "CPU time per field period (s, one core)"
set ylabel "|U - U_{ref}| / U_{ref}   (U_{ref}: the same level at T/4000)"
set key top right box opaque font ",10"
set arrow 1 from 1907.6, unc to 1907.6, unc / 2.5 head filled size screen 0.008,25 lc rgb cF
set arrow 2 from 3050.8, unc to 3050.8, unc / 2.5 head filled size screen 0.008,25 lc rgb cT
set arrow 3 from 3898.0, unc to 3898.0, unc / 2.5 head filled size screen 0.008,25 lc rgb cU
set label 10 sprintf("explicit scheme, 2e7 steps per period (CPU time\nscaled from 5000 steps): its time error is below\nwhat the T/4000 references resolve, %.1e (arrows)", unc) \
    at 900, unc * 4 center font ",9"
plot f using (pick("forces", "implicit", "tol") ? $5 : NaN):(abs(err("forces"))) with linespoints pt 5 ps 1.3 lw 1.5 lc rgb cF title "forces level, adaptive steps", \
     f using (pick("forces", "implicit", "dt") ? $5 : NaN):(abs(err("forces"))) with linespoints pt 4 ps 1.5 lw 1.5 dt 2 lc rgb cF title "forces level, fixed steps", \
     f using (pick("torques", "implicit", "tol") ? $5 : NaN):(abs(err("torques"))) with linespoints pt 7 ps 1.3 lw 1.5 lc rgb cT title "forces + torques, adaptive", \
     f using (pick("torques", "implicit", "dt") ? $5 : NaN):(abs(err("torques"))) with linespoints pt 6 ps 1.5 lw 1.5 dt 2 lc rgb cT title "forces + torques, fixed", \
     f using (pick("full", "implicit", "tol") ? $5 : NaN):(abs(err("full"))) with linespoints pt 9 ps 1.5 lw 1.5 lc rgb cU title "full, adaptive", \
     f using (pick("full", "implicit", "dt") ? $5 : NaN):(abs(err("full"))) with linespoints pt 8 ps 1.6 lw 1.5 dt 2 lc rgb cU title "full, fixed", \
     f using (pick("forces", "implicit", "") ? $5 : NaN):(abs(err("forces"))):(lab(strcol(3))) with labels right offset -1.2,0 font ",9" tc rgb cF notitle, \
     f using (pick("full", "implicit", "") ? $5 : NaN):(abs(err("full"))):(lab(strcol(3))) with labels left offset 1.2,0 font ",9" tc rgb cU notitle, \
     f using (pick("forces", "explicit", "") ? $5 : NaN):(unc) with points pt 4 ps 1.8 lc rgb cF notitle, \
     f using (pick("torques", "explicit", "") ? $5 : NaN):(unc) with points pt 6 ps 1.8 lc rgb cT notitle, \
     f using (pick("full", "explicit", "") ? $5 : NaN):(unc) with points pt 8 ps 1.8 lc rgb cU notitle
unset arrow
unset label

set datafile separator tab
set origin 0.6, 0
set size 0.4, 0.95
set title "(b) differences of model and domain, signed\n(levels: their T/4000 references; boxes: forces + torques,\nadaptive tol 1e-4, against the unbounded run at the same tol)"
unset logscale
set format x "%g"
set format y "%+.0f %%"
set xrange [-0.6:n_b - 0.4]
set yrange [-8:8]
set xtics () 
set xtics rotate by 0 font ",8" offset 0,0.3
set ylabel "(U - U_{compared}) / U_{compared}"
set xlabel ""
set grid ytics
set key top right box opaque font ",10"
set style fill solid 0.6 border -1
set boxwidth 0.6
set xzeroaxis lt -1
set bmargin 6
if (exists("unsettled_x")) {
  set label 20 sprintf("not settled: U changed by %.1e\nover its last period", unsettled_ch) \
      at unsettled_x, unsettled_d + 3 center font ",9" tc rgb "#555555"
  set arrow 21 from unsettled_x, unsettled_d + 2.3 to unsettled_x, unsettled_d + 1 head filled size screen 0.008,25 lc rgb "#555555"
}
plot $B using 1:($4 == 0 ? $2 : NaN):xtic(3) with boxes lc rgb "#9467bd" title "settled", \
     $B using 1:($4 == 1 ? $2 : NaN) with boxes fs pattern 4 border lc rgb "#7f7f7f" lc rgb "#7f7f7f" title "not settled", \
     $B using 1:($2 >= 0 ? $2 : NaN):(sprintf("%+.2f %%", $2)) with labels offset 0, char 0.8 font ",10" notitle, \
     $B using 1:($2 < 0 ? $2 : NaN):(sprintf("%+.2f %%", $2)) with labels offset 0, char -0.8 font ",10" notitle
unset multiplot
