# rocksweep_engine: the DEM + breakage library. Knows nothing of sweeps, SQLite, MPI or charts.
add_library(rocksweep_engine
  src/json_validation.cpp
  src/simulate.cpp
)
add_library(rocksweep::engine ALIAS rocksweep_engine)
target_include_directories(rocksweep_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${VOROPP_INCLUDE_DIR})
target_link_libraries(rocksweep_engine
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE rocksweep_schemas valijson ${VOROPP_LIBRARY} Boost::boost)
rocksweep_set_warnings(rocksweep_engine)
# GCC 12 reports a false -Wrestrict inside valijson's inlined std::string code (GCC bug 105329).
set_source_files_properties(src/json_validation.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
include(${CMAKE_CURRENT_SOURCE_DIR}/breakage.cmake)
