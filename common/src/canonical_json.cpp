#include <rocksweep/common/canonical_json.hpp>

#include <cmath>

namespace rocksweep::common {

nlohmann::json canonicalize(const nlohmann::json& doc) {
  switch (doc.type()) {
    case nlohmann::json::value_t::object: {
      nlohmann::json out = nlohmann::json::object();
      for (auto it = doc.begin(); it != doc.end(); ++it) out[it.key()] = canonicalize(it.value());
      return out;
    }
    case nlohmann::json::value_t::array: {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& v : doc) out.push_back(canonicalize(v));
      return out;
    }
    case nlohmann::json::value_t::number_float: {
      const double x = doc.get<double>();
      constexpr double kExactIntegerLimit = 9007199254740992.0;  // 2^53: every integer below is exact
      if (std::isfinite(x) && std::trunc(x) == x && std::fabs(x) <= kExactIntegerLimit)
        return static_cast<std::int64_t>(x);  // also maps -0.0 to 0
      return x;
    }
    case nlohmann::json::value_t::number_unsigned: {
      // Unsigned and signed integers of the same value must hash alike.
      const auto u = doc.get<std::uint64_t>();
      if (u <= static_cast<std::uint64_t>(INT64_MAX)) return static_cast<std::int64_t>(u);
      return doc;
    }
    default:
      return doc;
  }
}

std::string canonicalDump(const nlohmann::json& doc) { return canonicalize(doc).dump(); }

}  // namespace rocksweep::common
