# fig6_energy_ratio (talus report); rerun: gnuplot fig6_energy_ratio.gp
set terminal pngcairo size 1000,620 font ',11'
set output 'fig6_energy_ratio.png'
set title 'Kinetic energy in region U relative to the control with the same R_c'
set xlabel 'time after gate removal t (s)'
set ylabel 'E / E_c (translational kinetic energy in U)'
set grid
set key below
set yrange [0:*]
set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'gray'
plot 'fig6_energy_ratio.dat' index 0 with lines lw 2 title 'A90-L07-H07_kn1e7 (alpha = 90 deg, R_c = 65.9 mm)' noenhanced, \
     'fig6_energy_ratio.dat' index 1 with lines lw 2 title 'A90-L07-H07_kn1e6 (alpha = 90 deg, R_c = 65.9 mm)' noenhanced
set terminal svg size 1000,620 dynamic font ',11'
set output 'fig6_energy_ratio.svg'
replot
unset output
