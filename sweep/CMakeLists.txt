# rocksweep_sweep: specs, job ids, the SQLite store, local and MPI execution. Uses engine and results.
# MPI calls live only in src/mpi_*.cpp, behind the MasterTransport interface (transport.hpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 job ids (Debian libssl-dev)
find_package(Threads REQUIRED)

add_library(rocksweep_sweep
  src/job_id.cpp
  src/json_path.cpp
  src/expression.cpp
  src/sweep_spec.cpp
  src/store.cpp
  src/store_lock.cpp
  src/execute_job.cpp
  src/local_transport.cpp
  src/scheduler.cpp
  src/status.cpp
  src/run_sweep.cpp
  src/hdf5_export.cpp
  src/store_check.cpp
  src/store_queries.cpp
  src/store_contents.cpp
  src/store_metrics.cpp
  src/store_import.cpp
  src/store_merge.cpp
  src/shard.cpp
  src/network_fs.cpp
  src/adaptive_replicates.cpp
)
add_library(rocksweep::sweep ALIAS rocksweep_sweep)
target_include_directories(rocksweep_sweep PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(rocksweep_sweep
  PUBLIC rocksweep_common rocksweep_engine nlohmann_json::nlohmann_json SQLiteCpp SQLite::SQLite3
  # B_r and the other per-job quantities of replicates by precision (adaptive_replicates.cpp)
  PRIVATE rocksweep_results
  PRIVATE OpenSSL::Crypto Threads::Threads HDF5::HDF5)
if(ROCKSWEEP_ENABLE_MPI)
  target_sources(rocksweep_sweep PRIVATE src/mpi_transport.cpp)
  target_link_libraries(rocksweep_sweep PRIVATE MPI::MPI_C)
  # C API only: keep Open MPI's deprecated C++ bindings out of this C++ file.
  set_source_files_properties(src/mpi_transport.cpp PROPERTIES COMPILE_DEFINITIONS "OMPI_SKIP_MPICXX=1;MPICH_SKIP_MPICXX=1")
else()
  target_sources(rocksweep_sweep PRIVATE src/mpi_disabled.cpp)
endif()
rocksweep_set_warnings(rocksweep_sweep)

# Scheduler overhead benchmark (bench/sweep_overhead.cpp): 10,000 tiny jobs through the store.
add_executable(sweep_overhead_bench EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/bench/sweep_overhead.cpp)  # bench/sweep_overhead.md
target_link_libraries(sweep_overhead_bench PRIVATE rocksweep_sweep)
rocksweep_set_warnings(sweep_overhead_bench)
