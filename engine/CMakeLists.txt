# engine: the threads (equation workers, dynamics, terrain) and the
# lock-free hand-offs between them.
add_library(auvsim_engine STATIC
  eng_barrier.c
  eng_topology.c
  eng_fleet.c
  eng_buffers.c
  eng_sim.c
  eng_terrain.c
  eng_render_thread.c)
add_library(auvsim::engine ALIAS auvsim_engine)
target_include_directories(auvsim_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_engine PRIVATE auvsim_flags PkgConfig::HWLOC
  PUBLIC auvsim_dynamics auvsim_terrain Threads::Threads m)
