# The one executable. Subcommand sources are listed here; each links the library it drives.
add_executable(rocksweep
  main.cpp
  simulate_command.cpp
  calibrate_command.cpp
  validate_command.cpp
  sweep_commands.cpp
  merge_command.cpp
  results_commands.cpp
  study_commands.cpp
  completion_command.cpp
  report_command.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/source_commit.cpp
)
target_link_libraries(rocksweep PRIVATE rocksweep_common rocksweep_engine rocksweep_sweep rocksweep_studies rocksweep_results
                                        CLI11::CLI11)
rocksweep_set_warnings(rocksweep)
target_include_directories(rocksweep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The commit the binary is built from, re-read at every build (reports name the code they ran on).
add_custom_target(rocksweep_source_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/source_commit.cpp
          -P ${CMAKE_SOURCE_DIR}/cmake/source_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/source_commit.cpp
  VERBATIM)
add_dependencies(rocksweep rocksweep_source_commit)
set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/generated/source_commit.cpp PROPERTIES GENERATED TRUE
                            SKIP_UNITY_BUILD_INCLUSION ON)

# Generated from the executable itself, so they never go stale: the man page (help2man, from
# `rocksweep --help` and every subcommand's --help) and the bash completion script.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/rocksweep.bash
  COMMAND $<TARGET_FILE:rocksweep> completion > ${CMAKE_CURRENT_BINARY_DIR}/rocksweep.bash
  DEPENDS rocksweep VERBATIM)
set(generated_docs ${CMAKE_CURRENT_BINARY_DIR}/rocksweep.bash)
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/rocksweep.1
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_manpage.sh ${HELP2MAN} $<TARGET_FILE:rocksweep>
            ${CMAKE_CURRENT_BINARY_DIR}/rocksweep.1
    DEPENDS rocksweep ${CMAKE_CURRENT_SOURCE_DIR}/make_manpage.sh VERBATIM)
  list(APPEND generated_docs ${CMAKE_CURRENT_BINARY_DIR}/rocksweep.1)
else()
  message(STATUS "help2man not found: no man page (scripts/install-deps.sh installs it)")
endif()
add_custom_target(rocksweep_docs ALL DEPENDS ${generated_docs})
