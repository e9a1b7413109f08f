# One test executable per module, every case visible to ctest (gtest_discover_tests).
# rocksweep_add_gtest(NAME SOURCES... LIBS... LABELS...)
function(rocksweep_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROCKSWEEP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ROCKSWEEP_BINARY="$<TARGET_FILE:rocksweep>")
  rocksweep_set_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 300 DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(engine)
add_subdirectory(breakage)
add_subdirectory(sweep)
add_subdirectory(results)
add_subdirectory(hardening)
add_subdirectory(studies)
