# rocksweep_studies: studies that run the engine directly, outside a sweep store - the numerical
# convergence ladder, the stability suite, the drop-weight calibration and the field validation of
# paper Table 3. Scenes run through engine::runScene; B_r / d50 / PSD come from rocksweep_results.
# A held-out validation keeps its finished runs in a small SQLite run cache, to resume after a kill.
find_package(Threads REQUIRED)

add_library(rocksweep_studies
  src/parallel_runs.cpp
  src/report_files.cpp
  src/run_metrics.cpp
  src/convergence.cpp
  src/convergence_report.cpp
  src/stability_cases.cpp
  src/stability.cpp
  src/given_fragmentation.cpp
  src/validation_protocol.cpp
  src/run_cache.cpp
  src/held_out.cpp
  src/held_out_report.cpp
  src/field_validation.cpp
  src/sensitivity.cpp
  src/calibration.cpp
)
add_library(rocksweep::studies ALIAS rocksweep_studies)
target_include_directories(rocksweep_studies
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(rocksweep_studies
  PUBLIC rocksweep_engine rocksweep_common nlohmann_json::nlohmann_json
  # SQLite: the run cache of a resumable study (run_cache.cpp)
  PRIVATE rocksweep_results Threads::Threads SQLiteCpp SQLite::SQLite3)
rocksweep_set_warnings(rocksweep_studies)
# Unity build: held_out.cpp and stability.cpp each define their own kInf-like constants in an anonymous namespace.
set_source_files_properties(src/held_out.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
