# rocksweep_results: PSD, relative breakage, charts, predict, design fit - computed from job records
# (results::StoreContents, read from a store by sweep::readFinishedJobs). No SQLite, never the engine.
add_library(rocksweep_results
  src/psd.cpp
  src/interval.cpp
  src/relative_breakage.cpp
  src/job_record.cpp
  src/job_metrics.cpp
  src/csv_format.cpp
  src/chart_data.cpp
  src/gnuplot_scripts.cpp
  src/gnuplot_runner.cpp
  src/parameter_set.cpp
  src/charts.cpp
  src/predict.cpp
  src/design_fit.cpp
  src/two_part_fit.cpp
  src/fragment_fits.cpp
  src/fragment_export.cpp
  src/launch_metrics.cpp
  src/trajectory_export.cpp
  src/predict_distribution.cpp
  src/report_html.cpp
)
add_library(rocksweep::results ALIAS rocksweep_results)
target_include_directories(rocksweep_results
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rocksweep_results
  PUBLIC rocksweep_common nlohmann_json::nlohmann_json
  PRIVATE Eigen3::Eigen Boost::boost)
rocksweep_set_warnings(rocksweep_results)
# Compiled alone: their file-local helpers (writeText, num, ...) share names with charts.cpp's.
set_source_files_properties(src/fragment_fits.cpp src/fragment_export.cpp src/predict_distribution.cpp src/report_html.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
