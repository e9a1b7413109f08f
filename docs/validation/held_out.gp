# Predicted distributions given fragmentation (10-90 % bar, median point) against the measured value (star).
set terminal pngcairo size 1200,500 noenhanced
set output '/work/wt-valrun/docs/validation/held_out.png'
set multiplot layout 1,2 title 'Held-out validation given fragmentation, table3, engine model 0.12.0 (100 fresh seeds per case)'
set key top left
set xrange [-0.5:3-0.5]
set grid y
set xtics ('I' 0, 'II' 1, 'III' 2)
set title 'fragments above the smallest measured volume'
set ylabel 'count'
plot '/work/wt-valrun/docs/validation/held_out.dat' u ($1-0.1):($2==0?$5:1/0):4:6 w yerrorbars lw 2 t 'held-out (10-90 %, median)', \
     '' u ($1+0.1):($2==1?$5:1/0):4:6 w yerrorbars lw 1 dt 2 t 'in-sample', \
     '' u 1:($2==0?$3:1/0) w p pt 3 ps 2 lc rgb 'black' t 'measured'
set title 'largest fragment'
set ylabel 'volume (m^3)'
set logscale y
plot '/work/wt-valrun/docs/validation/held_out.dat' u ($1-0.1):($2==0?$9:1/0):8:10 w yerrorbars lw 2 t 'held-out (10-90 %, median)', \
     '' u ($1+0.1):($2==1?$9:1/0):8:10 w yerrorbars lw 1 dt 2 t 'in-sample', \
     '' u 1:($2==0?$7:1/0) w p pt 3 ps 2 lc rgb 'black' t 'measured'
unset multiplot
