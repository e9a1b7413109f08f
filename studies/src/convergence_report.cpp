#include <rocksweep/studies/convergence.hpp>

#include <algorithm>
#include <sstream>
#include <vector>

#include <rocksweep/studies/report_files.hpp>

namespace rocksweep::studies {

namespace {

std::string csvText(const ConvergenceReport& rep) {
  std::string out = csvRow(
      {"setting",    "dt_fraction",    "stiffness_scale", "d_min_fraction",   "laguerre_iterations", "skin_fraction",
       "runs",       "failed",         "cpu_time_mean_s", "cpu_time_std_s",   "wall_time_mean_s",    "wall_time_std_s",
       "steps_mean", "br_mean",        "br_std",          "br_abs_error",     "br_rel_error",        "br_z",
       "d50_mean_m", "d50_std_m",      "d50_rel_error",   "n_fragments_mean", "n_fragments_std",     "n_fragments_rel_error",
       "psd_l1",     "combined_error", "meets_tolerance", "pareto",           "first_failure"});
  for (const SettingSummary& s : rep.settings) {
    const NumericalSetting& n = s.setting;
    auto opt = [](const auto& v) { return v ? num(static_cast<double>(*v)) : std::string(); };
    out += csvRow({n.label,
                   opt(n.dt_fraction),
                   opt(n.stiffness_scale),
                   opt(n.d_min_fraction),
                   opt(n.laguerre_iterations),
                   opt(n.skin_fraction),
                   std::to_string(s.runs),
                   std::to_string(s.failed),
                   num(s.cpu_time_s.mean),
                   num(s.cpu_time_s.stddev),
                   num(s.wall_time_s.mean),
                   num(s.wall_time_s.stddev),
                   num(s.steps.mean),
                   num(s.relative_breakage.mean),
                   num(s.relative_breakage.stddev),
                   num(s.br_abs_error),
                   num(s.br_rel_error),
                   num(s.br_z),
                   num(s.d50_m.mean),
                   num(s.d50_m.stddev),
                   num(s.d50_rel_error),
                   num(s.n_fragments.mean),
                   num(s.n_fragments.stddev),
                   num(s.n_fragments_rel_error),
                   num(s.psd_l1),
                   num(s.combined_error),
                   s.meets_tolerance ? "1" : "0",
                   s.pareto ? "1" : "0",
                   s.first_failure});
  }
  return out;
}

std::string tableText(const ConvergenceReport& rep) {
  std::ostringstream os;
  os << "| setting | runs (failed) | CPU s | wall s | steps | B_r mean ± std | B_r err (z) | d50 m | d50 err | "
        "fragments | frag err | PSD L1 | error | tol | Pareto |\n";
  os << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SettingSummary& s : rep.settings) {
    os << "| " << s.setting.label << " | " << s.runs << " (" << s.failed << ") | " << sig(s.cpu_time_s.mean) << " | "
       << sig(s.wall_time_s.mean) << " | " << sig(s.steps.mean, 4) << " | " << sig(s.relative_breakage.mean) << " ± "
       << sig(s.relative_breakage.stddev) << " | " << sig(s.br_rel_error, 2) << " (" << sig(s.br_z, 2) << ") | "
       << sig(s.d50_m.mean) << " | " << sig(s.d50_rel_error, 2) << " | " << sig(s.n_fragments.mean, 4) << " ± "
       << sig(s.n_fragments.stddev, 3) << " | " << sig(s.n_fragments_rel_error, 2) << " | " << sig(s.psd_l1, 2) << " | "
       << sig(s.combined_error, 2) << " | " << (s.meets_tolerance ? "yes" : "no") << " | " << (s.pareto ? "*" : "") << " |\n";
  }
  return os.str();
}

std::string summaryText(const ConvergenceReport& rep) {
  std::ostringstream os;
  const SettingSummary& r = rep.settings.front();
  os << "Reference: " << r.setting.describe() << " (" << rep.seeds << " seeds)\n";
  os << "Reference seed spread: B_r std " << sig(rep.reference_br_std) << ", mean PSD L1 of one seed from the mean "
     << sig(rep.reference_psd_l1_spread) << "\n";
  os << "Errors: relative errors of the seed means against the reference means; PSD L1 = integral of |F - F_ref| "
        "d ln d over [1e-3 d_i, d_i]; z = B_r difference / its standard error (< 2: within seed spread); "
        "error = max(B_r rel, d50 rel, PSD L1); fragment count not in the error.\n";
  if (rep.cheapest_meeting) {
    const SettingSummary& c = rep.settings[*rep.cheapest_meeting];
    os << "Cheapest setting within tolerance " << rep.tolerance << ": " << c.setting.label << " (" << c.setting.describe()
       << "), error " << sig(c.combined_error, 2) << ", " << sig(c.cpu_time_s.mean) << " s CPU per run\n";
  } else {
    os << "No setting meets tolerance " << rep.tolerance << "\n";
  }
  return os.str();
}

std::string chartData(const ConvergenceReport& rep, bool pareto_only) {
  // Columns: CPU time, error (floored so log axes can show an exact 0), pareto flag, label.
  std::vector<const SettingSummary*> rows;
  for (const SettingSummary& s : rep.settings) {
    if (s.failed == 0 && (!pareto_only || s.pareto)) rows.push_back(&s);
  }
  // Sorted by cost so the Pareto points join into a front.
  std::stable_sort(rows.begin(), rows.end(), [](auto* a, auto* b) { return a->cpu_time_s.mean < b->cpu_time_s.mean; });
  std::ostringstream os;
  os << "# cpu_time_s combined_error pareto label\n";
  for (const SettingSummary* p : rows) {
    const SettingSummary& s = *p;
    os << num(s.cpu_time_s.mean) << ' ' << num(std::max(s.combined_error, 1e-4)) << ' ' << (s.pareto ? 1 : 0) << " \""
       << s.setting.label << "\"\n";
  }
  return os.str();
}

std::string chartScript(const ConvergenceReport& rep, const std::filesystem::path& dir) {
  std::ostringstream os;
  os << "set terminal pngcairo size 1000,700 noenhanced\nset output '" << (dir / "convergence.png").string() << "'\n"
     << "set logscale xy\nset xlabel 'CPU time per run (s, one thread)'\nset ylabel 'error vs reference (max of B_r rel, d50 "
        "rel, PSD L1)'\n"
     << "set title 'rocksweep convergence: error against run time (" << rep.seeds << " seeds; errors < 1e-4 drawn at 1e-4)'\n"
     << "set grid\nset key top right noenhanced\n"
     << "set arrow from graph 0, first " << num(rep.tolerance) << " to graph 1, first " << num(rep.tolerance)
     << " nohead dt 2 lc rgb 'gray40'\n"
     << "plot '" << (dir / "convergence_data.dat").string()
     << "' using 1:2 with points pt 7 ps 1.2 lc rgb '#4477aa' title 'setting', \\\n"
     << "     '" << (dir / "convergence_pareto.dat").string()
     << "' using 1:2 with linespoints pt 6 ps 2.2 lw 2 lc rgb '#cc3311' title 'Pareto front', \\\n"
     << "     '" << (dir / "convergence_data.dat").string()
     << "' using 1:2:4 with labels noenhanced offset 0.8,0.6 left font ',8' notitle\n";
  return os.str();
}

}  // namespace

std::string writeConvergenceReport(const ConvergenceReport& rep, const std::filesystem::path& dir) {
  const std::string table = tableText(rep);
  const std::string summary = summaryText(rep);
  writeTextFile(dir / "convergence.csv", csvText(rep));
  writeTextFile(dir / "convergence.md", "# Convergence study\n\n" + summary + "\n" + table);
  writeTextFile(dir / "convergence_data.dat", chartData(rep, false));
  writeTextFile(dir / "convergence_pareto.dat", chartData(rep, true));
  const std::filesystem::path abs = std::filesystem::absolute(dir);
  writeTextFile(dir / "convergence.gp", chartScript(rep, abs));
  const bool drawn = runGnuplot(abs / "convergence.gp");
  return table + "\n" + summary + (drawn ? "Chart: convergence.png\n" : "Chart script: convergence.gp (gnuplot not run)\n");
}

}  // namespace rocksweep::studies
