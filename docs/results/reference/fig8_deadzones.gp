# fig8_deadzones (talus report); rerun: gnuplot fig8_deadzones.gp
set terminal pngcairo size 1000,620 font ',11'
set output 'fig8_deadzones.png'
set title 'Deadzone free surfaces behind the barrier'
set xlabel 'x from the gate / gate-to-barrier distance (-)'
set ylabel 'z / gate-to-barrier distance (-)'
set grid
set key below

plot 'fig8_deadzones.dat' index 0 with linespoints title 'A90-L07-H07 t = 0.560 s (alpha = 90 deg)' noenhanced, \
     'fig8_deadzones.dat' index 1 with linespoints title 'A90-L07-H07 t = 1.700 s (alpha = 90 deg)' noenhanced, \
     'fig8_deadzones.dat' index 2 with linespoints title 'A90-L07-H07 deflector and barrier' noenhanced, \
     'fig8_deadzones.dat' index 3 with linespoints title 'A30-L07-H14 t = 0.560 s (alpha = 30 deg)' noenhanced, \
     'fig8_deadzones.dat' index 4 with linespoints title 'A30-L07-H14 t = 1.700 s (alpha = 30 deg)' noenhanced, \
     'fig8_deadzones.dat' index 5 with linespoints title 'A30-L07-H14 deflector and barrier' noenhanced, \
     'fig8_deadzones.dat' index 6 with linespoints title 'A45-L07-H13 t = 0.560 s (alpha = 45 deg)' noenhanced, \
     'fig8_deadzones.dat' index 7 with linespoints title 'A45-L07-H13 t = 1.700 s (alpha = 45 deg)' noenhanced, \
     'fig8_deadzones.dat' index 8 with linespoints title 'A45-L07-H13 deflector and barrier' noenhanced, \
     'fig8_deadzones.dat' index 9 with linespoints title 'A60-L07-H10 t = 0.560 s (alpha = 60 deg)' noenhanced, \
     'fig8_deadzones.dat' index 10 with linespoints title 'A60-L07-H10 t = 1.700 s (alpha = 60 deg)' noenhanced, \
     'fig8_deadzones.dat' index 11 with linespoints title 'A60-L07-H10 deflector and barrier' noenhanced, \
     'fig8_deadzones.dat' index 12 with linespoints title 'control_B65.9mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 13 with linespoints title 'control_B65.9mm t = 1.700 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 14 with linespoints title 'control_B100.0mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 15 with linespoints title 'control_B100.0mm t = 1.700 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 16 with linespoints title 'control_B143.6mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 17 with linespoints title 'control_B143.6mm t = 1.700 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 18 with linespoints title 'control_B160.6mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 19 with linespoints title 'control_B160.6mm t = 1.700 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 20 with linespoints title 'control_B125.6mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 21 with linespoints title 'control_B125.6mm t = 1.700 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 22 with linespoints title 'control_B150.0mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 23 with linespoints title 'control_B150.0mm t = 1.700 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 24 with linespoints title 'control_B105.4mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 25 with linespoints title 'control_B105.4mm t = 1.700 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 26 with linespoints title 'control_B134.7mm t = 0.560 s (no deflector)' noenhanced, \
     'fig8_deadzones.dat' index 27 with linespoints title 'control_B134.7mm t = 1.700 s (no deflector)' noenhanced
set terminal svg size 1000,620 dynamic font ',11'
set output 'fig8_deadzones.svg'
replot
unset output
