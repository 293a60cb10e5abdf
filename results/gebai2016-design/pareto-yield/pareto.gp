# Pareto front of a sweep: the objective optimised at each level of
# the swept limit, drawn at the value the optimum achieves (x column
# `achieved`). Circles: every optimal design; crosses joined to them:
# the level required (a level that does not bind returns the design of
# a stricter one: one point); line: the non-dominated points; the large
# dot: the knee, the point farthest from the chord between the front's
# ends. Levels that are infeasible or failed are not drawn.
#
# Render from any directory: gnuplot pareto.gp
#   writes pareto.svg and pareto.png beside this script; one format only:
#   gnuplot -e "formats='png'" pareto.gp
# Written by dva; restyle freely, the settings are grouped below.

# ---- files, relative to this script's directory
data = 'pareto.csv'
out = 'pareto'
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
set style line 1 lc rgb '#1f77b4' lw 2                # the front
set style line 2 lc rgb '#1f77b4' pt 6 ps 1.3 lw 1.5  # optimal designs
set style line 3 lc rgb '#d62728' pt 7 ps 2.6         # the knee
set style line 4 lc rgb '#999999' lw 1 dt 2 pt 2 ps 0.9  # required levels

# ---- what is drawn: optimal rows only, at the achieved value
achieved = 'yield_sf'  # the column of the swept quantity as achieved
optimal(y) = strcol('status') eq 'optimal' ? y : NaN
knee(y) = strcol('status') eq 'optimal' && column('knee') == 1 ? y : NaN
# the front goes through a table first, as a NaN row would break its line
# (appended to an empty block: gnuplot makes none from no rows)
$front << EOD
EOD
set table $front append separator comma
plot data using (column(achieved)):'objective' with table if (strcol('status') eq 'optimal' && column('non_dominated') == 1)
unset table

# ---- axes
set xlabel 'yield safety factor (smallest of the beams)'
set ylabel 'wrist reduction (%)'
set title 'gebai2016-design: Pareto front'
set offsets graph 0.03, graph 0.03, graph 0.12, graph 0.05
set key outside right top Left reverse
set rmargin 34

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
    plot $front using 1:2 smooth unique with lines ls 1 title 'non-dominated front', \
         data using 'level':(optimal(column('objective'))):(column(achieved) - column('level')):(0) with vectors nohead ls 4 notitle, \
         data using 'level':(optimal(column('objective'))) with points ls 4 title 'required level', \
         data using (column(achieved)):(optimal(column('objective'))) with points ls 2 title 'optimal design', \
         data using (column(achieved)):(knee(column('objective'))) with points ls 3 title 'knee', \
         data using (column(achieved)):(knee(column('objective'))):(sprintf('knee (level %g)', column('level'))) with labels offset 0,1.6 notitle
    set output
}
