# fig8_deadzones (talus report); rerun: gnuplot fig8_deadzones.gp
set terminal pngcairo size 1000,620 font ',11'
set output 'fig8_deadzones.png'
set title 'Deadzone free surfaces behind the barrier'
set xlabel 'x from the gate / gate-to-barrier distance (-)'
set ylabel 'z / gate-to-barrier distance (-)'
set grid
set key below

plot 'fig8_deadzones.dat' index 0 with linespoints title 'A90-L07-H07_kn1e7 deflector and barrier' noenhanced, \
     'fig8_deadzones.dat' index 1 with linespoints title 'A90-L07-H07_kn1e6 deflector and barrier' noenhanced
set terminal svg size 1000,620 dynamic font ',11'
set output 'fig8_deadzones.svg'
replot
unset output
