# Sweep: each result column against the swept value.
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

# ---- axes: log x when x is positive over more than two decades
stats data using 'absorbers.absorber1.beta' nooutput
if (STATS_min > 0 && STATS_max > 100 * STATS_min) { set logscale x }
set xlabel 'absorbers.absorber1.beta'
set title 'gebai2016-physical-absorber1'
set offsets graph 0.02, graph 0.02, graph 0.05, graph 0.05
set key outside right top Left reverse

# ---- draw, once per format (svg, png)
do for [fmt in formats] {
    if (fmt eq 'svg') {
        set terminal svg size 1000,600 dynamic noenhanced font 'Sans,11' background rgb 'white'
    } else {  # png: cairo when built in, else libgd
        if (exists('GPVAL_TERMINALS') && strstrt(GPVAL_TERMINALS, 'pngcairo')) {
            set terminal pngcairo size 1000,600 noenhanced font 'Sans,11' background rgb 'white'
        } else {
            set terminal png size 1000,600 noenhanced font 'Sans,11' background rgb 'white'
        }
    }
    set output out.'.'.fmt.suffix
    plot data using 'absorbers.absorber1.beta':'shoulder_reduction_pct' with linespoints ls 1 title 'shoulder_reduction_pct', \
         data using 'absorbers.absorber1.beta':'elbow_reduction_pct' with linespoints ls 2 title 'elbow_reduction_pct', \
         data using 'absorbers.absorber1.beta':'wrist_reduction_pct' with linespoints ls 3 title 'wrist_reduction_pct'
    set output
}
