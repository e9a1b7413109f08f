# rocksweep_common: what every module needs and nothing else - bounded JSON reading, schema
# validation against the embedded schemas (and their defaults), InputError, name suggestions, SHA-256,
# canonical JSON (the input of every job id and study run-cache key), and the few scene facts
# (equivalent diameter, default gravity) read by more than one module, and the warnings for scene
# values that look like another unit.
add_library(rocksweep_common
  src/canonical_json.cpp
  src/json_validation.cpp
  src/mass_median.cpp
  src/output_paths.cpp
  src/progress.cpp
  src/scene_facts.cpp
  src/sha256.cpp
  src/suggest.cpp
  src/unit_warnings.cpp
  ${ROCKSWEEP_EMBEDDED_SCHEMAS_CPP}
)
add_library(rocksweep::common ALIAS rocksweep_common)
target_include_directories(rocksweep_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 (Debian libssl-dev)
target_link_libraries(rocksweep_common PUBLIC nlohmann_json::nlohmann_json PRIVATE valijson OpenSSL::Crypto)
rocksweep_set_warnings(rocksweep_common)
# GCC 12 reports a false -Wrestrict inside valijson's inlined std::string code (GCC bug 105329).
set_source_files_properties(src/json_validation.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
