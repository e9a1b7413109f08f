#pragma once
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace rocksweep::common {

// Text of schemas/<name>.schema.json, compiled into the binary (cmake/embed_schemas.cmake).
// Throws std::logic_error for an unknown name.
std::string_view schemaText(const std::string& name);

// The `default` a schema states at a JSON pointer into the schema, e.g.
// schemaDefault("scene", "/properties/gravity_m_s2") = 9.81. The schemas are the one home of
// every input default; code reads them here instead of repeating the number. Throws
// std::logic_error when the schema has no default there (a programming error).
const nlohmann::json& schemaDefault(const std::string& schema_name, const std::string& pointer);

}  // namespace rocksweep::common
