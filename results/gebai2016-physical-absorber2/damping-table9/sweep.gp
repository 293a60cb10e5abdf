# Sweep of one key: against the swept value, one panel each for the
# tremor reduction of every joint, the absorbers' angles, the beams'
# fatigue (solid) and yield (dash-dotted) safety factors in the
# absorber's colour (dashed: 1), their largest stress
# and their fatigue life (an infinite life, at or below the endurance
# limit, as triangles above the finite ones).
#
# Render from any directory: gnuplot sweep.gp
#   writes sweep.svg and sweep.png beside this script; one format only:
#   gnuplot -e "formats='png'" sweep.gp
# Written by dva; restyle freely, the settings are grouped below.

# ---- files, relative to this script's directory
data = 'sweep.csv'
out = 'sweep'
if (!exists('formats')) formats = 'svg png'
# dva renders to temporary names (suffix) and renames them
if (!exists('suffix')) suffix = ''
here = ''
if (exists('ARG0')) { do for [i = strlen(ARG0):1:-1] {
    if (here eq '' && ARG0[i:i] eq '/') { here = ARG0[1:i] } } }
if (strlen(here) > 0) { cd here }

# ---- style
set datafile separator comma
set grid xtics ytics back lt 1 lc rgb '#e3e3e3'
set border lw 1.2
set style line 1 lc rgb '#1f77b4' lw 2 pt 7 ps 0.7
set style line 2 lc rgb '#d62728' lw 2 pt 7 ps 0.7
set style line 3 lc rgb '#2ca02c' lw 2 pt 7 ps 0.7
set style line 4 lc rgb '#9467bd' lw 2 pt 7 ps 0.7
set style line 5 lc rgb '#ff7f0e' lw 2 pt 7 ps 0.7
set style line 6 lc rgb '#8c564b' lw 2 pt 7 ps 0.7
set style line 7 lc rgb '#17becf' lw 2 pt 7 ps 0.7
set style line 20 lc rgb '#444444' lw 1 dt 2  # factor 1

# ---- axes
set xlabel 'absorber2 damping coefficient beta = c/k (s)'
set logscale x
set format x '%g'
set autoscale xfix
set offsets 0, 0, graph 0.05, graph 0.05
set lmargin 12
set rmargin 26
set key outside right top Left reverse

# ---- draw, once per format (svg, png)
do for [fmt in formats] {
    if (fmt eq 'svg') {
        set terminal svg size 1000,1440 dynamic noenhanced font 'Sans,11' background rgb 'white'
    } else {  # png: cairo when built in, else libgd
        if (exists('GPVAL_TERMINALS') && strstrt(GPVAL_TERMINALS, 'pngcairo')) {
            set terminal pngcairo size 1000,1440 noenhanced font 'Sans,11' background rgb 'white'
        } else {
            set terminal png size 1000,1440 noenhanced font 'Sans,11' background rgb 'white'
        }
    }
    set output out.'.'.fmt.suffix
    set multiplot layout 5,1 title 'gebai2016-physical-absorber2: analysis against absorber2 damping coefficient beta = c/k (s)'

    set ylabel 'tremor reduction (%)'
    unset logscale y
    plot data using 'absorbers.absorber2.beta':'shoulder_reduction_pct' with linespoints ls 1 title 'shoulder', \
         data using 'absorbers.absorber2.beta':'elbow_reduction_pct' with linespoints ls 2 title 'elbow', \
         data using 'absorbers.absorber2.beta':'wrist_reduction_pct' with linespoints ls 3 title 'wrist'

    set ylabel 'absorber angle, peak (deg)'
    unset logscale y
    plot data using 'absorbers.absorber2.beta':'absorber2_angle_peak_deg' with linespoints ls 1 title 'absorber2'

    set ylabel 'safety factor'
    unset logscale y
    plot data using 'absorbers.absorber2.beta':'absorber2_fatigue_sf' with linespoints ls 1 title 'absorber2 fatigue', \
         data using 'absorbers.absorber2.beta':'absorber2_yield_sf' with linespoints ls 1 dt 4 title 'absorber2 yield', \
         1 with lines ls 20 title 'factor 1'

    set ylabel 'largest beam stress (MPa)'
    unset logscale y
    plot data using 'absorbers.absorber2.beta':'absorber2_stress_max_mpa' with linespoints ls 1 title 'absorber2'

    set ylabel 'fatigue life (h)'
    set logscale y
    plot data using 'absorbers.absorber2.beta':'absorber2_life_hours' with linespoints ls 1 title 'absorber2', \
         data using 'absorbers.absorber2.beta':(strcol('absorber2_life_hours') eq 'inf' ? 469.91584570055369 : NaN) with points ls 1 pt 9 ps 1.2 title 'absorber2: infinite'
    unset multiplot
    set output
}
