#pragma once
// Small helpers shared by the subcommand files: one message format for unreadable inputs, and
// one rule for output paths (common/output_paths.hpp).
#include <string>
#include <utility>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/output_paths.hpp>

namespace rocksweep::cli {

// Runs fn. A file that cannot be read (an InputError without a path: the library names the file,
// not the option) is re-thrown under `option`, so every such message reads
// "rocksweep: error: --db: 'x.db' is not a readable rocksweep store: ...", exit 2.
template <class F>
decltype(auto) forOption(const std::string& option, F&& fn) {
  try {
    return std::forward<F>(fn)();
  } catch (const common::InputError& e) {
    if (!e.jsonPath().empty()) throw;
    throw common::InputError(option, e.message());
  }
}

}  // namespace rocksweep::cli
