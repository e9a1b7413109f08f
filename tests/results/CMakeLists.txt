rocksweep_add_gtest(results_tests
  SOURCES
    test_psd.cpp
    test_job_metrics.cpp
    test_relative_breakage.cpp
    test_charts.cpp
    test_predict.cpp
    test_two_part_fit.cpp
    test_fragments.cpp
    test_trajectory_export.cpp
  # rocksweep_sweep only to build and read synthetic stores with the real Store.
  LIBS rocksweep_test_store rocksweep_results rocksweep_sweep SQLiteCpp SQLite::SQLite3
  LABELS unit)
set_source_files_properties(test_fragments.cpp test_report_cli.cpp test_incidence_cli.cpp test_trajectory_cli.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# Drives the real `rocksweep` executable (charts, predict; and run on the smoke sweep).
rocksweep_add_gtest(results_cli_tests
  SOURCES test_results_cli.cpp test_report_cli.cpp test_incidence_cli.cpp test_trajectory_cli.cpp
  LIBS rocksweep_test_store rocksweep_results rocksweep_sweep SQLiteCpp SQLite::SQLite3 nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(results_cli_tests rocksweep)
# GCC 12 reports a false -Wrestrict inside inlined std::string concatenation (GCC bug 105329).
set_source_files_properties(test_results_cli.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
