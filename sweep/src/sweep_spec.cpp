#include <rocksweep/common/canonical_json.hpp>
#include <rocksweep/sweep/expression.hpp>
#include <rocksweep/sweep/job_id.hpp>

#include <rocksweep/common/sha256.hpp>
#include <rocksweep/sweep/json_path.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

#include <rocksweep/common/embedded_schemas.hpp>
#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/common/scene_facts.hpp>
#include <rocksweep/engine/simulate.hpp>
#include <rocksweep/engine/version.hpp>

#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

namespace rocksweep::sweep {
namespace {

using common::InputError;
using nlohmann::json;

// One member of an axis: a path and its list of values.
struct AxisMember {
  JsonPath path;
  std::string spec_path;  // "$.parameters[1]" or "$.parameters[1].zip[0]"
  std::vector<json> values;
  bool from_range = false;  // values expanded from "range" (else listed in "values")
  // Where value k is written in the spec: "$.parameters[1].values[0]" or "$.parameters[1].range".
  std::string valuePath(std::size_t k) const {
    return from_range ? spec_path + ".range" : spec_path + ".values[" + std::to_string(k) + "]";
  }
};
// An axis of the grid: one member, or several zipped members of equal length.
struct Axis {
  std::vector<AxisMember> members;
  std::size_t size() const { return members.front().values.size(); }
};

std::vector<json> rangeValues(const json& range, const std::string& at) {
  const double start = range.at("start").get<double>();
  const double stop = range.at("stop").get<double>();
  const auto num = range.at("num").get<std::int64_t>();
  const bool log =
      range.value("scale",
                  common::schemaDefault("sweep", "/definitions/axis/properties/range/properties/scale").get<std::string>()) ==
      "log";
  if (!std::isfinite(start) || !std::isfinite(stop)) throw InputError(at + ".range", "start and stop must be finite");
  if (log && (start <= 0 || stop <= 0))
    throw InputError(at + (start <= 0 ? ".range.start" : ".range.stop"), "a log-scale range needs start > 0 and stop > 0");
  if (num > 1 && start == stop) throw InputError(at + ".range", "start == stop with num > 1 would repeat one value");
  std::vector<json> out;
  out.reserve(static_cast<std::size_t>(num));
  for (std::int64_t k = 0; k < num; ++k) {
    double v;
    if (k == 0)
      v = start;
    else if (k == num - 1)
      v = stop;  // end points exact, not start + (stop - start) * 1.0
    else {
      const double t = static_cast<double>(k) / static_cast<double>(num - 1);
      v = log ? std::exp(std::log(start) + t * (std::log(stop) - std::log(start))) : start + t * (stop - start);
    }
    out.emplace_back(v);
  }
  return out;
}

AxisMember parseMember(const json& m, const std::string& at) {
  std::string error;
  auto path = JsonPath::parse(m.at("path").get<std::string>(), error);
  if (!path) throw InputError(at + ".path", error);
  const auto& first = std::get_if<std::string>(&path->segments().front());
  if (path->segments().size() == 1 && first && *first == "seed")
    throw InputError(at + ".path", "the sweep owns \"seed\": use \"replicates\" or \"seeds\" instead of sweeping it");
  AxisMember member{*path, at, {}};
  if (m.contains("values")) {
    for (const auto& v : m["values"]) {
      if (v.is_null()) throw InputError(at + ".values", "null is not a parameter value");
      member.values.push_back(v);
    }
  } else {
    member.values = rangeValues(m["range"], at);
    member.from_range = true;
  }
  // uniqueItems in the schema compares JSON values; 1 and 1.0 are one canonical value too.
  std::set<std::string> seen;
  for (std::size_t k = 0; k < member.values.size(); ++k)
    if (!seen.insert(common::canonicalDump(member.values[k])).second)
      throw InputError(at + ".values[" + std::to_string(k) + "]", "repeats an earlier value of this axis");
  return member;
}

std::vector<Axis> parseAxes(const json& parameters) {
  std::vector<Axis> axes;
  std::vector<const AxisMember*> all;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const std::string at = "$.parameters[" + std::to_string(i) + "]";
    Axis axis;
    if (parameters[i].contains("zip")) {
      const auto& zip = parameters[i]["zip"];
      for (std::size_t j = 0; j < zip.size(); ++j) {
        axis.members.push_back(parseMember(zip[j], at + ".zip[" + std::to_string(j) + "]"));
        if (axis.members.back().values.size() != axis.members.front().values.size())
          throw InputError(at + ".zip[" + std::to_string(j) + "]",
                           "zipped lists must have equal length: " + std::to_string(axis.members.back().values.size()) +
                               " values here, " + std::to_string(axis.members.front().values.size()) + " in zip[0]");
      }
    } else {
      axis.members.push_back(parseMember(parameters[i], at));
    }
    axes.push_back(std::move(axis));
  }
  for (const auto& a : axes)
    for (const auto& m : a.members) all.push_back(&m);
  for (std::size_t x = 0; x < all.size(); ++x)
    for (std::size_t y = 0; y < x; ++y)
      if (all[x]->path.overlaps(all[y]->path))
        throw InputError(all[x]->spec_path + ".path", "\"" + all[x]->path.text() + "\" overlaps \"" + all[y]->path.text() +
                                                          "\" of " + all[y]->spec_path + " (each value must be set once)");
  return axes;
}

json loadBaseScene(const json& spec, const std::filesystem::path& spec_dir) {
  const json& base = spec["base_scene"];
  if (base.is_object()) return base;
  const std::filesystem::path file = spec_dir / base.get<std::string>();
  json scene;
  try {
    scene = common::readJsonFile(file);
  } catch (const InputError& e) {
    throw InputError("$.base_scene", std::string("cannot load the base scene: ") + e.what());
  }
  if (!scene.is_object()) throw InputError("$.base_scene", file.string() + " does not hold a JSON object");
  return scene;
}

struct Constraint {
  std::string quantity;
  std::string at;
  double min = -INFINITY, max = INFINITY;
};

std::vector<Constraint> parseConstraints(const json& spec) {
  std::vector<Constraint> out;
  if (!spec.contains("constraints")) return out;
  const auto& list = spec["constraints"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    Constraint c;
    c.at = "$.constraints[" + std::to_string(i) + "]";
    c.quantity = list[i]["quantity"].get<std::string>();
    if (list[i].contains("min")) c.min = list[i]["min"].get<double>();
    if (list[i].contains("max")) c.max = list[i]["max"].get<double>();
    if (c.min > c.max)
      throw InputError(c.at, "min " + json(c.min).dump() + " > max " + json(c.max).dump() + ": no job can satisfy it");
    for (const auto& earlier : out)
      if (earlier.quantity == c.quantity && (std::max(earlier.min, c.min) > std::min(earlier.max, c.max)))
        throw InputError(c.at, "contradicts " + earlier.at + " on \"" + c.quantity + "\": the allowed ranges do not overlap");
    out.push_back(c);
  }
  return out;
}

// Values of derived quantities and built-ins for one resolved scene.
class QuantityResolver {
 public:
  QuantityResolver(const std::map<std::string, Expression>& derived, const json& scene, std::optional<std::int64_t> replicate)
      : derived_(derived), scene_(scene), replicate_(replicate) {}

  std::optional<double> value(const std::string& name) {
    if (auto it = cache_.find(name); it != cache_.end()) return it->second;
    if (auto d = derived_.find(name); d != derived_.end()) {
      if (!active_.insert(name).second)
        throw InputError("$.derived." + name, "refers to itself (directly or through another derived quantity)");
      double v;
      try {
        v = d->second.evaluate([this](const std::string& n) { return value(n); });
      } catch (const std::invalid_argument& e) {
        throw InputError("$.derived." + name, e.what());
      }
      active_.erase(name);
      if (!std::isfinite(v)) throw InputError("$.derived." + name, "evaluates to a non-finite number for scene " + scene_.dump());
      cache_[name] = v;
      return v;
    }
    if (name == "replicate") return replicate_ ? std::optional<double>(static_cast<double>(*replicate_)) : std::nullopt;
    if (name == "gravity_m_s2")
      return scene_.contains("gravity_m_s2") ? scene_["gravity_m_s2"].get<double>() : common::defaultGravity_m_s2();
    if (name == "block_diameter_m") return common::blockDiameter_m(scene_);
    std::string error;
    auto path = JsonPath::parse(name, error);
    if (!path) return std::nullopt;
    const json* node = path->find(scene_);
    if (!node || !node->is_number()) return std::nullopt;
    return node->get<double>();
  }

 private:
  const std::map<std::string, Expression>& derived_;
  const json& scene_;
  std::optional<std::int64_t> replicate_;
  std::map<std::string, double> cache_;
  std::set<std::string> active_;
};

// Maps a scene-schema error inside a resolved scene to the spec: at the parameter whose path is
// not a scene key (".path"), at the value that made the scene invalid (".values[k]" / ".range"),
// or inside $.base_scene.
[[noreturn]] void rethrowSceneError(const InputError& e, const std::vector<Axis>& axes, const std::vector<std::size_t>& index,
                                    const json& params) {
  const std::string& p = e.jsonPath();
  for (std::size_t a = 0; a < axes.size(); ++a)
    for (const auto& m : axes[a].members) {
      const std::string prefix = "$." + m.path.text();
      if (p == prefix && e.message().rfind("unknown key", 0) == 0)
        throw InputError(m.spec_path + ".path", "\"" + m.path.text() + "\" is not a key of the scene: " + e.message());
      if (p == prefix || p.rfind(prefix + ".", 0) == 0 || p.rfind(prefix + "[", 0) == 0)
        throw InputError(m.valuePath(index[a]), "value " + m.values[index[a]].dump() + " gives an invalid scene (job " +
                                                    params.dump() + "): " + e.what());
    }
  throw InputError("$.base_scene" + (p.size() > 1 ? p.substr(1) : std::string()), e.message() + " (job " + params.dump() + ")");
}

// Where a value of a resolved scene sits in the spec: the swept value that set it, or the base scene.
std::string specPathOf(const std::string& scene_path, const std::vector<Axis>& axes, const std::vector<std::size_t>& index) {
  for (std::size_t a = 0; a < axes.size(); ++a)
    for (const auto& m : axes[a].members) {
      const std::string prefix = "$." + m.path.text();
      if (scene_path == prefix || scene_path.rfind(prefix + ".", 0) == 0 || scene_path.rfind(prefix + "[", 0) == 0)
        return m.valuePath(index[a]);
    }
  return "$.base_scene" + scene_path.substr(1);
}

// Every job of a sweep would write the same snapshot file: refuse unless the path holds
// {job_id}, which executeJob replaces with the job's id.
void checkSnapshotPath(const json& scene) {
  const auto out = scene.find("output");
  if (out == scene.end() || !out->contains("snapshots")) return;
  const std::string path = (*out)["snapshots"].value("path", "");
  if (path.find("{job_id}") == std::string::npos)
    throw InputError(
        "$.base_scene.output.snapshots.path",
        "\"" + path + "\": every job of a sweep would write this one file; put {job_id} in it (e.g. \"snapshots/{job_id}.h5\")");
}

}  // namespace

ReplicateTarget::Incidence parseIncidence(const json& inc) {
  ReplicateTarget::Incidence i;
  i.half_width = inc.value("half_width", 0.0);
  i.fragmented_share =
      inc.value("fragmented_share", common::schemaDefault("sweep", "/definitions/fragmented_share").get<double>());
  i.min_fragmented =
      inc.value("min_fragmented",
                common::schemaDefault("sweep", "/properties/replicates/oneOf/1/properties/incidence/properties/min_fragmented")
                    .get<std::int64_t>());
  return i;
}

SweepPlan planSweep(const json& spec_in, const std::filesystem::path& spec_dir) {
  if (!spec_in.is_object()) throw InputError("$", "a sweep spec is a JSON object");
  common::validateAgainstSchema(spec_in, "sweep");
  json spec = spec_in;
  json base = loadBaseScene(spec, spec_dir);
  spec["base_scene"] = base;

  const std::vector<Axis> axes = parseAxes(spec["parameters"]);
  const std::vector<Constraint> constraints = parseConstraints(spec);

  std::map<std::string, Expression> derived;
  if (spec.contains("derived"))
    for (auto it = spec["derived"].begin(); it != spec["derived"].end(); ++it) {
      try {
        derived.emplace(it.key(), Expression::parse(it.value().get<std::string>()));
      } catch (const std::invalid_argument& e) {
        throw InputError("$.derived." + it.key(), e.what());
      }
    }

  // Seeds: the sweep owns them unless the base scene fixes one and no replicates are asked for.
  const bool has_replicates = spec.contains("replicates"), has_seeds = spec.contains("seeds");
  if (has_replicates && has_seeds) throw InputError("$.seeds", "give either \"replicates\" or \"seeds\", not both");
  if ((has_replicates || has_seeds) && base.contains("seed"))
    throw InputError("$.base_scene.seed",
                     "the sweep sets each job's seed (\"replicates\"/\"seeds\"); remove it from the base scene");
  const bool fixed_seed = base.contains("seed") && !has_replicates && !has_seeds;
  std::optional<ReplicateTarget> adaptive;
  if (has_replicates && spec["replicates"].is_object()) {
    const json& r = spec["replicates"];
    adaptive =
        ReplicateTarget{r["min"].get<std::int64_t>(), r["max"].get<std::int64_t>(), r["target"]["quantity"].get<std::string>(),
                        r["target"]["standard_error"].get<double>(), std::nullopt};
    if (adaptive->max < adaptive->min)
      throw InputError("$.replicates.max", "max " + std::to_string(adaptive->max) + " < min " + std::to_string(adaptive->min));
    if (r.contains("incidence")) {
      const ReplicateTarget::Incidence i = parseIncidence(r["incidence"]);
      // Fewer replicates say too little about a share: 0 of 3 has a 95 % interval [0, 0.56].
      constexpr std::int64_t kIncidenceMinReplicates = 10;
      if (adaptive->min < kIncidenceMinReplicates)
        throw InputError("$.replicates.min", "min " + std::to_string(adaptive->min) +
                                                 " with an incidence target: allowed range is [10, max] (the share "
                                                 "that fragments needs at least 10 replicates)");
      if (i.min_fragmented > adaptive->max)
        throw InputError("$.replicates.incidence.min_fragmented",
                         "min_fragmented " + std::to_string(i.min_fragmented) + " > max " + std::to_string(adaptive->max));
      adaptive->incidence = i;
    }
    // Replicates are added one by one later; a derived quantity or constraint that depends on
    // the replicate index would make what is added depend on when.
    for (const auto& [name, expr] : derived)
      for (const auto& v : expr.variables())
        if (v == "replicate" || v == "seed")
          throw InputError("$.derived." + name,
                           "reads \"" + v + "\", which replicates by precision (an object \"replicates\") do not allow");
    for (const auto& c : constraints)
      if (c.quantity == "replicate" || c.quantity == "seed")
        throw InputError(c.at + ".quantity", "\"" + c.quantity + "\" cannot be constrained with replicates by precision");
    if (adaptive->quantity.rfind("result.", 0) != 0 && !(base.contains("block") && base.contains("drop_height_m")))
      throw InputError("$.replicates.target.quantity", "\"" + adaptive->quantity +
                                                           "\" is a rockfall quantity (needs block and drop_height_m "
                                                           "in the scene); use result.KEY for other scenes");
  }
  const std::int64_t replicates =
      has_seeds  ? static_cast<std::int64_t>(spec["seeds"].size())
      : adaptive ? adaptive->min
                 : spec.value("replicates", common::schemaDefault("sweep", "/properties/replicates").get<std::int64_t>());

  // Count before expanding so a 10^9-point grid is refused in microseconds and bounded memory.
  const auto max_jobs = spec.value("max_jobs", common::schemaDefault("sweep", "/properties/max_jobs").get<std::int64_t>());
  std::int64_t count = adaptive ? adaptive->max : replicates;  // the most jobs it can come to
  for (const auto& a : axes) {
    count *= static_cast<std::int64_t>(a.size());
    if (count > max_jobs)
      throw InputError("$.parameters", "the grid has more than max_jobs = " + std::to_string(max_jobs) +
                                           " jobs; shrink it or raise \"max_jobs\" (at most 1000000)");
  }

  SweepPlan plan;
  plan.name = spec["name"].get<std::string>();
  plan.grid_jobs = static_cast<std::size_t>(count / (adaptive ? adaptive->max : replicates) * replicates);
  std::unordered_map<std::string, json> seen_ids;
  std::set<std::string> warned;  // spec paths already in plan.warnings
  std::vector<std::size_t> index(axes.size(), 0);
  std::size_t points = 0;  // parameter points that kept at least one job
  for (bool more = true; more;) {
    json point = base;
    point.erase("seed");
    json params = json::object();
    for (std::size_t a = 0; a < axes.size(); ++a)
      for (const auto& m : axes[a].members) {
        std::string error;
        const json& v = m.values[index[a]];
        if (!m.path.set(point, v, error)) throw InputError(m.spec_path + ".path", error);
        params[m.path.text()] = v;
      }
    const json point_canonical = common::canonicalize(point);
    // Every swept value is checked against the scene schema before constraints filter points,
    // so an invalid value is an error, never silently excluded. Replicates differ only in seed.
    // The engine's own checks too (a material name, the rockfall set-up): what runScene would
    // refuse fails every job of the point, so it is refused here, before any store is written.
    {
      json probe = point_canonical;
      probe["seed"] = fixed_seed ? base["seed"] : json(0);
      try {
        engine::checkScene(probe);
      } catch (const InputError& e) {
        rethrowSceneError(e, axes, index, params);
      }
      checkSnapshotPath(probe);
      if (probe.contains("block") && !probe.contains("breakage"))
        throw InputError("$.base_scene.breakage",
                         "a rockfall sweep needs a breakage block: without one no block breaks, and charts, report, "
                         "predict and export have no fragments to show (schemas/examples/smoke.json has one)");
      for (auto& w : common::unitWarnings(probe)) {
        w.path = specPathOf(w.path, axes, index);
        if (warned.insert(w.path).second) plan.warnings.push_back(std::move(w));
      }
    }
    const std::size_t jobs_before = plan.jobs.size();
    for (std::int64_t r = 0; r < replicates; ++r) {
      PlannedJob job;
      job.point = points;
      job.scene = point_canonical;
      job.params = params;
      std::optional<std::int64_t> replicate;
      if (fixed_seed) {
        job.seed = base["seed"].get<std::uint64_t>();
      } else if (has_seeds) {
        job.seed = spec["seeds"][static_cast<std::size_t>(r)].get<std::uint64_t>();
        job.params["seed"] = job.seed;
      } else {
        job.seed = replicateSeed(point_canonical, r);
        job.params["replicate"] = r;
        replicate = r;
      }
      job.scene["seed"] = job.seed;
      job.params = common::canonicalize(job.params);

      QuantityResolver q(derived, job.scene, replicate);
      job.derived = json::object();
      for (const auto& [name, expr] : derived) job.derived[name] = *q.value(name);
      bool keep = true;
      for (const auto& c : constraints) {
        auto v = q.value(c.quantity);
        if (!v)
          throw InputError(c.at + ".quantity",
                           "unknown quantity \"" + c.quantity + "\" (not a derived name, built-in or numeric scene path)");
        if (*v < c.min || *v > c.max) keep = false;
      }
      if (!keep) continue;
      job.scene_json = job.scene.dump();
      job.job_id = jobId(job.scene, engine::kModelVersion);
      if (auto [it, inserted] = seen_ids.emplace(job.job_id, job.params); !inserted)
        throw InputError("$.parameters",
                         "jobs " + it->second.dump() + " and " + job.params.dump() + " resolve to the same scene");
      plan.jobs.push_back(std::move(job));
    }
    if (plan.jobs.size() > jobs_before) {
      json point_params = params;
      plan.points.push_back({point_canonical, common::canonicalize(point_params)});
      ++points;
    }
    // Odometer: last axis fastest.
    more = false;
    for (std::size_t a = axes.size(); a-- > 0;) {
      if (++index[a] < axes[a].size()) {
        more = true;
        break;
      }
      index[a] = 0;
    }
  }
  if (plan.jobs.empty())
    throw InputError(constraints.empty() ? "$.parameters" : "$.constraints",
                     "no job of the " + std::to_string(plan.grid_jobs) + "-job grid satisfies the constraints");

  if (adaptive) {
    plan.adaptive = adaptive;
    // Replicate r of a point is the point's scene with seed replicateSeed(scene, r): the same job
    // an integer "replicates" > r would have, so stores and shards of both kinds share jobs.
    plan.make_replicate = [points = plan.points, derived](std::size_t p, std::int64_t r) {
      PlannedJob job;
      job.point = p;
      job.scene = points.at(p).scene;
      job.seed = replicateSeed(job.scene, r);
      job.scene["seed"] = job.seed;
      job.params = points.at(p).params;
      job.params["replicate"] = r;
      job.params = common::canonicalize(job.params);
      QuantityResolver q(derived, job.scene, r);
      job.derived = json::object();
      for (const auto& [name, expr] : derived) job.derived[name] = *q.value(name);
      job.scene_json = job.scene.dump();
      job.job_id = jobId(job.scene, engine::kModelVersion);
      return job;
    };
  }
  plan.spec = common::canonicalize(spec);
  plan.spec_json = plan.spec.dump();
  plan.spec_hash = common::sha256Hex(plan.spec_json + "\n#model_version=" + engine::kModelVersion);
  return plan;
}

SweepPlan planSweepFile(const std::filesystem::path& spec_path) {
  const json spec = common::readJsonFile(spec_path);
  return planSweep(spec, spec_path.parent_path());
}

}  // namespace rocksweep::sweep
