rocksweep_add_gtest(studies_tests
  SOURCES
    test_stability_quick.cpp
    test_convergence.cpp
    test_study_cli.cpp
    test_held_out.cpp
    test_held_out_guard.cpp
    test_run_cache.cpp
  LIBS rocksweep_studies rocksweep_results rocksweep_common SQLiteCpp
  LABELS studies)
