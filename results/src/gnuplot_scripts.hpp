#pragma once
#include <string>
#include <vector>

#include "chart_data.hpp"

#include <rocksweep/results/relative_breakage.hpp>

namespace rocksweep::results::detail {

// gnuplot 5 scripts that read the CSVs beside them (run in that folder). Each renders its figure
// in every format of the gnuplot variable `formats` (default "png svg pdf"), e.g.
//   gnuplot -e 'formats="png"' fig5_psd.gp
// `subtitle` lines are gnuplot enhanced text (plain text through gnuplotLiteral).
std::string fig5Script(const std::vector<PsdSeries>& series, const std::vector<double>& panel_sizes_m,
                       const std::vector<std::string>& subtitle, const UltimateCurve& ultimate);

// A second store's points on Figs. 6a/6b (compare_relative_breakage.csv, same columns as
// fig6_relative_breakage.csv; its `series` column indexes `block_sizes_m` of fig6Script).
struct Fig6Compare {
  std::vector<std::size_t> series;  // the series indices the compare CSV uses
  std::string primary_key;          // key entries (enhanced text) for the solid and the dashed style
  std::string compare_key;
};

// Fig. 6a (froude_axis) or 6b (H_i/d50 axis) from fig6_relative_breakage.csv: B_r given
// fragmentation with its 95 % interval, the expected B_r beside, points joined in x order; the y
// axis runs from 0 to above min(1, br_max). block_sizes_m: the colours, the primary store's sizes
// first (its CSV's series 1..n_primary), then sizes only `compare` has. On 6a the design curves of
// design_curves.csv (B_r given fragmentation and its band, the expected B_r) when they fitted;
// `no_fit` (words) is printed on the chart when non-empty.
std::string fig6Script(bool froude_axis, const std::vector<double>& block_sizes_m, std::size_t n_primary,
                       const std::vector<std::string>& subtitle, double br_max, const Fig6Compare* compare,
                       bool draw_breakage_fit, bool draw_expected_fit, const std::string& no_fit);
// Fig. 7: incidence with its Wilson interval against g H_i and against Fr, per block size, with the
// fitted incidence and its band (design_curves.csv) when it fitted, else `no_fit` in words.
std::string fig7Script(const std::vector<double>& block_sizes_m, std::size_t n_primary, const std::vector<std::string>& subtitle,
                       bool draw_fit, const std::string& no_fit, double fragmented_share);
// `text` as literal enhanced text inside a gnuplot double-quoted string (no sub/superscripts).
std::string gnuplotLiteral(const std::string& text);

}  // namespace rocksweep::results::detail
