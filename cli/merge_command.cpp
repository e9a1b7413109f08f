// rocksweep merge: option parsing only; the work is in rocksweep_sweep (store_merge.hpp).
#include "cli_support.hpp"
#include "commands.hpp"

#include <rocksweep/sweep/store_merge.hpp>

#include <iostream>
#include <memory>

namespace rocksweep::cli {

void registerMergeCommand(CLI::App& app) {
  struct Opts {
    std::string out;
    std::vector<std::string> shards;
    bool json = false, allow_network_fs = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd =
      app.add_subcommand("merge",
                         "Combine the shard stores of one sweep (run --shard K/N) into one store; refuses other specs and "
                         "engine model versions, takes each job once");
  cmd->add_option("out", o->out, "merged store to write (an existing store of the same sweep is merged too)")->required();
  cmd->add_option("shards", o->shards, "shard stores to read")->required();
  cmd->add_flag("--allow-network-fs", o->allow_network_fs, "write OUT on NFS/Lustre/GPFS/CIFS anyway (not safe for SQLite)");
  cmd->add_flag("--json", o->json, "machine-readable output");
  cmd->callback([o] {
    common::requireOutputFile(o->out, "out");
    std::vector<std::filesystem::path> inputs(o->shards.begin(), o->shards.end());
    std::string warnings;
    const auto report = sweep::mergeStores(o->out, inputs, o->allow_network_fs, warnings);
    std::cerr << warnings;
    std::cout << (o->json ? report.toJson().dump(2) + "\n" : sweep::formatMerge(report));
  });
}

}  // namespace rocksweep::cli
