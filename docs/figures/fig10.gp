# Fig. 10 of Keaveny & Maxey, Phys. Rev. E 77, 041910 (2008): the force
# dipole of the rotating (spiral) swimmer (field (26), Mn = 10, Sp = 3, h0 = 1,
# N = 15, R = 6a) over one period, from the CSV that
# examples/fig10_rotating_dipole writes:
#   build/examples/fig10_rotating_dipole         (writes and plots docs/figures)
#   gnuplot -e "csv='docs/figures/fig10.csv'; outdir='docs/figures'" docs/figures/fig10.gp
# Columns: t_over_T, GS11, GS22, GS33, GS12, GS13, GS23, GA12, GA13, GA23,
# Tfield_half (the field's torque about x over two), G in units of
# eta omega a^3, t/T the field phase omega t / 2 pi. Line styles follow the
# paper's caption: diagonal components without markers (solid 11, dashed 22,
# dotted 33), off-diagonal ones with markers (circles 12, triangles 13,
# squares 23).
if (!exists("csv")) csv = 'docs/figures/fig10.csv'
if (!exists("outdir")) outdir = 'docs/figures'
set terminal pngcairo size 900,640 font ",11" enhanced
set datafile separator ','
set grid
set xzeroaxis lt -1 lw 0.5
set xrange [0:1]
set xtics 0.1
set mxtics 2
set xlabel "t / T  (field phase {/Symbol w}t / 2{/Symbol p})"
set key outside below center horizontal box samplen 4 width 1 spacing 1.5
set bmargin 7

# period averages: the rows cover [0, T] with both ends, so the plain mean of
# all rows but the last is the trapezoid rule over the period
stats csv skip 1 using 1 nooutput
last = STATS_records - 2
stats csv skip 1 every ::0::last using 2 name "S11" nooutput
stats csv skip 1 every ::0::last using 3 name "S22" nooutput
stats csv skip 1 every ::0::last using 4 name "S33" nooutput
stats csv skip 1 every ::0::last using 5 name "S12" nooutput
stats csv skip 1 every ::0::last using 6 name "S13" nooutput
stats csv skip 1 every ::0::last using 7 name "S23" nooutput
stats csv skip 1 every ::0::last using 10 name "A23" nooutput
offmax = abs(S12_mean) > abs(S13_mean) ? abs(S12_mean) : abs(S13_mean)
offmax = offmax > abs(S23_mean) ? offmax : abs(S23_mean)

set output outdir.'/fig10_stresslet.png'
set label 1 at graph 0.02, 0.04 left front sprintf("period means: <G^S_{11}> = %.1f, <G^S_{22}> = %.1f, <G^S_{33}> = %.1f, off-diagonal |<G^S_{ij}>| < %.1g", S11_mean, S22_mean, S33_mean, 2 * offmax)
set title "Fig. 10(a): stresslet G^S (A2) of the rotating swimmer over one period"
set ylabel "G^S_{ij} / ({/Symbol h}{/Symbol w}a^3)"
plot csv skip 1 using 1:2 with lines lw 2.5 lc rgb '#1f4e9c' dt 1 title "G^S_{11}", \
     ''  skip 1 using 1:3 with lines lw 2.5 lc rgb '#c0392b' dt 2 title "G^S_{22}", \
     ''  skip 1 using 1:4 with lines lw 2.5 lc rgb '#2e8b57' dt 3 title "G^S_{33}", \
     ''  skip 1 using 1:5 with linespoints lw 1.5 lc rgb '#7d3c98' dt 1 pt 7 ps 1.0 pi 10 title "G^S_{12}", \
     ''  skip 1 using 1:6 with linespoints lw 1.5 lc rgb '#d35400' dt 2 pt 9 ps 1.1 pi 10 title "G^S_{13}", \
     ''  skip 1 using 1:7 with linespoints lw 1.5 lc rgb '#5d6d7e' dt 3 pt 5 ps 0.9 pi 10 title "G^S_{23}"

set output outdir.'/fig10_antisymmetric.png'
set label 1 at graph 0.02, 0.04 left front sprintf("G^A_{23} = %.2f (spread over the period %.1g), half the field torque about x", A23_mean, A23_max - A23_min)
set title "Fig. 10(b): antisymmetric part G^A (A3) of the rotating swimmer over one period"
set ylabel "G^A_{ij} / ({/Symbol h}{/Symbol w}a^3)"
plot csv skip 1 using 1:8 with linespoints lw 1.5 lc rgb '#7d3c98' dt 1 pt 7 ps 1.0 pi 10 title "G^A_{12}", \
     ''  skip 1 using 1:9 with linespoints lw 1.5 lc rgb '#d35400' dt 2 pt 9 ps 1.1 pi 10 title "G^A_{13}", \
     ''  skip 1 using 1:10 with lines lw 2.5 lc rgb '#1f4e9c' dt 1 title "G^A_{23}", \
     ''  skip 1 using 1:11 every 8 with points pt 6 ps 1.3 lw 1.5 lc rgb '#c0392b' \
         title "{/Symbol m}_0 ({/Symbol S}_n m_n {/Symbol \264} H)_x / 2"
