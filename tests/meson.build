cmocka_dep = dependency('cmocka')
fs = import('fs')

# One executable per module (cmocka's own tests/meson.build pattern).
test_modules = ['model', 'response', 'problem', 'strength', 'absorber',
                'analysis', 'optimise', 'study', 'cli', 'plot']

foreach t : test_modules
  if fs.exists('test_' + t + '.c')
    exe = executable('test_' + t, 'test_' + t + '.c',
      dependencies : [libdva_dep, cmocka_dep],
      c_args : ['-DDVA_SOURCE_ROOT="' + meson.project_source_root() + '"',
                '-DDVA_BUILD_ROOT="' + meson.project_build_root() + '"'])
    test(t, exe, workdir : meson.project_source_root(), timeout : 300,
      env : ['CMOCKA_MESSAGE_OUTPUT=stdout'])
  endif
endforeach

# The committed results/ against a fresh run of scripts/results (numbers to
# 1e-6 relative); prints one line per file and "N passed, N failed".
python3 = find_program('python3')
test('results', python3,
  args : [meson.project_source_root() / 'scripts' / 'check-results'],
  env : ['DVA=' + dva_exe.full_path()],
  depends : dva_exe, workdir : meson.project_source_root(), timeout : 900,
  is_parallel : false)
