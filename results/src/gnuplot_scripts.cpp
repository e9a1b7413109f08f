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
                       const std::vector<std::string>& subtitle, const UltimateCurve& ultimate) {
  const std::size_t n = panel_sizes_m.size();
  const std::size_t cols = n <= 1 ? 1 : 2;
  const std::size_t rows = (n + cols - 1) / cols;
  const std::string png = std::to_string(900 * cols) + "," + std::to_string(680 * rows);
  const std::string pdf = std::to_string(5 * cols) + "in," + std::to_string(3.8 * static_cast<double>(rows)) + "in";
  // One size axis for every panel: from a decade boundary below the smallest plotted size to the
  // largest block.
  double lo = panel_sizes_m.empty() ? 1.0 : panel_sizes_m.back();
  for (const auto& ps : series)
    if (!ps.sizes_m.empty()) lo = std::min(lo, ps.sizes_m.front());
  const double x_lo = std::pow(10.0, std::floor(std::log10(lo) + 1e-9));
  const double x_hi = (panel_sizes_m.empty() ? 1.0 : panel_sizes_m.back()) * 1.15;
  std::ostringstream s;
  s << head(
           "Fig. 5: fragment size distributions after impact of the blocks that fragmented, one panel per initial block "
           "size d_i, one curve per drop height H_i (mean of the fragmented replicates; band = their min-max; dashed: the "
           "ultimate curve F_u of B_r). Data: fig5_psd.csv",
           "fig5_psd", png, pdf)
    << "  set multiplot layout " << rows << "," << cols << " title \"Fragment size distribution of the blocks that fragmented"
    << subtitleLines(subtitle) << "\" font \",15\"\n"
    << "  set logscale x\n  set format x \"%g\"\n  set mxtics 10\n"
    << "  set yrange [0:1]\n  set ytics 0,0.2,1\n  set mytics 2\n"
    << "  set grid xtics ytics mxtics lc rgb \"#d9d9d9\" lw 0.6\n"
    << "  set xlabel \"Fragment size d (m)\"\n  set ylabel \"Passing (mass fraction)\"\n"
    << "  set key left top box opaque samplen 2 spacing 1.1 font \",9\"\n"
    << "  set style fill transparent solid 0.10 noborder\n"
    << "  set xrange [" << formatNumber(x_lo) << ":" << formatNumber(x_hi) << "]\n"
    << "  set samples 400\n";
  // F_u at size x of a block d (the B_r reference, results/README.md).
  if (ultimate.kind == UltimateCurve::Kind::kPaperBand) {
    const double a = ultimate.band_lower_fraction, b = ultimate.band_upper_fraction;
    s << "  fu(x, d) = x >= " << formatNumber(b) << "*d ? 1 : (x < " << formatNumber(a)
      << "*d ? 0 : " << (a == b ? std::string("1") : "log(x/(" + formatNumber(a) + "*d))/log(" + formatNumber(b / a) + ")")
      << ")\n";
  } else {
    s << "  fu(x, d) = x >= d ? 1 : (x/d)**" << formatNumber(3.0 - ultimate.fractal_dimension) << "\n";
  }
  for (std::size_t p = 1; p <= n; ++p) {
    const double d_i = panel_sizes_m[p - 1];
    s << "  set title \"(" << static_cast<char>('a' + (p - 1) % 26) << ") d_i = " << lengthLabel(d_i) << "\"\n  plot \\\n";
    // Colours run along the ramp within each panel, so every panel's curves stay distinct.
    std::size_t n_in_panel = 0, rank = 0;
    for (const auto& ps : series) n_in_panel += ps.panel == p ? 1 : 0;
    for (const auto& ps : series) {
      if (ps.panel != p) continue;
      const std::string rgb = ramp(++rank, n_in_panel);
      const std::string sel = "($1==" + std::to_string(p) + " && $2==" + std::to_string(ps.series) + " ? $6 : NaN)";
      const std::size_t unbroken = ps.group->members.size() - ps.n_curves;
      s << "    \"fig5_psd.csv\" skip 1 using " << sel << ":8:9 with filledcurves lc rgb \"" << rgb << "\" notitle, \\\n"
        << "    \"fig5_psd.csv\" skip 1 using " << sel << ":7 with lines lw 2.2 lc rgb \"" << rgb
        << "\" title \"H_i = " << lengthLabel(ps.group->drop_height_m) << " (Fr "
        << formatNumber(std::round(ps.group->froude * 100.0) / 100.0) << "): " << unbroken << " of " << ps.group->members.size()
        << " unbroken\", \\\n";
    }
    s << "    fu(x, " << formatNumber(d_i) << ") with lines dt 2 lw 1.5 lc rgb \"#555555\" title \"F_u (B_r = 1)\"\n";
  }
  s << "  unset multiplot\n  unset output\n}\n";
  return s.str();
}

std::string fig6Script(bool froude_axis, const std::vector<double>& block_sizes_m, std::size_t n_primary,
                       const std::vector<std::string>& subtitle, double br_max, const Fig6Compare* compare,
                       bool draw_breakage_fit, bool draw_expected_fit, const std::string& no_fit) {
  const std::string stem = froude_axis ? "fig6a_br_froude" : "fig6b_br_length";
  std::ostringstream s;
  s << head(froude_axis ? "Fig. 6a: relative breakage B_r of the blocks that fragmented against the Froude number "
                          "Fr = v^2/(g d_i) = 2 H_i/d_i, one curve per block size (mean; bars = 95 % interval of the mean), "
                          "with the expected B_r (incidence x B_r given fragmentation; open markers). "
                          "Data: fig6_relative_breakage.csv, design_curves.csv"
                        : "Fig. 6b: relative breakage B_r of the blocks that fragmented against the characteristic length "
                          "H_i/d50 of those blocks, one curve per block size (mean; bars = 95 % interval of the mean, "
                          "min-max of H_i/d50), with the expected B_r (open markers). Data: fig6_relative_breakage.csv",
            stem, "1400,900", "8.2in,5.25in")
    << "  set datafile missing \"\"\n"
    << "  set title \""
    << (froude_axis ? "Relative breakage, given fragmentation, against dimensionless impact velocity"
                    : "Relative breakage, given fragmentation, against characteristic length")
    << subtitleLines(subtitle) << "\"\n"
    << "  set logscale x\n  set format x \"%g\"\n  set mxtics 10\n"
    << "  set grid xtics ytics mxtics lc rgb \"#d9d9d9\" lw 0.6\n"
    << "  set yrange [0:" << formatNumber(std::ceil(br_max * 10.0 + 0.5) / 10.0)
    << "]\n  set offsets graph 0.03, graph 0.03, 0, 0\n"
    << "  set xlabel \""
    << (froude_axis ? "Froude number Fr = v^2/(g d_i) = 2H_i/d_i (-)"
                    : "Characteristic length H_i/d_{50} of the fragmented blocks (-)")
    << "\"\n  set ylabel \"Relative breakage B_r (-)\"\n"
    // Outside the plot: a key never covers data.
    << "  set key outside right top box opaque samplen 2 font \",10\" title \"Initial block size\"\n"
    << "  set bars small\n";
  if (!no_fit.empty())
    s << "  set label 2 \"" << gnuplotLiteral(no_fit)
      << "\" at graph 0.01, graph 0.97 left font \",10\" textcolor rgb \"#8B0000\"\n";
  s << "  plot \\\n";
  const std::string x = froude_axis ? "4" : "36";
  auto sel = [&](std::size_t k, const std::string& col) { return "($1==" + std::to_string(k) + " ? $" + col + " : NaN)"; };
  // The design equation (design_curves.csv) beneath the points: B_r given fragmentation with its
  // 95 % band (solid), the expected B_r (dotted).
  for (std::size_t k = 1; froude_axis && k <= n_primary; ++k) {
    const std::string c = "($1==" + std::to_string(k) + " ? $4 : NaN)";
    if (draw_breakage_fit)
      s << "    \"design_curves.csv\" skip 1 using " << c
        << ":9:10 with filledcurves fs transparent solid 0.12 noborder lc rgb \"" << colour(k) << "\" notitle, \\\n"
        << "    \"design_curves.csv\" skip 1 using " << c << ":8 with lines lw 1.2 lc rgb \"" << colour(k) << "\" notitle, \\\n";
    if (draw_expected_fit)
      s << "    \"design_curves.csv\" skip 1 using " << c << ":11 with lines lw 1.2 dt 3 lc rgb \"" << colour(k)
        << "\" notitle, \\\n";
  }
  if (froude_axis && draw_breakage_fit)
    s << "    NaN with lines lw 1.2 lc rgb \"#444444\" title \"fit: B_r given fragmentation, 95 % band\", \\\n";
  if (froude_axis && draw_expected_fit)
    s << "    NaN with lines lw 1.2 dt 3 lc rgb \"#444444\" title \"fit: expected B_r\", \\\n";
  auto points = [&](const char* csv, std::size_t k, bool open, bool titled) {
    const std::string rgb = colour(k);
    const std::string label = titled ? "title \"d_i = " + lengthLabel(block_sizes_m[k - 1]) + "\"" : std::string("notitle");
    // Joined in x order (smooth unique sorts by x), bars per point.
    s << "    \"" << csv << "\" skip 1 using " << sel(k, x) << ":30 smooth unique with lines lw " << (open ? "1.4 dt 2" : "2")
      << " lc rgb \"" << rgb << "\" notitle, \\\n";
    // The marker alone too: a point with one fragmented replicate has no bar to carry it.
    s << "    \"" << csv << "\" skip 1 using " << sel(k, x) << ":30 with points pt " << (open ? "6" : "7") << " ps 1.1 lc rgb \""
      << rgb << "\" notitle, \\\n";
    if (froude_axis)
      s << "    \"" << csv << "\" skip 1 using " << sel(k, x) << ":30:31:32 with yerrorbars pt " << (open ? "6" : "7")
        << " ps 1.1 lc rgb \"" << rgb << "\" " << label;
    else
      s << "    \"" << csv << "\" skip 1 using " << sel(k, x) << ":30:37:38:31:32 with xyerrorbars pt " << (open ? "6" : "7")
        << " ps 1.1 lc rgb \"" << rgb << "\" " << label;
  };
  for (std::size_t k = 1; k <= n_primary; ++k) {
    s << (k == 1 ? "" : ", \\\n");
    points("fig6_relative_breakage.csv", k, false, true);
    // The expected B_r beside: open squares, no line.
    s << ", \\\n    \"fig6_relative_breakage.csv\" skip 1 using " << sel(k, x) << ":39 with points pt 4 ps 1.0 lc rgb \""
      << colour(k) << "\" notitle";
  }
  s << ", \\\n    NaN with points pt 7 ps 1.1 lc rgb \"#444444\" title \"B_r given fragmentation (95 % bars)\""
    << ", \\\n    NaN with points pt 4 ps 1.0 lc rgb \"#444444\" title \"expected B_r = incidence x B_r|frag\"";
  // The compared store: dashed, open markers, the same colour for the same block size.
  if (compare) {
    for (const std::size_t k : compare->series) {
      s << ", \\\n";
      points("compare_relative_breakage.csv", k, true, k > n_primary);
    }
    s << ", \\\n    NaN with linespoints lw 2 pt 7 ps 1.1 lc rgb \"#444444\" title \"" << compare->primary_key << "\""
      << ", \\\n    NaN with linespoints lw 1.4 dt 2 pt 6 ps 1.1 lc rgb \"#444444\" title \"" << compare->compare_key << "\"";
  }
  // Ringed: a point where some replicate's d50 lies below d_min, on the fines' progeny curve
  // rather than on simulated fragments (column 21 < column 5), so H_i/d50 is not simulated.
  if (!froude_axis) {
    s << ", \\\n    \"fig6_relative_breakage.csv\" skip 1 using ($21<$5 ? $36 : NaN):30 with points pt 6 ps 2.2 lw 1.5 "
         "lc rgb \"#000000\" title \"d50 below d_{min}\"";
  }
  s << "\n  unset output\n}\n";
  return s.str();
}

std::string fig7Script(const std::vector<double>& block_sizes_m, std::size_t n_primary, const std::vector<std::string>& subtitle,
                       bool draw_fit, const std::string& no_fit, double fragmented_share) {
  std::ostringstream s;
  s << head("Fig. 7: breakage incidence (share of replicates whose largest piece is below " + formatNumber(fragmented_share) +
                " of the block) against the specific impact energy g H_i and against the Froude number, one curve per "
                "block size (bars: 95 % Wilson interval), with the fitted P = 1 - exp(-a (d_i/1 m)^b g H_i). "
                "Data: fig6_relative_breakage.csv, design_curves.csv",
            "fig7_incidence", "1600,760", "9.4in,4.5in")
    << "  set datafile missing \"\"\n"
    << "  set multiplot layout 1,2 title \"Breakage incidence: share of blocks that fragmented (largest piece < "
    << formatNumber(fragmented_share) << " of the block)" << subtitleLines(subtitle) << "\" font \",14\"\n"
    << "  set logscale x\n  set format x \"%g\"\n  set mxtics 10\n"
    << "  set grid xtics ytics mxtics lc rgb \"#d9d9d9\" lw 0.6\n"
    << "  set yrange [-0.02:1.02]\n  set ytics 0,0.2,1\n  set offsets graph 0.03, graph 0.03, 0, 0\n"
    << "  set ylabel \"Incidence P (share fragmented)\"\n  set bars small\n"
    << "  set key right bottom box opaque samplen 2 font \",10\"\n";
  if (!no_fit.empty())
    s << "  set label 2 \"" << gnuplotLiteral(no_fit)
      << "\" at graph 0.01, graph 0.97 left font \",10\" textcolor rgb \"#8B0000\"\n";
  for (const bool energy : {true, false}) {
    const std::string x = energy ? "24" : "4";
    const std::string xf = energy ? "3" : "4";
    s << "  set title \"" << (energy ? "(a) against specific impact energy g H_i" : "(b) against the Froude number") << "\"\n"
      << "  set xlabel \"" << (energy ? "Specific impact energy g H_i (J/kg)" : "Froude number Fr = 2H_i/d_i (-)") << "\"\n"
      << "  plot \\\n";
    for (std::size_t k = 1; draw_fit && k <= n_primary; ++k) {
      const std::string c = "($1==" + std::to_string(k) + " ? $" + xf + " : NaN)";
      s << "    \"design_curves.csv\" skip 1 using " << c << ":6:7 with filledcurves fs transparent solid 0.12 noborder lc rgb \""
        << colour(k) << "\" notitle, \\\n"
        << "    \"design_curves.csv\" skip 1 using " << c << ":5 with lines lw 1.2 lc rgb \"" << colour(k) << "\" notitle, \\\n";
    }
    if (draw_fit) s << "    NaN with lines lw 1.2 lc rgb \"#444444\" title \"fit, 95 % band\", \\\n";
    for (std::size_t k = 1; k <= n_primary; ++k) {
      const std::string c = "($1==" + std::to_string(k) + " ? $" + x + " : NaN)";
      s << (k == 1 ? "" : ", \\\n") << "    \"fig6_relative_breakage.csv\" skip 1 using " << c
        << ":26:27:28 with yerrorlines lw 1.6 pt 7 ps 1.0 lc rgb \"" << colour(k)
        << "\" title \"d_i = " << lengthLabel(block_sizes_m[k - 1]) << "\"";
    }
    s << "\n";
  }
  s << "  unset multiplot\n  unset output\n}\n";
  return s.str();
}

}  // namespace rocksweep::results::detail
