cmocka_dep = dependency('cmocka')
fs = import('fs')

# One executable per module (cmocka's own tests/meson.build pattern).
test_modules = ['model', 'response', 'problem', 'strength', 'absorber',
                'analysis', 'optimise', 'study', 'cli']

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
