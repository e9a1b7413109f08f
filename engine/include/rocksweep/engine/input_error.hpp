#pragma once
#include <stdexcept>
#include <string>

namespace rocksweep::engine {

// Bad user input (malformed JSON, unknown key, out-of-range value). The CLI maps it to exit
// code 2; whoever throws it must not have changed any persistent state yet.
class InputError : public std::runtime_error {
 public:
  InputError(std::string json_path, const std::string& message)
      : std::runtime_error(json_path.empty() ? message : json_path + ": " + message),
        json_path_(std::move(json_path)) {}
  const std::string& jsonPath() const noexcept { return json_path_; }

 private:
  std::string json_path_;
};

}  // namespace rocksweep::engine
