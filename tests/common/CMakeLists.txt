rocksweep_add_gtest(common_tests
  SOURCES test_suggest.cpp test_schema_facts.cpp test_progress.cpp
  LIBS rocksweep_common
  LABELS unit)
