#include <rocksweep/studies/validation_protocol.hpp>

#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/sha256.hpp>
#include <rocksweep/results/job_metrics.hpp>

#include <fstream>
#include <iterator>
#include <string>

namespace rocksweep::studies {
namespace {

using common::InputError;
using nlohmann::json;

const json& protocolDefault(const std::string& pointer) { return common::schemaDefault("validation_protocol", pointer); }

struct Span {
  std::uint64_t first, last;  // inclusive
  std::string what;
};

Span spanOf(const SeedRange& r, std::uint64_t stride, std::size_t cases, const std::string& what) {
  return {r.first, r.first + stride * (cases ? cases - 1 : 0) + r.per_case - 1, what};
}

bool overlap(const Span& a, const Span& b) { return a.first <= b.last && b.first <= a.last; }

}  // namespace

Protocol protocolFromJson(const json& doc, std::size_t cases, const std::string& where) {
  auto fail = [&](const std::string& path, const std::string& message) -> InputError {
    return InputError(path, (where.empty() ? std::string() : "protocol " + where + ": ") + message);
  };
  try {
    common::validateAgainstSchema(doc, "validation_protocol");
  } catch (const InputError& e) {
    throw fail(e.jsonPath(), e.message());
  }
  Protocol p;
  p.document = doc;
  p.name = doc.at("name");
  p.registered = doc.at("registered");
  p.objective = doc.at("objective");
  p.fragmented_share = doc.value("fragmented_share", results::defaultFragmentedShare());
  p.min_fragmented_runs = doc.value("min_fragmented_runs", protocolDefault("/properties/min_fragmented_runs").get<std::size_t>());
  p.max_failed_share = doc.value("max_failed_share", protocolDefault("/properties/max_failed_share").get<double>());
  p.min_prediction_seeds = protocolDefault("/definitions/min_prediction_seeds").get<std::size_t>();
  const json extend = doc.value("extend", json::object());
  p.max_extension_rounds =
      extend.value("max_rounds", protocolDefault("/properties/extend/properties/max_rounds").get<std::size_t>());
  const std::string spacing_default = protocolDefault("/properties/grid/items/properties/spacing");
  for (std::size_t a = 0; a < doc.at("grid").size(); ++a) {
    const json& axis = doc.at("grid")[a];
    const std::string at = "$.grid[" + std::to_string(a) + "]";
    GridAxis g;
    g.path = axis.at("path");
    g.values = axis.at("values").get<std::vector<json>>();
    g.log_spacing = axis.value("spacing", spacing_default) == "log";
    for (std::size_t b = 0; b < a; ++b)
      if (p.grid[b].path == g.path)
        throw fail(at + ".path", "'" + g.path + "' is already the path of $.grid[" + std::to_string(b) + "]");
    bool numeric = true;
    for (const json& v : g.values) numeric = numeric && v.is_number();
    for (std::size_t k = 1; numeric && k < g.values.size(); ++k)
      if (!(g.values[k].get<double>() > g.values[k - 1].get<double>()))
        throw fail(at + ".values[" + std::to_string(k) + "]", "the values of a numeric axis must ascend strictly");
    if (numeric && g.log_spacing)
      for (std::size_t k = 0; k < g.values.size(); ++k)
        if (!(g.values[k].get<double>() > 0))
          throw fail(at + ".values[" + std::to_string(k) + "]",
                     "a log-spaced axis needs positive values (or \"spacing\": \"linear\")");
    p.grid.push_back(std::move(g));
  }
  const json& seeds = doc.at("seeds");
  p.selection = {seeds.at("selection").at("first").get<std::uint64_t>(), seeds.at("selection").at("per_case").get<std::size_t>()};
  p.prediction = {seeds.at("prediction").at("first").get<std::uint64_t>(),
                  seeds.at("prediction").at("per_case").get<std::size_t>()};
  p.case_stride = seeds.value("case_stride", protocolDefault("/properties/seeds/properties/case_stride").get<std::uint64_t>());
  for (const char* k : {"selection", "prediction"})
    if (seeds.at(k).at("per_case").get<std::uint64_t>() > p.case_stride)
      throw fail(std::string("$.seeds.") + k + ".per_case",
                 "more seeds per case than $.seeds.case_stride: cases would share seeds");
  const Span sel = spanOf(p.selection, p.case_stride, cases, "selection");
  const Span pred = spanOf(p.prediction, p.case_stride, cases, "prediction");
  constexpr std::uint64_t kMaxSeed = 9007199254740991ull;  // the scene schema's seed range
  for (const Span& s : {sel, pred})
    if (s.last > kMaxSeed) throw fail("$.seeds." + s.what + ".first", "the range runs past the largest seed 2^53 - 1");
  if (overlap(sel, pred)) throw fail("$.seeds.prediction", "the prediction seeds overlap the selection seeds");
  const json used = seeds.value("used_before", json::array());
  for (std::size_t u = 0; u < used.size(); ++u) {
    const Span before{used[u].at("first").get<std::uint64_t>(), used[u].at("last").get<std::uint64_t>(),
                      used[u].at("what").get<std::string>()};
    if (before.last < before.first) throw fail("$.seeds.used_before[" + std::to_string(u) + "].last", "below first");
    for (const Span& s : {sel, pred})
      if (overlap(s, before))
        throw fail("$.seeds." + s.what, "the " + s.what + " seeds " + std::to_string(s.first) + "-" + std::to_string(s.last) +
                                            " overlap seeds used before ($.seeds.used_before[" + std::to_string(u) +
                                            "]: " + before.what + ")");
  }
  if (doc.contains("lab_set")) {
    p.lab_set = NamedSet{doc.at("lab_set").at("name"), doc.at("lab_set").at("set")};
    p.lab_set_seeds = doc.at("lab_set").value("seeds_per_case", p.prediction.per_case);
    if (p.lab_set_seeds > p.prediction.per_case)
      throw fail("$.lab_set.seeds_per_case",
                 "more than the prediction seeds per case (" + std::to_string(p.prediction.per_case) + "): it runs those seeds");
  }
  if (doc.contains("resolution")) {
    p.resolution_seeds = doc.at("resolution").at("seeds_per_case");
    if (p.resolution_seeds > p.prediction.per_case)
      throw fail("$.resolution.seeds_per_case", "more than the prediction seeds per case (" +
                                                    std::to_string(p.prediction.per_case) + "): it reruns those seeds");
  }
  return p;
}

Protocol readProtocol(const std::filesystem::path& file, std::size_t cases, const std::string& option) {
  // One read serves the hash and the parse, so the hash is of the bytes that ran.
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(option, "cannot read the protocol file " + file.string());
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(option, "cannot read the protocol file " + file.string());
  Protocol p = protocolFromJson(common::parseJsonText(bytes, file.string()), cases, file.string());
  p.file = file.string();
  p.sha256 = common::sha256Hex(bytes);
  return p;
}

}  // namespace rocksweep::studies
