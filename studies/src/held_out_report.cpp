// The held-out validation's report files: the markdown (given fragmentation, held-out and
// in-sample side by side, docs/FIELD_VALIDATION.md "How to read the table") and the chart.
#include <rocksweep/studies/held_out.hpp>

#include <rocksweep/studies/given_fragmentation.hpp>
#include <rocksweep/studies/report_files.hpp>

#include <sstream>

namespace rocksweep::studies {
namespace {

using nlohmann::json;

std::string cellOf(const json& v) { return v.is_null() ? std::string("-") : sig(v.get<double>(), 3); }

std::string joined(const json& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i].get<std::string>();
  return s;
}

// The columns of the side-by-side tables: held-out, in-sample and (when the protocol has one) the lab set.
struct Columns {
  const json& held;
  const json& in_sample;
  const json* lab;
  std::size_t count() const { return lab ? 3 : 2; }
};

void sideBySide(std::ostringstream& o, const Columns& col) {
  o << "| case | quantity | measured | held-out | in-sample |" << (col.lab ? " lab set |" : "") << "\n|---|---|---|---|---|"
    << (col.lab ? "---|" : "") << "\n";
  for (std::size_t h = 0; h < col.held.size(); ++h) {
    const json& ho = col.held[h];
    const json& is = col.in_sample[h];
    const json* lb = col.lab ? &(*col.lab)[h] : nullptr;
    const std::string c = ho["case"].get<std::string>();
    auto row = [&](const std::string& quantity, const std::string& measured, auto cell) {
      o << "| " << c << " | " << quantity << " | " << measured << " | " << cell(ho) << " | " << cell(is) << " |";
      if (lb) o << " " << cell(*lb) << " |";
      o << "\n";
    };
    row("set", "", [&](const json& p) {
      return p["candidate"].get<std::string>() +
             (p.contains("training_cases") ? " (chosen on " + joined(p["training_cases"]) + ")" : "");
    });
    row("incidence: fragmented of ok runs, share [95 % Wilson]", "not in Table 3",
        [](const json& p) { return incidenceCell(p); });
    row("count above the smallest measured volume", cellOf(ho["count"]["measured"]),
        [](const json& p) { return distributionCell(p["count"]); });
    row("largest fragment m3", cellOf(ho["largest_m3"]["measured"]),
        [](const json& p) { return distributionCell(p["largest_m3"]); });
    row("failed runs", "", [](const json& p) { return std::to_string(p["failed_runs"].get<std::size_t>()); });
  }
}

void curveTable(std::ostringstream& o, const Columns& col) {
  o << "| case | V m3 | measured N(>= V) | held-out | in-sample |" << (col.lab ? " lab set |" : "") << "\n|---|---|---|---|---|"
    << (col.lab ? "---|" : "") << "\n";
  for (std::size_t h = 0; h < col.held.size(); ++h) {
    const json& curve = col.held[h]["curve"];
    for (std::size_t k = 0; k < curve.size(); ++k) {
      o << "| " << col.held[h]["case"].get<std::string>() << " | " << sig(curve[k]["volume_m3"].get<double>(), 3) << " | "
        << cellOf(curve[k]["measured"]) << " | " << distributionCell(curve[k]) << " | "
        << distributionCell(col.in_sample[h]["curve"][k]) << " |";
      if (col.lab) o << " " << distributionCell((*col.lab)[h]["curve"][k]) << " |";
      o << "\n";
    }
  }
}

}  // namespace

std::string heldOutMarkdown(const json& r) {
  std::ostringstream o;
  const json& p = r["protocol"];
  o << "# Held-out field validation: " << r["name"].get<std::string>() << "\n\n";
  for (const auto& note : r["notes"]) o << "**" << note.get<std::string>() << "**\n\n";
  o << "Engine model " << r["model_version"].get<std::string>() << ", built from commit `"
    << r["source_commit"].get<std::string>() << "`. Protocol `" << p["name"].get<std::string>() << "` (file `"
    << p["file"].get<std::string>() << "`, SHA-256 `" << p["sha256"].get<std::string>()
    << "`; registered: " << p["registered"].get<std::string>() << "). Objective `" << r["objective"].get<std::string>()
    << "` over " << r["candidates"].size() << " candidate sets, " << r["selection_seeds"] << " selection seeds per case and set; "
    << r["prediction_seeds"]
    << " fresh seeds per case to predict. Each case is predicted by the set chosen on the other cases (held-out); the set "
       "chosen on all cases (in-sample) is shown beside it, never instead. A run fragmented when its largest piece is below "
    << sig(r["fragmented_share"].get<double>(), 3)
    << " of the block; every distribution below is over the runs that fragmented (mean / median / 10-90 % / the measured "
       "value's percentile). "
    << r["incidence_note"].get<std::string>() << "\n\n";
  const Columns col{r["held_out"], r["in_sample"]["predictions"],
                    r["lab_set"].is_null() ? nullptr : &r["lab_set"]["predictions"]};
  o << "## Given fragmentation: held-out and in-sample side by side\n\n";
  sideBySide(o, col);
  o << "\n## Cumulative number-volume curve N(>= V), given fragmentation\n\nTable 3 measures it at its two ends: N(>= smallest "
       "measured volume) = the count, N(>= largest) = 1.\n\n";
  curveTable(o, col);
  o << "\n## Every choice: winner, margin over the runner-up, the grid's edges\n\n"
    << "| choice | chosen on | winner | objective | runner-up | its objective | margin | on the grid's edge |\n"
    << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : r["splits"]) {
    std::string edge;
    for (const auto& e : s["on_edge"])
      edge += (edge.empty() ? "" : "; ") + e["path"].get<std::string>() + " " + e["side"].get<std::string>() + " (" +
              e["reason"].get<std::string>() + ")";
    o << "| " << (s["held_out_case"].is_null() ? std::string("in-sample") : "predicts " + s["held_out_case"].get<std::string>())
      << " | " << joined(s["training_cases"]) << " | " << s["winner"].get<std::string>() << " | " << cellOf(s["objective"])
      << " | " << (s["runner_up"].is_null() ? std::string("-") : s["runner_up"].get<std::string>()) << " | "
      << cellOf(s["runner_up_objective"]) << " | " << cellOf(s["margin"]) << " | "
      << (edge.empty() ? "inside" : "**" + edge + "**") << " |\n";
  }
  o << "\n## Grid extensions (the protocol's rule, before any prediction run)\n\n";
  if (r["grid"]["extensions"].empty()) {
    bool on_edge = false;
    for (const auto& s : r["splits"]) on_edge = on_edge || !s["on_edge"].empty();
    o << (on_edge ? "None made (the protocol allows " +
                        r["protocol"]["document"].value("extend", json::object()).value("max_rounds", json(0)).dump() +
                        " rounds); the winners above sit on the registered grid's edge.\n"
                  : std::string("None: no winner sat on an edge of the registered grid.\n"));
  }
  for (const auto& e : r["grid"]["extensions"])
    o << "- round " << e["round"] << ": " << e["path"].get<std::string>() << " " << e["side"].get<std::string>() << " side, "
      << e["value"].dump() << (e["added"].get<bool>() ? " added" : " not added: " + e.value("reason", std::string())) << " (for "
      << joined(e["triggered_by"]) << ")\n";
  if (!r["resolution"].is_null()) {
    const json& res = r["resolution"];
    o << "\n## Counts converged in resolution\n\nThe in-sample set (" << res["candidate"].get<std::string>() << ") on the first "
      << res["seeds_per_case"] << " prediction seeds of each case, at d_min_fraction "
      << sig(res["d_min_fraction"].get<double>(), 3)
      << " and at half of it (the same seeds), given fragmentation.\n\n| case | quantity | at "
      << sig(res["d_min_fraction"].get<double>(), 3) << " | at " << sig(res["half_d_min_fraction"].get<double>(), 3)
      << " |\n|---|---|---|---|\n";
    for (const auto& c : res["cases"]) {
      const std::string n = c["case"].get<std::string>();
      const json &a = c["at_d_min"], &b = c["at_half_d_min"];
      o << "| " << n << " | incidence | " << incidenceCell(a) << " | " << incidenceCell(b) << " |\n"
        << "| " << n << " | count | " << distributionCell(a["count"]) << " | " << distributionCell(b["count"]) << " |\n"
        << "| " << n << " | largest m3 | " << distributionCell(a["largest_m3"]) << " | " << distributionCell(b["largest_m3"])
        << " |\n"
        << "| " << n << " | CPU s per run | " << sig(a["cpu_s_per_run"].get<double>(), 3) << " | "
        << sig(b["cpu_s_per_run"].get<double>(), 3) << " |\n";
    }
  }
  o << "\n## Selection errors (given fragmentation) per candidate and case\n\n| candidate |";
  for (const auto& h : r["held_out"]) o << " " << h["case"].get<std::string>() << " |";
  o << " mean |\n|---|";
  for (std::size_t i = 0; i < r["held_out"].size(); ++i) o << "---|";
  o << "---|\n";
  for (const auto& s : r["selection"]) {
    o << "| " << s["candidate"].get<std::string>() << " |";
    for (std::size_t i = 0; i < s["case_errors"].size(); ++i)
      o << " " << cellOf(s["case_errors"][i]) << " (" << s["case_fragmented_runs"][i] << " fragmented, "
        << s["case_failed_runs"][i] << " failed) |";
    o << " " << cellOf(s["objective_all"]) << " |\n";
  }
  const json& cost = r["cost"];
  o << "\n## Cost\n\n"
    << cost["runs"] << " runs, " << sig(cost["cpu_s"].get<double>(), 3) << " CPU s ("
    << sig(cost["selection_cpu_s"].get<double>(), 3) << " to choose), " << sig(cost["wall_s"].get<double>(), 3)
    << " s wall in this invocation; " << cost["cached_runs"] << " of the runs came from the run cache. Runs by the commit of "
    << "the binary that ran them:";
  const char* sep = " ";
  for (const auto& [commit, n] : cost["run_commits"].items()) {
    o << sep << "`" << commit << "` " << n;
    sep = ", ";
  }
  o << ".\n\n| case | runs at d_min | CPU s | CPU s per run |\n|---|---|---|---|\n";
  for (const auto& c : cost["cases"])
    o << "| " << c["case"].get<std::string>() << " | " << c["runs"] << " | " << sig(c["cpu_s"].get<double>(), 3) << " | "
      << sig(c["cpu_s_per_run"].get<double>(), 3) << " |\n";
  return o.str();
}

std::vector<std::filesystem::path> writeHeldOutFiles(const json& r, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files{dir / "held_out.json", dir / "held_out.md", dir / "held_out.dat", dir / "held_out.gp"};
  writeTextFile(files[0], r.dump(2) + "\n");
  writeTextFile(files[1], heldOutMarkdown(r));
  // One row per case and kind, given fragmentation: measured, p10, median, p90 of the count and the largest fragment.
  std::ostringstream dat;
  dat << "# case_index kind(0 held-out, 1 in-sample) count_measured count_p10 count_median count_p90 largest_measured "
         "largest_p10 largest_median largest_p90 case (over the runs that fragmented)\n";
  auto row = [&](std::size_t i, int kind, const json& p) {
    auto v = [](const json& x) { return x.is_null() ? std::string("nan") : num(x.get<double>()); };
    const auto& c = p["count"];
    const auto& l = p["largest_m3"];
    dat << i << " " << kind << " " << v(c["measured"]) << " " << v(c["p10"]) << " " << v(c["median"]) << " " << v(c["p90"]) << " "
        << v(l["measured"]) << " " << v(l["p10"]) << " " << v(l["median"]) << " " << v(l["p90"]) << " "
        << p["case"].get<std::string>() << "\n";
  };
  for (std::size_t i = 0; i < r["held_out"].size(); ++i) row(i, 0, r["held_out"][i]);
  for (std::size_t i = 0; i < r["in_sample"]["predictions"].size(); ++i) row(i, 1, r["in_sample"]["predictions"][i]);
  writeTextFile(files[2], dat.str());
  const std::string data = std::filesystem::absolute(files[2]).string();
  std::ostringstream gp;
  gp << "# Predicted distributions given fragmentation (10-90 % bar, median point) against the measured value (star).\n"
     << "set terminal pngcairo size 1200,500 noenhanced\nset output '" << std::filesystem::absolute(dir / "held_out.png").string()
     << "'\nset multiplot layout 1,2 title 'Held-out validation given fragmentation, " << r["name"].get<std::string>()
     << ", engine model " << r["model_version"].get<std::string>() << " (" << r["prediction_seeds"]
     << " fresh seeds per case)'\nset key top left\nset xrange [-0.5:" << r["held_out"].size() << "-0.5]\nset grid y\n"
     << "set xtics (";
  for (std::size_t i = 0; i < r["held_out"].size(); ++i)
    gp << (i ? ", " : "") << "'" << r["held_out"][i]["case"].get<std::string>() << "' " << i;
  gp << ")\nset title 'fragments above the smallest measured volume'\nset ylabel 'count'\n"
     << "plot '" << data << "' u ($1-0.1):($2==0?$5:1/0):4:6 w yerrorbars lw 2 t 'held-out (10-90 %, median)', \\\n"
     << "     '' u ($1+0.1):($2==1?$5:1/0):4:6 w yerrorbars lw 1 dt 2 t 'in-sample', \\\n"
     << "     '' u 1:($2==0?$3:1/0) w p pt 3 ps 2 lc rgb 'black' t 'measured'\n"
     << "set title 'largest fragment'\nset ylabel 'volume (m^3)'\nset logscale y\n"
     << "plot '" << data << "' u ($1-0.1):($2==0?$9:1/0):8:10 w yerrorbars lw 2 t 'held-out (10-90 %, median)', \\\n"
     << "     '' u ($1+0.1):($2==1?$9:1/0):8:10 w yerrorbars lw 1 dt 2 t 'in-sample', \\\n"
     << "     '' u 1:($2==0?$7:1/0) w p pt 3 ps 2 lc rgb 'black' t 'measured'\nunset multiplot\n";
  writeTextFile(files[3], gp.str());
  if (runGnuplot(files[3])) files.push_back(dir / "held_out.png");
  return files;
}

}  // namespace rocksweep::studies
