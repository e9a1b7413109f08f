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
// `x_column` = "froude" (Fig. 6a) or "length" (Fig. 6b); rows of fig6_relative_breakage.csv.
std::string fig6Script(bool froude_axis, const std::vector<double>& block_sizes_m,
                       const std::string& subtitle);

}  // namespace rocksweep::results::detail
