cmocka_dep = dependency('cmocka')

# One executable per module (cmocka's own tests/meson.build pattern).
test_modules = ['strength']

foreach t : test_modules
  exe = executable('test_' + t, 'test_' + t + '.c',
    dependencies : [libdva_dep, cmocka_dep],
    c_args : ['-DDVA_SOURCE_ROOT="' + meson.project_source_root() + '"',
              '-DDVA_BUILD_ROOT="' + meson.project_build_root() + '"'])
  test(t, exe, workdir : meson.project_source_root(), timeout : 300)
endforeach
