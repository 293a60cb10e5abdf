/* Plots of dva's CSV tables. Each plot function writes a readable gnuplot
 * script beside the CSV (FILE.csv -> FILE.gp, so users can restyle it) and
 * runs gnuplot on it, which writes FILE.svg and FILE.png (by way of
 * temporaries renamed into place, like every dva output). gnuplot is
 * optional: without it the script is still written and nothing fails;
 * callers print the note of dva_plot_note. The script runs from any
 * directory (`gnuplot path/FILE.gp`): its file names are relative to it. */
#ifndef DVA_PLOT_H
#define DVA_PLOT_H

#include <stddef.h>

#include "dva/context.h"
#include "dva/response.h"
#include "dva/spectrum.h"

#define DVA_PLOT_PATH_MAX 4096

/* What a plot function wrote. */
typedef struct {
    int rendered;                   /* 1 when gnuplot drew svg and png */
    char script[DVA_PLOT_PATH_MAX]; /* FILE.gp */
    char svg[DVA_PLOT_PATH_MAX];    /* FILE.svg */
    char png[DVA_PLOT_PATH_MAX];    /* FILE.png */
} dva_plot_files;

/* 1 when an executable gnuplot is on PATH. PATH is searched on every call
 * (no cached state), so a changed PATH is seen. */
int dva_plot_have_gnuplot(void);

/* Run `gnuplot SCRIPT` in the script's directory, atomically: with
 * suffix='.tmp.PID' defined (dva's scripts append it to their output names,
 * and default it to ''), then FILE.svg.tmp.PID and FILE.png.tmp.PID renamed
 * to FILE.svg and FILE.png (FILE: SCRIPT without ".gp") when gnuplot
 * succeeded, removed when it failed. Without gnuplot on PATH *rendered = 0
 * and DVA_OK; DVA_EIO with gnuplot's messages when it fails (a missing data
 * file, a bad script). rendered may be NULL. */
dva_status dva_plot_render(const char *script_path, int *rendered,
                           dva_ctx *ctx);

/* One excitation group of a problem as the FRF marks it: its frequency
 * and the band shaded around it, lo_hz == hi_hz for a pure tone. */
typedef struct {
    double freq_hz;
    double lo_hz, hi_hz;
} dva_plot_tone;

/* The marks of exc (a problem's resolved excitation, dva_problem_system),
 * at most max into out; returns the count. A tone is its frequency; a
 * Gaussian or Lorentzian band is shaded over its full width at half
 * maximum (bandwidth), a measured spectrum over where it is at least half
 * its peak. Cannot fail. */
int dva_plot_excitation_tones(const dva_excitation *exc, dva_plot_tone *out,
                              int max);

/* Frequency response (Gebai 2016 Figures 6 and 7) from the CSV of `dva
 * frf`: one stacked panel per joint, |angle| per unit moment (log scale,
 * deg per N m) of the arm alone and with the absorbers against frequency,
 * each of the n_tones excitation frequencies a dashed line (labelled in
 * the first panel) and its band shaded; a last panel of the absorber
 * angles when n_abs > 0. Columns: frequency_hz, <joint>_arm_deg,
 * <joint>_controlled_deg, <absorber>_deg; DVA_EINPUT when one is missing.
 * tones may be NULL when n_tones is 0; title and files may be NULL. */
dva_status dva_plot_frf(const char *csv_path, int n_joints,
                        const char *const *joints, int n_abs,
                        const char *const *absorbers, int n_tones,
                        const dva_plot_tone *tones, const char *title,
                        dva_plot_files *files, dva_ctx *ctx);

/* What a Pareto plot draws on its axes; NULL fields take the defaults. */
typedef struct {
    const char *achieved; /* the column of the swept quantity as achieved
                             (fatigue_sf, ...; default "level") */
    const char *x_label;  /* its axis label, with units (default "level") */
    const char *y_label;  /* the objective's (default "objective") */
    const char *title;    /* default "Pareto front" */
} dva_plot_pareto_spec;

/* Pareto front from a sweep table with columns level, status, objective,
 * the achieved column, ..., non_dominated, knee (0/1): every optimal row
 * as a point at (achieved, objective), a cross at its required level
 * joined to it, the non-dominated points joined by a line in achieved
 * order, the knee marked and labelled with its level. Rows whose status is
 * not "optimal" are not drawn. spec may be NULL. */
dva_status dva_plot_pareto(const char *csv_path,
                           const dva_plot_pareto_spec *spec,
                           dva_plot_files *files, dva_ctx *ctx);

/* A sweep table's plot: its swept columns and how to label them. */
typedef struct {
    int n_axes;                /* 1: curves; 2: heat maps */
    const char *axis[2];       /* the swept columns */
    const char *axis_label[2]; /* their labels with units (NULL: the column) */
    int axis_log[2];           /* 1 when log-spaced (positive values) */
    const char *title;         /* NULL: "Sweep" */
    const char *reduction_label; /* NULL: "tremor reduction (%)" */
} dva_plot_sweep_spec;

/* Sweep of `dva sweep`, its figures found by column suffix: <joint>_
 * reduction_pct, <absorber>_angle_peak_deg, _fatigue_sf and _yield_sf,
 * _stress_max_mpa, _life_hours (columns without a finite value, or without
 * a positive one for life, are left out). One key: stacked panels against
 * it (reductions; angles; safety factors with a line at 1; stress; life on
 * a log scale), log x when axis_log. Two keys: heat maps over the grid of
 * every reduction and every fatigue factor (a log-spaced key drawn in
 * decades, the rows in the table's grid order). DVA_EINPUT when an axis
 * column is missing or nothing is left to draw. */
dva_status dva_plot_sweep(const char *csv_path, const dva_plot_sweep_spec *spec,
                          dva_plot_files *files, dva_ctx *ctx);

/* A label with units for problem-file key(s) as a sweep names them (keys
 * joined by '+': "absorbers.absorber1.pendulum.beta+absorbers.absorber2.
 * pendulum.beta" -> "absorber1, absorber2 damping coefficient beta = c/k (s)")
 * or a Pareto limit (fatigue_sf_min -> "fatigue safety factor (smallest of
 * the beams)"). An unknown key's last part stands as it is. */
void dva_plot_key_label(const char *keys, char *buf, size_t n);

/* Tremor spectrum from the CSV of `dva spectrum` (frequency_hz, psd): the
 * PSD on a log scale against frequency up to twice the band's top, the
 * band shaded, the peaks of pk marked and labelled with their frequency
 * (filled when significant), the tremor peak named, the verdict written
 * in a corner; the fit's shape drawn
 * over it when fit is not NULL (without the window's kernel, so slightly
 * narrower than the data near a narrow peak). title may be NULL; files may
 * be NULL. DVA_EINPUT when a column is missing. */
dva_status dva_plot_spectrum(const char *csv_path, const dva_peaks *pk,
                             const dva_fit *fit, const char *title,
                             dva_plot_files *files, dva_ctx *ctx);

/* Time histories (Gebai 2016 Figures 8 and 10) from the CSV of `dva
 * simulate`: one stacked panel per joint, the angle (deg) of the arm alone
 * and with the absorbers against time, a last panel of the absorber angles
 * when n_abs > 0, the summary window [t0, t1] (s) shaded. Columns: time_s,
 * <joint>_uncontrolled_deg, <joint>_controlled_deg, <absorber>_deg;
 * DVA_EINPUT when one is missing. title and files may be NULL. */
dva_status dva_plot_simulate(const char *csv_path, int n_joints,
                             const char *const *joints, int n_abs,
                             const char *const *absorbers, double t0,
                             double t1, const char *title,
                             dva_plot_files *files, dva_ctx *ctx);

/* One line for the user, without the "dva: " prefix: "plots: FILE.svg,
 * FILE.png (script FILE.gp)" or "plots: gnuplot not found; render with:
 * gnuplot FILE.gp". */
void dva_plot_note(const dva_plot_files *files, char *buf, size_t n);

#endif
