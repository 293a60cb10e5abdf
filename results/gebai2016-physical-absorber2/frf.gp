# Frequency response (Gebai 2016 Figures 6 and 7): the magnitude of
# each joint's angle per unit tremor moment, deg per N m, of the arm
# alone against the arm with absorbers; one panel per joint, the last
# panel the absorbers' own angles. Dashed: the problem's excitation
# frequencies; shaded: the half-power width of its bands.
#
# Render from any directory: gnuplot frf.gp
#   writes frf.svg and frf.png beside this script; one format only:
#   gnuplot -e "formats='png'" frf.gp
# Written by dva; restyle freely, the settings are grouped below.

# ---- files, relative to this script's directory
data = 'frf.csv'
out = 'frf'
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
set style line 1 lc rgb '#444444' lw 2 dt 2  # arm alone
set style line 2 lc rgb '#1f77b4' lw 2       # with absorbers
set style line 3 lc rgb '#d62728' lw 2

# ---- axes and the problem's excitation: a dashed line at each
# frequency, each band's half-power width (FWHM) shaded
tone_color = '#8b6508'
band_color = '#f4d03f'
set arrow 1 from 3.5640027234035876, graph 0 to 3.5640027234035876, graph 1 nohead back lc rgb tone_color lw 1.2 dt 3
set arrow 2 from 5.2960056733541805, graph 0 to 5.2960056733541805, graph 1 nohead back lc rgb tone_color lw 1.2 dt 3
set style textbox opaque noborder  # the labels over the curves
set logscale y
set format y '%g'
set xlabel 'frequency (Hz)'
set autoscale xfix
# fixed margins align the panels; the legends sit in the right one
set lmargin 12
set rmargin 26
set key outside right top Left reverse

# ---- draw, once per format (svg, png)
do for [fmt in formats] {
    if (fmt eq 'svg') {
        set terminal svg size 1000,1160 dynamic noenhanced font 'Sans,11' background rgb 'white'
    } else {  # png: cairo when built in, else libgd
        if (exists('GPVAL_TERMINALS') && strstrt(GPVAL_TERMINALS, 'pngcairo')) {
            set terminal pngcairo size 1000,1160 noenhanced font 'Sans,11' background rgb 'white'
        } else {
            set terminal png size 1000,1160 noenhanced font 'Sans,11' background rgb 'white'
        }
    }
    set output out.'.'.fmt.suffix
    set multiplot layout 4,1 title 'Frequency response: gebai2016-physical-absorber2'
    set ylabel 'angle (deg per N m)'
    set label 1 '3.56 Hz' at 3.5640027234035876, graph 0.92 left offset 0.4, 0 front boxed tc rgb tone_color
    set label 2 '5.30 Hz' at 5.2960056733541805, graph 0.92 left offset 0.4, 0 front boxed tc rgb tone_color

    set title 'shoulder'
    plot data using 'frequency_hz':'shoulder_arm_deg' with lines ls 1 title 'arm alone', \
         data using 'frequency_hz':'shoulder_controlled_deg' with lines ls 2 title 'with absorbers', \
         keyentry with lines lc rgb tone_color lw 1.2 dt 3 title 'excitation frequency'
    unset label

    set title 'elbow'
    plot data using 'frequency_hz':'elbow_arm_deg' with lines ls 1 title 'arm alone', \
         data using 'frequency_hz':'elbow_controlled_deg' with lines ls 2 title 'with absorbers', \
         keyentry with lines lc rgb tone_color lw 1.2 dt 3 title 'excitation frequency'

    set title 'wrist'
    plot data using 'frequency_hz':'wrist_arm_deg' with lines ls 1 title 'arm alone', \
         data using 'frequency_hz':'wrist_controlled_deg' with lines ls 2 title 'with absorbers', \
         keyentry with lines lc rgb tone_color lw 1.2 dt 3 title 'excitation frequency'

    set title 'absorbers'
    plot data using 'frequency_hz':'absorber2_deg' with lines ls 3 title 'absorber2', \
         keyentry with lines lc rgb tone_color lw 1.2 dt 3 title 'excitation frequency'
    unset multiplot
    set output
}
