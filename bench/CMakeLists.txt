# bench: the benchmark tables printed by `auvsim bench ...`.
add_library(auvsim_bench STATIC
  bench_common.c
  bench_dynamics.c
  bench_engine.c
  bench_terrain.c
  bench_paging.c
  bench_frames.c
  bench_worlds.c
  bench_gnc.c
  bench_nav.c
  bench_sonar.c)
add_library(auvsim::bench ALIAS auvsim_bench)
target_include_directories(auvsim_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_bench PRIVATE auvsim_flags PUBLIC auvsim_dynamics auvsim_terrain auvsim_world auvsim_engine auvsim_gnc)
# bench frames draws through render/ (the window's drawing code), falls back
# to ui/'s SDL platform for a context, and plots with cairo.
target_link_libraries(auvsim_bench PRIVATE auvsim_render auvsim_ui PkgConfig::CAIRO m)
