dva_exe = executable('dva',
  files('main.c', 'cmd_analyze.c', 'cmd_frf.c', 'cmd_tune.c',
  'cmd_optimize.c', 'cmd_compare.c', 'cmd_pareto.c', 'cmd_sweep.c', 'cmd_spectrum.c',
  'cmd_simulate.c', 'cmd_help.c'),
  # libgomp.a after libdva.a, which calls it, and before the -lgomp that
  # -fopenmp adds at the end (then left out by --as-needed)
  dependencies : [libdva_exe_dep, gomp_static],
  c_args : ['-DDVA_VERSION="' + meson.project_version() + '"']
    + (gomp_static.found() ? ['-DDVA_GOMP_STATIC'] : []),
  install : true)
