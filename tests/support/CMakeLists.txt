# Helpers shared by the test executables: unique temp dirs, running the real CLI (limits, timeout,
# background runs), small specs, store inspection.
add_library(rocksweep_test_support STATIC temp_dir.cpp cli_run.cpp files.cpp specs.cpp store_rows.cpp)
target_include_directories(rocksweep_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rocksweep_test_support PUBLIC nlohmann_json::nlohmann_json PRIVATE SQLiteCpp SQLite::SQLite3)
target_compile_definitions(rocksweep_test_support PRIVATE ROCKSWEEP_BINARY="$<TARGET_FILE:rocksweep>")
rocksweep_set_warnings(rocksweep_test_support)
target_compile_options(rocksweep_test_support PRIVATE $<$<CONFIG:Release>:-O1>)  # as the tests (tests/CMakeLists.txt)
