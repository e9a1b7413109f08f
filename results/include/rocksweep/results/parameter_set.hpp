#pragma once
// The parameter set a store's charted jobs ran with, as the charts name it (subtitles,
// charts.json): the sweep specs' "parameter_set" names, the breakage values of the jobs' scenes
// and the engine model versions of the jobs. Read from the store alone.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/job_record.hpp>

namespace rocksweep::results {

struct ParameterSet {
  std::vector<std::string> names;           // distinct "parameter_set" names of the jobs' sweeps; "" = a spec naming none
  std::vector<std::string> model_versions;  // distinct engine model versions of the jobs
  // Every breakage key of the jobs' scenes (a value, or the sorted distinct values when the jobs
  // differ), plus "block_shape" and "fragment_shape" (what the block breaks into).
  nlohmann::json values = nlohmann::json::object();

  std::string label() const;        // "Table 2 laboratory set", "unnamed set", "A + B (pooled)"
  std::string valuesText() const;   // "S = 0.002 kg/J, t10_max = 47.5 %, ..., sphere block, sphere fragments"
  std::string versionText() const;  // "engine model 0.6.1", or "engine models 0.5.1, 0.6.0 (mixed)"
  std::string text() const;         // label (values); version
  nlohmann::json toJson() const;    // charts.json "parameter_set"
};

// Throws nothing for an empty contents (an empty set: "unnamed set", no values).
ParameterSet describeParameterSet(const StoreContents& contents);

}  // namespace rocksweep::results
