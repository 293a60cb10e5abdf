project('dva', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 0.63',
  default_options : ['c_std=c11', 'warning_level=2', 'buildtype=release', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
add_project_arguments('-D_DEFAULT_SOURCE', language : 'c')

m_dep = cc.find_library('m', required : false)
gsl_dep = dependency('gsl')
nlopt_dep = dependency('nlopt')
config_dep = dependency('libconfig')
jansson_dep = dependency('jansson')
# Faddeeva's w(z): the closed-form response to Gaussian tremor bands
cerf_dep = dependency('libcerf')
omp_dep = dependency('openmp', required : false)

inc = include_directories('include')

libdva_sources = files(
  'src/context.c',
  'src/model.c',
  'src/response.c',
  'src/strength.c',
  'src/specfatigue.c',
  'src/rainflow.c',
  'src/beam.c',
  'src/synth.c',
  'src/absorber.c',
  'src/problem.c',
  'src/report.c',
  'src/analysis.c',
  'src/io.c',
  'src/problem_write.c',
  'src/objective.c',
  'src/optimise.c',
  'src/plot.c',
  'src/study.c',
  'src/random.c',
  'src/recording.c',
  'src/spectrum.c',
  'src/calibrate.c',
  'src/report_spectrum.c',
  'src/timedomain.c',
)

libdva_deps = [m_dep, gsl_dep, nlopt_dep, config_dep, jansson_dep, cerf_dep,
               omp_dep]

# Shared (libdva.so.0, for C programs and python/dva) and static (libdva.a)
# from one set of objects. The shared library exports only dva_* (a version
# script: the headers stay free of export macros).
libdva_map = meson.project_source_root() / 'src' / 'libdva.map'
libdva = both_libraries('dva', libdva_sources,
  include_directories : inc,
  dependencies : libdva_deps,
  c_args : ['-DDVA_VERSION="' + meson.project_version() + '"'],
  link_args : ['-Wl,--version-script=' + libdva_map],
  link_depends : files('src/libdva.map'),
  version : meson.project_version(), soversion : 0,
  install : true)

# dva and the tests link the static library: the binary runs from the build
# tree or any prefix without LD_LIBRARY_PATH, and the tests see exactly the
# objects just built. test_context and the install test use the shared one.
libdva_dep = declare_dependency(link_with : libdva.get_static_lib(),
  include_directories : inc, dependencies : libdva_deps)
libdva_shared_dep = declare_dependency(link_with : libdva.get_shared_lib(),
  include_directories : inc, dependencies : libdva_deps)

install_subdir('include/dva', install_dir : get_option('includedir'))
install_data(files('LICENSE'), install_dir : get_option('datadir') / 'doc' / 'dva')
install_subdir('problems', install_dir : get_option('datadir') / 'dva')

# python/dva for Debian's /usr/bin/python3 (pure Python, nothing to build),
# into PREFIX/lib/python3.X/dist-packages: on its sys.path for the prefixes
# /usr/local (the default) and /usr.
dva_python = import('python').find_installation('/usr/bin/python3')
install_subdir('python/dva', exclude_directories : ['__pycache__'],
  install_dir : get_option('prefix') / 'lib'
    / ('python' + dva_python.language_version()) / 'dist-packages')

pkg = import('pkgconfig')
pkg.generate(libdva,
  name : 'dva',
  description : 'Dynamic vibration absorbers against Parkinsonian tremor',
  requires : ['jansson']) # report.h includes jansson.h; the rest are private

subdir('src/cli')
subdir('tests')
subdir('bench')
