# fileio: outputs through a temporary file and a rename, and message
# escaping; used by every module that writes a file. No graphics, no threads.
add_library(auvsim_fileio STATIC fio.c)
add_library(auvsim::fileio ALIAS auvsim_fileio)
target_include_directories(auvsim_fileio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_fileio PRIVATE auvsim_flags)
