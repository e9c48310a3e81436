# SPDX-License-Identifier: MIT
# auvsim: a real-time 6-DOF AUV dynamic simulator (after Lewicz, NPS 1990).
cmake_minimum_required(VERSION 3.25)
project(auvsim VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(AUVSIM_WERROR "Treat warnings as errors (CI turns it on; off for users and packagers)" OFF)
option(AUVSIM_TESTS "Build the test suite" ON)
option(AUVSIM_GDAL "Use GDAL for raster terrain import when found" ON)
set(AUVSIM_SANITIZE "" CACHE STRING "Sanitizers: '', 'address;undefined' or 'thread'")
option(AUVSIM_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang; ASan+UBSan; fuzz/README.md)" OFF)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(SDL2 REQUIRED IMPORTED_TARGET sdl2)
pkg_check_modules(SDL2_TTF REQUIRED IMPORTED_TARGET SDL2_ttf)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(CGLM REQUIRED IMPORTED_TARGET cglm)
pkg_check_modules(HWLOC REQUIRED IMPORTED_TARGET hwloc)
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(PROJ REQUIRED IMPORTED_TARGET proj)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

set(AUVSIM_HAVE_GDAL OFF)
if(AUVSIM_GDAL)
  pkg_check_modules(GDAL IMPORTED_TARGET gdal)
  if(GDAL_FOUND)
    set(AUVSIM_HAVE_GDAL ON)
    message(STATUS "auvsim: GDAL ${GDAL_VERSION} found: GeoTIFF/DTED/NetCDF/ESRI ASCII import on")
  else()
    message(STATUS "auvsim: GDAL not found: terrain import limited to text grids and raw float32")
  endif()
else()
  message(STATUS "auvsim: GDAL disabled (AUVSIM_GDAL=OFF)")
endif()

# Common flags for every auvsim target. -ffp-contract=off: a fused multiply-add
# rounds differently from a multiply then an add, and the compiler may fuse in
# one build and not another; determinism across thread counts and builds needs
# every expression rounded the same way. Never -ffast-math for the same reason.
add_library(auvsim_flags INTERFACE)
target_compile_options(auvsim_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wmissing-prototypes -Wstrict-prototypes
  -ffp-contract=off -fno-fast-math)
if(AUVSIM_WERROR)
  target_compile_options(auvsim_flags INTERFACE -Werror)
endif()
target_compile_definitions(auvsim_flags INTERFACE _POSIX_C_SOURCE=200809L
  AUVSIM_VERSION="${PROJECT_VERSION}")
if(AUVSIM_FUZZ)
  # Every library instrumented for libFuzzer's coverage and the sanitizers;
  # the harnesses link the fuzzer's main (fuzz/CMakeLists.txt).
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AUVSIM_FUZZ needs clang (CC=clang cmake ...)")
  endif()
  if(AUVSIM_SANITIZE)
    message(FATAL_ERROR "AUVSIM_FUZZ brings its own sanitizers: leave AUVSIM_SANITIZE empty")
  endif()
  target_compile_options(auvsim_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(auvsim_flags INTERFACE -fsanitize=address,undefined)
endif()
if(AUVSIM_SANITIZE)
  string(REPLACE ";" "," _san "${AUVSIM_SANITIZE}")
  target_compile_options(auvsim_flags INTERFACE -fsanitize=${_san} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(auvsim_flags INTERFACE -fsanitize=${_san})
endif()

# Library modules, in dependency order: fileio writes every output file
# through a temporary file and a rename; dynamics and terrain use no graphics
# and start no threads; world names the worlds they make together; render
# knows meshes and poses; engine owns the threads; ui draws through render and
# runs the engine; bench measures them. app/ is the auvsim program, the one
# place that composes every module.
add_subdirectory(fileio)
add_subdirectory(dynamics)
add_subdirectory(terrain)
add_subdirectory(world)
add_subdirectory(gnc)
add_subdirectory(net)
add_subdirectory(render)
add_subdirectory(engine)
add_subdirectory(api) # libauvsim.so: the embedding API (docs/library.md)
add_subdirectory(ui)
add_subdirectory(bench)
add_subdirectory(app)
if(AUVSIM_FUZZ)
  add_subdirectory(fuzz)
endif()

if(AUVSIM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
