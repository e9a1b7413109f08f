# libFuzzer harnesses (ROCKSWEEP_FUZZ=ON, CC=clang CXX=clang++). The top level adds
# -fsanitize=fuzzer-no-link,address,undefined to every target so the libraries are instrumented;
# each harness links -fsanitize=fuzzer. How to run them: docs/HARDENING.md.
foreach(h scene sweep_spec store)
  add_executable(fuzz_${h} fuzz_${h}.cpp)
  target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  rocksweep_set_warnings(fuzz_${h})
endforeach()
target_link_libraries(fuzz_scene PRIVATE rocksweep_engine)
target_link_libraries(fuzz_sweep_spec PRIVATE rocksweep_sweep)
target_link_libraries(fuzz_store PRIVATE rocksweep_sweep rocksweep_results)
