#include <rocksweep/sweep/json_path.hpp>

#include <algorithm>
#include <cctype>

namespace rocksweep::sweep {
namespace {
bool isKeyChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; }
}  // namespace

std::optional<JsonPath> JsonPath::parse(const std::string& text, std::string& error) {
  JsonPath p;
  p.text_ = text;
  std::size_t i = 0;
  if (text.rfind("$.", 0) == 0) i = 2;
  if (text.size() > 256) {
    error = "path longer than 256 characters";
    return std::nullopt;
  }
  bool expect_key = true;
  while (i < text.size()) {
    if (expect_key) {
      std::size_t j = i;
      while (j < text.size() && isKeyChar(text[j])) ++j;
      if (j == i) {
        error = "expected a key at character " + std::to_string(i) + " of \"" + text + "\"";
        return std::nullopt;
      }
      p.segments_.emplace_back(text.substr(i, j - i));
      i = j;
      expect_key = false;
    } else if (text[i] == '.') {
      ++i;
      expect_key = true;
    } else if (text[i] == '[') {
      std::size_t j = i + 1;
      while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
      if (j == i + 1 || j >= text.size() || text[j] != ']' || j - i > 8) {
        error = "bad array index at character " + std::to_string(i) + " of \"" + text + "\"";
        return std::nullopt;
      }
      p.segments_.emplace_back(static_cast<std::size_t>(std::stoul(text.substr(i + 1, j - i - 1))));
      i = j + 1;
    } else {
      error = "unexpected '" + std::string(1, text[i]) + "' at character " + std::to_string(i) + " of \"" + text + "\"";
      return std::nullopt;
    }
  }
  if (expect_key) {
    error = "path \"" + text + "\" is empty or ends with '.'";
    return std::nullopt;
  }
  return p;
}

const nlohmann::json* JsonPath::find(const nlohmann::json& doc) const {
  const nlohmann::json* node = &doc;
  for (const auto& s : segments_) {
    if (const auto* key = std::get_if<std::string>(&s)) {
      if (!node->is_object() || !node->contains(*key)) return nullptr;
      node = &(*node)[*key];
    } else {
      const std::size_t idx = std::get<std::size_t>(s);
      if (!node->is_array() || idx >= node->size()) return nullptr;
      node = &(*node)[idx];
    }
  }
  return node;
}

bool JsonPath::set(nlohmann::json& doc, const nlohmann::json& value, std::string& error) const {
  nlohmann::json* node = &doc;
  for (const auto& s : segments_) {
    if (const auto* key = std::get_if<std::string>(&s)) {
      if (node->is_null()) *node = nlohmann::json::object();
      if (!node->is_object()) {
        error = "\"" + text_ + "\" crosses a value that is not an object (at \"" + *key + "\")";
        return false;
      }
      node = &(*node)[*key];
    } else {
      const std::size_t idx = std::get<std::size_t>(s);
      if (!node->is_array() || idx >= node->size()) {
        error = "\"" + text_ + "\": index [" + std::to_string(idx) + "] is not in the base scene";
        return false;
      }
      node = &(*node)[idx];
    }
  }
  *node = value;
  return true;
}

bool JsonPath::overlaps(const JsonPath& other) const {
  const std::size_t n = std::min(segments_.size(), other.segments_.size());
  return std::equal(segments_.begin(), segments_.begin() + static_cast<std::ptrdiff_t>(n), other.segments_.begin());
}

}  // namespace rocksweep::sweep
