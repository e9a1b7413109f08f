rocksweep_add_gtest(engine_tests
  SOURCES test_json_validation.cpp
          test_contact_physics.cpp
  LIBS rocksweep_engine
  LABELS unit)
