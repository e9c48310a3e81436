# The library's tests that run Python or an installed copy (included by
# tests/CMakeLists.txt). Under AddressSanitizer, an instrumented
# libauvsim.so loaded into an uninstrumented python3 needs the ASan runtime
# preloaded, and Python's own allocations are not leaks of ours.
set(_api_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
if(AUVSIM_SANITIZE MATCHES "address")
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
    OUTPUT_VARIABLE _asan OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND _api_env "LD_PRELOAD=${_asan}" "ASAN_OPTIONS=detect_leaks=0")
endif()
if(AUVSIM_PYTHON)
  add_test(NAME api_python COMMAND ${AUVSIM_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/test_api_python.py $<TARGET_FILE:auvsim> ${PROJECT_SOURCE_DIR}
    ${CMAKE_CURRENT_BINARY_DIR}/api_python)
  set_tests_properties(api_python PROPERTIES LABELS "cli" ENVIRONMENT "${_api_env}")
endif()
string(REPLACE ";" "," _san "${AUVSIM_SANITIZE}")
add_test(NAME api_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_api_install.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${AUVSIM_PYTHON}" "${_san}")
set_tests_properties(api_install PROPERTIES LABELS "cli" ENVIRONMENT "${_api_env}")
