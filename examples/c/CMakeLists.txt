# SPDX-License-Identifier: MIT
# The worked C example as a project of its own, outside auvsim's tree:
#   cmake -S examples/c -B build-fly -DCMAKE_PREFIX_PATH=<auvsim prefix>
#   cmake --build build-fly && ./build-fly/fly
cmake_minimum_required(VERSION 3.16)
project(auvsim_fly LANGUAGES C)
find_package(auvsim 0.1 REQUIRED)
add_executable(fly fly.c)
target_link_libraries(fly PRIVATE auvsim::auvsim m)
