# api: auvsim as a library (docs/library.md). libauvsim.so (soname
# libauvsim.so.0) exports only the auv_ API of auvsim.h; inside it are the
# dynamics, terrain, world and engine modules (no graphics). Installed with
# its header, a pkg-config file, a CMake package and the Python package.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(AUV_ABI 0) # AUV_ABI_VERSION in auvsim.h

# The static modules go into a shared object: position-independent code.
set_target_properties(auvsim_fileio auvsim_dynamics auvsim_terrain auvsim_world auvsim_engine
  PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(auvsim_shared SHARED auv_sim.c auv_snapshot.c auv_tape.c auv_faults.c)
add_library(auvsim::auvsim ALIAS auvsim_shared)
set_target_properties(auvsim_shared PROPERTIES
  OUTPUT_NAME auvsim
  EXPORT_NAME auvsim
  VERSION ${PROJECT_VERSION}
  SOVERSION ${AUV_ABI}
  C_VISIBILITY_PRESET hidden
  PUBLIC_HEADER auvsim.h
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/auvsim.map)
target_compile_definitions(auvsim_shared PRIVATE AUVSIM_BUILDING_LIBRARY)
target_include_directories(auvsim_shared PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(auvsim_shared PRIVATE auvsim_flags auvsim_world auvsim_engine
  auvsim_dynamics auvsim_terrain)
# The version script hides every symbol of the modules linked in; without
# sanitizers (whose runtimes the executable brings) nothing may stay undefined.
target_link_options(auvsim_shared PRIVATE
  "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/auvsim.map")
if(NOT AUVSIM_SANITIZE)
  target_link_options(auvsim_shared PRIVATE "LINKER:--no-undefined")
endif()

install(TARGETS auvsim_shared EXPORT auvsimTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# CMake package: find_package(auvsim) -> auvsim::auvsim.
set(_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/auvsim)
install(EXPORT auvsimTargets NAMESPACE auvsim:: DESTINATION ${_cmakedir})
configure_file(auvsimConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/auvsimConfig.cmake COPYONLY)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/auvsimConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/auvsimConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/auvsimConfigVersion.cmake DESTINATION ${_cmakedir})

# pkg-config, relocatable: the prefix relative to the .pc file's directory.
file(RELATIVE_PATH AUV_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" AUV_PC_TO_PREFIX "${AUV_PC_TO_PREFIX}")
set(AUV_PC_PRIVATE "-lhwloc -lpthread -lm")
if(AUVSIM_HAVE_GDAL)
  string(APPEND AUV_PC_PRIVATE " -lgdal")
endif()
configure_file(auvsim.pc.in ${CMAKE_CURRENT_BINARY_DIR}/auvsim.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/auvsim.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The Python package (ctypes, standard library only): importable from the
# build tree (PYTHONPATH=<build>/python) and after install.
find_package(Python3 COMPONENTS Interpreter)
# tests/ runs the Python tests with the same interpreter.
set(AUVSIM_PYTHON "${Python3_EXECUTABLE}" CACHE INTERNAL "python3 for the tests")
if(Python3_FOUND)
  # Debian's interpreters look in dist-packages, others in site-packages.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import sys; print('dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages')"
    OUTPUT_VARIABLE _pysub OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(AUVSIM_PYTHON_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_pysub}"
    CACHE STRING "Where the auvsim Python package is installed, relative to the prefix")
  set(_pybuild ${PROJECT_BINARY_DIR}/python/auvsim)
  configure_file(python/auvsim/__init__.py ${_pybuild}/__init__.py COPYONLY)
  set(AUV_PY_LIBDIR ${PROJECT_BINARY_DIR}/lib)
  set(AUV_PY_RELATIVE False)
  configure_file(python/_location.py.in ${_pybuild}/_location.py @ONLY)
  file(RELATIVE_PATH AUV_PY_LIBDIR /${AUVSIM_PYTHON_DIR}/auvsim /${CMAKE_INSTALL_LIBDIR})
  set(AUV_PY_RELATIVE True)
  configure_file(python/_location.py.in ${CMAKE_CURRENT_BINARY_DIR}/install/_location.py @ONLY)
  install(FILES python/auvsim/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/install/_location.py
    DESTINATION ${AUVSIM_PYTHON_DIR}/auvsim)
endif()

# bench/api_bench.py's C side: a step through the API from C.
add_executable(auvsim_api_bench ${PROJECT_SOURCE_DIR}/bench/api_step.c)
target_link_libraries(auvsim_api_bench PRIVATE auvsim_flags auvsim_shared m)
set_target_properties(auvsim_api_bench PROPERTIES OUTPUT_NAME auvsim-api-bench
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
