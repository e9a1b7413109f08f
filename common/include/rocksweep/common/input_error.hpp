#pragma once
#include <stdexcept>
#include <string>

namespace rocksweep::common {

// Bad user input (malformed JSON, unknown key, out-of-range value, unreadable store). The CLI maps
// it to exit code 2; whoever throws it must not have changed any persistent state yet. The path is
// a JSON path ("$.parameters[1].values[0]") or a command-line option ("--db"); empty when neither
// applies (the message then names the file).
class InputError : public std::runtime_error {
 public:
  InputError(std::string json_path, const std::string& message)
      : std::runtime_error(json_path.empty() ? message : json_path + ": " + message),
        json_path_(std::move(json_path)),
        message_(message) {}
  const std::string& jsonPath() const noexcept { return json_path_; }
  // The message without the path prefix (for re-throwing under another path).
  const std::string& message() const noexcept { return message_; }

 private:
  std::string json_path_;
  std::string message_;
};

}  // namespace rocksweep::common
