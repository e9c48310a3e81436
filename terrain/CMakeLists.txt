# terrain: grids, loaders, the built-in bay, VTRA meshes, culling,
# auto-resolution, queries and cell paging. No GL. One background thread,
# for the pager only.
add_library(auvsim_terrain STATIC
  ter_grid.c
  ter_load.c
  ter_bay.c
  ter_vtra.c
  ter_auto.c
  ter_page.c
  ter_shallow.c
  ter_mosaic.c
  ter_tiles.c)
add_library(auvsim::terrain ALIAS auvsim_terrain)
target_include_directories(auvsim_terrain PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_terrain PRIVATE auvsim_flags auvsim_fileio PUBLIC m Threads::Threads)
if(AUVSIM_HAVE_GDAL)
  target_link_libraries(auvsim_terrain PRIVATE PkgConfig::GDAL)
  target_compile_definitions(auvsim_terrain PRIVATE AUVSIM_HAVE_GDAL=1)
endif()
# The bay generator, the normals and the VTRA fill loops are written to be
# vectorised; -O2 in GCC 12 vectorises only the cheapest loops.
set_source_files_properties(ter_bay.c ter_grid.c ter_vtra.c PROPERTIES COMPILE_OPTIONS "-O3")
