# Reliability and security hardening (issue 8): fault injection on the store, hostile input, MPI
# rank failure, corrupted stores, and regression tests of fuzzer findings. All drive the real
# `rocksweep` executable on tiny sweeps; the regression tests also call the libraries directly.
rocksweep_add_gtest(hardening_tests
  SOURCES
    test_kill_resume.cpp
    test_store_faults.cpp
    test_corrupt_store.cpp
    test_hostile_input.cpp
    test_mpi_rank_failure.cpp
    test_fuzz_regressions.cpp
  LIBS rocksweep_sweep rocksweep_results SQLiteCpp SQLite::SQLite3
  LABELS hardening integration)
add_dependencies(hardening_tests rocksweep)
