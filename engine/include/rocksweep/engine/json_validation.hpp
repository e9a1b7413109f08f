#pragma once
// JSON reading and schema validation live in the common library
// (common/include/rocksweep/common/json_validation.hpp); these names keep engine-namespace callers
// compiling.
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/engine/input_error.hpp>

namespace rocksweep::engine {
using common::parseJsonText;
using common::readJsonFile;
using common::validateAgainstSchema;
}  // namespace rocksweep::engine
