# Polyhedral shapes (engine/src/shape/*.cpp), added to rocksweep_engine here; docs/POLYHEDRA.md.
# qhull (reentrant C library, Debian libqhull-dev) takes convex hulls of vertex lists.
find_package(Qhull REQUIRED CONFIG)
target_sources(rocksweep_engine PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/mass_properties.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/convex_polyhedron.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/rigid_rotation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/narrow_phase.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/polyhedral_contact_law.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/power_weight_fit.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/polyhedral_fragmenter.cpp
  # Polyhedra in the Simulation and the scene (phase B, docs/POLYHEDRA.md §8).
  ${CMAKE_CURRENT_SOURCE_DIR}/src/contact/polyhedral_contacts.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scene/shape_input.cpp
)
target_link_libraries(rocksweep_engine PRIVATE Qhull::qhull_r)
# The contact kernels run in the step loop (see engine/CMakeLists.txt for why these flags).
set_source_files_properties(src/shape/narrow_phase.cpp src/shape/polyhedral_contact_law.cpp src/shape/rigid_rotation.cpp
  PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
