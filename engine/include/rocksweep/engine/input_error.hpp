#pragma once
// InputError lives in the common library (common/include/rocksweep/common/input_error.hpp); this
// name keeps engine code that says engine::InputError compiling.
#include <rocksweep/common/input_error.hpp>

namespace rocksweep::engine {
using common::InputError;
}  // namespace rocksweep::engine
