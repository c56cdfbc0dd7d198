# Plots the output of wpg-stroke-surrogate (or any trial log with trial,reward,true_reward columns).
# Usage: gnuplot -e "dir='out/demo'" scripts/plot_demo.gp
if (!exists("dir")) dir = 'out/demo'
set datafile separator ','
set terminal pngcairo size 900,500 noenhanced
set grid
set key bottom right

set output dir.'/learning_curve.png'
set title 'Shell WP on the stroke surrogate reward <|V|>/<V^2> (1 = ideal triangle)'
set xlabel 'trial'
set ylabel 'reward'
plot dir.'/log.csv' using 1:2 every ::1 with points pt 7 ps 0.3 lc rgb '#9999cc' title 'measured (noisy)', \
     '' using 1:3 every ::1 with lines lw 2 lc rgb '#cc3333' title 'true reward of w'

set output dir.'/waveforms.png'
set title 'Stroke z(t): initial, middle and final'
set xlabel 't [s]'
set ylabel 'z [m]'
set key top right
plot dir.'/waveforms.csv' using (strcol(1) eq 'initial' ? $2 : NaN):3 with lines lw 2 title 'initial (smoothed square)', \
     '' using (strcol(1) eq 'middle' ? $2 : NaN):3 with lines lw 2 title 'middle', \
     '' using (strcol(1) eq 'final' ? $2 : NaN):3 with lines lw 2 title 'final'
