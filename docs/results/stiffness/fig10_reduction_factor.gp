# fig10_reduction_factor (talus report); rerun: gnuplot fig10_reduction_factor.gp
set terminal pngcairo size 1000,620 font ',11'
set output 'fig10_reduction_factor.png'
set title 'Deflector reduction factor k against the relative effective height'
set xlabel 'R_c / h (effective height / approach flow depth)'
set ylabel 'k = v_{peak} / v_{peak} without deflector, same R_c (-)'
set grid
set key below
set arrow from first 1.3, graph 0 to first 1.3, graph 1 nohead dt 2 lc rgb 'gray'
set label 'R_c/h = 1.3' at first 1.3, graph 0.95 offset 0.5,0
set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 3 lc rgb 'gray'
plot 'fig10_reduction_factor.dat' index 0 with points pt 7 ps 1.5 title 'alpha = 90 deg' noenhanced
set terminal svg size 1000,620 dynamic font ',11'
set output 'fig10_reduction_factor.svg'
replot
unset output
