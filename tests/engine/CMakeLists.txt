rocksweep_add_gtest(engine_tests
  SOURCES test_json_validation.cpp
          test_contact_physics.cpp
          test_integration_error.cpp
          test_contact_law.cpp
          test_neighbor_list.cpp
          test_particle_store.cpp
          test_scene_input.cpp
          test_rockfall_scene.cpp
          test_breakage_hook_contract.cpp
          test_pass_through.cpp
          test_sleeping.cpp
          test_slope.cpp
          test_examples.cpp
  LIBS rocksweep_engine
  LABELS unit)

# The contact kernels and the integrator on their own: two or three bodies, no Simulation (issue 27).
rocksweep_add_gtest(kernel_tests
  SOURCES test_kernels.cpp
          test_sphere_pair_lanes.cpp
  LIBS rocksweep_engine Eigen3::Eigen
  LABELS unit)

# Runs the `rocksweep` executable (built by the default target).
rocksweep_add_gtest(engine_cli_tests
  SOURCES test_cli_simulate.cpp
          test_cli_validate.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration)

# Breakage insertion must not place fragments inside other bodies (runs a breakage scene: voro++).
rocksweep_add_gtest(overlap_regression_tests
  SOURCES test_overlap_regression.cpp
  LIBS rocksweep_engine Eigen3::Eigen ${VOROPP_LIBRARY}
  LABELS unit)

# Snapshots never change a run; frames inside a free-flight jump (read back with the HDF5 C API).
rocksweep_add_gtest(snapshot_flight_tests
  SOURCES test_snapshot_flight.cpp
  LIBS rocksweep_engine Eigen3::Eigen HDF5::HDF5 ${VOROPP_LIBRARY}
  LABELS unit physics)
