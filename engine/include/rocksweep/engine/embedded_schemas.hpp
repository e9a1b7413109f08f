#pragma once
#include <string>
#include <string_view>

namespace rocksweep::engine {
// Text of schemas/<name>.schema.json, compiled into the binary (cmake/embed_schemas.cmake).
std::string_view schemaText(const std::string& name);
}  // namespace rocksweep::engine
