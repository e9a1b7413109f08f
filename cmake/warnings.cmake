# rocksweep_set_warnings(target): the project's one warning policy.
function(rocksweep_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  # GCC 12 at -O2/-O3 reports false -Wrestrict inside libstdc++'s inlined std::string code
  # (GCC bug 105329); it fires on ordinary string concatenation, so it cannot be kept as an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  # In a unity build every source is an included file, and GCC then reports each test fixture from
  # an anonymous namespace as -Wsubobject-linkage (meant for headers); file by file it is silent.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_UNITY_BUILD)
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
  endif()
  if(ROCKSWEEP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
