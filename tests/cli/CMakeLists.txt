# The real `rocksweep` executable as a new user meets it: every trap of issue 13's table (F1-F14)
# and of issue 30 (T1-T9, the out/ folder), and the generated documentation (man page, bash
# completion, defaults in --help, --json).
rocksweep_add_gtest(cli_tests
  SOURCES test_cli_traps.cpp test_cli_docs.cpp test_cli_issue30.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS integration)
add_dependencies(cli_tests rocksweep rocksweep_docs)
target_compile_definitions(cli_tests PRIVATE ROCKSWEEP_CLI_BUILD_DIR="${CMAKE_BINARY_DIR}/cli")
