#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace rocksweep::results::detail {

// The gnuplot executable: $ROCKSWEEP_GNUPLOT when set, else "gnuplot" found on PATH. Throws
// std::runtime_error with an install hint when there is none.
std::filesystem::path findGnuplot();

// Runs `gnuplot -e formats="<formats>" <script>` with `dir` as working directory, its output
// going to dir/gnuplot.log. Throws std::runtime_error (quoting the log) when it fails.
void runGnuplot(const std::filesystem::path& gnuplot, const std::filesystem::path& dir, const std::string& script,
                const std::vector<std::string>& formats);

}  // namespace rocksweep::results::detail
