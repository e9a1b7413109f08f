# Polyhedral building blocks (engine/src/shape), standalone: shapes, rotation, narrow phase,
# contact law, fragmenter.
rocksweep_add_gtest(shape_tests
  SOURCES
    test_convex_polyhedron.cpp
    test_rigid_rotation.cpp
    test_narrow_phase.cpp
    test_polyhedral_fragmenter.cpp
  LIBS rocksweep_engine Eigen3::Eigen ${VOROPP_LIBRARY}
  LABELS unit physics)

# Polyhedra in the engine (phase B): scene keys, the issue's physics checks through the
# Simulation (drop, tumble, stack, incline, pair impacts in space), polyhedral breakage,
# snapshots (read back with the HDF5 C API).
rocksweep_add_gtest(polyhedra_engine_tests
  SOURCES
    test_polyhedra_engine.cpp
    test_polyhedra_dynamics.cpp
    test_polyhedra_scene.cpp
    test_polyhedra_snapshots.cpp
    test_separated_pairs.cpp
  LIBS rocksweep_engine Eigen3::Eigen HDF5::HDF5
  LABELS unit physics)

# The polyhedral event on a main-job cube scene (about 8 s): not under the sanitizers' unit label.
rocksweep_add_gtest(polyhedral_event_field_tests
  SOURCES
    test_polyhedral_event_field.cpp
  LIBS rocksweep_engine Eigen3::Eigen
  LABELS integration physics)

# ParaView (pvpython) opens the polyhedral snapshots: skipped where ParaView is not installed.
add_test(NAME ParaView.ReadsPolyhedralSnapshotsAsPolyhedronCells
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.sh $<TARGET_FILE:rocksweep> ${PROJECT_SOURCE_DIR})
set_tests_properties(ParaView.ReadsPolyhedralSnapshotsAsPolyhedronCells PROPERTIES
  LABELS "integration" SKIP_RETURN_CODE 77 TIMEOUT 300)
