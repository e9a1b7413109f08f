#pragma once
#include <string>
#include <vector>

#include "chart_data.hpp"

namespace rocksweep::results::detail {

// gnuplot 5 scripts that read the CSVs beside them (run in that folder). Each renders its figure
// in every format of the gnuplot variable `formats` (default "png svg pdf"), e.g.
//   gnuplot -e 'formats="png"' fig5_psd.gp
std::string fig5Script(const std::vector<PsdSeries>& series, const std::vector<double>& panel_sizes_m,
                       const std::string& subtitle);
// Fig. 6a (froude_axis) or 6b (H_i/d50 axis) from fig6_relative_breakage.csv; the y axis runs
// from 0 to above max(1, br_max), the largest replicate B_r.
std::string fig6Script(bool froude_axis, const std::vector<double>& block_sizes_m, const std::string& subtitle, double br_max);

}  // namespace rocksweep::results::detail
