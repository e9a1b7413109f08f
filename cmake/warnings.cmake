# rocksweep_set_warnings(target): the project's one warning policy.
function(rocksweep_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(ROCKSWEEP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
