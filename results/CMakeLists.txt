# rocksweep_results: PSD, relative breakage, charts; reads the store only, never runs the engine.
add_library(rocksweep_results
  src/psd.cpp
  src/relative_breakage.cpp
  src/store_reader.cpp
  src/job_metrics.cpp
  src/csv_format.cpp
  src/chart_data.cpp
  src/gnuplot_scripts.cpp
  src/gnuplot_runner.cpp
  src/charts.cpp
  src/predict.cpp
  src/design_fit.cpp
)
add_library(rocksweep::results ALIAS rocksweep_results)
target_include_directories(rocksweep_results
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# InputError and the bounded JSON parser come from rocksweep_common; results never links the engine.
target_link_libraries(rocksweep_results
  PUBLIC rocksweep_common nlohmann_json::nlohmann_json
  PRIVATE SQLiteCpp SQLite::SQLite3 Eigen3::Eigen Boost::boost)
rocksweep_set_warnings(rocksweep_results)
