cmocka_dep = dependency('cmocka')

# One executable per test file (cmocka's own tests/meson.build pattern),
# listed explicitly so that a missing file is a configure error. report has
# no file of its own: test_cli (the dva command end to end) and
# test_problem cover it, and io's writers and reader; test_context has its
# own rule below.
# testutil.c (the helpers the files share, testutil.h) goes into each
# executable.
test_modules = ['model', 'response', 'problem', 'problem_keys', 'strength', 'absorber', 'beam',
                'recording', 'spectrum', 'calibrate',
                'analysis', 'objective', 'optimise', 'study', 'cli', 'plot', 'random',
                'rainflow', 'specfatigue', 'timedomain', 'modes', 'io', 'synth', 'gravity',
                'freedom']

# testutil.c counts allocations through the linker (see there)
wrap_args = ['-Wl,--wrap=malloc', '-Wl,--wrap=calloc', '-Wl,--wrap=realloc']

foreach t : test_modules
  exe = executable('test_' + t, files('test_' + t + '.c', 'testutil.c'),
    dependencies : [libdva_dep, cmocka_dep],
    link_args : wrap_args,
    c_args : ['-DDVA_SOURCE_ROOT="' + meson.project_source_root() + '"',
              '-DDVA_BUILD_ROOT="' + meson.project_build_root() + '"']
      + (t == 'cli' and gomp_static.found() ? ['-DDVA_GOMP_STATIC'] : []))
  # cli runs the dva binary, and plot runs beside it (`meson test cli plot`):
  # both depend on dva, so that meson test rebuilds it before running them
  # rather than testing a stale binary.
  test(t, exe, workdir : meson.project_source_root(), timeout : 300,
    env : ['CMOCKA_MESSAGE_OUTPUT=stdout', 'OMP_WAIT_POLICY=PASSIVE'],
    depends : t in ['cli', 'plot'] ? [dva_exe] : [])
endforeach

# test_context links the shared libdva and leaves GSL's handler alone: the
# library's own set-up must turn GSL's abort off (a caller's view).
test('context', executable('test_context',
    files('test_context.c', 'testutil.c'),
    dependencies : [libdva_shared_dep, cmocka_dep, gsl_dep], link_args : wrap_args),
  env : ['CMOCKA_MESSAGE_OUTPUT=stdout'])

# The committed results/ against a fresh run of scripts/results (numbers to
# 1e-6 relative); prints one line per file and "N passed, N failed".
# Debian's python3 (another may come first on PATH)
system_python3 = find_program('/usr/bin/python3')
test('results', system_python3,
  args : [meson.project_source_root() / 'scripts' / 'check-results'],
  env : ['DVA=' + dva_exe.full_path()],
  depends : dva_exe, workdir : meson.project_source_root(), timeout : 900,
  is_parallel : false, suite : 'results')

# docs/problem-format.md and the man pages equal what dva generates now
# (scripts/gen-docs rewrites them), and groff renders the man pages without
# warnings; the bash completion run by bash (scripts/check-completion).
bash = find_program('bash')
test('docs', bash,
  args : [meson.project_source_root() / 'scripts' / 'gen-docs', '--check'],
  env : ['DVA=' + dva_exe.full_path()],
  depends : dva_exe, workdir : meson.project_source_root())
test('completion', bash,
  args : [meson.project_source_root() / 'scripts' / 'check-completion'],
  env : ['DVA=' + dva_exe.full_path()],
  depends : dva_exe, workdir : meson.project_source_root())

# The figures README.md quotes against the committed results/ (fast; the
# results test checks them against a fresh run too), and that the check
# catches a figure one printed unit off.
test('readme', system_python3,
  args : [meson.project_source_root() / 'scripts' / 'check-readme'],
  workdir : meson.project_source_root())
test('readme-check', system_python3,
  args : [meson.project_source_root() / 'scripts' / 'check-readme', '--self-test'],
  workdir : meson.project_source_root())

# python/dva (pytest from Debian's python3-pytest, Debian's /usr/bin/python3)
# over the shared libdva just built; the tests compare with the dva command.
# No bytecode or cache is written into the source tree.
test('python', system_python3,
  args : ['-m', 'pytest', '-q', '-p', 'no:cacheprovider',
          meson.project_source_root() / 'python' / 'tests'],
  env : ['DVA_LIBRARY=' + libdva.get_shared_lib().full_path(),
         'DVA=' + dva_exe.full_path(),
         'PYTHONPATH=' + meson.project_source_root() / 'python',
         'PYTHONDONTWRITEBYTECODE=1'],
  depends : [libdva.get_shared_lib(), dva_exe],
  workdir : meson.project_source_root(), timeout : 300, suite : 'external')

# dva analyze against bench/peer's independent SciPy model of the dual
# problem (Table 3 pendulums, the Table 2 beams in closed form, 20 random
# designs): every figure within 1e-9 relative; one case per design.
test('peer', system_python3,
  args : [meson.project_source_root() / 'bench' / 'peer' / 'scipy_peer.py',
          '--check', '--dva', dva_exe.full_path()],
  env : ['PYTHONDONTWRITEBYTECODE=1'],
  depends : dva_exe, workdir : meson.project_source_root(), timeout : 120)

# meson install into a staging directory, then examples/evaluate.c built
# with pkg-config against it, the staged dva and python/dva (check-install
# prints "N passed, N failed").
test('install', bash,
  args : [meson.project_source_root() / 'scripts' / 'check-install',
          meson.project_build_root(), get_option('prefix'),
          get_option('libdir')],
  depends : [libdva.get_shared_lib(), libdva.get_static_lib(), dva_exe],
  workdir : meson.project_source_root(), timeout : 300, suite : 'external')
