#pragma once
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::sweep {

// A parameter address inside a scene: "drop_height_m", "block.diameter_m",
// "particles[1].radius_m" (an optional leading "$." is accepted). Keys are [A-Za-z0-9_-]+.
class JsonPath {
 public:
  using Segment = std::variant<std::string, std::size_t>;  // object key or array index

  // Returns std::nullopt and sets `error` when the text is not a valid path.
  static std::optional<JsonPath> parse(const std::string& text, std::string& error);

  const std::string& text() const noexcept { return text_; }
  const std::vector<Segment>& segments() const noexcept { return segments_; }

  // Points into `doc`, or nullptr when the path does not exist there.
  const nlohmann::json* find(const nlohmann::json& doc) const;
  // Sets the value, creating missing objects on the way. Returns false (and sets `error`) when an
  // array index is out of range or a segment crosses a non-container value.
  bool set(nlohmann::json& doc, const nlohmann::json& value, std::string& error) const;

  // True when one path is a prefix of the other (setting both would conflict).
  bool overlaps(const JsonPath& other) const;

 private:
  std::string text_;
  std::vector<Segment> segments_;
};

}  // namespace rocksweep::sweep
