rocksweep_add_gtest(common_tests
  SOURCES test_suggest.cpp test_schema_facts.cpp test_doc_versions.cpp test_mass_median.cpp test_house_rules.cpp
  # The engine for its model version only (test_doc_versions.cpp: the docs state it).
  LIBS rocksweep_common rocksweep_engine
  LABELS unit)
