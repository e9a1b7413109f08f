#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace rocksweep::common {

// Canonical form of a JSON document, the input of every job hash:
// - object keys sorted (nlohmann::json keeps objects in a std::map, so dump() already sorts);
// - a floating-point number with an integral value in [-2^53, 2^53] becomes that integer, so 1, 1.0
//   and 1e0 are one value; -0.0 becomes 0;
// - every other double is written in the shortest form that round-trips (nlohmann's dtoa), so
//   0.1 and 0.10000000000000001 are one value.
// Invariant: canonicalize(parse(canonicalDump(x))) == canonicalize(x).
nlohmann::json canonicalize(const nlohmann::json& doc);
std::string canonicalDump(const nlohmann::json& doc);

}  // namespace rocksweep::common
