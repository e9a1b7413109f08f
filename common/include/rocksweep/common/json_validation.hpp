#pragma once
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace rocksweep::common {

// Validates `document` against the embedded schema `schema_name` (e.g. "scene", "sweep").
// Throws InputError naming the JSON path ("$.materials.rock.poisson_ratio") and the rule broken
// (including the allowed range, taken from the schema's minimum/maximum). An unknown key is
// reported at its own path with the nearest allowed key ("unknown key 'drop_hieght_m' at $; did
// you mean 'drop_height_m'?"). Thread-safe.
void validateAgainstSchema(const nlohmann::json& document, const std::string& schema_name);

// Reads and parses a JSON file; throws InputError on an unreadable file or a syntax error
// (the message names the file, line and column). Rejects files larger than 64 MiB and nesting
// deeper than 64 levels so hostile input cannot exhaust memory or stack.
nlohmann::json readJsonFile(const std::filesystem::path& path);

// Parses JSON text with the same limits as readJsonFile; `what` names the source in messages.
nlohmann::json parseJsonText(const std::string& text, const std::string& what);

}  // namespace rocksweep::common
