# ui: the piloting window. SDL2 only in ui_platform_sdl.c; drawing only
# through render/; threads only through engine/ (the render thread is
# engine/eng_render_thread.c).

add_library(auvsim_ui STATIC
  ui_app.c
  ui_panels.c
  ui_map.c
  ui_dis.c
  ui_layout.c
  ui_engine.c
  ui_mission.c
  ui_faults.c
  ui_sensors.c
  ui_navdraw.c
  ui_text.c
  ui_platform_sdl.c)
add_library(auvsim::ui ALIAS auvsim_ui)
target_include_directories(auvsim_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# X11: the window's real size (SDL's follows full-screen requests nobody granted).
pkg_check_modules(X11 REQUIRED IMPORTED_TARGET x11)
target_link_libraries(auvsim_ui PRIVATE auvsim_flags PkgConfig::SDL2 PkgConfig::X11
  PUBLIC auvsim_render auvsim_engine auvsim_world auvsim_gnc auvsim_net Threads::Threads m)
