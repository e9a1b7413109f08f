# Benchmark drivers (not tests), outside `all`: the bench/ scripts build the one they run
# (cmake --build build --target NAME), and the build of the README commands and CI does not pay for them.
# bench/run_vs_liggghts.sh runs rocksweep_bench next to LIGGGHTS.
add_executable(rocksweep_bench EXCLUDE_FROM_ALL pile_bench.cpp)
target_link_libraries(rocksweep_bench PRIVATE rocksweep_engine)
rocksweep_set_warnings(rocksweep_bench)

# Polyhedral contact kernels against a sphere pair (bench/polyhedra_bench.cpp). libccd, if
# installed, adds its MPR and GJK+EPA on the same pairs for comparison (it is not a dependency).
add_executable(rocksweep_polyhedra_bench EXCLUDE_FROM_ALL polyhedra_bench.cpp)
target_link_libraries(rocksweep_polyhedra_bench PRIVATE rocksweep_engine ${VOROPP_LIBRARY})
find_library(CCD_LIBRARY NAMES ccd)
find_path(CCD_INCLUDE_DIR NAMES ccd/ccd.h)
if(CCD_LIBRARY AND CCD_INCLUDE_DIR)
  target_compile_definitions(rocksweep_polyhedra_bench PRIVATE ROCKSWEEP_BENCH_LIBCCD)
  target_link_libraries(rocksweep_polyhedra_bench PRIVATE ${CCD_LIBRARY})
endif()
rocksweep_set_warnings(rocksweep_polyhedra_bench)

# A box pile against a sphere pile in one run (bench/box_pile_bench.cpp, docs/POLYHEDRA.md).
add_executable(rocksweep_box_pile_bench EXCLUDE_FROM_ALL box_pile_bench.cpp)
target_link_libraries(rocksweep_box_pile_bench PRIVATE rocksweep_engine)
rocksweep_set_warnings(rocksweep_box_pile_bench)
