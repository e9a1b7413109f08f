rocksweep_add_gtest(breakage_tests
  SOURCES
    test_ab_t10.cpp
    test_progeny_curve.cpp
    test_fragment_sizes.cpp
    test_laguerre.cpp
    test_breakage_engine.cpp
    test_breakage_event.cpp
    test_crushed_chain.cpp
    test_fragment_launch.cpp
    test_stop_rule.cpp
    test_calibrate_cli.cpp
  LIBS rocksweep_engine Eigen3::Eigen ${VOROPP_LIBRARY}
  LABELS unit physics)
# The calibrate test drives the CLI.
add_dependencies(breakage_tests rocksweep)
# Thirty-odd small rockfall runs to the cap and back (a few seconds): not under the sanitizers' unit label.
rocksweep_add_gtest(stop_bound_tests
  SOURCES
    test_stop_bound.cpp
  LIBS rocksweep_engine Eigen3::Eigen ${VOROPP_LIBRARY}
  LABELS integration physics)
# The crushed chain on two main-job scenes (about 4 s): not under the sanitizers' unit label.
rocksweep_add_gtest(crushed_chain_field_tests
  SOURCES
    test_crushed_chain_field.cpp
  LIBS rocksweep_engine Eigen3::Eigen ${VOROPP_LIBRARY}
  LABELS integration physics)
