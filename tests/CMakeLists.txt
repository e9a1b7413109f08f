# One test executable per module, every case visible to ctest (gtest_discover_tests).
# rocksweep_add_gtest(NAME SOURCES... LIBS... LABELS...)
# Per-test time limit in seconds; the sanitizer build (scripts/test-hardening.sh) raises it.
set(ROCKSWEEP_TEST_TIMEOUT 300 CACHE STRING "ctest TIMEOUT of every GoogleTest case")
function(rocksweep_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} rocksweep_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROCKSWEEP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ROCKSWEEP_BINARY="$<TARGET_FILE:rocksweep>")
  rocksweep_set_warnings(${name})
  # The test code itself is set-up and checks; what it runs (engine, sweep, results) is in the
  # libraries at the build's -O3. -O1 here builds a test unity file in ~70 % of the time (40.0 s
  # against 28.6 s for engine_tests' first, GCC 12), the largest share of a clean Release build.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  # Under the sanitizers (scripts/test-hardening.sh) the test code itself is built at -O0: clang
  # with ASan + UBSan compiled the test unity files in 62 % of the time of -O1 (398 against 644 s,
  # summed over them); the libraries and the CLI the tests drive keep the tree's -O1.
  if(ROCKSWEEP_FUZZ OR ROCKSWEEP_SANITIZE)
    target_compile_options(${name} PRIVATE -O0)
  endif()
  gtest_discover_tests(${name} TEST_LIST ${name}_TESTS
    PROPERTIES TIMEOUT ${ROCKSWEEP_TEST_TIMEOUT} DISCOVERY_TIMEOUT 60)
  # Labels are set by a second include file run after the discovered tests are added:
  # gtest_discover_tests(PROPERTIES LABELS "a;b") splits the list into extra property names
  # (CMake 3.25), which kept only the first label and dropped the TIMEOUT after it.
  set(labels_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${labels_file}"
    "if(DEFINED ${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_file}")
endfunction()

add_subdirectory(support)
add_subdirectory(common)
add_subdirectory(engine)
add_subdirectory(breakage)
add_subdirectory(shape)
add_subdirectory(sweep)
add_subdirectory(results)
add_subdirectory(hardening)
add_subdirectory(studies)
add_subdirectory(cli)

# The Slurm batch test (tests/slurm/slurm_batches.sh, 2-4 min, needs root) is run by scripts/test.sh
# through scripts/test-slurm.sh; -DROCKSWEEP_SLURM_TEST=ON also lists it for `ctest -L slurm`.
option(ROCKSWEEP_SLURM_TEST "List the Slurm batch test in ctest (label slurm)" OFF)
if(ROCKSWEEP_SLURM_TEST)
  add_test(NAME SlurmBatches COMMAND bash ${CMAKE_SOURCE_DIR}/tests/slurm/slurm_batches.sh)
  set_tests_properties(SlurmBatches PROPERTIES LABELS slurm TIMEOUT 900 SKIP_RETURN_CODE 77
    ENVIRONMENT "ROCKSWEEP_BINARY=$<TARGET_FILE:rocksweep>")
endif()
