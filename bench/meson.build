bench_exe = executable('dva_bench', 'bench.c',
  dependencies : libdva_dep,
  c_args : ['-DDVA_SOURCE_ROOT="' + meson.project_source_root() + '"'])
benchmark('dva_bench', bench_exe, workdir : meson.project_source_root(),
  timeout : 600, verbose : true)

# the elastica table's generator (src/elastica_table.h; see its comment)
executable('dva_elastica_table', 'elastica_table.c',
  dependencies : libdva_dep)

# end to end (bench/e2e.sh): a process timer, and a process that loads what
# dva loads and does nothing (the floor under any dva run)
executable('dva_e2e', 'e2e.c')
executable('dva_noop', 'noop.c', dependencies : [libdva_exe_dep, gomp_static])
