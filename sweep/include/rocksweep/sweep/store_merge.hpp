#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::sweep {

struct MergeReport {
  std::string sweep_name;
  std::filesystem::path out;
  std::size_t inputs = 0;
  std::size_t jobs = 0, done = 0, failed = 0, pending = 0;
  std::size_t identical_duplicates = 0;  // the same done job in several inputs, byte-identical
  std::vector<std::string> notes;        // e.g. a job failed in one shard and done in another
  nlohmann::json toJson() const;
};

// `rocksweep merge OUT SHARD...`: one store holding every job of the shards (stores written by
// `run --shard K/N`, or any stores of the same sweep). The inputs must each hold one sweep with
// the same spec (spec_hash, which includes the engine model version), and this rocksweep must be
// of that model version: otherwise common::InputError (exit 2) naming the input. Each job is
// taken once: done over failed over pending (a job left `running` by a killed shard is pending);
// the same done job in two inputs must have byte-identical results, else the merge is refused
// listing the differing jobs. The sweep's planned jobs that no input has finished are pending in
// OUT, so `rocksweep run SPEC --db OUT` completes them. An existing OUT (of the same sweep) is an
// input too. OUT is written to a temporary file beside it and renamed into place, so a refused
// or failed merge leaves OUT as it was. Inputs are only read; one held by a running `run` is
// refused (StoreBusy).
MergeReport mergeStores(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs, bool allow_network_fs,
                        std::string& warnings);

std::string formatMerge(const MergeReport& report);

}  // namespace rocksweep::sweep
