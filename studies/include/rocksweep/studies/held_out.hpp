#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/studies/given_fragmentation.hpp>
#include <rocksweep/studies/parallel_runs.hpp>
#include <rocksweep/studies/validation_protocol.hpp>

namespace rocksweep::studies {

// Held-out field validation (`rocksweep validate FILE --held-out`) under a registered protocol
// (validation_protocol.hpp): a test, not a fit. For each case h, the candidate with the lowest
// objective on the other cases is chosen from their selection runs alone, and only then predicts
// h from fresh seeds; the candidate best on all cases (in-sample) is reported beside it, and so
// is the protocol's lab set. Every prediction is given fragmentation (given_fragmentation.hpp).
// Every candidate sets the same scene keys for every case.

struct Candidate {
  std::string name;
  nlohmann::json set;  // dotted scene path -> value
};

// The Cartesian product of the grid's axes, first axis slowest; names "path=value, ...".
std::vector<Candidate> expandGrid(const std::vector<GridAxis>& grid);

// One choice: the winner among the candidates on the choosing cases' errors, the runner-up and
// the winner's margin over it (runner-up objective - winner objective; infinite without an
// eligible runner-up).
struct Choice {
  std::size_t winner = 0;
  std::size_t runner_up = std::numeric_limits<std::size_t>::max();  // max: none eligible
  double objective = 0.0, runner_up_objective = 0.0, margin = 0.0;
};

// Chooses on `training[k][c]`, the error of candidate c on the k-th choosing case: the lowest mean
// over the choosing cases (first on ties); a candidate with a non-finite error on one of them is
// not eligible. The held-out case is simply not in `training`, so the choice cannot read it.
// Throws std::runtime_error when no candidate is eligible.
Choice chooseOnTraining(const std::vector<std::vector<double>>& training);

// The scene of one case: the base scene with the candidate's set (dotted paths), the case's block
// volume and drop height, and the seed.
nlohmann::json heldOutCaseScene(const nlohmann::json& base, const nlohmann::json& set, const nlohmann::json& c,
                                std::uint64_t seed);

struct HeldOutOptions {
  unsigned workers = 1;
  // scene -> result; default engine::runScene. Injectable so the choice logic is tested on rigged
  // outcomes.
  std::function<nlohmann::json(const nlohmann::json&)> run;
  RunProgress progress;       // a run's group: its candidate and case
  std::string source_commit;  // the commit the binary was built from ("" : unknown)
  // The run cache (run_cache.hpp; empty: none), opened once the input is checked: each run is
  // looked up before it runs (a hit is used instead and reported as cached) and stored as soon as
  // it finishes, so a killed study resumes where it stopped. A cache that does not open is a
  // common::InputError naming `cache_option`.
  std::filesystem::path cache;
  std::string cache_option = "--cache";
};

// Runs the study on a validated validation file (schemas/validation.schema.json) under
// `protocol`. Returns the report (schemas/held_out_report.schema.json). Throws
// common::InputError naming the JSON path for bad input (a candidate key that gives an invalid
// scene, a count threshold below the resolved size), before any simulation runs.
nlohmann::json runHeldOut(const nlohmann::json& file, const Protocol& protocol, const HeldOutOptions& options);

std::string heldOutMarkdown(const nlohmann::json& report);
// held_out.json, held_out.md, held_out.dat + held_out.gp (gnuplot; rendered to held_out.png when
// gnuplot is installed). Returns the files written.
std::vector<std::filesystem::path> writeHeldOutFiles(const nlohmann::json& report, const std::filesystem::path& dir);

}  // namespace rocksweep::studies
