#pragma once
// The protocol of a held-out field validation, registered before the run (issue 26,
// docs/FIELD_VALIDATION.md "The registered protocol"): a committed file
// (schemas/validation_protocol.schema.json) holding the candidate grid of at most three free
// parameters, the rule that extends it when a winner sits on its edge, the objective, the seed
// ranges (disjoint from each other and from every range earlier tuning used) and the run counts.
// The report carries the file's SHA-256, so a reader can tell which registration it ran.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::studies {

struct GridAxis {
  std::string path;  // dotted scene key, e.g. breakage.selection_S_kg_J
  std::vector<nlohmann::json> values;
  bool log_spacing = true;  // an extension continues the ratio (log) or the difference (linear)
};

struct SeedRange {
  std::uint64_t first = 0;
  std::size_t per_case = 0;
};

struct NamedSet {
  std::string name;
  nlohmann::json set;  // dotted scene path -> value
};

struct Protocol {
  std::string file;    // as given ("" for a protocol built in memory)
  std::string sha256;  // of the file's bytes ("" for one built in memory)
  nlohmann::json document;
  std::string name, registered, objective;
  std::vector<GridAxis> grid;
  std::size_t max_extension_rounds = 0;
  SeedRange selection, prediction;
  std::uint64_t case_stride = 0;
  double fragmented_share = 0.0, max_failed_share = 0.0;
  std::size_t min_fragmented_runs = 0, min_prediction_seeds = 0;
  std::optional<NamedSet> lab_set;
  std::size_t lab_set_seeds = 0;     // prediction seeds per case the lab set runs
  std::size_t resolution_seeds = 0;  // 0: no run at half d_min_fraction

  // The seed of run `s` of case `case_index` in `range`.
  std::uint64_t seed(const SeedRange& range, std::size_t case_index, std::size_t s) const {
    return range.first + case_stride * case_index + s;
  }
};

// Checks a protocol document against schemas/validation_protocol.schema.json and its rules that a
// schema cannot state (per_case within case_stride, the seed ranges of `cases` cases disjoint
// from each other and from used_before, numeric values on an extendable axis); throws
// common::InputError naming the JSON path, prefixed by `where` (the file) in the message.
Protocol protocolFromJson(const nlohmann::json& document, std::size_t cases, const std::string& where);

// Reads, hashes and checks a protocol file (InputError naming `option` when unreadable).
Protocol readProtocol(const std::filesystem::path& file, std::size_t cases, const std::string& option);

}  // namespace rocksweep::studies
