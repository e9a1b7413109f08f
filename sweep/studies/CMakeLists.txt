# rocksweep_studies: numerical studies over the engine (convergence ladder, stability suite).
# Runs scenes through runScene only; B_r / d50 / PSD come from rocksweep_results.
find_package(Threads REQUIRED)

add_library(rocksweep_studies
  src/parallel_runs.cpp
  src/report_files.cpp
  src/run_metrics.cpp
  src/convergence.cpp
  src/convergence_report.cpp
  src/stability_cases.cpp
  src/stability.cpp
  src/held_out.cpp
)
add_library(rocksweep::studies ALIAS rocksweep_studies)
target_include_directories(rocksweep_studies
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rocksweep_studies
  PUBLIC rocksweep_engine nlohmann_json::nlohmann_json
  PRIVATE rocksweep_results Threads::Threads)
rocksweep_set_warnings(rocksweep_studies)
