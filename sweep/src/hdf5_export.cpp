#include <rocksweep/sweep/hdf5_export.hpp>
#include <rocksweep/sweep/store.hpp>

#include "store_metrics.hpp"

#include <rocksweep/results/launch_metrics.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <hdf5.h>
#include <nlohmann/json.hpp>

namespace rocksweep::sweep {
namespace {

// RAII for HDF5 identifiers.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw std::runtime_error("HDF5: cannot create " + what);
  }
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const noexcept { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

Handle group(hid_t parent, const std::string& name) {
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "group " + name);
}

void writeAttr(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  H5Tset_size(type.get(), value.size() + 1);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "dataspace");
  Handle attr(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "attribute " + name);
  H5Awrite(attr.get(), type.get(), value.c_str());
}

// The unit of a quantity from the suffix of its key (the project names quantities with their SI
// unit: drop_height_m, energy.initial_J); "1" for dimensionless numbers, counts and fractions.
std::string unitOfKey(const std::string& key) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_kg_m3", "kg/m3"}, {"_rad_s", "rad/s"}, {"_m_s2", "m/s2"}, {"_m_s", "m/s"}, {"_J_kg", "J/kg"},
      {"_kg_J", "kg/J"},   {"_m3", "m3"},       {"_kg", "kg"},     {"_Pa", "Pa"},   {"_deg", "degree"},
      {"_pct", "percent"}, {"_J", "J"},         {"_s", "s"},       {"_m", "m"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::string sfx = suffix;
    if (key.size() > sfx.size() && key.compare(key.size() - sfx.size(), sfx.size(), sfx) == 0) return unit;
  }
  return "1";
}

// Every dataset carries a `units` attribute: an SI unit, "1" (dimensionless) or "none" (text,
// identifiers, row offsets).
template <typename T>
void writeArray(hid_t parent, const std::string& name, const std::vector<T>& data, hid_t type, const std::string& units) {
  const hsize_t dims[1] = {data.size()};
  Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose, "dataspace");
  Handle set(H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
             "dataset " + name);
  if (!data.empty() && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw std::runtime_error("HDF5: cannot write " + name);
  writeAttr(set.get(), "units", units);
}

void writeStrings(hid_t parent, const std::string& name, const std::vector<std::string>& data) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  std::vector<const char*> ptrs;
  for (const auto& s : data) ptrs.push_back(s.c_str());
  writeArray(parent, name, ptrs, type.get(), "none");
}

double numberOr(const nlohmann::json& j, const char* key) {
  if (j.is_object() && j.contains(key) && j[key].is_number()) return j[key].get<double>();
  return std::nan("");
}

// Per-fragment columns beside /fragments/volume_m3 (one row per fragment, NaN where absent).
struct FragmentColumns {
  std::map<std::string, std::vector<double>> cols;
  std::size_t rows = 0;
  void set(const std::string& key, double v) {
    auto& c = cols[key];
    c.resize(rows + 1, std::nan(""));
    c[rows] = v;
  }
  void next() { ++rows; }
  void pad(std::size_t n) { rows = std::max(rows, n); }
};

// A table of named double columns, NaN where a job lacks the value.
struct Columns {
  std::map<std::string, std::vector<double>> cols;
  void set(const std::string& key, std::size_t row, std::size_t rows, double v) {
    auto& c = cols[key];
    c.resize(rows, std::nan(""));
    c[row] = v;
  }
  void write(hid_t parent, const std::string& name, std::size_t rows) {
    Handle g = group(parent, name);
    for (auto& [k, v] : cols) {
      v.resize(rows, std::nan(""));
      writeArray(g.get(), k, v, H5T_NATIVE_DOUBLE, unitOfKey(k));
    }
  }
};

}  // namespace

std::size_t exportHdf5(const std::filesystem::path& store_path, const std::filesystem::path& out_path) {
  Store store(store_path, Store::Mode::ReadOnly);
  const std::vector<FinishedJob> rows = store.finishedJobs();
  const auto stored_metrics = store.storedMetrics();
  std::vector<std::string> ids, scenes, params_text, versions;
  std::vector<std::int64_t> seeds, sweep_ids;
  std::vector<double> wall;
  Columns params, derived, summary, metrics;
  std::vector<std::uint64_t> psd_off{0}, frag_off{0};
  std::vector<double> psd_size, psd_pass, frag_v, frag_m, frag_d;
  FragmentColumns frag_more;
  const std::size_t n = rows.size();
  for (std::size_t row = 0; row < n; ++row) {
    const FinishedJob& job = rows[row];
    ids.push_back(job.job_id);
    seeds.push_back(job.seed);
    wall.push_back(job.wall_time_s);
    scenes.push_back(job.scene_json);
    const auto result = nlohmann::json::parse(job.result_json);
    sweep_ids.push_back(job.sweep_id);
    params_text.push_back(job.params_json);
    versions.push_back(job.model_version);
    const auto p = nlohmann::json::parse(params_text.back());
    for (auto it = p.begin(); it != p.end(); ++it)
      params.set(it.key(), row, n, it->is_number() ? it->get<double>() : std::nan(""));
    const auto d = nlohmann::json::parse(job.derived_json);
    for (auto it = d.begin(); it != d.end(); ++it)
      derived.set(it.key(), row, n, it->is_number() ? it->get<double>() : std::nan(""));
    // The store's metrics row; computed the same way for a store of schema 1, which has none.
    if (const auto m = stored_metrics.find(job.job_id); m != stored_metrics.end()) {
      for (const auto& [k, v] : m->second) metrics.set(k, row, n, v);
    } else {
      const auto computed = metricsRow(job.job_id, job.scene_json, job.result_json);
      for (auto it = computed.begin(); it != computed.end(); ++it)
        if (it->is_number()) metrics.set(it.key(), row, n, it->get<double>());
    }
    // Scalars at the top level and one level down (energy.*, numerics.*).
    for (auto it = result.begin(); it != result.end(); ++it) {
      if (it->is_number())
        summary.set(it.key(), row, n, it->get<double>());
      else if (it->is_object())
        for (auto it2 = it->begin(); it2 != it->end(); ++it2)
          if (it2->is_number()) summary.set(it.key() + "." + it2.key(), row, n, it2->get<double>());
    }
    if (result.contains("psd") && result["psd"].is_array())
      for (const auto& p : result["psd"]) {
        psd_size.push_back(numberOr(p, "size_m"));
        psd_pass.push_back(numberOr(p, "passing"));
      }
    psd_off.push_back(psd_size.size());
    if (result.contains("fragments") && result["fragments"].is_array())
      for (const auto& f : result["fragments"]) {
        frag_v.push_back(numberOr(f, "volume_m3"));
        frag_m.push_back(numberOr(f, "mass_kg"));
        frag_d.push_back(numberOr(f, "diameter_m"));
      }
    // Launch and shape (issue 29): NaN (and generation -1) where a result has none.
    for (const results::FragmentRecord& f : results::fragmentRecords(result)) {
      const double nan = std::nan("");
      const bool poly = f.shape == "polyhedron";
      frag_more.set("generation", f.generation);
      frag_more.set("is_polyhedron", f.shape.empty() ? nan : (poly ? 1.0 : 0.0));
      frag_more.set("a_m", poly ? f.a_m : nan);
      frag_more.set("b_m", poly ? f.b_m : nan);
      frag_more.set("c_m", poly ? f.c_m : nan);
      frag_more.set("launch_vx_m_s", f.has_launch ? f.vx_m_s : nan);
      frag_more.set("launch_vy_m_s", f.has_launch ? f.vy_m_s : nan);
      frag_more.set("launch_vz_m_s", f.has_launch ? f.vz_m_s : nan);
      frag_more.set("launch_speed_m_s", f.has_launch ? f.speed_m_s : nan);
      frag_more.set("launch_speed_ratio", f.has_launch ? f.speed_ratio : nan);
      frag_more.set("launch_angle_from_normal_deg", f.has_launch ? f.angle_deg : nan);
      frag_more.set("launch_azimuth_deg", f.has_launch ? f.azimuth_deg : nan);
      frag_more.set("launch_free", f.has_launch ? (f.free ? 1.0 : 0.0) : nan);
      frag_more.set("first_impact", f.has_launch ? (f.first_impact ? 1.0 : 0.0) : nan);
      frag_more.next();
    }
    frag_more.pad(frag_v.size());
    frag_off.push_back(frag_v.size());
  }

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // no HDF5-DIAG stack: our exception names the file
  Handle file(H5Fcreate(out_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, out_path.string());
  writeAttr(file.get(), "rocksweep_layout", "rocksweep sweep export 2 (see sweep/STORE.md)");
  writeAttr(file.get(), "source_store", store_path.string());
  {
    Handle g = group(file.get(), "jobs");
    writeStrings(g.get(), "job_id", ids);
    writeArray(g.get(), "seed", seeds, H5T_NATIVE_INT64, "none");
    writeArray(g.get(), "sweep_id", sweep_ids, H5T_NATIVE_INT64, "none");
    writeArray(g.get(), "wall_time_s", wall, H5T_NATIVE_DOUBLE, "s");
    writeStrings(g.get(), "params_json", params_text);
    writeStrings(g.get(), "scene_json", scenes);
    writeStrings(g.get(), "model_version", versions);
  }
  params.write(file.get(), "parameters", n);
  derived.write(file.get(), "derived", n);
  summary.write(file.get(), "summary", n);
  metrics.write(file.get(), "metrics", n);
  {
    Handle g = group(file.get(), "psd");
    writeArray(g.get(), "offsets", psd_off, H5T_NATIVE_UINT64, "none");
    writeArray(g.get(), "size_m", psd_size, H5T_NATIVE_DOUBLE, "m");
    writeArray(g.get(), "passing", psd_pass, H5T_NATIVE_DOUBLE, "1");
  }
  {
    Handle g = group(file.get(), "fragments");
    writeArray(g.get(), "offsets", frag_off, H5T_NATIVE_UINT64, "none");
    writeArray(g.get(), "volume_m3", frag_v, H5T_NATIVE_DOUBLE, "m3");
    writeArray(g.get(), "mass_kg", frag_m, H5T_NATIVE_DOUBLE, "kg");
    writeArray(g.get(), "diameter_m", frag_d, H5T_NATIVE_DOUBLE, "m");
    // Written only when some job has them (a store of unbroken or older results keeps its layout).
    for (auto& [key, col] : frag_more.cols) {
      col.resize(frag_v.size(), std::nan(""));
      writeArray(g.get(), key, col, H5T_NATIVE_DOUBLE, unitOfKey(key));
    }
  }
  return n;
}

}  // namespace rocksweep::sweep
