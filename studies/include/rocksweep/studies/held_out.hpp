#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/studies/parallel_runs.hpp>

namespace rocksweep::studies {

// Held-out field validation (`rocksweep validate FILE --held-out`): a test, not a fit. For each
// case h of the validation file, the candidate parameter set with the lowest objective on the
// other cases is chosen (selection seeds), and only then run on case h with fresh seeds
// (prediction seeds, never used in choosing) to give the predictive distribution of the count
// above the smallest measured volume and of the largest fragment. The candidate best on all cases
// (in-sample) is reported beside it. Every candidate sets the same scene keys for every case.

struct Candidate {
  std::string name;
  nlohmann::json set;  // dotted scene path -> value
};

// The file's held_out.candidates: a grid (Cartesian product, first axis slowest) or a list.
std::vector<Candidate> expandCandidates(const nlohmann::json& candidates);

// The candidate with the lowest mean of errors[c][i] over `cases` (first on ties; a candidate
// with a non-finite error on one of them never wins). errors[c][i] must not be read for any other
// case: this is what keeps a held-out case out of its own choice.
std::size_t chooseCandidate(const std::vector<std::vector<double>>& errors, const std::vector<std::size_t>& cases);

// The scene of one case: the base scene with the candidate's set (dotted paths), the case's block
// volume and drop height, and the seed.
nlohmann::json heldOutCaseScene(const nlohmann::json& base, const nlohmann::json& set, const nlohmann::json& c,
                                std::uint64_t seed);

// Summary of a predictive distribution and where the measured value falls in it.
struct Distribution {
  std::size_t n = 0;
  double mean = 0, median = 0, p10 = 0, p90 = 0;  // quantiles: linear interpolation (type 7)
  double measured = 0;
  double measured_percentile = 0;  // 100 x (share below + half the share equal)
};
Distribution distributionOf(std::vector<double> values, double measured);

struct HeldOutOptions {
  unsigned workers = 1;
  // scene -> result; default engine::runScene. Injectable so the choice logic is tested on rigged
  // outcomes.
  std::function<nlohmann::json(const nlohmann::json&)> run;
  RunProgress progress;  // a run's group: its candidate and case; total shrinks once shared predictions are known
};

// Runs the study on a validated validation file (schemas/validation.schema.json with held_out).
// Returns the report (schemas/held_out_report.schema.json). Throws common::InputError naming the
// JSON path for bad input (a candidate key that gives an invalid scene, a count threshold below
// the resolved size), before any simulation runs.
nlohmann::json runHeldOut(const nlohmann::json& file, const HeldOutOptions& options);

std::string heldOutMarkdown(const nlohmann::json& report);
// held_out.json, held_out.md, held_out.dat + held_out.gp (gnuplot; rendered to held_out.png when
// gnuplot is installed). Returns the files written.
std::vector<std::filesystem::path> writeHeldOutFiles(const nlohmann::json& report, const std::filesystem::path& dir);

}  // namespace rocksweep::studies
