#include <rocksweep/results/charts.hpp>
#include <rocksweep/results/design_fit.hpp>
#include <rocksweep/results/fragment_export.hpp>
#include <rocksweep/results/report.hpp>

#include <rocksweep/common/input_error.hpp>

#include "csv_format.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace rocksweep::results {
namespace {

using detail::formatNumber;

std::string esc(const std::string& s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// Three significant digits for tables (the CSVs and JSON keep every digit).
std::string num(double v) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}
std::string num(const nlohmann::json& j) { return j.is_number() ? num(j.get<double>()) : "–"; }

// A temporary folder removed with everything in it.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "rocksweep-report-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary folder for the report's charts");
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// gnuplot's SVG without its XML prolog, its ids prefixed so that several charts share a page.
std::string inlineSvg(const std::string& svg, const std::string& prefix) {
  const auto at = svg.find("<svg");
  if (at == std::string::npos) throw std::runtime_error("gnuplot wrote no <svg> element");
  std::string s = svg.substr(at);
  auto replaceAll = [&](const std::string& from, const std::string& to) {
    for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  };
  for (const char* q : {"'", "\""}) {
    replaceAll(std::string("id=") + q, std::string("id=") + q + prefix);
    replaceAll(std::string("href=") + q + "#", std::string("href=") + q + "#" + prefix);
  }
  replaceAll("url(#", "url(#" + prefix);
  return s;
}

std::string utcStamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

const char* kStyle = R"css(
body{font-family:sans-serif;margin:2em auto;max-width:1250px;color:#222;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}th,td{border:1px solid #ccc;padding:.25em .55em;text-align:right}
th{background:#f2f2f2}td.l,th.l{text-align:left}.ok{color:#1a7f37}.warn{color:#b35900}.bad{color:#c62828}
figure{margin:1em 0}figure svg{max-width:100%;height:auto;border:1px solid #eee}figcaption{font-size:.9em;color:#555}
pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em}.meta td{text-align:left}
)css";

// Marks the page once loaded: how many charts have a drawn extent, and any script error, so a
// headless browser's DOM dump shows whether everything rendered.
const char* kCheckScript = R"js(
window.rocksweepErrors=[];window.addEventListener('error',function(e){window.rocksweepErrors.push(String(e.message));
document.body.setAttribute('data-errors',String(window.rocksweepErrors.length));});
window.addEventListener('load',function(){var n=0;var s=document.querySelectorAll('figure svg');
for(var i=0;i<s.length;i++){var b=s[i].getBBox();if(b.width>0&&b.height>0&&s[i].querySelectorAll('path,polyline,polygon').length>0)n++;}
document.body.setAttribute('data-charts',String(s.length));document.body.setAttribute('data-charts-rendered',String(n));
if(!document.body.hasAttribute('data-errors'))document.body.setAttribute('data-errors','0');});
)js";

std::string table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                  std::size_t left_columns = 1) {
  std::string s = "<table><tr>";
  for (std::size_t i = 0; i < head.size(); ++i) s += std::string(i < left_columns ? "<th class=l>" : "<th>") + head[i] + "</th>";
  s += "</tr>\n";
  for (const auto& r : rows) {
    s += "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) s += std::string(i < left_columns ? "<td class=l>" : "<td>") + r[i] + "</td>";
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

std::string parameterSet(const ReportSweep& sw) {
  std::string s = "<h3>Sweep " + std::to_string(sw.sweep_id) + ": " + esc(sw.name) + "</h3>\n<table class=meta>";
  s += "<tr><th class=l>spec hash</th><td><code>" + esc(sw.spec_hash) + "</code></td></tr>";
  s += "<tr><th class=l>registered</th><td>" + esc(sw.created_at) + "</td></tr>";
  if (sw.spec.is_object() && sw.spec.contains("parameter_set") && sw.spec["parameter_set"].is_string())
    s += "<tr><th class=l>parameter set</th><td>" + esc(sw.spec["parameter_set"].get<std::string>()) + "</td></tr>";
  if (sw.spec.is_object()) {
    if (sw.spec.contains("parameters"))
      for (const auto& p : sw.spec["parameters"])
        s += "<tr><th class=l>swept <code>" + esc(p.value("path", std::string("?"))) + "</code></th><td>" +
             esc((p.contains("values") ? p["values"] : p).dump()) + "</td></tr>";
    for (const char* k : {"replicates", "seeds", "constraints", "derived"})
      if (sw.spec.contains(k))
        s += "<tr><th class=l>" + std::string(k) + "</th><td><code>" + esc(sw.spec[k].dump()) + "</code></td></tr>";
  }
  s += "</table>\n";
  if (sw.spec.is_object() && sw.spec.contains("base_scene"))
    s += "<details><summary>base scene (every fixed parameter)</summary><pre>" + esc(sw.spec["base_scene"].dump(2)) +
         "</pre></details>\n";
  return s;
}

std::string fitTable(const nlohmann::json& fit) {
  auto interval = [](const nlohmann::json& f, const char* k) {
    const auto it = f.find(k);
    return it != f.end() && it->is_array() && it->size() == 2 ? num((*it)[0]) + " – " + num((*it)[1]) : std::string("–");
  };
  std::vector<std::vector<std::string>> rows;
  const nlohmann::json none = nlohmann::json::object();
  const auto& inc = fit.value("incidence", none);
  if (inc.contains("error")) {
    rows.push_back({"incidence P", "–", "–", "no fit: " + esc(inc["error"].get<std::string>())});
  } else if (!inc.empty()) {
    rows.push_back({"incidence P: a (1/(J/kg))", num(inc.value("a", NAN)), interval(inc, "a_95"), ""});
    rows.push_back({"incidence P: b (d_i/1 m)", num(inc.value("b", NAN)), interval(inc, "b_95"),
                    "deviance " + num(inc.value("deviance", NAN)) + " on " + num(inc.value("dof", NAN)) + " dof"});
  }
  const auto& brk = fit.value("breakage_given_fragmentation", none);
  if (brk.contains("error")) {
    rows.push_back({"B_r given fragmentation", "–", "–", "no fit: " + esc(brk["error"].get<std::string>())});
  } else if (!brk.empty()) {
    rows.push_back({"B_r|frag: B_inf (plateau)", num(brk.value("b_inf", NAN)), interval(brk, "b_inf_95"),
                    esc(brk.value("plateau_note", std::string()))});
    rows.push_back({"B_r|frag: E0 (J/kg)", num(brk.value("e0", NAN)), interval(brk, "e0_95"), ""});
    rows.push_back({"B_r|frag: c (d_i/1 m)", num(brk.value("c", NAN)), interval(brk, "c_95"),
                    "reduced χ² " + num(brk.value("reduced_chi2", NAN))});
  }
  return table({"coefficient", "value", "95 %", "note"}, rows) + "<p><code>" + esc(fit.value("formula_text", std::string())) +
         "</code></p>\n";
}

std::string fragmentTable(const nlohmann::json& points) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& p : points) {
    const auto& pl = p["power_law"]["pooled"];
    const auto& rr = p["rosin_rammler"]["pooled"];
    const auto& bsd = p["power_law"]["replicates"]["exponent"];
    rows.push_back({num(p["block_diameter_m"]), num(p["drop_height_m"]), std::to_string(p["n_replicates"].get<std::size_t>()),
                    pl.is_object() ? num(pl["coefficient"]) : "–", pl.is_object() ? num(pl["exponent"]) : "–",
                    bsd.is_object() ? num(bsd["stddev"]) : "–", pl.is_object() ? num(pl["r_squared"]) : "–",
                    rr.is_object() ? num(rr["size_m"]) : "–", rr.is_object() ? num(rr["uniformity"]) : "–",
                    rr.is_object() ? num(rr["r_squared"]) : "–"});
  }
  return table({"d_i (m)", "H_i (m)", "replicates", "N(≥1 m³) a", "exponent b", "b sd", "r²", "RR size (m)", "RR n", "r²"}, rows,
               0);
}

std::string validationTable(const nlohmann::json& v) {
  if (!v.is_object() || !v.contains("cases") || !v["cases"].is_array())
    throw common::InputError("--validation", "not the validation.json of `rocksweep validate --out` (no \"cases\" array)");
  std::vector<std::vector<std::string>> rows;
  for (const auto& c : v["cases"]) {
    const auto& in = c.value("case", nlohmann::json::object());
    const bool ok = c.value("within_goal", false);
    rows.push_back({esc(in.value("name", std::string("?"))), num(in.value("block_volume_m3", NAN)),
                    num(in.value("drop_height_m", NAN)), num(in.value("measured_count", NAN)),
                    num(c.value("simulated_count_mean", nlohmann::json())), num(c.value("simulated_count_std", nlohmann::json())),
                    c.value("count_error", nlohmann::json()).is_number() ? num(100.0 * c.value("count_error", 0.0)) + " %" : "–",
                    num(in.value("max_measured_volume_m3", NAN)), num(c.value("largest_simulated_mean_m3", nlohmann::json())),
                    std::to_string(c.value("seeds_ok", 0)) + " / " + std::to_string(c.value("seeds_failed", 0)),
                    std::string("<span class=") + (ok ? "ok>within goal" : "bad>outside goal") + "</span>"});
  }
  std::string s = table({"case", "V0 (m³)", "H (m)", "measured blocks", "simulated mean", "sd", "error", "largest measured (m³)",
                         "largest simulated (m³)", "seeds ok / failed", "goal"},
                        rows);
  if (v.contains("goal_relative_error"))
    s += "<p>Goal: |error| ≤ " + num(100.0 * v["goal_relative_error"].get<double>()) + " %; " +
         std::to_string(v.value("seeds", 0)) + " seeds per case.</p>\n";
  return s;
}

}  // namespace

ReportSummary writeReport(const ReportInputs& in, const std::filesystem::path& out_html) {
  const auto t0 = std::chrono::steady_clock::now();
  const StoreAnalysis a = analyseStore(in.contents, UltimateCurve{});
  const std::string validation = in.validation ? validationTable(*in.validation) : std::string();
  ScratchDir scratch;
  ChartOptions opts;
  opts.formats = {"svg"};
  writeCharts(in.contents, scratch.path(), opts);
  const auto meta = nlohmann::json::parse(readText(scratch.path() / "charts.json"));
  const nlohmann::json fragment_fits = fragmentFitsJson(in.contents);

  std::set<std::string> versions;
  for (const auto& j : a.jobs) versions.insert(j.model_version);
  std::string versions_text;
  for (const auto& v : versions) versions_text += (versions_text.empty() ? "" : ", ") + esc(v.empty() ? "unknown" : v);

  std::ostringstream h;
  const std::string title =
      in.sweeps.size() == 1 ? in.sweeps.front().name : std::filesystem::path(in.contents.store).filename().string();
  h << "<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8><title>rocksweep report: " << esc(title) << "</title>\n<style>"
    << kStyle << "</style>\n<script>" << kCheckScript << "</script></head>\n<body>\n";
  h << "<h1>rocksweep report: " << esc(title) << "</h1>\n<table class=meta>"
    << "<tr><th class=l>store</th><td><code>" << esc(std::filesystem::absolute(in.contents.store).string()) << "</code></td></tr>"
    << "<tr><th class=l>engine model of the jobs</th><td>" << versions_text << "</td></tr>"
    << "<tr><th class=l>this rocksweep's model</th><td>" << esc(in.rocksweep_version) << "</td></tr>"
    << "<tr><th class=l>written</th><td>" << utcStamp() << "</td></tr></table>\n";

  h << "<h2>Parameter set</h2>\n<p>" << esc(a.parameter_set.text()) << "</p>\n";
  for (const auto& sw : in.sweeps) h << parameterSet(sw);

  h << "<h2>Jobs</h2>\n";
  std::vector<std::vector<std::string>> states;
  for (const auto& [state, n] : in.contents.jobs_by_state) states.push_back({esc(state), std::to_string(n)});
  states.push_back({"charted (done, status ok, rockfall)", std::to_string(a.jobs.size())});
  states.push_back({"done but result not ok", std::to_string(a.skipped_failed)});
  states.push_back({"not a rockfall scene", std::to_string(a.skipped_not_rockfall)});
  h << table({"jobs", "count"}, states);
  if (!in.failures.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& f : in.failures)
      rows.push_back({"<code>" + esc(f.job_id.substr(0, 12)) + "</code>", std::to_string(f.attempts), esc(f.reason)});
    h << "<p>Failed jobs (newest first):</p>\n" << table({"job", "attempts", "reason"}, rows, 3);
  } else {
    h << "<p class=ok>No failed job.</p>\n";
  }

  h << "<h2>Charts</h2>\n";
  const std::pair<const char*, const char*> charts[] = {
      {"fig7_incidence",
       "Fig. 7: breakage incidence, the share of replicates that fragmented (bars: 95 % Wilson interval), against g H_i and "
       "against Fr, with the fitted P = 1 − exp[−a (d_i/1 m)^b g H_i]."},
      {"fig6a_br_froude",
       "Fig. 6a: relative breakage B_r of the blocks that fragmented against Fr = 2H_i/d_i (bars: 95 % interval of the mean), "
       "with the expected B_r = incidence × B_r given fragmentation (open squares) and the fitted curves."},
      {"fig6b_br_length",
       "Fig. 6b: B_r of the blocks that fragmented against their H_i/d50; ringed points have d50 below the minimum fragment "
       "size."},
      {"fig5_psd",
       "Fig. 5: fragment size distributions of the blocks that fragmented (mass fraction passing), one panel per block size, "
       "one curve per drop height (mean, band: min–max; the key says how many replicates stayed unbroken); dashed: F_u."}};
  std::size_t n_charts = 0;
  for (const auto& [stem, caption] : charts) {
    h << "<figure id=" << stem << ">"
      << inlineSvg(readText(scratch.path() / (std::string(stem) + ".svg")), std::string(stem) + "_") << "<figcaption>"
      << esc(caption) << "</figcaption></figure>\n";
    ++n_charts;
  }

  h << "<h2>Design equation</h2>\n<p>Two parts (results/README.md, design equation): the incidence P = 1 − exp[−a "
       "(d_i/1 m)^b g H_i], binomial maximum likelihood on every point; B_r given fragmentation = B_inf [1 − exp(−(g H_i "
       "(d_i/1 m)^c / E0))], weighted least squares on the fragmented replicates' means; expected B_r = P × B_r|frag. Valid "
       "only inside the range of the fitted points.</p>\n"
    << fitTable(meta.value("design_fit", nlohmann::json::object()));
  h << "<h2>Block-size distributions (fits)</h2>\n<p>Per point, pooled over replicates: N(≥V) = a·(V/1 m³)^(−b) "
       "fitted to the number of fragments per replicate against volume, and Rosin–Rammler F(d) = 1 − exp[−(d/size)^n] "
       "on the mass passing. Files per point: <code>rocksweep export --fragments DIR</code>.</p>\n"
    << fragmentTable(fragment_fits);

  h << "<h2>Validation</h2>\n";
  if (in.validation) {
    h << "<p>From <code>" << esc(in.validation_source) << "</code>.</p>\n";
    // The set it validated, for the reader to hold against the parameter set of the charts above.
    const auto set = in.validation->find("breakage");
    if (set != in.validation->end() && set->is_object())
      h << "<p>Parameter set validated (its base scene's breakage block): <code>" << esc(set->dump()) << "</code>.</p>\n";
    else
      h << "<p class=warn>The validation file does not say which parameter set it validated.</p>\n";
    h << validation;
  } else {
    h << "<p class=warn>No validation file given (<code>rocksweep report --validation "
         "out/validation/validation.json</code> after <code>rocksweep validate FILE --out out/validation</code>).</p>\n";
  }

  h << "<h2>Resolution and precision of every point</h2>\n<p>Resolved mass: the share of the block's mass still in simulated "
       "particles (the rest is fines spread on the progeny curve below d_min). d50 resolved: replicates whose d50 is at or above "
       "d_min. Incidence: the share of replicates that fragmented (95 % Wilson interval); B_r given fragmentation over those "
       "(95 % Student t); expected B_r = incidence × B_r given fragmentation (a joint interval, inside [0, 1]).";
  if (in.precision.is_object())
    h << " Target: standard error of " << esc(in.precision.value("quantity", std::string("?"))) << " ≤ "
      << num(in.precision.value("standard_error", NAN)) << ".";
  h << "</p>\n";
  std::set<std::string> short_points;
  if (in.precision.is_object() && in.precision.contains("short"))
    for (const auto& s : in.precision["short"]) short_points.insert(s.value("params", nlohmann::json::object()).dump());
  std::vector<std::vector<std::string>> rows;
  std::size_t unresolved = 0;
  auto range = [](const Interval& i) { return num(i.low) + " – " + num(i.high); };
  for (const auto& g : a.groups) {
    const bool d50_ok = g.d50_resolved == g.members.size();
    const bool mass_ok = g.resolved_mass_fraction.mean >= 0.5;
    unresolved += d50_ok ? 0 : 1;
    std::string status = d50_ok && mass_ok
                             ? "<span class=ok>resolved</span>"
                             : std::string("<span class=warn>") + (d50_ok ? "" : "d50 below d_min") +
                                   (d50_ok || mass_ok ? "" : "; ") + (mass_ok ? "" : "resolved mass < 50 %") + "</span>";
    std::string precision;
    if (in.precision.is_object()) {
      bool is_short = false;
      for (const auto& s : short_points) {
        const auto p = nlohmann::json::parse(s);
        if (p.contains("block.diameter_m") && p.contains("drop_height_m") &&
            std::abs(p["block.diameter_m"].get<double>() - g.block_diameter_m) <= 1e-9 * g.block_diameter_m &&
            std::abs(p["drop_height_m"].get<double>() - g.drop_height_m) <= 1e-9 * g.drop_height_m)
          is_short = true;
      }
      precision = is_short ? "<span class=bad>target not met</span>" : "<span class=ok>target met</span>";
    }
    const std::size_t k = g.fragmented_members.size();
    rows.push_back({num(g.block_diameter_m), num(g.drop_height_m), num(g.froude),
                    std::to_string(k) + " / " + std::to_string(g.members.size()),
                    num(g.incidence) + " (" + range(g.incidence_95) + ")",
                    k ? num(g.br_fragmented.mean) + " (" + range(g.br_fragmented_95) + ")" : std::string("–"),
                    num(g.expected_br) + " (" + range(g.expected_br_95) + ")", precision,
                    num(g.resolved_mass_fraction.mean) + " (" + num(g.resolved_mass_fraction.min) + "–" +
                        num(g.resolved_mass_fraction.max) + ")",
                    std::to_string(g.d50_resolved) + " / " + std::to_string(g.members.size()), status});
  }
  h << "<p>" << unresolved << " of " << a.groups.size() << " points have a replicate whose d50 lies below d_min.</p>\n"
    << table({"d_i (m)", "H_i (m)", "Fr", "fragmented", "incidence (95 %)", "B_r given fragmentation (95 %)",
              "expected B_r (95 %)", "precision target", "resolved mass (min–max)", "d50 resolved", "status"},
             rows, 0);
  h << "<p style='color:#777;font-size:.85em'>Written by <code>rocksweep report</code>; every number is read from the store "
       "(the charts' CSVs: <code>rocksweep charts</code>).</p>\n</body></html>\n";

  std::ofstream out(out_html, std::ios::binary | std::ios::trunc);
  out << h.str();
  out.close();
  if (!out) throw std::runtime_error("cannot write " + out_html.string());
  ReportSummary s;
  s.n_jobs = a.jobs.size();
  s.n_points = a.groups.size();
  s.n_charts = n_charts;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace rocksweep::results
