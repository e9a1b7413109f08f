# Polyhedral shapes (engine/src/shape/*.cpp), added to rocksweep_engine here; docs/POLYHEDRA.md.
# qhull (reentrant C library, Debian libqhull-dev) takes convex hulls of vertex lists.
find_package(Qhull REQUIRED CONFIG)
target_sources(rocksweep_engine PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/mass_properties.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/shape/convex_polyhedron.cpp
)
target_link_libraries(rocksweep_engine PRIVATE Qhull::qhull_r)
