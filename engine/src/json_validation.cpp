#include <rocksweep/engine/embedded_schemas.hpp>
#include <rocksweep/engine/input_error.hpp>
#include <rocksweep/engine/json_validation.hpp>

#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

namespace rocksweep::engine {
namespace {

constexpr std::size_t kMaxJsonBytes = 64u << 20;
constexpr int kMaxJsonDepth = 64;

// valijson contexts look like {"<root>", "[materials]", "[rock]", "[0]"}; users read "$.materials.rock[0]".
std::string toJsonPath(const std::vector<std::string>& context) {
  std::string path = "$";
  for (const auto& c : context) {
    if (c == "<root>") continue;
    std::string inner = c;
    if (inner.size() >= 2 && inner.front() == '[' && inner.back() == ']') inner = inner.substr(1, inner.size() - 2);
    if (!inner.empty() && inner.find_first_not_of("0123456789") == std::string::npos) {
      path += "[" + inner + "]";
    } else {
      if (inner.size() >= 2 && inner.front() == '"' && inner.back() == '"') inner = inner.substr(1, inner.size() - 2);
      path += "." + inner;
    }
  }
  return path;
}

// Walks the schema along a JSON path to find the allowed range / description, so the message
// says what *is* allowed and not only what failed.
std::string allowedHint(const nlohmann::json& schema, const nlohmann::json& document, const std::vector<std::string>& context) {
  const nlohmann::json* node = &schema;
  const nlohmann::json* doc = &document;
  auto resolve = [&](const nlohmann::json* n) {
    for (int guard = 0; guard < 8 && n->is_object() && n->contains("$ref"); ++guard) {
      std::string ref = (*n)["$ref"].get<std::string>();
      if (ref.rfind("#/", 0) != 0) break;
      nlohmann::json::json_pointer ptr(ref.substr(1));
      if (!schema.contains(ptr)) break;
      n = &schema.at(ptr);
    }
    return n;
  };
  for (const auto& c : context) {
    if (c == "<root>") continue;
    std::string key = c;
    if (key.size() >= 2 && key.front() == '[' && key.back() == ']') key = key.substr(1, key.size() - 2);
    if (key.size() >= 2 && key.front() == '"' && key.back() == '"') key = key.substr(1, key.size() - 2);
    node = resolve(node);
    if (!node->is_object()) return {};
    if (doc && doc->is_array()) {
      doc = nullptr;
      if (node->contains("items")) node = &(*node)["items"]; else return {};
      continue;
    }
    if (doc && doc->is_object() && doc->contains(key)) doc = &(*doc)[key]; else doc = nullptr;
    if (node->contains("properties") && (*node)["properties"].contains(key)) {
      node = &(*node)["properties"][key];
    } else if (node->contains("additionalProperties") && (*node)["additionalProperties"].is_object()) {
      node = &(*node)["additionalProperties"];
    } else {
      return {};
    }
  }
  node = resolve(node);
  if (!node->is_object()) return {};
  std::ostringstream hint;
  bool has_min = node->contains("minimum") || node->contains("exclusiveMinimum");
  bool has_max = node->contains("maximum") || node->contains("exclusiveMaximum");
  if (has_min || has_max) {
    hint << "allowed range: ";
    if (node->contains("exclusiveMinimum")) hint << "(" << (*node)["exclusiveMinimum"].dump();
    else if (node->contains("minimum")) hint << "[" << (*node)["minimum"].dump();
    else hint << "(-inf";
    hint << ", ";
    if (node->contains("exclusiveMaximum")) hint << (*node)["exclusiveMaximum"].dump() << ")";
    else if (node->contains("maximum")) hint << (*node)["maximum"].dump() << "]";
    else hint << "inf)";
  }
  if (node->contains("enum")) hint << (hint.tellp() > 0 ? "; " : "") << "allowed values: " << (*node)["enum"].dump();
  if (node->contains("properties") && node->value("additionalProperties", true) == false) {
    std::string keys;
    for (auto it = (*node)["properties"].begin(); it != (*node)["properties"].end(); ++it) keys += (keys.empty() ? "" : ", ") + it.key();
    hint << (hint.tellp() > 0 ? "; " : "") << "allowed keys: " << keys;
  }
  return hint.str();
}

struct CompiledSchema {
  nlohmann::json text;
  valijson::Schema schema;
};

const CompiledSchema& compiled(const std::string& name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<CompiledSchema>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[name];
  if (!slot) {
    auto c = std::make_unique<CompiledSchema>();
    c->text = nlohmann::json::parse(schemaText(name));
    valijson::SchemaParser parser;
    valijson::adapters::NlohmannJsonAdapter adapter(c->text);
    parser.populateSchema(adapter, c->schema);
    slot = std::move(c);
  }
  return *slot;
}

int depthOf(const nlohmann::json& j, int depth) {
  if (depth > kMaxJsonDepth) return depth;
  int deepest = depth;
  if (j.is_structured())
    for (const auto& child : j) deepest = std::max(deepest, depthOf(child, depth + 1));
  return deepest;
}

// Deepest [ / { nesting of JSON text, skipping strings. Linear; builds nothing. On malformed text
// the count may be off, and the parser then reports the syntax error.
int nestingDepth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (in_string) {
      if (ch == '\\') ++i;
      else if (ch == '"') in_string = false;
    } else if (ch == '"') {
      in_string = true;
    } else if (ch == '[' || ch == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
  return deepest;
}

}  // namespace

void validateAgainstSchema(const nlohmann::json& document, const std::string& schema_name) {
  const CompiledSchema& c = compiled(schema_name);
  valijson::Validator validator(valijson::Validator::kStrongTypes);
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter adapter(document);
  if (validator.validate(c.schema, adapter, &results)) return;
  // The deepest error is the most specific one; valijson reports the enclosing failures too.
  valijson::ValidationResults::Error error, best;
  std::size_t best_depth = 0;
  bool first = true;
  while (results.popError(error)) {
    if (first || error.context.size() > best_depth) {
      best = error;
      best_depth = error.context.size();
      first = false;
    }
  }
  std::string message = best.description;
  std::string hint = allowedHint(c.text, document, best.context);
  if (!hint.empty()) message += " (" + hint + ")";
  throw InputError(toJsonPath(best.context), message + " [" + schema_name + " schema]");
}

nlohmann::json parseJsonText(const std::string& text, const std::string& what) {
  if (text.size() > kMaxJsonBytes) throw InputError("$", what + " is larger than 64 MiB");
  // Depth is checked on the text before parsing, so a 10^6-deep "[[[[..." never builds a tree.
  // (Not with a parser callback: nlohmann's callback parser rescans the parent container at every
  // closing brace, quadratic in the length of an array of objects: 10^5 particles took 55 s.)
  if (nestingDepth(text) > kMaxJsonDepth)
    throw InputError("$", what + " nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw InputError("$", what + " is not valid JSON: " + e.what());
  }
  if (depthOf(doc, 0) > kMaxJsonDepth)
    throw InputError("$", what + " nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  return doc;
}

nlohmann::json readJsonFile(const std::filesystem::path& path) {
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError("", "cannot read " + path.string() + ": " + ec.message());
  if (size > kMaxJsonBytes) throw InputError("$", path.string() + " is larger than 64 MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("", "cannot open " + path.string());
  std::ostringstream buf;
  buf << in.rdbuf();
  return parseJsonText(buf.str(), path.string());
}

}  // namespace rocksweep::engine
