# gnc: guidance, navigation and control (the autopilot, the navigator, the
# missions). Knows dynamics only; no threads, no graphics.
add_library(auvsim_gnc STATIC
  gnc_design.c
  gnc_autopilot.c
  gnc_nav.c
  gnc_mission.c
  gnc_pilot.c
  gnc_factors.c
  gnc_sonar.c
  gnc_replan.c
  gnc_response.c
  gnc_sensors.c
  gnc_navfilter.c
  gnc_current.c
  gnc_navmission.c
  gnc_kv.c
  gnc_contacts.c)
add_library(auvsim::gnc ALIAS auvsim_gnc)
target_include_directories(auvsim_gnc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_gnc PRIVATE auvsim_flags auvsim_fileio PUBLIC auvsim_dynamics m)
