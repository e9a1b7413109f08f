#pragma once
#include <filesystem>
#include <string>

#include <rocksweep/sweep/sweep_spec.hpp>

namespace rocksweep::sweep {

// Shard K of N of a sweep (`rocksweep run --shard K/N`, 1 <= K <= N): the parameter points whose
// index p (plan order) has p mod N == K - 1, with all their replicates. Points, not jobs, are
// dealt out so that every replicate of a point lands in one store (adaptive replicates decide on
// all of them together), and dealing them round-robin spreads cheap and costly corners of the
// grid evenly. Which jobs a shard holds depends only on the spec.
struct Shard {
  int index = 1;  // K, 1-based like SLURM_ARRAY_TASK_ID
  int count = 1;  // N

  // "K/N"; throws common::InputError naming `option` when malformed or out of range.
  static Shard parse(const std::string& text, const std::string& option = "--shard");
  bool holds(std::size_t point) const { return point % static_cast<std::size_t>(count) == static_cast<std::size_t>(index - 1); }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

// The plan restricted to the shard's points (spec, name and spec_hash unchanged, so the shard
// stores of one sweep merge). Throws common::InputError("--shard") when the shard is empty.
SweepPlan shardOf(const SweepPlan& plan, const Shard& shard);

// Default store of a shard: out/<name>.shard-K-of-N.db.
std::filesystem::path defaultShardStorePath(const std::string& sweep_name, const Shard& shard);

}  // namespace rocksweep::sweep
