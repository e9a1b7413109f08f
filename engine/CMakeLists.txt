# rocksweep_engine: the DEM + breakage library. Knows nothing of sweeps, SQLite, MPI or charts.
add_library(rocksweep_engine
  src/simulate.cpp
  src/particle_store.cpp
  src/material.cpp
  src/neighbor_list.cpp
  src/contact/sphere_kernels.cpp
  src/integrate/verlet.cpp
  src/integrate/time_step.cpp
  src/integrate/spatial_sort.cpp
  src/integrate/sleeping.cpp
  src/contact/virtual_unloading.cpp
  src/contact/chain_relaxation.cpp
  src/contact/contact_queries.cpp
  src/contact/pass_through.cpp
  src/integrate/free_flight.cpp
  src/simulation.cpp
  src/scene/scene_parser.cpp
  src/scene/rockfall_setup.cpp
  src/io/result_writer.cpp
  src/io/snapshot_writer.cpp
  src/contact/sphere_pair_pass.cpp
)
include(${CMAKE_CURRENT_SOURCE_DIR}/shape.cmake)
add_library(rocksweep::engine ALIAS rocksweep_engine)
target_include_directories(rocksweep_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${VOROPP_INCLUDE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(rocksweep_engine
  PUBLIC rocksweep_common nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE ${VOROPP_LIBRARY} Boost::boost ${HDF5_C_LIBRARIES})
rocksweep_set_warnings(rocksweep_engine)
# The step loop is the hot path: full optimisation even when the project builds RelWithDebInfo.
# (No -march=native / -ffast-math: results must be bit-identical across machines;
# -fno-math-errno only lets sqrt compile to the bare instruction, results are unchanged.)
set_source_files_properties(src/contact/sphere_kernels.cpp src/contact/sphere_pair_pass.cpp src/integrate/verlet.cpp src/simulation.cpp src/neighbor_list.cpp src/integrate/free_flight.cpp
  PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
include(${CMAKE_CURRENT_SOURCE_DIR}/breakage.cmake)
# Breakage sources (engine/src/breakage/*.cpp) are added to rocksweep_engine here.
