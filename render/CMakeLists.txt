# render: the only module that includes <epoxy/gl.h>. GL 3.3 core through
# libepoxy (a current context from ui/, or its own EGL surfaceless context),
# cglm math, text from SDL2_ttf with a font found through fontconfig, PNGs
# through stb_image_write. No threads.
add_library(auvsim_render STATIC
  ren_gl.c
  ren_text.c
  ren_scene.c
  ren_fx.c
  ren_bench.c)
add_library(auvsim::render ALIAS auvsim_render)
target_include_directories(auvsim_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(auvsim_render SYSTEM PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(auvsim_render PRIVATE auvsim_flags PkgConfig::EPOXY PkgConfig::CGLM
  PkgConfig::SDL2_TTF PkgConfig::SDL2 PkgConfig::FONTCONFIG
  PUBLIC auvsim_dynamics auvsim_terrain m)
