# fig8_deadzones (talus report); rerun: gnuplot fig8_deadzones.gp
set terminal pngcairo size 1000,620 font ',11'
set output 'fig8_deadzones.png'
set title 'Deadzone free surfaces behind the barrier'
set xlabel 'x from the gate / gate-to-barrier distance (-)'
set ylabel 'z / gate-to-barrier distance (-)'
set grid
set key below

plot 'fig8_deadzones.dat' index 0 with linespoints title 'A30-L07-H14_r1 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 1 with linespoints title 'A30-L07-H14_r2 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 2 with linespoints title 'A30-L07-H14_r3 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 3 with linespoints title 'A45-L07-H13_r1 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 4 with linespoints title 'A45-L07-H13_r2 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 5 with linespoints title 'A45-L07-H13_r3 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 6 with linespoints title 'A60-L07-H10_r1 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 7 with linespoints title 'A60-L07-H10_r2 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 8 with linespoints title 'A60-L07-H10_r3 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 9 with linespoints title 'A90-L07-H07_r1 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 10 with linespoints title 'A90-L07-H07_r2 deflector tip' noenhanced, \
     'fig8_deadzones.dat' index 11 with linespoints title 'A90-L07-H07_r3 deflector tip' noenhanced
set terminal svg size 1000,620 dynamic font ',11'
set output 'fig8_deadzones.svg'
replot
unset output
