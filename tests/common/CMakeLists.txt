rocksweep_add_gtest(common_tests
  SOURCES test_suggest.cpp test_canonical_json.cpp test_schema_facts.cpp test_doc_versions.cpp test_mass_median.cpp test_house_rules.cpp test_progress.cpp
  # The engine for its model version only (test_doc_versions.cpp: the docs state it).
  LIBS rocksweep_common rocksweep_engine
  LABELS unit)
# Compiled alone: its file-local helpers (kRoot, readText) share names with test_doc_versions.cpp's.
set_source_files_properties(test_house_rules.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
