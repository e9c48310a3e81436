# One test binary, one test source per module, one ctest entry per module.
add_executable(auvsim_tests
  main.c
  test_dynamics.c
  test_dynamics_io.c
  test_dynamics_fast.c
  test_engine.c
  test_terrain.c
  test_render.c
  test_ui.c
  test_ui_pilot.c
  test_ui_mission.c
  test_ui_faults.c
  test_ui_x11.c
  test_constraints.c
  test_mosaic.c
  test_paging.c
  test_gnc.c
  test_factors.c
  test_net.c
  test_nav.c
  test_bench.c
  harness_sim.c
  harness_ui.c)
target_compile_definitions(auvsim_tests PRIVATE AUVSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The mosaic tests write their cells with GDAL.
if(AUVSIM_HAVE_GDAL)
  target_link_libraries(auvsim_tests PRIVATE PkgConfig::GDAL)
  target_compile_definitions(auvsim_tests PRIVATE AUVSIM_HAVE_GDAL=1)
endif()
target_link_libraries(auvsim_tests PRIVATE auvsim_flags auvsim_dynamics auvsim_terrain
  auvsim_world auvsim_gnc auvsim_engine auvsim_bench auvsim_ui auvsim_net PkgConfig::SDL2)

foreach(mod dynamics terrain)
  add_test(NAME ${mod} COMMAND auvsim_tests ${mod})
endforeach()
set_tests_properties(dynamics terrain PROPERTIES LABELS "unit")
add_test(NAME engine COMMAND auvsim_tests engine)
set_tests_properties(engine PROPERTIES LABELS "threads")

# render/ and ui/ draw headless (EGL surfaceless on Mesa: no X server) and
# take synthetic SDL events. LeakSanitizer (ASan builds) is told to ignore
# what Mesa, LLVM and fontconfig keep for the process's life.
foreach(mod render ui)
  add_test(NAME ${mod} COMMAND auvsim_tests ${mod})
  set_tests_properties(${mod} PROPERTIES LABELS "gl" ENVIRONMENT
    "MESA_SHADER_CACHE_DISABLE=true;SDL_VIDEODRIVER=offscreen;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp;GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=1073741824")
endforeach()
# The window's engine (six workers, every mode the same tape) under TSan
# too: labelled threads as well as gl.
add_test(NAME ui_engine COMMAND auvsim_tests ui engine_)
set_tests_properties(ui_engine PROPERTIES LABELS "gl;threads" ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;SDL_VIDEODRIVER=offscreen;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp")
# pilot --mission: the mission flown in the window (the sim's threads, so
# under TSan too), and its command line.
add_test(NAME ui_mission COMMAND auvsim_tests ui_mission)
set_tests_properties(ui_mission PROPERTIES LABELS "gl;threads" ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;SDL_VIDEODRIVER=offscreen;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp")
# Issue 12's faults by a tape line and a key in the window, and the
# window's obstacle collisions (the sim's threads: under TSan too); the
# tape's fault lines through `auvsim run`.
add_test(NAME ui_faults COMMAND auvsim_tests ui_faults)
set_tests_properties(ui_faults PROPERTIES LABELS "gl;threads" ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;SDL_VIDEODRIVER=offscreen;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp")
add_test(NAME tape_faults_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_tape_faults.sh
  $<TARGET_FILE:auvsim>)
set_tests_properties(tape_faults_cli PROPERTIES LABELS "cli")
add_test(NAME pilot_mission_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_pilot_mission.sh $<TARGET_FILE:auvsim>)
set_tests_properties(pilot_mission_cli PROPERTIES LABELS "cli;gl" ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp")
# The window in a real X11 window without a window manager (issue 19):
# full screen and vsync as the server has them.
add_test(NAME ui_x11 COMMAND xvfb-run -a -s "-screen 0 1600x900x24" $<TARGET_FILE:auvsim_tests> ui_x11)
# Leak checking off here alone: Mesa's GLX driver is unloaded at exit and
# leaves allocations LeakSanitizer cannot name (no module to suppress); the
# headless ui tests check the same code for leaks.
set_tests_properties(ui_x11 PROPERTIES LABELS "gl" ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
# auvsim pilot --frames as a user runs it, headless: frames, median, PNG.
add_test(NAME pilot_frames COMMAND env -u DISPLAY -u WAYLAND_DISPLAY $<TARGET_FILE:auvsim> pilot
  --frames 8 --bay-posts 257 --panels all --screenshot ${CMAKE_CURRENT_BINARY_DIR}/pilot_frames.png)
set_tests_properties(pilot_frames PROPERTIES LABELS "gl" ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp"
  PASS_REGULAR_EXPRESSION "median frame time [0-9.]+ ms.*OpenGL.*\nscreenshot ")
# The terrain pager owns a loader thread: its test runs under TSan too. The
# paged mosaic's loader runs GDAL on that thread; tsan-gdal.supp names the
# GDAL-internal mutex reports (no lock of auvsim's in them).
add_test(NAME terrain_paging COMMAND auvsim_tests terrain paging)
set_tests_properties(terrain_paging PROPERTIES LABELS "threads" ENVIRONMENT
  "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan-gdal.supp")

# The command line as a user meets it: exit codes, messages, files.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh
  $<TARGET_FILE:auvsim> ${PROJECT_SOURCE_DIR})
# The CLI tests run the GL benchmark too: Mesa's and fontconfig's own
# allocations are suppressed for LeakSanitizer as in the GL tests.
set_tests_properties(cli PROPERTIES LABELS "cli" ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp")

# Guidance, navigation and control (docs/autonomy.md); the fleet flying
# missions through the engine's control hook also under TSan.
add_test(NAME gnc COMMAND auvsim_tests gnc)
set_tests_properties(gnc PROPERTIES LABELS "unit")
add_test(NAME nav COMMAND auvsim_tests nav)
set_tests_properties(nav PROPERTIES LABELS "unit")
# The benchmarks' ratio statistics and disturbed-sample rule (issue 15).
add_test(NAME bench_stats COMMAND auvsim_tests bench)
set_tests_properties(bench_stats PROPERTIES LABELS "unit")
# Issue 12's obstacles, sonar, faults and replanner (docs/autonomy.md).
add_test(NAME factors COMMAND auvsim_tests factors)
set_tests_properties(factors PROPERTIES LABELS "unit")
add_test(NAME factors_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_factors.sh
  $<TARGET_FILE:auvsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(factors_cli PROPERTIES LABELS "cli")
add_test(NAME gnc_fleet COMMAND auvsim_tests gnc fleet_missions)
set_tests_properties(gnc_fleet PROPERTIES LABELS "threads")

# auvsim mission run | check from the command line (exit codes, columns,
# events, aborts, altitude legs over the bay, the same CSV at any --workers).
add_test(NAME mission_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mission.sh
  $<TARGET_FILE:auvsim>)
set_tests_properties(mission_cli PROPERTIES LABELS "cli")
# Issue 12's navigation through the command line: noisy sensors and the
# tan filter bit-identical at every worker count and per seed.
add_test(NAME nav_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_nav.sh
  $<TARGET_FILE:auvsim>)
set_tests_properties(nav_cli PROPERTIES LABELS "cli")

# Dynamic constraints (docs/constraints.md): surface, pool, sea floor.
add_test(NAME constraints COMMAND auvsim_tests constraints)
set_tests_properties(constraints PROPERTIES LABELS "unit")
# A short stress run: zero violations, and the same table from the same seed.
add_test(NAME stress_short COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_stress.sh
  $<TARGET_FILE:auvsim>)
set_tests_properties(stress_short PROPERTIES LABELS "cli")
# Hard contacts: tapes at top speed into each wall and floor material.
add_test(NAME contact_figures COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/contact_figures.sh
  $<TARGET_FILE:auvsim>)
set_tests_properties(contact_figures PROPERTIES LABELS "cli")

# DIS (net/): codec, geodesy, dead reckoning, and the link's I/O thread on
# the loopback (threaded: TSan in CI).
add_test(NAME net COMMAND auvsim_tests net)
set_tests_properties(net PROPERTIES LABELS "threads")

# DIS checked by tshark and the npm open-dis decoder, two processes in one
# exercise, and a flood of malformed datagrams (loopback only).
add_test(NAME dis COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_dis.sh
  $<TARGET_FILE:auvsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(dis PROPERTIES LABELS "cli" SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)

# A stress fleet as DIS entities (tshark), the geoid both ways, and the
# missing-grid fallback.
add_test(NAME dis_fleet COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_dis_fleet.sh
  $<TARGET_FILE:auvsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(dis_fleet PROPERTIES LABELS "cli" RUN_SERIAL TRUE)

# Two piloting windows (headless) in one DIS exercise see each other.
add_test(NAME dis_pilot COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_dis_pilot.sh
  $<TARGET_FILE:auvsim> ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(dis_pilot PROPERTIES LABELS "gl" RUN_SERIAL TRUE ENVIRONMENT
  "MESA_SHADER_CACHE_DISABLE=true;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-gl.supp")

# Every public header compiles on its own (it includes what it uses).
set(AUVSIM_PUBLIC_HEADERS
  ${PROJECT_SOURCE_DIR}/fileio/fio.h
  ${PROJECT_SOURCE_DIR}/dynamics/dyn.h
  ${PROJECT_SOURCE_DIR}/terrain/ter.h
  ${PROJECT_SOURCE_DIR}/world/wld.h
  ${PROJECT_SOURCE_DIR}/gnc/gnc.h
  ${PROJECT_SOURCE_DIR}/engine/eng.h
  ${PROJECT_SOURCE_DIR}/render/ren.h
  ${PROJECT_SOURCE_DIR}/ui/ui.h
  ${PROJECT_SOURCE_DIR}/bench/bench.h
  ${PROJECT_SOURCE_DIR}/net/net.h)
set(_hdr_srcs)
foreach(h ${AUVSIM_PUBLIC_HEADERS})
  get_filename_component(_n ${h} NAME_WE)
  set(_src ${CMAKE_CURRENT_BINARY_DIR}/header_alone_${_n}.c)
  # file(CONFIGURE) writes only when the content changes: no rebuild each time.
  file(CONFIGURE OUTPUT ${_src} CONTENT "#include \"${h}\"\nint header_alone_${_n}(void);\nint header_alone_${_n}(void) { return 0; }\n")
  list(APPEND _hdr_srcs ${_src})
endforeach()
add_library(auvsim_header_alone OBJECT ${_hdr_srcs})
target_link_libraries(auvsim_header_alone PRIVATE auvsim_flags)
target_include_directories(auvsim_header_alone PRIVATE ${PROJECT_SOURCE_DIR}/fileio ${PROJECT_SOURCE_DIR}/dynamics
  ${PROJECT_SOURCE_DIR}/terrain ${PROJECT_SOURCE_DIR}/world ${PROJECT_SOURCE_DIR}/gnc ${PROJECT_SOURCE_DIR}/engine ${PROJECT_SOURCE_DIR}/bench
  ${PROJECT_SOURCE_DIR}/render ${PROJECT_SOURCE_DIR}/ui ${PROJECT_SOURCE_DIR}/net)
add_test(NAME headers_compile_alone
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target auvsim_header_alone)
set_tests_properties(headers_compile_alone PROPERTIES LABELS "unit")

# Who includes whom: no cycle, app/ the only root, data flowing one way
# (issue 15's layout check; tests/module_graph.py).
add_test(NAME module_graph COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_module_graph.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(module_graph PROPERTIES LABELS "unit")

# The independent Python model of the same vehicle (written from
# vehicle-model.md alone) against auvsim run, manoeuvre by manoeuvre.
add_test(NAME reference COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_reference.sh
  $<TARGET_FILE:auvsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(reference PROPERTIES LABELS "cli")

# Byte-identical CSV across worker counts, pinning and time scales: a
# threaded test (TSan in CI).
add_test(NAME determinism COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_determinism.sh
  $<TARGET_FILE:auvsim>)
set_tests_properties(determinism PROPERTIES LABELS "threads")

# Stress campaigns in shards through GNU parallel, merged (docs/campaigns.md).
add_test(NAME stress_shards COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_shards.sh
  $<TARGET_FILE:auvsim>)
set_tests_properties(stress_shards PROPERTIES LABELS "cli")

# The embedding API (docs/library.md): bad use from C against libauvsim.so;
# the Python bindings against `auvsim run`'s CSV, bit for bit, and snapshot
# restarts; the C example built and run against the installed library.
add_executable(auvsim_api_tests test_api.c)
target_link_libraries(auvsim_api_tests PRIVATE auvsim_flags auvsim::auvsim m)
add_test(NAME api COMMAND auvsim_api_tests)
set_tests_properties(api PROPERTIES LABELS "unit")
include(${CMAKE_CURRENT_SOURCE_DIR}/api_tests.cmake)

# Bad input as fuzzing found it (issue 18, tests/fuzz-cases/): exit 1, one
# line naming the file, bounded memory, nothing left behind; long lines;
# failed writes leave no file.
add_test(NAME fuzz_cases COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fuzz_cases.sh
  $<TARGET_FILE:auvsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(fuzz_cases PROPERTIES LABELS "cli")
