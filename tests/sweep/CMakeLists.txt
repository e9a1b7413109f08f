# Unit tests of the sweep module: the job function is injected, so they do not depend on the engine.
rocksweep_add_gtest(sweep_tests
  SOURCES
    test_job_id.cpp
    test_json_path.cpp
    test_expression.cpp
    test_sweep_spec.cpp
    test_store.cpp
    test_scheduler.cpp
    test_shard_merge.cpp
    test_adaptive_replicates.cpp
    test_store_metrics.cpp
  LIBS rocksweep_sweep rocksweep_results SQLiteCpp
  LABELS unit)
# Compiled alone: its helpers (finished, ...) share names with the other files' anonymous helpers.
set_source_files_properties(test_store_metrics.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# Compiled alone: its helpers (writeSpec, run, rows) share names with test_shard_merge.cpp's.
set_source_files_properties(test_adaptive_replicates.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# Integration tests: the real `rocksweep` executable on real small sweeps (engine included).
rocksweep_add_gtest(sweep_cli_tests
  SOURCES
    test_cli_malformed_specs.cpp
    test_cli_resume.cpp
    test_cli_examples.cpp
    test_cli_shards.cpp
  LIBS rocksweep_sweep SQLiteCpp HDF5::HDF5
  LABELS integration)
add_dependencies(sweep_cli_tests rocksweep)
