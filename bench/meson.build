bench_exe = executable('dva_bench', 'bench.c',
  dependencies : libdva_dep,
  link_args : ['-Wl,--wrap=malloc', '-Wl,--wrap=calloc', '-Wl,--wrap=realloc'],
  c_args : ['-DDVA_SOURCE_ROOT="' + meson.project_source_root() + '"'])
benchmark('dva_bench', bench_exe, workdir : meson.project_source_root(),
  timeout : 600, verbose : true)
