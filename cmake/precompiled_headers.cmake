# rocksweep_precompile_headers(target HEADER...): the heavy third-party headers (nlohmann/json,
# Eigen, GoogleTest, CLI11) compiled once per target instead of once per unity batch (the clean
# build's CPU time, docs/HARDENING.md "CI time"). Sources with their own compile options or
# definitions (the -O3 step loop, the MPI C API file) cannot share the target's precompiled header
# and are compiled without it. Call it after those source properties are set.
option(ROCKSWEEP_PCH "Precompile the heavy third-party headers once per target" OFF)
function(rocksweep_precompile_headers target)
  if(NOT ROCKSWEEP_PCH)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE ${ARGN})
  get_target_property(sources ${target} SOURCES)
  foreach(s IN LISTS sources)
    get_source_file_property(options ${s} COMPILE_OPTIONS)
    get_source_file_property(definitions ${s} COMPILE_DEFINITIONS)
    if(options OR definitions)
      set_source_files_properties(${s} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
endfunction()
