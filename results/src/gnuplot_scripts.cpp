#include "gnuplot_scripts.hpp"

#include "csv_format.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <sstream>

namespace rocksweep::results::detail {
namespace {

// Colour-blind-safe qualitative palette (Okabe-Ito), cycled for many series.
const char* colour(std::size_t one_based) {
  static const char* kPalette[] = {"#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#000000", "#F0E442"};
  return kPalette[(one_based - 1) % 8];
}

// Sequential ramp (viridis, its light-yellow end cut for contrast on white) for ordered series
// such as drop heights: position (one_based - 1) / (n - 1) along the ramp.
std::string ramp(std::size_t one_based, std::size_t n) {
  static const int kStops[][3] = {{0x44, 0x01, 0x54}, {0x48, 0x28, 0x78}, {0x3E, 0x4A, 0x89},
                                  {0x31, 0x68, 0x8E}, {0x26, 0x82, 0x8E}, {0x1F, 0x9E, 0x89},
                                  {0x35, 0xB7, 0x79}, {0x6D, 0xCD, 0x59}, {0xB4, 0xDE, 0x2C}};
  constexpr std::size_t kLast = 8;
  const double t = n <= 1 ? 0.0 : static_cast<double>(one_based - 1) / static_cast<double>(n - 1);
  const double x = t * kLast;
  const std::size_t i = std::min<std::size_t>(kLast - 1, static_cast<std::size_t>(x));
  const double f = x - static_cast<double>(i);
  char buf[8];
  int rgb[3];
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<int>(std::lround(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c])));
  }
  std::snprintf(buf, sizeof buf, "#%02X%02X%02X", rgb[0], rgb[1], rgb[2]);
  return buf;
}

std::string lengthLabel(double metres) { return formatNumber(metres) + " m"; }

// Title lines below a chart's title, smaller.
std::string subtitleLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += "\\n{/*0.8 " + l + "}";
  return s;
}

// Shared head: formats loop opening, terminal per format.
std::string head(const std::string& comment, const std::string& stem, const std::string& png_size,
                 const std::string& vector_size_in) {
  std::ostringstream s;
  s << "# " << comment << "\n"
    << "# Written by `rocksweep charts`; edit freely and rerun: gnuplot " << stem << ".gp\n"
    << "# (one format only: gnuplot -e 'formats=\"png\"' " << stem << ".gp)\n"
    << "if (!exists(\"formats\")) formats = \"png svg pdf\"\n"
    << "set datafile separator comma\n"
    << "set encoding utf8\n"
    << "do for [fmt in formats] {\n"
    << "  if (fmt eq \"png\") { set terminal pngcairo size " << png_size << " enhanced font \"Sans,13\" linewidth 1.2 }\n"
    << "  if (fmt eq \"svg\") { set terminal svg size " << png_size << " enhanced font \"Sans,13\" background rgb \"white\" }\n"
    << "  if (fmt eq \"pdf\") { set terminal pdfcairo size " << vector_size_in << " enhanced font \"Sans,10\" }\n"
    << "  set output \"" << stem << ".\".fmt\n";
  return s.str();
}

}  // namespace

std::string gnuplotLiteral(const std::string& text) {
  std::string s;
  for (const char c : text) {
    switch (c) {
      case '"':
        s += "\\\"";  // \" : a quote that ends no string
        break;
      case '\\':
        s += "\\\\\\\\";  // a literal backslash through the string and the enhanced-text escapes
        break;
      case '_':
      case '^':
      case '@':
      case '&':
      case '~':
      case '{':
      case '}':
        s += "\\\\";  // \\x in the file: enhanced text prints x itself
        s += c;
        break;
      default:
        s += c;
    }
  }
  return s;
}

std::string fig5Script(const std::vector<PsdSeries>& series, const std::vector<double>& panel_sizes_m,
                       const std::vector<std::string>& subtitle) {
  const std::size_t n = panel_sizes_m.size();
  const std::size_t cols = n <= 1 ? 1 : 2;
  const std::size_t rows = (n + cols - 1) / cols;
  const std::string png = std::to_string(900 * cols) + "," + std::to_string(680 * rows);
  const std::string pdf = std::to_string(5 * cols) + "in," + std::to_string(3.8 * static_cast<double>(rows)) + "in";
  std::ostringstream s;
  s << head(
           "Fig. 5: fragment size distributions after impact, one panel per initial block size d_i, "
           "one curve per drop height H_i (mean of replicates; band = replicate min-max). "
           "Data: fig5_psd.csv",
           "fig5_psd", png, pdf)
    << "  set multiplot layout " << rows << "," << cols << " title \"Fragment size distribution after impact"
    << subtitleLines(subtitle) << "\" font \",15\"\n"
    << "  set logscale x\n  set format x \"%g\"\n  set mxtics 10\n"
    << "  set yrange [0:1]\n  set ytics 0,0.2,1\n  set mytics 2\n"
    << "  set grid xtics ytics mxtics lc rgb \"#d9d9d9\" lw 0.6\n"
    << "  set xlabel \"Fragment size d (m)\"\n  set ylabel \"Passing (mass fraction)\"\n"
    << "  set key left top box opaque samplen 2 spacing 1.1 font \",10\"\n"
    << "  set style fill transparent solid 0.18 noborder\n";
  for (std::size_t p = 1; p <= n; ++p) {
    const double d_i = panel_sizes_m[p - 1];
    double lo = d_i;
    for (const auto& ps : series) {
      if (ps.panel == p && !ps.sizes_m.empty()) lo = std::min(lo, ps.sizes_m.front());
    }
    // Start the axis at a decade boundary below the smallest plotted size.
    const double x_lo = std::pow(10.0, std::floor(std::log10(lo) + 1e-9));
    s << "  set title \"(" << static_cast<char>('a' + (p - 1) % 26) << ") d_i = " << lengthLabel(d_i) << "\"\n  set xrange ["
      << formatNumber(x_lo) << ":" << formatNumber(d_i * 1.15) << "]\n  plot \\\n";
    // Colours run along the ramp within each panel, so every panel's curves stay distinct.
    std::size_t n_in_panel = 0, rank = 0;
    for (const auto& ps : series) n_in_panel += ps.panel == p ? 1 : 0;
    bool first = true;
    for (const auto& ps : series) {
      if (ps.panel != p) continue;
      const std::string rgb = ramp(++rank, n_in_panel);
      const std::string sel = "($1==" + std::to_string(p) + " && $2==" + std::to_string(ps.series) + " ? $6 : NaN)";
      s << (first ? "" : ", \\\n") << "    \"fig5_psd.csv\" skip 1 using " << sel << ":8:9 with filledcurves lc rgb \"" << rgb
        << "\" notitle, \\\n"
        << "    \"fig5_psd.csv\" skip 1 using " << sel << ":7 with lines lw 2.2 lc rgb \"" << rgb
        << "\" title \"H_i = " << lengthLabel(ps.group->drop_height_m)
        << "  (Fr = " << formatNumber(std::round(ps.group->froude * 100.0) / 100.0) << ")\"";
      first = false;
    }
    s << "\n";
  }
  s << "  unset multiplot\n  unset output\n}\n";
  return s.str();
}

std::string fig6Script(bool froude_axis, const std::vector<double>& block_sizes_m, std::size_t n_primary,
                       const std::vector<std::string>& subtitle, double br_max, const Fig6Compare* compare, bool draw_fit) {
  const std::string stem = froude_axis ? "fig6a_br_froude" : "fig6b_br_length";
  std::ostringstream s;
  s << head(froude_axis ? "Fig. 6a: relative breakage B_r against the Froude number Fr = v^2/(g d_i) = 2 H_i/d_i, "
                          "one curve per block size (mean of replicates; bars = replicate min-max). "
                          "Data: fig6_relative_breakage.csv"
                        : "Fig. 6b: relative breakage B_r against the characteristic length H_i/d50, "
                          "one curve per block size (mean of replicates; bars = replicate min-max). "
                          "Data: fig6_relative_breakage.csv",
            stem, "1200,900", "7in,5.25in")
    << "  set title \""
    << (froude_axis ? "Relative breakage against dimensionless impact velocity"
                    : "Relative breakage against characteristic length")
    << subtitleLines(subtitle) << "\"\n"
    << "  set logscale x\n  set format x \"%g\"\n  set mxtics 10\n"
    << "  set grid xtics ytics mxtics lc rgb \"#d9d9d9\" lw 0.6\n"
    << "  set yrange [0:" << formatNumber(std::ceil(std::max(1.0, br_max) * 10.0 + 0.5) / 10.0)
    << "]\n  set offsets graph 0.03, graph 0.03, 0, 0\n"
    // B_r = 1: a PSD equal to the ultimate curve F_u (kept in range by the y limit above).
    << "  set arrow 1 from graph 0, first 1 to graph 1, first 1 nohead dt 2 lw 1.5 lc rgb \"#777777\"\n"
    << "  set label 1 \"B_r = 1 (F = F_u)\" at graph 0.01, first 1 left offset 0, 0.6 textcolor rgb \"#555555\" font \",10\"\n"
    << "  set xlabel \""
    << (froude_axis ? "Froude number Fr = v^2/(g d_i) = 2H_i/d_i (-)" : "Characteristic length H_i/d_{50} (-)")
    << "\"\n  set ylabel \"Relative breakage B_r (-)\"\n"
    << "  set key left top box opaque samplen 2 font \",11\" title \"Initial block size\"\n"
    << "  set bars small\n  plot \\\n";
  const char* columns = froude_axis ? ":6:7:8 with yerrorlines" : ":6:14:15:7:8 with xyerrorlines";
  auto curve = [&](const char* csv, std::size_t k, const char* style, bool titled) {
    const std::string sel = "($1==" + std::to_string(k) + " ? $" + (froude_axis ? "4" : "13") + " : NaN)";
    s << "    \"" << csv << "\" skip 1 using " << sel << columns << " " << style << " lc rgb \"" << colour(k) << "\" ";
    if (titled)
      s << "title \"d_i = " << lengthLabel(block_sizes_m[k - 1]) << "\"";
    else
      s << "notitle";
  };
  // The design equation (fig6_fit.csv): a thin line and its 95 % band per block size, beneath the points.
  const std::string axis = froude_axis ? "1" : "2";
  for (std::size_t k = 1; draw_fit && k <= n_primary; ++k) {
    const std::string sel = "($1==" + axis + " && $2==" + std::to_string(k) + " ? $4 : NaN)";
    s << "    \"fig6_fit.csv\" skip 1 using " << sel << ":6:7 with filledcurves fs transparent solid 0.12 noborder lc rgb \""
      << colour(k) << "\" notitle, \\\n"
      << "    \"fig6_fit.csv\" skip 1 using " << sel << ":5 with lines lw 1.2 dt 4 lc rgb \"" << colour(k) << "\" notitle, \\\n";
  }
  if (draw_fit) s << "    NaN with lines lw 1.2 dt 4 lc rgb \"#444444\" title \"design equation, 95 % band\", \\\n";
  for (std::size_t k = 1; k <= n_primary; ++k) {
    s << (k == 1 ? "" : ", \\\n");
    curve("fig6_relative_breakage.csv", k, "lw 2 pt 7 ps 1.1", true);
  }
  // The compared store: dashed, open markers, the same colour for the same block size.
  if (compare) {
    for (const std::size_t k : compare->series) {
      s << ", \\\n";
      curve("compare_relative_breakage.csv", k, "lw 1.6 dt 2 pt 6 ps 1.3", k > n_primary);
    }
    s << ", \\\n    NaN with linespoints lw 2 pt 7 ps 1.1 lc rgb \"#444444\" title \"" << compare->primary_key << "\""
      << ", \\\n    NaN with linespoints lw 1.6 dt 2 pt 6 ps 1.3 lc rgb \"#444444\" title \"" << compare->compare_key << "\"";
  }
  // Ringed: a point where some replicate's d50 lies below d_min, on the fines' progeny curve
  // rather than on simulated fragments (column 21 < column 5), so H_i/d50 is not simulated.
  if (!froude_axis) {
    s << ", \\\n    \"fig6_relative_breakage.csv\" skip 1 using ($21<$5 ? $13 : NaN):6 with points pt 6 ps 2.2 lw 1.5 "
         "lc rgb \"#000000\" title \"d50 below d_{min}\"";
    if (compare)
      s << ", \\\n    \"compare_relative_breakage.csv\" skip 1 using ($21<$5 ? $13 : NaN):6 with points pt 6 ps 2.2 lw 1.5 "
           "lc rgb \"#000000\" notitle";
  }
  s << "\n  unset output\n}\n";
  return s.str();
}

}  // namespace rocksweep::results::detail
