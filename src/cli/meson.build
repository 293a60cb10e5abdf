dva_exe = executable('dva',
  files('main.c', 'cmd_analyze.c', 'cmd_frf.c', 'cmd_tune.c',
  'cmd_optimize.c', 'cmd_compare.c', 'cmd_pareto.c', 'cmd_sweep.c', 'cmd_spectrum.c',
  'cmd_simulate.c', 'cmd_help.c'),
  dependencies : libdva_exe_dep,
  c_args : ['-DDVA_VERSION="' + meson.project_version() + '"'],
  install : true)
