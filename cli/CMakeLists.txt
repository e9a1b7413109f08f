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
)
target_link_libraries(rocksweep PRIVATE rocksweep_engine CLI11::CLI11)
if(TARGET rocksweep_sweep)
  target_link_libraries(rocksweep PRIVATE rocksweep_sweep)
endif()
if(TARGET rocksweep_studies)
  target_link_libraries(rocksweep PRIVATE rocksweep_studies)
endif()
if(TARGET rocksweep_results)
  target_link_libraries(rocksweep PRIVATE rocksweep_results)
endif()
rocksweep_set_warnings(rocksweep)
