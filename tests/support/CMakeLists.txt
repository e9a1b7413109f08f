# The one home of the test helpers (namespace rocksweep::testing): unique temp dirs, running the
# real CLI (limits, timeout, background runs), small specs and sweep plans, the rock and small
# scenes (scenes.hpp, header-only), a CSV reader, store inspection.
add_library(rocksweep_test_support STATIC temp_dir.cpp cli_run.cpp files.cpp specs.cpp store_rows.cpp)
target_include_directories(rocksweep_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rocksweep_test_support PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen PRIVATE SQLiteCpp SQLite::SQLite3)
target_compile_definitions(rocksweep_test_support PRIVATE ROCKSWEEP_BINARY="$<TARGET_FILE:rocksweep>")
rocksweep_set_warnings(rocksweep_test_support)
target_compile_options(rocksweep_test_support PRIVATE $<$<CONFIG:Release>:-O1>)  # as the tests (tests/CMakeLists.txt)

# Synthetic stores built with the real sweep::Store (the results tests): a library of its own so
# that the other test executables do not link the sweep library.
add_library(rocksweep_test_store STATIC synthetic_store.cpp)
target_link_libraries(rocksweep_test_store PUBLIC rocksweep_test_support rocksweep_results PRIVATE rocksweep_sweep SQLiteCpp)
rocksweep_set_warnings(rocksweep_test_store)
target_compile_options(rocksweep_test_store PRIVATE $<$<CONFIG:Release>:-O1>)
