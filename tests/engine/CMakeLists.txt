rocksweep_add_gtest(engine_tests
  SOURCES test_json_validation.cpp
          test_contact_physics.cpp
          test_neighbor_list.cpp
          test_particle_store.cpp
          test_scene_input.cpp
          test_rockfall_scene.cpp
  LIBS rocksweep_engine
  LABELS unit)
