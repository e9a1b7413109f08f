#pragma once
// Shared by the libFuzzer harnesses: what counts as a finding.
//
// Bad input must surface as common::InputError (CLI exit 2) or, for a damaged store, as a
// std::exception with a message (exit 1). A crash, a sanitizer report, a timeout, an out-of-memory
// or any other exception type is a finding. Harnesses that want the stricter rule (only
// InputError) call requireInputError().
#include <rocksweep/common/input_error.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

namespace rocksweep::fuzz {

// Aborts (a libFuzzer "crash") with the exception's text so the reproducer says what went wrong.
[[noreturn]] inline void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "FUZZ FINDING: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace rocksweep::fuzz
