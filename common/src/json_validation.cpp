#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/suggest.hpp>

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

namespace rocksweep::common {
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

std::string unquoted(const std::string& c) {
  std::string key = c;
  if (key.size() >= 2 && key.front() == '[' && key.back() == ']') key = key.substr(1, key.size() - 2);
  if (key.size() >= 2 && key.front() == '"' && key.back() == '"') key = key.substr(1, key.size() - 2);
  return key;
}

// The schema node and the document node at a valijson context (either null where the walk
// leaves what it can follow).
struct Located {
  const nlohmann::json* schema = nullptr;
  const nlohmann::json* doc = nullptr;
};

Located locate(const nlohmann::json& schema, const nlohmann::json& document, const std::vector<std::string>& context) {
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
    const std::string key = unquoted(c);
    node = resolve(node);
    if (!node->is_object()) return {};
    if (doc && doc->is_array()) {
      const bool index = !key.empty() && key.find_first_not_of("0123456789") == std::string::npos;
      doc = index && std::stoull(key) < doc->size() ? &(*doc)[std::stoull(key)] : nullptr;
      if (node->contains("items"))
        node = &(*node)["items"];
      else
        return {};
      continue;
    }
    if (doc && doc->is_object() && doc->contains(key))
      doc = &(*doc)[key];
    else
      doc = nullptr;
    if (node->contains("properties") && (*node)["properties"].contains(key)) {
      node = &(*node)["properties"][key];
    } else if (node->contains("additionalProperties") && (*node)["additionalProperties"].is_object()) {
      node = &(*node)["additionalProperties"];
    } else {
      return {};
    }
  }
  node = resolve(node);
  return {node->is_object() ? node : nullptr, doc};
}

std::vector<std::string> allowedKeys(const nlohmann::json& node) {
  std::vector<std::string> keys;
  if (node.contains("properties"))
    for (auto it = node["properties"].begin(); it != node["properties"].end(); ++it) keys.push_back(it.key());
  return keys;
}

// Says what *is* allowed at a failing node (range, values, keys), not only what failed.
std::string allowedHint(const Located& at) {
  if (!at.schema) return {};
  const nlohmann::json& node = *at.schema;
  std::ostringstream hint;
  bool has_min = node.contains("minimum") || node.contains("exclusiveMinimum");
  bool has_max = node.contains("maximum") || node.contains("exclusiveMaximum");
  if (has_min || has_max) {
    hint << "allowed range: ";
    if (node.contains("exclusiveMinimum"))
      hint << "(" << node["exclusiveMinimum"].dump();
    else if (node.contains("minimum"))
      hint << "[" << node["minimum"].dump();
    else
      hint << "(-inf";
    hint << ", ";
    if (node.contains("exclusiveMaximum"))
      hint << node["exclusiveMaximum"].dump() << ")";
    else if (node.contains("maximum"))
      hint << node["maximum"].dump() << "]";
    else
      hint << "inf)";
  }
  if (node.contains("enum")) hint << (hint.tellp() > 0 ? "; " : "") << "allowed values: " << node["enum"].dump();
  if (node.contains("properties") && node.value("additionalProperties", true) == false) {
    std::string keys;
    for (const auto& k : allowedKeys(node)) keys += (keys.empty() ? "" : ", ") + k;
    hint << (hint.tellp() > 0 ? "; " : "") << "allowed keys: " << keys;
  }
  return hint.str();
}

// The first key of the document object that its schema does not allow (additionalProperties
// false), or "" when there is none.
std::string unknownKey(const Located& at) {
  if (!at.schema || !at.doc || !at.doc->is_object()) return {};
  const nlohmann::json& node = *at.schema;
  if (!node.contains("properties") || node.value("additionalProperties", true) != false) return {};
  for (auto it = at.doc->begin(); it != at.doc->end(); ++it)
    if (!node["properties"].contains(it.key())) return it.key();
  return {};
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
      if (ch == '\\')
        ++i;
      else if (ch == '"')
        in_string = false;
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
  const Located at = locate(c.text, document, best.context);
  const std::string path = toJsonPath(best.context);
  if (const std::string key = unknownKey(at); !key.empty()) {
    const std::vector<std::string> keys = allowedKeys(*at.schema);
    const std::string near = nearestName(key, keys);
    std::string allowed;
    for (const auto& k : keys) allowed += (allowed.empty() ? "" : ", ") + k;
    throw InputError(path + "." + key, "unknown key '" + key + "' at " + path +
                                           (near.empty() ? "" : "; did you mean '" + near + "'?") + " (allowed keys: " + allowed +
                                           ") [" + schema_name + " schema]");
  }
  // {"not": {"required": [a, b]}}: keys that exclude each other. valijson only says "should not
  // validate against schema specified in 'not' constraint".
  if (at.schema && best.description.find("'not' constraint") != std::string::npos) {
    const auto& n = (*at.schema).value("not", nlohmann::json::object());
    if (n.contains("required") && n["required"].is_array() && !n["required"].empty()) {
      std::string keys;
      for (std::size_t i = 0; i < n["required"].size(); ++i)
        keys += std::string(i == 0                          ? ""
                            : i + 1 == n["required"].size() ? " and "
                                                            : ", ") +
                "'" + n["required"][i].get<std::string>() + "'";
      throw InputError(path, keys + " exclude each other: give only one of them [" + schema_name + " schema]");
    }
  }
  std::string message = best.description;
  const std::string hint = allowedHint(at);
  if (!hint.empty()) message += " (" + hint + ")";
  throw InputError(path, message + " [" + schema_name + " schema]");
}

const nlohmann::json& schemaDefault(const std::string& schema_name, const std::string& pointer) {
  const nlohmann::json& schema = compiled(schema_name).text;
  const nlohmann::json::json_pointer at(pointer + "/default");
  if (!schema.contains(at)) throw std::logic_error(schema_name + " schema states no default at " + pointer);
  return schema.at(at);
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

}  // namespace rocksweep::common
