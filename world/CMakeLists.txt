# world: worlds by name (open, sea, pool, bay, terrain:FILE) as the dyn_env
# the dynamics steps in, with the sea floor's material map. Knows dynamics
# and terrain, nothing else; no threads, no graphics.
add_library(auvsim_world STATIC wld_world.c)
add_library(auvsim::world ALIAS auvsim_world)
target_include_directories(auvsim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_world PRIVATE auvsim_flags PUBLIC auvsim_dynamics auvsim_terrain m)
