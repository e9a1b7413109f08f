# Breakage sources (engine/src/breakage/*.cpp) are added to rocksweep_engine here.
target_sources(rocksweep_engine PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/ab_t10.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/progeny_curve.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/fragment_sizes.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/laguerre_fragmenter.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/fragmentation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/fragment_placement.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/psd.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/fragment_release.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/breakage_event.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/ab_t10_hook.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/breakage_bound.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/fragment_launch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/polyhedral_breakage.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/polyhedral_event.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/breakage/simulation_host.cpp
)
