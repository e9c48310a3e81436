# The auvsim program: the one place that composes every module. Argument
# parsing, dispatch and reports only; the work is in the libraries.
add_executable(auvsim
  main.c
  cli_util.c
  cli_dis.c
  cmd_dis.c
  cmd_run.c
  cmd_demo.c
  cmd_vehicle.c
  cmd_terrain.c
  cmd_bench.c
  cmd_pilot.c
  cmd_stress.c
  stress_report.c
  cmd_mission.c
  stress_missions.c
  stress_dis.c)
target_link_libraries(auvsim PRIVATE auvsim_flags auvsim_fileio auvsim_dynamics auvsim_terrain auvsim_world auvsim_gnc auvsim_engine auvsim_bench auvsim_ui auvsim_net)
set_target_properties(auvsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The stress campaign's shard files are JSON, read and written with json-c.
pkg_check_modules(JSONC REQUIRED IMPORTED_TARGET json-c)
target_link_libraries(auvsim PRIVATE PkgConfig::JSONC)
install(TARGETS auvsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
