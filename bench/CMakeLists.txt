# Benchmark driver (not a test): bench/run_vs_liggghts.sh runs it next to LIGGGHTS.
add_executable(rocksweep_bench pile_bench.cpp)
target_link_libraries(rocksweep_bench PRIVATE rocksweep_engine)
rocksweep_set_warnings(rocksweep_bench)
