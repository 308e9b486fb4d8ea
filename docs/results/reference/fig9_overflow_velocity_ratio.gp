# fig9_overflow_velocity_ratio (talus report); rerun: gnuplot fig9_overflow_velocity_ratio.gp
set terminal pngcairo size 1000,620 font ',11'
set output 'fig9_overflow_velocity_ratio.png'
set title 'Peak overflow velocity against the control as tall as the structure''s highest point'
set xlabel 'L / h (deflector horizontal length / approach flow depth)'
set ylabel 'v_{peak} / v_{peak,control} (-)'
set grid
set key below
set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'gray'
plot 'fig9_overflow_velocity_ratio.dat' index 0 with linespoints title 'alpha = 30 deg' noenhanced, \
     'fig9_overflow_velocity_ratio.dat' index 1 with linespoints title 'alpha = 45 deg' noenhanced, \
     'fig9_overflow_velocity_ratio.dat' index 2 with linespoints title 'alpha = 60 deg' noenhanced, \
     'fig9_overflow_velocity_ratio.dat' index 3 with linespoints title 'alpha = 90 deg' noenhanced
set terminal svg size 1000,620 dynamic font ',11'
set output 'fig9_overflow_velocity_ratio.svg'
replot
unset output
