# dynamics: the NPS AUV 6-DOF equations of motion. No graphics, no threads.
add_library(auvsim_dynamics STATIC
  dyn_params.c
  dyn_linalg.c
  dyn_state.c
  dyn_forces.c
  dyn_constraints.c
  dyn_obstacles.c
  dyn_integrate.c
  dyn_vehfile.c
  dyn_tape.c
  dyn_faults.c)
add_library(auvsim::dynamics ALIAS auvsim_dynamics)
target_include_directories(auvsim_dynamics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_dynamics PRIVATE auvsim_flags PUBLIC m auvsim_fileio)
# sqrt without errno: the cross-flow loop (dyn_forces.c) then vectorises
# (an errno-setting sqrt is a call the vectoriser cannot widen). The result
# of sqrt is the same correctly rounded value either way.
# -O3 in the optimised builds: the equations of motion are the simulator's
# hot loop, and -O3 unrolls the small fixed loops (the part sums, M^-1 tau)
# and vectorises with the full cost model. Neither changes a result: without
# -ffast-math and with -ffp-contract=off every operation keeps its order and
# rounding, so Debug and Release give the same bits (the committed per-step
# hash in tests/test_engine.c checks it in every build type).
target_compile_options(auvsim_dynamics PRIVATE -fno-math-errno $<$<NOT:$<CONFIG:Debug>>:-O3>)

# The default vehicle, vehicles/nps_auv2.h, compiled in, so that `auvsim run`
# and the demo work from any directory without the source tree.
set(_veh ${PROJECT_SOURCE_DIR}/vehicles/nps_auv2.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_veh})
file(READ ${_veh} _hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," _bytes "${_hex}")
file(SIZE ${_veh} _len)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/dyn_default_vehicle.c.in
  "/* Generated from vehicles/nps_auv2.h by dynamics/CMakeLists.txt. */\n"
  "#include \"dyn.h\"\n"
  "static const char text[] = {${_bytes} 0};\n"
  "const char *dyn_default_vehicle_text(size_t *len) { if (len) *len = ${_len}; return text; }\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/dyn_default_vehicle.c.in
  ${CMAKE_CURRENT_BINARY_DIR}/dyn_default_vehicle.c COPYONLY)
target_sources(auvsim_dynamics PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/dyn_default_vehicle.c)

# dyn_env grew the world description (issue 8); the zero-filled
# `dyn_env env = {{0, 0, 0}}` initialisers written before it still mean the
# open world, so initialisers that name only the current must not warn.
target_compile_options(auvsim_dynamics INTERFACE -Wno-missing-field-initializers)
