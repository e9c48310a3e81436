# libFuzzer harnesses, one per parser (fuzz/README.md). Built only with
# -DAUVSIM_FUZZ=ON and clang; `cmake --build B --target auvsim_fuzzers`.
set(AUVSIM_FUZZERS vehfile tape text_grid esri raw mission dis)
add_custom_target(auvsim_fuzzers)
foreach(h ${AUVSIM_FUZZERS})
  add_executable(fuzz_${h} fuzz_${h}.c)
  target_link_libraries(fuzz_${h} PRIVATE auvsim_flags auvsim_dynamics auvsim_terrain
    auvsim_fileio)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  add_dependencies(auvsim_fuzzers fuzz_${h})
endforeach()
target_link_libraries(fuzz_mission PRIVATE auvsim_gnc)
target_link_libraries(fuzz_dis PRIVATE auvsim_net)
